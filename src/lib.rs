//! BrakeCorner: the brake-corner judder model of Sen, Dreyer & Singh (J. Sound Vib. 2012).
//!
//! Physics (`model`), the event-exact integrator (`solver`) and the one stepping engine
//! (`sim::Simulation`) live here; the FMU (`fmu/`) and the dashboard (`tui/`) are faces over it.
//! This crate has no C ABI.
//!
//! ```
//! use brake_corner::model::{Inputs, Params};
//! use brake_corner::sim::{Simulation, SolverOptions};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let mut params = Params::paper();
//! params.set("b", 0.5f64.to_radians())?; // FMU parameter names
//! let mut sim: Simulation = Simulation::new(params, SolverOptions::default())?;
//! for k in 1..=2048 * 5 {
//!     sim.advance_to(k as f64 / 2048.0)?; // events located on the way
//! }
//! sim.set_inputs(Inputs { p_r: 0.0, t_ext: 0.0 })?; // release the brake at 5 s
//! sim.advance_to(6.0)?;
//! let out = sim.outputs();
//! assert_eq!(out.tf, 0.0);
//! let bytes = sim.save_state(); // portable, versioned
//! let copy: Simulation = Simulation::restore_state(&bytes)?;
//! assert_eq!(copy.outputs(), out);
//! # Ok(())
//! # }
//! ```

#[cfg(feature = "analysis")]
pub mod analysis;
pub mod analytic;
#[cfg(feature = "fit")]
pub mod fit;
pub mod model;
pub mod numeric;
#[cfg(feature = "analysis")]
pub mod paper;
pub mod params_file;
#[cfg(feature = "analysis")]
pub mod record;
#[cfg(feature = "report")]
pub mod report;
#[cfg(feature = "analysis")]
pub mod rig;
pub mod sim;
pub mod solver;
#[cfg(feature = "sweep")]
pub mod sweep;
pub mod vehicle;
