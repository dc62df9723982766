//! The corner as an `fmi_export` model: `Simulation` behind the model trait. The layer checks
//! phases, arguments and value references; this adapter binds variables to the engine and
//! decides when the engine is (re)built.
//!
//! - Parameters and inputs set before the end of initialization rebuild the simulation on
//!   demand; after it, inputs take effect at the next step (outputs read before it already
//!   show their direct effect on `Tf` and `p`), and an unchanged input does not restart the
//!   integrator, so results do not depend on the communication step.
//! - With `input_extrapolation` = 1 a step holds the midpoint of the inputs' linear
//!   extrapolation from the last two communication points (`brake_corner::vehicle::coupling`;
//!   a pressure extrapolated below zero holds at zero): for masters that step every FMU at
//!   once. Results then depend on the communication step, by definition.
//! - Model Exchange (`exchange.rs`): the engine builds the start at the end of initialization,
//!   then the importer integrates the state; outputs are read from it in the current mode.
//! - The state bytes are the engine's own (versioned, checksummed) behind the adapter's
//!   (extrapolation, input history); the layer keeps the inputs and the experiment around them.

use brake_corner::model::{Inputs, Params};
use brake_corner::sim::{Outputs, Simulation, SolverOptions};
use brake_corner::vehicle::coupling::{solver_options, AdapterState, Extrapolation, InputHistory};
use fmi_export::log::Logger;
use fmi_export::model::{
    Advance, DiscreteUpdate, Experiment, Fmi3Capabilities, Instantiation, Model, Rejection, Stage, Until,
};
use fmi_export::phases::Status;
use fmi_export::variables::Description;

use crate::step_outputs::{self, StepOutputs};
use crate::variables::{self, Binding};
use exchange::{exactly, Exchange};

mod budget;
mod events;
pub mod exchange;

pub use budget::MAX_STEPS_PER_CALL;

pub struct Corner {
    params: Params,
    /// Inputs as set by the importer; applied to the simulation at the next step.
    inputs: Inputs,
    /// The inputs were set since the simulation last took them (so the step passes them on).
    inputs_pending: bool,
    experiment: Experiment,
    /// The engine: built at the end of initialization (earlier on demand, and dropped again
    /// whenever a parameter or input changes before then).
    sim: Option<Simulation>,
    /// Outputs at the current time, computed on the first read after a change.
    outputs: Option<Outputs>,
    extrapolation: Extrapolation,
    /// [p_r, T_ext] at the last communication point, for the extrapolation.
    history: InputHistory<2>,
    /// What the last step did (None before the first: then they describe the start).
    step: Option<StepOutputs>,
    /// Instantiated for Model Exchange.
    model_exchange: bool,
    /// Model Exchange after initialization: the importer's state and the mode.
    exchange: Option<Exchange>,
    /// The pieces of the communication step so far (`budget.rs`); None outside one.
    pieces: Option<u32>,
    /// What the step goes back to if it spends the work budget (`budget.rs`).
    rollback: Option<budget::Rollback>,
}

/// The adapter's part of a state: the extrapolation code, the input history, the step outputs.
const STATE: AdapterState = AdapterState { magic: b"CORNRFMU", version: 1, count: 5 + step_outputs::NUMBERS };

impl Corner {
    fn new(model_exchange: bool) -> Corner {
        Corner {
            params: Params::paper(),
            inputs: variables::start_inputs(),
            inputs_pending: false,
            experiment: Experiment::NONE,
            sim: None,
            outputs: None,
            extrapolation: Extrapolation::Hold,
            history: InputHistory::default(),
            step: None,
            model_exchange,
            exchange: None,
            pieces: None,
            rollback: None,
        }
    }

    /// The Model Exchange state, which exists from the end of initialization on.
    fn exchange(&mut self) -> Result<&mut Exchange, Rejection> {
        self.outputs = None;
        self.exchange.as_mut().ok_or_else(|| "the continuous states exist from the end of initialization on".into())
    }

    /// The Model Exchange state, or before initialization ends the start it will hand over
    /// (the states and derivatives are initial unknowns).
    fn exchange_or_start(&mut self) -> Result<std::borrow::Cow<'_, Exchange>, Rejection> {
        if self.exchange.is_some() {
            return Ok(std::borrow::Cow::Borrowed(self.exchange()?));
        }
        let start = self.experiment.start_time;
        Ok(std::borrow::Cow::Owned(Exchange::from_start(self.simulation()?, start)))
    }

    fn step_outputs(&mut self) -> Result<StepOutputs, Rejection> {
        if self.exchange.is_some() {
            let t_norm = self.current_outputs()?.t_norm;
            return Ok(StepOutputs::instant(t_norm, self.exchange()?.mode().contact));
        }
        match self.step {
            Some(step) => Ok(step),
            None => Ok(StepOutputs::at(self.simulation()?)),
        }
    }

    fn options(&self) -> SolverOptions {
        // Checked by setup_experiment.
        solver_options(self.experiment.tolerance).unwrap_or_default()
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

    /// The simulation ready for a step to `target`: the inputs to hold over it (as set, or
    /// their extrapolation) passed on, restarting the integrator only if a value really
    /// changed, and the input history moved on.
    #[inline]
    fn simulation_for_step(&mut self, target: f64) -> Result<&mut Simulation, Rejection> {
        let now = self.time()?;
        let (held, history) = self.held_inputs(now, target);
        let pending = self.inputs_pending || self.extrapolation != Extrapolation::Hold;
        // The field itself, so that the other fields stay assignable while it is borrowed.
        let sim = self.sim.as_mut().expect("built by time()");
        if pending {
            let applied = sim.set_inputs(held);
            self.inputs_pending = false;
            if let Err(e) = applied {
                // Nothing changed in the simulation: the inputs fall back to those it runs with.
                self.inputs = sim.inputs();
                self.outputs = None;
                return Err(e.to_string());
            }
        }
        self.history = history;
        Ok(sim)
    }

    fn current_outputs(&mut self) -> Result<Outputs, Rejection> {
        if let Some(outputs) = self.outputs {
            return Ok(outputs);
        }
        if let Some(exchange) = &self.exchange {
            // Inputs act at once: the importer owns the time.
            let outputs = exchange.outputs(&self.inputs);
            self.outputs = Some(outputs);
            return Ok(outputs);
        }
        let (inputs, pending) = (self.inputs, self.inputs_pending);
        let sim = self.simulation()?;
        let outputs = if !pending || sim.inputs() == inputs {
            sim.outputs()
        } else {
            // Inputs set since the last step act on the outputs at once (Tf and p feed
            // through); the simulation itself switches to them at the next step.
            let mut preview = sim.clone();
            preview.set_inputs(inputs).map_err(|e| e.to_string())?;
            preview.outputs()
        };
        self.outputs = Some(outputs);
        Ok(outputs)
    }

    /// Reads variables; `convert` turns the engine's number into the value of the type.
    fn read<T>(&mut self, vrs: &[u32], out: &mut [T], convert: fn(f64) -> T) -> Result<(), Rejection> {
        // Outputs and derived parameters are computed once per call, and only if asked for
        // (without allocating: this runs after every step).
        let (mut needs_outputs, mut needs_derived, mut needs_step) = (false, false, false);
        let mut needs_derivatives = false;
        for &vr in vrs {
            let (_, binding) = variables::by_vr(vr)?;
            needs_outputs |= matches!(binding, Binding::Output(_));
            needs_derived |= binding == Binding::Calculated;
            needs_step |= matches!(binding, Binding::Step(_));
            needs_derivatives |= matches!(binding, Binding::Derivative(_));
        }
        let outputs = if needs_outputs { Some(self.current_outputs()?.values()) } else { None };
        let step = if needs_step { Some(self.step_outputs()?) } else { None };
        let derivatives = if needs_derivatives { Some(self.state_derivatives()?) } else { None };
        let derived = needs_derived.then(|| self.params.derived());
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            let (v, binding) = variables::by_vr(vr)?;
            let value = match binding {
                Binding::Input(input) => input.get(&self.inputs),
                Binding::Parameter => self.params.get(v.name).expect("parameter names are checked by the tests"),
                Binding::Extrapolation => self.extrapolation.code() as f64,
                Binding::Calculated => {
                    derived.as_ref().expect("computed above").get(v.name).expect("names checked while compiling")
                }
                Binding::Output(i) => outputs.expect("read above")[i],
                Binding::Step(slot) => slot.get(step.as_ref().expect("read above")),
                Binding::Derivative(i) => derivatives.expect("read above")[i],
            };
            *slot = convert(value);
        }
        Ok(())
    }

    /// d/dt [θ1, δ, ω1, ω2] now: of the importer's state in Model Exchange, else of the engine's.
    fn state_derivatives(&mut self) -> Result<brake_corner::model::State, Rejection> {
        let inputs = self.inputs;
        if let Some(exchange) = &self.exchange {
            return Ok(exchange.derivatives(&inputs));
        }
        let sim = self.simulation()?;
        Ok(sim.model().rhs(&sim.mode(), &inputs, &sim.state()))
    }

    /// Sets inputs and parameters, all or none.
    fn write(&mut self, vrs: &[u32], values: impl Iterator<Item = f64>, stage: Stage) -> Result<(), Rejection> {
        let mut params = self.params.clone();
        let mut inputs = self.inputs;
        let mut extrapolation = self.extrapolation;
        for (&vr, value) in vrs.iter().zip(values) {
            match variables::by_vr(vr)? {
                (_, Binding::Input(slot)) => slot.set(&mut inputs, value),
                (_, Binding::Extrapolation) if stage == Stage::Setup => {
                    extrapolation = Extrapolation::from_number(value)?
                }
                (v, Binding::Parameter) if stage == Stage::Setup => {
                    params.set(v.name, value).map_err(|e| e.to_string())?
                }
                (v, _) => return Err(format!("{} cannot be set during the simulation", v.describe())),
            }
        }
        // A negative pressure is refused here, at the call that sets it, not one step later.
        inputs.validate()?;
        if params != self.params || inputs != self.inputs {
            self.outputs = None;
            self.inputs_pending = true;
            if stage == Stage::Setup {
                // Before initialization ends the simulation is rebuilt from the new values.
                self.sim = None;
                self.step = None;
                self.exchange = None;
            }
        }
        self.params = params;
        self.inputs = inputs;
        self.extrapolation = extrapolation;
        Ok(())
    }

    /// The inputs to hold over the step to `target` (the inputs as set, or their extrapolation),
    /// with the history they leave for the next step.
    fn held_inputs(&self, now: f64, target: f64) -> (Inputs, InputHistory<2>) {
        let mut history = self.history;
        let [p_r, t_ext] = history.held(self.extrapolation, now, target - now, [self.inputs.p_r, self.inputs.t_ext]);
        (Inputs { p_r: p_r.max(0.0), t_ext }, history)
    }

    fn log_new_events(&self, log: &Logger, count: u64) {
        let Some(sim) = &self.sim else { return };
        let events = sim.event_log();
        let shown = (count as usize).min(events.len());
        for e in events.iter().skip(events.len() - shown) {
            let at = self.experiment.start_time + e.time;
            log.log(
                Status::Ok,
                "logEvents",
                &format!("t = {at:.9} s: {:?}, now {:?} (delta = {:.6e} rad)", e.kind, e.mode, e.delta),
            );
        }
    }
}

impl Model for Corner {
    fn description() -> &'static Description {
        &variables::DESCRIPTION
    }

    fn instantiate(instantiation: &Instantiation) -> Result<Corner, Rejection> {
        Ok(Corner::new(instantiation.model_exchange))
    }

    fn reset(&mut self) {
        *self = Corner::new(self.model_exchange);
    }

    fn setup_experiment(&mut self, experiment: &Experiment) -> Result<(), Rejection> {
        solver_options(experiment.tolerance)?;
        self.experiment = *experiment;
        self.sim = None;
        self.step = None;
        self.exchange = None;
        Ok(())
    }

    fn exit_initialization_mode(&mut self) -> Result<(), Rejection> {
        let (start, model_exchange) = (self.experiment.start_time, self.model_exchange);
        let sim = self.simulation()?;
        if model_exchange {
            let exchange = Exchange::from_start(sim, start);
            self.exchange = Some(exchange);
            self.outputs = None;
        }
        Ok(())
    }

    fn time(&mut self) -> Result<f64, Rejection> {
        if let Some(exchange) = &self.exchange {
            return Ok(exchange.time());
        }
        let start = self.experiment.start_time;
        Ok(start + self.simulation()?.time())
    }

    fn get_reals(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), Rejection> {
        self.read(vrs, values, |v| v)
    }

    fn get_integers(&mut self, vrs: &[u32], values: &mut [i64]) -> Result<(), Rejection> {
        // Saturating: the switch counter is a u64 in the engine.
        self.read(vrs, values, |v| v as i64)
    }

    fn get_booleans(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<(), Rejection> {
        self.read(vrs, values, |v| v != 0.0)
    }

    fn set_reals(&mut self, vrs: &[u32], values: &[f64], stage: Stage) -> Result<(), Rejection> {
        self.write(vrs, values.iter().copied(), stage)
    }

    fn set_integers(&mut self, vrs: &[u32], values: &[i64], stage: Stage) -> Result<(), Rejection> {
        self.write(vrs, values.iter().map(|&v| v as f64), stage)
    }

    fn set_booleans(&mut self, vrs: &[u32], values: &[bool], stage: Stage) -> Result<(), Rejection> {
        self.write(vrs, values.iter().map(|&v| if v { 1.0 } else { 0.0 }), stage)
    }

    /// Every contact switch is located inside the step; with [`Until::FirstEvent`] the step
    /// stops at the first (FMI 3.0 early return, `events.rs`).
    #[inline]
    fn advance_to(&mut self, target: f64, until: Until, log: &Logger) -> Result<Advance, Rejection> {
        if until == Until::FirstEvent {
            return self.advance_to_first_event(target, log);
        }
        let start = self.experiment.start_time;
        let events_logged = log.logs("logEvents");
        let continued = self.step_so_far();
        let sim = self.simulation_for_step(target)?;
        let events_before = sim.all_events();
        let mut step = continued.unwrap_or_else(|| StepOutputs::at(sim));
        let advanced = budget::within(sim, MAX_STEPS_PER_CALL, |sim| step.watch(sim, target - start));
        let (time, events_after) = (start + sim.time(), sim.all_events());
        self.outputs = None;
        self.step = Some(step);
        if events_logged {
            self.log_new_events(log, events_after - events_before);
        }
        Ok(Advance { time, stop: budget::stop_of(advanced) })
    }

    fn fmi3_capabilities() -> Fmi3Capabilities {
        crate::FMI3_CAPABILITIES
    }

    fn begin_communication_step(&mut self, rollback: bool) {
        self.begin_step(rollback);
    }

    fn roll_back_step(&mut self) -> Result<(), Rejection> {
        self.roll_back()
    }

    /// Model Exchange: one step of the event iteration (`exchange.rs`). Co-Simulation: the
    /// switch of the event the step stopped at (FMI 3.0 Event Mode, `events.rs`).
    fn update_discrete_states(&mut self, log: &Logger) -> Result<DiscreteUpdate, Rejection> {
        if self.exchange.is_some() {
            let inputs = self.inputs;
            return self.exchange()?.update(&inputs, log);
        }
        self.apply_due_switch()
    }

    // ---- Model Exchange (`exchange.rs`) -----------------------------------------------------

    fn continuous_state_count(&self) -> usize {
        4
    }

    fn event_indicator_count(&self) -> usize {
        brake_corner::model::modes::INDICATORS
    }

    fn set_time(&mut self, time: f64) -> Result<(), Rejection> {
        self.exchange()?.set_time(time);
        Ok(())
    }

    fn continuous_states(&mut self, x: &mut [f64]) -> Result<(), Rejection> {
        exactly(x, "states asked for")?;
        x.copy_from_slice(self.exchange_or_start()?.states().as_slice());
        Ok(())
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), Rejection> {
        self.exchange()?.set_states(x)
    }

    fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), Rejection> {
        let inputs = self.inputs;
        exactly(dx, "derivatives asked for")?;
        dx.copy_from_slice(self.exchange()?.derivatives(&inputs).as_slice());
        Ok(())
    }

    fn event_indicators(&mut self, z: &mut [f64]) -> Result<(), Rejection> {
        let inputs = self.inputs;
        let indicators = self.exchange_or_start()?.event_indicators(&inputs);
        if z.len() != indicators.len() {
            return Err(format!("{} event indicators asked for, the corner has {}", z.len(), indicators.len()));
        }
        z.copy_from_slice(&indicators);
        Ok(())
    }

    fn nominals(&mut self, nominals: &mut [f64]) -> Result<(), Rejection> {
        exactly(nominals, "nominals asked for")?;
        nominals.copy_from_slice(self.exchange_or_start()?.nominals().as_slice());
        Ok(())
    }

    fn save_state(&mut self) -> Result<Vec<u8>, Rejection> {
        if self.model_exchange {
            return Err(
                "FMU states of a Model Exchange instance are not provided (canGetAndSetFMUstate=\"false\")".into()
            );
        }
        let mut numbers = vec![self.extrapolation.code() as f64];
        numbers.extend(self.history.to_numbers());
        numbers.extend(self.step_outputs()?.to_numbers());
        Ok(STATE.encode(&numbers, &self.simulation()?.save_state()))
    }

    fn restore_state(bytes: &[u8], experiment: &Experiment, inputs: &[f64]) -> Result<Corner, Rejection> {
        let (numbers, engine) = STATE.decode(bytes)?;
        let extrapolation = Extrapolation::from_number(numbers[0])?;
        let history = InputHistory::from_numbers(&numbers[1..5]).ok_or("corrupt input history")?;
        let step = StepOutputs::from_numbers(&numbers[5..]).ok_or("corrupt step outputs")?;
        let sim = Simulation::restore_state(engine).map_err(|e| format!("engine {e}"))?;
        let mut restored = Inputs { p_r: 0.0, t_ext: 0.0 };
        for (slot, &value) in variables::input_slots().zip(inputs) {
            slot.set(&mut restored, value);
        }
        Ok(Corner {
            params: sim.params().clone(),
            inputs: restored,
            inputs_pending: true,
            experiment: *experiment,
            sim: Some(sim),
            outputs: None,
            extrapolation,
            history,
            step: Some(step),
            model_exchange: false,
            exchange: None,
            pieces: None,
            rollback: None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi_export::model::Stop;

    #[test]
    fn a_restored_state_continues_bit_identically() {
        for extrapolation in [0, 1] {
            let mut corner = Corner::new(false);
            corner.setup_experiment(&Experiment { start_time: 0.0, stop_time: Some(21.0), tolerance: None }).unwrap();
            corner.set_reals(&[0], &[1.5e5], Stage::Setup).unwrap();
            corner.set_integers(&[53], &[extrapolation], Stage::Setup).unwrap();
            corner.exit_initialization_mode().unwrap();
            let log = Logger::new(Box::new(Silent), Corner::description(), false);
            // A torque that changes every step: the extrapolation's history is in the state.
            for (k, target) in [0.1, 0.2, 0.37].into_iter().enumerate() {
                corner.set_reals(&[1], &[10.0 * k as f64], Stage::Simulation).unwrap();
                corner.advance_to(target, Until::Target, &log).unwrap();
            }
            let bytes = corner.save_state().unwrap();
            let mut inputs = [0.0; 2];
            corner.get_reals(&[0, 1], &mut inputs).unwrap();
            let mut restored = Corner::restore_state(&bytes, &corner.experiment, &inputs).unwrap();
            assert_eq!(restored.inputs, corner.inputs);
            for model in [&mut corner, &mut restored] {
                model.set_reals(&[1], &[5.0], Stage::Simulation).unwrap();
                assert_eq!(model.advance_to(1.0, Until::Target, &log).unwrap().stop, Stop::Reached);
            }
            let outputs = |c: &mut Corner| c.current_outputs().unwrap().values().map(f64::to_bits);
            assert_eq!(outputs(&mut corner), outputs(&mut restored), "extrapolation {extrapolation}");
            assert!(Corner::restore_state(&bytes[..bytes.len() - 1], &corner.experiment, &inputs).is_err());
        }
    }

    struct Silent;

    impl fmi_export::log::LogSink for Silent {
        fn log(&self, _: Status, _: &str, _: &str) {}
    }
}
