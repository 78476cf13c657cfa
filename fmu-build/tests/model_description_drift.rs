//! The checked-in `modelDescription/modelDescription.xml` must be exactly what the generator
//! writes from the current variable table. If this fails, regenerate it with
//!
//! ```text
//! cargo run --release -p fmu-build -- --model-description-only modelDescription/modelDescription.xml
//! ```
//!
//! and review the diff: any interface change also changes the GUID.

use std::path::Path;

#[test]
fn checked_in_model_description_matches_generated() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("modelDescription")
        .join("modelDescription.xml");
    let checked_in = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let generated = fmu_build::model_description_xml();
    if checked_in != generated {
        let line = checked_in
            .lines()
            .zip(generated.lines())
            .position(|(a, b)| a != b)
            .map_or_else(
                || "lengths differ".to_string(),
                |i| {
                    format!(
                        "first difference at line {}:\n  checked in: {}\n  generated:  {}",
                        i + 1,
                        checked_in.lines().nth(i).unwrap_or(""),
                        generated.lines().nth(i).unwrap_or("")
                    )
                },
            );
        panic!(
            "{} drifted from the variable table ({line}); regenerate it with \
             `cargo run --release -p fmu-build -- --model-description-only \
             modelDescription/modelDescription.xml`",
            path.display()
        );
    }
}

/// The same for the FMI 3.0 model description, `modelDescription/fmi3/modelDescription.xml`
/// (regenerate with `cargo run --release -p fmu-build -- --fmi3-model-description-only
/// modelDescription/fmi3/modelDescription.xml`).
#[test]
fn checked_in_fmi3_model_description_matches_generated() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("modelDescription")
        .join("fmi3")
        .join("modelDescription.xml");
    let checked_in = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let generated = fmu_build::model_description_fmi3_xml();
    if let Some(i) = checked_in
        .lines()
        .zip(generated.lines())
        .position(|(a, b)| a != b)
    {
        panic!(
            "{} drifted from the variable table at line {}:\n  checked in: {}\n  generated:  {}\n\
             regenerate it with `cargo run --release -p fmu-build -- \
             --fmi3-model-description-only modelDescription/fmi3/modelDescription.xml`",
            path.display(),
            i + 1,
            checked_in.lines().nth(i).unwrap_or(""),
            generated.lines().nth(i).unwrap_or("")
        );
    }
    assert_eq!(checked_in, generated, "{}: lengths differ", path.display());
}
