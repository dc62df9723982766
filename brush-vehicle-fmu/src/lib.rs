//! BrushVehicle as an FMI 2.0 Co-Simulation FMU: the second quarter vehicle of
//! `brake_corner::vehicle` (a brush tire and another mass, docs/model.md §8) on the
//! `fmi_export` layer, a partner that holds its input over a communication step. Its adapter
//! and variable bindings are QuarterVehicle's (vehicle-fmu/src), compiled here against this
//! FMU's own variable table (build.rs, from modelDescription.xml) and parameter set [`Spec`]:
//! one adapter serves both vehicles, and each library exports its own fmi2 symbols.
// The crate is named after the FMU's modelIdentifier, which the standard fixes as the file name.
#![allow(non_snake_case)]

#[path = "../../vehicle-fmu/src/variables.rs"]
pub mod variables;
#[path = "../../vehicle-fmu/src/vehicle.rs"]
pub mod vehicle;

use fmi_export::package::{Fmu, Platform};

/// The vehicle this FMU simulates: its parameters name its tire.
pub type Spec = brake_corner::vehicle::BrushVehicleParams;

fmi_export::export_fmu!(crate::vehicle::Vehicle, [Fmi2CoSimulation]);

/// What goes into BrushVehicle.fmu: the model description this library was built from.
pub const FMU: Fmu<'static> = Fmu {
    model_identifier: variables::MODEL_IDENTIFIER,
    model_description: include_str!("../modelDescription.xml"),
    platforms: &[Platform::Fmi2Linux64],
};
