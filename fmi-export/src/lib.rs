//! The FMI layer shared by every FMU of the workspace: one wrapper, many models.
//!
//! A model implements [`model::Model`] (variables by value reference, validation, stepping,
//! state bytes, the Model Exchange hooks); its build.rs generates the variable table from its
//! modelDescription.xml with `build` (feature `build`); [`export_fmu!`] emits the C symbols
//! of the interfaces it serves; [`package`] zips the library and the XML into the .fmu;
//! [`system`] writes systems of FMUs (an SSP package, an OSP system structure).
//!
//! Inside: [`phases`] (the state machines of the four interfaces as data), [`fmi2`] (the
//! FMI 2.0 C types and the Co-Simulation and Model Exchange functions over any model),
//! [`fmi3`] (the same for FMI 3.0, with early return, Event Mode and the intermediate update),
//! [`args`] (pointer checks, the guard of every call, the FMU-state functions' bodies), [`log`],
//! [`state`] (the versioned, CRC-32-checked state envelope, written with `state_bytes`),
//! [`shared`] (what the FMI 2.0 and 3.0 instances share), [`variables`] (the generated table's
//! types).

pub mod args;
#[cfg(feature = "build")]
pub mod build;
pub mod crc32;
mod export;
pub mod fmi2;
pub mod fmi3;
pub mod fmu_state;
pub mod guard;
pub mod log;
pub mod model;
pub mod package;
pub mod phases;
pub mod shared;
pub mod state;
pub mod status;
pub mod system;
pub mod variables;
