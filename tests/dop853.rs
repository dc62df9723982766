//! DOP853 through its public interface: convergence orders of the step and of the dense output,
//! the error estimate, and adaptive integration against Dopri5 (the tableau's order conditions,
//! which need its private coefficients, are tested in src/solver/dop853.rs).

use brake_corner::solver::dop853::Dop853;
use brake_corner::solver::dopri5::Dopri5;
use brake_corner::solver::{Control, Integrator, Method, Stats, Tolerances};
use nalgebra::{SVector, Vector1, Vector4};

// ---- Test problems ----------------------------------------------------------------------

const ECC: f64 = 0.5;

/// Two-body problem, μ = 1, state (x, y, vx, vy).
fn kepler(_t: f64, u: &Vector4<f64>) -> Vector4<f64> {
    let r2 = u[0] * u[0] + u[1] * u[1];
    let r3 = r2 * r2.sqrt();
    Vector4::new(u[2], u[3], -u[0] / r3, -u[1] / r3)
}

/// The orbit of semi-major axis 1 and eccentricity ECC through the pericentre at t = 0
/// (period 2π), from Kepler's equation M = E − e sin E.
fn kepler_exact(t: f64) -> Vector4<f64> {
    let mut e_anom = t;
    for _ in 0..50 {
        let step = (e_anom - ECC * e_anom.sin() - t) / (1.0 - ECC * e_anom.cos());
        e_anom -= step;
        if step.abs() < 1e-16 {
            break;
        }
    }
    let (s, c) = e_anom.sin_cos();
    let root = (1.0 - ECC * ECC).sqrt();
    let rate = 1.0 / (1.0 - ECC * c);
    Vector4::new(c - ECC, root * s, -s * rate, root * c * rate)
}

/// y' = y·cos t, y = exp(sin t): smooth, non-autonomous, nonlinear in t.
fn exp_sin(t: f64, y: &Vector1<f64>) -> Vector1<f64> {
    y * t.cos()
}

fn exp_sin_exact(t: f64) -> Vector1<f64> {
    Vector1::new(t.sin().exp())
}

fn unit_tol<const N: usize>() -> Tolerances<N> {
    Tolerances { rtol: 0.0, atol: SVector::repeat(1.0) }
}

/// n fixed steps over [0, t_end] (step control bypassed); the error at t_end.
fn fixed_step_error<const N: usize>(
    mut f: fn(f64, &SVector<f64, N>) -> SVector<f64, N>,
    exact: fn(f64) -> SVector<f64, N>,
    t_end: f64,
    n: usize,
) -> f64 {
    let mut method = Dop853::<N>::default();
    let h = t_end / n as f64;
    let mut y = exact(0.0);
    let mut fy = f(0.0, &y);
    for i in 0..n {
        let a = method.attempt(&mut f, i as f64 * h, &y, &fy, h, &unit_tol());
        y = a.y1;
        fy = a.f1;
    }
    (y - exact(t_end)).norm()
}

/// Observed orders log2(e(n)/e(2n)) along a sequence of step counts, printed.
fn observed_orders(name: &str, errors: &[(usize, f64)]) -> Vec<f64> {
    let mut orders = Vec::new();
    for pair in errors.windows(2) {
        let p = (pair[0].1 / pair[1].1).log2();
        println!(
            "{name}: {} → {} steps, error {:.3e} → {:.3e}, observed order {p:.2}",
            pair[0].0, pair[1].0, pair[0].1, pair[1].1
        );
        orders.push(p);
    }
    orders
}

#[test]
fn global_error_is_of_order_8() {
    // y' = y cos t on [0, 4]: 8, 16, 32 steps (64 steps reach round-off).
    let errors: Vec<_> = [8, 16, 32].iter().map(|&n| (n, fixed_step_error(exp_sin, exp_sin_exact, 4.0, n))).collect();
    for p in observed_orders("y' = y cos t, t ≤ 4", &errors) {
        assert!((7.5..=8.7).contains(&p), "observed order {p:.2}");
    }
    // Kepler, e = 0.5, one period: with uniform steps the pericentre passage keeps 70 → 140
    // pre-asymptotic (≈ 7.1); 140 → 280 is asymptotic, 560 would be round-off.
    let period = 2.0 * std::f64::consts::PI;
    let errors: Vec<_> =
        [70, 140, 280].iter().map(|&n| (n, fixed_step_error(kepler, kepler_exact, period, n))).collect();
    let orders = observed_orders("Kepler e = 0.5, one period", &errors);
    let p = orders[orders.len() - 1];
    assert!((7.5..=8.7).contains(&p), "observed order {p:.2}");
}

#[test]
fn fsal_stage_and_dense_end_conditions() {
    let mut m = Dop853::<4>::default();
    let mut f = kepler;
    let (t0, h) = (1.0, 0.3);
    let y0 = kepler_exact(t0);
    let f0 = kepler(t0, &y0);
    let a = m.attempt(&mut f, t0, &y0, &f0, h, &unit_tol());
    assert_eq!(a.f1, kepler(t0 + h, &a.y1));
    let d = m.dense(&mut f, t0, &y0, h, &a);
    assert_eq!(d.degree, 7);
    assert!((d.at_theta(0.0) - y0).norm() < 1e-15);
    assert!((d.at_theta(1.0) - a.y1).norm() < 1e-14);
    // Hermite ends: dy/dθ = h f at both ends.
    assert!((d.coef[1] - f0 * h).norm() < 1e-14);
    let mut slope1 = Vector4::zeros();
    for j in 1..=d.degree {
        slope1 += d.coef[j] * j as f64;
    }
    assert!((slope1 - a.f1 * h).norm() < 1e-13);
}

/// One step of size h from the exact state at t0 = 0.7: (error at the end, dense-output
/// errors at each θ, error estimate with unit scale).
fn local_errors<const N: usize>(
    mut f: fn(f64, &SVector<f64, N>) -> SVector<f64, N>,
    exact: fn(f64) -> SVector<f64, N>,
    h: f64,
    thetas: &[f64],
) -> (f64, Vec<f64>, f64) {
    let mut m = Dop853::<N>::default();
    let t0 = 0.7;
    let y0 = exact(t0);
    let f0 = f(t0, &y0);
    let a = m.attempt(&mut f, t0, &y0, &f0, h, &unit_tol());
    let d = m.dense(&mut f, t0, &y0, h, &a);
    let dense = thetas.iter().map(|&s| (d.at_theta(s) - exact(t0 + s * h)).norm()).collect();
    ((a.y1 - exact(t0 + h)).norm(), dense, a.error)
}

/// Order 7 of the dense output means a local error O(h^8) at fixed θ (ratio ≈ 2^8 as h
/// halves; the step's end is O(h^9)).
fn check_dense_order<const N: usize>(
    name: &str,
    f: fn(f64, &SVector<f64, N>) -> SVector<f64, N>,
    exact: fn(f64) -> SVector<f64, N>,
    h: f64,
) {
    let thetas = [0.37, 0.81];
    let (_, big, _) = local_errors(f, exact, h, &thetas);
    let (_, small, _) = local_errors(f, exact, h / 2.0, &thetas);
    for i in 0..thetas.len() {
        let p = (big[i] / small[i]).log2();
        println!(
            "{name}, dense θ = {}: local error {:.3e} (h = {h}) → {:.3e} (h = {}), exponent {p:.2} (order {:.2})",
            thetas[i],
            big[i],
            small[i],
            h / 2.0,
            p - 1.0
        );
        assert!((7.5..=8.7).contains(&p), "{name}: dense local error exponent {p:.2} at θ = {}", thetas[i]);
    }
}

#[test]
fn dense_output_is_of_order_7() {
    // The smallest h whose halving stays above round-off; larger h are pre-asymptotic
    // (exponents ≈ 7.4–7.5 from 0.4 and 0.2).
    check_dense_order("y' = y cos t", exp_sin, exp_sin_exact, 0.2);
    check_dense_order("Kepler e = 0.5", kepler, kepler_exact, 0.1);
}

#[test]
fn error_estimate_shrinks_like_the_local_error() {
    let mut prev: Option<(f64, f64)> = None;
    for h in [0.4, 0.2, 0.1, 0.05] {
        let (local, _, est) = local_errors(kepler, kepler_exact, h, &[]);
        print!("Kepler, h = {h}: local error {local:.3e}, estimate {est:.3e}");
        // The estimate bounds the true local error of the 8th-order result.
        assert!(est > local, "estimate {est:e} below the local error {local:e} at h = {h}");
        if let Some((l0, e0)) = prev {
            let p_local = (l0 / local).log2();
            let p_est = (e0 / est).log2();
            print!(", local exponent {p_local:.2}, estimate exponent {p_est:.2}");
            // Local error O(h^9); the estimate |h|·s5/√(N(s5 + 0.01 s3)) → O(h^8) for small
            // h (O(h^6) while s5 still dominates).
            assert!((8.0..=10.0).contains(&p_local), "local error exponent {p_local:.2}");
            assert!((7.0..=8.7).contains(&p_est), "estimate exponent {p_est:.2}");
        }
        println!();
        prev = Some((local, est));
    }
}

/// Adaptive integration over one period with `M`, landing on t = 2π; (relative error, stats,
/// right-hand side calls counted by the closure).
fn adaptive<M: Method<4>>(rtol: f64) -> (f64, Stats, u64) {
    let period = 2.0 * std::f64::consts::PI;
    let mut calls = 0u64;
    let mut f = |t: f64, u: &Vector4<f64>| {
        calls += 1;
        kepler(t, u)
    };
    let tol = Tolerances { rtol, atol: Vector4::repeat(rtol * 1e-2) };
    let mut integ = Integrator::<M, 4>::new(&mut f, 0.0, kepler_exact(0.0), None, tol, Control::default());
    while period - integ.t() > 1e-12 {
        integ.limit_next_step(period - integ.t());
        integ.step(&mut f).expect("integration failed");
    }
    let exact = kepler_exact(period);
    let rel = (integ.y() - exact).norm() / exact.norm();
    let stats = integ.stats();
    (rel, stats, calls)
}

#[test]
fn integrator_reaches_tight_tolerance_with_few_steps() {
    let rtol = 1e-10;
    let (rel8, s8, calls8) = adaptive::<Dop853<4>>(rtol);
    let (rel5, s5, calls5) = adaptive::<Dopri5<4>>(rtol);
    println!(
        "rtol {rtol:e}, Kepler e = 0.5, one period:\n  {}: rel. error {rel8:.2e}, {} accepted, \
         {} rejected, {} RHS counted by the integrator, {calls8} RHS made (3 per accepted step \
         for dense output)\n  {}: rel. error {rel5:.2e}, {} accepted, {} rejected, {} RHS counted, \
         {calls5} RHS made",
        <Dop853<4> as Method<4>>::NAME,
        s8.accepted,
        s8.rejected,
        s8.rhs_evals,
        <Dopri5<4> as Method<4>>::NAME,
        s5.accepted,
        s5.rejected,
        s5.rhs_evals,
    );
    assert!(rel8 < 1e-8, "DOP853 relative error {rel8:e}");
    assert_eq!(calls8, s8.rhs_evals);
    assert!(4 * s8.accepted < s5.accepted, "DOP853 {} steps vs Dopri5 {}", s8.accepted, s5.accepted);
    assert!(calls8 < calls5, "DOP853 made {calls8} RHS calls vs Dopri5 {calls5}");
}
