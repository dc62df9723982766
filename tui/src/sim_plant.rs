//! The engine stepped in-process, behind the same `Plant` calls as the FMU.

use brake_corner::model::{Inputs, Params};
use brake_corner::sim::{Simulation, SolverOptions, OUTPUT_NAMES};

use crate::plant::{Plant, PlantError, PlantInfo, RunSetup};

/// The FMU's default communication step, 2^-11 s.
pub const DEFAULT_STEP: f64 = 1.0 / 2048.0;

pub struct SimPlant {
    info: PlantInfo,
    simulation: Simulation,
}

fn engine_error(e: impl std::fmt::Display) -> PlantError {
    PlantError(format!("engine: {e}"))
}

fn paper_params_with(setup: &RunSetup) -> Result<Params, PlantError> {
    let mut params = Params::paper();
    params.set("b", setup.b).map_err(engine_error)?;
    params.clearance = setup.clearance_model;
    Ok(params)
}

fn start(setup: &RunSetup) -> Result<Simulation, PlantError> {
    let inputs = Inputs { p_r: setup.p_r, t_ext: 0.0 };
    Simulation::with_inputs(paper_params_with(setup)?, inputs, SolverOptions::default()).map_err(engine_error)
}

impl SimPlant {
    /// The paper's stop (docs/model.md §4).
    pub fn paper() -> Result<SimPlant, PlantError> {
        let params = Params::paper();
        let defaults = RunSetup { p_r: params.p_nom, b: params.b, clearance_model: params.clearance };
        let info = PlantInfo {
            source: "engine (in-process)".into(),
            output_names: OUTPUT_NAMES.iter().map(|s| s.to_string()).collect(),
            defaults,
            omega_n: params.derived().omega_n,
            step_size: DEFAULT_STEP,
        };
        Ok(SimPlant { info, simulation: start(&defaults)? })
    }
}

impl Plant for SimPlant {
    fn info(&self) -> &PlantInfo {
        &self.info
    }

    fn restart(&mut self, setup: &RunSetup) -> Result<(), PlantError> {
        self.simulation = start(setup)?;
        Ok(())
    }

    fn set_pressure(&mut self, p_r: f64) -> Result<(), PlantError> {
        let inputs = Inputs { p_r, ..self.simulation.inputs() };
        self.simulation.set_inputs(inputs).map_err(engine_error)
    }

    fn read_pressure(&mut self) -> Result<f64, PlantError> {
        Ok(self.simulation.inputs().p_r)
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), PlantError> {
        self.simulation.advance_to(t + h).map_err(engine_error)
    }

    fn read_outputs(&mut self, values: &mut [f64]) -> Result<(), PlantError> {
        values.copy_from_slice(&self.simulation.outputs().values());
        Ok(())
    }
}
