//! Computed order tracking: the signal resampled to uniform shaft angle (docs/order-tracking.md).

/// The shaft angle [rad] at every sample, integrated from the speed [rad/s] by the trapezoidal
/// rule from 0 at the first sample (as the STFT tracker integrates it).
pub fn integrate_speed(time: &[f64], speed: &[f64]) -> Vec<f64> {
    let mut angle = Vec::with_capacity(time.len());
    let mut theta = 0.0;
    for i in 0..time.len().min(speed.len()) {
        if i > 0 {
            theta += 0.5 * (speed[i - 1] + speed[i]) * (time[i] - time[i - 1]);
        }
        angle.push(theta);
    }
    angle
}
