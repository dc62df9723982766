//! One FMI 3.0 Co-Simulation instance over any [`Model`], in safe Rust. The C layer
//! ([`super`]) converts pointers, checks the phase against the FMI 3.0 CS table of
//! [`crate::phases`] (and the condition of its cell, [`Instance::check_phase`]), takes the
//! table's transition after each successful call, catches panics and calls the importer's
//! intermediate-update callback between the pieces of a step ([`Progress`]).
//!
//! Conventions (the documented behaviour, docs/fmi3.md):
//! - a rejected call returns fmi3Error with a logged reason and has no effect;
//! - a step the model cannot complete returns fmi3Error with the reason logged and leads to
//!   Terminated (FMI 3.0 §4.2.1: early return "must not be used to signal that the requested step
//!   was not completed due to an error"); outputs stay readable, an FMU state settable;
//! - events: see [`Instance::continue_step`].

use super::{event_indicator_index, TIME_VR};
use crate::fmu_state::FmuStates;
use crate::guard::Guarded;
use crate::log::{LogSink, Logger};
use crate::model::{Fmi3Capabilities, Instantiation, Model, Rejection, Stage, Stop, Until};
use crate::phases::{table, Condition, Function, Interface, Internal, Phase, PhaseTable, TransitionContext};
use crate::shared::{self, Core, Face};
use crate::state::{Meta, SavedPhase};
use crate::status::Status;
use crate::variables::{Causality, Kind, Variability, Variable};

/// What a call returns when it is not rejected.
pub type Outcome = Result<Status, Rejection>;

/// FMI 3.0's names in messages.
pub const FACE: Face = Face { exit_initialization: "fmi3ExitInitializationMode", kind_name };

/// The FMI 3.0 type of each kind of the table (FMI 2.0 Real, Integer, Boolean map to Float64,
/// Int32, Boolean).
pub fn kind_name(kind: Kind) -> &'static str {
    match kind {
        Kind::Real => "Float64",
        Kind::Integer => "Int32",
        Kind::Boolean => "Boolean",
        Kind::String => "String",
    }
}

/// A call's success.
fn ok(_: ()) -> Status {
    Status::Ok
}

/// How often an event's discrete update may ask for another before the step gives up.
const MAX_DISCRETE_UPDATES: usize = 8;

/// What fmi3InstantiateCoSimulation said about the importer.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Importer {
    pub event_mode_used: bool,
    pub early_return_allowed: bool,
    /// It gave an fmi3IntermediateUpdateCallback.
    pub intermediate_update: bool,
}

impl Importer {
    /// What an instance refuses of a state its table allows: one taken in Event Mode where
    /// Event Mode is not used.
    fn accepts(self, meta: &Meta) -> Result<(), Rejection> {
        if meta.phase == SavedPhase::EventMode && !self.event_mode_used {
            return Err(
                "the FMU state was taken in Event Mode, which this instance does not use (eventModeUsed = false)"
                    .into(),
            );
        }
        Ok(())
    }
}

/// Is `v` marked intermediateUpdate = "true" in the FMI 3.0 description (the generator's
/// `build::marks_intermediate_update`): a continuous Float64 output, or a continuous input the
/// model names in [`Fmi3Capabilities::intermediate_inputs`].
pub fn intermediate_update(v: &Variable, capabilities: &Fmi3Capabilities) -> bool {
    let continuous = v.kind == Kind::Real && v.variability == Variability::Continuous;
    match v.causality {
        Causality::Output => continuous,
        Causality::Input => continuous && capabilities.intermediate_inputs.contains(&v.name),
        _ => false,
    }
}

/// What fmi3InstantiateCoSimulation's requiredIntermediateVariables asked for (FMI 3.0.2
/// §4.2.2), checked there.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct IntermediateVariables {
    /// Every listed variable: readable in the callback.
    readable: Vec<u32>,
    /// The listed inputs marked intermediateUpdate = "true": settable in the callback when it
    /// says intermediateVariableSetRequested.
    settable: Vec<u32>,
}

/// What the current intermediate-update callback was told.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Callback {
    get_allowed: bool,
    set_requested: bool,
}

/// The output arguments of fmi3DoStep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepResult {
    pub event_handling_needed: bool,
    pub terminate_simulation: bool,
    pub early_return: bool,
    pub last_successful_time: f64,
}

/// Where a step stands when the instance gives control back to the C layer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Progress {
    Done(StepResult),
    /// The model failed on the way (logged): fmi3DoStep returns fmi3Error.
    Failed,
    /// The step spent the work budget and was taken back (logged): fmi3DoStep returns
    /// fmi3Discard.
    Discarded,
    /// Stopped at an event: the C layer calls the importer's callback, then
    /// [`Instance::intermediate_update_returned`].
    IntermediateUpdate {
        time: f64,
        can_return_early: bool,
        /// intermediateVariableGetAllowed: the variables hold their values at `time`.
        get_allowed: bool,
        /// intermediateVariableSetRequested: the importer listed intermediate inputs.
        set_requested: bool,
    },
}

/// A step between its pieces.
#[derive(Clone, Copy, Debug)]
struct Step {
    /// currentCommunicationPoint + communicationStepSize.
    end: f64,
    /// Where the step ends: `end`, or earlier where the importer asked for an early return.
    stop_at: f64,
    /// The event the intermediate update is about.
    event_time: Option<f64>,
    /// The FMU handled an event on the way (Event Mode is asked for at the end).
    events_inside: bool,
}

pub struct Instance<M: Model> {
    name: String,
    /// Co-Simulation or Model Exchange: whose phase table the calls follow.
    interface: Interface,
    logger: Logger,
    phase: Phase,
    /// The phase of the FMU state that fmi3SetFMUState just restored, for its transition.
    restored_phase: Option<Phase>,
    importer: Importer,
    core: Core<M>,
    step: Option<Step>,
    intermediate: IntermediateVariables,
    /// Inside the importer's callback: what it was told.
    callback: Option<Callback>,
}

impl<M: Model> Instance<M> {
    pub fn new(
        name: &str,
        sink: Box<dyn LogSink>,
        logging_on: bool,
        resource_location: Option<&str>,
        importer: Importer,
        interface: Interface,
    ) -> Result<Instance<M>, Rejection> {
        if importer.event_mode_used && !M::fmi3_capabilities().has_event_mode {
            return Err("eventModeUsed = true, but this FMU has no Event Mode (hasEventMode = false)".into());
        }
        let model = M::instantiate(&Instantiation {
            instance_name: name,
            resource_location,
            model_exchange: interface == Interface::Fmi3ModelExchange,
        })?;
        Ok(Instance {
            name: name.to_string(),
            interface,
            logger: Logger::new(sink, M::description(), logging_on),
            phase: Phase::Instantiated,
            restored_phase: None,
            importer,
            core: Core::new(FACE, model),
            step: None,
            intermediate: IntermediateVariables::default(),
            callback: None,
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

    /// The Model Exchange calls that both faces share (states, derivatives, indicators).
    pub fn exchange(&mut self) -> &mut Core<M> {
        &mut self.core
    }

    pub fn model(&self) -> &M {
        &self.core.model
    }

    pub fn importer(&self) -> Importer {
        self.importer
    }

    fn internal_transition(&mut self, what: Internal) {
        self.phase =
            self.phase_table().after_internal(self.phase, what).expect("a transition of the FMI 3.0 CS machine");
    }

    /// Checks requiredIntermediateVariables: every value reference must be known (else the
    /// instantiation fails). Variables the schema does not let be marked intermediateUpdate
    /// (Int32 and Boolean outputs, parameters, `time`, the event indicators) are accepted with
    /// a warning naming them: the callback reads their current values, before the event at
    /// its instant is handled.
    pub fn require_intermediate(&mut self, vrs: &[u32]) -> Result<(), Rejection> {
        let capabilities = Self::capabilities();
        let indicators = M::description().event_indicators;
        let mut unmarked = Vec::new();
        let mut wanted = IntermediateVariables::default();
        for &vr in vrs {
            if vr == TIME_VR {
                unmarked.push(format!("`time` (value reference {vr})"));
            } else if event_indicator_index(vr).is_some_and(|i| i < indicators) {
                unmarked.push(format!("event indicator (value reference {vr})"));
            } else {
                let v = M::description()
                    .by_vr(vr)
                    .ok_or_else(|| format!("requiredIntermediateVariables: unknown value reference {vr}"))?;
                if !intermediate_update(v, &capabilities) {
                    unmarked.push(v.describe());
                } else if v.causality == Causality::Input {
                    wanted.settable.push(vr);
                }
            }
            wanted.readable.push(vr);
        }
        if !unmarked.is_empty() {
            let message = format!(
                "requiredIntermediateVariables: {} not marked intermediateUpdate = \"true\" (the schema allows it \
                 for continuous Float64 variables only); accepted: the intermediate-update callback reads their \
                 current values",
                unmarked.join(", ")
            );
            self.log(Status::Warning, "logStatusWarning", &message);
        }
        self.intermediate = wanted;
        Ok(())
    }

    /// In Intermediate Update Mode only the listed variables may be read, and only when the
    /// callback was told intermediateVariableGetAllowed; `set`: only listed intermediate inputs
    /// when it was told intermediateVariableSetRequested (FMI 3.0.2 §4.2.2).
    fn check_intermediate(&self, vrs: &[u32], set: bool) -> Result<(), Rejection> {
        let Some(callback) = self.callback.filter(|_| self.phase == Phase::IntermediateUpdateMode) else {
            return Ok(());
        };
        let (allowed, listed, what) = if set {
            (callback.set_requested, &self.intermediate.settable, "intermediateVariableSetRequested")
        } else {
            (callback.get_allowed, &self.intermediate.readable, "intermediateVariableGetAllowed")
        };
        let mode = "in IntermediateUpdateMode";
        if !allowed {
            return Err(format!("{mode}: the intermediate-update callback was called with {what} = false"));
        }
        match vrs.iter().find(|vr| !listed.contains(vr)) {
            Some(vr) if set => Err(format!(
                "{mode}: value reference {vr} is no input with intermediateUpdate = \"true\" listed in \
                 requiredIntermediateVariables"
            )),
            Some(vr) => Err(format!("{mode}: value reference {vr} is not listed in requiredIntermediateVariables")),
            None => Ok(()),
        }
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Outcome {
        self.logger.set_debug_logging(on, categories).map(ok)
    }

    pub fn enter_initialization_mode(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Outcome {
        self.core.setup_experiment(tolerance, start_time, stop_time).map(ok)
    }

    pub fn exit_initialization_mode(&mut self) -> Outcome {
        self.core.model.exit_initialization_mode().map(ok)
    }

    /// Back to the state after instantiation (handed-out FMU states stay valid).
    pub fn reset(&mut self) -> Outcome {
        self.core.reset();
        self.step = None;
        Ok(Status::Ok)
    }

    fn stage(&self) -> Stage {
        if matches!(self.phase, Phase::Instantiated | Phase::InitializationMode) {
            Stage::Setup
        } else {
            Stage::Simulation
        }
    }

    // ---- variables ------------------------------------------------------------------------

    /// Refuses values of a type that no variable has (Float32, Int8, …, Binary): every value
    /// reference is unknown or of another type.
    pub fn refuse_type(&self, vrs: &[u32], type_name: &str) -> Outcome {
        let Some(&vr) = vrs.first() else { return Ok(Status::Ok) };
        if vr == TIME_VR {
            return Err(format!("`time` (value reference {TIME_VR}) is a Float64 variable, not {type_name}"));
        }
        let v = M::description().by_vr(vr).ok_or_else(|| format!("unknown value reference {vr}"))?;
        Err(format!("{} is a {} variable, not {type_name}", v.describe(), kind_name(v.kind)))
    }

    pub fn get_float64(&mut self, vrs: &[u32], out: &mut [f64]) -> Outcome {
        self.check_intermediate(vrs, false)?;
        if !vrs.iter().any(|&vr| vr >= TIME_VR) {
            return self.core.get_reals(vrs, out).map(ok);
        }
        // The layer's variables (time, the event indicators) among the others: one by one.
        let model_vrs: Vec<u32> = vrs.iter().copied().filter(|&vr| vr < TIME_VR).collect();
        shared::check_readable::<M>(&FACE, &model_vrs, Kind::Real)?;
        let indicators = M::description().event_indicators;
        let mut z = Vec::new();
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            if vr == TIME_VR {
                *slot = self.core.model.time()?;
            } else if let Some(i) = event_indicator_index(vr).filter(|&i| i < indicators) {
                // A local variable: readable in every interface (FMI 3.0.2 §2.4.7.4, one
                // description holds ME and CS); in CS the event functions' current values.
                if z.is_empty() {
                    z = vec![0.0; indicators];
                    self.core.event_indicators(&mut z)?;
                }
                *slot = z[i];
            } else if vr > TIME_VR {
                return Err(format!("unknown value reference {vr}"));
            } else {
                self.core.model.get_reals(&[vr], std::slice::from_mut(slot))?;
            }
        }
        Ok(Status::Ok)
    }

    pub fn get_int32(&mut self, vrs: &[u32], out: &mut [i32]) -> Outcome {
        self.check_intermediate(vrs, false)?;
        self.core.get_integers(vrs, out, |v| v.clamp(i32::MIN.into(), i32::MAX.into()) as i32).map(ok)
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Outcome {
        self.check_intermediate(vrs, false)?;
        self.core.get_booleans(vrs, out, |v| v).map(ok)
    }

    pub fn get_string(&mut self, vrs: &[u32]) -> Outcome {
        self.check_intermediate(vrs, false)?;
        self.core.get_strings(vrs).map(ok)
    }

    /// `time` is refused before the table's checks: it is not in the table.
    fn refuse_time(vrs: &[u32]) -> Result<(), Rejection> {
        if vrs.contains(&TIME_VR) {
            return Err(format!("`time` (value reference {TIME_VR}) is the independent variable and cannot be set"));
        }
        Ok(())
    }

    pub fn set_float64(&mut self, vrs: &[u32], values: &[f64]) -> Outcome {
        Self::refuse_time(vrs)?;
        self.check_intermediate(vrs, true)?;
        self.core.set_reals(self.stage(), vrs, values).map(ok)
    }

    pub fn set_int32(&mut self, vrs: &[u32], values: &[i32]) -> Outcome {
        Self::refuse_time(vrs)?;
        self.check_intermediate(vrs, true)?;
        self.core.set_integers(self.stage(), vrs, values).map(ok)
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Outcome {
        Self::refuse_time(vrs)?;
        self.check_intermediate(vrs, true)?;
        self.core.set_booleans(self.stage(), vrs, values).map(ok)
    }

    pub fn set_string(&mut self, vrs: &[u32]) -> Outcome {
        Self::refuse_time(vrs)?;
        self.check_intermediate(vrs, true)?;
        self.core.set_strings(self.stage(), vrs).map(ok)
    }

    /// The Float64 outputs' derivatives, as FMI 2.0's (`Core::get_output_derivatives`); in
    /// Intermediate Update Mode of the listed variables only (FMI 3.0.2 §4.2.2), at the event's
    /// instant before its switch, as the values there.
    pub fn get_output_derivatives(&mut self, vrs: &[u32], orders: &[u32], out: &mut [f64]) -> Outcome {
        self.check_intermediate(vrs, false)?;
        if let Some(vr) = vrs.iter().find(|&&vr| vr >= TIME_VR) {
            return Err(format!(
                "value reference {vr} (`time` or an event indicator) is not an output: it has no output derivatives"
            ));
        }
        self.core.get_output_derivatives(vrs, orders, out).map(ok)
    }

    // ---- stepping and events --------------------------------------------------------------

    fn capabilities() -> Fmi3Capabilities {
        M::fmi3_capabilities()
    }

    /// Does the importer use Event Mode (and the model have one)?
    fn event_mode(&self) -> bool {
        self.importer.event_mode_used && Self::capabilities().has_event_mode
    }

    fn may_return_early(&self) -> bool {
        self.importer.early_return_allowed && Self::capabilities().might_return_early_from_do_step
    }

    fn calls_back(&self) -> bool {
        self.importer.intermediate_update && Self::capabilities().provides_intermediate_update
    }

    /// May this step stop at events: to return early there, to call the importer back, or to
    /// tell it of the event at the end of the step?
    fn until(&self) -> Until {
        if self.may_return_early() || self.calls_back() || self.event_mode() {
            Until::FirstEvent
        } else {
            Until::Target
        }
    }

    /// fmi3DoStep's arguments, checked; the step then runs in [`Instance::continue_step`].
    pub fn begin_step(&mut self, point: f64, h: f64) -> Result<(), Rejection> {
        let end = self.core.step_end(point, h)?;
        // Without early return a step that spends the work budget is rolled back (fmi3Discard).
        self.core.model.begin_communication_step(!self.may_return_early());
        self.step = Some(Step { end, stop_at: end, event_time: None, events_inside: false });
        Ok(())
    }

    /// Steps on, to the end of the step or to the next event (docs/fmi3.md, after FMI 3.0.2
    /// §4.1.3 Early Return, §4.2.1 fmi3DoStep, §4.2.2 Intermediate Update Mode, and the FMI
    /// guide's "Early Return" and "Event-Handling in Co-Simulation"):
    /// - neither early return, callback nor Event Mode: through every event to the end, as FMI
    ///   2.0;
    /// - with the importer's callback: at each event it is called with `canReturnEarly`; the
    ///   step ends where it asks to return ([`Instance::intermediate_update_returned`]), and
    ///   goes on through the event otherwise;
    /// - with early return allowed and no callback: the step ends at the first event, with
    ///   `earlyReturn` and `lastSuccessfulTime` = the event's time; with Event Mode before the
    ///   event's discrete update (`eventHandlingNeeded`), without it after (the FMU handled it);
    /// - Event Mode where the step does not end at an event: the FMU handles the event itself,
    ///   steps on to the end and sets `eventHandlingNeeded` there (its time has passed).
    ///
    /// The next step starts at the event and goes past it (no return at the same instant).
    pub fn continue_step(&mut self) -> Result<Progress, Rejection> {
        let until = self.until();
        loop {
            let step = self.step.ok_or("no step is in progress")?;
            let advance = self.core.model.advance_to(step.stop_at, until, &self.logger)?;
            return match advance.stop {
                Stop::Reached => {
                    let needed = step.events_inside && self.event_mode();
                    Ok(Progress::Done(self.finish(step.stop_at, needed)))
                }
                Stop::WorkBudget(why) => self.out_of_budget(step, advance.time, &why),
                Stop::Failed(why) => {
                    self.step = None;
                    self.core.last_successful_time = advance.time;
                    let message =
                        format!("fmi3DoStep: the step to {} s failed at {} s: {why}", step.stop_at, advance.time);
                    self.log(Status::Error, "logStatusError", &message);
                    Ok(Progress::Failed)
                }
                Stop::Event if until == Until::Target => {
                    Err("the model stopped at an event it was not asked to stop at".into())
                }
                Stop::Event if self.calls_back() => {
                    self.step = Some(Step { event_time: Some(advance.time), ..step });
                    self.internal_transition(Internal::IntermediateUpdate);
                    let can_return_early = self.importer.early_return_allowed
                        && Self::capabilities().can_return_early_after_intermediate_update;
                    let callback =
                        Callback { get_allowed: true, set_requested: !self.intermediate.settable.is_empty() };
                    self.callback = Some(callback);
                    Ok(Progress::IntermediateUpdate {
                        time: advance.time,
                        can_return_early,
                        get_allowed: callback.get_allowed,
                        set_requested: callback.set_requested,
                    })
                }
                Stop::Event if self.may_return_early() => self.return_at_event(advance.time),
                Stop::Event => {
                    self.step_through_event()?;
                    continue;
                }
            };
        }
    }

    /// The step spent the model's work budget at `time` (docs/fmi3.md, "Bounded work"): with
    /// early return allowed it returns early there (the state is valid; FMI 3.0.2 §4.2.1 lets
    /// the FMU end a step before its end when the importer allows it); otherwise the step is
    /// rolled back and fmi3Discard returned, which §2.2.3 defines as "not successful and the
    /// FMU is in the same state as before the call" — the importer may retry with a shorter
    /// step.
    fn out_of_budget(&mut self, step: Step, time: f64, why: &str) -> Result<Progress, Rejection> {
        if self.may_return_early() {
            let message = format!("fmi3DoStep: returned early at {time} s, before {} s: {why}", step.stop_at);
            self.log(Status::Warning, "logStatusWarning", &message);
            return Ok(Progress::Done(self.finish(time, self.event_mode() && step.events_inside)));
        }
        self.core.model.roll_back_step()?;
        self.step = None;
        let message = format!(
            "fmi3DoStep: the step to {} s stopped at {time} s and was taken back (fmi3Discard: the FMU is where \
             it was before the call; a shorter step, or early return, goes on): {why}",
            step.stop_at
        );
        self.log(Status::Discard, "logStatusDiscard", &message);
        Ok(Progress::Discarded)
    }

    /// The importer's callback returned with its request; Ok(None): step on with
    /// [`Instance::continue_step`].
    pub fn intermediate_update_returned(
        &mut self,
        requested: bool,
        requested_time: f64,
    ) -> Result<Option<Progress>, Rejection> {
        if self.phase != Phase::IntermediateUpdateMode {
            return Err(format!(
                "the instance left Intermediate Update Mode during the callback (now {:?})",
                self.phase
            ));
        }
        self.internal_transition(Internal::IntermediateUpdateReturned);
        self.callback = None;
        let mut step = self.step.ok_or("no step is in progress")?;
        let event = step.event_time.take().ok_or("no event is being reported")?;
        let may_return =
            self.importer.early_return_allowed && Self::capabilities().can_return_early_after_intermediate_update;
        if requested && may_return {
            // A time at or before the event (or none) is the event: the FMU is there already.
            if requested_time.is_nan() || requested_time <= event {
                return self.return_at_event(event).map(Some);
            }
            // Never past the end, nor past a return asked for at an earlier event.
            step.stop_at = requested_time.min(step.stop_at);
        }
        self.step = Some(step);
        self.step_through_event()?;
        Ok(None)
    }

    /// The FMU handles the event it stopped at and the step goes on.
    fn step_through_event(&mut self) -> Result<(), Rejection> {
        self.handle_event()?;
        if let Some(step) = self.step.as_mut() {
            step.events_inside = true;
        }
        Ok(())
    }

    /// The step ends at the event at `time`: early, before its discrete update where the
    /// importer uses Event Mode, after it otherwise.
    fn return_at_event(&mut self, time: f64) -> Result<Progress, Rejection> {
        if !self.importer.event_mode_used {
            self.handle_event()?;
        }
        Ok(Progress::Done(self.finish(time, self.importer.event_mode_used)))
    }

    /// The FMU handles an event itself (no Event Mode, or it steps on through it).
    fn handle_event(&mut self) -> Result<(), Rejection> {
        for _ in 0..MAX_DISCRETE_UPDATES {
            if !self.core.model.update_discrete_states(&self.logger)?.needs_another {
                return Ok(());
            }
        }
        Err(format!("the event's discrete update asked for another {MAX_DISCRETE_UPDATES} times"))
    }

    fn finish(&mut self, time: f64, event_handling_needed: bool) -> StepResult {
        let end = self.step.take().map_or(time, |s| s.end);
        self.core.last_successful_time = time;
        StepResult {
            event_handling_needed,
            terminate_simulation: false,
            early_return: time < end,
            last_successful_time: time,
        }
    }

    /// fmi3UpdateDiscreteStates in Event Mode: the event the last step ended at (if any) is
    /// handled now.
    pub fn update_discrete_states(&mut self) -> Result<crate::model::DiscreteUpdate, Rejection> {
        self.core.model.update_discrete_states(&self.logger)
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
        let importer = self.importer;
        self.restored_phase = Some(self.core.set_state(self.phase_table(), handle, |meta| importer.accepts(meta))?);
        Ok(Status::Ok)
    }

    /// A new handle for serialized bytes, checked completely first.
    fn deserialize_state(&mut self, bytes: &[u8], existing: Option<usize>) -> Result<usize, Rejection> {
        let importer = self.importer;
        self.core.deserialize_state(self.phase_table(), bytes, existing, |meta| importer.accepts(meta))
    }
}

impl<M: Model> Guarded for Instance<M> {
    fn logger(&self) -> &Logger {
        &self.logger
    }

    /// Checks the phase for `function` and the condition of the table's cell, where the
    /// standard allows the call only for some FMUs or importers.
    fn check_phase(&self, function: Function) -> Result<(), Rejection> {
        let table = self.phase_table();
        table.check(function, self.phase).map_err(|e| format!("illegal call sequence: {e}"))?;
        let refused = match table.condition(function, self.phase) {
            Some(Condition::EventModeUsed) if !self.importer.event_mode_used => {
                "fmi3InstantiateCoSimulation had eventModeUsed = false"
            }
            Some(Condition::HasStructuralParameters | Condition::HasTunableStructuralParameters) => {
                "the FMU has no structural parameters"
            }
            Some(Condition::ProvidesEvaluateDiscreteStates) => "providesEvaluateDiscreteStates is false",
            Some(Condition::TunableClock) => "the FMU has no Clocks",
            // The others concern single variables: the getters and setters check them (in
            // Intermediate Update Mode `check_intermediate`).
            _ => return Ok(()),
        };
        Err(format!("{function} is not allowed in phase {}: {refused}", self.phase.name(table.interface())))
    }

    /// Takes the table's transition of `function` having returned `status`.
    fn transition(&mut self, function: Function, status: Status) {
        let context = TransitionContext {
            event_mode_used: self.importer.event_mode_used,
            restored_phase: self.restored_phase.take(),
        };
        self.phase = self.phase_table().after(function, self.phase, status, &context);
    }
}
