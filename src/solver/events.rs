//! Event location on the dense output of one accepted step.
//!
//! An event function must stay ≥ 0; the event is the first point where it goes strictly
//! negative. For a function affine in the state, its dense output is a polynomial in θ ∈ [0, 1]
//! and the search is exact: the polynomial's Bernstein coefficients bound it on an interval
//! (convex-hull property), so an interval whose coefficients are all ≥ 0 holds no event, and
//! bisecting the others finds the earliest negative excursion however short — a touch-and-go
//! (two crossings inside one step, with equal signs at both ends) cannot be stepped over.
//! A tangency that never goes negative is, correctly, no event.

use super::MAX_DEGREE;

/// Depth at which subdivision stops: an interval of 2^-40 of a step (≈ 1e-15 s for a 1 ms step).
const MAX_DEPTH: u32 = 40;

const fn binomial(n: usize, k: usize) -> f64 {
    let mut c = 1.0;
    let mut i = 0;
    while i < k {
        c = c * (n - i) as f64 / (i + 1) as f64;
        i += 1;
    }
    c
}

/// BASIS_CHANGE[n][k][j] = C(k, j) / C(n, j): power to Bernstein coefficients of degree n.
const BASIS_CHANGE: [[[f64; MAX_DEGREE + 1]; MAX_DEGREE + 1]; MAX_DEGREE + 1] = {
    let mut table = [[[0.0; MAX_DEGREE + 1]; MAX_DEGREE + 1]; MAX_DEGREE + 1];
    let mut n = 0;
    while n <= MAX_DEGREE {
        let mut k = 0;
        while k <= n {
            let mut j = 0;
            while j <= k {
                table[n][k][j] = binomial(k, j) / binomial(n, j);
                j += 1;
            }
            k += 1;
        }
        n += 1;
    }
    table
};

/// Bernstein coefficients on [0, 1] of the polynomial Σ a_j θ^j of the given degree.
pub fn bernstein(power: &[f64; MAX_DEGREE + 1], degree: usize) -> [f64; MAX_DEGREE + 1] {
    let mut b = [0.0; MAX_DEGREE + 1];
    for (k, bk) in b.iter_mut().enumerate().take(degree + 1) {
        *bk = (0..=k).map(|j| BASIS_CHANGE[degree][k][j] * power[j]).sum();
    }
    b
}

/// Splits Bernstein coefficients at the midpoint (de Casteljau).
fn split_half(b: &[f64; MAX_DEGREE + 1], degree: usize) -> ([f64; MAX_DEGREE + 1], [f64; MAX_DEGREE + 1]) {
    let mut work = *b;
    let mut left = [0.0; MAX_DEGREE + 1];
    let mut right = [0.0; MAX_DEGREE + 1];
    left[0] = work[0];
    right[degree] = work[degree];
    for level in 1..=degree {
        for i in 0..=degree - level {
            work[i] = 0.5 * (work[i] + work[i + 1]);
        }
        left[level] = work[0];
        right[degree - level] = work[degree - level];
    }
    (left, right)
}

fn sign_changes(b: &[f64]) -> usize {
    let mut changes = 0;
    let mut last = 0.0f64;
    for &v in b {
        if v != 0.0 {
            if last != 0.0 && (v < 0.0) != (last < 0.0) {
                changes += 1;
            }
            last = v;
        }
    }
    changes
}

fn earliest_in(b: &[f64; MAX_DEGREE + 1], degree: usize, lo: f64, hi: f64, depth: u32) -> Option<(f64, f64)> {
    let coefs = &b[..=degree];
    if coefs.iter().all(|&v| v >= 0.0) {
        return None;
    }
    if coefs[0] < 0.0 {
        return Some((lo, lo));
    }
    if coefs[degree] < 0.0 && sign_changes(coefs) == 1 {
        return Some((lo, hi));
    }
    let mid = 0.5 * (lo + hi);
    let (left, right) = split_half(b, degree);
    if depth >= MAX_DEPTH {
        // Below resolution: an excursion exists only if the curve itself is seen negative.
        return if left[degree] < 0.0 {
            Some((lo, mid))
        } else if coefs[degree] < 0.0 {
            Some((mid, hi))
        } else {
            None
        };
    }
    earliest_in(&left, degree, lo, mid, depth + 1).or_else(|| earliest_in(&right, degree, mid, hi, depth + 1))
}

/// The earliest sub-interval [lo, hi] ⊂ [0, 1] with p(lo) ≥ 0 > p(hi) bracketing the first
/// point where the polynomial goes negative, or `None` if it stays ≥ 0 on [0, 1].
/// `lo == hi == 0` means it is already negative at the start.
pub fn first_negative_polynomial(power: &[f64; MAX_DEGREE + 1], degree: usize) -> Option<(f64, f64)> {
    // Most steps are far from any boundary: p(θ) ≥ a0 − Σ|a_j| on [0, 1] settles them cheaply.
    let spread: f64 = power[1..=degree].iter().map(|a| a.abs()).sum();
    if power[0] - spread >= 0.0 {
        return None;
    }
    earliest_in(&bernstein(power, degree), degree, 0.0, 1.0, 0)
}

/// For an event function that is not affine in the state: samples it at `samples` equal
/// sub-intervals and brackets the first negative sample. Excursions shorter than a
/// sub-interval can be missed; only the tanh model's stick/slip events use this.
pub fn first_negative_sampled(g: impl Fn(f64) -> f64, samples: usize) -> Option<(f64, f64)> {
    if g(0.0) < 0.0 {
        return Some((0.0, 0.0));
    }
    let mut lo = 0.0;
    for i in 1..=samples {
        let theta = i as f64 / samples as f64;
        if g(theta) < 0.0 {
            return Some((lo, theta));
        }
        lo = theta;
    }
    None
}

/// Narrows a bracket with g(lo) ≥ 0 > g(hi) by bisection to adjacent floating-point numbers
/// and returns the point just past the crossing, where g < 0 (so the located state is on the
/// far side of the boundary by no more than rounding).
pub fn locate_crossing(g: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    if lo >= hi {
        return hi;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if g(mid) < 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly(coefs: &[f64]) -> ([f64; MAX_DEGREE + 1], usize) {
        let mut p = [0.0; MAX_DEGREE + 1];
        p[..coefs.len()].copy_from_slice(coefs);
        (p, coefs.len() - 1)
    }

    fn eval(p: &[f64; MAX_DEGREE + 1], degree: usize, x: f64) -> f64 {
        (0..=degree).rev().fold(0.0, |acc, j| acc * x + p[j])
    }

    #[test]
    fn bernstein_reproduces_end_values() {
        let (p, d) = poly(&[0.3, -1.0, 2.0, 0.5, -0.25]);
        let b = bernstein(&p, d);
        assert!((b[0] - eval(&p, d, 0.0)).abs() < 1e-15);
        assert!((b[d] - eval(&p, d, 1.0)).abs() < 1e-15);
    }

    #[test]
    fn finds_a_touch_and_go_with_equal_end_signs() {
        // g(θ) = (θ − 0.5)² − 1e-6: positive at both ends, negative for |θ − 0.5| < 1e-3.
        let (p, d) = poly(&[0.25 - 1e-6, -1.0, 1.0]);
        let (lo, hi) = first_negative_polynomial(&p, d).expect("excursion found");
        let theta = locate_crossing(|x| eval(&p, d, x), lo, hi);
        assert!((theta - 0.499).abs() < 1e-12, "θ = {theta}");
    }

    #[test]
    fn tangency_is_no_event() {
        let (p, d) = poly(&[0.25, -1.0, 1.0]); // (θ − 0.5)² ≥ 0, touching zero
        assert_eq!(first_negative_polynomial(&p, d), None);
    }

    #[test]
    fn earliest_of_several_crossings() {
        // Roots at 0.2, 0.4, 0.7: negative on (0.2, 0.4) first.
        let (p, d) = poly(&[-0.056, 0.5, -1.3, 1.0]);
        let p = p.map(|v| -v);
        let (lo, hi) = first_negative_polynomial(&p, d).unwrap();
        let theta = locate_crossing(|x| eval(&p, d, x), lo, hi);
        assert!((theta - 0.2).abs() < 1e-13, "θ = {theta}");
    }

    #[test]
    fn sampled_fallback_brackets() {
        let (lo, hi) = first_negative_sampled(|x| 0.3 - x, 16).unwrap();
        assert!(lo <= 0.3 && hi > 0.3);
    }
}
