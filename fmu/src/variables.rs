//! The variable table that build.rs generates from modelDescription.xml (through
//! `fmi_export::build`), and what each variable is bound to in the engine. The bindings are
//! computed by const evaluation, so an input, output or calculated parameter that the engine
//! does not know fails the build.

use brake_corner::model::{Derived, InputSlot, Inputs, ParamId, ParamKind, PARAMETERS};
use brake_corner::sim::OUTPUT_NAMES;
use fmi_export::model::Rejection;
use fmi_export::variables::{position, same, Causality, Variable};

/// Where a variable's value lives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Binding {
    Input(InputSlot),
    /// A parameter of `Params`: its row of the engine's parameter table, found while compiling.
    Parameter(ParamId),
    /// `input_extrapolation`: how the adapter holds the inputs over a step (not the engine's).
    Extrapolation,
    /// `coupling`: the corner's side of a vehicle co-simulation (`crate::coupling`).
    Coupling,
    /// `omega2_pred`: the flange speed the coupling sends.
    FlangeSpeed,
    /// A field of `Derived`, under the variable's name (one of `Derived::NAMES`).
    Calculated,
    /// An index into `brake_corner::sim::OUTPUT_NAMES` and `Outputs::values()`.
    Output(usize),
    /// One of the step outputs (`crate::step_outputs`).
    Step(StepSlot),
    /// Model Exchange: the derivative of the state component (`brake_corner::model::State`).
    Derivative(usize),
}

/// The derivative variables, in the order of the engine's state [θ1, δ, ω1, ω2].
const DERIVATIVE_NAMES: [&str; 4] = ["der(theta1)", "der(delta)", "der(omega1)", "der(omega2)"];

const fn derivative_index(name: &str) -> usize {
    match position(&DERIVATIVE_NAMES, name) {
        Some(i) => i,
        None => panic!("modelDescription.xml declares a local variable that is not a derivative of the state"),
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepSlot {
    TNormMax,
    TNormMin,
    Impacts,
    ContactPositive,
    Free,
}

const STEP_NAMES: [(&str, StepSlot); 5] = [
    ("T_norm_max", StepSlot::TNormMax),
    ("T_norm_min", StepSlot::TNormMin),
    ("impacts_step", StepSlot::Impacts),
    ("contact_pos_step", StepSlot::ContactPositive),
    ("free_step", StepSlot::Free),
];

/// The step output of that name, if it is one.
const fn step_slot(name: &str) -> Option<StepSlot> {
    let mut i = 0;
    while i < STEP_NAMES.len() {
        if same(STEP_NAMES[i].0, name) {
            return Some(STEP_NAMES[i].1);
        }
        i += 1;
    }
    None
}

const fn output_index(name: &str) -> usize {
    match position(OUTPUT_NAMES, name) {
        Some(i) => i,
        None => panic!("modelDescription.xml declares an output that is not in brake_corner::sim::OUTPUT_NAMES"),
    }
}

/// The row of the engine's parameter table (`brake_corner::model::PARAMETERS`) of a variable's name.
const fn table_row(name: &str, what: &str) -> ParamId {
    let mut i = 0;
    while i < PARAMETERS.len() {
        if same(PARAMETERS[i].name, name) {
            match ParamId::at(i) {
                Some(id) => return id,
                None => unreachable!(),
            }
        }
        i += 1;
    }
    panic!("{}", what)
}

const fn input_slot(name: &str) -> InputSlot {
    let id = table_row(name, "modelDescription.xml declares an input that is not in brake_corner::model::PARAMETERS");
    match id.input_slot() {
        Some(slot) => slot,
        None => panic!("modelDescription.xml declares an input that is a parameter of the engine"),
    }
}

const fn parameter(name: &str) -> Binding {
    let id =
        table_row(name, "modelDescription.xml declares a parameter that is not in brake_corner::model::PARAMETERS");
    match id.kind() {
        ParamKind::Input => panic!("modelDescription.xml declares a parameter that is an input of the engine"),
        _ => Binding::Parameter(id),
    }
}

/// The name of a calculated parameter, checked against `Derived::NAMES` while compiling.
const fn derived(name: &str) -> Binding {
    match position(&Derived::NAMES, name) {
        Some(_) => Binding::Calculated,
        None => panic!(
            "modelDescription.xml declares a calculatedParameter that brake_corner::model::Derived does not have"
        ),
    }
}

include!(concat!(env!("OUT_DIR"), "/model_description.rs"));

const fn binding_of(v: &Variable) -> Binding {
    match v.causality {
        Causality::Input => Binding::Input(input_slot(v.name)),
        Causality::Parameter if same(v.name, "input_extrapolation") => Binding::Extrapolation,
        Causality::Parameter if same(v.name, "coupling") => Binding::Coupling,
        Causality::Parameter => parameter(v.name),
        Causality::CalculatedParameter => derived(v.name),
        Causality::Output if same(v.name, "omega2_pred") => Binding::FlangeSpeed,
        Causality::Output => match step_slot(v.name) {
            Some(slot) => Binding::Step(slot),
            None => Binding::Output(output_index(v.name)),
        },
        Causality::Local => Binding::Derivative(derivative_index(v.name)),
    }
}

/// The binding of each row of `VARIABLES`.
pub const BINDINGS: [Binding; VARIABLES.len()] = {
    let mut bindings = [Binding::Extrapolation; VARIABLES.len()];
    let mut i = 0;
    while i < VARIABLES.len() {
        bindings[i] = binding_of(&VARIABLES[i]);
        i += 1;
    }
    bindings
};

impl StepSlot {
    pub fn get(self, step: &crate::step_outputs::StepOutputs) -> f64 {
        match self {
            StepSlot::TNormMax => step.t_norm_max,
            StepSlot::TNormMin => step.t_norm_min,
            StepSlot::Impacts => step.impacts as f64,
            StepSlot::ContactPositive => f64::from(u8::from(step.contact_positive)),
            StepSlot::Free => f64::from(u8::from(step.free)),
        }
    }
}

/// The variable with value reference `vr` and its binding.
pub fn by_vr(vr: u32) -> Result<(&'static Variable, Binding), Rejection> {
    let row = ROW_OF_VR.get(vr as usize).map(|&row| row as usize).filter(|&row| row < VARIABLES.len());
    row.map(|row| (&VARIABLES[row], BINDINGS[row])).ok_or_else(|| format!("unknown value reference {vr}"))
}

/// The input slots in table order (the order of the inputs in an FMU state).
pub fn input_slots() -> impl Iterator<Item = InputSlot> {
    BINDINGS.iter().filter_map(|b| match b {
        Binding::Input(slot) => Some(*slot),
        _ => None,
    })
}

/// The inputs at their start values.
pub fn start_inputs() -> Inputs {
    let mut inputs = Inputs { p_r: 0.0, t_ext: 0.0 };
    for (v, binding) in VARIABLES.iter().zip(BINDINGS) {
        if let (Binding::Input(slot), Some(start)) = (binding, v.start) {
            slot.set(&mut inputs, start);
        }
    }
    inputs
}

#[cfg(test)]
mod tests {
    use super::*;
    use brake_corner::model::Params;
    use brake_corner::sim::SolverOptions;
    use fmi_export::variables::Kind;

    fn of(causality: Causality) -> impl Iterator<Item = &'static Variable> {
        VARIABLES.iter().filter(move |v| v.causality == causality)
    }

    /// The variables bound one way.
    fn bound(wanted: fn(&Binding) -> bool) -> impl Iterator<Item = &'static Variable> {
        VARIABLES.iter().zip(BINDINGS).filter(move |(_, b)| wanted(b)).map(|(v, _)| v)
    }

    #[test]
    fn every_row_of_the_parameter_table_is_a_variable_with_its_unit_and_description() {
        for (v, binding) in VARIABLES.iter().zip(BINDINGS) {
            let id = match binding {
                Binding::Parameter(id) => id,
                Binding::Input(_) => ParamId::of(v.name).unwrap(),
                _ => continue,
            };
            let row = id.spec();
            assert_eq!(row.name, v.name, "`{}` is bound to its own row", v.name);
            assert_eq!(row.unit, v.unit, "unit of `{}`: table, XML", v.name);
            assert_eq!(row.doc, v.description, "description of `{}`: table, XML", v.name);
            let kind = if row.kind == ParamKind::ClearanceCode { Kind::Integer } else { Kind::Real };
            assert_eq!(v.kind, kind, "type of `{}`", v.name);
            let mut p = Params::paper();
            if let Binding::Parameter(id) = binding {
                let value = p.value(id).unwrap();
                p.set_value(id, value).unwrap_or_else(|e| panic!("the engine does not accept `{}`: {e}", v.name));
            }
        }
        for row in PARAMETERS {
            assert!(VARIABLES.iter().any(|v| v.name == row.name), "table row `{}` is not in the XML", row.name);
        }
    }

    #[test]
    fn start_values_are_the_engines_paper_values() {
        let paper = Params::paper();
        for (v, binding) in VARIABLES.iter().zip(BINDINGS) {
            let Binding::Parameter(id) = binding else { continue };
            let engine = paper.value(id).unwrap();
            // Bit-identical: the XML carries shortest round-trip numbers of the engine's values.
            assert_eq!(
                v.start.map(f64::to_bits),
                Some(engine.to_bits()),
                "start of `{}`: XML {:?}, engine {engine:?}",
                v.name,
                v.start
            );
        }
        let inputs = start_inputs();
        assert_eq!(inputs.p_r, paper.p_nom, "p_r starts at the nominal pressure");
        assert_eq!(inputs.t_ext, 0.0);
    }

    #[test]
    fn every_output_is_declared_once_with_the_engines_type() {
        let outputs: Vec<&str> = bound(|b| matches!(b, Binding::Output(_))).map(|v| v.name).collect();
        assert_eq!(outputs, OUTPUT_NAMES, "outputs in the order of brake_corner::sim::OUTPUT_NAMES");
        let steps: Vec<&str> = bound(|b| matches!(b, Binding::Step(_))).map(|v| v.name).collect();
        assert_eq!(steps, STEP_NAMES.map(|(name, _)| name), "every step output, in order");
        for v in of(Causality::Output) {
            let expected = match v.name {
                "contact" | "events" | "impacts_step" => Kind::Integer,
                "stuck" | "contact_pos_step" | "free_step" => Kind::Boolean,
                _ => Kind::Real,
            };
            assert_eq!(v.kind, expected, "type of `{}`", v.name);
        }
        let derivatives: Vec<&str> = of(Causality::Local).map(|v| v.name).collect();
        assert_eq!(derivatives, DERIVATIVE_NAMES, "the derivatives of the whole state, in the engine's order");
        let calculated: Vec<&str> = of(Causality::CalculatedParameter).map(|v| v.name).collect();
        assert_eq!(calculated, Derived::NAMES, "every derived quantity is exposed, in the order of Derived::NAMES");
    }

    #[test]
    fn default_experiment_is_the_paper_stop_at_the_engines_tolerance() {
        assert_eq!(DEFAULT_STOP_TIME, Some(21.0));
        assert_eq!(DEFAULT_STEP_SIZE, Some(2f64.powi(-11)));
        assert_eq!(DEFAULT_TOLERANCE, Some(SolverOptions::default().rtol));
        assert_eq!(MODEL_IDENTIFIER, "BrakeCorner");
    }

    #[test]
    fn value_references_map_back_to_their_rows() {
        for v in &VARIABLES {
            assert_eq!(by_vr(v.vr).map(|(w, _)| w.name), Ok(v.name));
        }
        assert!(by_vr(u32::MAX).is_err());
        assert!(by_vr(3).is_err(), "a gap in the value references is unknown");
        assert_eq!(DESCRIPTION.by_vr(3).map(|v| v.name), None, "the layer's lookup agrees");
    }
}
