//! The corner as an `fmi_export` model: `Simulation` behind the model trait. The layer checks
//! phases, arguments and value references; this adapter binds variables to the engine, and
//! `fmu_adapter::Held` (shared with the vehicle's FMU) decides when the engine is (re)built and
//! which inputs it holds over a step. An instance is a Co-Simulation or a Model Exchange one
//! (`Interface`), each with only its own state.
//!
//! - Parameters and inputs set before the end of initialization rebuild the simulation on
//!   demand; after it, inputs take effect at the next step (outputs read before it already
//!   show their direct effect on `Tf` and `p`), and an unchanged input does not restart the
//!   integrator, so results do not depend on the communication step.
//! - With `input_extrapolation` = 1 a step holds the midpoint of the inputs' linear
//!   extrapolation from the last two communication points (`brake_corner::vehicle::coupling`;
//!   a pressure extrapolated below zero holds at zero): for masters that step every FMU at
//!   once. Results then depend on the communication step, by definition.
//! - With `coupling` = 1 (`crate::coupling`) T_ext is held at the corner's own estimate of its
//!   mean over the step and `omega2_pred` is the flange speed predicted for the coming one; T_ext's
//!   derivatives from fmi2SetRealInputDerivatives override both extrapolations for one step.
//! - FMI 3.0: the pieces of a step that stops at events are one communication step; a T_ext set
//!   in the intermediate-update callback is held as set for the rest of it (`Held::engine_for_piece`).
//! - Model Exchange (`exchange.rs`): the engine builds the start at the end of initialization,
//!   then the importer integrates the state; outputs are read from it in the current mode.
//! - The state bytes are the engine's own (versioned, checksummed) behind the adapter's
//!   (extrapolation, input history); the layer keeps the inputs and the experiment around them.

use brake_corner::model::{Inputs, Params};
use brake_corner::sim::{Outputs, Simulation};
use fmi_export::log::Logger;
use fmi_export::model::{
    Advance, DiscreteUpdate, Experiment, Fmi3Capabilities, Instantiation, Model, Rejection, Stage, Until,
};
use fmi_export::status::Status;
use fmi_export::variables::Description;
use fmu_adapter::{extrapolation_from_number, AdapterState, Held};

use crate::coupling::{self, CornerSide, Coupling};
use crate::step_outputs::{self, StepOutputs};
use crate::variables::{self, Binding};
use brake_corner::model::InputSlot;
use exchange::{exactly, Exchange};

mod budget;
mod events;
pub mod exchange;

pub use budget::MAX_STEPS_PER_CALL;

pub struct Corner {
    /// The parameters, the inputs [p_r, T_ext] as set by the importer (applied to the engine at
    /// the next step), the experiment, the engine built from them, the input extrapolation.
    held: Held<Simulation, 2>,
    /// Outputs at the current time, computed on the first read after a change.
    outputs: Option<Outputs>,
    /// What only the interface the instance was made for has.
    interface: Interface,
    /// The corner's side of a vehicle co-simulation: `coupling`, `omega2_pred`, T_ext's derivatives.
    side: CornerSide,
    /// Co-Simulation: the pieces of the communication step so far (`budget.rs`); None
    /// outside one.
    pieces: Option<u32>,
    /// Co-Simulation: what the step goes back to if it spends the work budget (`budget.rs`).
    rollback: Option<budget::Rollback>,
    /// Co-Simulation: the engine's time and the coupling's side as the communication step under
    /// way began (its held T_ext decided), for the flange speed after each of its pieces.
    step_began: Option<(f64, CornerSide)>,
}

/// The interface an instance was instantiated for.
enum Interface {
    /// What the last step did (None before the first: then they describe the start).
    CoSimulation { step: Option<StepOutputs> },
    /// The importer's state and the mode, from the end of initialization on (before it, the
    /// engine's start); boxed, as it is some 30 times the size of the step outputs.
    ModelExchange { exchange: Option<Box<Exchange>> },
}

impl Interface {
    fn new(model_exchange: bool) -> Interface {
        if model_exchange {
            Interface::ModelExchange { exchange: None }
        } else {
            Interface::CoSimulation { step: None }
        }
    }

    fn exchange(&self) -> Option<&Exchange> {
        match self {
            Interface::ModelExchange { exchange } => exchange.as_deref(),
            Interface::CoSimulation { .. } => None,
        }
    }

    /// Back to before initialization (the engine is rebuilt).
    fn restart(&mut self) {
        *self = Interface::new(matches!(self, Interface::ModelExchange { .. }));
    }
}

/// The adapter's part of a state: the extrapolation code, the input history, the step outputs,
/// the coupling's side.
const STATE: AdapterState =
    AdapterState { magic: b"CORNRFMU", version: 2, count: 5 + step_outputs::NUMBERS + coupling::NUMBERS };

impl Corner {
    fn new(model_exchange: bool) -> Corner {
        let Inputs { p_r, t_ext } = variables::start_inputs();
        Corner {
            held: Held::new(Params::paper(), [p_r, t_ext]),
            outputs: None,
            interface: Interface::new(model_exchange),
            side: CornerSide::default(),
            pieces: None,
            rollback: None,
            step_began: None,
        }
    }

    /// The inputs as set.
    fn inputs(&self) -> Inputs {
        let [p_r, t_ext] = self.held.inputs();
        Inputs { p_r, t_ext }
    }

    /// The Model Exchange state, which exists from the end of initialization on.
    fn exchange(&mut self) -> Result<&mut Exchange, Rejection> {
        self.outputs = None;
        match &mut self.interface {
            Interface::ModelExchange { exchange: Some(exchange) } => Ok(exchange),
            _ => Err("the continuous states exist from the end of initialization on".into()),
        }
    }

    /// The Model Exchange state, or before initialization ends the start it will hand over
    /// (the states and derivatives are initial unknowns).
    fn exchange_or_start(&mut self) -> Result<std::borrow::Cow<'_, Exchange>, Rejection> {
        if self.interface.exchange().is_some() {
            return Ok(std::borrow::Cow::Borrowed(self.exchange()?));
        }
        let start = self.held.experiment().start_time;
        Ok(std::borrow::Cow::Owned(Exchange::from_start(self.held.engine()?, start)))
    }

    fn step_outputs(&mut self) -> Result<StepOutputs, Rejection> {
        match &self.interface {
            Interface::ModelExchange { exchange: Some(exchange) } => {
                let contact = exchange.mode().contact;
                Ok(StepOutputs::instant(self.current_outputs()?.t_norm, contact))
            }
            Interface::CoSimulation { step: Some(step) } => Ok(*step),
            _ => Ok(StepOutputs::at(self.held.engine()?)),
        }
    }

    /// Keeps what a piece of a Co-Simulation step did: the step outputs, the coupling's flange
    /// speed for the next step, from the side as the step began and the time since (a step
    /// that stops at events predicts once, for its whole length, as one that does not).
    fn record_step(&mut self, done: StepOutputs) {
        self.outputs = None;
        if let (Some(sim), Some((began, side))) = (self.held.built(), self.step_began) {
            self.side = side;
            self.side.after_step(sim, sim.time() - began);
        }
        if let Interface::CoSimulation { step } = &mut self.interface {
            *step = Some(done);
        }
    }

    /// The engine ready for a step to `target` (`Held::engine_for_step`), or, where the piece
    /// `continues` a communication step (FMI 3.0, after an event), with T_ext held as set in the
    /// intermediate-update callback (`Held::engine_for_piece`).
    #[inline]
    fn simulation_for_step(&mut self, target: f64, continues: bool) -> Result<&mut Simulation, Rejection> {
        // A refused input falls back to the engine's: the outputs are read again.
        self.outputs = None;
        if continues {
            return self.held.engine_for_piece();
        }
        // The coupling's side decides T_ext (and takes up the torque, its derivatives).
        let Corner { held, side, step_began, .. } = self;
        let sim =
            held.engine_for_step_with(target, side.moves_torque(), |now, h, [_, t_ext], [p_r, extrapolated]| {
                [p_r, side.held_torque(now, h, t_ext, extrapolated)]
            })?;
        *step_began = Some((sim.time(), *side));
        Ok(sim)
    }

    fn current_outputs(&mut self) -> Result<Outputs, Rejection> {
        if let Some(outputs) = self.outputs {
            return Ok(outputs);
        }
        let inputs = self.inputs();
        if let Some(exchange) = self.interface.exchange() {
            // Inputs act at once: the importer owns the time.
            let outputs = exchange.outputs(&inputs);
            self.outputs = Some(outputs);
            return Ok(outputs);
        }
        let pending = self.held.pending();
        let sim = self.held.engine()?;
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
        let (mut needs_derivatives, mut needs_flange) = (false, false);
        for &vr in vrs {
            let (_, binding) = variables::by_vr(vr)?;
            needs_outputs |= matches!(binding, Binding::Output(_));
            needs_derived |= binding == Binding::Calculated;
            needs_step |= matches!(binding, Binding::Step(_));
            needs_derivatives |= matches!(binding, Binding::Derivative(_));
            needs_flange |= binding == Binding::FlangeSpeed;
        }
        let outputs = if needs_outputs { Some(self.current_outputs()?.values()) } else { None };
        let step = if needs_step { Some(self.step_outputs()?) } else { None };
        let derivatives = if needs_derivatives { Some(self.state_derivatives()?) } else { None };
        let derived = needs_derived.then(|| self.held.params().derived());
        let flange_speed = if needs_flange { Some(self.flange_speed()?) } else { None };
        let inputs = self.inputs();
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            let (v, binding) = variables::by_vr(vr)?;
            let value = match binding {
                Binding::Input(input) => input.get(&inputs),
                Binding::Parameter(id) => {
                    self.held.params().value(id).expect("a parameter's row, bound while compiling")
                }
                Binding::Extrapolation => self.held.extrapolation().code() as f64,
                Binding::Coupling => self.side.coupling.code(),
                Binding::FlangeSpeed => flange_speed.expect("read above"),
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

    /// `omega2_pred`: the coupling's flange speed; in Model Exchange (no steps) ω2.
    fn flange_speed(&mut self) -> Result<f64, Rejection> {
        if self.interface.exchange().is_some() {
            return Ok(self.current_outputs()?.omega2);
        }
        let side = self.side;
        Ok(side.flange_speed(self.held.engine()?))
    }

    /// d/dt [θ1, δ, ω1, ω2] now: of the importer's state in Model Exchange, else of the engine's.
    fn state_derivatives(&mut self) -> Result<brake_corner::model::State, Rejection> {
        let inputs = self.inputs();
        if let Some(exchange) = self.interface.exchange() {
            return Ok(exchange.derivatives(&inputs));
        }
        let sim = self.held.engine()?;
        Ok(sim.model().rhs(&sim.mode(), &inputs, &sim.state()))
    }

    /// Sets inputs and parameters, all or none.
    fn write(&mut self, vrs: &[u32], values: impl Iterator<Item = f64>, stage: Stage) -> Result<(), Rejection> {
        let mut params = self.held.params().clone();
        let mut inputs = self.inputs();
        let mut extrapolation = self.held.extrapolation();
        let mut side = self.side;
        for (&vr, value) in vrs.iter().zip(values) {
            match variables::by_vr(vr)? {
                (_, Binding::Input(slot)) => {
                    slot.set(&mut inputs, value);
                    if slot == InputSlot::ExternalTorque {
                        side.torque_set();
                    }
                }
                (_, Binding::Coupling) if stage == Stage::Setup => side.coupling = Coupling::from_number(value)?,
                (_, Binding::Extrapolation) if stage == Stage::Setup => {
                    extrapolation = extrapolation_from_number(value)?
                }
                (_, Binding::Parameter(id)) if stage == Stage::Setup => {
                    params.set_value(id, value).map_err(|e| e.to_string())?
                }
                (v, _) => return Err(format!("{} cannot be set during the simulation", v.describe())),
            }
        }
        // A negative pressure is refused here, at the call that sets it, not one step later.
        inputs.validate()?;
        self.side = side;
        if self.held.take(params, [inputs.p_r, inputs.t_ext], extrapolation, stage) {
            self.outputs = None;
            if stage == Stage::Setup {
                // Before initialization ends the simulation is rebuilt from the new values.
                self.interface.restart();
            }
        }
        Ok(())
    }

    fn log_new_events(&self, log: &Logger, count: u64) {
        let Some(sim) = self.held.built() else { return };
        let events = sim.event_log();
        let shown = (count as usize).min(events.len());
        for e in events.iter().skip(events.len() - shown) {
            let at = self.held.experiment().start_time + e.time;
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
        *self = Corner::new(matches!(self.interface, Interface::ModelExchange { .. }));
    }

    fn setup_experiment(&mut self, experiment: &Experiment) -> Result<(), Rejection> {
        self.held.setup_experiment(experiment)?;
        self.interface.restart();
        Ok(())
    }

    fn exit_initialization_mode(&mut self) -> Result<(), Rejection> {
        let start = self.held.experiment().start_time;
        let sim = self.held.engine()?;
        if let Interface::ModelExchange { exchange } = &mut self.interface {
            *exchange = Some(Box::new(Exchange::from_start(sim, start)));
            self.outputs = None;
        }
        Ok(())
    }

    fn time(&mut self) -> Result<f64, Rejection> {
        match self.interface.exchange() {
            Some(exchange) => Ok(exchange.time()),
            None => self.held.time(),
        }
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
        let start = self.held.experiment().start_time;
        let events_logged = log.logs("logEvents");
        let continued = self.step_so_far();
        let sim = self.simulation_for_step(target, continued.is_some())?;
        let events_before = sim.all_events();
        let mut step = continued.unwrap_or_else(|| StepOutputs::at(sim));
        let advanced = budget::within(sim, MAX_STEPS_PER_CALL, |sim| step.watch(sim, target - start));
        let (time, events_after) = (start + sim.time(), sim.all_events());
        self.record_step(step);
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
        if self.interface.exchange().is_some() {
            let inputs = self.inputs();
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
        let inputs = self.inputs();
        exactly(dx, "derivatives asked for")?;
        dx.copy_from_slice(self.exchange()?.derivatives(&inputs).as_slice());
        Ok(())
    }

    fn event_indicators(&mut self, z: &mut [f64]) -> Result<(), Rejection> {
        let inputs = self.inputs();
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

    /// T_ext's derivatives (orders 1, 2) for the next step (`crate::coupling`).
    fn set_input_derivatives(&mut self, vrs: &[u32], orders: &[u32], values: &[f64]) -> Result<(), Rejection> {
        if let Interface::ModelExchange { .. } = self.interface {
            return Err("input derivatives are a Co-Simulation call".into());
        }
        let mut side = self.side;
        for ((&vr, &order), &value) in vrs.iter().zip(orders).zip(values) {
            match variables::by_vr(vr)? {
                (_, Binding::Input(InputSlot::ExternalTorque)) => side.set_torque_derivative(order, value)?,
                (v, _) => return Err(format!("{} takes no derivatives (T_ext does)", v.describe())),
            }
        }
        self.side = side;
        Ok(())
    }

    /// The outputs' derivatives now with the inputs held (`Outputs::rates`; the right limit
    /// at an event); 0 for the step outputs and `omega2_pred`, constant over a step.
    fn get_output_derivatives(&mut self, vrs: &[u32], orders: &[u32], out: &mut [f64]) -> Result<(), Rejection> {
        if let Interface::ModelExchange { .. } = self.interface {
            return Err("output derivatives are a Co-Simulation call".into());
        }
        if let Some(&order) = orders.iter().find(|&&k| k > 2) {
            return Err(format!("derivative order {order}: maxOutputDerivativeOrder is 2"));
        }
        let inputs = self.inputs();
        let rates = self.held.engine()?.output_rates(&inputs);
        for ((slot, &vr), &order) in out.iter_mut().zip(vrs).zip(orders) {
            *slot = match variables::by_vr(vr)? {
                (_, Binding::Output(i)) => rates[order as usize - 1][i],
                _ => 0.0,
            };
        }
        Ok(())
    }

    fn save_state(&mut self) -> Result<Vec<u8>, Rejection> {
        if let Interface::ModelExchange { .. } = self.interface {
            return Err(
                "FMU states of a Model Exchange instance are not provided (canGetAndSetFMUstate=\"false\")".into()
            );
        }
        let mut numbers = self.step_outputs()?.to_numbers().to_vec();
        numbers.extend(self.side.to_numbers());
        self.held.save(&STATE, &numbers)
    }

    fn restore_state(bytes: &[u8], experiment: &Experiment, inputs: &[f64]) -> Result<Corner, Rejection> {
        if inputs.len() != 2 {
            return Err(format!("a corner state has two inputs, not {}", inputs.len()));
        }
        // The layer's inputs in the order of the variables, as [p_r, T_ext].
        let mut restored = Inputs { p_r: 0.0, t_ext: 0.0 };
        for (slot, &value) in variables::input_slots().zip(inputs) {
            slot.set(&mut restored, value);
        }
        let (held, numbers) = Held::restore(&STATE, bytes, experiment, &[restored.p_r, restored.t_ext])?;
        let (step, side) = numbers.split_at(step_outputs::NUMBERS);
        let step = StepOutputs::from_numbers(step).ok_or("corrupt step outputs")?;
        let side = CornerSide::from_numbers(side)?;
        let interface = Interface::CoSimulation { step: Some(step) };
        Ok(Corner { held, outputs: None, interface, side, pieces: None, rollback: None, step_began: None })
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
            let mut restored = Corner::restore_state(&bytes, corner.held.experiment(), &inputs).unwrap();
            assert_eq!(restored.inputs(), corner.inputs());
            for model in [&mut corner, &mut restored] {
                model.set_reals(&[1], &[5.0], Stage::Simulation).unwrap();
                assert_eq!(model.advance_to(1.0, Until::Target, &log).unwrap().stop, Stop::Reached);
            }
            let outputs = |c: &mut Corner| c.current_outputs().unwrap().values().map(f64::to_bits);
            assert_eq!(outputs(&mut corner), outputs(&mut restored), "extrapolation {extrapolation}");
            assert!(Corner::restore_state(&bytes[..bytes.len() - 1], corner.held.experiment(), &inputs).is_err());
        }
    }

    struct Silent;

    impl fmi_export::log::LogSink for Silent {
        fn log(&self, _: Status, _: &str, _: &str) {}
    }
}
