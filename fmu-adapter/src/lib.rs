//! What the corner's and the vehicle's FMU adapters (`fmu/src/corner.rs`,
//! `vehicle-fmu/src/vehicle.rs`) share: the engine built on demand from the parameters and
//! inputs set so far, the solver options of fmi2SetupExperiment's tolerance, the inputs held over
//! a communication step (as set, or extrapolated: `brake_corner::vehicle::coupling`), and the
//! adapter's part of an FMU state ahead of the engine's bytes.
//!
//! An unchanged input is not passed on, so it does not restart the integrator: with inputs held
//! as set, results do not depend on the communication step.

use brake_corner::model::{Inputs, Params};
use brake_corner::sim::{Simulation, SolverOptions};
use brake_corner::vehicle::coupling::{Extrapolation, InputHistory};
use brake_corner::vehicle::{VehicleSim, VehicleSpec};
use fmi_export::model::{Experiment, Rejection, Stage};
use state_bytes::{Reader, Writer};

/// An engine an adapter drives, its inputs as `N` numbers in the order of the FMU's inputs.
pub trait Engine<const N: usize>: Sized {
    type Params: Clone + PartialEq;

    /// The engine at the start, or why it cannot start (the message the importer logs).
    fn start(params: &Self::Params, inputs: [f64; N], options: SolverOptions) -> Result<Self, Rejection>;
    /// Takes the inputs to hold from now on; values it already has change nothing.
    fn hold(&mut self, inputs: [f64; N]) -> Result<(), Rejection>;
    /// The inputs it runs with.
    fn inputs(&self) -> [f64; N];
    fn params(&self) -> &Self::Params;
    /// Its own time (from 0 at the experiment's start).
    fn time(&self) -> f64;
    fn save(&self) -> Vec<u8>;
    fn restore(bytes: &[u8]) -> Result<Self, Rejection>;
}

/// The corner: inputs [p_r, T_ext].
impl Engine<2> for Simulation {
    type Params = Params;

    fn start(params: &Params, [p_r, t_ext]: [f64; 2], options: SolverOptions) -> Result<Self, Rejection> {
        Simulation::with_inputs(params.clone(), Inputs { p_r, t_ext }, options)
            .map_err(|e| format!("cannot start the simulation: {e}"))
    }

    /// A pressure extrapolated below zero holds at zero.
    fn hold(&mut self, [p_r, t_ext]: [f64; 2]) -> Result<(), Rejection> {
        self.set_inputs(Inputs { p_r: p_r.max(0.0), t_ext }).map_err(|e| e.to_string())
    }

    fn inputs(&self) -> [f64; 2] {
        let Inputs { p_r, t_ext } = Simulation::inputs(self);
        [p_r, t_ext]
    }

    fn params(&self) -> &Params {
        Simulation::params(self)
    }

    fn time(&self) -> f64 {
        Simulation::time(self)
    }

    fn save(&self) -> Vec<u8> {
        self.save_state()
    }

    fn restore(bytes: &[u8]) -> Result<Self, Rejection> {
        Simulation::restore_state(bytes).map_err(|e| format!("engine {e}"))
    }
}

/// A quarter vehicle (either tire): input [ω_w].
impl<P: VehicleSpec> Engine<1> for VehicleSim<P> {
    type Params = P;

    fn start(params: &P, [omega_w]: [f64; 1], options: SolverOptions) -> Result<Self, Rejection> {
        let mut vehicle =
            VehicleSim::new(params.clone(), options).map_err(|e| format!("cannot start the vehicle: {e}"))?;
        vehicle.set_omega_w(omega_w).map_err(|e| e.to_string())?;
        Ok(vehicle)
    }

    fn hold(&mut self, [omega_w]: [f64; 1]) -> Result<(), Rejection> {
        self.set_omega_w(omega_w).map_err(|e| format!("held {e}"))
    }

    fn inputs(&self) -> [f64; 1] {
        [self.omega_w()]
    }

    fn params(&self) -> &P {
        VehicleSim::params(self)
    }

    fn time(&self) -> f64 {
        VehicleSim::time(self)
    }

    fn save(&self) -> Vec<u8> {
        self.save_state()
    }

    fn restore(bytes: &[u8]) -> Result<Self, Rejection> {
        VehicleSim::restore_state(bytes).map_err(|e| format!("vehicle {e}"))
    }
}

/// The solver options for the tolerance fmi2SetupExperiment gave (none: the default), checked
/// as the engine checks them.
pub fn solver_options(tolerance: Option<f64>) -> Result<SolverOptions, Rejection> {
    let options =
        SolverOptions { rtol: tolerance.unwrap_or(SolverOptions::default().rtol), ..SolverOptions::default() };
    match options.validate() {
        Ok(()) => Ok(options),
        Err(_) => Err(format!("tolerance {} must lie in (0, 0.01)", options.rtol)),
    }
}

/// The parameter `input_extrapolation` as an FMU sets it (an Integer widened to f64): 0 hold,
/// 1 midpoint.
pub fn extrapolation_from_number(value: f64) -> Result<Extrapolation, Rejection> {
    Extrapolation::from_code(value as i64)
        .filter(|e| e.code() as f64 == value)
        .ok_or_else(|| format!("input_extrapolation = {value}: 0 (hold) or 1 (midpoint)"))
}

/// The parameters, inputs and experiment an importer set, the engine built from them, and how
/// the inputs are held over a step.
pub struct Held<E: Engine<N>, const N: usize> {
    params: E::Params,
    /// The inputs as set by the importer; the engine takes them at the next step.
    inputs: [f64; N],
    /// Which inputs were set to another value since the engine last took them.
    changed: [bool; N],
    experiment: Experiment,
    extrapolation: Extrapolation,
    /// The inputs at the last communication point, for the extrapolation.
    history: InputHistory<N>,
    /// Built at the end of initialization (earlier on demand, and dropped again whenever a
    /// parameter or input changes before then).
    engine: Option<E>,
}

/// What a step moves of [`Held`] besides the engine ([`Held::step_start`]): an adapter that
/// takes a step back restores it with the engine it kept.
#[derive(Clone, Copy, Debug)]
pub struct StepStart<const N: usize> {
    inputs: [f64; N],
    changed: [bool; N],
    history: InputHistory<N>,
}

impl<E: Engine<N>, const N: usize> Held<E, N> {
    /// What [`Held::take_back`] returns to (the engine aside).
    pub fn step_start(&self) -> StepStart<N> {
        StepStart { inputs: self.inputs, changed: self.changed, history: self.history }
    }

    /// Back to `start` (the caller restores the engine).
    pub fn take_back(&mut self, start: StepStart<N>) {
        (self.inputs, self.changed, self.history) = (start.inputs, start.changed, start.history);
    }

    pub fn new(params: E::Params, inputs: [f64; N]) -> Self {
        Held {
            params,
            inputs,
            changed: [false; N],
            experiment: Experiment::NONE,
            extrapolation: Extrapolation::Hold,
            history: InputHistory::default(),
            engine: None,
        }
    }

    pub fn params(&self) -> &E::Params {
        &self.params
    }

    pub fn inputs(&self) -> [f64; N] {
        self.inputs
    }

    /// Inputs set since the engine last took them.
    pub fn pending(&self) -> bool {
        self.changed.contains(&true)
    }

    pub fn experiment(&self) -> &Experiment {
        &self.experiment
    }

    pub fn extrapolation(&self) -> Extrapolation {
        self.extrapolation
    }

    /// fmi2SetupExperiment: the tolerance checked, the engine rebuilt on demand.
    pub fn setup_experiment(&mut self, experiment: &Experiment) -> Result<(), Rejection> {
        solver_options(experiment.tolerance)?;
        self.experiment = *experiment;
        self.engine = None;
        Ok(())
    }

    /// The engine, built from the current parameters and inputs if there is none yet.
    #[inline]
    pub fn engine(&mut self) -> Result<&mut E, Rejection> {
        if self.engine.is_none() {
            // Checked by setup_experiment.
            let options = solver_options(self.experiment.tolerance).unwrap_or_default();
            self.engine = Some(E::start(&self.params, self.inputs, options)?);
            self.changed = [false; N];
        }
        Ok(self.engine.as_mut().expect("just built"))
    }

    /// The engine if it is built.
    pub fn built(&self) -> Option<&E> {
        self.engine.as_ref()
    }

    pub fn built_mut(&mut self) -> Option<&mut E> {
        self.engine.as_mut()
    }

    /// The FMU's time: the experiment's start plus the engine's.
    pub fn time(&mut self) -> Result<f64, Rejection> {
        let start = self.experiment.start_time;
        Ok(start + self.engine()?.time())
    }

    /// Takes the values one set call wrote (each checked by the caller: all or none); returns
    /// whether a parameter or input changed. Before initialization ends a change drops the
    /// engine, to be rebuilt from the new values.
    pub fn take(&mut self, params: E::Params, inputs: [f64; N], extrapolation: Extrapolation, stage: Stage) -> bool {
        let new_params = params != self.params;
        for (flag, (new, old)) in self.changed.iter_mut().zip(inputs.iter().zip(&self.inputs)) {
            *flag |= new_params || new != old;
        }
        let changed = new_params || inputs != self.inputs;
        if changed && stage == Stage::Setup {
            self.engine = None;
        }
        (self.params, self.inputs, self.extrapolation) = (params, inputs, extrapolation);
        changed
    }

    /// The engine ready for a step to `target`: the inputs to hold over it (as set, or their
    /// extrapolation) passed on if they may differ from the engine's, and the input history
    /// moved on. A refused value changes nothing in the engine; the inputs fall back to its.
    #[inline]
    pub fn engine_for_step(&mut self, target: f64) -> Result<&mut E, Rejection> {
        self.engine_for_step_with(target, false, |_, _, _, held| held)
    }

    /// [`Held::engine_for_step`] with the held inputs decided by the adapter:
    /// `decide(now, h, as_set, extrapolated)` gives them; `moves`: they may differ from the
    /// engine's although nothing was set (input derivatives, the corner's coupling).
    #[inline]
    pub fn engine_for_step_with(
        &mut self,
        target: f64,
        moves: bool,
        decide: impl FnOnce(f64, f64, [f64; N], [f64; N]) -> [f64; N],
    ) -> Result<&mut E, Rejection> {
        let now = self.time()?;
        let mut history = self.history;
        let extrapolated = history.held(self.extrapolation, now, target - now, self.inputs);
        let held = decide(now, target - now, self.inputs, extrapolated);
        let pass_on = self.pending() || moves || self.extrapolation != Extrapolation::Hold;
        if pass_on {
            self.hold_in_engine(held)?;
        }
        self.history = history;
        Ok(self.engine.as_mut().expect("built by time()"))
    }

    /// The engine ready for a later piece of the communication step under way (FMI 3.0: after
    /// an event inside it): an input set to another value since (in the intermediate-update
    /// callback) is held as set from here on, the others as the step began (extrapolated or
    /// not); the input history stays the step's, so the next step extrapolates from the step's
    /// start as if it had not stopped.
    pub fn engine_for_piece(&mut self) -> Result<&mut E, Rejection> {
        let mut held = self.engine()?.inputs();
        if self.pending() {
            for ((slot, &set), &changed) in held.iter_mut().zip(&self.inputs).zip(&self.changed) {
                if changed {
                    *slot = set;
                }
            }
            self.hold_in_engine(held)?;
        }
        Ok(self.engine.as_mut().expect("just built"))
    }

    /// Passes `held` to the built engine; a refused value leaves the inputs at the engine's.
    fn hold_in_engine(&mut self, held: [f64; N]) -> Result<(), Rejection> {
        let engine = self.engine.as_mut().expect("built before");
        let applied = engine.hold(held);
        self.changed = [false; N];
        if applied.is_err() {
            self.inputs = engine.inputs();
        }
        applied
    }

    /// An FMU state: the adapter's numbers (extrapolation, input history, then `extra`) ahead
    /// of the engine's bytes, in the layout `layout`.
    pub fn save(&mut self, layout: &AdapterState, extra: &[f64]) -> Result<Vec<u8>, Rejection> {
        let mut numbers = vec![self.extrapolation.code() as f64];
        numbers.extend(self.history.to_numbers());
        numbers.extend_from_slice(extra);
        Ok(layout.encode(&numbers, &self.engine()?.save()))
    }

    /// The adapter of [`Held::save`]'s bytes with the layer's experiment and inputs, and the
    /// `extra` numbers saved with it.
    pub fn restore(
        layout: &AdapterState,
        bytes: &[u8],
        experiment: &Experiment,
        inputs: &[f64],
    ) -> Result<(Self, Vec<f64>), Rejection> {
        let (numbers, engine) = layout.decode(bytes)?;
        let history_end = 3 + N;
        if numbers.len() < history_end {
            return Err("corrupt adapter state (too few numbers)".into());
        }
        let extrapolation = extrapolation_from_number(numbers[0])?;
        let history = InputHistory::from_numbers(&numbers[1..history_end]).ok_or("corrupt input history")?;
        let inputs: [f64; N] =
            inputs.try_into().map_err(|_| format!("a state of this FMU has {N} inputs, not {}", inputs.len()))?;
        let engine = E::restore(engine)?;
        let held = Held {
            params: engine.params().clone(),
            inputs,
            // The layer's inputs are passed on at the next step.
            changed: [true; N],
            experiment: *experiment,
            extrapolation,
            history,
            engine: Some(engine),
        };
        Ok((held, numbers[history_end..].to_vec()))
    }
}

/// The layout of an FMU adapter's own part of a state, ahead of the engine's bytes: its numbers
/// (the input history, …) behind a magic word and a version, in little-endian 8-byte words:
/// [magic, version, count, numbers…, engine bytes…].
#[derive(Clone, Copy, Debug)]
pub struct AdapterState {
    pub magic: &'static [u8; 8],
    /// Bump when the numbers change; older bytes are then refused, not misread.
    pub version: u64,
    pub count: usize,
}

impl AdapterState {
    pub fn encode(&self, numbers: &[f64], engine: &[u8]) -> Vec<u8> {
        debug_assert_eq!(numbers.len(), self.count);
        let mut bytes = Writer::starting_with(self.magic);
        bytes.u64(self.version);
        bytes.u64(numbers.len() as u64);
        numbers.iter().for_each(|&v| bytes.f64(v));
        bytes.bytes(engine);
        bytes.into_bytes()
    }

    /// The numbers and the engine's bytes of [`AdapterState::encode`].
    pub fn decode<'a>(&self, bytes: &'a [u8]) -> Result<(Vec<f64>, &'a [u8]), Rejection> {
        let mut r = Reader::new(bytes);
        if r.take::<8>().as_ref() != Ok(self.magic) {
            return Err("not a state of this FMU (bad magic or too short)".into());
        }
        let version = r.u64().map_err(|_| "truncated state")?;
        if version != self.version {
            return Err(format!("adapter state version {version}, this build reads version {}", self.version));
        }
        let count = r.u64().ok();
        if count != Some(self.count as u64) || bytes.len() < 8 * (self.count + 3) {
            return Err(format!("corrupt adapter state ({count:?} numbers, {} bytes)", bytes.len()));
        }
        let numbers = (0..self.count).map(|_| r.f64().expect("length checked")).collect();
        Ok((numbers, r.rest()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tolerance_and_the_extrapolation_code_are_checked() {
        assert_eq!(solver_options(None), Ok(SolverOptions::default()));
        assert_eq!(solver_options(Some(1e-6)).map(|o| o.rtol), Ok(1e-6));
        assert!(solver_options(Some(0.01)).is_err() && solver_options(Some(f64::NAN)).is_err());
        assert!(solver_options(Some(0.0)).is_err());
        assert_eq!(extrapolation_from_number(1.0), Ok(Extrapolation::Midpoint));
        assert_eq!(extrapolation_from_number(0.0), Ok(Extrapolation::Hold));
        assert!(extrapolation_from_number(0.5).is_err() && extrapolation_from_number(2.0).is_err());
    }

    #[test]
    fn adapter_numbers_precede_the_engine_bytes() {
        let layout = AdapterState { magic: b"TESTADPT", version: 3, count: 2 };
        let bytes = layout.encode(&[1.5, -2.0], b"engine");
        assert_eq!(layout.decode(&bytes), Ok((vec![1.5, -2.0], &b"engine"[..])));
        assert!(AdapterState { count: 3, ..layout }.decode(&bytes).is_err());
        assert!(AdapterState { version: 4, ..layout }.decode(&bytes).unwrap_err().contains("version 3"));
        assert!(AdapterState { magic: b"OTHERADP", ..layout }.decode(&bytes).unwrap_err().contains("magic"));
        assert!(layout.decode(&bytes[..30]).is_err());
        assert!(layout.decode(b"").is_err());
    }
}
