//! The plant the dashboard steps: a co-simulation slave seen through the few calls the
//! dashboard needs. `FmuPlant` is the real one (the .fmu through the FMI 2.0 API);
//! `SimPlant` steps the engine in-process, so the app logic can be tested without a .fmu.

use std::fmt;

use brake_corner::model::ClearanceModel;

/// Settings a run starts with. `b` and `clearance_model` are parameters (fixed for a run, a
/// change restarts it); `p_r` is an input and may change between steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunSetup {
    /// Actuation pressure [Pa].
    pub p_r: f64,
    /// Backlash [rad].
    pub b: f64,
    /// How the backlash enters the equations of motion.
    pub clearance_model: ClearanceModel,
}

/// What the dashboard learns about a plant once, when it opens it.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantInfo {
    /// Where the plant came from (the .fmu path or "engine").
    pub source: String,
    /// The output variable names, in the order `read_outputs` fills them.
    pub output_names: Vec<String>,
    /// The plant's own start values of the run settings.
    pub defaults: RunSetup,
    /// Linear torsional natural frequency √(K12/I1) [rad/s].
    pub omega_n: f64,
    /// Communication step [s] (the FMU's DefaultExperiment stepSize).
    pub step_size: f64,
}

/// A failure of the plant, said in words a user can act on.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantError(pub String);

impl fmt::Display for PlantError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for PlantError {}

pub trait Plant {
    fn info(&self) -> &PlantInfo;
    /// Starts a fresh run at t = 0 with these settings.
    fn restart(&mut self, setup: &RunSetup) -> Result<(), PlantError>;
    /// Sets the pressure input for the coming steps.
    fn set_pressure(&mut self, p_r: f64) -> Result<(), PlantError>;
    /// Reads the pressure input back from the plant.
    fn read_pressure(&mut self) -> Result<f64, PlantError>;
    /// One communication step from `t` to `t + h`.
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), PlantError>;
    /// The outputs at the current time, in `info().output_names` order.
    fn read_outputs(&mut self, values: &mut [f64]) -> Result<(), PlantError>;
}
