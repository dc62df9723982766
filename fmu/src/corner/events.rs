//! The corner's events for FMI 3.0 Co-Simulation: steps that stop at the first contact switch,
//! stick or slip (early return, Event Mode), and the switch applied when the importer (or the
//! layer, where the importer uses no Event Mode) handles the event.
//!
//! The engine locates every event inside its steps and switches when it next advances past the
//! event's instant; `Simulation::advance_to(t)` to an event's own time stops there before the
//! switch, reading the state from the step's dense output. Neither touches the integrator, so
//! a run that stops at every event takes the same steps as one that does not: the outputs on
//! the communication grid are the plain run's, bit for bit.
//!
//! What the engine has no call for yet (NOTES-fmi3.md): where the next event is, and "switch
//! now". The first comes from a probe, a copy of the engine advanced to the target and read
//! from its event log; the second from the engine's own settling at an input change.

use brake_corner::model::Inputs;
use brake_corner::sim::Simulation;
use fmi_export::log::Logger;
use fmi_export::model::{Advance, DiscreteUpdate, Rejection, Stop};

use super::Corner;
use crate::step_outputs::StepOutputs;

/// The time of the first event that `probe` switched after `now`, of those after its first
/// `before` events.
fn first_event_after(probe: &Simulation, before: u64, now: f64) -> Result<Option<f64>, Rejection> {
    let log = probe.event_log();
    let new = (probe.all_events() - before) as usize;
    if new > log.len() {
        return Err(format!("more than {} events in one step: the first cannot be located", log.len()));
    }
    // At `now` itself: the switch of the event the last step stopped at (and what it set off).
    Ok(log.iter().skip(log.len() - new).map(|e| e.time).find(|&t| t > now))
}

/// T_ext one float away: a change the physics cannot feel that still makes the engine settle.
fn nudged(t_ext: f64) -> f64 {
    let up = t_ext.next_up();
    if up.is_finite() {
        up
    } else {
        t_ext.next_down()
    }
}

impl Corner {
    /// `advance_to` with `Until::FirstEvent`: to `target`, or to the first event after the
    /// current time, stopping there before its switch. From an event it goes past it.
    pub(super) fn advance_to_first_event(&mut self, target: f64, log: &Logger) -> Result<Advance, Rejection> {
        let start = self.experiment.start_time;
        let sim = self.simulation_for_step(target)?;
        let (now, events_before) = (sim.time(), sim.all_events());
        let mut probe = sim.clone();
        let probed = StepOutputs::advance(&mut probe, target - start);
        let event = first_event_after(&probe, events_before, now)?;
        let (step, advanced) = match event {
            // The same steps as the probe's, to the event's own time.
            Some(t) => StepOutputs::advance(sim, t),
            None => {
                *sim = probe;
                probed
            }
        };
        let (time, events) = (start + sim.time(), sim.all_events() - events_before);
        self.outputs = None;
        self.step = Some(step);
        if log.logs("logEvents") {
            self.log_new_events(log, events);
        }
        let stop = match (advanced, event) {
            (Err(e), _) => Stop::Failed(e.to_string()),
            (Ok(()), Some(_)) => Stop::Event,
            (Ok(()), None) => Stop::Reached,
        };
        Ok(Advance { time, stop })
    }

    /// Applies the switch of the event the engine stopped at, now; nothing where none is due.
    ///
    /// A change of the inputs makes the engine settle at the current instant: it applies a
    /// switch due there (with whatever it sets off) and restarts the integrator as it does
    /// after every switch. Changing T_ext by one float and back does that and leaves the
    /// integrator where the plain run restarts it (same state, derivative and step size), so
    /// the run goes on bit-identically. Tried on a copy: without a due switch the copy is
    /// dropped and the engine keeps its step sequence.
    pub(super) fn apply_due_switch(&mut self) -> Result<DiscreteUpdate, Rejection> {
        let Some(sim) = self.sim.as_mut() else { return Ok(DiscreteUpdate::default()) };
        let mut probe = sim.clone();
        let inputs = probe.inputs();
        probe
            .set_inputs(Inputs { t_ext: nudged(inputs.t_ext), ..inputs })
            .and_then(|()| probe.set_inputs(inputs))
            .map_err(|e| format!("cannot apply the event's switch: {e}"))?;
        let switches = probe.all_events() - sim.all_events();
        if switches > 0 {
            *sim = probe;
            self.outputs = None;
            // The switch ends the step that stopped before it: its step outputs count it.
            if let Some(step) = self.step.as_mut() {
                step.include_switches_at_end(sim, switches);
            }
        }
        Ok(DiscreteUpdate::default())
    }
}
