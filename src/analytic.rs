//! Quasi-linear closed-form response and envelope (docs/model.md §7; paper Section 6, Eqs 13–28).
//!
//! Assumptions of the paper's Section 6: no clearance, θa2 ≈ 0 (I2 ≫ I1), constant
//! deceleration Λ, C12 = cp = 0. The alternating rotor twist θa1(t) then has a closed form in
//! Fresnel integrals (Eqs 24–26) and a slowly varying envelope E(t) (Eqs 27, 28).

use crate::model::{ParamError, ParamProblem, Params};
use crate::numeric::exact_square;
use nalgebra::Complex;
use std::f64::consts::{FRAC_PI_2, PI};

// ---------------------------------------------------------------------------------------------
// Fresnel integrals
// ---------------------------------------------------------------------------------------------

/// Below this |z| the power series is used; above it the continued fraction. At 1.5 the series
/// terms peak near 11 (a digit of cancellation at most) and the continued fraction converges
/// in under 50 steps (2–3 steps at the |z| ≈ 40–75 typical of a stop).
pub const FRESNEL_SERIES_LIMIT: f64 = 1.5;

/// Beyond this |z| the correction to the limit ½ is below 1/(π·1e15): C = S = ½ to f64.
const FRESNEL_SATURATION: f64 = 1e15;

const MAX_SERIES_TERMS: usize = 80;
const MAX_FRACTION_STEPS: usize = 500;
const CONVERGED_SQUARED: f64 = 16.0 * f64::EPSILON * f64::EPSILON;

/// The Fresnel integrals (C(z), S(z)), C(z) = ∫0^z cos(πt²/2) dt, S(z) = ∫0^z sin(πt²/2) dt.
///
/// Accurate to about 1e-15 absolute for every finite z (and relative for small |z|, where the
/// series is used); odd in z; tends to (±½, ±½) as z → ±∞. NaN gives NaN. The paper's stop
/// needs |z| ≤ 75.2 (order 5's q1 at t = 0).
pub fn fresnel(z: f64) -> (f64, f64) {
    if z.is_nan() {
        return (f64::NAN, f64::NAN);
    }
    let magnitude = z.abs();
    let (c, s) = if magnitude <= FRESNEL_SERIES_LIMIT {
        fresnel_series(magnitude)
    } else if magnitude < FRESNEL_SATURATION {
        fresnel_continued_fraction(magnitude)
    } else {
        (0.5, 0.5)
    };
    // C and S are odd functions.
    if z < 0.0 {
        (-c, -s)
    } else {
        (c, s)
    }
}

/// Power series for 0 ≤ z ≤ FRESNEL_SERIES_LIMIT. With x = πz²/2 and t_m = z·x^m/m!:
/// C = Σ_{m even} (−1)^{m/2} t_m/(2m+1),  S = Σ_{m odd} (−1)^{(m−1)/2} t_m/(2m+1).
fn fresnel_series(z: f64) -> (f64, f64) {
    let x = FRAC_PI_2 * z * z;
    let mut term = z;
    let (mut c, mut s) = (0.0, 0.0);
    for m in 0..MAX_SERIES_TERMS {
        let contribution = term / (2 * m + 1) as f64;
        let sign = if (m / 2) % 2 == 0 { 1.0 } else { -1.0 };
        if m % 2 == 0 {
            c += sign * contribution;
        } else {
            s += sign * contribution;
        }
        // Past the largest term the series decreases monotonically; stop once a term no
        // longer changes the smaller of the two sums (S ≪ C for small z).
        if m >= 1 && (m as f64) > x && contribution <= 1e-17 * c.abs().min(s.abs()) {
            break;
        }
        term *= x / (m + 1) as f64;
    }
    (c, s)
}

/// For z > FRESNEL_SERIES_LIMIT, from the Laplace continued fraction of erfc (A&S 7.1.14 in
/// its even form) at w = (√π/2)(1−i)z, where 2w² = −iπz²:
///   C + iS = (1+i)/2 − z·e^{iπz²/2}·G,
///   G = 1/(b0 − a1/(b1 − a2/(b2 − …))),  b_k = 4k+1 − iπz²,  a_k = (2k−1)(2k),
/// evaluated by the modified Lentz method.
fn fresnel_continued_fraction(z: f64) -> (f64, f64) {
    let tiny = 1e-300;
    let pi_z2 = PI * z * z;
    let b0 = Complex::new(1.0, -pi_z2);
    let mut value = b0;
    let mut lentz_c = b0;
    let mut lentz_d = Complex::new(0.0, 0.0);
    for k in 1..MAX_FRACTION_STEPS {
        let kf = k as f64;
        let minus_a = -(2.0 * kf - 1.0) * (2.0 * kf);
        let b = Complex::new(4.0 * kf + 1.0, -pi_z2);
        lentz_d = b + lentz_d * minus_a;
        if lentz_d.norm_sqr() == 0.0 {
            lentz_d = Complex::new(tiny, 0.0);
        }
        lentz_d = lentz_d.inv();
        lentz_c = b + lentz_c.inv() * minus_a;
        if lentz_c.norm_sqr() == 0.0 {
            lentz_c = Complex::new(tiny, 0.0);
        }
        let step = lentz_c * lentz_d;
        value *= step;
        // A few ulp (an exact 1e-16 can stay out of reach through rounding); squared, since
        // `norm` is a slow `hypot`.
        if (step - 1.0).norm_sqr() < CONVERGED_SQUARED {
            break;
        }
    }
    let g = value.inv();
    let (sin_phase, cos_phase) = sin_cos_half_pi_square(z);
    let tail = Complex::new(cos_phase, sin_phase) * g * z;
    (0.5 - tail.re, 0.5 - tail.im)
}

/// sin and cos of πz²/2 with z² split exactly and reduced modulo 4 exactly, so that the phase
/// is good to ~1e-16 rad even where πz²/2 is 10⁴ rad (|z| ≈ 80): the plain product would carry
/// an error of ~1e-12 rad there.
fn sin_cos_half_pi_square(z: f64) -> (f64, f64) {
    let (square_hi, square_lo) = exact_square(z);
    // πz²/2 has period 2π in z² mod 4; `%` on f64 is exact.
    let reduced = square_hi % 4.0 + square_lo;
    (FRAC_PI_2 * reduced).sin_cos()
}

// ---------------------------------------------------------------------------------------------
// Quasi-linear closed form (Eqs 13–28)
// ---------------------------------------------------------------------------------------------

/// The plain numbers the closed form needs; [`QuasiLinearInputs::from_params`] fills them from
/// [`Params`] (with C0 = 0), and any field may be changed before [`QuasiLinear::new`].
#[derive(Clone, Debug, PartialEq)]
pub struct QuasiLinearInputs {
    /// Rotor inertia I1 [kg·m²].
    pub i1: f64,
    /// Flywheel inertia I2 [kg·m²].
    pub i2: f64,
    /// Shaft stiffness K12 [N·m/rad].
    pub k12: f64,
    /// Friction coefficient μ.
    pub mu: f64,
    /// Effective friction radius R [m].
    pub r_eff: f64,
    /// Pad contact stiffness kp [N/m].
    pub kp: f64,
    /// Mean friction torque Trf [N·m] (both pads, docs/model.md §3).
    pub trf: f64,
    /// Drag torque on the flywheel Td [N·m].
    pub td: f64,
    /// Normalizing torque Tr = μ·R·pr·A [N·m].
    pub tr: f64,
    /// Initial speed Ω0 [rad/s].
    pub omega0: f64,
    /// Initial flywheel position C0 [rad].
    pub c0: f64,
    /// Combined distortion amplitudes X_n [m] (Eq 8), order n = index + 1.
    pub amplitudes: Vec<f64>,
    /// Combined distortion phases φ_n [rad] (Eq 9), same length as `amplitudes`.
    pub phases: Vec<f64>,
}

impl QuasiLinearInputs {
    /// The inputs of a parameter set, with C0 = 0 and the two pad sides combined (Eqs 8, 9):
    /// X_n e^{iφ_n} = Xf_n e^{iφf_n} + Xp_n e^{iφp_n}.
    pub fn from_params(p: &Params) -> QuasiLinearInputs {
        let d = p.derived();
        let (amplitudes, phases) = (0..p.x.len())
            .map(|n| {
                let finger = Complex::from_polar(p.x[n], p.phi[n]);
                let piston = Complex::from_polar(p.xp[n], p.phip[n]);
                let combined = finger + piston;
                (combined.norm(), combined.arg())
            })
            .unzip();
        QuasiLinearInputs {
            i1: d.i1,
            i2: d.i2,
            k12: d.k12,
            mu: p.mu,
            r_eff: p.r_eff,
            kp: d.kp,
            trf: d.trf,
            td: p.td,
            tr: d.tr,
            omega0: p.omega0,
            c0: 0.0,
            amplitudes,
            phases,
        }
    }

    fn check(&self) -> Result<(), ParamError> {
        let reject =
            |name: &str, requirement: &'static str| Err(ParamError::new(name, ParamProblem::Requirement(requirement)));
        let scalars = [
            ("i1", self.i1),
            ("i2", self.i2),
            ("k12", self.k12),
            ("mu", self.mu),
            ("R", self.r_eff),
            ("kp", self.kp),
            ("trf", self.trf),
            ("Td", self.td),
            ("tr", self.tr),
            ("Omega0", self.omega0),
            ("c0", self.c0),
        ];
        for (name, value) in scalars {
            if !value.is_finite() {
                return reject(name, "must be a finite number");
            }
        }
        for (name, value) in [("i1", self.i1), ("k12", self.k12), ("tr", self.tr)] {
            if value <= 0.0 {
                return reject(name, "must be > 0");
            }
        }
        if self.i2 < 0.0 {
            return reject("i2", "must be >= 0");
        }
        // Λ = (Trf + Td)/(I1 + I2) divides the Fresnel arguments (Eqs 25, 26).
        if self.trf + self.td <= 0.0 {
            return reject("trf", "Trf + Td must be > 0: the closed form needs a deceleration Λ > 0");
        }
        if self.amplitudes.len() != self.phases.len() {
            return reject("phases", "needs one phase per amplitude");
        }
        if self.amplitudes.iter().chain(&self.phases).any(|v| !v.is_finite()) {
            return reject("amplitudes", "amplitudes and phases must be finite numbers");
        }
        Ok(())
    }
}

/// One order's constants of Eqs 24–26.
#[derive(Clone, Debug)]
struct OrderTerm {
    /// K·X_n/√n [rad].
    gain: f64,
    /// Combined phase F_n (Eq 16).
    combined_phase: f64,
    /// The t-independent parts of P1 and P2: (nΩ0 + ωn)²/(2nΛ) + F_n and (ωn − nΩ0)²/(2nΛ) + F_n.
    p1_constant: f64,
    p2_constant: f64,
    /// nΛ and 1/√(nΛπ): q_k(u) = (nΛu + offset_k)/√(nΛπ).
    n_lambda: f64,
    inv_scale: f64,
    /// −nΩ0 − ωn and −nΩ0 + ωn.
    q1_offset: f64,
    q2_offset: f64,
    /// (C, S) at q1(0) and q2(0), the lower limits of the Fresnel integrals.
    fresnel_q1_start: (f64, f64),
    fresnel_q2_start: (f64, f64),
}

impl OrderTerm {
    fn q1(&self, t: f64) -> f64 {
        (self.n_lambda * t + self.q1_offset) * self.inv_scale
    }

    /// q2 = r_n of Eq 28: the slow argument, zero where nΩ1 = ωn.
    fn q2(&self, t: f64) -> f64 {
        (self.n_lambda * t + self.q2_offset) * self.inv_scale
    }

    /// Y_k's order-n term without its sign: cos P·ΔC + sin P·ΔS (Eqs 25, 26).
    fn chirp_part(phase: f64, fresnel_now: (f64, f64), fresnel_start: (f64, f64)) -> f64 {
        let (sin_p, cos_p) = phase.sin_cos();
        cos_p * (fresnel_now.0 - fresnel_start.0) + sin_p * (fresnel_now.1 - fresnel_start.1)
    }

    /// This order's θa1 term, given (C, S) at the slow argument q2(t).
    fn theta_with_slow(&self, omega_n: f64, t: f64, slow: (f64, f64)) -> f64 {
        let y1 = Self::chirp_part(self.p1_constant - omega_n * t, fresnel(self.q1(t)), self.fresnel_q1_start);
        let y2 = Self::chirp_part(self.p2_constant + omega_n * t, slow, self.fresnel_q2_start);
        // Y_k = −K·(X_n/√n)·{…}; θa1 = Y1 − Y2 (Eq 24).
        -self.gain * (y1 - y2)
    }

    fn theta(&self, omega_n: f64, t: f64) -> f64 {
        self.theta_with_slow(omega_n, t, fresnel(self.q2(t)))
    }

    /// This order's (θa1 term, envelope term); they share the slow Fresnel pair.
    fn theta_and_envelope(&self, omega_n: f64, t: f64) -> (f64, f64) {
        let slow = fresnel(self.q2(t));
        (self.theta_with_slow(omega_n, t, slow), self.envelope_from(slow))
    }

    /// K·(X_n/√n)·|ΔC + iΔS| of the slow argument (Eq 27).
    fn envelope_from(&self, (c, s): (f64, f64)) -> f64 {
        let (c0, s0) = self.fresnel_q2_start;
        self.gain * ((c - c0).powi(2) + (s - s0).powi(2)).sqrt()
    }

    fn envelope(&self, t: f64) -> f64 {
        self.envelope_from(fresnel(self.q2(t)))
    }
}

/// Samples per radian of the fastest oscillation when scanning for peak-to-peak; each extreme
/// is then re-evaluated at the vertex of the parabola through its neighbours.
const PP_SAMPLES_PER_RADIAN: f64 = 20.0;

/// The quasi-linear closed-form response of docs/model.md §7: θa1(t) (Eqs 24–26), its envelope
/// (Eqs 27, 28) and the shaft torque predicted from it.
#[derive(Clone, Debug)]
pub struct QuasiLinear {
    i1: f64,
    k12: f64,
    omega_n: f64,
    lambda: f64,
    omega0: f64,
    c0: f64,
    trf: f64,
    tr: f64,
    orders: Vec<OrderTerm>,
}

impl QuasiLinear {
    /// The closed form of a parameter set, C0 = 0.
    pub fn from_params(p: &Params) -> Result<QuasiLinear, ParamError> {
        QuasiLinear::new(&QuasiLinearInputs::from_params(p))
    }

    pub fn new(inputs: &QuasiLinearInputs) -> Result<QuasiLinear, ParamError> {
        inputs.check()?;
        let QuasiLinearInputs { i1, i2, k12, mu, r_eff, kp, trf, td, tr, omega0, c0, .. } = *inputs;
        let omega_n = (k12 / i1).sqrt();
        // Constant deceleration of the whole train (Section 6).
        let lambda = (trf + td) / (i1 + i2);
        // K = μR·kp·√π / (2·√(I1·K12·Λ)) (Eqs 25, 26).
        let k_gain = mu * r_eff * kp * PI.sqrt() / (2.0 * (i1 * k12 * lambda).sqrt());
        // Mean lag of the rotor behind the flywheel (Eq 15): (Λ·I1 − Trf)/K12.
        let lag = (lambda * i1 - trf) / k12;
        let orders = inputs
            .amplitudes
            .iter()
            .zip(&inputs.phases)
            .enumerate()
            .map(|(index, (&amplitude, &phase))| {
                let n = (index + 1) as f64;
                // F_n = n·C0 + n·(Λ·I1 − Trf)/K12 + φ_n (Eq 16 with docs/model.md §3's Trf).
                let combined_phase = n * c0 + n * lag + phase;
                let n_lambda = n * lambda;
                let q1_offset = -n * omega0 - omega_n;
                let q2_offset = -n * omega0 + omega_n;
                let inv_scale = 1.0 / (n_lambda * PI).sqrt();
                OrderTerm {
                    gain: k_gain * amplitude / n.sqrt(),
                    combined_phase,
                    p1_constant: q1_offset * q1_offset / (2.0 * n_lambda) + combined_phase,
                    p2_constant: q2_offset * q2_offset / (2.0 * n_lambda) + combined_phase,
                    n_lambda,
                    inv_scale,
                    q1_offset,
                    q2_offset,
                    fresnel_q1_start: fresnel(q1_offset * inv_scale),
                    fresnel_q2_start: fresnel(q2_offset * inv_scale),
                }
            })
            .collect();
        Ok(QuasiLinear { i1, k12, omega_n, lambda, omega0, c0, trf, tr, orders })
    }

    /// Λ = (Trf + Td)/(I1 + I2) [rad/s²].
    pub fn lambda(&self) -> f64 {
        self.lambda
    }

    /// ωn = √(K12/I1) [rad/s] (the paper's ω1).
    pub fn omega_n(&self) -> f64 {
        self.omega_n
    }

    /// Number of orders carried.
    pub fn order_count(&self) -> usize {
        self.orders.len()
    }

    /// F_n (Eq 16) of order n (1-based); None for an order not carried.
    pub fn combined_phase(&self, n: usize) -> Option<f64> {
        self.order(n).map(|o| o.combined_phase)
    }

    /// The Fresnel arguments (q1(t), q2(t)) of order n at time t (Eqs 25, 26; q2 = r_n of Eq 28).
    pub fn fresnel_arguments(&self, n: usize, t: f64) -> Option<(f64, f64)> {
        self.order(n).map(|o| (o.q1(t), o.q2(t)))
    }

    fn order(&self, n: usize) -> Option<&OrderTerm> {
        n.checked_sub(1).and_then(|index| self.orders.get(index))
    }

    /// Mean rotor speed Ω1(t) = −Λt + Ω0 [rad/s] (θ̇r1 = θ̇r2, Eq 15).
    pub fn rotor_speed(&self, t: f64) -> f64 {
        self.omega0 - self.lambda * t
    }

    /// The time at which the mean rotor speed is `omega` [rad/s].
    pub fn time_at_rotor_speed(&self, omega: f64) -> f64 {
        (self.omega0 - omega) / self.lambda
    }

    /// Ω0/Λ: when the mean motion comes to rest.
    pub fn stop_time(&self) -> f64 {
        self.omega0 / self.lambda
    }

    /// Mean rotor angle θr1(t) = −Λt²/2 + Ω0t + C0 + (Λ·I1 − Trf)/K12 (Eq 15).
    pub fn theta_r1(&self, t: f64) -> f64 {
        -0.5 * self.lambda * t * t + self.omega0 * t + self.c0 + (self.lambda * self.i1 - self.trf) / self.k12
    }

    /// Alternating rotor angle θa1(t) = Y1(t) − Y2(t) [rad] (Eqs 24–26), from rest at t = 0.
    pub fn theta_a1(&self, t: f64) -> f64 {
        self.orders.iter().map(|o| o.theta(self.omega_n, t)).sum()
    }

    /// Order n's part of θa1(t) (Eqs 24–26 for that n alone); 0 for an order not carried.
    pub fn order_term(&self, n: usize, t: f64) -> f64 {
        self.order(n).map_or(0.0, |o| o.theta(self.omega_n, t))
    }

    /// Envelope E(t) = Σn K·(X_n/√n)·|[C(r_n(t)) − C(r_n(0))] + i[S(r_n(t)) − S(r_n(0))]| [rad]
    /// (Eqs 27, 28, with the factor K·X_n/√n the printed Eq 27 omits).
    pub fn envelope(&self, t: f64) -> f64 {
        self.orders.iter().map(|o| o.envelope(t)).sum()
    }

    /// (θa1(t), E(t)) together, a third cheaper than the two calls (they share r_n = q2).
    pub fn theta_a1_and_envelope(&self, t: f64) -> (f64, f64) {
        self.orders.iter().fold((0.0, 0.0), |(theta, envelope), o| {
            let (order_theta, order_envelope) = o.theta_and_envelope(self.omega_n, t);
            (theta + order_theta, envelope + order_envelope)
        })
    }

    /// Order n's term of the envelope (Eq 27); 0 for an order not carried.
    pub fn order_envelope(&self, n: usize, t: f64) -> f64 {
        self.order(n).map_or(0.0, |o| o.envelope(t))
    }

    /// Mean shaft torque Trf − Λ·I1 [N·m] = −K12·(mean twist) (Eq 15).
    pub fn mean_torque(&self) -> f64 {
        self.trf - self.lambda * self.i1
    }

    /// Fluctuation of the shaft torque about its mean, −K12·θa1(t) [N·m] (θa2 ≈ 0). Its sign
    /// follows the measured-torque convention T = −K12·(θ1 − θ2), positive while braking.
    pub fn torque_fluctuation(&self, t: f64) -> f64 {
        -self.k12 * self.theta_a1(t)
    }

    /// Shaft torque T(t) = (Trf − Λ·I1) − K12·θa1(t) [N·m], comparable with the simulated
    /// T = −K12·δ (docs/model.md §3) of the quasi-linear model with C12 = 0.
    pub fn torque(&self, t: f64) -> f64 {
        self.mean_torque() + self.torque_fluctuation(t)
    }

    /// T(t)/Tr, Tr = μ·R·pr·A: oscillates about ≈ 2 (docs/model.md §3).
    pub fn torque_norm(&self, t: f64) -> f64 {
        self.torque(t) / self.tr
    }

    /// Peak-to-peak of T(t)/Tr over [t0, t1] (either order): max − min of the sampled curve,
    /// each extreme refined by a parabola through its neighbours. Equals K12·pp(θa1)/Tr.
    pub fn torque_norm_pp(&self, t0: f64, t1: f64) -> f64 {
        let (start, end) = if t0 <= t1 { (t0, t1) } else { (t1, t0) };
        if !(start.is_finite() && end.is_finite()) {
            return f64::NAN;
        }
        // Fastest oscillation in the band: the free one at ωn, or the highest order's forcing.
        let fastest_speed = self.rotor_speed(start).abs().max(self.rotor_speed(end).abs());
        let highest_forcing = self.orders.len() as f64 * fastest_speed;
        let fastest = self.omega_n.max(highest_forcing);
        let intervals = ((end - start) * fastest * PP_SAMPLES_PER_RADIAN).ceil().max(1.0) as usize;
        let dt = (end - start) / intervals as f64;
        let at = |i: usize| start + dt * i as f64;
        let mut highest = (0, f64::NEG_INFINITY);
        let mut lowest = (0, f64::INFINITY);
        for i in 0..=intervals {
            let value = self.torque_norm(at(i));
            if value > highest.1 {
                highest = (i, value);
            }
            if value < lowest.1 {
                lowest = (i, value);
            }
        }
        let refine = |(i, value): (usize, f64), sign: f64| -> f64 {
            if i == 0 || i == intervals {
                return value;
            }
            let before = self.torque_norm(at(i - 1));
            let after = self.torque_norm(at(i + 1));
            let curvature = after - 2.0 * value + before;
            if curvature == 0.0 {
                return value;
            }
            let shift = (0.5 * (before - after) / curvature).clamp(-1.0, 1.0);
            let refined = self.torque_norm(at(i) + shift * dt);
            // Keep whichever is more extreme (sign +1 for the maximum, −1 for the minimum).
            if sign * refined > sign * value {
                refined
            } else {
                value
            }
        };
        refine(highest, 1.0) - refine(lowest, -1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_and_continued_fraction_agree_at_the_switch() {
        let below = fresnel_series(FRESNEL_SERIES_LIMIT);
        let above = fresnel_continued_fraction(FRESNEL_SERIES_LIMIT);
        assert!((below.0 - above.0).abs() < 1e-14, "{below:?} vs {above:?}");
        assert!((below.1 - above.1).abs() < 1e-14, "{below:?} vs {above:?}");
    }

    #[test]
    fn phase_reduction_matches_plain_product_for_small_z() {
        for &z in &[0.0, 0.3, 1.7, 2.9] {
            let (s, c) = sin_cos_half_pi_square(z);
            let (s_plain, c_plain) = (FRAC_PI_2 * z * z).sin_cos();
            assert!((s - s_plain).abs() < 1e-15 && (c - c_plain).abs() < 1e-15);
        }
    }

    #[test]
    fn invalid_inputs_are_rejected_not_panicked_on() {
        let mut inputs = QuasiLinearInputs::from_params(&Params::paper());
        inputs.trf = 0.0;
        inputs.td = 0.0;
        assert_eq!(QuasiLinear::new(&inputs).unwrap_err().name, "trf");
        let mut inputs = QuasiLinearInputs::from_params(&Params::paper());
        inputs.phases.pop();
        assert!(QuasiLinear::new(&inputs).is_err());
        let q = QuasiLinear::from_params(&Params::paper()).unwrap();
        assert_eq!(q.order_term(0, 1.0), 0.0);
        assert_eq!(q.order_term(9, 1.0), 0.0);
        assert!(q.combined_phase(6).is_none());
    }
}
