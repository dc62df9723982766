//! One FMU instance: the FMI 2.0 Co-Simulation state machine over a `Simulation`, in safe
//! Rust. The C layer (`ffi`) converts pointers to slices and strings, checks the phase against
//! [`Function::allowed_phases`] and catches panics; everything here sees plain values.
//!
//! Conventions (the documented behaviour of bad calls):
//! - a call that is rejected (wrong phase, bad argument, unknown value reference, a value the
//!   engine refuses) returns fmi2Error with a logged reason and has no effect: the instance
//!   stays as it was and may be used on;
//! - a doStep that the engine cannot complete returns fmi2Discard, sets Terminated = true and
//!   puts the instance into the stepFailed phase (outputs readable, state settable);
//! - a panic caught at the boundary puts the instance into the error phase: only reading,
//!   setting an FMU state, reset and free remain.

use std::collections::HashMap;

use brake_corner::model::{Inputs, Params};
use brake_corner::sim::{Outputs, Simulation, SolverOptions};

use crate::state::{self, Meta, SavedPhase};
use crate::variables::{self, Binding, Causality, Kind, Variable, LOG_CATEGORIES};

/// fmi2Status (fmi2Pending is never returned: every step is synchronous).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(u32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
}

/// The phases of the FMI 2.0 Co-Simulation state machine (stepInProgress and stepCanceled
/// never occur: doStep is synchronous).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    StepComplete = 1 << 2,
    StepFailed = 1 << 3,
    Terminated = 1 << 4,
    Error = 1 << 5,
}

/// A set of phases.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Phases(u8);

impl Phases {
    const fn of(phases: &[Phase]) -> Phases {
        let mut bits = 0;
        let mut i = 0;
        while i < phases.len() {
            bits |= phases[i] as u8;
            i += 1;
        }
        Phases(bits)
    }
    pub fn contains(self, phase: Phase) -> bool {
        self.0 & phase as u8 != 0
    }
}

use Phase::{Error as ErrorPhase, InitializationMode, Instantiated, StepComplete, StepFailed, Terminated};

const ANY: Phases = Phases::of(&[Instantiated, InitializationMode, StepComplete, StepFailed, Terminated, ErrorPhase]);
const READABLE: Phases = Phases::of(&[InitializationMode, StepComplete, StepFailed, Terminated, ErrorPhase]);
const SETTABLE: Phases = Phases::of(&[Instantiated, InitializationMode, StepComplete]);
const SAVABLE: Phases = Phases::of(&[Instantiated, InitializationMode, StepComplete, Terminated]);
const STATUS: Phases = Phases::of(&[StepComplete, StepFailed, Terminated]);
const ONLY_INSTANTIATED: Phases = Phases::of(&[Instantiated]);
const ONLY_INITIALIZATION: Phases = Phases::of(&[InitializationMode]);
const ONLY_STEP_COMPLETE: Phases = Phases::of(&[StepComplete]);
const STEPPED: Phases = Phases::of(&[StepComplete, StepFailed]);
const AFTER_STEPS: Phases = Phases::of(&[StepComplete, StepFailed, Terminated, ErrorPhase]);
const NONE: Phases = Phases(0);

/// The FMI functions that take an instance, named as in the standard without the "fmi2".
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Function {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

impl Function {
    /// The allowed-phase set (FMI 2.0 §4.2.4, the Co-Simulation state machine).
    pub fn allowed_phases(self) -> Phases {
        use Function::*;
        match self {
            SetDebugLogging | FreeInstance | Reset | SetFMUstate | FreeFMUstate | SerializedFMUstateSize
            | SerializeFMUstate | DeSerializeFMUstate => ANY,
            SetupExperiment | EnterInitializationMode => ONLY_INSTANTIATED,
            ExitInitializationMode => ONLY_INITIALIZATION,
            Terminate => STEPPED,
            GetReal | GetInteger | GetBoolean | GetString | GetDirectionalDerivative => READABLE,
            SetReal | SetInteger | SetBoolean | SetString | SetRealInputDerivatives => SETTABLE,
            GetFMUstate => SAVABLE,
            GetRealOutputDerivatives => AFTER_STEPS,
            DoStep => ONLY_STEP_COMPLETE,
            GetStatus | GetRealStatus | GetIntegerStatus | GetBooleanStatus | GetStringStatus => STATUS,
            // No step is ever in progress.
            CancelStep => NONE,
        }
    }

    pub fn name(self) -> String {
        format!("fmi2{self:?}")
    }
}

/// Where log messages go (the importer's callback, behind the C layer).
pub trait LogSink: Send {
    fn log(&self, status: Status, category: &str, message: &str);
}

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

/// What fmi2SetupExperiment said.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Experiment {
    start_time: f64,
    stop_time: Option<f64>,
    tolerance: Option<f64>,
}

const NO_EXPERIMENT: Experiment = Experiment { start_time: 0.0, stop_time: None, tolerance: None };

pub struct Instance {
    name: String,
    sink: Box<dyn LogSink>,
    /// Which debug categories are switched on.
    categories: [bool; LOG_CATEGORIES.len()],
    /// Any of them (one test on the hot path of every call).
    debug_logging: bool,
    phase: Phase,
    params: Params,
    /// Inputs as set by the importer; applied to the simulation at the next doStep.
    inputs: Inputs,
    /// The inputs were set since the simulation last took them (so doStep passes them on).
    inputs_pending: bool,
    experiment: Experiment,
    /// The engine: built at exitInitializationMode (earlier on demand, and dropped again
    /// whenever a parameter or input changes before then).
    sim: Option<Simulation>,
    /// Outputs at the current time, computed on the first read after a change.
    outputs: Option<Outputs>,
    last_successful_time: f64,
    terminated: bool,
    last_step_status: Status,
    /// FMU states handed out to the importer, by handle (the address of the boxed bytes).
    // Boxed: the box's address stays put while the map grows, so it can serve as the handle.
    #[allow(clippy::box_collection)]
    saved: HashMap<usize, Box<Vec<u8>>>,
}

/// What a rejected call says.
pub type Rejection = String;
type Outcome = Result<Status, Rejection>;

fn describe(v: &Variable) -> String {
    format!("`{}` (value reference {})", v.name, v.vr)
}

impl Instance {
    pub fn new(name: &str, sink: Box<dyn LogSink>, logging_on: bool) -> Instance {
        Instance {
            name: name.to_string(),
            sink,
            categories: [logging_on; LOG_CATEGORIES.len()],
            debug_logging: logging_on,
            phase: Instantiated,
            params: Params::paper(),
            inputs: variables::start_inputs(),
            inputs_pending: false,
            experiment: NO_EXPERIMENT,
            sim: None,
            outputs: None,
            last_successful_time: 0.0,
            terminated: false,
            last_step_status: Status::Ok,
            saved: HashMap::new(),
        }
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Errors, discards and warnings always reach the importer; debug messages (status OK)
    /// only in the categories switched on.
    pub fn log(&self, status: Status, category: &str, message: &str) {
        if status > Status::Ok || self.logs(category) {
            self.sink.log(status, category, message);
        }
    }

    pub fn logs(&self, category: &str) -> bool {
        self.debug_logging
            && LOG_CATEGORIES.iter().position(|c| *c == category).is_some_and(|i| self.categories[i])
    }

    /// Checks the phase for `function`.
    pub fn check_phase(&self, function: Function) -> Result<(), Rejection> {
        if function.allowed_phases().contains(self.phase) {
            return Ok(());
        }
        Err(format!("illegal call sequence: not allowed in phase {:?}", self.phase))
    }

    /// After a panic: the instance may be inconsistent.
    pub fn enter_error_phase(&mut self) {
        self.phase = ErrorPhase;
        self.outputs = None;
    }

    /// Switches the listed categories (all when none are listed) on or off.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Outcome {
        let mut enabled = self.categories;
        if categories.is_empty() {
            enabled = [on; LOG_CATEGORIES.len()];
        }
        for name in categories {
            let i = LOG_CATEGORIES
                .iter()
                .position(|c| c == name)
                .ok_or_else(|| format!("unknown log category \"{name}\" (known: {})", LOG_CATEGORIES.join(", ")))?;
            enabled[i] = on;
        }
        self.categories = enabled;
        self.debug_logging = enabled.contains(&true);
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
        if let Some(tol) = tolerance {
            // The engine's relative tolerance must lie in (0, 1e-2).
            if !(tol > 0.0 && tol < 1e-2) {
                return Err(format!("tolerance {tol} must lie in (0, 0.01)"));
            }
        }
        self.experiment = Experiment { start_time, stop_time, tolerance };
        self.last_successful_time = start_time;
        self.sim = None;
        Ok(Status::Ok)
    }

    pub fn enter_initialization_mode(&mut self) -> Outcome {
        self.phase = InitializationMode;
        Ok(Status::Ok)
    }

    pub fn exit_initialization_mode(&mut self) -> Outcome {
        self.simulation()?;
        self.phase = StepComplete;
        Ok(Status::Ok)
    }

    pub fn terminate(&mut self) -> Outcome {
        self.phase = Terminated;
        Ok(Status::Ok)
    }

    /// Back to the state after fmi2Instantiate (handed-out FMU states stay valid).
    pub fn reset(&mut self) -> Outcome {
        self.phase = Instantiated;
        self.params = Params::paper();
        self.inputs = variables::start_inputs();
        self.inputs_pending = false;
        self.experiment = NO_EXPERIMENT;
        self.sim = None;
        self.outputs = None;
        self.last_successful_time = 0.0;
        self.terminated = false;
        self.last_step_status = Status::Ok;
        Ok(Status::Ok)
    }

    fn options(&self) -> SolverOptions {
        let default = SolverOptions::default();
        SolverOptions { rtol: self.experiment.tolerance.unwrap_or(default.rtol), ..default }
    }

    /// The simulation, built from the current parameters and inputs if there is none yet.
    #[inline]
    fn simulation(&mut self) -> Result<&mut Simulation, Rejection> {
        if self.sim.is_none() {
            let sim = Simulation::with_inputs(self.params.clone(), self.inputs, self.options())
                .map_err(|e| format!("cannot start the simulation: {e}"))?;
            self.sim = Some(sim);
            self.inputs_pending = false;
        }
        Ok(self.sim.as_mut().expect("just built"))
    }

    fn current_outputs(&mut self) -> Result<Outputs, Rejection> {
        if let Some(outputs) = self.outputs {
            return Ok(outputs);
        }
        let (inputs, pending) = (self.inputs, self.inputs_pending);
        let sim = self.simulation()?;
        let outputs = if !pending || sim.inputs() == inputs {
            sim.outputs()
        } else {
            // Inputs set since the last step act on the outputs at once (Tf and p feed
            // through); the simulation itself switches to them at the next doStep.
            let mut preview = sim.clone();
            preview.set_inputs(inputs).map_err(|e| e.to_string())?;
            preview.outputs()
        };
        self.outputs = Some(outputs);
        Ok(outputs)
    }

    fn variable(vr: u32, kind: Kind) -> Result<&'static Variable, Rejection> {
        let v = variables::by_vr(vr).ok_or_else(|| format!("unknown value reference {vr}"))?;
        if v.kind != kind {
            return Err(format!("{} is a {:?} variable, not {kind:?}", describe(v), v.kind));
        }
        Ok(v)
    }

    /// Reads variables of one type; `convert` turns the engine's number into the C value.
    pub fn get_values<T>(&mut self, kind: Kind, vrs: &[u32], out: &mut [T], convert: fn(f64) -> T) -> Outcome {
        // Checked first, so that a bad reference writes nothing (and without allocating: this
        // runs after every step).
        let (mut needs_outputs, mut needs_derived) = (false, false);
        for &vr in vrs {
            let binding = Self::variable(vr, kind)?.binding;
            needs_outputs |= matches!(binding, Binding::Output(_));
            needs_derived |= matches!(binding, Binding::Calculated(_));
        }
        let outputs = if needs_outputs { Some(self.current_outputs()?.values()) } else { None };
        let derived = needs_derived.then(|| self.params.derived());
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            let v = Self::variable(vr, kind)?;
            let value = match v.binding {
                Binding::Input(input) => input.get(&self.inputs),
                Binding::Parameter => self.params.get(v.name).expect("parameter names are checked by the tests"),
                Binding::Calculated(d) => d.get(derived.as_ref().expect("computed above")),
                Binding::Output(i) => outputs.expect("read above")[i],
            };
            *slot = convert(value);
        }
        Ok(Status::Ok)
    }

    /// Sets variables of one type, all or none; `convert` turns the C value into a number
    /// (None: not a valid value of the type).
    pub fn set_values<T: Copy>(&mut self, kind: Kind, vrs: &[u32], values: &[T], convert: fn(T) -> Option<f64>) -> Outcome {
        let before_init = matches!(self.phase, Instantiated | InitializationMode);
        let mut params = self.params.clone();
        let mut inputs = self.inputs;
        for (&vr, &raw) in vrs.iter().zip(values) {
            let v = Self::variable(vr, kind)?;
            let value = convert(raw).ok_or_else(|| format!("{}: not a valid {kind:?} value", describe(v)))?;
            if !value.is_finite() {
                return Err(format!("{}: value {value} is not a finite number", describe(v)));
            }
            match (v.causality, v.binding) {
                (Causality::Input, Binding::Input(slot)) => slot.set(&mut inputs, value),
                (Causality::Parameter, _) if before_init => params.set(v.name, value).map_err(|e| e.to_string())?,
                (Causality::Parameter, _) => {
                    return Err(format!(
                        "{} is a {:?} parameter: it can be set only before fmi2ExitInitializationMode",
                        describe(v),
                        v.variability
                    ))
                }
                (causality, _) => return Err(format!("{} is {causality:?} and cannot be set", describe(v))),
            }
        }
        // A negative pressure is refused here, at the call that sets it, not one doStep later.
        inputs.validate()?;
        let params_changed = params != self.params;
        if params_changed || inputs != self.inputs {
            self.outputs = None;
            self.inputs_pending = true;
            if before_init {
                // Before initialization the simulation is rebuilt from the new values.
                self.sim = None;
            }
        }
        self.params = params;
        self.inputs = inputs;
        Ok(Status::Ok)
    }

    #[inline]
    pub fn do_step(&mut self, point: f64, h: f64) -> Outcome {
        if !(h.is_finite() && h > 0.0) {
            return Err(format!("communication step size h = {h} must be a finite number > 0"));
        }
        if !point.is_finite() {
            return Err(format!("communication point {point} is not a finite number"));
        }
        let start = self.experiment.start_time;
        let (inputs, pending) = (self.inputs, self.inputs_pending);
        let (events_logged, stop_time) = (self.logs("logEvents"), self.experiment.stop_time);
        self.simulation()?;
        // The field itself, so that the other fields stay assignable while it is borrowed.
        let sim = self.sim.as_mut().expect("built above");
        let now = start + sim.time();
        if (point - now).abs() > TIME_SLACK * now.abs().max(h) {
            return Err(format!(
                "communication point {point} s does not continue the last step, which ended at {now} s \
                 (set an FMU state to go back)"
            ));
        }
        let end = point + h;
        if let Some(stop) = stop_time {
            if end > stop + TIME_SLACK * stop.abs() {
                return Err(format!("a step to {end} s passes stopTime {stop} s"));
            }
        }
        if pending {
            // Restarts the integrator only if a value really changed.
            let applied = sim.set_inputs(inputs);
            self.inputs_pending = false;
            if let Err(e) = applied {
                // Nothing changed in the simulation: the inputs fall back to those it runs with.
                self.inputs = sim.inputs();
                self.outputs = None;
                return Err(e.to_string());
            }
        }
        let events_before = sim.all_events();
        let advanced = sim.advance_to(end - start);
        let (reached, events_after) = (start + sim.time(), sim.all_events());
        self.outputs = None;
        if events_logged {
            self.log_new_events(events_after - events_before);
        }
        if let Err(e) = advanced {
            self.phase = StepFailed;
            self.terminated = true;
            self.last_successful_time = reached;
            self.last_step_status = Status::Discard;
            self.log(Status::Discard, "logStatusDiscard", &format!("fmi2DoStep: the step to {end} s failed at {reached} s: {e}"));
            return Ok(Status::Discard);
        }
        self.last_successful_time = end;
        self.last_step_status = Status::Ok;
        Ok(Status::Ok)
    }

    fn log_new_events(&self, count: u64) {
        let Some(sim) = &self.sim else { return };
        let log = sim.event_log();
        let shown = (count as usize).min(log.len());
        for e in log.iter().skip(log.len() - shown) {
            let at = self.experiment.start_time + e.time;
            self.log(Status::Ok, "logEvents", &format!("t = {at:.9} s: {:?}, now {:?} (delta = {:.6e} rad)", e.kind, e.mode, e.delta));
        }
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
        let phase = match self.phase {
            Instantiated => SavedPhase::Instantiated,
            InitializationMode => SavedPhase::InitializationMode,
            StepComplete => SavedPhase::StepComplete,
            Terminated => SavedPhase::Terminated,
            other => return Err(format!("no FMU state can be taken in phase {other:?}")),
        };
        let meta = Meta {
            phase,
            start_time: self.experiment.start_time,
            stop_time: self.experiment.stop_time,
            tolerance: self.experiment.tolerance,
            inputs: self.inputs,
            last_successful_time: self.last_successful_time,
        };
        let sim = self.simulation()?;
        Ok(state::encode(&meta, sim))
    }

    /// Saves the current state into the handle `existing` (one handed out before) or a new
    /// one; returns the handle.
    pub fn get_state(&mut self, existing: Option<usize>) -> Result<usize, Rejection> {
        if let Some(handle) = existing {
            if !self.saved.contains_key(&handle) {
                return Err(format!("{handle:#x} is not an FMU state of this instance"));
            }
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
        let (meta, sim) = state::decode(self.saved_bytes(handle)?)?;
        self.phase = match meta.phase {
            SavedPhase::Instantiated => Instantiated,
            SavedPhase::InitializationMode => InitializationMode,
            SavedPhase::StepComplete => StepComplete,
            SavedPhase::Terminated => Terminated,
        };
        self.params = sim.params().clone();
        self.inputs = meta.inputs;
        self.inputs_pending = true;
        self.experiment = Experiment { start_time: meta.start_time, stop_time: meta.stop_time, tolerance: meta.tolerance };
        self.sim = Some(sim);
        self.outputs = None;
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
        state::decode(bytes)?;
        Ok(self.keep(existing, bytes.to_vec()))
    }
}
