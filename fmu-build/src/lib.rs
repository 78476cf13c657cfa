//! Generators for the FMU's files, all from the model's declaration of itself
//! (`aerofin::model::INFO`: identity, variable table, documentation) and the FMI layer's
//! model-description data (`aerofin::fmi::model_description`):
//!
//! * [`model_description_xml`]: `modelDescription.xml` (FMI 2.0 section 2.2), written with
//!   `quick-xml`;
//! * [`documentation_html`]: `documentation/index.html` (FMI 2.0 section 2.4: the FMU's
//!   documentation entry point), with the library's method/validity/validation text
//!   inserted verbatim between two markers;
//! * [`write_fmu`]: the `.fmu` zip archive (FMI 2.0 section 2.4 "FMU Distribution");
//! * [`model_description_fmi3_xml`], [`documentation_fmi3_html`], [`write_fmu_at`]: the same
//!   for the FMI 3.0 FMU (`binaries/x86_64-linux/`), from the same table.
//!
//! The output is deterministic (no time stamps), so the checked-in
//! `modelDescription/modelDescription.xml` can be compared with a fresh one.

use aerofin::fmi::model_api::LogCategory;
use aerofin::fmi::model_description::{
    self as md, format_bound, format_real, format_start, model_structure, Unknown, CAPABILITIES,
    UNITS,
};
use aerofin::fmi::variables::{Causality, Kind, Variable};
use aerofin::model::INFO;
use quick_xml::escape::escape;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, BytesText, Event};
use quick_xml::Writer;
use std::fmt::Write as _;
use std::io::{self, Write as _};
use std::path::Path;

/// The markers around the library-provided documentation section.
pub const DOC_BEGIN: &str =
    "<!-- BEGIN MODEL DOCUMENTATION (aerofin::model::documentation::HTML_BODY) -->";
/// See [`DOC_BEGIN`].
pub const DOC_END: &str = "<!-- END MODEL DOCUMENTATION -->";

/// Path of the shared library inside the FMI 2.0 FMU.
pub const BINARY_PATH: &str = "binaries/linux64/AeroelasticFin.so";

type Xml = Writer<Vec<u8>>;

fn start(w: &mut Xml, name: &str, attrs: &[(&str, String)]) -> io::Result<()> {
    let mut e = BytesStart::new(name);
    for (k, v) in attrs {
        e.push_attribute((*k, v.as_str()));
    }
    w.write_event(Event::Start(e))
}

fn empty(w: &mut Xml, name: &str, attrs: &[(&str, String)]) -> io::Result<()> {
    let mut e = BytesStart::new(name);
    for (k, v) in attrs {
        e.push_attribute((*k, v.as_str()));
    }
    w.write_event(Event::Empty(e))
}

fn end(w: &mut Xml, name: &str) -> io::Result<()> {
    w.write_event(Event::End(BytesEnd::new(name)))
}

fn comment(w: &mut Xml, text: &str) -> io::Result<()> {
    w.write_event(Event::Comment(BytesText::from_escaped(format!(" {text} "))))
}

/// The attributes of a variable's type element (`<Real unit=.. start=../>`).
fn type_attributes(v: &Variable) -> Vec<(&'static str, String)> {
    let mut a = Vec::new();
    if let Kind::Enumeration(t) = v.kind {
        a.push(("declaredType", t.name.to_string()));
    }
    if let Some(u) = v.unit {
        a.push(("unit", u.to_string()));
    }
    if let Some(d) = v.display_unit {
        a.push(("displayUnit", d.to_string()));
    }
    if let Some(m) = v.min {
        a.push(("min", format_bound(v, m)));
    }
    if let Some(m) = v.max {
        a.push(("max", format_bound(v, m)));
    }
    if let Some(s) = v.start {
        a.push(("start", format_start(s)));
    }
    a
}

fn unknowns(w: &mut Xml, list: &[Unknown]) -> io::Result<()> {
    for u in list {
        let mut attrs = vec![("index", u.index.to_string())];
        if let Some(deps) = &u.dependencies {
            let idx: Vec<String> = deps.iter().map(usize::to_string).collect();
            attrs.push(("dependencies", idx.join(" ")));
            attrs.push(("dependenciesKind", vec!["dependent"; deps.len()].join(" ")));
        }
        empty(w, "Unknown", &attrs)?;
    }
    Ok(())
}

fn write_model_description(w: &mut Xml) -> io::Result<()> {
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    start(
        w,
        "fmiModelDescription",
        &[
            ("fmiVersion", md::FMI_VERSION.to_string()),
            ("modelName", INFO.model_name.to_string()),
            ("guid", md::guid(&INFO)),
            ("description", INFO.description.to_string()),
            ("version", md::VERSION.to_string()),
            ("license", md::LICENSE.to_string()),
            ("generationTool", md::GENERATION_TOOL.to_string()),
            (
                "variableNamingConvention",
                md::VARIABLE_NAMING_CONVENTION.to_string(),
            ),
        ],
    )?;

    let mut cs = vec![("modelIdentifier", INFO.model_identifier.to_string())];
    cs.extend(CAPABILITIES.attributes());
    empty(w, "CoSimulation", &cs)?;

    start(w, "UnitDefinitions", &[])?;
    for u in UNITS {
        start(w, "Unit", &[("name", u.name.to_string())])?;
        empty(w, "BaseUnit", &u.base.attributes())?;
        for d in u.display_units {
            let mut attrs = vec![
                ("name", d.name.to_string()),
                ("factor", format_real(d.factor)),
            ];
            if d.offset != 0.0 {
                attrs.push(("offset", format_real(d.offset)));
            }
            empty(w, "DisplayUnit", &attrs)?;
        }
        end(w, "Unit")?;
    }
    end(w, "UnitDefinitions")?;

    start(w, "TypeDefinitions", &[])?;
    for t in INFO.enumeration_types {
        start(
            w,
            "SimpleType",
            &[
                ("name", t.name.to_string()),
                ("description", t.description.to_string()),
            ],
        )?;
        start(w, "Enumeration", &[])?;
        for item in t.items {
            empty(
                w,
                "Item",
                &[
                    ("name", item.name.to_string()),
                    ("value", item.value.to_string()),
                    ("description", item.description.to_string()),
                ],
            )?;
        }
        end(w, "Enumeration")?;
        end(w, "SimpleType")?;
    }
    end(w, "TypeDefinitions")?;

    start(w, "LogCategories", &[])?;
    for c in LogCategory::ALL {
        empty(
            w,
            "Category",
            &[
                ("name", c.name().to_string()),
                ("description", c.description().to_string()),
            ],
        )?;
    }
    end(w, "LogCategories")?;

    empty(
        w,
        "DefaultExperiment",
        &[
            ("startTime", format_real(INFO.default_experiment.start_time)),
            ("stopTime", format_real(INFO.default_experiment.stop_time)),
            ("stepSize", format_real(INFO.default_experiment.step_size)),
        ],
    )?;

    start(w, "ModelVariables", &[])?;
    for (i, v) in INFO.variables.iter().enumerate() {
        comment(w, &format!("index {}", i + 1))?;
        let mut attrs = vec![
            ("name", v.name.to_string()),
            ("valueReference", v.value_reference.to_string()),
            ("description", v.description.to_string()),
            ("causality", v.causality.name().to_string()),
            ("variability", v.variability.name().to_string()),
        ];
        if let Some(init) = v.initial {
            attrs.push(("initial", init.name().to_string()));
        }
        start(w, "ScalarVariable", &attrs)?;
        empty(w, v.kind.element(), &type_attributes(v))?;
        end(w, "ScalarVariable")?;
    }
    end(w, "ModelVariables")?;

    let ms = model_structure(&INFO);
    start(w, "ModelStructure", &[])?;
    start(w, "Outputs", &[])?;
    unknowns(w, &ms.outputs)?;
    end(w, "Outputs")?;
    start(w, "InitialUnknowns", &[])?;
    unknowns(w, &ms.initial_unknowns)?;
    end(w, "InitialUnknowns")?;
    end(w, "ModelStructure")?;

    end(w, "fmiModelDescription")
}

/// The complete `modelDescription.xml`, ending with a newline.
pub fn model_description_xml() -> String {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    // Writing into a Vec<u8> cannot fail.
    let _ = write_model_description(&mut w);
    let mut s = String::from_utf8_lossy(&w.into_inner()).into_owned();
    s.push('\n');
    s
}

/// Path of the shared library inside the FMI 3.0 FMU (FMI 3.0 section 2.5.1.1: the
/// `<arch>-<sys>` platform tuple).
pub const BINARY_PATH_FMI3: &str = "binaries/x86_64-linux/AeroelasticFin.so";

/// Value reference of the FMI 3.0 independent variable `time`: outside the variable table
/// (whose references the FMI 2.0 description shares).
pub const FMI3_TIME_VALUE_REFERENCE: u32 = u32::MAX;

/// The Co-Simulation capability flags of the FMI 3.0 model description (FMI 3.0 sections
/// 2.4.4 and 4.3.1), from the FMI 2.0 ones where both have them: the same library, the
/// same behaviour. No event mode, intermediate update, early return, clocks, structural
/// parameters or derivatives.
pub fn fmi3_capabilities() -> Vec<(&'static str, String)> {
    let c = CAPABILITIES;
    let b = |v: bool| v.to_string();
    vec![
        ("needsExecutionTool", b(c.needs_execution_tool)),
        (
            "canBeInstantiatedOnlyOncePerProcess",
            b(c.can_be_instantiated_only_once_per_process),
        ),
        ("canGetAndSetFMUState", b(c.can_get_and_set_fmu_state)),
        ("canSerializeFMUState", b(c.can_serialize_fmu_state)),
        (
            "providesDirectionalDerivatives",
            b(c.provides_directional_derivative),
        ),
        ("providesAdjointDerivatives", b(false)),
        ("providesPerElementDependencies", b(false)),
        (
            "canHandleVariableCommunicationStepSize",
            b(c.can_handle_variable_communication_step_size),
        ),
        (
            "maxOutputDerivativeOrder",
            c.max_output_derivative_order.to_string(),
        ),
        ("providesIntermediateUpdate", b(false)),
        ("canReturnEarlyAfterIntermediateUpdate", b(false)),
        ("hasEventMode", b(false)),
        ("providesEvaluateDiscreteStates", b(false)),
    ]
}

/// The FMI 3.0 element of a variable's type: `Float64`, `Int32`, `Boolean`, `String`,
/// `Enumeration`.
fn fmi3_element(v: &Variable) -> &'static str {
    match v.kind {
        Kind::Real => "Float64",
        Kind::Integer => "Int32",
        Kind::Boolean => "Boolean",
        Kind::String => "String",
        Kind::Enumeration(_) => "Enumeration",
    }
}

fn write_model_description_fmi3(w: &mut Xml) -> io::Result<()> {
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    start(
        w,
        "fmiModelDescription",
        &[
            ("fmiVersion", "3.0".to_string()),
            ("modelName", INFO.model_name.to_string()),
            ("instantiationToken", md::guid(&INFO)),
            ("description", INFO.description.to_string()),
            ("version", md::VERSION.to_string()),
            ("license", md::LICENSE.to_string()),
            ("generationTool", md::GENERATION_TOOL.to_string()),
            (
                "variableNamingConvention",
                md::VARIABLE_NAMING_CONVENTION.to_string(),
            ),
        ],
    )?;
    let mut cs = vec![("modelIdentifier", INFO.model_identifier.to_string())];
    cs.extend(fmi3_capabilities());
    empty(w, "CoSimulation", &cs)?;

    start(w, "UnitDefinitions", &[])?;
    for u in UNITS {
        start(w, "Unit", &[("name", u.name.to_string())])?;
        empty(w, "BaseUnit", &u.base.attributes())?;
        for d in u.display_units {
            let mut attrs = vec![
                ("name", d.name.to_string()),
                ("factor", format_real(d.factor)),
            ];
            if d.offset != 0.0 {
                attrs.push(("offset", format_real(d.offset)));
            }
            empty(w, "DisplayUnit", &attrs)?;
        }
        end(w, "Unit")?;
    }
    end(w, "UnitDefinitions")?;

    start(w, "TypeDefinitions", &[])?;
    for t in INFO.enumeration_types {
        start(
            w,
            "EnumerationType",
            &[
                ("name", t.name.to_string()),
                ("description", t.description.to_string()),
            ],
        )?;
        for item in t.items {
            empty(
                w,
                "Item",
                &[
                    ("name", item.name.to_string()),
                    ("value", item.value.to_string()),
                    ("description", item.description.to_string()),
                ],
            )?;
        }
        end(w, "EnumerationType")?;
    }
    end(w, "TypeDefinitions")?;

    start(w, "LogCategories", &[])?;
    for c in LogCategory::ALL {
        empty(
            w,
            "Category",
            &[
                ("name", c.name().to_string()),
                ("description", c.description().to_string()),
            ],
        )?;
    }
    end(w, "LogCategories")?;

    empty(
        w,
        "DefaultExperiment",
        &[
            ("startTime", format_real(INFO.default_experiment.start_time)),
            ("stopTime", format_real(INFO.default_experiment.stop_time)),
            ("stepSize", format_real(INFO.default_experiment.step_size)),
        ],
    )?;

    start(w, "ModelVariables", &[])?;
    // FMI 3.0 section 2.4.7.4: exactly one independent variable. Its value is the
    // communication time, which the master sets through fmi3DoStep and knows; it is not
    // one of the model's variables, so fmi3GetFloat64 does not serve it.
    empty(
        w,
        "Float64",
        &[
            ("name", "time".to_string()),
            ("valueReference", FMI3_TIME_VALUE_REFERENCE.to_string()),
            (
                "description",
                "Simulation time (the independent variable; set by fmi3DoStep)".to_string(),
            ),
            ("causality", "independent".to_string()),
            ("variability", "continuous".to_string()),
            ("unit", "s".to_string()),
        ],
    )?;
    for v in INFO.variables {
        let mut attrs = vec![
            ("name", v.name.to_string()),
            ("valueReference", v.value_reference.to_string()),
            ("description", v.description.to_string()),
            ("causality", v.causality.name().to_string()),
            ("variability", v.variability.name().to_string()),
        ];
        if let Some(init) = v.initial {
            attrs.push(("initial", init.name().to_string()));
        }
        attrs.extend(type_attributes(v));
        empty(w, fmi3_element(v), &attrs)?;
    }
    end(w, "ModelVariables")?;

    // FMI 3.0 section 2.4.8: the unknowns and their dependencies by value reference.
    let ms = model_structure(&INFO);
    let vr_of = |index: usize| INFO.variables[index - 1].value_reference.to_string();
    start(w, "ModelStructure", &[])?;
    for (element, list) in [
        ("Output", &ms.outputs),
        ("InitialUnknown", &ms.initial_unknowns),
    ] {
        for u in list {
            let mut attrs = vec![("valueReference", vr_of(u.index))];
            if let Some(deps) = &u.dependencies {
                let vrs: Vec<String> = deps.iter().map(|&i| vr_of(i)).collect();
                attrs.push(("dependencies", vrs.join(" ")));
                attrs.push(("dependenciesKind", vec!["dependent"; deps.len()].join(" ")));
            }
            empty(w, element, &attrs)?;
        }
    }
    end(w, "ModelStructure")?;
    end(w, "fmiModelDescription")
}

/// The complete FMI 3.0 `modelDescription.xml` from the same variable table, units and
/// capabilities as the FMI 2.0 one ([`model_description_xml`]): `Float64` for Real,
/// `Int32` for Integer, `Boolean`, `Enumeration` (with `EnumerationType`s); `x[k]` and
/// `f[k]` stay scalars with the FMI 2.0 value references; the instantiation token is the
/// FMI 2.0 GUID. Ends with a newline.
pub fn model_description_fmi3_xml() -> String {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    // Writing into a Vec<u8> cannot fail.
    let _ = write_model_description_fmi3(&mut w);
    let mut s = String::from_utf8_lossy(&w.into_inner()).into_owned();
    s.push('\n');
    s
}

/// `documentation/index.html` of the FMI 3.0 FMU: [`documentation_html`] with the FMI 3.0
/// names of the version, the functions, the statuses, the token, the binary and the
/// capability flags.
pub fn documentation_fmi3_html() -> String {
    let mut h = documentation_html()
        .replace("FMI 2.0 Co-Simulation FMU", "FMI 3.0 Co-Simulation FMU")
        .replace(
            &format!(
                "<tr><th>FMI version</th><td>{} (Co-Simulation only)</td></tr>",
                md::FMI_VERSION
            ),
            "<tr><th>FMI version</th><td>3.0 (Co-Simulation only)</td></tr>",
        )
        .replace("<tr><th>GUID</th>", "<tr><th>instantiationToken</th>")
        .replace(BINARY_PATH, BINARY_PATH_FMI3)
        .replace("fmi2DoStep", "fmi3DoStep")
        .replace("fmi2Discard", "fmi3Discard")
        .replace("fmi2Error", "fmi3Error");
    let mut rows2 = String::new();
    for (k, v) in CAPABILITIES.attributes() {
        let _ = writeln!(rows2, "<tr><th>{k}</th><td>{v}</td></tr>");
    }
    let mut rows3 = String::new();
    for (k, v) in fmi3_capabilities() {
        let _ = writeln!(rows3, "<tr><th>{k}</th><td>{v}</td></tr>");
    }
    h = h.replacen(&rows2, &rows3, 1);
    h
}

fn group_title(c: Causality) -> &'static str {
    match c {
        Causality::Input => "Inputs",
        Causality::Output => "Outputs",
        Causality::Parameter => "Parameters",
        Causality::CalculatedParameter => "Calculated parameters",
    }
}

fn unit_cell(v: &Variable) -> String {
    match (v.unit, v.display_unit) {
        (Some(u), Some(d)) => format!("{} (display {})", escape(u), escape(d)),
        (Some(u), None) => escape(u).into_owned(),
        _ => String::new(),
    }
}

fn type_cell(v: &Variable) -> String {
    match v.kind {
        Kind::Enumeration(t) => {
            let items: Vec<String> = t
                .items
                .iter()
                .map(|i| format!("{}&nbsp;=&nbsp;{}", i.value, escape(i.name)))
                .collect();
            format!("Enumeration {} ({})", escape(t.name), items.join(", "))
        }
        k => k.element().to_string(),
    }
}

/// `documentation/index.html`: model identity, capability flags, the variable table
/// (units, ranges, descriptions) and the library's method/validity/validation section.
pub fn documentation_html() -> String {
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>{name} — FMI 2.0 Co-Simulation FMU</title>\n<style>\n\
         body {{ font-family: sans-serif; max-width: 70em; margin: 2em auto; line-height: 1.4; }}\n\
         table {{ border-collapse: collapse; margin-bottom: 1.5em; }}\n\
         th, td {{ border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: left; vertical-align: top; }}\n\
         th {{ background: #eee; }}\n code {{ font-size: 95%; }}\n\
         </style>\n</head>\n<body>\n<h1>{name}</h1>\n<p>{desc}.</p>\n",
        name = escape(INFO.model_name),
        desc = escape(INFO.description)
    );
    let _ = write!(
        h,
        "<table>\n<tr><th>FMI version</th><td>{} (Co-Simulation only)</td></tr>\n\
         <tr><th>modelIdentifier</th><td><code>{}</code></td></tr>\n\
         <tr><th>GUID</th><td><code>{}</code></td></tr>\n\
         <tr><th>Version</th><td>{}</td></tr>\n\
         <tr><th>Platform</th><td><code>{}</code></td></tr>\n",
        md::FMI_VERSION,
        INFO.model_identifier,
        md::guid(&INFO),
        escape(md::VERSION),
        BINARY_PATH
    );
    for (k, v) in CAPABILITIES.attributes() {
        let _ = writeln!(h, "<tr><th>{k}</th><td>{v}</td></tr>");
    }
    h.push_str("</table>\n");
    h.push_str(
        "<p>Every <code>fmi2DoStep</code> advances the model from the current communication \
         point with the inputs held constant over the step; a step that fails is not \
         committed (<code>fmi2Discard</code> or <code>fmi2Error</code> with a logged \
         message naming the variable and the limit), and the FMU state can be saved, \
         restored and serialised. Angles are in rad (displayed in deg).</p>\n",
    );
    h.push_str("<h2>Variables</h2>\n");
    for c in [
        Causality::Input,
        Causality::Output,
        Causality::Parameter,
        Causality::CalculatedParameter,
    ] {
        let _ = writeln!(h, "<h3>{}</h3>", group_title(c));
        h.push_str(
            "<table>\n<tr><th>Name</th><th>VR</th><th>Type</th><th>Variability</th>\
             <th>Start</th><th>Min</th><th>Max</th><th>Unit</th><th>Description</th></tr>\n",
        );
        for v in INFO.variables.iter().filter(|v| v.causality == c) {
            let _ = writeln!(
                h,
                "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>\
                 <td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                escape(v.name),
                v.value_reference,
                type_cell(v),
                v.variability.name(),
                v.start
                    .map(|s| escape(format_start(s)).into_owned())
                    .unwrap_or_default(),
                v.min.map(|m| format_bound(v, m)).unwrap_or_default(),
                v.max.map(|m| format_bound(v, m)).unwrap_or_default(),
                unit_cell(v),
                escape(v.description)
            );
        }
        h.push_str("</table>\n");
    }
    h.push_str("<h2>Log categories</h2>\n<table>\n");
    for c in LogCategory::ALL {
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{}</td></tr>",
            c.name(),
            escape(c.description())
        );
    }
    h.push_str("</table>\n");
    h.push_str(DOC_BEGIN);
    h.push('\n');
    h.push_str(INFO.documentation_html);
    if !INFO.documentation_html.ends_with('\n') {
        h.push('\n');
    }
    h.push_str(DOC_END);
    h.push_str("\n</body>\n</html>\n");
    h
}

/// Writes the FMI 2.0 `.fmu` archive (the library in `binaries/linux64/`): see
/// [`write_fmu_at`].
pub fn write_fmu(
    out: &Path,
    model_description: &str,
    shared_library: &[u8],
    documentation: &str,
) -> zip::result::ZipResult<()> {
    write_fmu_at(
        out,
        model_description,
        BINARY_PATH,
        shared_library,
        documentation,
    )
}

/// Writes a `.fmu` archive: `modelDescription.xml`, the shared library at `binary_path`
/// (`binaries/<platform>/AeroelasticFin.so`) and the documentation, deflated, with fixed
/// time stamps (reproducible bytes).
pub fn write_fmu_at(
    out: &Path,
    model_description: &str,
    binary_path: &str,
    shared_library: &[u8],
    documentation: &str,
) -> zip::result::ZipResult<()> {
    use zip::write::SimpleFileOptions;
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let file = std::fs::File::create(out)?;
    let mut zip = zip::ZipWriter::new(file);
    let base = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .last_modified_time(zip::DateTime::default());
    let dir = base.unix_permissions(0o755);
    let file_opts = base.unix_permissions(0o644);
    zip.start_file("modelDescription.xml", file_opts)?;
    zip.write_all(model_description.as_bytes())?;
    zip.add_directory("binaries/", dir)?;
    let platform = binary_path.rsplit_once('/').map_or("binaries/", |(d, _)| d);
    zip.add_directory(format!("{platform}/"), dir)?;
    zip.start_file(binary_path, base.unix_permissions(0o755))?;
    zip.write_all(shared_library)?;
    zip.add_directory("documentation/", dir)?;
    zip.start_file("documentation/index.html", file_opts)?;
    zip.write_all(documentation.as_bytes())?;
    zip.finish()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use quick_xml::events::Event;
    use quick_xml::Reader;

    #[test]
    fn model_description_is_well_formed_and_complete() {
        let xml = model_description_xml();
        let mut reader = Reader::from_str(&xml);
        let mut names = Vec::new();
        let mut guid = None;
        loop {
            match reader.read_event() {
                Ok(Event::Eof) => break,
                Ok(Event::Start(e)) | Ok(Event::Empty(e)) => {
                    for a in e.attributes() {
                        let a = a.unwrap();
                        let value = a
                            .normalized_value(quick_xml::XmlVersion::Explicit1_0)
                            .unwrap()
                            .into_owned();
                        match (e.name().as_ref(), a.key.as_ref()) {
                            (b"ScalarVariable", b"name") => names.push(value),
                            (b"fmiModelDescription", b"guid") => guid = Some(value),
                            _ => {}
                        }
                    }
                }
                Ok(_) => {}
                Err(e) => panic!("malformed XML: {e}"),
            }
        }
        let expected: Vec<String> = INFO.variables.iter().map(|v| v.name.to_string()).collect();
        assert_eq!(names, expected);
        assert_eq!(guid, Some(md::guid(&INFO)));
        assert!(xml.contains(r#"<DisplayUnit name="deg" factor="57.29577951308232"/>"#));
        assert!(xml.contains(r#"canGetAndSetFMUstate="true""#));
    }

    /// The FMI 3.0 description has every variable of the table with its value reference,
    /// in the FMI 3.0 element of its type, and the FMI 2.0 GUID as instantiation token.
    #[test]
    fn fmi3_model_description_is_well_formed_and_complete() {
        let xml = model_description_fmi3_xml();
        let mut reader = Reader::from_str(&xml);
        let mut vars = Vec::new();
        let mut token = None;
        loop {
            match reader.read_event() {
                Ok(Event::Eof) => break,
                Ok(Event::Start(e)) | Ok(Event::Empty(e)) => {
                    let element = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                    for a in e.attributes() {
                        let a = a.unwrap();
                        let value = a
                            .normalized_value(quick_xml::XmlVersion::Explicit1_0)
                            .unwrap()
                            .into_owned();
                        match (element.as_str(), a.key.as_ref()) {
                            (
                                "Float64" | "Int32" | "Boolean" | "Enumeration" | "String",
                                b"name",
                            ) => vars.push((element.clone(), value)),
                            ("fmiModelDescription", b"instantiationToken") => token = Some(value),
                            _ => {}
                        }
                    }
                }
                Ok(_) => {}
                Err(e) => panic!("malformed XML: {e}"),
            }
        }
        let expected: Vec<(String, String)> = std::iter::once(("Float64".into(), "time".into()))
            .chain(
                INFO.variables
                    .iter()
                    .map(|v| (fmi3_element(v).to_string(), v.name.to_string())),
            )
            .collect();
        assert_eq!(vars, expected);
        assert_eq!(token, Some(md::guid(&INFO)));
        assert!(xml.contains(r#"fmiVersion="3.0""#));
        assert!(xml.contains(r#"canGetAndSetFMUState="true""#));
        assert!(xml.contains("<EnumerationType "));
        let doc = documentation_fmi3_html();
        assert!(doc.contains(BINARY_PATH_FMI3) && !doc.contains("fmi2DoStep"));
    }

    #[test]
    fn documentation_contains_the_library_section_between_markers() {
        let html = documentation_html();
        let a = html.find(DOC_BEGIN).unwrap();
        let b = html.find(DOC_END).unwrap();
        assert!(a < b);
        assert!(html[a..b].contains(INFO.documentation_html));
        for v in INFO.variables {
            assert!(html.contains(&*escape(v.name)), "{} missing", v.name);
        }
    }
}
