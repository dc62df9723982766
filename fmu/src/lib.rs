//! BrakeCorner as an FMI 2.0 Co-Simulation FMU: the C ABI over `brake_corner::sim::Simulation`
//! and the packager that zips it with modelDescription.xml into `BrakeCorner.fmu`.
//!
//! Layers, outermost first: [`ffi`] (raw pointers, panics, the importer's logger),
//! [`instance`] (the FMI state machine in safe Rust), [`variables`] (the table that build.rs
//! generates from modelDescription.xml), [`state`] (portable FMU state bytes). Physics lives in
//! the engine only. There is no global mutable state: every instance owns all it uses.
// The crate is named after the FMU's modelIdentifier, which the standard fixes as the file name.
#![allow(non_snake_case)]

pub mod crc32;
pub mod ffi;
pub mod instance;
pub mod package;
pub mod state;
pub mod variables;
