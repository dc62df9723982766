//! The corner's side of a co-simulation with a partner that holds its input over a
//! communication step (docs/model.md §8, "Coupling on the corner's side"): chosen by
//! measurement (examples/corner_coupling.rs) among extrapolation, a predicted flange speed, an
//! online port model and an energy correction.
//!
//! - **The flange speed it sends** is the mean of ω2 it predicts over the coming step, of the
//!   size of the last one, from the Taylor polynomial at the communication point,
//!   ω2 + ½h·ω̇2 + ⅙h²·ω̈2 (ω̇2 with T_ext extrapolated to now, ω̈2 from the engine's right-hand
//!   side along its own flow), plus the residual of the last step: the corner's own Δθ2 minus the
//!   angle the partner integrated from the value sent. A partner that holds the value then
//!   turns its side of the tire through the corner's angle, step by step.
//! - **The torque it holds** is the mean over the step of the quadratic through the last three
//!   received values of T_ext ((23·T_k − 16·T_{k−1} + 5·T_{k−2})/12 for equal steps), or of the
//!   polynomial of the derivatives a master sent with it (FMI 2.0 fmi2SetRealInputDerivatives).
//!
//! Nothing of the partner is modelled: the tire port's stiffness shows only through the
//! history of T_ext. A step that does not continue the history (a state set back in time)
//! starts it again.

use crate::model::{Inputs, Motion, OMEGA2};
use crate::sim::Simulation;

/// The mean over [0, h] of the polynomial c0 + c1·s + c2·s² (a Taylor or Newton form).
fn mean_over_step(c0: f64, c1: f64, c2: f64, h: f64) -> f64 {
    c0 + 0.5 * h * c1 + h * h / 3.0 * c2
}

/// What the corner's side of the coupling remembers between communication points.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PredictiveFlange {
    /// T_ext received at the last three communication points, newest first: (t, T).
    torques: [Option<(f64, f64)>; 3],
    /// The time, θ2 and flange speed of the last value sent.
    sent: Option<(f64, f64, f64)>,
}

/// How many numbers [`PredictiveFlange::to_numbers`] gives.
pub const NUMBERS: usize = 3 * 3 + 4;

impl PredictiveFlange {
    /// The quadratic through the received torques as (T, Ṫ, ½T̈) at the newest point (lower
    /// degrees while fewer are known).
    fn torque_polynomial(&self) -> Option<(f64, [f64; 3])> {
        let (t0, y0) = self.torques[0]?;
        let Some((t1, y1)) = self.torques[1] else { return Some((t0, [y0, 0.0, 0.0])) };
        let d1 = (y0 - y1) / (t0 - t1);
        let d2 = match self.torques[2] {
            Some((t2, y2)) => (d1 - (y1 - y2) / (t1 - t2)) / (t0 - t2),
            None => 0.0,
        };
        Some((t0, [y0, d1 + d2 * (t0 - t1), d2]))
    }

    /// The torque to hold over the step [t, t + h], given the value received at t (and its
    /// derivatives d/dt, d²/dt² if the master sent them: they replace the extrapolation).
    pub fn held_torque(&mut self, t: f64, h: f64, torque: f64, derivatives: Option<[f64; 2]>) -> f64 {
        if self.torques[0].is_some_and(|(t0, _)| t <= t0) {
            // Not a continuation of the history: start again from this point.
            *self = PredictiveFlange::default();
        }
        self.torques = [Some((t, torque)), self.torques[0], self.torques[1]];
        match derivatives {
            Some([rate, second]) => mean_over_step(torque, rate, 0.5 * second, h),
            None => {
                let (_, [c0, c1, c2]) = self.torque_polynomial().expect("just pushed");
                mean_over_step(c0, c1, c2, h)
            }
        }
    }

    /// The flange speed to send at the communication point the engine stands at, the end of a
    /// step of size `h` (the coming one is taken to be as long).
    pub fn flange_speed(&mut self, sim: &Simulation, h: f64) -> f64 {
        let (t, y) = (sim.time(), sim.state());
        let theta2 = sim.outputs().theta2;
        let (t_ext, rate) = match self.torque_polynomial() {
            Some((t0, [c0, c1, c2])) => {
                let dt = t - t0;
                (c0 + (c1 + c2 * dt) * dt, c1 + 2.0 * c2 * dt)
            }
            None => (sim.inputs().t_ext, 0.0),
        };
        let (model, mode) = (sim.model(), sim.mode());
        let (f, f2) = sim.flow_rates(&Inputs { t_ext, ..sim.inputs() });
        // ω̈2: the shaft torque's rate along the flow and T_ext's own rate.
        let torque_rate = if mode.flywheel == Motion::Stuck { 0.0 } else { rate / model.derived.i2 };
        let mut speed = mean_over_step(y[OMEGA2], f[OMEGA2], 0.5 * (f2[OMEGA2] + torque_rate), h);
        if let Some((t_sent, theta_sent, value)) = self.sent.filter(|s| t > s.0) {
            speed += ((theta2 - theta_sent) - (t - t_sent) * value) / h;
        }
        self.sent = Some((t, theta2, speed));
        speed
    }

    /// As numbers, for an FMU state: per torque [present, t, T], then [present, t, θ2, ω].
    pub fn to_numbers(&self) -> [f64; NUMBERS] {
        let mut numbers = [0.0; NUMBERS];
        for (i, torque) in self.torques.iter().enumerate() {
            if let Some((t, y)) = torque {
                numbers[3 * i..3 * i + 3].copy_from_slice(&[1.0, *t, *y]);
            }
        }
        if let Some((t, theta, value)) = self.sent {
            numbers[9..].copy_from_slice(&[1.0, t, theta, value]);
        }
        numbers
    }

    /// The flange from [`PredictiveFlange::to_numbers`] (`None`: not such numbers).
    pub fn from_numbers(numbers: &[f64]) -> Option<PredictiveFlange> {
        let numbers: &[f64; NUMBERS] = numbers.try_into().ok()?;
        if !numbers.iter().all(|v| v.is_finite()) {
            return None;
        }
        let present = |flag: f64| (flag == 0.0 || flag == 1.0).then_some(flag == 1.0);
        let mut flange = PredictiveFlange::default();
        for (i, torque) in flange.torques.iter_mut().enumerate() {
            let [flag, t, y] = [numbers[3 * i], numbers[3 * i + 1], numbers[3 * i + 2]];
            *torque = present(flag)?.then_some((t, y));
        }
        flange.sent = present(numbers[9])?.then_some((numbers[10], numbers[11], numbers[12]));
        Some(flange)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Params;
    use crate::sim::SolverOptions;

    #[test]
    fn the_held_torque_is_the_step_mean_of_a_quadratic_and_derivatives_replace_it() {
        let quadratic = |t: f64| 3.0 - 2.0 * t + 40.0 * t * t;
        let mean = |t: f64, h: f64| {
            let antiderivative = |s: f64| 3.0 * s - s * s + 40.0 / 3.0 * s * s * s;
            (antiderivative(t + h) - antiderivative(t)) / h
        };
        let mut flange = PredictiveFlange::default();
        // Unequal steps: the history's own spacing.
        let times = [0.0, 0.1, 0.15, 0.35, 0.4];
        for (k, pair) in times.windows(2).enumerate() {
            let (t, h) = (pair[0], pair[1] - pair[0]);
            let held = flange.held_torque(t, h, quadratic(t), None);
            if k >= 2 {
                assert!((held - mean(t, h)).abs() < 1e-12, "{held} vs {} at {t}", mean(t, h));
            }
        }
        let exact = [-2.0 + 80.0 * 0.4, 80.0];
        assert!((flange.held_torque(0.4, 0.1, quadratic(0.4), Some(exact)) - mean(0.4, 0.1)).abs() < 1e-12);
        // Back in time (a restored state): the history starts again, the value is held.
        assert_eq!(flange.held_torque(0.2, 0.1, 7.0, None), 7.0);
        assert_eq!(PredictiveFlange::from_numbers(&flange.to_numbers()), Some(flange));
        assert_eq!(PredictiveFlange::from_numbers(&[0.0; NUMBERS - 1]), None);
        assert_eq!(PredictiveFlange::from_numbers(&[2.0; NUMBERS]), None);
    }

    #[test]
    fn the_flange_speed_is_the_mean_of_omega2_over_the_coming_step() {
        // In contact, with a constant torque: the prediction against the engine's own step.
        let params = Params::paper();
        let inputs = Inputs { p_r: params.p_nom, t_ext: 5.0 };
        let mut sim = Simulation::with_inputs(params, inputs, SolverOptions::default()).unwrap();
        let h = 1.0 / 2048.0;
        let mut flange = PredictiveFlange::default();
        sim.advance_to(1.0).unwrap();
        flange.held_torque(1.0 - h, h, 5.0, None);
        let (theta_before, omega_before) = (sim.outputs().theta2, sim.outputs().omega2);
        let predicted = flange.flange_speed(&sim, h);
        sim.advance_to(1.0 + h).unwrap();
        let mean = (sim.outputs().theta2 - theta_before) / h;
        let held_error = (omega_before - mean).abs();
        assert!((predicted - mean).abs() < 1e-3 * held_error, "{predicted} vs {mean} (ω2 {omega_before})");
    }
}
