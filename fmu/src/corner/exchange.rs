//! The corner for a Model Exchange importer (docs/model-exchange.md): the importer integrates
//! the state [θ1, δ, ω1, ω2] itself; the adapter holds it with the mode (the discrete state) and
//! maps the engine's physics onto the hooks (`brake_corner::model::modes`). The mode changes only
//! in Event Mode, one switch per fmi2NewDiscreteStates, so a cascade at one instant is the
//! importer's event iteration; in Continuous-Time Mode the derivatives are those of the current
//! mode wherever the importer puts the state (a state outside the mode's region makes an
//! indicator negative, and the importer's next event switches).

use brake_corner::model::{modes, Inputs, Mode, Model, State, DELTA};
use brake_corner::sim::{Outputs, Simulation};
use fmi_export::log::Logger;
use fmi_export::model::{DiscreteUpdate, Rejection};
use fmi_export::status::Status;

/// Switches allowed at one instant before the corner is declared chattering (the engine's
/// limit for its own cascades).
const MAX_SWITCHES_AT_ONE_INSTANT: u32 = 8;

/// The state of a Model Exchange instance after initialization.
#[derive(Clone, Debug)]
pub struct Exchange {
    model: Model,
    mode: Mode,
    /// Absolute time, as the importer set it.
    time: f64,
    start_time: f64,
    y: State,
    contact_switches: u64,
    /// Switches at `time` so far (the event iteration's count), and the instant they were at.
    switches_here: (f64, u32),
}

impl Exchange {
    /// The engine's start, handed to the importer: its state, mode and time.
    pub fn from_start(sim: &Simulation, start_time: f64) -> Exchange {
        Exchange {
            model: sim.model().clone(),
            mode: sim.mode(),
            time: start_time + sim.time(),
            start_time,
            y: sim.state(),
            contact_switches: sim.contact_switches(),
            switches_here: (f64::NAN, 0),
        }
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn mode(&self) -> Mode {
        self.mode
    }

    pub fn set_time(&mut self, time: f64) {
        self.time = time;
    }

    pub fn states(&self) -> State {
        self.y
    }

    pub fn set_states(&mut self, x: &[f64]) -> Result<(), Rejection> {
        self.y = State::from_column_slice(exactly(x, "states")?);
        Ok(())
    }

    pub fn derivatives(&self, inputs: &Inputs) -> State {
        self.model.rhs(&self.mode, inputs, &self.y)
    }

    pub fn event_indicators(&self, inputs: &Inputs) -> [f64; modes::INDICATORS] {
        self.model.event_indicators(&self.mode, inputs, &self.y)
    }

    pub fn nominals(&self) -> State {
        self.model.state_nominals()
    }

    /// One step of the event iteration: the first switch due at the current state, if any.
    pub fn update(&mut self, inputs: &Inputs, log: &Logger) -> Result<DiscreteUpdate, Rejection> {
        let Some(kind) = self.model.due_switch(&self.mode, inputs, &self.y) else {
            return Ok(DiscreteUpdate::default());
        };
        let count = if self.switches_here.0 == self.time { self.switches_here.1 + 1 } else { 1 };
        if count > MAX_SWITCHES_AT_ONE_INSTANT {
            return Err(format!(
                "more than {MAX_SWITCHES_AT_ONE_INSTANT} mode switches at t = {} s (chattering)",
                self.time
            ));
        }
        let before = self.y;
        self.mode = self.model.switch_at(&self.mode, kind, inputs, &mut self.y);
        self.contact_switches += u64::from(kind.is_contact_switch());
        self.switches_here = (self.time, count);
        if log.logs("logEvents") {
            // As Co-Simulation logs its switches (δ as the importer located it).
            let message =
                format!("t = {:.9} s: {kind:?}, now {:?} (delta = {:.6e} rad)", self.time, self.mode, before[DELTA]);
            log.log(Status::Ok, "logEvents", &message);
        }
        let values_changed = self.y != before;
        Ok(DiscreteUpdate {
            needs_another: self.model.due_switch(&self.mode, inputs, &self.y).is_some(),
            values_changed,
            ..DiscreteUpdate::default()
        })
    }

    /// The outputs at the current time and state (those of `Simulation::outputs`).
    pub fn outputs(&self, inputs: &Inputs) -> Outputs {
        let time = self.time - self.start_time;
        Outputs::of_state(&self.model, &self.mode, inputs, time, &self.y, self.contact_switches)
    }
}

/// `values` as the four state components, or why not.
pub fn exactly<'a>(values: &'a [f64], what: &str) -> Result<&'a [f64; 4], Rejection> {
    values.try_into().map_err(|_| format!("{} {what} given, the corner has 4 continuous states", values.len()))
}
