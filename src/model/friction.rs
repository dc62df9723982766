//! Rotor surface distortion: one Fourier series per pad side (Eqs 4, 5).

use super::params::N_ORDERS;

/// x(θ) = Σn Xn·sin(nθ + φn), stored as sine and cosine coefficients so that one sin/cos of θ
/// and the angle-addition recurrence give all orders (five sin/cos calls per RHS would be the
/// hot spot of the whole stop).
#[derive(Clone, Debug)]
pub struct Distortion {
    sin_coef: [f64; N_ORDERS],
    cos_coef: [f64; N_ORDERS],
    empty: bool,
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

    /// x(θ) and dx/dθ.
    #[inline]
    pub fn value_and_slope(&self, theta: f64) -> (f64, f64) {
        if self.empty {
            return (0.0, 0.0);
        }
        let (s1, c1) = sin_cos(theta);
        // Multiple angles by doubling and addition, three levels deep instead of a chain of
        // four: the products of one level are independent.
        let (s2, c2) = (2.0 * s1 * c1, c1 * c1 - s1 * s1);
        let (s3, c3) = (s2 * c1 + c2 * s1, c2 * c1 - s2 * s1);
        let (s4, c4) = (2.0 * s2 * c2, c2 * c2 - s2 * s2);
        let (s5, c5) = (s4 * c1 + c4 * s1, c4 * c1 - s4 * s1);
        let sines = [s1, s2, s3, s4, s5];
        let cosines = [c1, c2, c3, c4, c5];
        let (mut x, mut slope) = (0.0, 0.0);
        for n in 0..N_ORDERS {
            let order = (n + 1) as f64;
            x += self.sin_coef[n] * sines[n] + self.cos_coef[n] * cosines[n];
            slope += order * (self.sin_coef[n] * cosines[n] - self.cos_coef[n] * sines[n]);
        }
        (x, slope)
    }
}

const MASK_32_BITS: u64 = !((1u64 << 21) - 1);
const PI_2_PART1: f64 = f64::from_bits(std::f64::consts::FRAC_PI_2.to_bits() & MASK_32_BITS);
const PI_2_TAIL: f64 = std::f64::consts::FRAC_PI_2 - PI_2_PART1; // exact
const PI_2_PART2: f64 = f64::from_bits(PI_2_TAIL.to_bits() & MASK_32_BITS);
/// What f64's π/2 misses of π/2: cos(FRAC_PI_2) rounded (checked by a test).
const PI_2_MISSING: f64 = 6.123233995736766e-17;
const PI_2_PART3: f64 = (PI_2_TAIL - PI_2_PART2) + PI_2_MISSING;

/// sin θ and cos θ for the rotor angle (|θ| up to ~1e5 rad), to within a few ulp: a quarter-
/// period reduction with π/2 split in three (Cody–Waite; the first two parts carry 32
/// significant bits so that k·part is exact) and Taylor polynomials on |r| ≤ π/4, whose
/// truncation error there is below 1e-17. About twice as fast as the libm call, which was a
/// fifth of the whole stop.
#[inline]
pub fn sin_cos(theta: f64) -> (f64, f64) {
    use std::f64::consts::FRAC_2_PI;
    if !(theta.abs() < 1e5) {
        return theta.sin_cos();
    }
    // Round to the nearest integer by adding and removing 1.5·2^52 (exact for |x| < 2^51):
    // `f64::round` is a library call on baseline x86-64.
    const ROUNDER: f64 = 6_755_399_441_055_744.0;
    let k = (theta * FRAC_2_PI + ROUNDER) - ROUNDER;
    let r = ((theta - k * PI_2_PART1) - k * PI_2_PART2) - k * PI_2_PART3;
    let r2 = r * r;
    // sin r = r(1 − r²/3! + r⁴/5! − …), cos r = 1 − r²/2! + r⁴/4! − …, to r¹⁷ and r¹⁶.
    let sin_r = r * (1.0
        + r2 * (-1.0 / 6.0
            + r2 * (1.0 / 120.0
                + r2 * (-1.0 / 5040.0
                    + r2 * (1.0 / 362880.0
                        + r2 * (-1.0 / 39916800.0
                            + r2 * (1.0 / 6227020800.0
                                + r2 * (-1.0 / 1307674368000.0 + r2 * (1.0 / 355687428096000.0)))))))));
    let cos_r = 1.0
        + r2 * (-0.5
            + r2 * (1.0 / 24.0
                + r2 * (-1.0 / 720.0
                    + r2 * (1.0 / 40320.0
                        + r2 * (-1.0 / 3628800.0
                            + r2 * (1.0 / 479001600.0
                                + r2 * (-1.0 / 87178291200.0 + r2 * (1.0 / 20922789888000.0))))))));
    match (k as i64).rem_euclid(4) {
        0 => (sin_r, cos_r),
        1 => (cos_r, -sin_r),
        2 => (-sin_r, -cos_r),
        _ => (-cos_r, sin_r),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_sin_cos_matches_libm_to_a_few_ulp() {
        let mut worst = 0.0f64;
        let mut theta = -20.0;
        while theta < 2000.0 {
            let (s, c) = sin_cos(theta);
            let (ls, lc) = theta.sin_cos();
            worst = worst.max((s - ls).abs()).max((c - lc).abs());
            theta += 0.000_731_3;
        }
        // Both are within an ulp or two of the truth; the reduction of θ ≈ 2000 costs ≈ 1e-16.
        assert!(worst < 1e-15, "worst difference {worst:e}");
        assert_eq!(sin_cos(f64::NAN).0.is_nan(), true);
        assert_eq!(sin_cos(1e6), 1e6f64.sin_cos());
        assert_eq!(PI_2_MISSING, std::f64::consts::FRAC_PI_2.cos());
    }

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
