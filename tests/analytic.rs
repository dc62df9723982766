//! Tests of the quasi-linear closed form (docs/model.md §7): Fresnel integrals, θa1 against an
//! independent numerical solution, the envelope, and the torque peak-to-peak.

use brake_corner::analytic::{fresnel, QuasiLinear, FRESNEL_SERIES_LIMIT};
use brake_corner::model::{rpm_to_rad_s, Params};
use nalgebra::{SMatrix, SVector};
use std::f64::consts::{FRAC_PI_2, PI};
use std::sync::OnceLock;
use std::time::Instant;

/// (z, C(z), S(z)) from mpmath 1.3 at 40 digits (mp.fresnelc / mp.fresnels, normalization
/// π t²/2), each z taken as the exact binary value of the f64 literal.
// The digits are mpmath's, kept beyond f64 precision so that they can be checked against it.
#[allow(clippy::excessive_precision)]
const FRESNEL_REFERENCE: [(f64, f64, f64); 20] = [
    (1e-08, 1.000000000000000020923e-8, 5.235987755982989059422e-25),
    (0.001, 0.0009999999999997532807067, 5.235987755982066251905e-10),
    (0.1, 0.0999975326270850736009, 0.0005235895476122106866782),
    (0.5, 0.4923442258714463928788, 0.06473243285999927761148),
    (1.0, 0.7798934003768228294742, 0.4382591473903547660768),
    (1.4, 0.5430957835462564772051, 0.7135250773634121073786),
    (1.5, 0.4452611760398215350646, 0.6975049600820930130807),
    (1.6, 0.3654616834404876529604, 0.6388876835093808346222),
    (2.0, 0.4882534060753407545002, 0.3434156783636982421953),
    (2.5, 0.4574130096417770452457, 0.6191817558195929361136),
    (3.0, 0.6057207892976856295562, 0.4963129989673750360976),
    (4.0, 0.4984260330381776155307, 0.4205157542469284244453),
    (5.0, 0.5636311887040122311021, 0.4991913819171168867519),
    (7.5, 0.5160182501523363463415, 0.4607012329468306108438),
    (10.0, 0.4998986942055157236142, 0.4681699785848822404034),
    (25.25, 0.5080022316489795856514, 0.5097408264664123717462),
    (50.5, 0.4975886097332197749644, 0.5058236669122538133704),
    (75.3, 0.4994046140300726474605, 0.5041850840989358307705),
    (123.456, 0.502123513550415663402, 0.5014623467908244855363),
    (200.5, 0.5006075291332707635703, 0.4985332620782757206406),
];

#[test]
fn references_cover_the_arguments_of_the_paper_stop() {
    // q1, q2 are linear in t: their extremes over the stop are at t = 0 and at the standstill.
    let closed = paper_closed_form();
    let largest = (1..=closed.order_count())
        .flat_map(|n| [0.0, closed.stop_time()].map(|t| closed.fresnel_arguments(n, t).unwrap()))
        .fold(0.0f64, |m, (q1, q2)| m.max(q1.abs()).max(q2.abs()));
    println!("largest |Fresnel argument| over the stop: {largest:.2}");
    let referenced = FRESNEL_REFERENCE.iter().fold(0.0f64, |m, r| m.max(r.0));
    assert!(largest < referenced, "{largest} beyond the references (up to {referenced})");
}

/// Error measure of the brief: absolute, and relative where the value is small.
fn fresnel_error(got: f64, want: f64) -> f64 {
    (got - want).abs() / want.abs().min(1.0)
}

#[test]
fn fresnel_matches_high_precision_references() {
    let mut worst: f64 = 0.0;
    for &(z, c_ref, s_ref) in &FRESNEL_REFERENCE {
        for sign in [1.0, -1.0] {
            let (c, s) = fresnel(sign * z);
            let error = fresnel_error(c, sign * c_ref).max(fresnel_error(s, sign * s_ref));
            assert!(error < 1e-12, "z = {}: C = {c:e} (want {c_ref:e}), S = {s:e} (want {s_ref:e})", sign * z);
            worst = worst.max(error);
        }
    }
    println!("Fresnel: worst error against mpmath {worst:.2e}");
}

#[test]
fn fresnel_is_odd_and_tends_to_one_half() {
    for &z in &[1e-300, 0.2, 1.5, 1.7, 3.3, 42.0, 1e7, 1e20] {
        let (c, s) = fresnel(z);
        let (cm, sm) = fresnel(-z);
        assert_eq!((cm, sm), (-c, -s), "odd symmetry at z = {z}");
    }
    // Leading asymptotic term: C ≈ ½ + sin(πz²/2)/(πz), S ≈ ½ − cos(πz²/2)/(πz); the next one is
    // O(1/(π²z³)). z = 1e6 + 0.25 keeps πz²/2 exactly representable modulo 2π.
    let z = 1e6 + 0.25;
    let phase = FRAC_PI_2 * ((z * z) % 4.0);
    let (c, s) = fresnel(z);
    assert!((c - (0.5 + phase.sin() / (PI * z))).abs() < 1e-15, "C({z}) = {c}");
    assert!((s - (0.5 - phase.cos() / (PI * z))).abs() < 1e-15, "S({z}) = {s}");
    assert_eq!(fresnel(1e300), (0.5, 0.5));
    assert_eq!(fresnel(f64::INFINITY), (0.5, 0.5));
    assert_eq!(fresnel(f64::NEG_INFINITY), (-0.5, -0.5));
    assert!(fresnel(f64::NAN).0.is_nan());
}

#[test]
fn fresnel_is_continuous_across_the_series_switch() {
    let mut below = FRESNEL_SERIES_LIMIT;
    let mut above = FRESNEL_SERIES_LIMIT;
    for _ in 0..4 {
        below = below.next_down();
        above = above.next_up();
    }
    let (cb, sb) = fresnel(below);
    let (ca, sa) = fresnel(above);
    // Over 8 ulp the functions themselves change by < 2e-15.
    assert!((cb - ca).abs() < 1e-14 && (sb - sa).abs() < 1e-14, "C {cb} → {ca}, S {sb} → {sa}");
}

/// Gauss–Legendre nodes and weights on [−1, 1] by Newton's method on P_n (test-only).
fn gauss_legendre(order: usize) -> Vec<(f64, f64)> {
    (0..order)
        .map(|i| {
            let mut x = (PI * (i as f64 + 0.75) / (order as f64 + 0.5)).cos();
            let mut derivative = 0.0;
            for _ in 0..100 {
                let (mut p_prev, mut p) = (1.0, x);
                for k in 2..=order {
                    let kf = k as f64;
                    let next = ((2.0 * kf - 1.0) * x * p - (kf - 1.0) * p_prev) / kf;
                    p_prev = p;
                    p = next;
                }
                derivative = order as f64 * (x * p - p_prev) / (x * x - 1.0);
                let step = p / derivative;
                x -= step;
                if step.abs() < 1e-16 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * derivative * derivative))
        })
        .collect()
}

#[test]
fn fresnel_matches_quadrature_on_a_dense_grid() {
    // ∫ cos, sin(πt²/2) panel by panel (width 0.01, 16-point Gauss: exact to rounding here),
    // compared at every panel end from 0 to 12 — through the switch and the continued fraction.
    let rule = gauss_legendre(16);
    let width = 0.01;
    let (mut c_sum, mut s_sum) = (0.0, 0.0);
    let mut worst: f64 = 0.0;
    for panel in 0..1200 {
        let start = panel as f64 * width;
        for &(node, weight) in &rule {
            let t = start + 0.5 * width * (1.0 + node);
            let (sin, cos) = (FRAC_PI_2 * t * t).sin_cos();
            c_sum += 0.5 * width * weight * cos;
            s_sum += 0.5 * width * weight * sin;
        }
        let z = (panel + 1) as f64 * width;
        let (c, s) = fresnel(z);
        worst = worst.max(fresnel_error(c, c_sum)).max(fresnel_error(s, s_sum));
    }
    println!("Fresnel: worst error against quadrature on 0..12 {worst:.2e}");
    assert!(worst < 1e-12, "worst {worst:e}");
}

/// The forced oscillator of docs/model.md §7, built from `Params` directly (not from `QuasiLinear`):
/// I1·θ̈ + K12·θ = −μR·kp·Σn Xn·sin(−nΛt²/2 + nΩ0t + Fn).
struct ForcedOscillator {
    omega_n_sq: f64,
    force_gain: f64,
    lambda: f64,
    omega0: f64,
    orders: Vec<(f64, f64)>,
}

impl ForcedOscillator {
    fn paper() -> ForcedOscillator {
        let p = Params::paper();
        assert!(p.xp.iter().all(|&x| x == 0.0), "the calibrated set has no piston-side distortion");
        let d = p.derived();
        let lambda = (d.trf + p.td) / (d.i1 + d.i2);
        let lag = (lambda * d.i1 - d.trf) / d.k12;
        let orders = (0..p.x.len())
            .map(|i| {
                let n = (i + 1) as f64;
                (p.x[i], n * lag + p.phi[i])
            })
            .collect();
        ForcedOscillator {
            omega_n_sq: d.k12 / d.i1,
            force_gain: -p.mu * p.r_eff * d.kp / d.i1,
            lambda,
            omega0: p.omega0,
            orders,
        }
    }

    /// The forcing divided by I1.
    fn acceleration(&self, t: f64) -> f64 {
        let sum: f64 = self
            .orders
            .iter()
            .enumerate()
            .map(|(i, &(amplitude, phase))| {
                let n = (i + 1) as f64;
                amplitude * (n * (-0.5 * self.lambda * t * t + self.omega0 * t) + phase).sin()
            })
            .sum();
        self.force_gain * sum
    }

    /// θ at t = 0, h, 2h, … up to `duration`, from rest, by the 3-stage Gauss–Legendre
    /// collocation method (order 6). The system is linear, so the implicit stage equations
    /// (I − h·A⊗M)·k = M·y + g are solved with one precomputed inverse.
    fn solve(&self, h: f64, duration: f64) -> Vec<f64> {
        let root15 = 15f64.sqrt();
        let a = [
            [5.0 / 36.0, 2.0 / 9.0 - root15 / 15.0, 5.0 / 36.0 - root15 / 30.0],
            [5.0 / 36.0 + root15 / 24.0, 2.0 / 9.0, 5.0 / 36.0 - root15 / 24.0],
            [5.0 / 36.0 + root15 / 30.0, 2.0 / 9.0 + root15 / 15.0, 5.0 / 36.0],
        ];
        let b = [5.0 / 18.0, 4.0 / 9.0, 5.0 / 18.0];
        let c = [0.5 - root15 / 10.0, 0.5, 0.5 + root15 / 10.0];
        let m = SMatrix::<f64, 2, 2>::new(0.0, 1.0, -self.omega_n_sq, 0.0);
        let mut stage_matrix = SMatrix::<f64, 6, 6>::identity();
        for i in 0..3 {
            for j in 0..3 {
                let block = m * (-h * a[i][j]);
                for r in 0..2 {
                    for col in 0..2 {
                        stage_matrix[(2 * i + r, 2 * j + col)] += block[(r, col)];
                    }
                }
            }
        }
        let stage_inverse = stage_matrix.try_inverse().expect("I − h·A⊗M is regular for small h");
        let steps = (duration / h).round() as usize;
        let mut y = SVector::<f64, 2>::zeros();
        let mut theta = Vec::with_capacity(steps + 1);
        theta.push(0.0);
        for step in 0..steps {
            let t = step as f64 * h;
            let my = m * y;
            let mut rhs = SVector::<f64, 6>::zeros();
            for i in 0..3 {
                rhs[2 * i] = my[0];
                rhs[2 * i + 1] = my[1] + self.acceleration(t + c[i] * h);
            }
            let k = stage_inverse * rhs;
            for i in 0..3 {
                y[0] += h * b[i] * k[2 * i];
                y[1] += h * b[i] * k[2 * i + 1];
            }
            theta.push(y[0]);
        }
        theta
    }
}

const CHECK_DURATION: f64 = 15.0;
const STEP: f64 = 2e-5;

fn max_abs(values: &[f64]) -> f64 {
    values.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// The numerical θa1 at t = i·STEP over the first CHECK_DURATION s, computed once for all tests.
fn numerical_theta() -> &'static [f64] {
    static SOLUTION: OnceLock<Vec<f64>> = OnceLock::new();
    SOLUTION.get_or_init(|| ForcedOscillator::paper().solve(STEP, CHECK_DURATION))
}

fn paper_closed_form() -> QuasiLinear {
    QuasiLinear::from_params(&Params::paper()).expect("the paper's parameters are valid")
}

#[test]
fn numerical_reference_is_converged() {
    let fine = numerical_theta();
    let coarse = ForcedOscillator::paper().solve(2.0 * STEP, CHECK_DURATION);
    let change = coarse.iter().zip(fine.iter().step_by(2)).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    let relative = change / max_abs(fine);
    println!("numerical: max |θa1| = {:.6e} rad; change on doubling h: {relative:.2e} of it", max_abs(fine));
    assert!(relative < 1e-11, "the reference solution is not converged: {relative:e}");
}

#[test]
fn closed_form_matches_numerical_solution() {
    let fine = numerical_theta();
    let closed = paper_closed_form();
    let worst = fine
        .iter()
        .enumerate()
        .map(|(i, &theta)| (closed.theta_a1(i as f64 * STEP) - theta).abs())
        .fold(0.0f64, f64::max)
        / max_abs(fine);
    println!("closed form vs numerical over {CHECK_DURATION} s: max error {worst:.2e} of max |θa1|");
    assert!(worst < 1e-9, "closed form off by {worst:e} of max |θa1|");
}

/// The peak of every half-cycle of θ (max |θ| between sign changes) as (time, |θ|).
fn lobe_peaks(theta: &[f64]) -> Vec<(f64, f64)> {
    let mut peaks = Vec::new();
    let mut current = (0.0, 0.0);
    for i in 1..theta.len() {
        if theta[i].signum() != theta[i - 1].signum() {
            peaks.push(current);
            current = (0.0, 0.0);
        }
        if theta[i].abs() > current.1 {
            current = (i as f64 * STEP, theta[i].abs());
        }
    }
    peaks
}

#[test]
fn envelope_follows_the_local_maxima() {
    let closed = paper_closed_form();
    let ratios: Vec<(f64, f64)> = lobe_peaks(numerical_theta())
        .into_iter()
        .filter(|&(t, _)| t > 0.5)
        .map(|(t, peak)| (t, closed.envelope(t) / peak))
        .collect();
    let range = |selected: &mut dyn Iterator<Item = f64>| {
        selected.fold((f64::INFINITY, 0.0f64), |(lo, hi), r| (lo.min(r), hi.max(r)))
    };

    // From the order-2 critical speed on, one resonant order dominates: every lobe's peak is
    // within 10 % of E.
    let order2_critical = closed.time_at_rotor_speed(closed.omega_n() / 2.0);
    let (lo, hi) = range(&mut ratios.iter().filter(|r| r.0 >= order2_critical).map(|r| r.1));
    println!(
        "E/lobe peak from the order-2 critical speed ({order2_critical:.2} s) to {CHECK_DURATION} s: {lo:.4} … {hi:.4}"
    );
    assert!(lo > 0.9 && hi < 1.1, "E/peak {lo} … {hi}");

    // Before it, orders and the free oscillation beat against each other and many lobes stay
    // below E, but E still rides on the highest lobes: in every 0.5 s window the largest lobe is
    // within 10 % of E.
    let mut window_ratios = Vec::new();
    let mut start = 0.5;
    while start + 0.5 <= order2_critical {
        let (closest, _) = range(&mut ratios.iter().filter(|r| r.0 >= start && r.0 < start + 0.5).map(|r| r.1));
        window_ratios.push(closest);
        start += 0.5;
    }
    let (lo, hi) = range(&mut window_ratios.iter().copied());
    println!("E/largest lobe per 0.5 s window before it: {lo:.4} … {hi:.4}");
    assert!(lo > 0.9 && hi < 1.1, "E/largest lobe {lo} … {hi}");
}

#[test]
fn torque_peak_to_peak_before_the_first_resonance() {
    let closed = paper_closed_form();
    let d = Params::paper().derived();
    let t0 = closed.time_at_rotor_speed(rpm_to_rad_s(1040.0));
    let t1 = closed.time_at_rotor_speed(rpm_to_rad_s(740.0));
    let pp = closed.torque_norm_pp(t0, t1);
    assert_eq!(pp, closed.torque_norm_pp(t1, t0));
    // Brute force: K12·pp(θa1)/Tr on a grid 10× finer than torque_norm_pp's.
    let samples = 2_000_000;
    let (lo, hi) = (0..=samples)
        .map(|i| closed.theta_a1(t0 + (t1 - t0) * i as f64 / samples as f64))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), theta| (lo.min(theta), hi.max(theta)));
    let brute = d.k12 * (hi - lo) / d.tr;
    let core = closed.torque_norm_pp(t0 + 1.7, t1 - 1.7);
    println!("T/Tr pp 1040 → 740 rev/min ({t0:.3} … {t1:.3} s): {pp:.5} (brute force {brute:.5}); core [t0+1.7, t1−1.7]: {core:.5}");
    assert!((pp - brute).abs() < 1e-6 * pp, "{pp} vs {brute}");
    for (high, low) in [(1040.0, 950.0), (950.0, 850.0), (850.0, 740.0)] {
        let band = closed.torque_norm_pp(
            closed.time_at_rotor_speed(rpm_to_rad_s(high)),
            closed.time_at_rotor_speed(rpm_to_rad_s(low)),
        );
        println!("T/Tr pp {high} → {low} rev/min: {band:.4}");
    }
    // The mean of T/Tr is ≈ 2 (docs/model.md §3).
    let mean = closed.mean_torque() / d.tr;
    assert!((mean - 2.0).abs() < 0.05, "mean T/Tr = {mean}");
}

#[test]
fn forty_thousand_evaluations_are_fast() {
    let closed = paper_closed_form();
    let points = 40_000;
    let started = Instant::now();
    let checksum: f64 = (0..points)
        .map(|i| {
            let t = closed.stop_time() * i as f64 / points as f64;
            closed.theta_a1(t) + closed.envelope(t)
        })
        .sum();
    let elapsed = started.elapsed().as_secs_f64();
    let started = Instant::now();
    let combined: f64 = (0..points)
        .map(|i| {
            let (theta, envelope) = closed.theta_a1_and_envelope(closed.stop_time() * i as f64 / points as f64);
            theta + envelope
        })
        .sum();
    let combined_elapsed = started.elapsed().as_secs_f64();
    println!(
        "40k × (θa1 + E): {:.1} ms separately, {:.1} ms with theta_a1_and_envelope",
        elapsed * 1e3,
        combined_elapsed * 1e3
    );
    assert!((combined - checksum).abs() <= 1e-12 * checksum.abs(), "{combined} vs {checksum}");
    // Generous for a shared machine; a quiet core takes about a tenth of this.
    if !cfg!(debug_assertions) {
        assert!(elapsed < 1.0, "{elapsed} s");
    }
}
