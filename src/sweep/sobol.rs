//! Saltelli's sampling scheme on a scrambled Sobol sequence: the rows of `design = "sobol"`.
//!
//! N base points (N a power of 2) of a 2D-dimensional Sobol sequence, each coordinate
//! Owen-scrambled with a scramble drawn from the seed; A is a point's first D coordinates, B
//! its last D. Per base point j the rows are, in SALib's layout (docs/model.md §8c):
//! A_j, AB_j^1 … AB_j^D, [BA_j^1 … BA_j^D with second order], B_j, where AB^i is A with its
//! column i taken from B and BA^i is B with its column i taken from A. The sequence is
//! Joe–Kuo's (the direction numbers of `sobol_burley`); a scramble keeps the points a digital
//! net, so the first 2^m of them put one point in each of 2^m equal strata of every coordinate.

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sobol_burley::parts::{owen_scramble_rev, sobol_rev};
use sobol_burley::NUM_DIMENSIONS;

/// The longest sequence of the direction numbers (2^16 points).
pub const MAX_BASE: usize = 1 << 16;

/// Most parameters with a range: the sequence has 2·D dimensions.
pub const MAX_PARAMETERS: usize = NUM_DIMENSIONS as usize / 2;

/// What a Sobol design is besides its rows: the sensitivity analysis reads its rows with it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Layout {
    /// N, the base points.
    pub base: usize,
    pub second_order: bool,
    pub seed: u64,
    /// The parameters with a distribution, in the design's column order (D of them).
    pub parameters: Vec<String>,
}

impl Layout {
    /// D + 2 rows per base point, 2·D + 2 with second order.
    pub fn rows_per_base_point(&self) -> usize {
        let d = self.parameters.len();
        if self.second_order {
            2 * d + 2
        } else {
            d + 2
        }
    }

    /// N · (D + 2) or N · (2·D + 2).
    pub fn rows(&self) -> usize {
        self.base * self.rows_per_base_point()
    }
}

/// Checks `base` and the number of parameters `d` before any row is made.
pub fn check(base: i64, d: usize) -> Result<(), String> {
    if base < 1 || base > MAX_BASE as i64 || (base as u64).count_ones() != 1 {
        return Err(format!("base = {base}: expected a power of 2 from 1 to {MAX_BASE} (2^16)"));
    }
    if d == 0 {
        return Err(
            "a Sobol design needs at least one parameter with a distribution ({ min, max } or { mean, sd })".into()
        );
    }
    if d > MAX_PARAMETERS {
        return Err(format!("{d} parameters with a distribution: the sequence has room for {MAX_PARAMETERS}"));
    }
    Ok(())
}

/// The Saltelli rows of `layout`'s D parameters as points of the open unit cube (0, 1)^D, in
/// SALib's order; the caller maps each coordinate to its parameter's distribution.
pub fn unit_rows(base: usize, d: usize, seed: u64, second_order: bool) -> Vec<Vec<f64>> {
    // One scramble per dimension, from the seed's stream (well randomized, as an Owen
    // scramble of the reversed digits needs).
    let mut stream = ChaCha8Rng::seed_from_u64(seed);
    let scrambles: Vec<u32> = (0..2 * d).map(|_| stream.next_u32()).collect();
    let per_point = if second_order { 2 * d + 2 } else { d + 2 };
    let mut rows = Vec::with_capacity(base * per_point);
    for j in 0..base as u32 {
        let point: Vec<f64> = scrambles
            .iter()
            .enumerate()
            .map(|(dimension, &scramble)| {
                let digits = owen_scramble_rev(sobol_rev(j.reverse_bits(), dimension as u32), scramble).reverse_bits();
                // The middle of the digits' cell: never 0 or 1, so a normal's quantile is finite.
                (f64::from(digits) + 0.5) / 4_294_967_296.0
            })
            .collect();
        let (a, b) = point.split_at(d);
        rows.push(a.to_vec());
        rows.extend((0..d).map(|i| with_column(a, b, i)));
        if second_order {
            rows.extend((0..d).map(|i| with_column(b, a, i)));
        }
        rows.push(b.to_vec());
    }
    rows
}

/// `to` with its column `i` taken from `from`.
fn with_column(to: &[f64], from: &[f64], i: usize) -> Vec<f64> {
    let mut row = to.to_vec();
    row[i] = from[i];
    row
}

/// The standard normal quantile Φ⁻¹(p) for 0 < p < 1: Acklam's rational approximation
/// (relative error < 1.2e-9), a fixed formula so that a seed gives the same rows everywhere.
pub fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.383_577_518_672_69e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] =
        [-5.447609879822406e1, 1.615858368580409e2, -1.556989798598866e2, 6.680131188771972e1, -1.328068155288572e1];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [7.784695709041462e-3, 3.224671290700398e-1, 2.445134137142996, 3.754408661907416];
    const LOW: f64 = 0.02425;
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < LOW {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - LOW {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_follow_salibs_layout() {
        let (base, d) = (8, 3);
        for second_order in [false, true] {
            let rows = unit_rows(base, d, 5, second_order);
            let per_point = if second_order { 2 * d + 2 } else { d + 2 };
            assert_eq!(rows.len(), base * per_point);
            for block in rows.chunks(per_point) {
                let (a, b) = (&block[0], &block[per_point - 1]);
                for i in 0..d {
                    assert_eq!(block[1 + i], with_column(a, b, i), "AB^{i}");
                    if second_order {
                        assert_eq!(block[1 + d + i], with_column(b, a, i), "BA^{i}");
                    }
                }
                assert!(a.iter().zip(b).all(|(x, y)| x != y), "A and B share a coordinate");
            }
        }
    }

    #[test]
    fn the_base_points_are_a_scrambled_net() {
        // 2^m points: one in each of 2^m strata of every coordinate, and the first two
        // dimensions a (0, m, 2)-net (one point in each 2^k × 2^(m−k) box).
        let (m, d) = (10, 4);
        let n = 1usize << m;
        let points: Vec<Vec<f64>> = unit_rows(n, d, 77, false)
            .chunks(d + 2)
            .map(|block| block[0].iter().chain(&block[d + 1]).copied().collect())
            .collect();
        for dimension in 0..2 * d {
            let mut strata: Vec<usize> = points.iter().map(|p| (p[dimension] * n as f64) as usize).collect();
            strata.sort_unstable();
            assert_eq!(strata, (0..n).collect::<Vec<_>>(), "dimension {dimension}");
        }
        for k in 0..=m {
            let mut boxes: Vec<usize> = points
                .iter()
                .map(|p| ((p[0] * (1 << k) as f64) as usize) << (m - k) | (p[1] * (1 << (m - k)) as f64) as usize)
                .collect();
            boxes.sort_unstable();
            assert_eq!(boxes, (0..n).collect::<Vec<_>>(), "boxes 2^{k} × 2^{}", m - k);
        }
        // Another seed scrambles differently; the same seed gives the same points.
        assert_ne!(unit_rows(4, d, 78, false), unit_rows(4, d, 77, false));
        assert_eq!(unit_rows(4, d, 77, false), unit_rows(4, d, 77, false));
    }

    #[test]
    fn the_normal_quantile_inverts_the_cdf() {
        // Φ(1) = 0.8413447460685429, Φ(−3) = 0.0013498980316301, Φ(0.5) = 0.6914624612740131.
        for (p, x) in [(0.8413447460685429, 1.0), (0.0013498980316301, -3.0), (0.6914624612740131, 0.5), (0.5, 0.0)] {
            assert!((normal_quantile(p) - x).abs() < 1e-8, "Φ⁻¹({p}) = {} not {x}", normal_quantile(p));
            assert!((normal_quantile(1.0 - p) + x).abs() < 1e-8, "Φ⁻¹(1 − {p})");
        }
    }

    #[test]
    fn bad_bases_and_parameter_counts_are_named() {
        assert!(check(12, 2).unwrap_err().contains("base = 12"));
        assert!(check(0, 2).unwrap_err().contains("base = 0"));
        assert!(check(1 << 17, 2).unwrap_err().contains("2^16"));
        assert!(check(8, 0).unwrap_err().contains("at least one"));
        assert!(check(8, 129).unwrap_err().contains("room for 128"));
        assert!(check(1, 1).is_ok() && check(1 << 16, 128).is_ok());
    }
}
