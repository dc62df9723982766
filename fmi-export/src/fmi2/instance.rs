//! One FMI 2.0 instance over any [`Model`], Co-Simulation or Model Exchange (as fmi2Instantiate
//! asked), in safe Rust. The C layer ([`super`]) converts pointers to slices and strings, checks
//! the phase against the interface's table of [`crate::phases`], takes the table's transition
//! after each successful call and catches panics; everything here sees plain values.
//!
//! Conventions (the documented behaviour of bad calls):
//! - a call that is rejected (wrong phase, bad argument, unknown value reference, a value the
//!   model refuses) returns fmi2Error with a logged reason and has no effect: the instance
//!   stays as it was and may be used on;
//! - a doStep that the model cannot complete returns fmi2Discard, sets Terminated = true and
//!   puts the instance into the stepFailed phase (outputs readable, state settable);
//! - a panic caught at the boundary puts the instance into the error phase: only reading,
//!   setting an FMU state, reset and free remain.

use super::types::{fmi2Boolean, fmi2Integer, FMI2_FALSE, FMI2_TRUE};
use crate::fmu_state::FmuStates;
use crate::guard::Guarded;
use crate::log::{LogSink, Logger};
use crate::model::{DiscreteUpdate, Instantiation, Model, Rejection, Stage, Stop, Until};
use crate::phases::{table, Condition, Function, Interface, Phase, PhaseTable, TransitionContext};
use crate::shared::{Core, Face};
use crate::status::Status;
use crate::variables::Kind;

/// What a call returns when it is not rejected.
pub type Outcome = Result<Status, Rejection>;

/// fmi2StatusKind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StatusKind {
    DoStepStatus,
    PendingStatus,
    LastSuccessfulTime,
    Terminated,
}

impl StatusKind {
    pub fn from_code(code: u32) -> Option<Self> {
        [Self::DoStepStatus, Self::PendingStatus, Self::LastSuccessfulTime, Self::Terminated]
            .get(code as usize)
            .copied()
    }
}

/// FMI 2.0's names in messages: the types as the standard writes them.
const FACE: Face = Face {
    exit_initialization: "fmi2ExitInitializationMode",
    kind_name: |kind| match kind {
        Kind::Real => "Real",
        Kind::Integer => "Integer",
        Kind::Boolean => "Boolean",
        Kind::String => "String",
    },
};

/// A call's success.
fn ok(_: ()) -> Status {
    Status::Ok
}

pub struct Instance<M: Model> {
    name: String,
    /// Co-Simulation or Model Exchange: whose phase table the calls follow.
    interface: Interface,
    logger: Logger,
    phase: Phase,
    /// The phase of the FMU state that fmi2SetFMUstate just restored, for its transition.
    restored_phase: Option<Phase>,
    core: Core<M>,
    terminated: bool,
    last_step_status: Status,
}

impl<M: Model> Instance<M> {
    pub fn new(
        name: &str,
        sink: Box<dyn LogSink>,
        logging_on: bool,
        resource_location: Option<&str>,
        interface: Interface,
    ) -> Result<Instance<M>, Rejection> {
        let model = M::instantiate(&Instantiation {
            instance_name: name,
            resource_location,
            model_exchange: interface == Interface::Fmi2ModelExchange,
        })?;
        Ok(Instance {
            name: name.to_string(),
            interface,
            logger: Logger::new(sink, M::description(), logging_on),
            phase: Phase::Instantiated,
            restored_phase: None,
            core: Core::new(FACE, model),
            terminated: false,
            last_step_status: Status::Ok,
        })
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }

    pub fn interface(&self) -> Interface {
        self.interface
    }

    fn phase_table(&self) -> &'static PhaseTable {
        table(self.interface)
    }

    pub fn model(&self) -> &M {
        &self.core.model
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Outcome {
        self.logger.set_debug_logging(on, categories).map(ok)
    }

    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start_time: f64, stop_time: Option<f64>) -> Outcome {
        self.core.setup_experiment(tolerance, start_time, stop_time).map(ok)
    }

    pub fn enter_initialization_mode(&mut self) -> Outcome {
        Ok(Status::Ok)
    }

    pub fn exit_initialization_mode(&mut self) -> Outcome {
        self.core.model.exit_initialization_mode().map(ok)
    }

    pub fn terminate(&mut self) -> Outcome {
        Ok(Status::Ok)
    }

    /// Back to the state after fmi2Instantiate (handed-out FMU states stay valid).
    pub fn reset(&mut self) -> Outcome {
        self.core.reset();
        self.terminated = false;
        self.last_step_status = Status::Ok;
        Ok(Status::Ok)
    }

    fn stage(&self) -> Stage {
        if matches!(self.phase, Phase::Instantiated | Phase::InitializationMode) {
            Stage::Setup
        } else {
            Stage::Simulation
        }
    }

    pub fn get_reals(&mut self, vrs: &[u32], out: &mut [f64]) -> Outcome {
        self.core.get_reals(vrs, out).map(ok)
    }

    pub fn get_integers(&mut self, vrs: &[u32], out: &mut [fmi2Integer]) -> Outcome {
        let saturate = |v: i64| v.clamp(fmi2Integer::MIN.into(), fmi2Integer::MAX.into()) as fmi2Integer;
        self.core.get_integers(vrs, out, saturate).map(ok)
    }

    pub fn get_booleans(&mut self, vrs: &[u32], out: &mut [fmi2Boolean]) -> Outcome {
        self.core.get_booleans(vrs, out, |v| if v { FMI2_TRUE } else { FMI2_FALSE }).map(ok)
    }

    pub fn get_strings(&mut self, vrs: &[u32]) -> Outcome {
        self.core.get_strings(vrs).map(ok)
    }

    pub fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> Outcome {
        self.core.set_reals(self.stage(), vrs, values).map(ok)
    }

    pub fn set_integers(&mut self, vrs: &[u32], values: &[fmi2Integer]) -> Outcome {
        self.core.set_integers(self.stage(), vrs, values).map(ok)
    }

    pub fn set_booleans(&mut self, vrs: &[u32], values: &[fmi2Boolean]) -> Outcome {
        let values: Vec<bool> = values.iter().map(|&v| v != FMI2_FALSE).collect();
        self.core.set_booleans(self.stage(), vrs, &values).map(ok)
    }

    pub fn set_strings(&mut self, vrs: &[u32]) -> Outcome {
        self.core.set_strings(self.stage(), vrs).map(ok)
    }

    pub fn set_input_derivatives(&mut self, vrs: &[u32], orders: &[u32], values: &[f64]) -> Outcome {
        self.core.set_input_derivatives(vrs, orders, values).map(ok)
    }

    pub fn get_output_derivatives(&mut self, vrs: &[u32], orders: &[u32], out: &mut [f64]) -> Outcome {
        self.core.get_output_derivatives(vrs, orders, out).map(ok)
    }

    pub fn do_step(&mut self, point: f64, h: f64) -> Outcome {
        let end = self.core.step_end(point, h)?;
        self.core.model.begin_communication_step(false);
        let advance = self.core.model.advance_to(end, Until::Target, &self.logger)?;
        let failure = match advance.stop {
            Stop::Reached => {
                self.core.last_successful_time = end;
                self.last_step_status = Status::Ok;
                return Ok(Status::Ok);
            }
            Stop::Event => "the model stopped at an event, which FMI 2.0 Co-Simulation cannot report".to_string(),
            Stop::Failed(why) | Stop::WorkBudget(why) => why,
        };
        self.terminated = true;
        self.core.last_successful_time = advance.time;
        self.last_step_status = Status::Discard;
        let message = format!("fmi2DoStep: the step to {end} s failed at {} s: {failure}", advance.time);
        self.log(Status::Discard, "logStatusDiscard", &message);
        Ok(Status::Discard)
    }

    // ---- Model Exchange ---------------------------------------------------------------------

    /// The Model Exchange calls that both faces share (states, derivatives, indicators).
    pub fn exchange(&mut self) -> &mut Core<M> {
        &mut self.core
    }

    /// fmi2NewDiscreteStates: one step of the event iteration.
    pub fn new_discrete_states(&mut self) -> Result<(Status, DiscreteUpdate), Rejection> {
        let update = self.core.model.update_discrete_states(&self.logger)?;
        if update.terminate {
            self.terminated = true;
        }
        Ok((Status::Ok, update))
    }

    /// fmi2CompletedIntegratorStep: whether the model asks for Event Mode now.
    pub fn completed_integrator_step(&mut self) -> Result<(Status, bool), Rejection> {
        Ok((Status::Ok, self.core.model.completed_integrator_step()?))
    }

    pub fn status(&self, kind: StatusKind) -> Result<Status, Rejection> {
        match kind {
            StatusKind::DoStepStatus => Ok(self.last_step_status),
            other => Err(format!("{other:?} is not a status of kind fmi2Status")),
        }
    }

    pub fn real_status(&self, kind: StatusKind) -> Result<f64, Rejection> {
        match kind {
            StatusKind::LastSuccessfulTime => Ok(self.core.last_successful_time),
            other => Err(format!("{other:?} is not a Real status")),
        }
    }

    pub fn boolean_status(&self, kind: StatusKind) -> Result<bool, Rejection> {
        match kind {
            StatusKind::Terminated => Ok(self.terminated),
            other => Err(format!("{other:?} is not a Boolean status")),
        }
    }
}

impl<M: Model> FmuStates for Instance<M> {
    type Model = M;

    fn core(&self) -> &Core<M> {
        &self.core
    }

    fn core_mut(&mut self) -> &mut Core<M> {
        &mut self.core
    }

    /// Saves the current state into the handle `existing` (one handed out before) or a new
    /// one; returns the handle.
    fn get_state(&mut self, existing: Option<usize>) -> Result<usize, Rejection> {
        self.core.get_state(self.phase, existing)
    }

    fn set_state(&mut self, handle: usize) -> Outcome {
        self.restored_phase = Some(self.core.set_state(self.phase_table(), handle, |_| Ok(()))?);
        self.terminated = false;
        self.last_step_status = Status::Ok;
        Ok(Status::Ok)
    }

    /// A new handle for serialized bytes, checked completely first.
    fn deserialize_state(&mut self, bytes: &[u8], existing: Option<usize>) -> Result<usize, Rejection> {
        self.core.deserialize_state(self.phase_table(), bytes, existing, |_| Ok(()))
    }
}

impl<M: Model> Guarded for Instance<M> {
    fn logger(&self) -> &Logger {
        &self.logger
    }

    /// Checks the phase for `function`.
    fn check_phase(&self, function: Function) -> Result<(), Rejection> {
        let table = self.phase_table();
        table.check(function, self.phase).map_err(|e| format!("illegal call sequence: {e}"))?;
        // The one condition that concerns the FMU rather than a variable (note 8 of the ME table).
        if table.condition(function, self.phase) == Some(Condition::PureDiscreteTime)
            && M::description().continuous_states > 0
        {
            return Err(format!(
                "{function} is allowed in {} only for an FMU without continuous states",
                self.phase.name(table.interface())
            ));
        }
        Ok(())
    }

    /// Takes the table's transition of `function` having returned `status` (fmi2Error, which
    /// only a caught panic returns here, leads to the error phase).
    fn transition(&mut self, function: Function, status: Status) {
        let context = TransitionContext { restored_phase: self.restored_phase.take(), ..TransitionContext::default() };
        self.phase = self.phase_table().after(function, self.phase, status, &context);
    }
}
