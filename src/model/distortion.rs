//! Rotor surface distortion: one Fourier series per pad side (Eqs 4, 5).

use super::params::N_ORDERS;
use crate::numeric::sin_cos;

/// x(θ) = Σn Xn·sin(nθ + φn), stored as sine and cosine coefficients so that one sin/cos of θ
/// and the angle-addition recurrence give all orders (five sin/cos calls per RHS would be the
/// hot spot of the whole stop).
#[derive(Clone, Debug)]
pub struct Distortion {
    sin_coef: [f64; N_ORDERS],
    cos_coef: [f64; N_ORDERS],
    empty: bool,
}

/// sin nθ and cos nθ for n = 1 … N_ORDERS: one sin/cos of θ and the angle-addition
/// recurrence, shared by every series at the same angle.
#[derive(Clone, Copy, Debug)]
pub struct Harmonics {
    sines: [f64; N_ORDERS],
    cosines: [f64; N_ORDERS],
}

impl Harmonics {
    #[inline]
    pub fn of(theta: f64) -> Harmonics {
        let (s1, c1) = sin_cos(theta);
        // Multiple angles by doubling and addition, three levels deep instead of a chain of
        // four: the products of one level are independent.
        let (s2, c2) = (2.0 * s1 * c1, c1 * c1 - s1 * s1);
        let (s3, c3) = (s2 * c1 + c2 * s1, c2 * c1 - s2 * s1);
        let (s4, c4) = (2.0 * s2 * c2, c2 * c2 - s2 * s2);
        let (s5, c5) = (s4 * c1 + c4 * s1, c4 * c1 - s4 * s1);
        Harmonics { sines: [s1, s2, s3, s4, s5], cosines: [c1, c2, c3, c4, c5] }
    }
}

impl Distortion {
    pub fn new(amplitude: &[f64; N_ORDERS], phase: &[f64; N_ORDERS]) -> Distortion {
        let mut sin_coef = [0.0; N_ORDERS];
        let mut cos_coef = [0.0; N_ORDERS];
        for n in 0..N_ORDERS {
            // X sin(nθ + φ) = X cos φ · sin nθ + X sin φ · cos nθ
            sin_coef[n] = amplitude[n] * phase[n].cos();
            cos_coef[n] = amplitude[n] * phase[n].sin();
        }
        Distortion { sin_coef, cos_coef, empty: amplitude.iter().all(|&a| a == 0.0) }
    }

    /// No order has an amplitude: x ≡ 0 (no harmonics needed).
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.empty
    }

    /// x(θ) and dx/dθ.
    #[inline]
    pub fn value_and_slope(&self, theta: f64) -> (f64, f64) {
        if self.empty {
            return (0.0, 0.0);
        }
        self.from_harmonics(&Harmonics::of(theta))
    }

    /// x(θ) and dx/dθ from the harmonics of θ (computed once for every series at θ).
    #[inline]
    pub fn from_harmonics(&self, harmonics: &Harmonics) -> (f64, f64) {
        if self.empty {
            return (0.0, 0.0);
        }
        let Harmonics { sines, cosines } = harmonics;
        let (mut x, mut slope) = (0.0, 0.0);
        for n in 0..N_ORDERS {
            let order = (n + 1) as f64;
            x += self.sin_coef[n] * sines[n] + self.cos_coef[n] * cosines[n];
            slope += order * (self.sin_coef[n] * cosines[n] - self.cos_coef[n] * sines[n]);
        }
        (x, slope)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recurrence_matches_direct_series() {
        let amp = [1e-6, 3e-6, 0.8e-6, 1e-7, 2.6e-7];
        let ph = [3.5, 0.0, 5.8, 5.8, 5.6];
        let d = Distortion::new(&amp, &ph);
        for &theta in &[0.0, 0.3, 2.0, 100.7, 1099.3] {
            let (x, slope) = d.value_and_slope(theta);
            let mut xd = 0.0;
            let mut sd = 0.0;
            for n in 0..N_ORDERS {
                let k = (n + 1) as f64;
                xd += amp[n] * (k * theta + ph[n]).sin();
                sd += k * amp[n] * (k * theta + ph[n]).cos();
            }
            assert!((x - xd).abs() < 1e-18 + 1e-10 * xd.abs(), "{x} vs {xd}");
            assert!((slope - sd).abs() < 1e-17 + 1e-10 * sd.abs());
        }
    }
}
