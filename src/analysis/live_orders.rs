//! A low-lag order tracker for live displays: an exponentially weighted least-squares fit of
//! all orders and the offset at once (docs/model.md §6).
//!
//! # Why this estimator
//! The STFT tracker reports a frame when a whole window has arrived and stamps it at the
//! window's centre: with a 1 s window the bars lag by 0.5 s and need most of a second to
//! follow a step. A causal estimator can only trade lag against noise and blur; this one does
//! it with one number. Every sample updates the weighted normal equations of the model
//!
//! y = c + Σ_n [a_n·cos(n·θ1) + b_n·sin(n·θ1)]
//!
//! with the weight of a sample e^{−age/τ}; a frame solves them (11 × 11 for 5 orders). It is
//! the data equation of the Vold–Kalman filter with the structural equation replaced by
//! forgetting: recursive least squares with a forgetting factor.
//! - **Step response**: after a step in an order's amplitude the estimate holds the weights
//!   since the step, 1 − e^{−t/τ}: 90 % at τ·ln 10 (0.104 s for τ = 45 ms). The orders' coupling
//!   adds a ripple that delays it by up to ≈ 35 ms at the separation speed.
//! - **Lag**: the weights' mean age is τ; a steadily changing amplitude is read τ late.
//! - **Blur**: 90 % of the weight lies in the last τ·ln 10.
//! - **Separation**: orders are fitted together, so they need not fall in separate bands;
//!   neighbouring orders (f1 apart) are told apart while the window's response at f1,
//!   1/√(1 + (2π·f1·τ)²), is below ½: above 60·√3/(2π·τ) rev/min (368 at τ = 45 ms). Below
//!   that the fit still runs but noise and anything that is no order swing the bars. A longer
//!   τ separates lower speeds and follows steps more slowly: τ = 60 ms separates from 276
//!   rev/min but needs up to 0.19 s for 90 % of a step.
//!
//! The work is one rank-one update of the packed normal equations per sample (≈ 130
//! multiply-adds for 5 orders) and a Cholesky solve of 11 unknowns per frame.

use super::banded::SymmetricBand;
use super::orders::{wrap_phase, OrderFrame};
use super::signal_math::UniformSampling;
use super::AnalysisError;
use crate::model::rad_s_to_rpm;

/// Settings of the low-lag tracker.
#[derive(Debug, Clone, PartialEq)]
pub struct LowLagConfig {
    /// Orders 1..=orders are tracked.
    pub orders: usize,
    /// Time constant τ of the forgetting [s].
    pub time_constant: f64,
    /// Samples between frames.
    pub hop: usize,
}

impl Default for LowLagConfig {
    /// 5 orders, τ = 45 ms (90 % of a step within 0.15 s at any speed the orders are
    /// separated), a frame every 64 samples.
    fn default() -> Self {
        LowLagConfig { orders: 5, time_constant: 0.045, hop: 64 }
    }
}

impl LowLagConfig {
    pub fn validate(&self) -> Result<(), AnalysisError> {
        if self.orders == 0 || self.hop == 0 {
            return Err(AnalysisError::BadConfig(format!(
                "{} orders, a frame every {} samples (at least 1 each)",
                self.orders, self.hop
            )));
        }
        if !(self.time_constant.is_finite() && self.time_constant > 0.0) {
            return Err(AnalysisError::BadConfig(format!("time constant {} s (must be > 0)", self.time_constant)));
        }
        Ok(())
    }

    /// Time to 90 % of a step in amplitude [s]; also the span that holds 90 % of the weight.
    pub fn rise_seconds(&self) -> f64 {
        self.time_constant * std::f64::consts::LN_10
    }

    /// The speed [rev/min] above which neighbouring orders couple by less than ½.
    pub fn separated_above_rpm(&self) -> f64 {
        60.0 * 3f64.sqrt() / (2.0 * std::f64::consts::PI * self.time_constant)
    }
}

/// Frames are reported once this many time constants of data are in (the first weights then
/// hold > 95 % of the total).
const WARM_UP_TIME_CONSTANTS: f64 = 3.0;
/// Added to the diagonal, relative to the total weight: keeps the solve definite at
/// standstill, where the orders cannot be told from the offset.
const RIDGE: f64 = 1e-9;

/// The low-lag tracker of a stream, sample by sample, in constant memory.
///
/// ```
/// use brake_corner::analysis::live_orders::{LowLagConfig, LowLagTracker};
/// let mut tracker = LowLagTracker::new(&LowLagConfig::default(), 2048.0)?;
/// let mut last = None;
/// for i in 0..2048 {
///     let t = i as f64 / 2048.0;
///     // 100 rad/s, order 2 of amplitude 0.5 on an offset of 2
///     last = tracker.push(t, 2.0 + 0.5 * (200.0 * t).sin(), 100.0)?.or(last);
/// }
/// let frame = last.unwrap();
/// assert!((frame.amplitude[1] - 0.5).abs() < 1e-6 && frame.amplitude[0] < 1e-6);
/// assert!((tracker.rise_seconds() - 0.104).abs() < 1e-3);
/// # Ok::<(), brake_corner::analysis::AnalysisError>(())
/// ```
pub struct LowLagTracker {
    config: LowLagConfig,
    forget: f64,
    /// Packed upper triangle of Σ w·r·rᵀ and Σ w·y·r (r: 1, cos nθ, sin nθ).
    gram: Vec<f64>,
    moment: Vec<f64>,
    regressors: Vec<f64>,
    weight: f64,
    weighted_speed: f64,
    sampling: UniformSampling,
    pushed: usize,
    warm_up: usize,
    integrated: Option<(f64, f64, f64)>,
}

impl LowLagTracker {
    pub fn new(config: &LowLagConfig, sample_rate: f64) -> Result<LowLagTracker, AnalysisError> {
        config.validate()?;
        if !(sample_rate.is_finite() && sample_rate > 0.0) {
            return Err(AnalysisError::BadConfig(format!("sample rate {sample_rate} Hz")));
        }
        let unknowns = 1 + 2 * config.orders;
        Ok(LowLagTracker {
            config: config.clone(),
            forget: (-1.0 / (config.time_constant * sample_rate)).exp(),
            gram: vec![0.0; unknowns * (unknowns + 1) / 2],
            moment: vec![0.0; unknowns],
            regressors: vec![0.0; unknowns],
            weight: 0.0,
            weighted_speed: 0.0,
            sampling: UniformSampling::new(sample_rate),
            pushed: 0,
            warm_up: (WARM_UP_TIME_CONSTANTS * config.time_constant * sample_rate).ceil() as usize,
            integrated: None,
        })
    }

    /// Adds one sample (time [s], signal, rotor speed [rad/s]); the rotor angle is the
    /// trapezoidal integral of the speed from 0. Returns the frame it completes.
    pub fn push(&mut self, time: f64, signal: f64, speed: f64) -> Result<Option<OrderFrame>, AnalysisError> {
        let angle = match self.integrated {
            None => 0.0,
            Some((t, w, theta)) => theta + 0.5 * (w + speed) * (time - t),
        };
        self.push_with_angle(time, signal, speed, angle)
    }

    /// Adds one sample with the rotor angle θ1 [rad] measured.
    pub fn push_with_angle(
        &mut self,
        time: f64,
        signal: f64,
        speed: f64,
        angle: f64,
    ) -> Result<Option<OrderFrame>, AnalysisError> {
        let index = self.pushed;
        self.sampling.check(index, time)?;
        for (what, value) in [("signal", signal), ("speed", speed), ("angle", angle)] {
            if !value.is_finite() {
                return Err(AnalysisError::NonFinite { what, index });
            }
        }
        self.integrated = Some((time, speed, angle));
        self.regressors[0] = 1.0;
        let (sin1, cos1) = angle.sin_cos();
        let (mut cos, mut sin) = (1.0, 0.0);
        for n in 0..self.config.orders {
            // e^{i(n+1)θ} = e^{inθ}·e^{iθ}
            (cos, sin) = (cos * cos1 - sin * sin1, sin * cos1 + cos * sin1);
            self.regressors[1 + 2 * n] = cos;
            self.regressors[2 + 2 * n] = sin;
        }
        let forget = self.forget;
        let mut packed = self.gram.iter_mut();
        for (p, &rp) in self.regressors.iter().enumerate() {
            // The row first: zip stops on it without taking a slot of the next row.
            for (&rq, slot) in self.regressors[p..].iter().zip(packed.by_ref()) {
                *slot = forget * *slot + rp * rq;
            }
        }
        for (slot, r) in self.moment.iter_mut().zip(&self.regressors) {
            *slot = forget * *slot + signal * r;
        }
        self.weight = forget * self.weight + 1.0;
        self.weighted_speed = forget * self.weighted_speed + speed;
        self.pushed += 1;
        if self.pushed < self.warm_up || !self.pushed.is_multiple_of(self.config.hop) {
            return Ok(None);
        }
        self.solve(time).map(Some)
    }

    fn solve(&self, time: f64) -> Result<OrderFrame, AnalysisError> {
        let unknowns = self.moment.len();
        let mut matrix = SymmetricBand::zeros(unknowns, unknowns - 1);
        let mut packed = self.gram.iter();
        for p in 0..unknowns {
            for (q, value) in (p..unknowns).zip(packed.by_ref()) {
                matrix.add(q, p, *value);
            }
            matrix.add(p, p, RIDGE * self.weight);
        }
        let mut solution = self.moment.clone();
        matrix.cholesky()?.solve(&mut solution);
        let (amplitude, phase) =
            solution[1..].chunks_exact(2).map(|ab| (ab[0].hypot(ab[1]), wrap_phase(ab[0].atan2(ab[1])))).unzip();
        Ok(OrderFrame { time, rpm: rad_s_to_rpm(self.weighted_speed / self.weight), amplitude, phase })
    }

    /// The weights' mean age [s]: how late a steadily changing amplitude is read.
    pub fn lag_seconds(&self) -> f64 {
        self.config.time_constant
    }

    /// Time to 90 % of a step in amplitude [s].
    pub fn rise_seconds(&self) -> f64 {
        self.config.rise_seconds()
    }

    pub fn config(&self) -> &LowLagConfig {
        &self.config
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The time from a step 0.3 → 0.6 in order 2 (at t = 1 s, among orders 1, 3 and 5 of
    /// phase `phase`) to 90 % of it in the estimate, at a steady `rpm`; and the estimate 1 s on.
    fn step_response(tracker: &mut LowLagTracker, rpm: f64, phase: f64) -> (f64, f64) {
        let fs = 2048.0;
        let omega = crate::model::rpm_to_rad_s(rpm);
        let (mut reached, mut last) = (f64::NAN, f64::NAN);
        for i in 0..2 * 2048 {
            let t = i as f64 / fs;
            let a2 = if t < 1.0 { 0.3 } else { 0.6 };
            let theta = omega * t;
            let y = 2.0
                + 0.8 * (theta + 0.2 + phase).sin()
                + a2 * (2.0 * theta - 1.0).sin()
                + 0.1 * (3.0 * theta + phase).sin()
                + 0.2 * (5.0 * theta + 2.0 * phase).sin();
            if let Some(frame) = tracker.push(t, y, omega).unwrap() {
                last = frame.amplitude[1];
                if t >= 1.0 && reached.is_nan() && last >= 0.3 + 0.9 * 0.3 {
                    reached = t - 1.0;
                }
            }
        }
        (reached, last)
    }

    /// 90 % of a step within 0.15 s at every speed from the separation speed up, whatever the
    /// phases of the other orders; the exact new value once the old one is forgotten.
    #[test]
    fn follows_a_step_within_0_15_s_where_orders_are_separated() {
        let config = LowLagConfig { hop: 4, ..LowLagConfig::default() };
        let floor = config.separated_above_rpm();
        assert!((360.0..380.0).contains(&floor), "{floor}");
        let mut worst: f64 = 0.0;
        for rpm in [floor, 1.1 * floor, 1.3 * floor, 600.0, 800.0, 1050.0] {
            for phase in [0.0, 0.8, 1.6, 2.4, 3.2, 4.0, 4.8, 5.6] {
                let mut tracker = LowLagTracker::new(&config, 2048.0).unwrap();
                let (reached, last) = step_response(&mut tracker, rpm, phase);
                assert!((last - 0.6).abs() < 1e-6, "{rpm} rev/min: {last}");
                worst = worst.max(reached);
            }
        }
        println!("90 % of a step after at most {worst:.3} s (nominal {:.3} s)", config.rise_seconds());
        assert!(worst <= 0.15 && worst >= config.rise_seconds(), "{worst}");
    }

    #[test]
    fn bad_settings_and_samples_are_errors() {
        for config in [
            LowLagConfig { orders: 0, ..LowLagConfig::default() },
            LowLagConfig { hop: 0, ..LowLagConfig::default() },
            LowLagConfig { time_constant: 0.0, ..LowLagConfig::default() },
        ] {
            assert!(LowLagTracker::new(&config, 2048.0).is_err(), "{config:?}");
        }
        let mut tracker = LowLagTracker::new(&LowLagConfig::default(), 2048.0).unwrap();
        tracker.push(0.0, 1.0, 10.0).unwrap();
        assert!(tracker.push(0.0, 1.0, 10.0).is_err());
        assert!(tracker.push(1.0 / 2048.0, f64::NAN, 10.0).is_err());
    }
}
