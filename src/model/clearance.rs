//! The backlash nonlinearity g(δ), h(δ): exact (Eqs 29–32) and tanh-smoothed (Eqs 33, 34).

/// Contact side of δ against a clearance ±b: −1 (δ < −b), 0 (|δ| ≤ b), +1 (δ > b).
#[inline]
pub fn contact_side(delta: f64, b: f64) -> i8 {
    if delta > b {
        1
    } else if delta < -b {
        -1
    } else {
        0
    }
}

/// Exact g and h in a known contact regime. The regime, not the sign of δ − b, decides: at
/// |δ| = b exactly the compact forms give g = ½, and the regime's own value is the right one.
#[inline]
pub fn exact_gh(contact: i8, delta: f64, b: f64) -> (f64, f64) {
    match contact {
        1 => (1.0, delta - b),
        -1 => (1.0, delta + b),
        _ => (0.0, 0.0),
    }
}

/// Exact g and h from δ alone (the regime found from δ itself).
#[inline]
pub fn exact_gh_of(delta: f64, b: f64) -> (f64, f64) {
    exact_gh(contact_side(delta, b), delta, b)
}

/// Method A: g1(δ), h1(δ) with regularizing factor s (Eqs 33, 34).
#[inline]
pub fn tanh_gh(delta: f64, b: f64, s: f64) -> (f64, f64) {
    let t_minus = (s * (delta - b)).tanh();
    let t_plus = (s * (delta + b)).tanh();
    let t_mid = (s * delta).tanh();
    let g = 0.5 + t_minus * (1.0 + t_mid) / 4.0 - t_plus * (1.0 - t_mid) / 4.0;
    let h = delta + (delta - b) * t_minus / 2.0 - (delta + b) * t_plus / 2.0;
    (g, h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_matches_the_piecewise_definition() {
        let b = 7e-3;
        assert_eq!(exact_gh_of(0.0, b), (0.0, 0.0));
        assert_eq!(exact_gh_of(b, b), (0.0, 0.0));
        let (g, h) = exact_gh_of(2.0 * b, b);
        assert_eq!((g, h), (1.0, b));
        let (g, h) = exact_gh_of(-3.0 * b, b);
        assert_eq!(g, 1.0);
        assert!((h + 2.0 * b).abs() < 1e-17);
    }

    #[test]
    fn tanh_tends_to_exact_away_from_the_edges() {
        let b = 7e-3;
        for &delta in &[-0.05, -0.02, -0.0071 - 1e-4, 0.0, 0.003, 0.0071 + 1e-4, 0.03] {
            let (ge, he) = exact_gh_of(delta, b);
            let (gt, ht) = tanh_gh(delta, b, 1e6);
            assert!((ge - gt).abs() < 1e-12, "g at {delta}: {ge} vs {gt}");
            assert!((he - ht).abs() < 1e-12, "h at {delta}: {he} vs {ht}");
        }
        // s·b ≈ 0.7 for s = 100: the smoothing is wider than the clearance (docs/model.md §2).
        // At the edge δ = b the exact h is 0; s = 100 still carries 11 % of b there.
        let (_, h_edge) = tanh_gh(b, b, 100.0);
        assert!(h_edge > 0.1 * b, "h1(b) = {h_edge}");
        assert!(tanh_gh(b, b, 1e6).1.abs() < 1e-6 * b);
    }

    #[test]
    fn tanh_slope_stays_bounded() {
        // docs/model.md §2: h1' stays within ≈ [0, 1.2], so large s is steep, not stiff. Measured: the
        // u·sech²(u) overshoot of each edge term dips it to ≈ −0.07 for any s, not below.
        let b = 7e-3;
        for &s in &[100.0, 1e4, 1e6] {
            let mut d = -3.0 * b;
            while d < 3.0 * b {
                let eps = 1e-3 / s;
                let slope = (tanh_gh(d + eps, b, s).1 - tanh_gh(d - eps, b, s).1) / (2.0 * eps);
                assert!((-0.1..=1.25).contains(&slope), "h1'({d}) = {slope} at s = {s}");
                d += b / 997.0;
            }
        }
    }
}
