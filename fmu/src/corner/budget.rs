//! Bounded work per call (docs/fmi3.md, "Bounded work"): every doStep runs the engine with a
//! budget of integration steps, so that no call can run for long — a master cannot tell a long
//! call from a hang. At rest the engine moves in time in O(1) (`Simulation::at_rest`), so a long
//! step completes; in motion a step that needs more than the budget stops where it is spent:
//! FMI 2.0 returns fmi2Discard with the outputs there, FMI 3.0 returns early there or (without
//! early return) takes the step back ([`Corner::roll_back`]).
//!
//! The pieces of one communication step (an FMI 3.0 step that stops at events) add up to one
//! set of step outputs.

use brake_corner::sim::{Checkpoint, SimError, Simulation};
use fmi_export::model::{Rejection, Stop};
use fmu_adapter::StepStart;

use super::{Corner, Interface};
use crate::coupling::CornerSide;
use crate::step_outputs::StepOutputs;

/// The integration steps (attempts, rejected ones included) one call may take: about 0.5 s on
/// the machine the project is developed on (the stiffest row of tests/sweep.rs, a flywheel 10⁹
/// times lighter than the rotor, takes 1e6 steps in 2.3 s there, single-threaded, with five
/// other sessions at work). The paper's whole stop, 0–21 s in one call, takes ≈ 3 % of it.
pub const MAX_STEPS_PER_CALL: u64 = 200_000;

/// What a step that spends the budget goes back to (FMI 3.0 without early return).
pub(super) struct Rollback {
    sim: Option<Checkpoint>,
    step: Option<StepOutputs>,
    held: StepStart<2>,
    /// The coupling's side as the step began (its torque history, identified port, last
    /// prediction): a step taken back must not count as received.
    side: CornerSide,
    step_began: Option<(f64, CornerSide)>,
}

impl Corner {
    /// A communication step begins: its first piece starts fresh step outputs; `rollback`
    /// keeps what [`Corner::roll_back`] needs (a copy of the engine without its event log).
    pub(super) fn begin_step(&mut self, rollback: bool) {
        self.pieces = Some(0);
        // Assigned only when it changes: the rollback holds a checkpoint of the engine, and
        // moving a whole `Option<Rollback>` into place every step costs more than the layer does.
        if rollback {
            self.rollback = Some(Rollback {
                sim: self.held.built().map(Simulation::checkpoint),
                step: self.recorded_step(),
                held: self.held.step_start(),
                side: self.side,
                step_began: self.step_began,
            });
        } else if self.rollback.is_some() {
            self.rollback = None;
        }
    }

    /// Back to where the communication step began.
    pub(super) fn roll_back(&mut self) -> Result<(), Rejection> {
        let saved = self.rollback.take().ok_or("no step to take back (none began with a rollback)")?;
        match (saved.sim, self.held.built_mut()) {
            (Some(checkpoint), Some(sim)) => sim.restore(checkpoint),
            (None, None) => {}
            _ => return Err("the engine of the step to take back is gone".into()),
        }
        self.held.take_back(saved.held);
        (self.side, self.step_began) = (saved.side, saved.step_began);
        if let Interface::CoSimulation { step } = &mut self.interface {
            *step = saved.step;
        }
        self.outputs = None;
        self.pieces = None;
        Ok(())
    }

    /// The step outputs the next piece adds to: those so far when it continues a
    /// communication step, none when it starts one.
    pub(super) fn step_so_far(&mut self) -> Option<StepOutputs> {
        let continued = matches!(self.pieces, Some(n) if n > 0);
        self.pieces = self.pieces.map(|n| n + 1);
        if continued {
            self.recorded_step()
        } else {
            None
        }
    }

    fn recorded_step(&self) -> Option<StepOutputs> {
        match &self.interface {
            Interface::CoSimulation { step } => *step,
            Interface::ModelExchange { .. } => None,
        }
    }
}

/// Runs `work` on `sim` with `steps` integration steps at most.
pub(super) fn within<T>(
    sim: &mut Simulation,
    steps: u64,
    work: impl FnOnce(&mut Simulation) -> Result<T, SimError>,
) -> Result<T, SimError> {
    sim.set_work_budget(Some(sim.work_done().saturating_add(steps)));
    let result = work(sim);
    sim.set_work_budget(None);
    result
}

/// How the engine's advance ended, for the layer.
pub(super) fn stop_of(advanced: Result<(), SimError>) -> Stop {
    match advanced {
        Ok(()) => Stop::Reached,
        Err(SimError::WorkBudget { .. }) => Stop::WorkBudget(format!(
            "the work budget of one call is spent (MAX_STEPS_PER_CALL = {MAX_STEPS_PER_CALL} integration steps, \
             docs/fmi3.md): the corner is stiff there, or moving through a long step"
        )),
        Err(e) => Stop::Failed(e.to_string()),
    }
}
