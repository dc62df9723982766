//! The build.rs helper of every FMU (feature `build`): reads the FMU's modelDescription.xml
//! (the single source of truth for its variables) and generates the variable table
//! `model_description.rs` into OUT_DIR, which the FMU includes:
//!
//! ```ignore
//! // build.rs
//! fn main() {
//!     fmi_export::build::variable_table("modelDescription.xml");
//! }
//! // src/lib.rs
//! include!(concat!(env!("OUT_DIR"), "/model_description.rs"));
//! ```
//!
//! The generated file defines `GUID`, `MODEL_IDENTIFIER`, `LOG_CATEGORIES`, `DEFAULT_*`,
//! `VARIABLES`, `ROW_OF_VR` and `DESCRIPTION` (a [`crate::variables::Description`]).
//! Whatever the table cannot express consistently fails the build here: a duplicate name or
//! value reference, a type or causality the layer does not implement, a missing or superfluous
//! start value, a ModelStructure that does not list exactly the outputs and initial unknowns.
//! Whether the model knows each name is for the model to check (by const evaluation over
//! `VARIABLES`, or in its tests).

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Deserialize;

#[derive(Deserialize)]
pub(crate) struct ModelDescription {
    #[serde(rename = "@fmiVersion")]
    pub(crate) fmi_version: String,
    #[serde(rename = "@guid")]
    pub(crate) guid: String,
    #[serde(rename = "@modelName")]
    pub(crate) model_name: String,
    #[serde(rename = "@description")]
    pub(crate) description: Option<String>,
    #[serde(rename = "@author")]
    pub(crate) author: Option<String>,
    #[serde(rename = "@version")]
    pub(crate) version: Option<String>,
    #[serde(rename = "@copyright")]
    pub(crate) copyright: Option<String>,
    #[serde(rename = "@license")]
    pub(crate) license: Option<String>,
    #[serde(rename = "@variableNamingConvention")]
    pub(crate) variable_naming_convention: Option<String>,
    #[serde(rename = "@numberOfEventIndicators")]
    pub(crate) number_of_event_indicators: Option<usize>,
    #[serde(rename = "CoSimulation")]
    pub(crate) co_simulation: Option<CoSimulation>,
    #[serde(rename = "ModelExchange")]
    pub(crate) model_exchange: Option<CoSimulation>,
    #[serde(rename = "LogCategories")]
    log_categories: Option<LogCategories>,
    #[serde(rename = "DefaultExperiment")]
    pub(crate) default_experiment: Option<DefaultExperiment>,
    #[serde(rename = "ModelVariables")]
    pub(crate) model_variables: ModelVariables,
    #[serde(rename = "ModelStructure")]
    pub(crate) model_structure: ModelStructure,
}

/// `<CoSimulation>` or `<ModelExchange>`: the layer needs the identifier of either, and the
/// FMI 3.0 generator the order of output derivatives the model provides (both versions call
/// the same `Model::get_output_derivatives`).
#[derive(Deserialize)]
pub(crate) struct CoSimulation {
    #[serde(rename = "@modelIdentifier")]
    pub(crate) model_identifier: String,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    pub(crate) max_output_derivative_order: Option<u32>,
}

#[derive(Deserialize)]
struct LogCategories {
    #[serde(rename = "Category", default)]
    categories: Vec<Category>,
}

#[derive(Deserialize)]
struct Category {
    #[serde(rename = "@name")]
    name: String,
}

#[derive(Deserialize)]
pub(crate) struct DefaultExperiment {
    #[serde(rename = "@stopTime")]
    pub(crate) stop_time: Option<f64>,
    #[serde(rename = "@tolerance")]
    pub(crate) tolerance: Option<f64>,
    #[serde(rename = "@stepSize")]
    pub(crate) step_size: Option<f64>,
}

#[derive(Deserialize)]
pub(crate) struct ModelVariables {
    #[serde(rename = "ScalarVariable", default)]
    pub(crate) variables: Vec<ScalarVariable>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ScalarVariable {
    #[serde(rename = "@name")]
    pub(crate) name: String,
    #[serde(rename = "@valueReference")]
    pub(crate) value_reference: u32,
    #[serde(rename = "@description")]
    pub(crate) description: Option<String>,
    #[serde(rename = "@causality")]
    pub(crate) causality: Option<String>,
    #[serde(rename = "@variability")]
    pub(crate) variability: Option<String>,
    #[serde(rename = "@initial")]
    pub(crate) initial: Option<String>,
    #[serde(rename = "Real")]
    pub(crate) real: Option<TypeAttributes>,
    #[serde(rename = "Integer")]
    pub(crate) integer: Option<TypeAttributes>,
    #[serde(rename = "Boolean")]
    pub(crate) boolean: Option<TypeAttributes>,
    #[serde(rename = "String")]
    pub(crate) string: Option<TypeAttributes>,
    #[serde(rename = "Enumeration")]
    pub(crate) enumeration: Option<TypeAttributes>,
}

/// The attributes of a type element (FMI 3.0 makes them attributes of the variable).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TypeAttributes {
    #[serde(rename = "@start")]
    pub(crate) start: Option<String>,
    #[serde(rename = "@declaredType")]
    pub(crate) declared_type: Option<String>,
    #[serde(rename = "@quantity")]
    pub(crate) quantity: Option<String>,
    #[serde(rename = "@unit")]
    pub(crate) unit: Option<String>,
    #[serde(rename = "@displayUnit")]
    pub(crate) display_unit: Option<String>,
    #[serde(rename = "@relativeQuantity")]
    pub(crate) relative_quantity: Option<String>,
    #[serde(rename = "@min")]
    pub(crate) min: Option<String>,
    #[serde(rename = "@max")]
    pub(crate) max: Option<String>,
    #[serde(rename = "@nominal")]
    pub(crate) nominal: Option<String>,
    #[serde(rename = "@unbounded")]
    pub(crate) unbounded: Option<String>,
    /// The 1-based index of the state this Real variable is the derivative of.
    #[serde(rename = "@derivative")]
    pub(crate) derivative: Option<usize>,
}

#[derive(Deserialize)]
pub(crate) struct ModelStructure {
    #[serde(rename = "Outputs")]
    pub(crate) outputs: Option<UnknownList>,
    #[serde(rename = "Derivatives")]
    pub(crate) derivatives: Option<UnknownList>,
    #[serde(rename = "InitialUnknowns")]
    pub(crate) initial_unknowns: Option<UnknownList>,
}

#[derive(Deserialize)]
pub(crate) struct UnknownList {
    #[serde(rename = "Unknown", default)]
    pub(crate) unknowns: Vec<Unknown>,
}

#[derive(Deserialize)]
pub(crate) struct Unknown {
    #[serde(rename = "@index")]
    pub(crate) index: usize,
    /// Space-separated 1-based indices (absent: depends on everything).
    #[serde(rename = "@dependencies")]
    pub(crate) dependencies: Option<String>,
}

/// One row of the generated table, as Rust source.
struct Row {
    name: String,
    vr: u32,
    kind: &'static str,
    causality: &'static str,
    variability: &'static str,
    start: Option<f64>,
    /// The 1-based index of the state it is the derivative of.
    derivative: Option<usize>,
    unit: String,
    description: String,
}

fn kind_of(v: &ScalarVariable) -> Result<(&'static str, Option<&str>), String> {
    let declared = [
        ("Real", &v.real),
        ("Integer", &v.integer),
        ("Boolean", &v.boolean),
        ("String", &v.string),
        ("Enumeration", &v.enumeration),
    ];
    let present: Vec<_> = declared.iter().filter(|(_, t)| t.is_some()).collect();
    let [(kind, attrs)] = present.as_slice() else {
        return Err(format!("`{}` must have exactly one type element (has {})", v.name, present.len()));
    };
    let start = attrs.as_ref().and_then(|a| a.start.as_deref());
    match *kind {
        "Real" | "Integer" | "Boolean" => Ok((kind, start)),
        other => Err(format!("`{}` has type {other}, which this FMU does not implement", v.name)),
    }
}

fn parse_start(name: &str, kind: &str, text: &str) -> Result<f64, String> {
    let bad = || format!("`{name}`: start \"{text}\" is not a valid {kind}");
    match kind {
        "Real" => {
            text.trim().parse::<f64>().map_err(|_| bad()).and_then(|v| v.is_finite().then_some(v).ok_or_else(bad))
        }
        "Integer" => text.trim().parse::<i32>().map(f64::from).map_err(|_| bad()),
        "Boolean" => match text.trim() {
            "true" | "1" => Ok(1.0),
            "false" | "0" => Ok(0.0),
            _ => Err(bad()),
        },
        _ => Err(bad()),
    }
}

fn row(v: &ScalarVariable) -> Result<Row, String> {
    let (kind, start_text) = kind_of(v)?;
    let derivative = v.real.as_ref().and_then(|r| r.derivative);
    let causality = v.causality.as_deref().unwrap_or("local");
    let variability = v.variability.as_deref().unwrap_or("continuous");
    let causality = match causality {
        "input" => "Input",
        "parameter" => "Parameter",
        "calculatedParameter" => "CalculatedParameter",
        "output" => "Output",
        "local" if derivative.is_some() => "Local",
        "local" => {
            return Err(format!(
                "`{}` has causality \"local\", which this FMU implements for state derivatives only",
                v.name
            ))
        }
        other => return Err(format!("`{}` has causality \"{other}\", which this FMU does not implement", v.name)),
    };
    let variability = match variability {
        "fixed" => "Fixed",
        "tunable" => "Tunable",
        "discrete" => "Discrete",
        "continuous" => "Continuous",
        other => return Err(format!("`{}` has variability \"{other}\", which this FMU does not implement", v.name)),
    };
    let start = start_text.map(|t| parse_start(&v.name, kind, t)).transpose()?;
    let needs_start = matches!(causality, "Input" | "Parameter");
    match (needs_start, start.is_some()) {
        (true, false) => return Err(format!("`{}` ({causality}) needs a start value", v.name)),
        (false, true) => {
            return Err(format!("`{}` ({causality}) is calculated and must not have a start value", v.name))
        }
        _ => {}
    }
    if causality == "Parameter" && v.initial.as_deref().is_some_and(|i| i != "exact") {
        return Err(format!("parameter `{}` must have initial=\"exact\"", v.name));
    }
    let unit = [&v.real, &v.integer, &v.boolean].into_iter().flatten().find_map(|t| t.unit.clone()).unwrap_or_default();
    let description = v.description.clone().unwrap_or_default();
    Ok(Row {
        name: v.name.clone(),
        vr: v.value_reference,
        kind,
        causality,
        variability,
        start,
        derivative,
        unit,
        description,
    })
}

fn check_structure(md: &ModelDescription, rows: &[Row]) -> Result<(), String> {
    let indices = |list: &Option<UnknownList>| -> Vec<usize> {
        list.as_ref().map(|l| l.unknowns.iter().map(|u| u.index).collect()).unwrap_or_default()
    };
    // ScalarVariable indices are 1-based; the lists are ordered by index.
    let indices_where =
        |wanted: fn(&Row) -> bool| -> Vec<usize> { (1..=rows.len()).filter(|&i| wanted(&rows[i - 1])).collect() };
    let expected_outputs = indices_where(|r| r.causality == "Output");
    let expected_derivatives = indices_where(|r| r.derivative.is_some());
    let expected_initial =
        indices_where(|r| matches!(r.causality, "Output" | "CalculatedParameter") || r.derivative.is_some());
    let s = &md.model_structure;
    if indices(&s.outputs) != expected_outputs {
        return Err(format!("ModelStructure/Outputs must be {expected_outputs:?} (the outputs in order)"));
    }
    if indices(&s.initial_unknowns) != expected_initial {
        return Err(format!(
            "ModelStructure/InitialUnknowns must be {expected_initial:?} (outputs, calculated parameters and \
             derivatives in order)"
        ));
    }
    if md.model_exchange.is_none() && !expected_derivatives.is_empty() {
        return Err("state derivatives without <ModelExchange>: a Co-Simulation FMU exposes no states".into());
    }
    if indices(&s.derivatives) != expected_derivatives {
        return Err(format!("ModelStructure/Derivatives must be {expected_derivatives:?} (the derivatives in order)"));
    }
    let states: Vec<usize> = rows.iter().filter_map(|r| r.derivative).collect();
    for (&state, row) in states.iter().zip(rows.iter().filter(|r| r.derivative.is_some())) {
        match rows.get(state.wrapping_sub(1)) {
            Some(r) if r.kind == "Real" && r.variability == "Continuous" && r.causality == "Output" => {}
            _ => {
                return Err(format!("`{}`: derivative=\"{state}\" is not a continuous Real output (a state)", row.name))
            }
        }
    }
    // A derivative depends on states and inputs only (FMI 2.0 §2.2.8).
    for unknown in s.derivatives.iter().flat_map(|l| &l.unknowns) {
        for dependency in unknown.dependencies.iter().flat_map(|d| d.split_whitespace()) {
            let known = dependency.parse::<usize>().ok().filter(|&i| {
                states.contains(&i) || rows.get(i.wrapping_sub(1)).is_some_and(|r| r.causality == "Input")
            });
            if known.is_none() {
                return Err(format!(
                    "ModelStructure/Derivatives: dependency {dependency} of index {} is not a state or an input",
                    unknown.index
                ));
            }
        }
    }
    Ok(())
}

pub(crate) fn generate(md: &ModelDescription) -> Result<String, String> {
    if md.fmi_version != "2.0" {
        return Err(format!("fmiVersion is \"{}\", this FMU implements \"2.0\"", md.fmi_version));
    }
    let cs = md.co_simulation.as_ref().ok_or("the FMU must declare <CoSimulation>")?;
    if let Some(me) = &md.model_exchange {
        if me.model_identifier != cs.model_identifier {
            return Err("<ModelExchange> and <CoSimulation> must share the modelIdentifier (one library)".into());
        }
    }
    let rows: Vec<Row> = md.model_variables.variables.iter().map(row).collect::<Result<_, _>>()?;
    let mut names = BTreeSet::new();
    let mut by_vr = BTreeMap::new();
    for (i, r) in rows.iter().enumerate() {
        if !names.insert(r.name.as_str()) {
            return Err(format!("variable name `{}` appears twice", r.name));
        }
        if let Some(other) = by_vr.insert(r.vr, i) {
            return Err(format!("value reference {} is used by `{}` and `{}`", r.vr, rows[other].name, r.name));
        }
    }
    check_structure(md, &rows)?;
    let categories: Vec<&str> =
        md.log_categories.iter().flat_map(|c| c.categories.iter().map(|c| c.name.as_str())).collect();
    if categories.len() > 64 {
        return Err(format!("{} log categories: the layer keeps at most 64", categories.len()));
    }
    let experiment = md.default_experiment.as_ref().ok_or("the FMU must declare <DefaultExperiment>")?;

    let mut out = String::new();
    let w = &mut out;
    writeln!(w, "// Generated by fmi_export::build from modelDescription.xml; do not edit.").unwrap();
    writeln!(w, "pub const GUID: &str = {:?};", md.guid).unwrap();
    writeln!(w, "pub const MODEL_IDENTIFIER: &str = {:?};", cs.model_identifier).unwrap();
    writeln!(w, "pub const LOG_CATEGORIES: [&str; {}] = {:?};", categories.len(), categories).unwrap();
    writeln!(w, "pub const DEFAULT_STOP_TIME: Option<f64> = {:?};", experiment.stop_time).unwrap();
    writeln!(w, "pub const DEFAULT_STEP_SIZE: Option<f64> = {:?};", experiment.step_size).unwrap();
    writeln!(w, "pub const DEFAULT_TOLERANCE: Option<f64> = {:?};", experiment.tolerance).unwrap();
    let t = "::fmi_export::variables";
    // Start values are the XML's numbers, whatever constants they come close to.
    writeln!(w, "#[allow(clippy::approx_constant)]").unwrap();
    writeln!(w, "pub const VARIABLES: [{t}::Variable; {}] = [", rows.len()).unwrap();
    for r in &rows {
        writeln!(
            w,
            "    {t}::Variable {{ name: {:?}, vr: {}, kind: {t}::Kind::{}, causality: {t}::Causality::{}, variability: {t}::Variability::{}, start: {:?}, unit: {:?}, description: {:?} }},",
            r.name, r.vr, r.kind, r.causality, r.variability, r.start, r.unit, r.description
        )
        .unwrap();
    }
    writeln!(w, "];").unwrap();
    // A dense table from value reference to row: lookups in get/set are one index.
    let max_vr = rows.iter().map(|r| r.vr).max().unwrap_or(0) as usize;
    if max_vr > 4096 {
        return Err(format!("value references up to {max_vr}: keep them below 4096 (the lookup table is dense)"));
    }
    let mut slots = vec![u16::MAX; max_vr + 1];
    for (i, r) in rows.iter().enumerate() {
        slots[r.vr as usize] = i as u16;
    }
    writeln!(w, "pub const ROW_OF_VR: [u16; {}] = {:?};", slots.len(), slots).unwrap();
    writeln!(
        w,
        "pub static DESCRIPTION: {t}::Description = {t}::Description {{ guid: GUID, model_identifier: MODEL_IDENTIFIER, \
         log_categories: &LOG_CATEGORIES, default_stop_time: DEFAULT_STOP_TIME, default_step_size: DEFAULT_STEP_SIZE, \
         default_tolerance: DEFAULT_TOLERANCE, variables: &VARIABLES, row_of_vr: &ROW_OF_VR, \
         model_exchange: {}, continuous_states: {}, event_indicators: {} }};",
        md.model_exchange.is_some(),
        rows.iter().filter(|r| r.derivative.is_some()).count(),
        md.number_of_event_indicators.unwrap_or(0),
    )
    .unwrap();
    Ok(out)
}

/// For a build.rs: generates the variable table from `xml` (relative to the package's
/// manifest directory) into OUT_DIR/model_description.rs, or fails the build with the reason.
pub fn variable_table(xml: impl AsRef<Path>) {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    let xml_path = manifest.join(xml);
    println!("cargo:rerun-if-changed={}", xml_path.display());
    println!("cargo:rerun-if-changed=build.rs");
    // Thread-local destructors of a Rust cdylib can run after dlclose unmapped the code;
    // nodelete keeps the library mapped, so load/unload cycles cannot crash.
    println!("cargo:rustc-cdylib-link-arg=-Wl,-z,nodelete");

    let fail = |msg: String| -> ! {
        eprintln!("error: {}: {msg}", xml_path.display());
        std::process::exit(1);
    };
    let text = std::fs::read_to_string(&xml_path).unwrap_or_else(|e| fail(format!("cannot read: {e}")));
    let code = generate_from_text(&text).unwrap_or_else(|e| fail(e));
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR")).join("model_description.rs");
    std::fs::write(&out, code).unwrap_or_else(|e| fail(format!("cannot write {}: {e}", out.display())));
}

/// The generated Rust source for the model description `text`.
pub fn generate_from_text(text: &str) -> Result<String, String> {
    let md: ModelDescription = serde_xml_rs::from_str(text).map_err(|e| format!("cannot parse: {e}"))?;
    generate(&md)
}
