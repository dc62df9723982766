//! Floating-point kernels shared by the hot paths: a fast sin/cos of the rotor angle (the
//! distortion series) and an exact square by compensated arithmetic (the Fresnel phase).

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
    let reducible = theta.abs() < 1e5; // false for NaN and infinities too
    if !reducible {
        return theta.sin_cos();
    }
    // Round to the nearest integer by adding and removing 1.5·2^52 (exact for |x| < 2^51):
    // `f64::round` is a library call on baseline x86-64.
    const ROUNDER: f64 = 6_755_399_441_055_744.0;
    let k = (theta * FRAC_2_PI + ROUNDER) - ROUNDER;
    let r = ((theta - k * PI_2_PART1) - k * PI_2_PART2) - k * PI_2_PART3;
    let r2 = r * r;
    // sin r = r(1 − r²/3! + r⁴/5! − …), cos r = 1 − r²/2! + r⁴/4! − …, to r¹⁷ and r¹⁶.
    let sin_r = r
        * (1.0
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
    // The quadrant q = k mod 4 picks (sin, cos) = (s, c), (c, −s), (−s, −c), (−c, s). As bit
    // masks, not a match: θ1 crosses a quadrant every few stages, and the jump table's
    // mispredictions cost more than the polynomials. Flipping the sign bit is the negation.
    let quadrant = (k as i64) as u64;
    let swap = 0u64.wrapping_sub(quadrant & 1); // all ones in odd quadrants
    let pick = |when_swapped: f64, otherwise: f64| (when_swapped.to_bits() & swap) | (otherwise.to_bits() & !swap);
    let sin_sign = (quadrant & 2) << 62; // quadrants 2, 3
    let cos_sign = ((quadrant ^ (quadrant >> 1)) & 1) << 63; // quadrants 1, 2
    (f64::from_bits(pick(cos_r, sin_r) ^ sin_sign), f64::from_bits(pick(sin_r, cos_r) ^ cos_sign))
}

/// z² = hi + lo exactly (Dekker's product with Veltkamp's split; `mul_add` would be a slow
/// library call on x86-64 without the FMA target feature). Exact for |z| < 1e150.
#[inline]
pub fn exact_square(z: f64) -> (f64, f64) {
    const SPLITTER: f64 = 134_217_729.0; // 2^27 + 1
    let scaled = SPLITTER * z;
    let high = scaled - (scaled - z);
    let low = z - high;
    let square = z * z;
    let error = ((high * high - square) + 2.0 * high * low) + low * low;
    (square, error)
}

/// The largest of `values` and 0, or NaN if any value is NaN. Folding with `f64::max` drops a
/// NaN, so a bound checked on its result would pass; on this one it fails.
pub fn max_or_nan(values: impl IntoIterator<Item = f64>) -> f64 {
    values.into_iter().fold(0.0, |largest, v| if v.is_nan() || largest.is_nan() { f64::NAN } else { largest.max(v) })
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
        assert!(sin_cos(f64::NAN).0.is_nan());
        assert_eq!(sin_cos(1e6), 1e6f64.sin_cos());
        assert_eq!(PI_2_MISSING, std::f64::consts::FRAC_PI_2.cos());
    }

    #[test]
    fn exact_square_matches_fused_multiply_add() {
        for &z in &[0.1, 1.5, 3.3, 75.3123456789, 123.456, 1e7 + 0.1] {
            let (hi, lo) = exact_square(z);
            assert_eq!(hi, z * z);
            assert_eq!(lo, z.mul_add(z, -hi), "z = {z}");
        }
    }

    #[test]
    fn a_nan_makes_the_maximum_nan() {
        assert_eq!(super::max_or_nan([1.0, 3.0, 2.0]), 3.0);
        assert_eq!(super::max_or_nan([]), 0.0);
        assert!(super::max_or_nan([1.0, f64::NAN, 2.0]).is_nan());
        assert!(super::max_or_nan([f64::NAN]).is_nan());
    }
}
