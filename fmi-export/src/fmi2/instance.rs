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

use std::collections::HashMap;

use super::types::{fmi2Boolean, fmi2Integer, FMI2_FALSE, FMI2_TRUE};
use crate::log::{LogSink, Logger};
use crate::model::{Experiment, Instantiation, Model, Rejection, Stage, Stop, Until};
use crate::phases::{table, Function, Interface, Phase, PhaseTable, Status, TransitionContext};
use crate::state::{self, Meta, SavedPhase};
use crate::variables::{Causality, Kind, Variability, Variable};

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
        [Self::DoStepStatus, Self::PendingStatus, Self::LastSuccessfulTime, Self::Terminated].get(code as usize).copied()
    }
}

/// Relative slack for communication points and the stop time: importers that add t += h
/// drift by rounding.
const TIME_SLACK: f64 = 1e-9;

/// Values of Integer and Boolean variables pass through a buffer of this many on the stack
/// (reads run after every step: no allocation).
const CHUNK: usize = 32;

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
    /// FMU states handed out to the importer, by handle (the address of the boxed bytes).
    // Boxed: the box's address stays put while the map grows, so it can serve as the handle.
    #[allow(clippy::box_collection)]
    saved: HashMap<usize, Box<Vec<u8>>>,
}

fn phase_table() -> &'static PhaseTable {
    table(Interface::Fmi2CoSimulation)
}

/// Reads `vrs` in chunks through `read` into a stack buffer and converts each value to `out`.
fn read_chunked<T: Copy + Default, C>(
    vrs: &[u32],
    out: &mut [C],
    mut read: impl FnMut(&[u32], &mut [T]) -> Result<(), Rejection>,
    convert: impl Fn(T) -> C,
) -> Result<(), Rejection> {
    let mut buffer = [T::default(); CHUNK];
    for (vrs, out) in vrs.chunks(CHUNK).zip(out.chunks_mut(CHUNK)) {
        let values = &mut buffer[..vrs.len()];
        read(vrs, values)?;
        for (slot, &v) in out.iter_mut().zip(values.iter()) {
            *slot = convert(v);
        }
    }
    Ok(())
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
            saved: HashMap::new(),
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
        if !start_time.is_finite() {
            return Err(format!("startTime {start_time} is not a finite number"));
        }
        if let Some(stop) = stop_time {
            if !(stop.is_finite() && stop >= start_time) {
                return Err(format!("stopTime {stop} must be a finite number >= startTime {start_time}"));
            }
        }
        let experiment = Experiment { start_time, stop_time, tolerance };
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

    fn variable(vr: u32, kind: Kind) -> Result<&'static Variable, Rejection> {
        let v = M::description().by_vr(vr).ok_or_else(|| format!("unknown value reference {vr}"))?;
        if v.kind != kind {
            return Err(format!("{} is a {:?} variable, not {kind:?}", v.describe(), v.kind));
        }
        Ok(v)
    }

    /// Checked first, so that a bad reference writes nothing.
    fn check_readable(vrs: &[u32], kind: Kind) -> Result<(), Rejection> {
        vrs.iter().try_for_each(|&vr| Self::variable(vr, kind).map(|_| ()))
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
        read_chunked(vrs, out, |vrs, values| model.get_booleans(vrs, values), |v| if v { FMI2_TRUE } else { FMI2_FALSE })?;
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

    /// Checks every variable before any is set: its type, a finite value, and that it may be
    /// set now (inputs always; fixed parameters only before the end of initialization).
    fn check_settable(&self, vrs: &[u32], kind: Kind, value_at: impl Fn(usize) -> f64) -> Result<(), Rejection> {
        let setup = self.stage() == Stage::Setup;
        for (i, &vr) in vrs.iter().enumerate() {
            let v = Self::variable(vr, kind)?;
            let value = value_at(i);
            if !value.is_finite() {
                return Err(format!("{}: value {value} is not a finite number", v.describe()));
            }
            match v.causality {
                Causality::Input => {}
                Causality::Parameter if setup || v.variability == Variability::Tunable => {}
                Causality::Parameter => {
                    return Err(format!(
                        "{} is a {:?} parameter: it can be set only before fmi2ExitInitializationMode",
                        v.describe(),
                        v.variability
                    ))
                }
                causality => return Err(format!("{} is {causality:?} and cannot be set", v.describe())),
            }
        }
        Ok(())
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
        if !(h.is_finite() && h > 0.0) {
            return Err(format!("communication step size h = {h} must be a finite number > 0"));
        }
        if !point.is_finite() {
            return Err(format!("communication point {point} is not a finite number"));
        }
        let now = self.model.time()?;
        if (point - now).abs() > TIME_SLACK * now.abs().max(h) {
            return Err(format!(
                "communication point {point} s does not continue the last step, which ended at {now} s \
                 (set an FMU state to go back)"
            ));
        }
        let end = point + h;
        if let Some(stop) = self.experiment.stop_time {
            if end > stop + TIME_SLACK * stop.abs() {
                return Err(format!("a step to {end} s passes stopTime {stop} s"));
            }
        }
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

    /// The input variables' values in table order (what the envelope keeps of them).
    fn input_values(&mut self) -> Result<Vec<f64>, Rejection> {
        let model = &mut self.model;
        M::description()
            .of(Causality::Input)
            .map(|v| match v.kind {
                Kind::Real => read_one(v.vr, |vr, x| model.get_reals(vr, x), |x| x),
                Kind::Integer => read_one(v.vr, |vr, x| model.get_integers(vr, x), |x| x as f64),
                Kind::Boolean => read_one(v.vr, |vr, x| model.get_booleans(vr, x), |x| f64::from(u8::from(x))),
                Kind::String => Err(format!("{}: String inputs are not implemented", v.describe())),
            })
            .collect()
    }

    fn encode_state(&mut self) -> Result<Vec<u8>, Rejection> {
        let phase = SavedPhase::try_from(self.phase)?;
        let inputs = self.input_values()?;
        let model = self.model.save_state()?;
        let meta = Meta { phase, experiment: self.experiment, inputs, last_successful_time: self.last_successful_time };
        Ok(state::encode(M::description(), &meta, &model))
    }

    /// The layer's part and the model of FMU state bytes, everything checked.
    fn decode_state(bytes: &[u8]) -> Result<(Meta, M), Rejection> {
        let inputs = M::description().of(Causality::Input).count();
        let (meta, model_bytes) = state::decode(M::description(), inputs, bytes)?;
        let model = M::restore_state(model_bytes, &meta.experiment, &meta.inputs)?;
        Ok((meta, model))
    }

    /// Saves the current state into the handle `existing` (one handed out before) or a new
    /// one; returns the handle.
    pub fn get_state(&mut self, existing: Option<usize>) -> Result<usize, Rejection> {
        if let Some(handle) = existing {
            self.saved_bytes(handle)?;
        }
        let bytes = self.encode_state()?;
        Ok(self.keep(existing, bytes))
    }

    fn keep(&mut self, existing: Option<usize>, bytes: Vec<u8>) -> usize {
        if let Some(slot) = existing.and_then(|h| self.saved.get_mut(&h)) {
            **slot = bytes;
            return existing.expect("found");
        }
        let boxed = Box::new(bytes);
        let handle = &*boxed as *const Vec<u8> as usize;
        self.saved.insert(handle, boxed);
        handle
    }

    fn saved_bytes(&self, handle: usize) -> Result<&[u8], Rejection> {
        self.saved.get(&handle).map(|b| b.as_slice()).ok_or_else(|| format!("{handle:#x} is not an FMU state of this instance"))
    }

    pub fn set_state(&mut self, handle: usize) -> Outcome {
        let (meta, model) = Self::decode_state(self.saved_bytes(handle)?)?;
        self.model = model;
        self.restored_phase = Some(meta.phase.into());
        self.experiment = meta.experiment;
        self.last_successful_time = meta.last_successful_time;
        self.terminated = false;
        self.last_step_status = Status::Ok;
        Ok(Status::Ok)
    }

    pub fn free_state(&mut self, handle: usize) -> Outcome {
        self.saved.remove(&handle).map(|_| Status::Ok).ok_or_else(|| format!("{handle:#x} is not an FMU state of this instance"))
    }

    pub fn serialized_state(&self, handle: usize) -> Result<&[u8], Rejection> {
        self.saved_bytes(handle)
    }

    /// A new handle for serialized bytes, checked completely first.
    pub fn deserialize_state(&mut self, bytes: &[u8], existing: Option<usize>) -> Result<usize, Rejection> {
        if let Some(handle) = existing {
            self.saved_bytes(handle)?;
        }
        Self::decode_state(bytes)?;
        Ok(self.keep(existing, bytes.to_vec()))
    }
}

/// One value of one variable through a getter of the model.
fn read_one<T: Copy + Default>(
    vr: u32,
    read: impl FnOnce(&[u32], &mut [T]) -> Result<(), Rejection>,
    widen: impl Fn(T) -> f64,
) -> Result<f64, Rejection> {
    let mut value = [T::default()];
    read(&[vr], &mut value)?;
    Ok(widen(value[0]))
}
