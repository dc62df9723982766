//! The corner's events for FMI 3.0 Co-Simulation: steps that stop at the first contact switch,
//! stick or slip (early return, Event Mode), and the switch applied when the importer (or the
//! layer, where the importer uses no Event Mode) handles the event.
//!
//! The engine locates every event inside its steps; `Simulation::advance_to_first_event` stops
//! at the first one's instant before its switch, reading the state from the step's dense
//! output, and `Simulation::apply_due_switch` applies that switch as advancing past it would.
//! Neither changes the integrator's step sequence, so a run that stops at every event takes the
//! same steps as one that does not: the outputs on the communication grid are the plain run's,
//! bit for bit.
//!
//! The step outputs watch the piece of the step up to where it ends ([`StepOutputs::advance`]
//! slices it by its end), so the end is found first (`Simulation::first_event_before`, which
//! steps a copy of the engine without its event log).

use fmi_export::log::Logger;
use fmi_export::model::{Advance, DiscreteUpdate, Rejection, Stop};

use super::{budget, Corner, Interface, MAX_STEPS_PER_CALL};
use crate::step_outputs::StepOutputs;

impl Corner {
    /// `advance_to` with `Until::FirstEvent`: to `target`, or to the first event after the
    /// current time, stopping there before its switch. From an event it goes past it.
    pub(super) fn advance_to_first_event(&mut self, target: f64, log: &Logger) -> Result<Advance, Rejection> {
        let start = self.held.experiment().start_time;
        let continued = self.step_so_far();
        let sim = self.simulation_for_step(target, continued.is_some())?;
        let events_before = sim.all_events();
        // An engine that fails on the way fails the same way when the step runs to the target.
        // The search and the step share the work budget.
        let half = MAX_STEPS_PER_CALL / 2;
        let event = budget::within(sim, half, |sim| sim.first_event_before(target - start)).unwrap_or(None);
        let mut step = continued.unwrap_or_else(|| StepOutputs::at(sim));
        let advanced = budget::within(sim, half, |sim| step.watch(sim, event.unwrap_or(target - start)));
        let (time, events) = (start + sim.time(), sim.all_events() - events_before);
        self.record_step(step);
        if log.logs("logEvents") {
            self.log_new_events(log, events);
        }
        let stop = match (budget::stop_of(advanced), event) {
            (Stop::Reached, Some(_)) => Stop::Event,
            (stop, _) => stop,
        };
        Ok(Advance { time, stop })
    }

    /// Applies the switch of the event the engine stopped at, now; nothing where none is due.
    pub(super) fn apply_due_switch(&mut self) -> Result<DiscreteUpdate, Rejection> {
        let Some(sim) = self.held.built_mut() else { return Ok(DiscreteUpdate::default()) };
        let before = sim.all_events();
        if sim.apply_due_switch().map_err(|e| format!("cannot apply the event's switch: {e}"))? {
            self.outputs = None;
            // The switch ends the step that stopped before it: its step outputs count it.
            if let Interface::CoSimulation { step: Some(step) } = &mut self.interface {
                step.include_switches_at_end(sim, sim.all_events() - before);
            }
        }
        Ok(DiscreteUpdate::default())
    }
}
