//! `fmu-build`: packages the AeroelasticFin FMU.
//!
//! ```text
//! cargo run --release -p fmu-build                       # writes target/fmu/AeroelasticFin.fmu
//! cargo run --release -p fmu-build -- --model-description-only OUT.xml
//! cargo run --release -p fmu-build -- --fmi3-model-description-only OUT.xml
//! ```
//!
//! The full build also writes `<target dir>/fmu/AeroelasticFin-fmi3.fmu`, the FMI 3.0
//! Co-Simulation FMU: the same library in `binaries/x86_64-linux/`, its model description
//! from the same variable table.
//!
//! The full build runs `cargo build --release --workspace --lib` (the cdylib, with the
//! workspace's feature set, the one every build of it in the test command uses), generates
//! `modelDescription.xml` and `documentation/index.html` from the library's variable table,
//! and zips them with `binaries/linux64/AeroelasticFin.so` into
//! `<target dir>/fmu/AeroelasticFin.fmu`.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};

const USAGE: &str =
    "usage: fmu-build [--model-description-only OUT | --fmi3-model-description-only OUT]\n\
    \n\
    Without arguments: build the release cdylib and write target/fmu/AeroelasticFin.fmu (FMI 2.0)\n\
    and target/fmu/AeroelasticFin-fmi3.fmu (FMI 3.0), the same library in both.\n\
    --model-description-only OUT: write only the FMI 2.0 modelDescription.xml to OUT.\n\
    --fmi3-model-description-only OUT: write only the FMI 3.0 modelDescription.xml to OUT.";

fn workspace_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest.parent().unwrap_or(manifest).to_path_buf()
}

/// The path of `libaerofin.so` from cargo's JSON messages.
fn artifact_path(json: &str) -> Option<PathBuf> {
    json.lines()
        .filter(|l| l.contains(r#""reason":"compiler-artifact""#))
        .find_map(|l| {
            let end = l.find(r#"libaerofin.so""#)? + "libaerofin.so".len();
            let start = l[..end].rfind('"')? + 1;
            Some(PathBuf::from(
                l[start..end].replace(r"\\", r"\").replace(r#"\""#, "\""),
            ))
        })
}

/// Builds the release cdylib and returns its path.
fn build_library(root: &Path) -> Result<PathBuf, String> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let output = Command::new(cargo)
        .args([
            "build",
            "--release",
            "--workspace",
            "--lib",
            "--message-format=json-render-diagnostics",
        ])
        .current_dir(root)
        .stderr(Stdio::inherit())
        .output()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    if !output.status.success() {
        return Err(format!("cargo build failed ({})", output.status));
    }
    let json = String::from_utf8_lossy(&output.stdout);
    artifact_path(&json).ok_or_else(|| "cargo reported no libaerofin.so artifact".to_string())
}

fn write_file(path: &Path, text: &str) -> Result<(), String> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

fn build_fmu() -> Result<PathBuf, String> {
    if !(cfg!(target_os = "linux") && cfg!(target_arch = "x86_64")) {
        return Err("fmu-build packages binaries/linux64 only; run it on x86_64 Linux".into());
    }
    let root = workspace_root();
    let library = build_library(&root)?;
    // <target>/release/libaerofin.so -> <target>/fmu/AeroelasticFin.fmu
    let target_dir = library
        .parent()
        .and_then(Path::parent)
        .ok_or("unexpected artifact location")?;
    let out = target_dir.join("fmu").join("AeroelasticFin.fmu");
    let so = std::fs::read(&library).map_err(|e| format!("{}: {e}", library.display()))?;
    fmu_build::write_fmu(
        &out,
        &fmu_build::model_description_xml(),
        &so,
        &fmu_build::documentation_html(),
    )
    .map_err(|e| format!("{}: {e}", out.display()))?;
    let out3 = target_dir.join("fmu").join("AeroelasticFin-fmi3.fmu");
    fmu_build::write_fmu_at(
        &out3,
        &fmu_build::model_description_fmi3_xml(),
        fmu_build::BINARY_PATH_FMI3,
        &so,
        &fmu_build::documentation_fmi3_html(),
    )
    .map_err(|e| format!("{}: {e}", out3.display()))?;
    println!("wrote {}", out3.display());
    Ok(out)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.as_slice() {
        [] => build_fmu().map(|p| println!("wrote {}", p.display())),
        [flag, out] if flag == "--model-description-only" => {
            let out = PathBuf::from(out);
            write_file(&out, &fmu_build::model_description_xml())
                .map(|()| println!("wrote {}", out.display()))
        }
        [flag, out] if flag == "--fmi3-model-description-only" => {
            let out = PathBuf::from(out);
            write_file(&out, &fmu_build::model_description_fmi3_xml())
                .map(|()| println!("wrote {}", out.display()))
        }
        [flag] if flag == "--help" || flag == "-h" => {
            println!("{USAGE}");
            Ok(())
        }
        _ => Err(USAGE.to_string()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fmu-build: {e}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn artifact_path_is_found_in_cargo_json() {
        let json = concat!(
            r#"{"reason":"compiler-artifact","target":{"name":"aerofin"},"#,
            r#""filenames":["/w/target/release/libaerofin.rlib","/w/target/release/libaerofin.so"]}"#,
            "\n",
            r#"{"reason":"build-finished","success":true}"#
        );
        assert_eq!(
            artifact_path(json),
            Some(PathBuf::from("/w/target/release/libaerofin.so"))
        );
        assert_eq!(artifact_path(r#"{"reason":"build-finished"}"#), None);
    }
}
