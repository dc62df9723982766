//! The simulation's outputs (the FMU's output variables and the CSV's columns) and their names.

use crate::model::{Inputs, Mode, Model, Motion, State, DELTA, OMEGA1, OMEGA2, THETA1};

/// The output variables, in CSV order, under the FMU's variable names.
pub const OUTPUT_NAMES: &[&str] =
    &["T", "T_norm", "theta1", "omega1", "theta2", "omega2", "delta", "contact", "events", "Tf", "p", "dtv", "stuck"];

/// The position of output `name` in [`OUTPUT_NAMES`].
fn output_index(name: &str) -> usize {
    OUTPUT_NAMES.iter().position(|n| *n == name).expect("an output name")
}

/// Number of output variables.
pub const OUTPUT_COUNT: usize = OUTPUT_NAMES.len();

/// The outputs at the current time (the FMU's output variables).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outputs {
    pub time: f64,
    /// Shaft torque [N·m], positive while braking.
    pub t: f64,
    /// T / Tr.
    pub t_norm: f64,
    pub theta1: f64,
    pub omega1: f64,
    pub theta2: f64,
    pub omega2: f64,
    pub delta: f64,
    /// Contact side −1 / 0 / +1.
    pub contact: i32,
    /// Contact switches so far.
    pub events: u64,
    /// Friction torque on the rotor [N·m].
    pub tf: f64,
    /// Pad pressure [Pa].
    pub p: f64,
    /// Distortion at the pads [m].
    pub dtv: f64,
    /// The rotor is held at standstill.
    pub stuck: bool,
}

impl Outputs {
    /// The outputs of `model` in `mode` at state `y` and `time`, after `events` contact switches
    /// (the engine's samples and the Model Exchange face's reads are the same numbers).
    pub fn of_state(model: &Model, mode: &Mode, inputs: &Inputs, time: f64, y: &State, events: u64) -> Outputs {
        let obs = model.observables(mode, inputs, y);
        Outputs {
            time,
            t: obs.shaft_torque,
            t_norm: obs.shaft_torque / model.derived.tr,
            theta1: y[THETA1],
            omega1: y[OMEGA1],
            theta2: y[THETA1] - y[DELTA],
            omega2: y[OMEGA2],
            delta: y[DELTA],
            contact: mode.contact as i32,
            events,
            tf: obs.friction_torque,
            p: obs.pad_pressure,
            dtv: obs.distortion,
            stuck: mode.rotor == Motion::Stuck,
        }
    }

    /// The first and second time derivatives of every output in [`OUTPUT_NAMES`] order, at
    /// state `y` in `mode` with the inputs held (the right limit at an event): the states' from
    /// the flow, the others by differences along it (`crate::numeric`); 0 for the discrete
    /// ones (contact, events, stuck).
    pub fn rates(model: &Model, mode: &Mode, inputs: &Inputs, y: &State) -> [[f64; OUTPUT_COUNT]; 2] {
        let (f, f2) = crate::numeric::flow_rates(|y| model.rhs(mode, inputs, y), y);
        let values = |y: &State| Outputs::of_state(model, mode, inputs, 0.0, y, 0).values();
        let mut rates = crate::numeric::output_rates(values, y, &f, &f2);
        for (rates, flow) in rates.iter_mut().zip([f, f2]) {
            let states = [
                ("theta1", flow[THETA1]),
                ("omega1", flow[OMEGA1]),
                ("theta2", flow[THETA1] - flow[DELTA]),
                ("omega2", flow[OMEGA2]),
                ("delta", flow[DELTA]),
            ];
            for (name, rate) in states.into_iter().chain(["contact", "events", "stuck"].map(|name| (name, 0.0))) {
                rates[output_index(name)] = rate;
            }
        }
        rates
    }

    /// The outputs as numbers in [`OUTPUT_NAMES`] order.
    pub fn values(&self) -> [f64; OUTPUT_COUNT] {
        [
            self.t,
            self.t_norm,
            self.theta1,
            self.omega1,
            self.theta2,
            self.omega2,
            self.delta,
            self.contact as f64,
            self.events as f64,
            self.tf,
            self.p,
            self.dtv,
            if self.stuck { 1.0 } else { 0.0 },
        ]
    }
}

/// The four signals the regime table reads (docs/model.md §6a), at one time: what a run sampled
/// only for its table keeps instead of the whole [`Outputs`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RegimeSample {
    pub time: f64,
    /// T / Tr, the same number as [`Outputs::t_norm`].
    pub t_norm: f64,
    pub omega1: f64,
    pub delta: f64,
}

impl RegimeSample {
    pub fn of_state(model: &Model, mode: &Mode, time: f64, y: &State) -> RegimeSample {
        RegimeSample {
            time,
            t_norm: model.shaft_torque(mode, y) / model.derived.tr,
            omega1: y[OMEGA1],
            delta: y[DELTA],
        }
    }
}

/// What the regime table reads of a sample, from the whole outputs or from the four signals.
pub trait RegimeSignals {
    fn regime_sample(&self) -> RegimeSample;
}

impl RegimeSignals for Outputs {
    fn regime_sample(&self) -> RegimeSample {
        RegimeSample { time: self.time, t_norm: self.t_norm, omega1: self.omega1, delta: self.delta }
    }
}

impl RegimeSignals for RegimeSample {
    fn regime_sample(&self) -> RegimeSample {
        *self
    }
}
