//! Floating-point kernels shared by the hot paths: a fast sin/cos of the rotor angle (the
//! distortion series) and an exact square by compensated arithmetic (the Fresnel phase).

const MASK_32_BITS: u64 = !((1u64 << 21) - 1);
const PI_2_PART1: f64 = f64::from_bits(std::f64::consts::FRAC_PI_2.to_bits() & MASK_32_BITS);
const PI_2_TAIL: f64 = std::f64::consts::FRAC_PI_2 - PI_2_PART1; // exact
const PI_2_PART2: f64 = f64::from_bits(PI_2_TAIL.to_bits() & MASK_32_BITS);
/// What f64's π/2 misses of π/2: cos(FRAC_PI_2) rounded (checked by a test).
const PI_2_MISSING: f64 = 6.123233995736766e-17;
const PI_2_PART3: f64 = (PI_2_TAIL - PI_2_PART2) + PI_2_MISSING;

/// Table steps per quarter period: the table holds sin and cos of j·π/256.
const STEPS_PER_QUADRANT: usize = 128;
const TABLE_LEN: usize = 4 * STEPS_PER_QUADRANT;
/// Largest |θ| the table reduction handles: k·(π/256 part) is exact for |k| < 2^21 (a stop
/// turns the rotor some 1 100 rad; beyond this, libm).
const REDUCIBLE: f64 = 2.5e4;

/// sin r and cos r − 1 for |r| ≤ π/4 (Taylor to r¹⁷ and r¹⁶: truncation below 1e-17), for
/// building the table.
fn sin_cos_minus_one_quarter(r: f64) -> (f64, f64) {
    let r2 = r * r;
    let sin_r = r
        * (1.0
            + r2 * (-1.0 / 6.0
                + r2 * (1.0 / 120.0
                    + r2 * (-1.0 / 5040.0
                        + r2 * (1.0 / 362880.0
                            + r2 * (-1.0 / 39916800.0
                                + r2 * (1.0 / 6227020800.0
                                    + r2 * (-1.0 / 1307674368000.0 + r2 * (1.0 / 355687428096000.0)))))))));
    let cos_minus_one = r2
        * (-0.5
            + r2 * (1.0 / 24.0
                + r2 * (-1.0 / 720.0
                    + r2 * (1.0 / 40320.0
                        + r2 * (-1.0 / 3628800.0
                            + r2 * (1.0 / 479001600.0
                                + r2 * (-1.0 / 87178291200.0 + r2 * (1.0 / 20922789888000.0))))))));
    (sin_r, cos_minus_one)
}

/// [sin, cos] of j·π/256, j = 0 … 511, to about half an ulp: the angle's offset from its
/// quadrant, m·π/256 with |m| ≤ 64, as a double-double from the three parts of π/2.
fn table() -> &'static [[f64; 2]; TABLE_LEN] {
    static TABLE: std::sync::OnceLock<[[f64; 2]; TABLE_LEN]> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let mut table = [[0.0; 2]; TABLE_LEN];
        for (j, entry) in table.iter_mut().enumerate() {
            let quadrant = (j + STEPS_PER_QUADRANT / 2) / STEPS_PER_QUADRANT;
            let m = j as f64 - (quadrant * STEPS_PER_QUADRANT) as f64;
            let scale = 1.0 / STEPS_PER_QUADRANT as f64;
            let (a, b) = (m * PI_2_PART1 * scale, m * PI_2_PART2 * scale); // both exact
            let hi = a + b;
            let lo = (a - hi) + b + m * PI_2_PART3 * scale;
            let (sin_hi, cos_hi_minus_one) = sin_cos_minus_one_quarter(hi);
            let cos_hi = 1.0 + cos_hi_minus_one;
            let (sin_r, cos_r) = (sin_hi + lo * cos_hi, cos_hi - lo * sin_hi);
            *entry = match quadrant % 4 {
                0 => [sin_r, cos_r],
                1 => [cos_r, -sin_r],
                2 => [-sin_r, -cos_r],
                _ => [-cos_r, sin_r],
            };
        }
        table
    })
}

/// sin θ and cos θ for the rotor angle (|θ| up to 2.5e4 rad; libm beyond), to within an ulp
/// or two: θ = k·π/256 + r with π/256 split in three (Cody–Waite; the first two parts carry 32
/// significant bits so that k·part is exact), sin and cos of k·π/256 from a table and short
/// Taylor polynomials on |r| ≤ π/512 (truncation below 1e-20), then the angle-addition
/// formulas. The right-hand side's latency is this function's: a few dependent operations
/// instead of the seventeenth-degree polynomials of a quarter-period reduction.
#[inline]
pub fn sin_cos(theta: f64) -> (f64, f64) {
    use std::f64::consts::FRAC_2_PI;
    let reducible = theta.abs() < REDUCIBLE; // false for NaN and infinities too
    if !reducible {
        return theta.sin_cos();
    }
    let table = table();
    let steps = STEPS_PER_QUADRANT as f64;
    // Round to the nearest integer by adding and removing 1.5·2^52 (exact for |x| < 2^51):
    // `f64::round` is a library call on baseline x86-64.
    const ROUNDER: f64 = 6_755_399_441_055_744.0;
    let k = (theta * (FRAC_2_PI * steps) + ROUNDER) - ROUNDER;
    let scale = 1.0 / steps; // a power of two: the parts stay exact
    let r = ((theta - k * (PI_2_PART1 * scale)) - k * (PI_2_PART2 * scale)) - k * (PI_2_PART3 * scale);
    let r2 = r * r;
    let sin_r = r + r * r2 * (-1.0 / 6.0 + r2 * (1.0 / 120.0 - r2 * (1.0 / 5040.0)));
    let cos_r_minus_one = r2 * (-0.5 + r2 * (1.0 / 24.0 - r2 * (1.0 / 720.0)));
    let [sin_k, cos_k] = table[((k as i64) as usize) & (TABLE_LEN - 1)];
    (sin_k + (sin_k * cos_r_minus_one + cos_k * sin_r), cos_k + (cos_k * cos_r_minus_one - sin_k * sin_r))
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
        // Across the reduction's limit and at the table's own angles.
        for theta in [-2.49e4, 2.49e4, 0.5 * std::f64::consts::PI, std::f64::consts::PI, 1e-300, 0.0] {
            let ((s, c), (ls, lc)) = (sin_cos(theta), theta.sin_cos());
            assert!((s - ls).abs() < 2e-16 * theta.abs().max(1.0) && (c - lc).abs() < 2e-16 * theta.abs().max(1.0));
        }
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
}
