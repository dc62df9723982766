//! The corner's side of a co-simulation with a partner that holds its input over a
//! communication step (docs/model.md §8, "Coupling on the corner's side alone"): chosen by
//! measurement (examples/corner_coupling.rs) among input extrapolation, a predicted flange
//! speed, online port models and an energy correction.
//!
//! A partner that holds the flange speed ω̂ it is sent integrates its side of the tire spring
//! with it, so its torque's rate over a step answers the value sent: Ṫ changes by −K·Δω̂ from
//! one step to the next, K = −∂Ṫ/∂ω̂ (for a tire r_w²·C_x/σ). The corner identifies K online
//! by least squares with forgetting on the changes of the torque's rate between received
//! values against the changes of the values it sent (nothing of the partner is modelled, K ≥ 0,
//! regularized), and then solves the coming step with the partner's answer to its own value:
//!
//! - **the torque it holds** over [t_k, t_k + h] is T_k + ½h·Ṫ, with Ṫ the rate of the last
//!   step, its unexplained change (the partner's own drift, extrapolated) and −K·(ω̂_k − ω̂_{k−1});
//! - **the flange speed it sends** is the mean of ω2 it predicts over the coming step,
//!   ω2 + ½h·ω̇2 + ⅙h²·ω̈2 (ω̇2 with T_ext extrapolated to now, ω̈2 from the engine's flow and
//!   T_ext's rate), where T_ext's rate answers ω̂ itself: a linear equation in ω̂ (an implicit
//!   coupling step, stable where extrapolation is not); plus the angle residual: θ2 minus the
//!   angle the partner integrated from the values sent, over one step.
//!
//! Derivatives a master sends with T_ext (FMI 2.0 fmi2SetRealInputDerivatives) replace the
//! rate's estimate for that step. The steps are taken to be of about equal size; a step that
//! does not continue the history (a state set back in time) starts it again.

use crate::model::{Inputs, Motion, DELTA, OMEGA2, THETA1};
use crate::sim::Simulation;

/// The forgetting factor of the identification per step (a memory of ≈ 10 steps).
const FORGETTING: f64 = 0.9;
/// Regularization of K's least squares [(rad/s)²]: below this the sent values carry no
/// information and K fades to 0 (the scheme is then an extrapolation of T's rate).
const REGULARIZATION: f64 = 1e-6;

/// What the corner's side of the coupling remembers between communication points.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PredictiveFlange {
    /// The last torque received: (t, T).
    torque: Option<(f64, f64)>,
    /// T's mean rate over the last two steps between received values, newest first.
    rates: [Option<f64>; 2],
    /// The flange speeds sent at the last three communication points, newest first.
    sent: [Option<f64>; 3],
    /// The time of the last value sent and the angle the partner had turned its side to then
    /// (the sum of the values sent times their steps, from θ2 at the first).
    sent_at: Option<(f64, f64)>,
    /// Least squares with forgetting: Σ Δω̂·ΔṪ and Σ Δω̂².
    sxy: f64,
    sxx: f64,
    /// The partner's stiffness seen through the port, K = −∂Ṫ/∂ω̂ [N·m/rad].
    k: f64,
    /// T's rate expected over the step being taken, and the unexplained change of the rate per step.
    rate_now: f64,
    drift: f64,
}

/// How many numbers [`PredictiveFlange::to_numbers`] gives.
pub const NUMBERS: usize = 3 + 2 * 2 + 3 * 2 + 3 + 5;

impl PredictiveFlange {
    /// The torque to hold over the step [t, t + h], given the value received at t (and its
    /// derivatives d/dt, d²/dt² if the master sent them: they replace the estimate).
    pub fn held_torque(&mut self, t: f64, h: f64, torque: f64, derivatives: Option<[f64; 2]>) -> f64 {
        match self.torque {
            Some((t0, _)) if t <= t0 => *self = PredictiveFlange::default(),
            Some((t0, before)) => self.rates = [Some((torque - before) / (t - t0)), self.rates[0]],
            None => {}
        }
        self.torque = Some((t, torque));
        if let ([Some(r0), Some(r1)], [_, Some(w1), Some(w2)]) = (self.rates, self.sent) {
            // The rate over the last step answered ω̂_{k−1}, the one before ω̂_{k−2}.
            let (dw, dr) = (w1 - w2, r0 - r1);
            self.sxy = FORGETTING * self.sxy + dw * dr;
            self.sxx = FORGETTING * self.sxx + dw * dw;
            self.k = (-self.sxy / (self.sxx + REGULARIZATION)).max(0.0);
            self.drift = dr + self.k * dw;
        }
        let change = match self.sent {
            [Some(w0), Some(w1), _] => w0 - w1,
            _ => 0.0,
        };
        self.rate_now = match (derivatives, self.rates[0]) {
            (Some([rate, second]), _) => {
                self.drift = h * second;
                rate + 0.5 * h * second
            }
            (None, Some(r0)) => r0 + self.drift - self.k * change,
            (None, None) => 0.0,
        };
        match derivatives {
            Some([rate, second]) => torque + 0.5 * h * rate + h * h / 6.0 * second,
            None => torque + 0.5 * h * self.rate_now,
        }
    }

    /// The flange speed to send at the communication point the engine stands at, the end of a
    /// step of size `h` (the coming one is taken to be as long).
    pub fn flange_speed(&mut self, sim: &Simulation, h: f64) -> f64 {
        // The state read once: θ2 = θ1 − δ as the outputs give it, without their friction torque.
        let (t, y) = (sim.time(), sim.state());
        let (omega2, theta2) = (y[OMEGA2], y[THETA1] - y[DELTA]);
        let t_ext = self.torque.map_or(sim.inputs().t_ext, |(t0, y0)| y0 + (t - t0) * self.rate_now);
        let (f, f2) = sim.flow_rates_at(&Inputs { t_ext, ..sim.inputs() }, &y);
        // T_ext reaches the flywheel only while it turns.
        let reach = if sim.mode().flywheel == Motion::Stuck { 0.0 } else { 1.0 / sim.model().derived.i2 };
        let previous = self.sent[0].unwrap_or(omega2);
        // ω̂ = ω2 + ½h·ω̇2 + ⅙h²·(ω̈2 of the shaft + reach·Ṫ), Ṫ = rate_now + drift − K·(ω̂ − previous).
        let rate = self.rate_now + self.drift + self.k * previous;
        let mut explicit = omega2 + 0.5 * h * f[OMEGA2] + h * h / 6.0 * (f2[OMEGA2] + reach * rate);
        // The partner's angle now: what it integrated from the values sent. The whole lag of its
        // angle behind θ2 goes into the next value, so it does not add up (a lag fed back per
        // step only would ring at the Nyquist frequency, undamped).
        let partner = match (self.sent_at, self.sent[0]) {
            (Some((t_sent, angle)), Some(value)) if t > t_sent => angle + (t - t_sent) * value,
            _ => theta2,
        };
        explicit += (theta2 - partner) / h;
        let speed = explicit / (1.0 + h * h / 6.0 * reach * self.k);
        self.sent = [Some(speed), self.sent[0], self.sent[1]];
        self.sent_at = Some((t, partner));
        speed
    }

    /// The stiffness identified so far, K [N·m/rad] (0 before there is anything to go by).
    pub fn port_stiffness(&self) -> f64 {
        self.k
    }

    /// As numbers, for an FMU state: each optional value as [present, value…], then the sums.
    pub fn to_numbers(&self) -> [f64; NUMBERS] {
        let mut numbers = Vec::with_capacity(NUMBERS);
        let mut optional = |value: Option<&[f64]>, width: usize| match value {
            Some(v) => numbers.extend(std::iter::once(1.0).chain(v.iter().copied())),
            None => numbers.extend(std::iter::repeat_n(0.0, width + 1)),
        };
        optional(self.torque.map(|(t, y)| [t, y]).as_ref().map(|v| &v[..]), 2);
        for rate in self.rates {
            optional(rate.as_ref().map(std::slice::from_ref), 1);
        }
        for sent in self.sent {
            optional(sent.as_ref().map(std::slice::from_ref), 1);
        }
        optional(self.sent_at.map(|(t, y)| [t, y]).as_ref().map(|v| &v[..]), 2);
        numbers.extend([self.sxy, self.sxx, self.k, self.rate_now, self.drift]);
        numbers.try_into().expect("NUMBERS counts them")
    }

    /// The flange from [`PredictiveFlange::to_numbers`] (`None`: not such numbers).
    pub fn from_numbers(numbers: &[f64]) -> Option<PredictiveFlange> {
        let numbers: &[f64; NUMBERS] = numbers.try_into().ok()?;
        if !numbers.iter().all(|v| v.is_finite()) {
            return None;
        }
        let mut at = 0;
        let mut optional = |width: usize| -> Option<Option<&[f64]>> {
            let (flag, values) = (numbers[at], &numbers[at + 1..at + 1 + width]);
            at += width + 1;
            match flag {
                0.0 => Some(None),
                1.0 => Some(Some(values)),
                _ => None,
            }
        };
        let pair = |v: Option<&[f64]>| v.map(|v| (v[0], v[1]));
        let torque = pair(optional(2)?);
        let rates = [optional(1)?.map(|v| v[0]), optional(1)?.map(|v| v[0])];
        let sent = [optional(1)?.map(|v| v[0]), optional(1)?.map(|v| v[0]), optional(1)?.map(|v| v[0])];
        let sent_at = pair(optional(2)?);
        let [sxy, sxx, k, rate_now, drift] = numbers[NUMBERS - 5..] else { return None };
        (sxx >= 0.0 && k >= 0.0).then_some(PredictiveFlange {
            torque,
            rates,
            sent,
            sent_at,
            sxy,
            sxx,
            k,
            rate_now,
            drift,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Params;
    use crate::sim::SolverOptions;

    /// A partner that holds ω̂: its torque rate is −K·(ω̂ − ω_ref), T integrating it exactly.
    struct Spring {
        k: f64,
        omega_ref: f64,
        torque: f64,
    }

    #[test]
    fn it_identifies_a_spring_partner_and_holds_its_mean_torque() {
        let mut spring = Spring { k: 9.7e3, omega_ref: 100.0, torque: 20.0 };
        let mut flange = PredictiveFlange::default();
        let h = 1.0 / 1024.0;
        let (mut errors, mut holding) = (Vec::new(), Vec::new());
        for k in 0..40 {
            let t = k as f64 * h;
            // The value sent: something that moves, as ω2 does in the shaft mode.
            let sent = 100.0 + 0.3 * (150.0 * t).sin();
            flange.sent = [Some(sent), flange.sent[0], flange.sent[1]];
            let held = flange.held_torque(t, h, spring.torque, None);
            let rate = -spring.k * (sent - spring.omega_ref);
            let mean = spring.torque + 0.5 * h * rate;
            spring.torque += h * rate;
            errors.push((held - mean).abs());
            holding.push((spring.torque - h * rate - mean).abs());
        }
        // Exact but for the regularization's pull toward 0.
        assert!((flange.port_stiffness() / 9.7e3 - 1.0).abs() < 1e-3, "K = {}", flange.port_stiffness());
        assert!(errors[39] < 1e-3 * holding[39], "{} against holding's {}", errors[39], holding[39]);
        assert_eq!(PredictiveFlange::from_numbers(&flange.to_numbers()), Some(flange));
        assert_eq!(PredictiveFlange::from_numbers(&[0.0; NUMBERS - 1]), None);
        assert_eq!(PredictiveFlange::from_numbers(&[2.0; NUMBERS]), None);
        // Back in time (a restored state): the history starts again, the value is held.
        assert_eq!(flange.held_torque(0.0, h, 7.0, None), 7.0);
        // Derivatives from a master replace the estimate: the mean of their Taylor polynomial.
        let held = flange.held_torque(0.5, 0.1, 5.0, Some([10.0, 60.0]));
        assert!((held - (5.0 + 0.5 + 0.1)).abs() < 1e-12);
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
