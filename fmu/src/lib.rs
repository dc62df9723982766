//! BrakeCorner as an FMI 2.0 Co-Simulation FMU: the corner's thin package on the `fmi_export`
//! layer. [`corner`] adapts `brake_corner::sim::Simulation` to the layer's model trait,
//! [`variables`] binds the table that build.rs generates from modelDescription.xml to the
//! engine, and `export_fmu!` emits the C symbols (module `fmi2`). Physics lives in the engine
//! only; FMI lives in the layer only. There is no global mutable state: every instance owns all
//! it uses.
// The crate is named after the FMU's modelIdentifier, which the standard fixes as the file name.
#![allow(non_snake_case)]

pub mod corner;
pub mod step_outputs;
pub mod variables;

use fmi_export::package::{Fmu, Platform};

fmi_export::export_fmu!(crate::corner::Corner, [Fmi2CoSimulation]);

/// What goes into BrakeCorner.fmu: the model description this library was built from.
pub const FMU: Fmu<'static> = Fmu {
    model_identifier: variables::MODEL_IDENTIFIER,
    model_description: include_str!("../../modelDescription.xml"),
    platforms: &[Platform::Fmi2Linux64],
};
