//! brake-tui: a terminal dashboard that steps BrakeCorner.fmu through the FMI 2.0 API and
//! shows a stop as it happens (order tracks, torque vs speed, contact regime).

pub mod app;
pub mod bench;
pub mod cli;
pub mod fmu_plant;
pub mod plant;
pub mod sim_plant;
pub mod tracker;
pub mod ui;
