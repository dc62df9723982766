//! (feature `build`) The FMI 3.0 modelDescription.xml, generated from the FMI 2.0 one: one source of truth for the
//! variables of both archives. Every ScalarVariable becomes the FMI 3.0 element of its type
//! (Real → Float64, Integer → Int32, Boolean → Boolean) with the same name, value reference,
//! description, causality, variability, initial and start text, the unit and display unit
//! through a declared type of `<TypeDefinitions>`; the
//! independent variable `time` is added at [`TIME_VR`]; UnitDefinitions, LogCategories and
//! DefaultExperiment, whose elements FMI 3.0 kept, are copied as they are written;
//! `<CoSimulation>` states what the layer's FMI 3.0 face does, with the model's
//! [`Fmi3Capabilities`] and the FMI 2.0 `maxOutputDerivativeOrder`; the GUID becomes the
//! instantiationToken.
//!
//! ```ignore
//! // build.rs, after variable_table:
//! fmi_export::fmi3::build::model_description("modelDescription.xml", fmi_export::model::Fmi3Capabilities::EVENTS);
//! // src/lib.rs: FMI3_MODEL_DESCRIPTION (the XML) and FMI3_CAPABILITIES
//! include!(concat!(env!("OUT_DIR"), "/fmi3_description.rs"));
//! ```

use std::fmt::Write as _;
use std::path::PathBuf;

use super::{event_indicator_vr, TIME_VR};
use crate::build::{generate, ModelDescription, ScalarVariable, TypeAttributes, UnknownList};
use crate::model::Fmi3Capabilities;

/// `&`, `<`, `>` and quotes as XML writes them in an attribute.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// ` name="value"` for every attribute that is present.
fn attributes(pairs: &[(&str, Option<&str>)]) -> String {
    pairs.iter().filter_map(|(name, value)| value.map(|v| format!(" {name}=\"{}\"", escape(v)))).collect()
}

fn flag(value: bool) -> Option<&'static str> {
    Some(if value { "true" } else { "false" })
}

/// The element `<name>…</name>` of `text` as it is written (None if absent).
fn element_text<'a>(text: &'a str, name: &str) -> Option<&'a str> {
    let start = text.find(&format!("<{name}>"))?;
    let close = format!("</{name}>");
    let end = text[start..].find(&close)? + start + close.len();
    Some(&text[start..end])
}

/// The empty element `<name … />` of `text` as it is written (None if absent).
fn empty_element_text<'a>(text: &'a str, name: &str) -> Option<&'a str> {
    let start = text.find(&format!("<{name} "))?;
    let end = text[start..].find("/>")? + start + 2;
    Some(&text[start..end])
}

/// The name of the Float64Type that carries a unit and display unit: `in_N_m`,
/// `in_rad_per_s_shown_in_rpm` (a structured name: letters, digits and `_`).
fn unit_type_name(unit: &str, display_unit: Option<&str>) -> String {
    let part = |text: &str| -> String {
        text.replace('/', "_per_").chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '_' }).collect()
    };
    match display_unit {
        Some(shown) => format!("in_{}_shown_in_{}", part(unit), part(shown)),
        None => format!("in_{}", part(unit)),
    }
}

/// The unit types the Float64 variables declare, in order of first use: units go through
/// `<TypeDefinitions>` and `declaredType` (FMI 3.0.2 §2.4.6), not on the variables, so that
/// importers whose schema parser refuses a Float64's `unit` (fmi-schema 0.8, fmi-sim 0.7)
/// read the same information.
fn unit_types(variables: &[ScalarVariable]) -> Vec<(String, String, Option<String>)> {
    let mut types: Vec<(String, String, Option<String>)> = Vec::new();
    for t in variables.iter().filter_map(|v| v.real.as_ref()) {
        let Some(unit) = &t.unit else { continue };
        let name = unit_type_name(unit, t.display_unit.as_deref());
        if !types.iter().any(|(n, _, _)| *n == name) {
            types.push((name, unit.clone(), t.display_unit.clone()));
        }
    }
    types
}

/// Is `v` marked intermediateUpdate = "true" (FMI 3.0.2 §2.4.7.4, §4.2.2): the continuous
/// Float64 outputs (a master wants them at an event inside a step), and the continuous inputs
/// the model names in [`Fmi3Capabilities::intermediate_inputs`]. The layer's runtime rule is
/// `fmi3::instance::intermediate_update` (tests/python/test_fmu_importer_reads.py holds the
/// archive's marks to the variables the layer accepts without a warning).
pub(crate) fn marks_intermediate_update(v: &ScalarVariable, capabilities: &Fmi3Capabilities) -> bool {
    // FMI 2.0's default variability is continuous.
    let continuous = v.real.is_some() && v.variability.as_deref().unwrap_or("continuous") == "continuous";
    match v.causality.as_deref() {
        Some("output") => continuous,
        Some("input") => continuous && capabilities.intermediate_inputs.contains(&v.name.as_str()),
        _ => false,
    }
}

/// The FMI 3.0 element of a ScalarVariable.
fn variable(
    v: &ScalarVariable,
    variables: &[ScalarVariable],
    capabilities: &Fmi3Capabilities,
) -> Result<String, String> {
    let typed = [("Float64", &v.real), ("Int32", &v.integer), ("Boolean", &v.boolean)];
    let Some((element, Some(t))) = typed.iter().find(|(_, t)| t.is_some()) else {
        return Err(format!("`{}` has a type that the FMI 3.0 generator does not translate", v.name));
    };
    let TypeAttributes {
        start,
        declared_type,
        quantity,
        unit,
        display_unit,
        relative_quantity,
        min,
        max,
        nominal,
        unbounded,
        derivative,
    } = t;
    if declared_type.is_some() {
        return Err(format!("`{}` has a declaredType: TypeDefinitions are not translated to FMI 3.0", v.name));
    }
    if display_unit.is_some() && unit.is_none() {
        return Err(format!("`{}` has a displayUnit without a unit", v.name));
    }
    // The unit and display unit travel in the declared type (`unit_types`).
    let unit_type = unit.as_deref().map(|u| unit_type_name(u, display_unit.as_deref()));
    let vr = v.value_reference.to_string();
    // FMI 2.0 names the state by its index, FMI 3.0 by its value reference.
    let state_vr = match derivative {
        Some(index) => Some(
            variables
                .get(index.wrapping_sub(1))
                .ok_or_else(|| format!("`{}`: derivative=\"{index}\" is no variable", v.name))?
                .value_reference
                .to_string(),
        ),
        None => None,
    };
    let text = attributes(&[
        ("name", Some(&v.name)),
        ("valueReference", Some(&vr)),
        ("description", v.description.as_deref()),
        ("causality", v.causality.as_deref()),
        ("variability", v.variability.as_deref()),
        ("initial", v.initial.as_deref()),
        ("declaredType", unit_type.as_deref()),
        ("quantity", quantity.as_deref()),
        ("relativeQuantity", relative_quantity.as_deref()),
        ("unbounded", unbounded.as_deref()),
        ("min", min.as_deref()),
        ("max", max.as_deref()),
        ("nominal", nominal.as_deref()),
        ("start", start.as_deref()),
        ("derivative", state_vr.as_deref()),
        ("intermediateUpdate", marks_intermediate_update(v, capabilities).then_some("true")),
    ]);
    Ok(format!("    <{element}{text}/>\n"))
}

/// The value references of a ModelStructure list (FMI 2.0 names variables by index).
fn listed(md: &ModelDescription, list: &Option<UnknownList>) -> Vec<u32> {
    let variables = &md.model_variables.variables;
    let indices: Vec<usize> = list.as_ref().map(|l| l.unknowns.iter().map(|u| u.index).collect()).unwrap_or_default();
    indices.into_iter().filter_map(|i| variables.get(i.wrapping_sub(1))).map(|v| v.value_reference).collect()
}

/// The FMI 3.0 model description for the FMI 2.0 model description `text`.
pub fn from_fmi2(text: &str, capabilities: &Fmi3Capabilities) -> Result<String, String> {
    let md: ModelDescription = serde_xml_rs::from_str(text).map_err(|e| format!("cannot parse: {e}"))?;
    // The same checks as the variable table: both archives come from a consistent description.
    generate(&md)?;
    let cs = md.co_simulation.as_ref().ok_or("the FMU must declare <CoSimulation>")?;
    let variables = &md.model_variables.variables;
    if variables.iter().any(|v| v.value_reference >= TIME_VR) {
        return Err(format!(
            "value reference {TIME_VR} and above are the layer's (the independent variable `time`, the event indicators)"
        ));
    }
    if variables.iter().any(|v| v.name == "time") {
        return Err("`time` is the FMI 3.0 independent variable the generator adds".into());
    }

    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let w = &mut out;
    let root = attributes(&[
        ("fmiVersion", Some("3.0")),
        ("modelName", Some(&md.model_name)),
        ("instantiationToken", Some(&md.guid)),
        ("description", md.description.as_deref()),
        ("author", md.author.as_deref()),
        ("version", md.version.as_deref()),
        ("copyright", md.copyright.as_deref()),
        ("license", md.license.as_deref()),
        ("generationTool", Some("fmi_export::fmi3::build from the FMI 2.0 modelDescription.xml")),
        ("variableNamingConvention", md.variable_naming_convention.as_deref()),
    ]);
    writeln!(w, "<fmiModelDescription{root}>").unwrap();
    if let Some(me) = &md.model_exchange {
        let model_exchange = attributes(&[
            ("modelIdentifier", Some(&me.model_identifier)),
            ("needsCompletedIntegratorStep", flag(false)),
            ("canBeInstantiatedOnlyOncePerProcess", flag(false)),
            ("canGetAndSetFMUState", flag(false)),
            ("canSerializeFMUState", flag(false)),
            ("providesDirectionalDerivatives", flag(false)),
            ("providesAdjointDerivatives", flag(false)),
            ("providesEvaluateDiscreteStates", flag(false)),
        ]);
        writeln!(w, "  <ModelExchange{model_exchange}/>").unwrap();
    }
    // FMI 3.0 asks the same order of fmi3GetOutputDerivatives as FMI 2.0 of
    // fmi2GetRealOutputDerivatives: the layer serves both from the model's one method.
    let max_order = cs.max_output_derivative_order.filter(|&k| k > 0).map(|k| k.to_string());
    // The smoothness concerns the intermediate inputs only.
    let smoothness =
        (!capabilities.intermediate_inputs.is_empty()).then(|| capabilities.intermediate_input_smoothness.to_string());
    let co_simulation = attributes(&[
        ("modelIdentifier", Some(&cs.model_identifier)),
        ("canHandleVariableCommunicationStepSize", flag(true)),
        ("maxOutputDerivativeOrder", max_order.as_deref()),
        ("recommendedIntermediateInputSmoothness", smoothness.as_deref()),
        ("canBeInstantiatedOnlyOncePerProcess", flag(false)),
        ("canGetAndSetFMUState", flag(true)),
        ("canSerializeFMUState", flag(true)),
        ("providesDirectionalDerivatives", flag(false)),
        ("providesAdjointDerivatives", flag(false)),
        ("mightReturnEarlyFromDoStep", flag(capabilities.might_return_early_from_do_step)),
        ("hasEventMode", flag(capabilities.has_event_mode)),
        ("providesIntermediateUpdate", flag(capabilities.provides_intermediate_update)),
        ("canReturnEarlyAfterIntermediateUpdate", flag(capabilities.can_return_early_after_intermediate_update)),
    ]);
    writeln!(w, "  <CoSimulation{co_simulation}/>").unwrap();
    if let Some(element) = element_text(text, "UnitDefinitions") {
        writeln!(w, "  {element}").unwrap();
    }
    let types = unit_types(variables);
    if !types.is_empty() {
        writeln!(w, "  <TypeDefinitions>").unwrap();
        for (name, unit, display_unit) in &types {
            let text =
                attributes(&[("name", Some(name)), ("unit", Some(unit)), ("displayUnit", display_unit.as_deref())]);
            writeln!(w, "    <Float64Type{text}/>").unwrap();
        }
        writeln!(w, "  </TypeDefinitions>").unwrap();
    }
    if let Some(element) = element_text(text, "LogCategories") {
        writeln!(w, "  {element}").unwrap();
    }
    if let Some(element) = empty_element_text(text, "DefaultExperiment") {
        writeln!(w, "  {element}").unwrap();
    }
    writeln!(w, "  <ModelVariables>").unwrap();
    writeln!(
        w,
        "    <Float64 name=\"time\" valueReference=\"{TIME_VR}\" description=\"simulation time\" causality=\"independent\" \
         variability=\"continuous\"/>"
    )
    .unwrap();
    for name in capabilities.intermediate_inputs {
        let marked = variables.iter().any(|v| v.name == *name && marks_intermediate_update(v, capabilities));
        if !marked {
            return Err(format!("intermediate input `{name}` is no continuous Real input"));
        }
    }
    for v in variables {
        w.push_str(&variable(v, variables, capabilities)?);
    }
    // FMI 3.0 makes the event indicators variables: the layer's, after `time`.
    let indicators = md.number_of_event_indicators.unwrap_or(0);
    for i in 0..indicators {
        writeln!(
            w,
            "    <Float64 name=\"eventIndicator[{}]\" valueReference=\"{}\" description=\"Model Exchange event \
             indicator {}\" causality=\"local\" variability=\"continuous\"/>",
            i + 1,
            event_indicator_vr(i),
            i + 1
        )
        .unwrap();
    }
    writeln!(w, "  </ModelVariables>").unwrap();
    writeln!(w, "  <ModelStructure>").unwrap();
    for vr in listed(&md, &md.model_structure.outputs) {
        writeln!(w, "    <Output valueReference=\"{vr}\"/>").unwrap();
    }
    for vr in listed(&md, &md.model_structure.derivatives) {
        writeln!(w, "    <ContinuousStateDerivative valueReference=\"{vr}\"/>").unwrap();
    }
    for vr in listed(&md, &md.model_structure.initial_unknowns) {
        writeln!(w, "    <InitialUnknown valueReference=\"{vr}\"/>").unwrap();
    }
    for i in 0..indicators {
        writeln!(w, "    <EventIndicator valueReference=\"{}\"/>", event_indicator_vr(i)).unwrap();
    }
    writeln!(w, "  </ModelStructure>").unwrap();
    writeln!(w, "</fmiModelDescription>").unwrap();
    Ok(out)
}

/// For a build.rs: writes OUT_DIR/modelDescription3.xml from the FMI 2.0 description `xml`
/// (relative to the package's manifest directory) and OUT_DIR/fmi3_description.rs with
/// `FMI3_MODEL_DESCRIPTION` (that XML) and `FMI3_CAPABILITIES`; fails the build with the reason.
pub fn model_description(xml: impl AsRef<std::path::Path>, capabilities: Fmi3Capabilities) {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    let xml_path = manifest.join(xml);
    println!("cargo:rerun-if-changed={}", xml_path.display());
    let fail = |msg: String| -> ! {
        eprintln!("error: {}: {msg}", xml_path.display());
        std::process::exit(1);
    };
    let text = std::fs::read_to_string(&xml_path).unwrap_or_else(|e| fail(format!("cannot read: {e}")));
    let fmi3 = from_fmi2(&text, &capabilities).unwrap_or_else(|e| fail(e));
    let out_dir = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    let xml_out = out_dir.join("modelDescription3.xml");
    std::fs::write(&xml_out, fmi3).unwrap_or_else(|e| fail(format!("cannot write {}: {e}", xml_out.display())));
    let Fmi3Capabilities {
        might_return_early_from_do_step,
        has_event_mode,
        provides_intermediate_update,
        can_return_early_after_intermediate_update,
        intermediate_inputs,
        intermediate_input_smoothness,
    } = capabilities;
    let code = format!(
        "// Generated by fmi_export::fmi3::build; do not edit.\n\
         pub const FMI3_MODEL_DESCRIPTION: &str = include_str!({xml_out:?});\n\
         pub const FMI3_CAPABILITIES: ::fmi_export::model::Fmi3Capabilities = ::fmi_export::model::Fmi3Capabilities {{ \
         might_return_early_from_do_step: {might_return_early_from_do_step}, has_event_mode: {has_event_mode}, \
         provides_intermediate_update: {provides_intermediate_update}, \
         can_return_early_after_intermediate_update: {can_return_early_after_intermediate_update}, \
         intermediate_inputs: &{intermediate_inputs:?}, \
         intermediate_input_smoothness: {intermediate_input_smoothness} }};\n"
    );
    let rs = out_dir.join("fmi3_description.rs");
    std::fs::write(&rs, code).unwrap_or_else(|e| fail(format!("cannot write {}: {e}", rs.display())));
}
