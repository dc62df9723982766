//! The variable table that build.rs generates from modelDescription.xml (through
//! `fmi_export::build`), and what each variable is bound to in the engine. The bindings are
//! computed by const evaluation, so an input, output or calculated parameter that the engine
//! does not know fails the build.

use brake_corner::model::{Derived, Inputs};
use brake_corner::sim::OUTPUT_NAMES;
use fmi_export::model::Rejection;
use fmi_export::variables::{position, same, Causality, Variable};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputSlot {
    Pressure,
    ExternalTorque,
}

/// Where a variable's value lives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Binding {
    Input(InputSlot),
    /// A parameter of `Params`, under the variable's name.
    Parameter,
    /// `input_extrapolation`: how the adapter holds the inputs over a step (not the engine's).
    Extrapolation,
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

const fn input_slot(name: &str) -> InputSlot {
    if same(name, "p_r") {
        InputSlot::Pressure
    } else if same(name, "T_ext") {
        InputSlot::ExternalTorque
    } else {
        panic!("modelDescription.xml declares an input that brake_corner::model::Inputs does not have")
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
        Causality::Parameter => Binding::Parameter,
        Causality::CalculatedParameter => derived(v.name),
        Causality::Output => match step_slot(v.name) {
            Some(slot) => Binding::Step(slot),
            None => Binding::Output(output_index(v.name)),
        },
        Causality::Local => Binding::Derivative(derivative_index(v.name)),
    }
}

/// The binding of each row of `VARIABLES`.
pub const BINDINGS: [Binding; VARIABLES.len()] = {
    let mut bindings = [Binding::Parameter; VARIABLES.len()];
    let mut i = 0;
    while i < VARIABLES.len() {
        bindings[i] = binding_of(&VARIABLES[i]);
        i += 1;
    }
    bindings
};

impl InputSlot {
    pub fn get(self, inputs: &Inputs) -> f64 {
        match self {
            InputSlot::Pressure => inputs.p_r,
            InputSlot::ExternalTorque => inputs.t_ext,
        }
    }
    pub fn set(self, inputs: &mut Inputs, value: f64) {
        match self {
            InputSlot::Pressure => inputs.p_r = value,
            InputSlot::ExternalTorque => inputs.t_ext = value,
        }
    }
}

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

    /// The parameters bound to `Params` (the adapter's own are not the engine's).
    fn engine_parameters() -> impl Iterator<Item = &'static Variable> {
        bound(|b| *b == Binding::Parameter)
    }

    #[test]
    fn every_parameter_is_an_engine_parameter_and_every_engine_parameter_is_exposed() {
        let engine: Vec<String> = Params::names();
        for v in engine_parameters() {
            let mut p = Params::paper();
            let value = p.get(v.name).unwrap_or_else(|| panic!("`{}` is not a parameter of the engine", v.name));
            p.set(v.name, value).unwrap_or_else(|e| panic!("the engine does not accept `{}`: {e}", v.name));
        }
        for name in &engine {
            assert!(engine_parameters().any(|v| v.name == name), "engine parameter `{name}` is not in the XML");
        }
    }

    #[test]
    fn start_values_are_the_engines_paper_values() {
        let paper = Params::paper();
        for v in engine_parameters() {
            let engine = paper.get(v.name).unwrap();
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
