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

/// ẏ and ÿ of the flow ẏ = F(y) at y: ÿ = J·F by a central difference along F, of time
/// step [`FLOW_STEP`]. Exact to (ω·FLOW_STEP)² ≈ 3e-8 for the shaft mode (ω ≈ 160 rad/s); the
/// rounding error is ≈ 1e-16·|F|/FLOW_STEP.
pub fn flow_rates<const N: usize>(
    rhs: impl Fn(&nalgebra::SVector<f64, N>) -> nalgebra::SVector<f64, N>,
    y: &nalgebra::SVector<f64, N>,
) -> (nalgebra::SVector<f64, N>, nalgebra::SVector<f64, N>) {
    let f = rhs(y);
    let step = f * FLOW_STEP;
    let second = (rhs(&(y + step)) - rhs(&(y - step))) / (2.0 * FLOW_STEP);
    (f, second)
}

/// The time step of [`flow_rates`]' difference [s].
pub const FLOW_STEP: f64 = 1e-6;

/// The first and second time derivatives of outputs g(y) along the flow through y with
/// ẏ = `f` and ÿ = `f2`: central differences of g on the Taylor curve y ± τ·f + ½τ²·f2 with
/// τ = [`OUTPUT_STEP`] (the curve's τ³ error cancels in the second difference). For outputs
/// that oscillate below ≈ 1e3 rad/s: truncation ≈ (ωτ)²/12, rounding ≈ 1e-16·|g|/τ².
pub fn output_rates<const N: usize, const M: usize>(
    g: impl Fn(&nalgebra::SVector<f64, N>) -> [f64; M],
    y: &nalgebra::SVector<f64, N>,
    f: &nalgebra::SVector<f64, N>,
    f2: &nalgebra::SVector<f64, N>,
) -> [[f64; M]; 2] {
    let tau = OUTPUT_STEP;
    let curve = |s: f64| y + f * s + f2 * (0.5 * s * s);
    let (ahead, now, behind) = (g(&curve(tau)), g(y), g(&curve(-tau)));
    let first = std::array::from_fn(|i| (ahead[i] - behind[i]) / (2.0 * tau));
    let second = std::array::from_fn(|i| (ahead[i] - 2.0 * now[i] + behind[i]) / (tau * tau));
    [first, second]
}

/// The time step of [`output_rates`]' differences [s].
pub const OUTPUT_STEP: f64 = 1e-5;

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

    #[test]
    fn flow_and_output_rates_of_an_oscillator() {
        // ẏ = (y1, −ω²y0): y0 = cos ωt; g = y0² + y1 (a nonlinear output).
        let omega = 160.0;
        let rhs = |y: &nalgebra::Vector2<f64>| nalgebra::Vector2::new(y[1], -omega * omega * y[0]);
        let t: f64 = 0.3;
        let y = nalgebra::Vector2::new((omega * t).cos(), -omega * (omega * t).sin());
        let (f, f2) = flow_rates(rhs, &y);
        let exact_f2 = nalgebra::Vector2::new(-omega * omega * y[0], -omega * omega * y[1]);
        assert!((f2 - exact_f2).norm() < 1e-6 * exact_f2.norm(), "{f2} vs {exact_f2}");
        let [[dg], [d2g]] = output_rates(|y| [y[0] * y[0] + y[1]], &y, &f, &f2);
        // g = cos² + y1: ġ = −ω sin 2ωt − ω² cos ωt, g̈ = −2ω² cos 2ωt + ω³ sin ωt.
        let (c, s2, c2) = ((omega * t).cos(), (2.0 * omega * t).sin(), (2.0 * omega * t).cos());
        let (s1, w2) = ((omega * t).sin(), omega * omega);
        let exact = [-omega * s2 - w2 * c, -2.0 * w2 * c2 + w2 * omega * s1];
        assert!((dg - exact[0]).abs() < 1e-6 * exact[0].abs().max(w2), "{dg} vs {}", exact[0]);
        assert!((d2g - exact[1]).abs() < 1e-6 * (w2 * omega), "{d2g} vs {}", exact[1]);
    }
}
