//! A damped harmonic oscillator x'' + 2ζω x' + ω² x = F as an FMI 2.0 Co-Simulation and Model
//! Exchange FMU: the second model of the `fmi_export` layer, exported through the same macro as
//! the corner and small enough to show everything a model provides. It integrates with classical Runge-Kutta
//! in substeps of at most 1 ms, so its outputs can be held against the closed-form solution.
// The crate is named after the FMU's modelIdentifier, which the standard fixes as the file name.
#![allow(non_snake_case)]

use fmi_export::log::Logger;
use fmi_export::model::{Advance, DiscreteUpdate, Experiment, Instantiation, Model, Rejection, Stage, Stop, Until};
use fmi_export::package::{Fmu, Platform};
use fmi_export::variables::{same, Description};

/// The table that build.rs generates from modelDescription.xml.
pub mod description {
    include!(concat!(env!("OUT_DIR"), "/model_description.rs"));
}

use description::VARIABLES;

fmi_export::export_fmu!(crate::Oscillator, [Fmi2CoSimulation, Fmi2ModelExchange]);

/// What goes into Oscillator.fmu.
pub const FMU: Fmu<'static> = Fmu {
    model_identifier: description::MODEL_IDENTIFIER,
    model_description: include_str!("../modelDescription.xml"),
    platforms: &[Platform::Fmi2Linux64],
};

/// The value reference of `name`, found while compiling: a name the XML lacks fails the build.
const fn vr(name: &str) -> u32 {
    let mut i = 0;
    while i < VARIABLES.len() {
        if same(VARIABLES[i].name, name) {
            return VARIABLES[i].vr;
        }
        i += 1;
    }
    panic!("modelDescription.xml lacks a variable of the oscillator")
}

const X: u32 = vr("x");
const V: u32 = vr("v");
const F: u32 = vr("F");
const OMEGA: u32 = vr("omega");
const ZETA: u32 = vr("zeta");
const X0: u32 = vr("x0");
const V0: u32 = vr("v0");
const DER_X: u32 = vr("der(x)");
const DER_V: u32 = vr("der(v)");

/// The longest Runge-Kutta substep: its error (~h⁴ω⁴) stays far below 1e-6 over 10 periods.
const MAX_SUBSTEP: f64 = 1e-3;

#[derive(Clone, Copy, Debug, PartialEq)]
struct Params {
    omega: f64,
    zeta: f64,
    x0: f64,
    v0: f64,
}

impl Params {
    fn validate(&self) -> Result<(), Rejection> {
        if self.omega.is_nan() || self.omega <= 0.0 {
            return Err(format!("omega = {} must be > 0", self.omega));
        }
        if self.zeta.is_nan() || self.zeta < 0.0 {
            return Err(format!("zeta = {} must be >= 0", self.zeta));
        }
        Ok(())
    }
}

pub struct Oscillator {
    params: Params,
    /// The input F.
    force: f64,
    time: f64,
    x: f64,
    v: f64,
}

fn start_value(vr: u32) -> f64 {
    Oscillator::description().by_vr(vr).and_then(|v| v.start).expect("inputs and parameters have start values")
}

impl Oscillator {
    fn at_start() -> Oscillator {
        let params =
            Params { omega: start_value(OMEGA), zeta: start_value(ZETA), x0: start_value(X0), v0: start_value(V0) };
        Oscillator { params, force: start_value(F), time: 0.0, x: params.x0, v: params.v0 }
    }

    fn acceleration(&self, x: f64, v: f64) -> f64 {
        let Params { omega, zeta, .. } = self.params;
        self.force - 2.0 * zeta * omega * v - omega * omega * x
    }

    fn runge_kutta(&mut self, h: f64) {
        let (x, v) = (self.x, self.v);
        let (k1x, k1v) = (v, self.acceleration(x, v));
        let (k2x, k2v) = (v + 0.5 * h * k1v, self.acceleration(x + 0.5 * h * k1x, v + 0.5 * h * k1v));
        let (k3x, k3v) = (v + 0.5 * h * k2v, self.acceleration(x + 0.5 * h * k2x, v + 0.5 * h * k2v));
        let (k4x, k4v) = (v + h * k3v, self.acceleration(x + h * k3x, v + h * k3v));
        self.x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        self.v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }

    /// The time into a substep of length `h` from the state `before` at which x reaches zero
    /// (to the last bit, by bisection); leaves the state there.
    fn locate_crossing(&mut self, before: (f64, f64), h: f64) -> f64 {
        let (mut inside, mut beyond) = (0.0, h);
        while beyond - inside > f64::EPSILON * h {
            let middle = 0.5 * (inside + beyond);
            (self.x, self.v) = before;
            self.runge_kutta(middle);
            if crosses_zero(before.0, self.x) {
                beyond = middle;
            } else {
                inside = middle;
            }
        }
        (self.x, self.v) = before;
        self.runge_kutta(beyond);
        beyond
    }

    fn value(&self, vr: u32) -> Result<f64, Rejection> {
        Ok(match vr {
            X => self.x,
            V => self.v,
            F => self.force,
            OMEGA => self.params.omega,
            ZETA => self.params.zeta,
            X0 => self.params.x0,
            V0 => self.params.v0,
            DER_X => self.v,
            DER_V => self.acceleration(self.x, self.v),
            _ => return Err(format!("unknown value reference {vr}")),
        })
    }
}

impl Model for Oscillator {
    fn description() -> &'static Description {
        &description::DESCRIPTION
    }

    fn instantiate(_: &Instantiation) -> Result<Oscillator, Rejection> {
        Ok(Oscillator::at_start())
    }

    fn reset(&mut self) {
        *self = Oscillator::at_start();
    }

    /// A fixed-step integrator: the tolerance does not apply.
    fn setup_experiment(&mut self, experiment: &Experiment) -> Result<(), Rejection> {
        self.time = experiment.start_time;
        Ok(())
    }

    fn exit_initialization_mode(&mut self) -> Result<(), Rejection> {
        Ok(())
    }

    fn time(&mut self) -> Result<f64, Rejection> {
        Ok(self.time)
    }

    fn get_reals(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), Rejection> {
        for (slot, &vr) in values.iter_mut().zip(vrs) {
            *slot = self.value(vr)?;
        }
        Ok(())
    }

    fn set_reals(&mut self, vrs: &[u32], values: &[f64], stage: Stage) -> Result<(), Rejection> {
        let (mut params, mut force) = (self.params, self.force);
        for (&vr, &value) in vrs.iter().zip(values) {
            match vr {
                F => force = value,
                OMEGA => params.omega = value,
                ZETA => params.zeta = value,
                X0 => params.x0 = value,
                V0 => params.v0 = value,
                _ => return Err(format!("value reference {vr} cannot be set")),
            }
        }
        params.validate()?;
        if stage == Stage::Setup {
            // The initial values are the state until the first step.
            (self.x, self.v) = (params.x0, params.v0);
        }
        (self.params, self.force) = (params, force);
        Ok(())
    }

    /// Its events are the zero crossings of x: `Until::FirstEvent` stops at the first one
    /// (located by bisection inside the substep), `Until::Target` passes through them.
    fn advance_to(&mut self, target: f64, until: Until, _: &Logger) -> Result<Advance, Rejection> {
        let (start, span) = (self.time, target - self.time);
        let substeps = (span / MAX_SUBSTEP).ceil().max(1.0);
        let h = span / substeps;
        for k in 0..substeps as u64 {
            let before = (self.x, self.v);
            self.runge_kutta(h);
            if until == Until::FirstEvent && crosses_zero(before.0, self.x) {
                self.time = start + k as f64 * h + self.locate_crossing(before, h);
                return Ok(Advance { time: self.time, stop: Stop::Event });
            }
        }
        self.time = target;
        Ok(Advance { time: target, stop: Stop::Reached })
    }

    fn save_state(&mut self) -> Result<Vec<u8>, Rejection> {
        let Params { omega, zeta, x0, v0 } = self.params;
        Ok([self.time, self.x, self.v, omega, zeta, x0, v0].iter().flat_map(|v| v.to_le_bytes()).collect())
    }

    fn restore_state(bytes: &[u8], _: &Experiment, inputs: &[f64]) -> Result<Oscillator, Rejection> {
        let numbers: Vec<f64> =
            bytes.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes"))).collect();
        let ([time, x, v, omega, zeta, x0, v0], [force]) = (numbers.as_slice(), inputs) else {
            return Err(format!(
                "an oscillator state has 56 bytes and one input, not {} and {}",
                bytes.len(),
                inputs.len()
            ));
        };
        let params = Params { omega: *omega, zeta: *zeta, x0: *x0, v0: *v0 };
        params.validate()?;
        Ok(Oscillator { params, force: *force, time: *time, x: *x, v: *v })
    }

    // ---- Model Exchange hooks: the state vector (x, v) and its derivative ------------------

    fn continuous_state_count(&self) -> usize {
        2
    }

    fn set_time(&mut self, time: f64) -> Result<(), Rejection> {
        self.time = time;
        Ok(())
    }

    fn continuous_states(&mut self, states: &mut [f64]) -> Result<(), Rejection> {
        fill(states, [self.x, self.v])
    }

    fn set_continuous_states(&mut self, states: &[f64]) -> Result<(), Rejection> {
        [self.x, self.v] =
            states.try_into().map_err(|_| format!("{} states given, the oscillator has 2", states.len()))?;
        Ok(())
    }

    fn derivatives(&mut self, derivatives: &mut [f64]) -> Result<(), Rejection> {
        fill(derivatives, [self.v, self.acceleration(self.x, self.v)])
    }

    /// No discrete state: an event (its zero crossings, in Co-Simulation) switches nothing.
    fn update_discrete_states(&mut self, _: &Logger) -> Result<DiscreteUpdate, Rejection> {
        Ok(DiscreteUpdate::default())
    }
}

/// From `before` to `after`, x reached or passed zero (starting at zero is no crossing).
fn crosses_zero(before: f64, after: f64) -> bool {
    before != 0.0 && (after == 0.0 || (before < 0.0) != (after < 0.0))
}

/// Writes the two state-sized values into `out`, which must have room for exactly two.
fn fill(out: &mut [f64], values: [f64; 2]) -> Result<(), Rejection> {
    let asked = out.len();
    let out: &mut [f64; 2] =
        out.try_into().map_err(|_| format!("{asked} values asked for, the oscillator has 2 states"))?;
    *out = values;
    Ok(())
}
