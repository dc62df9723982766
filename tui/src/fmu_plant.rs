//! The .fmu opened through the FMI 2.0 API (the `fmi` crate). Every variable is found by name
//! in the FMU's modelDescription.xml; no value reference is written here.

use std::path::Path;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::InstanceCS;
use fmi::fmi2::instance::{CoSimulation as _, Common as _};
use fmi::fmi2::schema::{Causality, Fmi2ModelDescription, ScalarVariable, ScalarVariableElement};
use fmi::traits::FmiImport as _;

use brake_corner::model::ClearanceModel;

use crate::plant::{Plant, PlantError, PlantInfo, RunSetup};
use crate::sim_plant::DEFAULT_STEP;

/// The command that builds the FMU (named in every "not found" message).
pub const FMU_BUILD_COMMAND: &str = "cargo run --release -p fmu";

/// The outputs the dashboard cannot do without.
pub const NEEDED_OUTPUTS: [&str; 6] = ["T_norm", "omega1", "contact", "events", "Tf", "stuck"];

/// Where one output goes in the outputs row, by FMI type.
#[derive(Default)]
struct OutputRefs {
    reals: Vec<u32>,
    real_slots: Vec<usize>,
    integers: Vec<u32>,
    integer_slots: Vec<usize>,
    booleans: Vec<u32>,
    boolean_slots: Vec<usize>,
}

/// Value references of the variables the dashboard sets.
struct SettingRefs {
    p_r: u32,
    b: u32,
    clearance_model: u32,
}

pub struct FmuPlant {
    info: PlantInfo,
    settings: SettingRefs,
    outputs: OutputRefs,
    real_buffer: Vec<f64>,
    integer_buffer: Vec<i32>,
    boolean_buffer: Vec<i32>,
    initialized: bool,
    // Field order matters: the instance is freed before its library and unpacked files go.
    instance: InstanceCS,
    _import: Fmi2Import,
}

fn fmi_error(call: &str, e: impl std::fmt::Debug) -> PlantError {
    PlantError(format!("FMU call {call} failed: {e:?}"))
}

fn variable<'a>(
    description: &'a Fmi2ModelDescription,
    path: &Path,
    name: &str,
    purpose: &str,
) -> Result<&'a ScalarVariable, PlantError> {
    description.model_variable_by_name(name).map_err(|_| {
        PlantError(format!("{} has no variable `{name}` ({purpose}); is it a BrakeCorner FMU?", path.display()))
    })
}

fn real_start(variable: &ScalarVariable) -> Option<f64> {
    match &variable.elem {
        ScalarVariableElement::Real(real) => real.start,
        _ => None,
    }
}

fn integer_start(variable: &ScalarVariable) -> Option<i32> {
    match &variable.elem {
        ScalarVariableElement::Integer(integer) => integer.start,
        _ => None,
    }
}

fn wrong_type(path: &Path, name: &str, wanted: &str) -> PlantError {
    PlantError(format!("{}: variable `{name}` is not a {wanted} with a start value", path.display()))
}

impl FmuPlant {
    /// Opens the .fmu, instantiates it for co-simulation and initializes the paper's run.
    pub fn open(path: &Path) -> Result<FmuPlant, PlantError> {
        if !path.is_file() {
            return Err(PlantError(format!(
                "no FMU at {}: build it with `{FMU_BUILD_COMMAND}` (writes target/fmu/BrakeCorner.fmu) or pass --fmu PATH",
                path.display()
            )));
        }
        let import: Fmi2Import = fmi::import::from_path(path).map_err(|e| {
            PlantError(format!("{} is not an FMI 2.0 FMU (a zip with modelDescription.xml): {e}", path.display()))
        })?;
        let description = import.model_description();
        if description.co_simulation.is_none() {
            return Err(PlantError(format!("{} offers no Co-Simulation interface", path.display())));
        }

        let p_r = variable(description, path, "p_r", "the pressure input")?;
        let b = variable(description, path, "b", "the backlash parameter")?;
        let clearance = variable(description, path, "clearance_model", "the clearance model parameter")?;
        let k12 = variable(description, path, "K12", "the shaft stiffness, for the critical speeds")?;
        let i1 = variable(description, path, "I1", "the rotor inertia, for the critical speeds")?;
        for name in NEEDED_OUTPUTS {
            let found = variable(description, path, name, "a dashboard output")?;
            if found.causality != Causality::Output {
                return Err(PlantError(format!("{}: `{name}` is not an output", path.display())));
            }
        }
        if p_r.causality != Causality::Input {
            return Err(PlantError(format!("{}: `p_r` is not an input", path.display())));
        }
        let code = integer_start(clearance).ok_or_else(|| wrong_type(path, "clearance_model", "Integer"))?;
        let clearance_model = ClearanceModel::from_code(code.into()).ok_or_else(|| {
            PlantError(format!("{}: `clearance_model` starts at {code}, not a clearance model code", path.display()))
        })?;
        let defaults = RunSetup {
            p_r: real_start(p_r).ok_or_else(|| wrong_type(path, "p_r", "Real"))?,
            b: real_start(b).ok_or_else(|| wrong_type(path, "b", "Real"))?,
            clearance_model,
        };
        let settings =
            SettingRefs { p_r: p_r.value_reference, b: b.value_reference, clearance_model: clearance.value_reference };
        let stiffness_refs = [k12.value_reference, i1.value_reference];

        let mut outputs = OutputRefs::default();
        let mut output_names = Vec::new();
        for v in description.get_model_variables().filter(|v| v.causality == Causality::Output) {
            let slot = output_names.len();
            match v.elem {
                ScalarVariableElement::Real(_) => {
                    outputs.reals.push(v.value_reference);
                    outputs.real_slots.push(slot);
                }
                ScalarVariableElement::Integer(_) => {
                    outputs.integers.push(v.value_reference);
                    outputs.integer_slots.push(slot);
                }
                ScalarVariableElement::Boolean(_) => {
                    outputs.booleans.push(v.value_reference);
                    outputs.boolean_slots.push(slot);
                }
                // Strings and enumerations have no place in a numeric row.
                _ => continue,
            }
            output_names.push(v.name.clone());
        }
        let step_size = description.default_experiment.as_ref().and_then(|e| e.step_size()).unwrap_or(DEFAULT_STEP);

        let instance = import
            .instantiate_cs("brake-tui", false, false)
            .map_err(|e| PlantError(format!("{}: fmi2Instantiate failed: {e}", path.display())))?;
        let mut plant = FmuPlant {
            info: PlantInfo {
                source: path.display().to_string(),
                output_names,
                defaults,
                omega_n: f64::NAN,
                step_size,
            },
            settings,
            real_buffer: vec![0.0; outputs.reals.len()],
            integer_buffer: vec![0; outputs.integers.len()],
            boolean_buffer: vec![0; outputs.booleans.len()],
            outputs,
            initialized: false,
            instance,
            _import: import,
        };
        plant.restart(&defaults)?;
        let mut stiffness = [0.0; 2];
        plant.instance.get_real(&stiffness_refs, &mut stiffness).map_err(|e| fmi_error("fmi2GetReal(K12, I1)", e))?;
        plant.info.omega_n = (stiffness[0] / stiffness[1]).sqrt();
        Ok(plant)
    }
}

impl Plant for FmuPlant {
    fn info(&self) -> &PlantInfo {
        &self.info
    }

    fn restart(&mut self, setup: &RunSetup) -> Result<(), PlantError> {
        if self.initialized {
            self.instance.reset().map_err(|e| fmi_error("fmi2Reset", e))?;
            self.initialized = false;
        }
        let s = &self.settings;
        self.instance
            .set_real(&[s.b, s.p_r], &[setup.b, setup.p_r])
            .map_err(|e| fmi_error("fmi2SetReal(b, p_r)", e))?;
        self.instance
            .set_integer(&[s.clearance_model], &[setup.clearance_model.code() as i32])
            .map_err(|e| fmi_error("fmi2SetInteger(clearance_model)", e))?;
        // No stop time: a lowered pressure makes the stop longer than the default experiment.
        self.instance.setup_experiment(None, 0.0, None).map_err(|e| fmi_error("fmi2SetupExperiment", e))?;
        self.instance.enter_initialization_mode().map_err(|e| fmi_error("fmi2EnterInitializationMode", e))?;
        self.instance.exit_initialization_mode().map_err(|e| fmi_error("fmi2ExitInitializationMode", e))?;
        self.initialized = true;
        Ok(())
    }

    fn set_pressure(&mut self, p_r: f64) -> Result<(), PlantError> {
        self.instance.set_real(&[self.settings.p_r], &[p_r]).map_err(|e| fmi_error("fmi2SetReal(p_r)", e))?;
        Ok(())
    }

    fn read_pressure(&mut self) -> Result<f64, PlantError> {
        let mut value = [0.0];
        self.instance.get_real(&[self.settings.p_r], &mut value).map_err(|e| fmi_error("fmi2GetReal(p_r)", e))?;
        Ok(value[0])
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), PlantError> {
        self.instance.do_step(t, h, true).map_err(|e| fmi_error(&format!("fmi2DoStep(t = {t} s)"), e))?;
        Ok(())
    }

    fn read_outputs(&mut self, values: &mut [f64]) -> Result<(), PlantError> {
        let o = &self.outputs;
        self.instance.get_real(&o.reals, &mut self.real_buffer).map_err(|e| fmi_error("fmi2GetReal", e))?;
        self.instance.get_integer(&o.integers, &mut self.integer_buffer).map_err(|e| fmi_error("fmi2GetInteger", e))?;
        self.instance.get_boolean(&o.booleans, &mut self.boolean_buffer).map_err(|e| fmi_error("fmi2GetBoolean", e))?;
        for (slot, v) in o.real_slots.iter().zip(&self.real_buffer) {
            values[*slot] = *v;
        }
        for (slot, v) in o.integer_slots.iter().zip(&self.integer_buffer) {
            values[*slot] = *v as f64;
        }
        for (slot, v) in o.boolean_slots.iter().zip(&self.boolean_buffer) {
            values[*slot] = if *v != 0 { 1.0 } else { 0.0 };
        }
        Ok(())
    }
}

impl Drop for FmuPlant {
    fn drop(&mut self) {
        if self.initialized {
            // Best effort: the instance is freed right after, whatever the FMU answers.
            let _ = self.instance.terminate();
        }
    }
}
