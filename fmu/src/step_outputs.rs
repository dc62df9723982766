//! The corner's step outputs: what happened inside the last communication step, so that a
//! master that samples only at its communication points misses neither a torque peak nor an
//! impact (docs/model.md §8). They depend on the step by definition: the one exception to
//! "results do not depend on the communication step".
//!
//! - `T_norm_max`, `T_norm_min`: the extremes of T_norm over [t_k, t_k+1], read at both ends,
//!   at least every [`MAX_SAMPLE_SPACING`] inside (the engine's outputs at a time do not
//!   depend on how the step is sliced, so the slicing changes nothing else) and on both sides
//!   of every contact switch, where T_norm jumps;
//! - `impacts_step`: the entries into contact (either side) inside the step;
//! - `contact_pos_step`, `free_step`: the step held contact on the +b side, free flight — at its
//!   start or after any switch inside it — so single- and double-sided impacts can be told
//!   apart at any step.

use brake_corner::model::{EventKind, Motion, DELTA};
use brake_corner::sim::{EventRecord, SimError, Simulation};

/// The longest spacing of the T_norm samples inside a step [s]: 2⁻¹⁴ s reads the peaks of the
/// shaft mode (≈ 160 rad/s) to ≈ (ωΔt)²/8 ≈ 1e-5 of their height.
pub const MAX_SAMPLE_SPACING: f64 = 1.0 / 16384.0;

/// The most samples one call takes: steps up to 2⁶ s are sampled every [`MAX_SAMPLE_SPACING`],
/// longer ones evenly at this count (a step of 10⁶ s every ≈ 1 s), so that the samples' work is
/// bounded like the integration's (the corner's work budget).
pub const MAX_SAMPLES_PER_CALL: u64 = 1 << 20;

/// The step outputs of one communication step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepOutputs {
    pub t_norm_max: f64,
    pub t_norm_min: f64,
    pub impacts: u64,
    pub contact_positive: bool,
    pub free: bool,
}

/// How many numbers [`StepOutputs::to_numbers`] gives.
pub const NUMBERS: usize = 5;

impl StepOutputs {
    /// Before the first step: the state at the start, nothing happened.
    pub fn at(sim: &Simulation) -> StepOutputs {
        StepOutputs::instant(sim.outputs().t_norm, sim.mode().contact)
    }

    /// An instant (a step of length zero) with this T_norm and contact side: what Model
    /// Exchange reports, where there are no communication steps.
    pub fn instant(t_norm: f64, contact: i8) -> StepOutputs {
        StepOutputs {
            t_norm_max: t_norm,
            t_norm_min: t_norm,
            impacts: 0,
            contact_positive: contact == 1,
            free: contact == 0,
        }
    }

    /// The contact an event leaves (impacts, sides).
    fn count(&mut self, e: &EventRecord) {
        self.impacts += matches!(e.kind, EventKind::EnterNegativeContact | EventKind::EnterPositiveContact) as u64;
        self.contact_positive |= e.mode.contact == 1;
        self.free |= e.mode.contact == 0;
    }

    /// The switches `sim` made at the step's end after it (FMI 3.0: the update of an event a
    /// step stopped at, before its switch): its last `new` events, and T_norm after them.
    pub fn include_switches_at_end(&mut self, sim: &Simulation, new: u64) {
        let log = sim.event_log();
        let new = (new as usize).min(log.len());
        log.iter().skip(log.len() - new).for_each(|e| self.count(e));
        self.sample(sim.outputs().t_norm);
    }

    fn sample(&mut self, t_norm: f64) {
        self.t_norm_max = self.t_norm_max.max(t_norm);
        self.t_norm_min = self.t_norm_min.min(t_norm);
    }

    /// Advances `sim` to `end` (engine time) through the step, watching it.
    pub fn advance(sim: &mut Simulation, end: f64) -> (StepOutputs, Result<(), SimError>) {
        let mut step = StepOutputs::at(sim);
        let advanced = step.watch(sim, end);
        (step, advanced)
    }

    /// Advances `sim` to `end` (engine time), watching it: these step outputs go on to include
    /// the piece from `sim`'s time to `end` (the pieces of an FMI 3.0 step between events). At
    /// rest (`Simulation::at_rest`) the rest of the piece is one constant sample.
    pub fn watch(&mut self, sim: &mut Simulation, end: f64) -> Result<(), SimError> {
        let step = self;
        let start = sim.time();
        let slices = ((end - start) / MAX_SAMPLE_SPACING).ceil().clamp(1.0, MAX_SAMPLES_PER_CALL as f64) as u64;
        let (mut before, mut mode) = ((start, sim.state()), sim.mode());
        for j in 1..=slices {
            if mode.rotor == Motion::Stuck && sim.at_rest() {
                sim.rest_to(end)?;
                step.sample(sim.outputs().t_norm);
                return Ok(());
            }
            // The last slice ends at `end` itself, so the step ends where an unsliced one would.
            let t = if j == slices { end } else { start + (end - start) * j as f64 / slices as f64 };
            let events_before = sim.all_events();
            sim.advance_to(t)?;
            step.sample(sim.outputs().t_norm);
            let after = (sim.time(), sim.state());
            let log = sim.event_log();
            let new = ((sim.all_events() - events_before) as usize).min(log.len());
            for e in log.iter().skip(log.len() - new) {
                step.count(e);
                // T_norm jumps at a contact switch (by C12·δ̇): both sides of the edge are extremes
                // the samples would only come near. The speeds are continuous there and
                // interpolate between the samples around it; δ is where the switch was located.
                let s = if after.0 > before.0 { (e.time - before.0) / (after.0 - before.0) } else { 1.0 };
                let mut y = before.1 + (after.1 - before.1) * s.clamp(0.0, 1.0);
                y[DELTA] = e.delta;
                let model = sim.model();
                for side in [mode, e.mode] {
                    step.sample(model.observables(&side, &sim.inputs(), &y).shaft_torque / model.derived.tr);
                }
                mode = e.mode;
            }
            before = after;
        }
        Ok(())
    }

    /// As numbers, for an FMU state.
    pub fn to_numbers(self) -> [f64; NUMBERS] {
        let flag = |b: bool| if b { 1.0 } else { 0.0 };
        [self.t_norm_max, self.t_norm_min, self.impacts as f64, flag(self.contact_positive), flag(self.free)]
    }

    pub fn from_numbers(numbers: &[f64]) -> Option<StepOutputs> {
        let &[max, min, impacts, positive, free] = numbers else { return None };
        let flag = |v: f64| (v == 0.0 || v == 1.0).then_some(v == 1.0);
        let counted = impacts >= 0.0 && impacts.fract() == 0.0;
        (max >= min && counted).then_some(())?;
        Some(StepOutputs {
            t_norm_max: max,
            t_norm_min: min,
            impacts: impacts as u64,
            contact_positive: flag(positive)?,
            free: flag(free)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use brake_corner::model::Params;
    use brake_corner::sim::SolverOptions;

    #[test]
    fn the_step_outputs_hold_everything_the_samples_inside_show() {
        // Steps of 0.1 s through the stop against 2⁻¹⁴ s samples of a second run.
        let mut coarse: Simulation = Simulation::new(Params::paper(), SolverOptions::default()).unwrap();
        let mut fine = coarse.clone();
        let (mut impacts, mut any_positive, mut any_free_after_start) = (0, false, false);
        for k in 1..=100 {
            let end = k as f64 * 0.1;
            let (step, advanced) = StepOutputs::advance(&mut coarse, end);
            advanced.unwrap();
            let (mut max, mut min) = (f64::NEG_INFINITY, f64::INFINITY);
            let first = fine.time();
            let mut t = first;
            while t < end {
                t = (t + MAX_SAMPLE_SPACING).min(end);
                fine.advance_to(t).unwrap();
                let o = fine.outputs();
                (max, min) = (max.max(o.t_norm), min.min(o.t_norm));
            }
            assert!(
                step.t_norm_max >= max - 1e-3 * (max - min).max(1.0),
                "step to {end}: {} vs {max}",
                step.t_norm_max
            );
            assert!(
                step.t_norm_min <= min + 1e-3 * (max - min).max(1.0),
                "step to {end}: {} vs {min} (max {max})",
                step.t_norm_min
            );
            assert_eq!(fine.outputs(), coarse.outputs(), "watching a step changes nothing");
            impacts += step.impacts;
            any_positive |= step.contact_positive;
            any_free_after_start |= step.free && k > 1;
        }
        // The paper's stop to 10 s: single- and double-sided impacts (docs/model.md §6a).
        assert!(
            impacts > 10 && any_positive && any_free_after_start,
            "{impacts} {any_positive} {any_free_after_start}"
        );
        let step = StepOutputs::advance(&mut coarse, 10.1).0;
        assert_eq!(StepOutputs::from_numbers(&step.to_numbers()), Some(step));
        assert_eq!(StepOutputs::from_numbers(&[1.0, 2.0, 0.0, 0.0, 0.0]), None, "max below min");
        assert_eq!(StepOutputs::from_numbers(&[1.0, 0.0, 0.5, 0.0, 0.0]), None);
    }
}
