//! `Simulation`: the one stepping engine that the command line, the FMU and the dashboard step.
//!
//! The integrator keeps its own step sequence; `advance_to(t)` takes steps until one reaches
//! past t and reads the outputs at t from that step's dense output, so the outputs at a time do
//! not depend on how the caller sliced the way there. Inside every accepted step the event
//! functions of the current mode are searched on the dense output ([`crate::solver::events`]);
//! the step is cut at the first event, the mode switched, and integration restarts from the
//! located state. Only a changed input (or a restored state) restarts it anywhere else.

mod outputs;
mod snapshot;

use std::collections::VecDeque;

pub use outputs::{Outputs, RegimeSample, RegimeSignals, OUTPUT_COUNT, OUTPUT_NAMES};
pub use snapshot::{StateError, STATE_VERSION};

use crate::model::{EventFn, EventKind, InputError, Inputs, Mode, Model, Motion, ParamError, Params, State, DELTA};
use crate::solver::dop853::Dop853;
use crate::solver::events::{first_negative_polynomial, first_negative_sampled, locate_crossing};
use crate::solver::{Accepted, Control, Dense, Integrator, Method, SolverError, Stats, Tolerances, MAX_DEGREE};

/// The integration method of the engine.
pub type EngineMethod = Dop853<4>;

/// How many events the log keeps (the oldest are dropped; the counters keep counting).
pub const EVENT_LOG_CAPACITY: usize = 4096;

/// Cascaded switches allowed at one instant before the model is declared chattering.
const MAX_SWITCHES_AT_ONE_INSTANT: usize = 8;

/// Samples per step for event functions that are not affine in the state.
const NONLINEAR_EVENT_SAMPLES: usize = 16;

/// A step is searched for an affine event on its dense output unless the event function's
/// cubic Hermite interpolant (ends and end slopes, known before the dense output is built)
/// stays above this share of its own variation over the step. The dense output differs from
/// that cubic by a term of higher order in the step; the test in this module measures it at
/// most 1.3e-2 of the variation over the paper's stop and six neighbours (b, p, X[2], X[3]),
/// so the margin is some 40 times what it guards against.
const EVENT_FREE_MARGIN: f64 = 0.5;

/// … and above this many local-error tolerances of the event function (a function that hovers
/// at the boundary is always searched).
const EVENT_FREE_TOLERANCES: f64 = 1e3;

/// Integrator settings of a simulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverOptions {
    /// Relative tolerance of the local error.
    pub rtol: f64,
    /// Largest internal step [s].
    pub max_step: f64,
    /// Most integration steps one `advance_to` may take before giving up (a stiff or
    /// nonsensical parameter set must end in an error, not in a call that never returns).
    pub max_steps_per_advance: u64,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions { rtol: 1e-9, max_step: 0.05, max_steps_per_advance: 2_000_000 }
    }
}

impl SolverOptions {
    /// Settings an integration can run with: 0 < rtol < 1e-2 and max_step > 0 (NaN fails).
    pub fn validate(&self) -> Result<(), SimError> {
        let usable = self.rtol > 0.0 && self.rtol < 1e-2 && self.max_step > 0.0;
        if usable {
            Ok(())
        } else {
            Err(SimError::BadOptions(*self))
        }
    }

    /// The step-size control these options ask for.
    pub fn control(&self) -> Control {
        Control { max_step: self.max_step, ..Control::default() }
    }

    fn tolerances(&self) -> Tolerances<4> {
        // Absolute floors per component [θ1 rad, δ rad, ω1 rad/s, ω2 rad/s]: δ lives on the scale
        // of the clearance (1e-2 rad), the others on the scale of one unit.
        Tolerances { rtol: self.rtol, atol: State::new(1.0, 1e-2, 1.0, 1.0) * self.rtol }
    }
}

/// What went wrong while simulating.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error("integrator: {0}")]
    Solver(#[from] SolverError),
    #[error("input {0}")]
    Input(#[from] InputError),
    #[error("input solver options: rtol must be in (0, 1e-2) and max_step > 0 (got {0:?})")]
    BadOptions(SolverOptions),
    /// A start state [θ1, δ, ω1, ω2] with a non-finite component.
    #[error("input start state {0:?} is not finite")]
    NonFiniteStart([f64; 4]),
    #[error("input time {0} is not finite")]
    NonFiniteTime(f64),
    #[error("input sample rate {0} Hz must be a positive number")]
    BadSampleRate(f64),
    /// Asked to go back in time.
    #[error("cannot advance to t = {requested} s: the simulation is already at {now} s")]
    BackInTime { now: f64, requested: f64 },
    /// Too many switches at one instant (a Zeno or chattering configuration).
    #[error("more than {max} mode switches at t = {t} s (chattering)", max = MAX_SWITCHES_AT_ONE_INSTANT)]
    Chattering { t: f64 },
    #[error("state: {0}")]
    BadState(#[from] StateError),
    /// The whole run took more integration steps (attempts, rejected ones included) than the
    /// budget set with [`Simulation::set_work_budget`].
    #[error(
        "work budget spent: {steps} integration steps by t = {t} s (the limit of one run; the parameters make the system too stiff for an explicit integrator)"
    )]
    WorkBudget { t: f64, steps: u64 },
    /// More than `max_steps_per_advance` steps in one call.
    #[error(
        "gave up at t = {t} s after {steps} steps in one advance (the parameters make the system too stiff for an explicit integrator)"
    )]
    TooMuchWork { t: f64, steps: u64 },
    /// [`Simulation::rest_to`] where the simulation is not at rest.
    #[error("not at rest at t = {t} s")]
    NotAtRest { t: f64 },
}

/// A simulation to go back to ([`Simulation::checkpoint`]).
#[derive(Clone, Debug)]
pub struct Checkpoint<M: Method<4> = EngineMethod> {
    sim: Simulation<M>,
    events: u64,
}

/// The target of an `advance_to` from time `now`: finite and not in the past.
pub(crate) fn check_advance_time(now: f64, t: f64) -> Result<(), SimError> {
    if !t.is_finite() {
        return Err(SimError::NonFiniteTime(t));
    }
    if t < now {
        return Err(SimError::BackInTime { now, requested: t });
    }
    Ok(())
}

/// One located event.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventRecord {
    pub time: f64,
    pub kind: EventKind,
    /// The mode after the switch.
    pub mode: Mode,
    /// δ at the located event, before the boundary coordinate is pinned [rad]: for contact
    /// switches it differs from ±b only by the location error.
    pub delta: f64,
}

/// The piece of the current step that the outputs are read from: [t0, t_end], with the
/// switch that ends it (if an event cut the step there).
#[derive(Clone, Copy, Debug)]
struct Segment {
    dense: SegmentDense,
    t_end: f64,
    y_end: State,
    pending: Option<EventKind>,
}

/// A step's dense output, built only when something reads inside the step: an event may lie
/// in it, or the simulation stops in it. An event-free step passed on the way skips its three
/// dense-output stages.
#[derive(Clone, Copy, Debug)]
enum SegmentDense {
    Built(Dense<4>),
    /// The integrator's last accepted step, whose stages it still holds.
    Deferred(Accepted<4>),
}

impl Segment {
    /// The step's size (what a restart after it seeds the next integrator with).
    fn h(&self) -> f64 {
        match &self.dense {
            SegmentDense::Built(dense) => dense.h,
            SegmentDense::Deferred(step) => step.h,
        }
    }
}

/// The brake corner in time.
#[derive(Clone, Debug)]
pub struct Simulation<M: Method<4> = EngineMethod> {
    model: Model,
    options: SolverOptions,
    inputs: Inputs,
    mode: Mode,
    /// The time the outputs are at.
    time: f64,
    integrator: Integrator<M, 4>,
    segment: Option<Segment>,
    contact_switches: u64,
    all_events: u64,
    standstill_time: Option<f64>,
    /// Contact switches counted when the rotor first stuck.
    standstill_switches: Option<u64>,
    log: VecDeque<EventRecord>,
    /// Work of integrators already replaced by restarts.
    past_stats: Stats,
    /// Most integration steps the whole run may take (`None`: no limit).
    work_budget: Option<u64>,
}

impl<M: Method<4>> Simulation<M> {
    /// A simulation of the paper's stop from t = 0 with these parameters and the nominal
    /// pressure as input.
    pub fn new(params: Params, options: SolverOptions) -> Result<Self, SimError> {
        let inputs = Inputs { p_r: params.p_nom, t_ext: 0.0 };
        Self::with_inputs(params, inputs, options)
    }

    pub fn with_inputs(params: Params, inputs: Inputs, options: SolverOptions) -> Result<Self, SimError> {
        Self::from_state(params, inputs, options, None)
    }

    /// A simulation from a chosen start state [θ1, δ, ω1, ω2] (`None`: the paper's start,
    /// mid-clearance at Ω0); the mode follows from the state.
    pub fn from_state(
        params: Params,
        inputs: Inputs,
        options: SolverOptions,
        start: Option<State>,
    ) -> Result<Self, SimError> {
        inputs.validate()?;
        options.validate()?;
        let model = Model::new(params)?;
        let y0 = start.unwrap_or_else(|| model.initial_state());
        if !y0.iter().all(|v| v.is_finite()) {
            return Err(SimError::NonFiniteStart(y0.into()));
        }
        let mode = model.initial_mode(&inputs, &y0);
        let integrator = Self::start_integrator(&model, &mode, &inputs, &options, 0.0, y0, None);
        Ok(Simulation {
            model,
            options,
            inputs,
            mode,
            time: 0.0,
            integrator,
            segment: None,
            contact_switches: 0,
            all_events: 0,
            standstill_time: None,
            standstill_switches: None,
            log: VecDeque::new(),
            past_stats: Stats::default(),
            work_budget: None,
        })
    }

    fn start_integrator(
        model: &Model,
        mode: &Mode,
        inputs: &Inputs,
        options: &SolverOptions,
        t: f64,
        y: State,
        h_guess: Option<f64>,
    ) -> Integrator<M, 4> {
        let mut rhs = |_t: f64, y: &State| model.rhs(mode, inputs, y);
        Integrator::new(&mut rhs, t, y, h_guess, options.tolerances(), options.control())
    }

    pub fn model(&self) -> &Model {
        &self.model
    }
    pub fn params(&self) -> &Params {
        &self.model.params
    }
    pub fn options(&self) -> SolverOptions {
        self.options
    }
    pub fn inputs(&self) -> Inputs {
        self.inputs
    }
    pub fn mode(&self) -> Mode {
        self.mode
    }
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Contact switches (crossings of |δ| = b) so far.
    pub fn contact_switches(&self) -> u64 {
        self.contact_switches
    }
    /// All mode switches so far (contact, stick and slip).
    pub fn all_events(&self) -> u64 {
        self.all_events
    }
    /// When the rotor first came to rest and stuck (the end of a stop).
    pub fn standstill_time(&self) -> Option<f64> {
        self.standstill_time
    }
    /// Contact switches up to the rotor's first standstill (the paper's count "over the stop").
    pub fn standstill_switches(&self) -> Option<u64> {
        self.standstill_switches
    }
    /// The most recent events, oldest first (at most [`EVENT_LOG_CAPACITY`]).
    pub fn event_log(&self) -> &VecDeque<EventRecord> {
        &self.log
    }
    /// Integrator work so far.
    pub fn stats(&self) -> Stats {
        let mut total = self.past_stats;
        total += self.integrator.stats();
        total
    }

    /// Limits the integration steps of the whole run (attempts, rejected ones included, from
    /// t = 0): past it, advancing fails with [`SimError::WorkBudget`]. A stiff parameter set
    /// (e.g. a flywheel a billion times lighter than the rotor) then fails in bounded time
    /// where `max_steps_per_advance` alone lets a run sampled at a fine rate go on for hours.
    /// Not part of a saved state.
    pub fn set_work_budget(&mut self, steps: Option<u64>) {
        self.work_budget = steps;
    }

    /// Integration steps so far (attempts, rejected ones included): what
    /// [`Simulation::set_work_budget`] counts.
    pub fn work_done(&self) -> u64 {
        let done = self.stats();
        done.accepted + done.rejected
    }

    /// At rest: no switch pending and the state a fixed point of the integrator in the current
    /// mode — its derivative exactly zero (both bodies stopped, no torque on them), or the last
    /// step, of the largest size, left it bit for bit where it was (an oscillation below
    /// rounding), or the simulation rested there already ([`Simulation::rest_to`]). With the
    /// inputs unchanged nothing can change any more.
    pub fn at_rest(&self) -> bool {
        let Some(seg) = &self.segment else { return false };
        if seg.pending.is_some() {
            return false;
        }
        let start = match &seg.dense {
            SegmentDense::Built(dense) if dense.degree == 0 => return dense.coef[0] == seg.y_end,
            SegmentDense::Built(dense) => dense.at_theta(0.0),
            SegmentDense::Deferred(step) => step.y0,
        };
        let still = start == seg.y_end && seg.h() >= self.options.max_step;
        still || self.model.rhs(&self.mode, &self.inputs, &seg.y_end).iter().all(|&d| d == 0.0)
    }

    /// From rest ([`Simulation::at_rest`]) to time `t` in O(1): the state stays bit for bit
    /// what it is (a constant piece from now to `t`), the integrator starts afresh at `t` (as
    /// after an input change). Refused when not at rest.
    pub fn rest_to(&mut self, t: f64) -> Result<(), SimError> {
        check_advance_time(self.time, t)?;
        let Some(seg) = self.segment.filter(|_| self.at_rest()) else {
            return Err(SimError::NotAtRest { t: self.time });
        };
        if t == self.time {
            return Ok(());
        }
        let (from, y) = (self.time, seg.y_end);
        self.restart(t, y);
        let mut coef = [State::zeros(); MAX_DEGREE + 1];
        coef[0] = y;
        let rest = Dense { t0: from, h: t - from, degree: 0, coef };
        self.segment = Some(Segment { dense: SegmentDense::Built(rest), t_end: t, y_end: y, pending: None });
        self.time = t;
        Ok(())
    }

    /// What [`Simulation::restore`] goes back to: everything but the event log (whose length
    /// it remembers), so that taking one costs no allocation.
    pub fn checkpoint(&self) -> Checkpoint<M> {
        Checkpoint { sim: self.without_log(), events: self.all_events }
    }

    /// Back to `checkpoint` (of this simulation): the events logged since are dropped from
    /// the log (older ones that the log's capacity pushed out stay lost).
    pub fn restore(&mut self, checkpoint: Checkpoint<M>) {
        let mut log = std::mem::take(&mut self.log);
        let since = self.all_events.saturating_sub(checkpoint.events) as usize;
        log.truncate(log.len().saturating_sub(since));
        *self = checkpoint.sim;
        self.log = log;
    }

    /// A copy without the event log (the log is what makes a whole copy expensive).
    fn without_log(&self) -> Simulation<M> {
        Simulation {
            model: self.model.clone(),
            options: self.options,
            inputs: self.inputs,
            mode: self.mode,
            time: self.time,
            integrator: self.integrator.clone(),
            segment: self.segment,
            contact_switches: self.contact_switches,
            all_events: self.all_events,
            standstill_time: self.standstill_time,
            standstill_switches: self.standstill_switches,
            log: VecDeque::new(),
            past_stats: self.past_stats,
            work_budget: self.work_budget,
        }
    }

    /// The state [θ1, δ, ω1, ω2] at the current time.
    pub fn state(&self) -> State {
        match &self.segment {
            Some(Segment { dense: SegmentDense::Built(dense), .. }) => dense.at(self.time),
            Some(seg) => self.dense_of(seg).at(self.time),
            None => self.integrator.y(),
        }
    }

    /// The dense output of the current step, built on a copy of the integrator where it was
    /// deferred (advancing builds it wherever it stops inside a step; this serves reading after
    /// `run_to_standstill`, which passes step ends without reading, after an error, and saving).
    fn dense_of(&self, seg: &Segment) -> Dense<4> {
        match &seg.dense {
            SegmentDense::Built(dense) => *dense,
            SegmentDense::Deferred(step) => {
                let (model, mode, inputs) = (&self.model, &self.mode, &self.inputs);
                let mut rhs = |_t: f64, y: &State| model.rhs(mode, inputs, y);
                self.integrator.clone().dense_output(&mut rhs, step)
            }
        }
    }

    /// Builds the current step's dense output if it was deferred.
    fn build_dense(&mut self) {
        let Simulation { model, mode, inputs, integrator, segment, .. } = self;
        if let Some(seg) = segment {
            if let SegmentDense::Deferred(step) = seg.dense {
                let mut rhs = |_t: f64, y: &State| model.rhs(mode, inputs, y);
                seg.dense = SegmentDense::Built(integrator.dense_output(&mut rhs, &step));
            }
        }
    }

    /// The four signals of the regime table now (the same numbers as in `outputs`).
    pub fn regime_sample(&self) -> RegimeSample {
        RegimeSample::of_state(&self.model, &self.mode, self.time, &self.state())
    }

    pub fn outputs(&self) -> Outputs {
        Outputs::of_state(&self.model, &self.mode, &self.inputs, self.time, &self.state(), self.contact_switches)
    }

    /// The first and second time derivatives of the outputs now, had the inputs just become
    /// `inputs` (held from now on): [`Outputs::rates`].
    pub fn output_rates(&self, inputs: &Inputs) -> [[f64; outputs::OUTPUT_COUNT]; 2] {
        Outputs::rates(&self.model, &self.mode, inputs, &self.state())
    }

    /// ẏ and ÿ of the state now with `inputs` held (`crate::numeric::flow_rates`).
    pub fn flow_rates(&self, inputs: &Inputs) -> (State, State) {
        self.flow_rates_at(inputs, &self.state())
    }

    /// [`Simulation::flow_rates`] through `y`, the state now as the caller read it (one dense
    /// evaluation fewer).
    pub fn flow_rates_at(&self, inputs: &Inputs, y: &State) -> (State, State) {
        crate::numeric::flow_rates(|y| self.model.rhs(&self.mode, inputs, y), y)
    }

    /// Advances to time `t` (≥ the current time), switching at every event on the way.
    pub fn advance_to(&mut self, t: f64) -> Result<(), SimError> {
        self.advance(t, false).map(|_| ())
    }

    /// Advances to `target` or to the first event after the current time, whichever comes
    /// first, and stops at the event's instant before its switch ([`Simulation::apply_due_switch`]
    /// or the next advance applies it). A switch due at the current time is applied on the way,
    /// so from an event this goes on to the next one. Returns the event's time, `None` when
    /// the target was reached (an event exactly at the target included). The steps are those of
    /// `advance_to(target)`: stopping at events changes no output on a grid.
    pub fn advance_to_first_event(&mut self, target: f64) -> Result<Option<f64>, SimError> {
        self.advance(target, true)
    }

    /// Where [`Simulation::advance_to_first_event`] would stop, without moving: the time of the
    /// first event after now and before `target`, `None` if there is none. Steps a copy of the
    /// engine without the event log (the log is what makes a whole copy expensive).
    pub fn first_event_before(&self, target: f64) -> Result<Option<f64>, SimError> {
        self.without_log().advance_to_first_event(target)
    }

    fn advance(&mut self, target: f64, stop_at_events: bool) -> Result<Option<f64>, SimError> {
        check_advance_time(self.time, target)?;
        let now = self.time;
        let mut steps = 0u64;
        loop {
            if let Some(seg) = &self.segment {
                let event_ahead = stop_at_events && seg.pending.is_some() && seg.t_end > now;
                if target <= seg.t_end || event_ahead {
                    let (stop, event) = if target <= seg.t_end { (target, None) } else { (seg.t_end, Some(seg.t_end)) };
                    self.build_dense();
                    self.time = stop;
                    return Ok(event);
                }
                // The rotor held and nothing left to move: the target in O(1), not in steps.
                if self.mode.rotor == Motion::Stuck && self.at_rest() {
                    self.rest_to(target)?;
                    return Ok(None);
                }
                steps += 1;
                if steps > self.options.max_steps_per_advance {
                    return Err(SimError::TooMuchWork { t: seg.t_end, steps: steps - 1 });
                }
                if let Some(kind) = seg.pending {
                    let (t_event, y_event) = (seg.t_end, seg.y_end);
                    self.switch_and_restart(t_event, y_event, kind)?;
                }
            }
            self.next_segment()?;
        }
    }

    /// Applies the switch of the event the simulation stands at (an advance stopped at its
    /// instant), with whatever it sets off, and restarts the integrator there, exactly as
    /// advancing past it would. Returns whether a switch was due; without one nothing changes.
    pub fn apply_due_switch(&mut self) -> Result<bool, SimError> {
        match self.segment {
            Some(Segment { pending: Some(kind), t_end, y_end, .. }) if t_end == self.time => {
                self.switch_and_restart(t_end, y_end, kind)?;
                Ok(true)
            }
            _ => Ok(false),
        }
    }

    /// Sets the inputs; a change restarts the integrator at the current time (an unchanged
    /// value changes nothing, so constant inputs keep the step sequence).
    pub fn set_inputs(&mut self, inputs: Inputs) -> Result<(), SimError> {
        inputs.validate()?;
        if inputs == self.inputs {
            return Ok(());
        }
        let (t, y) = self.collapse_to_now()?;
        self.inputs = inputs;
        self.settle(t, y)?;
        Ok(())
    }

    /// Ends the current segment at the current time (applying a switch due exactly now) and
    /// returns the state there.
    fn collapse_to_now(&mut self) -> Result<(f64, State), SimError> {
        let t = self.time;
        if self.apply_due_switch()? {
            return Ok((t, self.integrator.y()));
        }
        match &self.segment {
            Some(seg) => Ok((t, self.dense_of(seg).at(t))),
            None => Ok((t, self.integrator.y())),
        }
    }

    /// One accepted step, cut at its first event.
    fn next_segment(&mut self) -> Result<(), SimError> {
        if let Some(budget) = self.work_budget {
            let done = self.stats();
            let steps = done.accepted + done.rejected;
            if steps >= budget {
                return Err(SimError::WorkBudget { t: self.integrator.t(), steps });
            }
        }
        let Simulation { model, mode, inputs, integrator, options, .. } = self;
        let mut rhs = |_t: f64, y: &State| model.rhs(mode, inputs, y);
        let step = integrator.accept(&mut rhs)?;
        let events = model.event_set(mode, inputs, &step.y0);
        let tolerances = options.tolerances();
        let mut candidates = events.as_slice().iter().filter(|f| !clearly_event_free(f, &step, &tolerances)).peekable();
        if candidates.peek().is_none() {
            let (t_end, y_end) = (step.t1(), step.attempt.y1);
            self.segment = Some(Segment { dense: SegmentDense::Deferred(step), t_end, y_end, pending: None });
            return Ok(());
        }
        let dense = integrator.dense_output(&mut rhs, &step);
        let mut first: Option<(f64, EventKind)> = None;
        for f in candidates {
            if let Some(theta) = first_crossing(model, mode, inputs, f, &dense) {
                if first.is_none_or(|(best, _)| theta < best) {
                    first = Some((theta, f.kind));
                }
            }
        }
        let built = SegmentDense::Built(dense);
        self.segment = Some(match first {
            Some((theta, kind)) => Segment {
                dense: built,
                t_end: dense.t0 + theta * dense.h,
                y_end: dense.at_theta(theta),
                pending: Some(kind),
            },
            None => Segment { dense: built, t_end: dense.t1(), y_end: step.attempt.y1, pending: None },
        });
        Ok(())
    }

    /// Applies the switch of an event at (t, y) and restarts the integrator there.
    fn switch_and_restart(&mut self, t: f64, y: State, kind: EventKind) -> Result<(), SimError> {
        let mut y = y;
        self.apply_switch(t, &mut y, kind);
        self.settle(t, y)
    }

    fn apply_switch(&mut self, t: f64, y: &mut State, kind: EventKind) {
        let before = self.mode;
        let located_delta = y[DELTA];
        self.mode = self.model.switch(&before, kind, &self.inputs, y);
        self.all_events += 1;
        if kind.is_contact_switch() {
            self.contact_switches += 1;
        }
        if self.mode.rotor == Motion::Stuck && before.rotor != Motion::Stuck && self.standstill_time.is_none() {
            self.standstill_time = Some(t);
            self.standstill_switches = Some(self.contact_switches);
        }
        if self.log.len() == EVENT_LOG_CAPACITY {
            self.log.pop_front();
        }
        self.log.push_back(EventRecord { time: t, kind, mode: self.mode, delta: located_delta });
    }

    /// Applies every switch whose event function is already negative at (t, y) (a switch can
    /// make another due at once, e.g. the damper torque jump at a contact switch exceeding a
    /// holding torque), then restarts the integrator at (t, y).
    fn settle(&mut self, t: f64, mut y: State) -> Result<(), SimError> {
        for _ in 0..MAX_SWITCHES_AT_ONE_INSTANT {
            let events = self.model.event_set(&self.mode, &self.inputs, &y);
            let due = events
                .as_slice()
                .iter()
                .find(|f| self.model.event_value(f, &self.mode, &self.inputs, &y) < 0.0)
                .map(|f| f.kind);
            match due {
                Some(kind) => self.apply_switch(t, &mut y, kind),
                None => {
                    self.restart(t, y);
                    return Ok(());
                }
            }
        }
        Err(SimError::Chattering { t })
    }

    fn restart(&mut self, t: f64, y: State) {
        // Seed with the size of the step that held the switch, not the (up to 6× larger)
        // proposal that followed it: the new mode's first steps would be rejected otherwise.
        let next_step = self.integrator.next_step_size();
        let h_guess = Some(self.segment.map_or(next_step, |seg| seg.h().min(next_step)));
        self.past_stats += self.integrator.stats();
        self.integrator = Self::start_integrator(&self.model, &self.mode, &self.inputs, &self.options, t, y, h_guess);
        self.segment = None;
    }

    /// Runs until the rotor sticks at standstill or `max_time` passes, returning the stop time.
    pub fn run_to_standstill(&mut self, max_time: f64) -> Result<Option<f64>, SimError> {
        while self.standstill_time.is_none() && self.time < max_time {
            match &self.segment {
                // To the step's end without reading inside it (its dense output stays deferred).
                Some(seg) if seg.t_end > self.time && seg.t_end <= max_time => self.time = seg.t_end,
                Some(seg) if seg.t_end > self.time => self.advance_to(max_time)?,
                _ => self.next_segment_or_switch()?,
            }
        }
        Ok(self.standstill_time)
    }

    fn next_segment_or_switch(&mut self) -> Result<(), SimError> {
        if let Some(seg) = self.segment {
            if let Some(kind) = seg.pending {
                return self.switch_and_restart(seg.t_end, seg.y_end, kind);
            }
        }
        self.next_segment()
    }
}

/// Where event function `f` first goes negative inside the step (θ ∈ [0, 1]).
fn first_crossing(model: &Model, mode: &Mode, inputs: &Inputs, f: &EventFn, dense: &Dense<4>) -> Option<f64> {
    match f.affine {
        Some((coef, offset)) => {
            let (poly, degree) = dense.affine_poly(&coef, offset);
            let (lo, hi) = first_negative_polynomial(&poly, degree)?;
            let eval = |x: f64| (0..=degree).rev().fold(0.0, |acc, j| acc * x + poly[j]);
            Some(locate_crossing(eval, lo, hi))
        }
        None => {
            let g = |x: f64| model.event_value(f, mode, inputs, &dense.at_theta(x));
            let (lo, hi) = first_negative_sampled(g, NONLINEAR_EVENT_SAMPLES)?;
            Some(locate_crossing(g, lo, hi))
        }
    }
}

/// The cubic Hermite interpolant of an affine event function over an accepted step, from the
/// step's ends and end slopes.
struct Hermite {
    /// Bernstein coefficients on θ ∈ [0, 1] (the cubic lies within their range).
    bernstein: [f64; 4],
    /// |g1 − g0| + |h·g'0| + |h·g'1|: how much the function moves over the step.
    variation: f64,
    /// The step's local-error tolerance carried into the function.
    tolerance: f64,
}

fn hermite(coef: &State, offset: f64, step: &Accepted<4>, tolerances: &Tolerances<4>) -> Hermite {
    let (y0, y1) = (&step.y0, &step.attempt.y1);
    let (g0, g1) = (coef.dot(y0) + offset, coef.dot(y1) + offset);
    let (d0, d1) = (step.h * coef.dot(&step.f0), step.h * coef.dot(&step.attempt.f1));
    let tolerance: f64 =
        (0..4).map(|i| coef[i].abs() * (tolerances.atol[i] + tolerances.rtol * y0[i].abs().max(y1[i].abs()))).sum();
    Hermite {
        bernstein: [g0, g0 + d0 / 3.0, g1 - d1 / 3.0, g1],
        variation: (g1 - g0).abs() + d0.abs() + d1.abs(),
        tolerance,
    }
}

/// An affine event function that the step cannot cross: its Hermite cubic stays clear of zero
/// by a wide margin (see [`EVENT_FREE_MARGIN`]). `false` means "search the dense output".
fn clearly_event_free(f: &EventFn, step: &Accepted<4>, tolerances: &Tolerances<4>) -> bool {
    let Some((coef, offset)) = f.affine else { return false };
    let cubic = hermite(&coef, offset, step, tolerances);
    let lowest = cubic.bernstein.iter().copied().fold(f64::INFINITY, f64::min);
    lowest > EVENT_FREE_MARGIN * cubic.variation + EVENT_FREE_TOLERANCES * cubic.tolerance
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ParamProblem;

    /// Largest gap between the dense output and the Hermite cubic of an affine event function,
    /// over every step of the stop, as a share of the cubic's variation over the step (what
    /// [`EVENT_FREE_MARGIN`] must exceed by far).
    fn worst_hermite_gap(params: Params) -> f64 {
        let mut sim: Simulation = Simulation::new(params, SolverOptions::default()).unwrap();
        let tolerances = sim.options.tolerances();
        let mut worst = 0.0f64;
        while sim.standstill_time.is_none() && sim.time < 30.0 {
            if sim.segment.is_none_or(|seg| seg.pending.is_none()) {
                // The step the simulation takes next, on a copy, with its dense output.
                let mut probe = sim.integrator.clone();
                let (model, mode, inputs) = (&sim.model, &sim.mode, &sim.inputs);
                let mut rhs = |_t: f64, y: &State| model.rhs(mode, inputs, y);
                let step = probe.accept(&mut rhs).unwrap();
                let dense = probe.dense_output(&mut rhs, &step);
                for (coef, offset) in model.event_set(mode, inputs, &step.y0).as_slice().iter().filter_map(|f| f.affine)
                {
                    let Hermite { bernstein: b, variation, .. } = hermite(&coef, offset, &step, &tolerances);
                    for i in 0..=64 {
                        let (x, u) = (i as f64 / 64.0, 1.0 - i as f64 / 64.0);
                        let cubic =
                            b[0] * u * u * u + 3.0 * b[1] * x * u * u + 3.0 * b[2] * x * x * u + b[3] * x * x * x;
                        let gap = (coef.dot(&dense.at_theta(x)) + offset - cubic).abs();
                        if gap > 0.0 {
                            worst = worst.max(gap / variation);
                        }
                    }
                }
            }
            sim.next_segment_or_switch().unwrap();
            if let Some(seg) = sim.segment {
                sim.time = seg.t_end;
            }
        }
        worst
    }

    #[test]
    fn at_rest_time_moves_in_one_step_and_the_state_stays_bit_for_bit() {
        let mut sim: Simulation = Simulation::new(Params::paper(), SolverOptions::default()).unwrap();
        // Moving: not at rest, and rest_to refuses.
        sim.advance_to(1.0).unwrap();
        assert!(!sim.at_rest());
        assert!(matches!(sim.rest_to(2.0), Err(SimError::NotAtRest { .. })));
        // After the stop both bodies come to rest (the flywheel's last stop follows the rotor's).
        let mut t = 1.0;
        while !sim.at_rest() {
            t += 0.05;
            sim.advance_to(t).unwrap();
            assert!(t < 60.0, "no rest by {t} s");
        }
        let (state, outputs) = (sim.state(), sim.outputs());
        let work = sim.work_done();
        sim.rest_to(1e12).unwrap();
        assert!(sim.at_rest());
        assert_eq!(sim.time(), 1e12);
        assert_eq!(sim.state(), state);
        assert_eq!(Outputs { time: 1e12, ..outputs }, sim.outputs());
        // Advancing on from there changes nothing either, and takes no step (the rotor is held:
        // advance_to rests by itself).
        sim.advance_to(1e12 + 1e6).unwrap();
        assert_eq!((sim.time(), sim.state()), (1e12 + 1e6, state));
        assert_eq!(sim.work_done(), work);
        // A changed input ends the rest: the flywheel moves again.
        sim.set_inputs(Inputs { t_ext: 50.0, ..sim.inputs() }).unwrap();
        sim.advance_to(1e12 + 1e6 + 0.1).unwrap();
        assert_ne!(sim.state(), state);
    }

    #[test]
    fn a_checkpoint_restores_the_simulation_and_its_log() {
        let mut sim: Simulation = Simulation::new(Params::paper(), SolverOptions::default()).unwrap();
        sim.advance_to(5.0).unwrap();
        let (events, log) = (sim.all_events(), sim.event_log().len());
        let checkpoint = sim.checkpoint();
        let mut straight = sim.clone();
        sim.advance_to(8.0).unwrap();
        assert!(sim.all_events() > events);
        sim.restore(checkpoint);
        assert_eq!((sim.all_events(), sim.event_log().len(), sim.time()), (events, log, 5.0));
        sim.advance_to(8.0).unwrap();
        straight.advance_to(8.0).unwrap();
        assert_eq!(sim.outputs(), straight.outputs());
        assert_eq!(sim.event_log(), straight.event_log());
    }

    #[test]
    fn the_dense_output_stays_close_to_the_hermite_cubic() {
        let paper = Params::paper();
        let mut variants = vec![paper.clone()];
        for (name, factor) in [("b", 0.5), ("b", 2.0), ("p_nom", 0.7), ("p_nom", 1.3), ("X[2]", 2.0), ("X[3]", 2.0)] {
            let mut p = paper.clone();
            p.set(name, factor * paper.get(name).unwrap()).unwrap();
            variants.push(p);
        }
        for params in variants {
            let worst = worst_hermite_gap(params);
            println!("worst gap / variation: {worst:.2e}");
            assert!(worst < EVENT_FREE_MARGIN / 10.0, "dense output {worst:e} of the variation off the Hermite cubic");
        }
    }

    /// The CLI's and the FMU's messages are these texts: the typed errors must read as the
    /// hand-formatted strings did.
    #[test]
    fn error_messages_read_as_before() {
        let cases: Vec<(SimError, String)> = vec![
            (
                InputError::NotFinite { name: "T_ext", value: f64::NAN }.into(),
                "input T_ext = NaN is not a finite number".into(),
            ),
            (InputError::NegativePressure(-1.5).into(), "input p_r = -1.5 Pa is negative".into()),
            (
                ParamError::new("b", ParamProblem::Negative(-0.001)).into(),
                "parameter `b`: must be >= 0 (got -0.001)".into(),
            ),
            (
                SolverError::StepTooSmall { t: 1.5, h: 2.5e-20 }.into(),
                "integrator: step size 2.5e-20 s too small at t = 1.5 s".into(),
            ),
            (
                SimError::NonFiniteStart([0.0, f64::NAN, 1.0, 2.0]),
                "input start state [0.0, NaN, 1.0, 2.0] is not finite".into(),
            ),
            (
                SimError::Chattering { t: 2.0 },
                format!("more than {MAX_SWITCHES_AT_ONE_INSTANT} mode switches at t = 2 s (chattering)"),
            ),
            (
                StateError::Version { found: 99 }.into(),
                format!("state: version 99, this build reads version {STATE_VERSION}"),
            ),
            (StateError::Corrupt("event kind").into(), "state: corrupt event kind".into()),
            (
                StateError::Input(InputError::NegativePressure(-2.0)).into(),
                "state: input p_r = -2 Pa is negative".into(),
            ),
        ];
        for (error, text) in cases {
            assert_eq!(error.to_string(), text);
        }
    }
}
