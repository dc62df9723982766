//! QuarterVehicle as an FMI 2.0 Co-Simulation FMU: the quarter vehicle of
//! `brake_corner::vehicle` (docs/model.md §8) on the `fmi_export` layer, the partner the corner
//! brakes in a vehicle co-simulation. [`vehicle`] adapts `QuarterVehicle` to the layer's model
//! trait, [`variables`] binds the table that build.rs generates from modelDescription.xml, and
//! `export_fmu!` emits the C symbols (module `fmi2`). Physics lives in the library only; FMI
//! lives in the layer only.
// The crate is named after the FMU's modelIdentifier, which the standard fixes as the file name.
#![allow(non_snake_case)]

pub mod variables;
pub mod vehicle;

use fmi_export::package::{Fmu, Platform};

/// The vehicle this FMU simulates: its parameters name its tire (brush-vehicle-fmu compiles the
/// same adapter with its own).
pub type Spec = brake_corner::vehicle::VehicleParams;

fmi_export::export_fmu!(crate::vehicle::Vehicle, [Fmi2CoSimulation]);

/// What goes into QuarterVehicle.fmu: the model description this library was built from.
pub const FMU: Fmu<'static> = Fmu {
    model_identifier: variables::MODEL_IDENTIFIER,
    model_description: include_str!("../modelDescription.xml"),
    platforms: &[Platform::Fmi2Linux64],
};
