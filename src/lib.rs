//! BrakeCorner: the brake-corner judder model of Sen, Dreyer & Singh (J. Sound Vib. 2012).
//!
//! Physics (`model`), the event-exact integrator (`solver`) and the one stepping engine
//! (`sim::Simulation`) live here; the FMU (`fmu/`) and the dashboard (`tui/`) are faces over it.
//! This crate has no C ABI.

pub mod analysis;
pub mod analytic;
pub mod model;
pub mod record;
pub mod report;
pub mod sim;
pub mod snapshot;
pub mod solver;
