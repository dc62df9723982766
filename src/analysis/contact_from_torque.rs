//! The contact state read from the shaft torque alone, as a rig reads it (docs/model.md §8b):
//! in the clearance the shaft carries no torque, so |T̄| inside a deadband is free flight and the
//! sign of T̄ outside it is the side (T̄ > 0: the −b side, the braking contact; T̄ < 0: +b). The
//! deadband comes from the signal's own noise; the rotor speed, where only the encoder's angle
//! is recorded, is its smoothed derivative.

use super::regimes::{regime_table_of_contact, RegimeTable};
use super::AnalysisError;

/// The deadband is this many noise standard deviations wide on each side of zero: white
/// noise leaves it on one side with probability 3e-7 per sample, so a 20 s stop at 2048 Hz
/// (41 000 samples, a few thousand of them in free flight) reads no spurious contact.
pub const DEADBAND_SIGMAS: f64 = 5.0;

/// The deadband never falls below this [T̄]: a noise-free record (the engine's own) carries
/// exactly zero in free flight, and rounding of printed numbers stays far below it.
pub const MIN_DEADBAND: f64 = 1e-9;

/// Half-width of the centred difference that turns an encoder angle into a speed [samples].
/// A 4096-count encoder quantizes θ1 to 2π/4096 = 1.53e-3 rad; the centred difference over
/// ±8 samples at 2048 Hz (7.8 ms) reads ω1 within ±1.53e-3/7.8e-3 s = ±0.20 rad/s (±1.9
/// rev/min) per sample; the regime table's 0.25 s average of it is within ±0.006 rad/s
/// (±0.06 rev/min), since the average of centred differences telescopes to a difference over
/// the window. It lags nothing (centred) and blurs the ±100 rev/min swings of the impact
/// regimes only above ≈ 60 Hz, above the orders the fit reads.
pub const SPEED_HALF_WINDOW: usize = 8;

/// The standard deviation of white noise on a smooth signal, from the median absolute third
/// difference: x[i+2] − 3x[i+1] + 3x[i] − x[i−1] of white noise has variance 20σ², while a
/// 23 Hz oscillation of amplitude a sampled at 2048 Hz contributes only a·(2π·23/2048)³ ≈
/// 3.5e-4·a. The median ignores the jumps of the torque at contact switches.
pub fn noise_sigma(signal: &[f64]) -> f64 {
    if signal.len() < 8 {
        return 0.0;
    }
    let mut third: Vec<f64> =
        signal.windows(4).map(|w| (w[3] - 3.0 * w[2] + 3.0 * w[1] - w[0]).abs()).filter(|v| v.is_finite()).collect();
    if third.is_empty() {
        return 0.0;
    }
    let middle = third.len() / 2;
    let (_, median, _) = third.select_nth_unstable_by(middle, f64::total_cmp);
    // For a normal deviate, median |x| = 0.6745·σ.
    *median / (0.674_489_75 * 20f64.sqrt())
}

/// The deadband of a normalized torque with noise `sigma` [T̄].
pub fn deadband(sigma: f64) -> f64 {
    (DEADBAND_SIGMAS * sigma).max(MIN_DEADBAND)
}

/// A stretch inside the deadband is a free flight only if its median |T̄| is below this many
/// noise deviations: in a free flight T̄ is zero plus noise, while a contact that only grazes
/// zero (the decaying swing after an impact regime dips to T̄ ≈ 0.03 without leaving
/// contact) sits inside the deadband with its median well above zero.
pub const FLIGHT_MEDIAN_SIGMAS: f64 = 2.0;

/// The contact state of every sample (−1, 0, +1 as from δ, docs/model.md §9) from T̄ with noise
/// `sigma`: T̄ > deadband is the −b side, T̄ < −deadband the +b side; a stretch between them is
/// free flight when its median is within `FLIGHT_MEDIAN_SIGMAS`·σ of zero, else contact on
/// the median's side.
pub fn contact_from_torque(t_norm: &[f64], sigma: f64) -> Vec<i8> {
    let band = deadband(sigma);
    let side = |t: f64| {
        if t > band {
            -1
        } else if t < -band {
            1
        } else {
            0
        }
    };
    let mut contact: Vec<i8> = t_norm.iter().map(|&t| side(t)).collect();
    let mut i = 0;
    while i < contact.len() {
        if contact[i] != 0 {
            i += 1;
            continue;
        }
        let end = (i..contact.len()).find(|&k| contact[k] != 0).unwrap_or(contact.len());
        let mut run = t_norm[i..end].to_vec();
        let middle = run.len() / 2;
        let (_, &mut median, _) = run.select_nth_unstable_by(middle, f64::total_cmp);
        if median.abs() > FLIGHT_MEDIAN_SIGMAS * sigma.max(MIN_DEADBAND) {
            contact[i..end].fill(if median > 0.0 { -1 } else { 1 });
        }
        i = end;
    }
    contact
}

/// The rotor speed [rad/s] from the rotor angle θ1 [rad, unwrapped] sampled at uniform
/// `time`: the centred difference over ±`SPEED_HALF_WINDOW` samples (one-sided at the ends).
pub fn speed_from_angle(time: &[f64], theta1: &[f64]) -> Vec<f64> {
    let n = time.len().min(theta1.len());
    (0..n)
        .map(|i| {
            let lo = i.saturating_sub(SPEED_HALF_WINDOW);
            let hi = (i + SPEED_HALF_WINDOW).min(n.saturating_sub(1));
            if hi > lo {
                (theta1[hi] - theta1[lo]) / (time[hi] - time[lo])
            } else {
                0.0
            }
        })
        .collect()
}

/// The regime table read from the torque alone, and the noise and deadband it used.
#[derive(Clone, Debug, PartialEq)]
pub struct TorqueRegimes {
    pub table: RegimeTable,
    /// The noise the torque carries [T̄] ([`noise_sigma`]).
    pub noise_sigma: f64,
    /// The free-flight deadband [T̄] ([`deadband`]).
    pub deadband: f64,
}

/// The regime table (docs/model.md §6a) with the contact state read from T̄ (this module's
/// rules) instead of δ; `omega1` as recorded or from [`speed_from_angle`].
pub fn regime_table_from_torque(time: &[f64], t_norm: &[f64], omega1: &[f64]) -> Result<TorqueRegimes, AnalysisError> {
    let noise_sigma = noise_sigma(t_norm);
    let deadband = deadband(noise_sigma);
    let contact = contact_from_torque(t_norm, noise_sigma);
    let table = regime_table_of_contact(time, t_norm, omega1, &contact)?;
    Ok(TorqueRegimes { table, noise_sigma, deadband })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_of_a_smooth_signal_with_white_noise() {
        let columns = crate::analysis::signals::RunDown {
            sample_rate: 2048.0,
            duration: 10.0,
            rpm_start: 1000.0,
            rpm_end: 500.0,
            amplitudes: vec![0.3, 1.0, 0.2],
            phases: vec![0.0; 3],
            offset: 2.0,
            noise_sigma: 0.01,
            seed: 3,
        }
        .columns();
        let sigma = noise_sigma(&columns[1]);
        assert!((sigma / 0.01 - 1.0).abs() < 0.03, "{sigma}");
        let clean: Vec<f64> = columns[3].iter().map(|a| 2.0 + (2.0 * a).sin()).collect();
        assert!(noise_sigma(&clean) < 1e-4);
    }

    #[test]
    fn contact_sides_and_speed_from_counts() {
        assert_eq!(contact_from_torque(&[2.0, 0.004, -0.004, -0.2], 0.01), vec![-1, 0, 0, 1]);
        // A dip into the deadband whose median is 3σ above zero stays in contact.
        assert_eq!(contact_from_torque(&[2.0, 0.03, 0.035, 0.03, 2.0], 0.01), vec![-1; 5]);
        // 4096 counts per revolution at 100 rad/s.
        let count = std::f64::consts::TAU / 4096.0;
        let time: Vec<f64> = (0..2048).map(|i| i as f64 / 2048.0).collect();
        let theta: Vec<f64> = time.iter().map(|t| (100.0 * t / count).floor() * count).collect();
        let speed = speed_from_angle(&time, &theta);
        assert!(speed[100..1900].iter().all(|w| (w - 100.0).abs() < 0.2), "{:?}", &speed[100..110]);
    }
}
