//! The variable table that build.rs generates from modelDescription.xml, and what each
//! variable is bound to in the vehicle. The bindings are computed by const evaluation, so an
//! input, output or parameter the vehicle does not have fails the build; a parameter is bound
//! to its row of the vehicle's parameter table (`VehicleSpec::PARAMETERS`), not to its name.

use brake_corner::vehicle::VehicleSpec;
use fmi_export::model::Rejection;
use fmi_export::variables::{same, Causality, Variable};

include!(concat!(env!("OUT_DIR"), "/model_description.rs"));

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Output {
    WheelTorque,
    Speed,
    Slip,
    Force,
    Distance,
}

/// Where a variable's value lives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Binding {
    /// The wheel speed ω_w.
    WheelSpeed,
    /// A parameter: its row in the vehicle's parameter table.
    Parameter(usize),
    /// `input_extrapolation`: how the adapter holds ω_w over a step.
    Extrapolation,
    Output(Output),
}

const fn output_of(name: &str) -> Output {
    let outputs = [
        ("T_wheel", Output::WheelTorque),
        ("v", Output::Speed),
        ("kappa", Output::Slip),
        ("Fx", Output::Force),
        ("x", Output::Distance),
    ];
    let mut i = 0;
    while i < outputs.len() {
        if same(outputs[i].0, name) {
            return outputs[i].1;
        }
        i += 1;
    }
    panic!("modelDescription.xml declares an output that brake_corner::vehicle::VehicleOutputs does not have")
}

/// The row of parameter `name` in the vehicle's table.
const fn parameter(name: &str) -> Binding {
    let table = <crate::Spec as VehicleSpec>::PARAMETERS;
    let mut i = 0;
    while i < table.len() {
        if same(table[i].name, name) {
            return Binding::Parameter(i);
        }
        i += 1;
    }
    panic!("modelDescription.xml declares a parameter that the vehicle's parameter table does not have")
}

const fn binding_of(v: &Variable) -> Binding {
    match v.causality {
        Causality::Input if same(v.name, "omega_w") => Binding::WheelSpeed,
        Causality::Parameter if same(v.name, "input_extrapolation") => Binding::Extrapolation,
        Causality::Parameter => parameter(v.name),
        Causality::Output => Binding::Output(output_of(v.name)),
        _ => panic!("modelDescription.xml declares an input or calculated parameter the vehicle does not have"),
    }
}

/// The binding of each row of `VARIABLES`.
pub const BINDINGS: [Binding; VARIABLES.len()] = {
    let mut bindings = [Binding::WheelSpeed; VARIABLES.len()];
    let mut i = 0;
    while i < VARIABLES.len() {
        bindings[i] = binding_of(&VARIABLES[i]);
        i += 1;
    }
    bindings
};

/// The variable with value reference `vr` and its binding.
pub fn by_vr(vr: u32) -> Result<(&'static Variable, Binding), Rejection> {
    let row = ROW_OF_VR.get(vr as usize).map(|&row| row as usize).filter(|&row| row < VARIABLES.len());
    row.map(|row| (&VARIABLES[row], BINDINGS[row])).ok_or_else(|| format!("unknown value reference {vr}"))
}

/// The start value of the variable bound to `binding` (inputs and parameters have one).
pub fn start_of(binding: Binding) -> f64 {
    let row = BINDINGS.iter().position(|&b| b == binding).expect("bound by a row");
    VARIABLES[row].start.expect("inputs and parameters have start values")
}

#[cfg(test)]
mod tests {
    use super::*;
    use brake_corner::sim::SolverOptions;
    use brake_corner::vehicle::VehicleSpec;

    fn parameters() -> impl Iterator<Item = &'static Variable> {
        VARIABLES.iter().zip(BINDINGS).filter(|(_, b)| matches!(b, Binding::Parameter(_))).map(|(v, _)| v)
    }

    #[test]
    fn the_parameters_are_the_vehicles_with_its_default_values() {
        let defaults = crate::Spec::default();
        for v in parameters() {
            let value = defaults.get(v.name).unwrap_or_else(|| panic!("`{}` is not a vehicle parameter", v.name));
            // Bit-identical: the XML carries shortest round-trip numbers of the library's values.
            assert_eq!(
                v.start.map(f64::to_bits),
                Some(value.to_bits()),
                "start of `{}`: XML {:?}, library {value:?}",
                v.name,
                v.start
            );
        }
        for name in crate::Spec::names() {
            assert!(parameters().any(|v| v.name == name), "vehicle parameter `{name}` is not in the XML");
        }
        for (v, binding) in VARIABLES.iter().zip(BINDINGS) {
            if let Binding::Parameter(row) = binding {
                assert_eq!(crate::Spec::PARAMETERS[row].name, v.name, "the row bound to `{}`", v.name);
            }
        }
        assert_eq!(start_of(Binding::Extrapolation), 0.0, "input extrapolation is off by default");
    }

    #[test]
    fn the_wheel_speed_starts_at_free_rolling() {
        let p = crate::Spec::default().common();
        let free_rolling = p.v0 / p.r_w;
        assert!((start_of(Binding::WheelSpeed) - free_rolling).abs() < 1e-12 * free_rolling);
    }

    #[test]
    fn default_experiment_and_identity() {
        assert_eq!(DEFAULT_STOP_TIME, Some(21.0));
        assert_eq!(DEFAULT_STEP_SIZE, Some(2f64.powi(-11)));
        assert_eq!(DEFAULT_TOLERANCE, Some(SolverOptions::default().rtol));
        assert_eq!(MODEL_IDENTIFIER, env!("CARGO_CRATE_NAME"));
        for v in &VARIABLES {
            assert_eq!(by_vr(v.vr).map(|(w, _)| w.name), Ok(v.name));
        }
        assert!(by_vr(1).is_err(), "a gap in the value references is unknown");
    }
}
