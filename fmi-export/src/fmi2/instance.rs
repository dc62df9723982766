//! One FMI 2.0 Co-Simulation instance over any [`Model`], in safe Rust. The C layer
//! ([`super`]) converts pointers to slices and strings, checks the phase against the FMI 2.0 CS
//! table of [`crate::phases`], takes the table's transition after each successful call and
//! catches panics; everything here sees plain values.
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
use crate::log::{LogSink, Logger};
use crate::model::{Experiment, Instantiation, Model, Rejection, Stage, Stop, Until};
use crate::phases::{table, Function, Interface, Phase, PhaseTable, Status, TransitionContext};
use crate::shared::{self, read_chunked, Face, StateStore};
use crate::state::{Meta, SavedPhase};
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

pub struct Instance<M: Model> {
    name: String,
    logger: Logger,
    phase: Phase,
    /// The phase of the FMU state that fmi2SetFMUstate just restored, for its transition.
    restored_phase: Option<Phase>,
    experiment: Experiment,
    model: M,
    last_successful_time: f64,
    terminated: bool,
    last_step_status: Status,
    saved: StateStore,
}

fn phase_table() -> &'static PhaseTable {
    table(Interface::Fmi2CoSimulation)
}

impl<M: Model> Instance<M> {
    pub fn new(
        name: &str,
        sink: Box<dyn LogSink>,
        logging_on: bool,
        resource_location: Option<&str>,
    ) -> Result<Instance<M>, Rejection> {
        let model = M::instantiate(&Instantiation { instance_name: name, resource_location })?;
        Ok(Instance {
            name: name.to_string(),
            logger: Logger::new(sink, M::description(), logging_on),
            phase: Phase::Instantiated,
            restored_phase: None,
            experiment: Experiment::NONE,
            model,
            last_successful_time: 0.0,
            terminated: false,
            last_step_status: Status::Ok,
            saved: StateStore::default(),
        })
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }

    pub fn model(&self) -> &M {
        &self.model
    }

    pub fn log(&self, status: Status, category: &str, message: &str) {
        self.logger.log(status, category, message);
    }

    pub fn logs(&self, category: &str) -> bool {
        self.logger.logs(category)
    }

    /// Checks the phase for `function`.
    pub fn check_phase(&self, function: Function) -> Result<(), Rejection> {
        phase_table().check(function, self.phase).map_err(|e| format!("illegal call sequence: {e}"))
    }

    /// Takes the table's transition of `function` having returned `status` (fmi2Error, which
    /// only a caught panic returns here, leads to the error phase).
    pub fn transition(&mut self, function: Function, status: Status) {
        let context = TransitionContext { restored_phase: self.restored_phase.take(), ..TransitionContext::default() };
        self.phase = phase_table().after(function, self.phase, status, &context);
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Outcome {
        self.logger.set_debug_logging(on, categories)?;
        Ok(Status::Ok)
    }

    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start_time: f64, stop_time: Option<f64>) -> Outcome {
        let experiment = shared::experiment(tolerance, start_time, stop_time)?;
        self.model.setup_experiment(&experiment)?;
        self.experiment = experiment;
        self.last_successful_time = start_time;
        Ok(Status::Ok)
    }

    pub fn enter_initialization_mode(&mut self) -> Outcome {
        Ok(Status::Ok)
    }

    pub fn exit_initialization_mode(&mut self) -> Outcome {
        self.model.exit_initialization_mode()?;
        Ok(Status::Ok)
    }

    pub fn terminate(&mut self) -> Outcome {
        Ok(Status::Ok)
    }

    /// Back to the state after fmi2Instantiate (handed-out FMU states stay valid).
    pub fn reset(&mut self) -> Outcome {
        self.model.reset();
        self.experiment = Experiment::NONE;
        self.last_successful_time = 0.0;
        self.terminated = false;
        self.last_step_status = Status::Ok;
        Ok(Status::Ok)
    }

    fn check_readable(vrs: &[u32], kind: Kind) -> Result<(), Rejection> {
        shared::check_readable::<M>(&FACE, vrs, kind)
    }

    pub fn get_reals(&mut self, vrs: &[u32], out: &mut [f64]) -> Outcome {
        Self::check_readable(vrs, Kind::Real)?;
        self.model.get_reals(vrs, out)?;
        Ok(Status::Ok)
    }

    pub fn get_integers(&mut self, vrs: &[u32], out: &mut [fmi2Integer]) -> Outcome {
        Self::check_readable(vrs, Kind::Integer)?;
        let model = &mut self.model;
        // Saturating: a model's counter may exceed the C int.
        let saturate = |v: i64| v.clamp(fmi2Integer::MIN.into(), fmi2Integer::MAX.into()) as fmi2Integer;
        read_chunked(vrs, out, |vrs, values| model.get_integers(vrs, values), saturate)?;
        Ok(Status::Ok)
    }

    pub fn get_booleans(&mut self, vrs: &[u32], out: &mut [fmi2Boolean]) -> Outcome {
        Self::check_readable(vrs, Kind::Boolean)?;
        let model = &mut self.model;
        read_chunked(
            vrs,
            out,
            |vrs, values| model.get_booleans(vrs, values),
            |v| if v { FMI2_TRUE } else { FMI2_FALSE },
        )?;
        Ok(Status::Ok)
    }

    /// No model has String variables yet: every value reference is refused.
    pub fn get_strings(&mut self, vrs: &[u32]) -> Outcome {
        Self::check_readable(vrs, Kind::String)?;
        Err("String variables are not implemented".into())
    }

    fn stage(&self) -> Stage {
        if matches!(self.phase, Phase::Instantiated | Phase::InitializationMode) {
            Stage::Setup
        } else {
            Stage::Simulation
        }
    }

    fn check_settable(&self, vrs: &[u32], kind: Kind, value_at: impl Fn(usize) -> f64) -> Result<(), Rejection> {
        shared::check_settable::<M>(&FACE, self.stage() == Stage::Setup, vrs, kind, value_at)
    }

    pub fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> Outcome {
        self.check_settable(vrs, Kind::Real, |i| values[i])?;
        self.model.set_reals(vrs, values, self.stage())?;
        Ok(Status::Ok)
    }

    pub fn set_integers(&mut self, vrs: &[u32], values: &[fmi2Integer]) -> Outcome {
        self.check_settable(vrs, Kind::Integer, |i| f64::from(values[i]))?;
        let values: Vec<i64> = values.iter().map(|&v| i64::from(v)).collect();
        self.model.set_integers(vrs, &values, self.stage())?;
        Ok(Status::Ok)
    }

    pub fn set_booleans(&mut self, vrs: &[u32], values: &[fmi2Boolean]) -> Outcome {
        self.check_settable(vrs, Kind::Boolean, |_| 0.0)?;
        let values: Vec<bool> = values.iter().map(|&v| v != FMI2_FALSE).collect();
        self.model.set_booleans(vrs, &values, self.stage())?;
        Ok(Status::Ok)
    }

    pub fn set_strings(&mut self, vrs: &[u32]) -> Outcome {
        self.check_settable(vrs, Kind::String, |_| 0.0)?;
        Err("String variables are not implemented".into())
    }

    pub fn do_step(&mut self, point: f64, h: f64) -> Outcome {
        let end = shared::step_end(self.model.time()?, point, h, self.experiment.stop_time)?;
        let advance = self.model.advance_to(end, Until::Target, &self.logger)?;
        let failure = match advance.stop {
            Stop::Reached => {
                self.last_successful_time = end;
                self.last_step_status = Status::Ok;
                return Ok(Status::Ok);
            }
            Stop::Event => "the model stopped at an event, which FMI 2.0 Co-Simulation cannot report".to_string(),
            Stop::Failed(why) => why,
        };
        self.terminated = true;
        self.last_successful_time = advance.time;
        self.last_step_status = Status::Discard;
        let message = format!("fmi2DoStep: the step to {end} s failed at {} s: {failure}", advance.time);
        self.log(Status::Discard, "logStatusDiscard", &message);
        Ok(Status::Discard)
    }

    pub fn status(&self, kind: StatusKind) -> Result<Status, Rejection> {
        match kind {
            StatusKind::DoStepStatus => Ok(self.last_step_status),
            other => Err(format!("{other:?} is not a status of kind fmi2Status")),
        }
    }

    pub fn real_status(&self, kind: StatusKind) -> Result<f64, Rejection> {
        match kind {
            StatusKind::LastSuccessfulTime => Ok(self.last_successful_time),
            other => Err(format!("{other:?} is not a Real status")),
        }
    }

    pub fn boolean_status(&self, kind: StatusKind) -> Result<bool, Rejection> {
        match kind {
            StatusKind::Terminated => Ok(self.terminated),
            other => Err(format!("{other:?} is not a Boolean status")),
        }
    }

    // ---- FMU states -------------------------------------------------------------------------

    fn encode_state(&mut self) -> Result<Vec<u8>, Rejection> {
        let phase = SavedPhase::try_from(self.phase)?;
        shared::encode_state(&mut self.model, phase, self.experiment, self.last_successful_time)
    }

    /// Saves the current state into the handle `existing` (one handed out before) or a new
    /// one; returns the handle.
    pub fn get_state(&mut self, existing: Option<usize>) -> Result<usize, Rejection> {
        self.saved.check(existing)?;
        let bytes = self.encode_state()?;
        Ok(self.saved.keep(existing, bytes))
    }

    pub fn set_state(&mut self, handle: usize) -> Outcome {
        let (meta, model): (Meta, M) = shared::decode_state(phase_table(), self.saved.bytes(handle)?)?;
        self.model = model;
        self.restored_phase = Some(meta.phase.into());
        self.experiment = meta.experiment;
        self.last_successful_time = meta.last_successful_time;
        self.terminated = false;
        self.last_step_status = Status::Ok;
        Ok(Status::Ok)
    }

    pub fn free_state(&mut self, handle: usize) -> Outcome {
        self.saved.free(handle)?;
        Ok(Status::Ok)
    }

    pub fn serialized_state(&self, handle: usize) -> Result<&[u8], Rejection> {
        self.saved.bytes(handle)
    }

    /// A new handle for serialized bytes, checked completely first.
    pub fn deserialize_state(&mut self, bytes: &[u8], existing: Option<usize>) -> Result<usize, Rejection> {
        self.saved.check(existing)?;
        shared::decode_state::<M>(phase_table(), bytes)?;
        Ok(self.saved.keep(existing, bytes.to_vec()))
    }
}
