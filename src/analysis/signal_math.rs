//! Helpers on sampled signals that the analyses (regimes, STFT, order tracking, Vold–Kalman,
//! angle domain) and the faces share.

use super::AnalysisError;

/// The centred moving average of `values` over ±half_window in time.
pub fn centred_average(time: &[f64], values: &[f64], half_window: f64) -> Vec<f64> {
    let n = time.len();
    let mut prefix = Vec::with_capacity(n + 1);
    prefix.push(0.0);
    for v in values {
        prefix.push(prefix.last().unwrap() + v);
    }
    let (mut lo, mut hi) = (0usize, 0usize);
    (0..n)
        .map(|i| {
            while time[lo] < time[i] - half_window {
                lo += 1;
            }
            while hi + 1 < n && time[hi + 1] <= time[i] + half_window {
                hi += 1;
            }
            (prefix[hi + 1] - prefix[lo]) / (hi + 1 - lo) as f64
        })
        .collect()
}

/// The sum of `values` in eight interleaved partial sums: a single running sum is one long
/// chain of dependent additions (≈ 4 cycles each), which made the per-frame means cost as much
/// as the FFT.
pub fn sum(values: &[f64]) -> f64 {
    let mut lanes = [0.0; 8];
    let chunks = values.chunks_exact(8);
    let tail: f64 = chunks.remainder().iter().sum();
    for chunk in chunks {
        for (lane, v) in lanes.iter_mut().zip(chunk) {
            *lane += v;
        }
    }
    lanes.iter().sum::<f64>() + tail
}

/// The sample rate of a uniformly sampled time axis; errors name the first bad sample.
pub fn sample_rate_of(time: &[f64]) -> Result<f64, AnalysisError> {
    if time.len() < 2 {
        return Err(AnalysisError::TooShort { samples: time.len(), window: 2 });
    }
    if let Some(index) = time.iter().position(|t| !t.is_finite()) {
        return Err(AnalysisError::NonFinite { what: "time", index });
    }
    let step = (time[time.len() - 1] - time[0]) / (time.len() - 1) as f64;
    let mut sampling = UniformSampling::new(1.0 / step);
    for (index, t) in time.iter().enumerate() {
        sampling.check(index, *t)?;
    }
    Ok(1.0 / step)
}

/// Checks, sample by sample, that time increases by one nominal step (within 1 %: tolerant of
/// time stamps printed with few digits, strict enough that bin frequencies stay right).
#[derive(Debug, Clone)]
pub struct UniformSampling {
    step: f64,
    previous: Option<f64>,
}

impl UniformSampling {
    pub fn new(sample_rate: f64) -> UniformSampling {
        UniformSampling { step: 1.0 / sample_rate, previous: None }
    }

    pub fn check(&mut self, index: usize, time: f64) -> Result<(), AnalysisError> {
        if !time.is_finite() {
            return Err(AnalysisError::NonFinite { what: "time", index });
        }
        if let Some(previous) = self.previous {
            if time <= previous {
                return Err(AnalysisError::NotIncreasing { index, previous, value: time });
            }
            let step = time - previous;
            if (step - self.step).abs() > 0.01 * self.step {
                return Err(AnalysisError::NonUniform { index, step, expected: self.step });
            }
        }
        self.previous = Some(time);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centred_average_of_a_ramp_is_the_ramp_inside() {
        let time: Vec<f64> = (0..1000).map(|i| i as f64 * 0.01).collect();
        let avg = centred_average(&time, &time, 0.125);
        assert!((avg[500] - time[500]).abs() < 1e-12);
        assert!(avg[0] > time[0]); // truncated window at the edge
    }
}
