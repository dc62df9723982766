//! App-logic tests: stepping, pause, restart, live pressure, parameter restarts, regimes.

mod common;

use std::time::Duration;

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

use brake_corner::analysis::regimes::ContactKind;
use brake_corner::model::ClearanceModel;
use brake_tui::app::{App, BACKLASH_STEP, DEFAULT_RTF, PRESSURE_STEP};
use brake_tui::sim_plant::SimPlant;

use common::*;

const NO_LIMIT: Duration = Duration::from_secs(60);

fn press(app: &mut App, c: char) {
    app.handle_key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE));
}

fn engine_app() -> App {
    App::new(Box::new(SimPlant::paper().unwrap()), Box::new(fixed_tracker)).unwrap()
}

#[test]
fn stepping_follows_the_wall_clock_in_whole_steps() {
    let mut app = scripted_app(always_in_contact);
    assert_eq!(app.rtf, DEFAULT_RTF);
    app.rtf = 1.0;
    // Ten frames of 0.1 s at 1x: one simulated second, counted in steps of 2^-11 s.
    let taken: u64 = (0..10).map(|_| app.advance(0.1, NO_LIMIT)).sum();
    assert!((2047..=2048).contains(&taken), "took {taken} steps");
    assert_eq!(app.steps(), taken);
    assert_eq!(app.time(), taken as f64 / 2048.0, "time is the step count times h, exactly");
    assert_eq!(app.readout().time, app.time());
    // One row per step plus the start.
    assert_eq!(app.recorded_rows() as u64, taken + 1);
}

#[test]
fn a_step_budget_drops_what_cannot_be_done_in_time() {
    let mut app = scripted_app(always_in_contact);
    app.rtf = 100.0;
    let taken = app.advance(10.0, Duration::ZERO);
    assert!((64..2048 * 1000).contains(&taken), "stopped early after {taken} steps");
    // The backlog is dropped: the next short frame asks for its own share only.
    let next = app.advance(0.001, NO_LIMIT);
    assert_eq!(next, (0.001 * 100.0 * 2048.0_f64).floor() as u64);
}

#[test]
fn space_pauses_and_resumes() {
    let mut app = scripted_app(always_in_contact);
    app.advance(0.1, NO_LIMIT);
    press(&mut app, ' ');
    assert!(app.paused);
    let at = app.steps();
    assert_eq!(app.advance(0.5, NO_LIMIT), 0);
    assert_eq!(app.steps(), at);
    press(&mut app, ' ');
    assert!(app.advance(0.1, NO_LIMIT) > 0);
}

#[test]
fn plus_and_minus_walk_the_speed_ladder() {
    let mut app = scripted_app(always_in_contact);
    press(&mut app, '+');
    assert_eq!(app.rtf, 1.0);
    press(&mut app, '-');
    press(&mut app, '-');
    assert_eq!(app.rtf, 0.5);
    for _ in 0..20 {
        press(&mut app, '+');
    }
    assert_eq!(app.rtf, 100.0);
}

#[test]
fn restart_starts_the_stop_again_with_clean_histories() {
    let mut app = scripted_app(|t| if t > 0.5 { 0 } else { -1 });
    app.step_n(4096).unwrap();
    assert!(app.readout().events > 0 && !app.torque_speed.is_empty() && !app.order_tracks[1].is_empty());
    press(&mut app, 'r');
    assert_eq!(app.steps(), 0);
    assert_eq!(app.readout().time, 0.0);
    assert_eq!(app.readout().events, 0);
    assert_eq!(app.torque_speed.len(), 1, "only the start point");
    assert!(app.order_tracks.iter().all(Vec::is_empty));
    assert!(app.orders_peak.iter().all(|p| p.is_nan()));
    assert_eq!(app.regime(), ContactKind::FullContact);
    assert_eq!(app.recorded_rows(), 1);
}

#[test]
fn backlash_and_clearance_keys_restart_with_the_new_parameter() {
    let mut app = scripted_app(always_in_contact);
    let b0 = app.setup.b;
    app.step_n(100).unwrap();
    press(&mut app, 'B');
    assert!((app.setup.b - (b0 + BACKLASH_STEP)).abs() < 1e-15);
    assert_eq!(app.steps(), 0, "a new backlash restarts the run");
    press(&mut app, 'b');
    press(&mut app, 'b');
    assert!((app.setup.b - (b0 - BACKLASH_STEP)).abs() < 1e-15);
    for expected in [ClearanceModel::Tanh, ClearanceModel::None, ClearanceModel::Exact] {
        press(&mut app, 'm');
        assert_eq!(app.setup.clearance_model, expected);
    }
}

#[test]
fn backlash_and_model_reach_the_engine() {
    let torque_after_a_second = |keys: &str| {
        let mut app = engine_app();
        keys.chars().for_each(|key| press(&mut app, key));
        app.step_n(2048).unwrap();
        app.readout().t_norm
    };
    let paper = torque_after_a_second("");
    assert_eq!(torque_after_a_second("r"), paper, "a plain restart repeats the run");
    assert_ne!(torque_after_a_second("B"), paper, "a wider backlash changes the run");
    assert_ne!(torque_after_a_second("mm"), paper, "the quasi-linear model changes the run");
}

#[test]
fn pressure_keys_change_the_input_live() {
    let mut app = engine_app();
    app.step_n(512).unwrap();
    let p0 = app.setup.p_r;
    press(&mut app, 'P');
    assert!((app.setup.p_r - (p0 + PRESSURE_STEP)).abs() < 1e-6);
    assert_eq!(app.plant().read_pressure().unwrap(), p0 + PRESSURE_STEP);
    assert_eq!(app.steps(), 512, "a pressure change does not restart");
    press(&mut app, 'p');
    press(&mut app, 'p');
    assert_eq!(app.plant().read_pressure().unwrap(), p0 - PRESSURE_STEP);
    for _ in 0..100 {
        press(&mut app, 'p');
    }
    assert_eq!(app.plant().read_pressure().unwrap(), 0.0, "clamped at zero");
}

#[test]
fn a_pressure_change_shows_in_the_friction_torque() {
    // Two runs side by side; one gets +0.01 MPa at 0.25 s. One step later the friction
    // torques differ by the change of the mean friction 2·μ·R·Δp·A.
    let (mut base, mut pressed) = (engine_app(), engine_app());
    base.step_n(512).unwrap();
    pressed.step_n(512).unwrap();
    press(&mut pressed, 'P');
    base.step_n(1).unwrap();
    pressed.step_n(1).unwrap();
    let params = brake_corner::model::Params::paper();
    let area = params.derived().area;
    let expected = 2.0 * params.mu * params.r_eff * PRESSURE_STEP * area;
    let seen = pressed.readout().tf - base.readout().tf;
    assert!((seen / expected - 1.0).abs() < 0.05, "Tf rose by {seen} N·m, expected ≈ {expected}");
}

#[test]
fn regime_looks_back_one_second_at_the_contact_output() {
    let mut app = scripted_app(|t| match t {
        t if (1.0..1.1).contains(&t) => 0,
        t if (3.0..3.05).contains(&t) => 1,
        _ => -1,
    });
    let at = |app: &mut App, t: f64| {
        let target = (t * 2048.0) as u64;
        app.step_n(target - app.steps()).unwrap();
        app.regime()
    };
    assert_eq!(at(&mut app, 0.9), ContactKind::FullContact);
    assert_eq!(at(&mut app, 1.05), ContactKind::SingleSided);
    assert_eq!(at(&mut app, 2.05), ContactKind::SingleSided);
    assert_eq!(at(&mut app, 2.2), ContactKind::FullContact);
    assert_eq!(at(&mut app, 3.02), ContactKind::DoubleSided);
    assert_eq!(at(&mut app, 3.9), ContactKind::DoubleSided);
    assert_eq!(at(&mut app, 4.2), ContactKind::FullContact);
}

#[test]
fn the_run_ends_half_a_second_after_the_rotor_rests() {
    let mut app = scripted_app(always_in_contact);
    app.rtf = 100.0;
    while app.advance(1.0, NO_LIMIT) > 0 {}
    assert!(app.finished);
    let t = app.time();
    assert!((STOP_SECONDS + 0.5..STOP_SECONDS + 0.51).contains(&t), "ended at {t} s");
    assert_eq!(app.advance(1.0, NO_LIMIT), 0);
    press(&mut app, 'r');
    assert!(!app.finished);
}

#[test]
fn peak_hold_keeps_the_largest_amplitude() {
    let mut app = scripted_app(always_in_contact);
    app.step_n(640).unwrap();
    assert_eq!(app.orders_now, PAPER_LIKE_AMPLITUDES);
    assert_eq!(app.orders_peak, PAPER_LIKE_AMPLITUDES);
    assert_eq!(app.order_tracks[1].len(), 10, "one point per tracker frame");
}

#[test]
fn save_writes_time_and_every_output() {
    let mut app = engine_app();
    app.step_n(100).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.csv");
    let rows = app.save_csv(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert_eq!(header, format!("time,{}", brake_corner::sim::OUTPUT_NAMES.join(",")));
    assert_eq!(rows, 101);
    assert_eq!(lines.clone().count(), 101);
    let last: Vec<f64> = lines.last().unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!(last[0], 100.0 / 2048.0);
    assert_eq!(last.len(), 14);
    assert!(app.csv_name().ends_with(".csv") && app.csv_name().contains("p170kPa"));
}

#[test]
fn q_and_ctrl_c_quit() {
    let mut app = scripted_app(always_in_contact);
    press(&mut app, 'q');
    assert!(app.quit);
    let mut app = scripted_app(always_in_contact);
    app.handle_key(KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL));
    assert!(app.quit);
}

#[test]
fn critical_speeds_come_from_the_plants_natural_frequency() {
    let app = engine_app();
    assert!((app.critical_rpm(2) - 699.8).abs() < 1.0, "{}", app.critical_rpm(2));
    assert!((app.critical_rpm(3) - 466.5).abs() < 1.0, "{}", app.critical_rpm(3));
}

#[test]
fn order_bars_go_blank_where_the_tracker_cannot_separate_orders() {
    // The STFT tracker (2048 points at 2048 Hz, 5 Hz band) keeps the orders apart above ≈ 300
    // rev/min, the low-lag one above ≈ 370; at standstill every band sits at 0 Hz, so the bars
    // must not show a value there.
    let stft = || brake_tui::tracker::stft_tracker(&brake_tui::tracker::TrackerWindow::default(), 2048.0).unwrap();
    let low_lag = || brake_tui::tracker::low_lag_tracker(0.045, 64, 2048.0).unwrap();
    for (floor, bars) in [((250.0, 350.0), None), ((350.0, 400.0), Some(low_lag))] {
        let mut app = App::new(Box::new(ScriptedPlant::new(always_in_contact)), Box::new(stft)).unwrap();
        if let Some(bars) = bars {
            app = app.with_bar_tracker(Box::new(bars));
        }
        let separated = match bars {
            Some(bars) => bars().separated_above_rpm(),
            None => stft().separated_above_rpm(),
        };
        assert!((floor.0..floor.1).contains(&separated), "separated above {separated} rev/min");
        // The scripted rotor runs down linearly from 1050 rev/min to rest in 20 s.
        app.step_n((10.0 / STEP) as u64).unwrap();
        assert!(app.orders_now.iter().all(|a| a.is_finite()), "at 525 rev/min: {:?}", app.orders_now);
        app.step_n((9.9 / STEP) as u64).unwrap();
        assert!(app.orders_now.iter().all(|a| a.is_nan()), "near rest: {:?}", app.orders_now);
    }
}

/// Acceptance: the dashboard's bars reach 90 % of a step in amplitude within 0.15 s (the
/// STFT's took ≈ 0.5 s), the order-track chart stays on its STFT.
#[test]
fn the_bars_follow_a_step_within_0_15_s() {
    // Order 2 steps from 0.5 to 1.0 at t = 5 s (787 rev/min), over orders 1 and 3.
    fn torque(t: f64, theta: f64) -> f64 {
        let order_2 = if t < 5.0 { 0.5 } else { 1.0 };
        2.0 + 0.2 * (theta + 0.3).sin() + order_2 * (2.0 * theta - 1.0).sin() + 0.1 * (3.0 * theta).sin()
    }
    let rise = |app: App| {
        let mut app = app;
        app.step_n((5.0 / STEP) as u64).unwrap();
        let started = app.time();
        while app.orders_now[1] < 0.5 + 0.9 * 0.5 {
            app.step_n(1).unwrap();
            assert!(app.time() < started + 2.0, "the bar never reaches 90 %: {:?}", app.orders_now);
        }
        app.time() - started
    };
    let plant = || Box::new(ScriptedPlant::new(always_in_contact).with_torque(torque));
    let stft = || brake_tui::tracker::stft_tracker(&brake_tui::tracker::TrackerWindow::default(), 2048.0).unwrap();
    let low_lag = || brake_tui::tracker::low_lag_tracker(0.045, 64, 2048.0).unwrap();
    let fast = rise(App::new(plant(), Box::new(stft)).unwrap().with_bar_tracker(Box::new(low_lag)));
    let slow = rise(App::new(plant(), Box::new(stft)).unwrap());
    println!("90 % of a step: low-lag bars {fast:.3} s, STFT bars {slow:.3} s");
    assert!(fast <= 0.15, "{fast}");
    assert!(slow > 0.4, "the STFT's bars were slow: {slow}");
    let app = App::new(plant(), Box::new(stft)).unwrap().with_bar_tracker(Box::new(low_lag));
    assert_eq!(app.bar_timing(), (0.045, Some(0.045 * std::f64::consts::LN_10)));
    assert_eq!(app.tracker_lag(), 0.5);
}
