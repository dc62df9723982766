//! The engine against the paper's stop and against exact solutions.

use brake_corner::analysis::regimes::ContactKind;
use brake_corner::model::{ClearanceModel, EventKind, Inputs, Params, State, N_ORDERS};
use brake_corner::paper::PaperComparison;
use brake_corner::record::{record, record_stop, StopAt};
use brake_corner::sim::{SimError, Simulation, SolverOptions};

fn options(rtol: f64) -> SolverOptions {
    SolverOptions { rtol, ..SolverOptions::default() }
}

fn stop_table(params: Params, rtol: f64) -> (PaperComparison, brake_corner::record::Recording) {
    let rec = record_stop(params, options(rtol), 2048.0).expect("stop runs");
    (PaperComparison::of(rec.regime_table().expect("table")), rec)
}

fn paper_pp(table: &PaperComparison) -> Vec<f64> {
    table.paper_regime_pp().unwrap_or_else(|| panic!("regime sequence differs from the paper:\n{}", table.to_text()))
}

#[test]
fn default_stop_reproduces_table_4_and_the_event_count() {
    let (compared, rec) = stop_table(Params::paper(), 1e-9);
    let table = &compared.table;
    let stop = rec.standstill_time.expect("the rotor stops");
    assert!((stop - 20.197).abs() < 2e-3, "standstill at {stop} s");
    assert_eq!(rec.contact_switches, 225);
    use ContactKind::*;
    let kinds: Vec<ContactKind> = table.rows.iter().map(|r| r.kind).collect();
    assert_eq!(kinds, vec![SingleSided, FullContact, SingleSided, DoubleSided, FullContact, SingleSided, FullContact]);
    assert!(table.rows[0].startup);
    for (row, paper) in compared.rows().filter(|(r, _)| !r.startup) {
        let paper = paper.expect("paper row");
        let rel = (row.t_norm_pp / paper.method_b - 1.0).abs();
        assert!(
            rel < 0.10,
            "{}: T̄pp {} vs paper B {} ({:.1} %)",
            paper.label,
            row.t_norm_pp,
            paper.method_b,
            rel * 100.0
        );
    }
    // The impact regimes sit where docs/model.md §4 puts them.
    let single = &table.rows[2];
    assert!((single.rpm_start - 740.0).abs() < 15.0 && (single.rpm_end - 680.0).abs() < 15.0);
    let double = &table.rows[3];
    assert!((double.rpm_start - 680.0).abs() < 15.0 && (double.rpm_end - 565.0).abs() < 15.0);
}

#[test]
fn event_count_is_the_same_from_rtol_1e8_to_1e11() {
    for rtol in [1e-8, 1e-11] {
        let mut sim: Simulation = Simulation::new(Params::paper(), options(rtol)).unwrap();
        let stop = sim.run_to_standstill(30.0).unwrap().expect("stops");
        assert_eq!(sim.standstill_switches(), Some(225), "rtol {rtol}");
        assert!((stop - 20.1971).abs() < 1e-3, "rtol {rtol}: stop at {stop}");
    }
}

#[test]
fn the_two_short_excursions_are_found() {
    // docs/model.md §4: a sign check at step ends misses two excursions under 2 ms near 6.018 s and
    // 7.0765 s; both must be in the event log as a leave/return pair.
    let mut sim: Simulation = Simulation::new(Params::paper(), options(1e-9)).unwrap();
    sim.advance_to(8.0).unwrap();
    let contact: Vec<(f64, EventKind)> =
        sim.event_log().iter().filter(|e| e.kind.is_contact_switch()).map(|e| (e.time, e.kind)).collect();
    for centre in [6.0189, 7.0775] {
        let pair: Vec<_> = contact.iter().filter(|(t, _)| (t - centre).abs() < 1.5e-3).collect();
        assert_eq!(pair.len(), 2, "excursion near {centre}: {pair:?}");
        assert!(pair[1].0 - pair[0].0 < 2e-3);
    }
}

#[test]
fn located_events_lie_on_the_boundary() {
    let mut sim: Simulation = Simulation::new(Params::paper(), options(1e-9)).unwrap();
    sim.run_to_standstill(30.0).unwrap();
    let b = sim.params().b;
    let mut worst = 0.0f64;
    for e in sim.event_log().iter().filter(|e| e.kind.is_contact_switch()) {
        worst = worst.max((e.delta.abs() - b).abs());
    }
    assert!(worst < 1e-12, "worst |δ| − b at an event: {worst:e}");
}

#[test]
fn peak_to_peaks_converge_with_tolerance() {
    let coarse = paper_pp(&stop_table(Params::paper(), 1e-8).0);
    let fine = paper_pp(&stop_table(Params::paper(), 1e-10).0);
    for (i, (c, f)) in coarse.iter().zip(&fine).enumerate() {
        assert!((c / f - 1.0).abs() < 5e-3, "regime {i}: {c} at rtol 1e-8 vs {f} at 1e-10");
    }
}

#[test]
fn tanh_smoothing_with_large_s_agrees_with_exact_switching() {
    let exact = paper_pp(&stop_table(Params::paper(), 1e-9).0);
    let mut p = Params::paper();
    p.clearance = ClearanceModel::Tanh;
    p.s = 1e6;
    let smooth = paper_pp(&stop_table(p, 1e-9).0);
    for (i, (e, s)) in exact.iter().zip(&smooth).enumerate() {
        assert!((s / e - 1.0).abs() < 0.02, "regime {i}: tanh {s} vs exact {e}");
    }
}

/// No clearance, no distortion, constant torques: the 2-DOF linear system's exact solution
/// (rigid-body mode with constant deceleration plus the damped relative mode).
#[test]
fn linear_case_matches_the_modal_solution() {
    let mut p = Params::paper();
    p.clearance = ClearanceModel::None;
    p.x = [0.0; N_ORDERS];
    let d = p.derived();
    let (i1, i2, k, c, om0, td) = (d.i1, d.i2, d.k12, d.c12, p.omega0, p.td);
    let trf = d.trf;
    let mut sim: Simulation = Simulation::new(p, options(1e-12)).unwrap();
    let total = i1 + i2;
    let accel = -(trf + td) / total;
    let reduced = i1 * i2 / total;
    let force = -trf / i1 + td / i2; // δ̈ + (C/μ)δ̇ + (K/μ)δ = force
    let wn = (k / reduced).sqrt();
    let zeta = c / (2.0 * (k * reduced).sqrt());
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let static_delta = force / (wn * wn);
    let exact = |t: f64| {
        let decay = (-zeta * wn * t).exp();
        let (a, bcoef) = (-static_delta, -static_delta * zeta * wn / wd);
        let delta = static_delta + decay * (a * (wd * t).cos() + bcoef * (wd * t).sin());
        let rate =
            decay * ((-zeta * wn * a + wd * bcoef) * (wd * t).cos() + (-zeta * wn * bcoef - wd * a) * (wd * t).sin());
        let centre = om0 * t + 0.5 * accel * t * t; // centre-of-inertia angle
        let centre_rate = om0 + accel * t;
        let theta1 = centre + i2 / total * delta;
        State::new(theta1, delta, centre_rate + i2 / total * rate, centre_rate - i1 / total * rate)
    };
    let mut worst = [0.0f64; 4];
    let scale = [om0 * 10.0, static_delta.abs() * 2.0, om0, om0];
    for step in 1..=1000 {
        let t = step as f64 * 0.01;
        sim.advance_to(t).unwrap();
        let (num, ex) = (sim.state(), exact(t));
        for i in 0..4 {
            worst[i] = worst[i].max((num[i] - ex[i]).abs() / scale[i]);
        }
    }
    for (i, w) in worst.iter().enumerate() {
        assert!(*w < 1e-9, "component {i}: relative error {w:e}");
    }
}

#[test]
fn free_flight_conserves_each_bodys_momentum_under_its_own_torque() {
    // A clearance wider than the run's twist keeps the shaft slack throughout: the rotor
    // decelerates at ≈ 550 rad/s², so δ reaches ≈ −2.2 rad by 0.09 s, inside b = 3 rad (the
    // widest physical clearance is below π).
    let mut p = Params::paper();
    p.b = 3.0;
    let d = p.derived();
    let (i1, i2, om0, td) = (d.i1, d.i2, p.omega0, p.td);
    let mut sim: Simulation = Simulation::new(p, options(1e-10)).unwrap();
    // The rotor's momentum changes only by the friction impulse ∫Tf dt (Simpson's rule on a
    // grid fine enough that its error is far below the 1e-9 asked).
    let dt = 1e-4;
    let mut impulse = 0.0;
    let mut friction = vec![sim.outputs().tf];
    for k in 1..=900 {
        sim.advance_to(k as f64 * dt).unwrap();
        friction.push(sim.outputs().tf);
    }
    for pair in friction.windows(3).step_by(2) {
        impulse += (pair[0] + 4.0 * pair[1] + pair[2]) * dt / 3.0;
    }
    let o = sim.outputs();
    assert_eq!(sim.contact_switches(), 0);
    let rotor_balance = (i1 * (o.omega1 - om0) + impulse).abs() / (i1 * om0);
    assert!(rotor_balance < 1e-9, "rotor momentum balance off by {rotor_balance:e}");
    let flywheel_balance = (i2 * (o.omega2 - om0) + td * o.time).abs() / (i2 * om0);
    assert!(flywheel_balance < 1e-12, "flywheel momentum balance off by {flywheel_balance:e}");
}

/// A start in contact whose oscillation peaks just past the edge: δ leaves contact for a
/// few microseconds (far shorter than a step) and returns — two events, never zero.
#[test]
fn grazing_contact_is_not_stepped_over() {
    let mut p = Params::paper();
    p.x = [0.0; N_ORDERS];
    p.zeta1 = 0.0;
    let d = p.derived();
    let b = p.b;
    let reduced = d.i1 * d.i2 / (d.i1 + d.i2);
    let force = -d.trf / d.i1 + p.td / d.i2;
    let equilibrium = force * reduced / d.k12 - b; // of δ in contact on the −b side
    for (overshoot, expected) in [(1e-10, 2u64), (1e-7, 2), (-1e-9, 0)] {
        let amplitude = -b + overshoot - equilibrium;
        let start = State::new(0.0, equilibrium - amplitude, p.omega0, p.omega0);
        let inputs = Inputs { p_r: p.p_nom, t_ext: 0.0 };
        let mut sim: Simulation = Simulation::from_state(p.clone(), inputs, options(1e-10), Some(start)).unwrap();
        // The peak comes after half a period of the relative mode.
        let half_period = std::f64::consts::PI / (d.k12 / reduced).sqrt();
        sim.advance_to(1.5 * half_period).unwrap();
        assert_eq!(sim.contact_switches(), expected, "overshoot {overshoot:e}");
        let mean_step = sim.time() / sim.stats().accepted as f64;
        if overshoot == 1e-10 {
            let log: Vec<_> = sim.event_log().iter().collect();
            let excursion = log[1].time - log[0].time;
            assert!(excursion < 0.01 * mean_step, "excursion {excursion:e} s vs mean step {mean_step:e} s");
        }
    }
}

#[test]
fn standstill_holds_without_reversal() {
    let mut sim: Simulation = Simulation::new(Params::paper(), options(1e-9)).unwrap();
    let stop = sim.run_to_standstill(30.0).unwrap().expect("stops");
    let mut k = 0;
    loop {
        let t = stop + k as f64 / 512.0;
        if t > 30.0 {
            break;
        }
        sim.advance_to(t).unwrap();
        let o = sim.outputs();
        assert!(o.stuck, "rotor slipped again at t = {t}");
        assert_eq!(o.omega1, 0.0, "rotor moving at t = {t}");
        k += 1;
    }
}

#[test]
fn released_pressure_gives_zero_friction() {
    let mut sim: Simulation = Simulation::new(Params::paper(), options(1e-9)).unwrap();
    sim.advance_to(1.0).unwrap();
    assert!(sim.outputs().tf > 50.0);
    sim.set_inputs(Inputs { p_r: 0.0, t_ext: 0.0 }).unwrap();
    for k in 1..=2000 {
        sim.advance_to(1.0 + k as f64 * 1e-3).unwrap();
        assert_eq!(sim.outputs().tf, 0.0);
    }
    // Without the brake only the drag slows the flywheel: the wheel keeps turning.
    assert!(sim.outputs().omega1 > 0.9 * sim.params().omega0);
}

#[test]
fn state_bytes_continue_bit_identically_and_reject_garbage() {
    let mut sim: Simulation = Simulation::new(Params::paper(), options(1e-9)).unwrap();
    sim.advance_to(6.5).unwrap();
    let bytes = sim.save_state();
    let mut copy: Simulation = Simulation::restore_state(&bytes).unwrap();
    for k in 1..=4000 {
        let t = 6.5 + k as f64 * 2f64.powi(-11);
        sim.advance_to(t).unwrap();
        copy.advance_to(t).unwrap();
        assert_eq!(sim.outputs(), copy.outputs(), "differs at t = {t}");
    }
    assert!(Simulation::<brake_corner::sim::EngineMethod>::restore_state(&bytes[..bytes.len() - 1]).is_err());
    assert!(Simulation::<brake_corner::sim::EngineMethod>::restore_state(b"garbage garbage garbage").is_err());
    let mut flipped = bytes.clone();
    flipped[100] ^= 1;
    assert!(Simulation::<brake_corner::sim::EngineMethod>::restore_state(&flipped).is_err());
    let mut other_version = bytes.clone();
    other_version[8] = 99;
    assert!(Simulation::<brake_corner::sim::EngineMethod>::restore_state(&other_version).is_err());
}

#[test]
fn outputs_do_not_depend_on_how_time_is_sliced() {
    let run = |h: f64, n: usize| {
        let mut sim: Simulation = Simulation::new(Params::paper(), options(1e-9)).unwrap();
        let mut out = Vec::new();
        let per_sample = (1.0 / 128.0 / h).round() as usize;
        for k in 1..=n * per_sample {
            sim.advance_to(k as f64 * h).unwrap();
            if k % per_sample == 0 {
                out.push(sim.outputs());
            }
        }
        out
    };
    let coarse = run(1.0 / 128.0, 1280);
    let fine = run(2f64.powi(-11), 1280);
    for (a, b) in coarse.iter().zip(&fine) {
        assert_eq!(a.events, b.events);
        assert!((a.t_norm - b.t_norm).abs() < 1e-9 * 20.0, "t = {}: {} vs {}", a.time, a.t_norm, b.t_norm);
    }
}

#[test]
fn recording_to_a_fixed_time_and_bad_rates() {
    let mut sim: Simulation = Simulation::new(Params::paper(), options(1e-8)).unwrap();
    let rec = record(&mut sim, 100.0, StopAt::Time(1.0)).unwrap();
    assert_eq!(rec.samples.len(), 101);
    assert!(record(&mut sim, 0.0, StopAt::Time(2.0)).is_err());
}

#[test]
fn a_stiff_nonsense_parameter_set_ends_in_an_error_not_a_hang() {
    let mut p = Params::paper();
    p.inertia_ratio = 1e-12; // a flywheel of 1e-13 kg·m²: natural frequency ≈ 2e8 rad/s
    let opts = SolverOptions { max_steps_per_advance: 20_000, ..SolverOptions::default() };
    let mut sim: Simulation = Simulation::new(p, opts).unwrap();
    let err = sim.advance_to(1.0 / 128.0).unwrap_err();
    assert!(err.to_string().contains("gave up"), "{err}");
}

#[test]
fn a_work_budget_ends_a_stiff_sampled_run_in_bounded_time() {
    // Sampled at 2048 Hz, each advance is short enough for `max_steps_per_advance`; only the
    // budget of the whole run stops it (≈ 350 000 steps per simulated millisecond).
    let mut p = Params::paper();
    p.inertia_ratio = 1e-9;
    let mut sim: Simulation = Simulation::new(p, SolverOptions::default()).unwrap();
    sim.set_work_budget(Some(50_000));
    let err = record(&mut sim, 2048.0, StopAt::Standstill { max_time: 60.0 }).unwrap_err();
    assert!(matches!(err, SimError::WorkBudget { .. }), "{err}");
    assert!(err.to_string().contains("work budget"), "{err}");
    let work = sim.stats();
    // One step may hold a few rejected attempts past the budget.
    assert!((50_000..50_050).contains(&(work.accepted + work.rejected)), "{work:?}");

    // The paper's stop (6187 steps) within a budget just above its work: the same stop.
    let mut sim: Simulation = Simulation::new(Params::paper(), SolverOptions::default()).unwrap();
    sim.set_work_budget(Some(6_200));
    let stop = sim.run_to_standstill(30.0).unwrap().expect("stops");
    assert!((stop - 20.1971).abs() < 1e-3 && sim.standstill_switches() == Some(225), "{stop}");
    let mut sim: Simulation = Simulation::new(Params::paper(), SolverOptions::default()).unwrap();
    sim.set_work_budget(Some(6_000));
    assert!(matches!(sim.run_to_standstill(30.0), Err(SimError::WorkBudget { .. })));
}

#[test]
fn stopping_at_every_event_changes_no_output_on_the_grid() {
    // The FMI 3.0 early return: advance to the first event or the grid point, apply the due
    // switch, go on. The grid outputs must be the plain run's bit for bit, with one stop per
    // located event.
    let grid: Vec<f64> = (1..=2048).map(|k| f64::from(k) / 256.0).collect();
    let mut plain: Simulation = Simulation::new(Params::paper(), options(1e-9)).unwrap();
    let mut early: Simulation = Simulation::new(Params::paper(), options(1e-9)).unwrap();
    let mut stops = 0u64;
    for &t in &grid {
        plain.advance_to(t).unwrap();
        while let Some(at) = early.advance_to_first_event(t).unwrap() {
            assert!(at < t && at == early.time());
            let before = early.all_events();
            assert!(early.apply_due_switch().unwrap(), "a switch is due at {at}");
            assert!(early.all_events() > before);
            assert!(!early.apply_due_switch().unwrap(), "only one switch is due at {at}");
            stops += 1;
        }
        assert_eq!(early.time(), t);
        assert_eq!(early.outputs(), plain.outputs(), "t = {t}");
    }
    assert!(stops > 100 && stops <= plain.all_events(), "{stops} stops, {} events", plain.all_events());
    assert_eq!(early.all_events(), plain.all_events());
}
