//! Order tracking beyond the STFT against known answers: Vold–Kalman envelopes of a
//! fast synthetic run-down and of two crossing shafts, its agreement with the STFT tracker on
//! the paper's stop, and computed order tracking (resampling to shaft angle, order spectra,
//! the rpm–order map) (docs/model.md §6).

use brake_corner::analysis::angle_domain::{
    angle_order_tracks, order_spectrum, resample_to_angle, rpm_order_map, AngleResampling, AngleTrackConfig,
    SpectrumWindow,
};
use brake_corner::analysis::orders::{order_tracks, wrap_phase, OrderConfig, OrderTracks};
use brake_corner::analysis::regimes::ContactKind;
use brake_corner::analysis::signals::RunDown;
use brake_corner::analysis::stft::StftConfig;
use brake_corner::analysis::vold_kalman::{vkf_order_tracks, vold_kalman, TrackedOrder, VkfConfig};
use brake_corner::model::{rpm_to_rad_s, Params};
use brake_corner::numeric::max_or_nan;
use brake_corner::record::record_stop;
use brake_corner::sim::SolverOptions;

const SAMPLE_RATE: f64 = 4096.0;
const AMPLITUDES: [f64; 5] = [1.0, 0.7, 0.45, 0.3, 0.2];
const PHASES: [f64; 5] = [0.3, -1.2, 2.0, -2.6, 0.9];
/// Every amplitude swings by ±20 % over a period of 16 s or more: slowly against a 2 Hz band.
const SWING: f64 = 0.2;
const SWING_PERIODS: [f64; 5] = [16.0, 20.0, 24.0, 18.0, 22.0];

/// A linear speed ramp [rev/min] from `start` to `end` over `duration`, its exact angle.
#[derive(Clone, Copy)]
struct Ramp {
    start: f64,
    end: f64,
    duration: f64,
}

impl Ramp {
    fn rpm(&self, t: f64) -> f64 {
        self.start + (self.end - self.start) * t / self.duration
    }
    fn speed(&self, t: f64) -> f64 {
        rpm_to_rad_s(self.rpm(t))
    }
    fn angle(&self, t: f64) -> f64 {
        rpm_to_rad_s(self.start * t + 0.5 * (self.end - self.start) / self.duration * t * t)
    }
}

/// The run-down: 1050 → 30 rev/min in 8 s (≈ 2.4× the paper's sweep rate).
const RUN_DOWN: Ramp = Ramp { start: 1050.0, end: 30.0, duration: 8.0 };

fn amplitude(k: usize, t: f64) -> f64 {
    let swing = (2.0 * std::f64::consts::PI * t / SWING_PERIODS[k] + k as f64).sin();
    AMPLITUDES[k] * (1.0 + SWING * swing)
}

/// White Gaussian noise of σ = 0.3 % of the largest amplitude (a run-down carrying nothing else).
fn noise(samples: usize, seed: u64) -> Vec<f64> {
    let [_, noise, _, _] = RunDown {
        sample_rate: SAMPLE_RATE,
        duration: samples as f64 / SAMPLE_RATE,
        rpm_start: 0.0,
        rpm_end: 0.0,
        amplitudes: Vec::new(),
        phases: Vec::new(),
        offset: 0.0,
        noise_sigma: 0.003 * AMPLITUDES[0],
        seed,
    }
    .columns();
    noise
}

/// The known-answer signal: five orders of slowly varying amplitude on an offset of 2 (like
/// T̄), the noise; columns time, signal, speed [rad/s], angle [rad].
fn known_answer() -> [Vec<f64>; 4] {
    let samples = (RUN_DOWN.duration * SAMPLE_RATE) as usize;
    let time: Vec<f64> = (0..samples).map(|i| i as f64 / SAMPLE_RATE).collect();
    let angle: Vec<f64> = time.iter().map(|&t| RUN_DOWN.angle(t)).collect();
    let speed: Vec<f64> = time.iter().map(|&t| RUN_DOWN.speed(t)).collect();
    let signal: Vec<f64> = noise(samples, 20120601)
        .iter()
        .zip(time.iter().zip(&angle))
        .map(|(eta, (&t, &theta))| {
            let orders: f64 = (0..5).map(|k| amplitude(k, t) * ((k + 1) as f64 * theta + PHASES[k]).sin()).sum();
            2.0 + orders + eta
        })
        .collect();
    [time, signal, speed, angle]
}

/// Worst relative amplitude error and worst phase error [rad] of every order over the rows
/// of `tracks` above `min_rpm` (true speed at the row's time); also the rows' count.
fn worst_errors(tracks: &OrderTracks, orders: usize, min_rpm: f64) -> (Vec<(f64, f64)>, usize) {
    let rows: Vec<usize> = (0..tracks.time.len()).filter(|&i| RUN_DOWN.rpm(tracks.time[i]) > min_rpm).collect();
    let worst = (0..orders)
        .map(|k| {
            rows.iter().fold((0.0f64, 0.0f64), |(amp, phase), &i| {
                let truth = amplitude(k, tracks.time[i]);
                let amp_error = (tracks.amp[k][i] / truth - 1.0).abs();
                let phase_error = wrap_phase(tracks.phase[k][i] - PHASES[k]).abs();
                // A NaN (no bin in the band) is the worst error there is.
                let worse = |old: f64, new: f64| {
                    if new.is_nan() {
                        f64::INFINITY
                    } else {
                        old.max(new)
                    }
                };
                (worse(amp, amp_error), worse(phase, phase_error))
            })
        })
        .collect();
    (worst, rows.len())
}

fn print_errors(title: &str, errors: &[(f64, f64)]) {
    let cells: Vec<String> = errors
        .iter()
        .enumerate()
        .map(|(k, (amp, phase))| format!("n={}: {:.3} % {:.4} rad", k + 1, 100.0 * amp, phase))
        .collect();
    println!("{title:<44} {}", cells.join(" | "));
}

/// Acceptance: every order within 1 % and 0.02 rad above 120 rev/min; the STFT tracker's
/// error on the same signal is printed beside it.
#[test]
fn vold_kalman_reads_a_fast_run_down_within_one_percent() {
    let [time, signal, speed, angle] = known_answer();
    let config = VkfConfig::default();
    let vkf = vkf_order_tracks(&time, &signal, &speed, Some(&angle), 5, 16, &config).unwrap();
    let (errors, rows) = worst_errors(&vkf, 5, 120.0);
    assert!(rows > 1000, "{rows} rows above 120 rev/min");
    print_errors("Vold–Kalman 2 Hz, p = 2, above 120 rev/min:", &errors);
    for stft_window in [4096, 2048] {
        let stft = OrderConfig {
            stft: StftConfig { window_len: stft_window, ..StftConfig::default() },
            ..OrderConfig::default()
        };
        let tracks = order_tracks(&time, &signal, &speed, &stft).unwrap();
        let separated = stft.separated_above_rpm(SAMPLE_RATE);
        for floor in [120.0, separated.max(120.0)] {
            print_errors(
                &format!("STFT {stft_window} pt, 5 Hz band, above {floor:.0} rev/min:"),
                &worst_errors(&tracks, 5, floor).0,
            );
        }
    }
    for (k, (amp, phase)) in errors.iter().enumerate() {
        assert!(*amp < 0.01, "order {}: amplitude error {amp}", k + 1);
        assert!(*phase < 0.02, "order {}: phase error {phase}", k + 1);
    }
}

/// Acceptance: orders 1–3 within 2 % down to 60 rev/min (f1 = 1 Hz, half the band: the
/// passbands of neighbouring orders overlap, the joint solve still tells them apart).
#[test]
fn vold_kalman_keeps_the_low_orders_down_to_60_rpm() {
    let [time, signal, speed, angle] = known_answer();
    let vkf = vkf_order_tracks(&time, &signal, &speed, Some(&angle), 5, 16, &VkfConfig::default()).unwrap();
    let (errors, _) = worst_errors(&vkf, 3, 60.0);
    print_errors("Vold–Kalman 2 Hz, p = 2, above 60 rev/min:", &errors);
    for (k, (amp, _)) in errors.iter().enumerate() {
        assert!(*amp < 0.02, "order {}: amplitude error {amp}", k + 1);
    }
    // The speed integrated by the tracker instead of the exact angle changes nothing that shows.
    let integrated = vkf_order_tracks(&time, &signal, &speed, None, 5, 16, &VkfConfig::default()).unwrap();
    let (errors, _) = worst_errors(&integrated, 3, 60.0);
    assert!(errors.iter().all(|(amp, _)| *amp < 0.02), "{errors:?}");
}

/// Acceptance: order 2 of the rotor and order 1 of a second shaft whose speed sweeps up through
/// twice the rotor's are kept apart within 2 % outside ±0.2 s of the crossing; tracked one at
/// a time, they are not (the premise: the joint solve is what separates them).
#[test]
fn crossing_orders_of_two_shafts_are_kept_apart() {
    let second = Ramp { start: 600.0, end: 1800.0, duration: RUN_DOWN.duration };
    // 2·(1050 − 127.5 t) = 600 + 150 t.
    let crossing = (2.0 * RUN_DOWN.start - second.start)
        / (2.0 * (RUN_DOWN.start - RUN_DOWN.end) / RUN_DOWN.duration + (second.end - second.start) / second.duration);
    let samples = (RUN_DOWN.duration * SAMPLE_RATE) as usize;
    let time: Vec<f64> = (0..samples).map(|i| i as f64 / SAMPLE_RATE).collect();
    let rotor: Vec<f64> = time.iter().map(|&t| RUN_DOWN.angle(t)).collect();
    let shaft: Vec<f64> = time.iter().map(|&t| second.angle(t)).collect();
    let truth = |k: usize, t: f64| amplitude(k, t);
    let signal: Vec<f64> = noise(samples, 7)
        .iter()
        .enumerate()
        .map(|(i, eta)| {
            let t = time[i];
            2.0 + truth(1, t) * (2.0 * rotor[i] + PHASES[1]).sin() + truth(0, t) * (shaft[i] + PHASES[0]).sin() + eta
        })
        .collect();
    let orders = [TrackedOrder { shaft: 0, order: 2.0 }, TrackedOrder { shaft: 1, order: 1.0 }];
    let config = VkfConfig::default();
    let joint = vold_kalman(&signal, SAMPLE_RATE, &[&rotor, &shaft], &orders, &config).unwrap();
    let alone: Vec<_> = orders
        .iter()
        .map(|order| vold_kalman(&signal, SAMPLE_RATE, &[&rotor, &shaft], &[*order], &config).unwrap())
        .collect();
    let truths = [1, 0];
    let worst = |away: f64, error: &dyn Fn(usize, usize) -> f64| {
        (0..2)
            .map(|k| {
                max_or_nan((0..samples).step_by(8).filter(|&i| (time[i] - crossing).abs() > away).map(|i| error(k, i)))
            })
            .collect::<Vec<f64>>()
    };
    let joint_error = worst(0.2, &|k, i| (joint.amplitude(k, i) / truth(truths[k], time[i]) - 1.0).abs());
    let alone_error = worst(0.2, &|k, i| (alone[k].amplitude(0, i) / truth(truths[k], time[i]) - 1.0).abs());
    let joint_phase = worst(0.2, &|k, i| wrap_phase(joint.phase(k, i) - PHASES[truths[k]]).abs());
    println!(
        "crossing at {crossing:.3} s ({:.0} rev/min of the rotor); outside ±0.2 s: joint {:.3} % / {:.3} % ({:.4} / {:.4} rad), one at a time {:.1} % / {:.1} %",
        RUN_DOWN.rpm(crossing),
        100.0 * joint_error[0],
        100.0 * joint_error[1],
        joint_phase[0],
        joint_phase[1],
        100.0 * alone_error[0],
        100.0 * alone_error[1]
    );
    for k in 0..2 {
        assert!(joint_error[k] < 0.02, "component {k}: {}", joint_error[k]);
        assert!(alone_error[k] > 0.1, "tracked alone, component {k} should suffer: {}", alone_error[k]);
    }
}

/// Acceptance: on the paper's stop (method B, 2048 Hz) the Vold–Kalman order-2 track agrees
/// with the STFT track within 3 % in the full-contact regimes above 300 rev/min, read where
/// the regime table reads them (their cores, docs/model.md §6a).
#[test]
fn vold_kalman_agrees_with_the_stft_on_the_paper_stop() {
    let recording = record_stop(Params::paper(), SolverOptions::default(), 2048.0).unwrap();
    let column = |name: &str| recording.column(name).unwrap();
    let (time, t_norm, omega1) = (column("time"), column("T_norm"), column("omega1"));
    let table = recording.regime_table().unwrap();
    let cores: Vec<(f64, f64)> = table
        .rows
        .iter()
        .filter(|r| r.kind == ContactKind::FullContact && !r.startup)
        .map(|r| r.reading_window())
        .collect();
    assert!(cores.len() >= 2, "{:#?}", table.rows);
    let vkf = vold_kalman(&t_norm, 2048.0, &[&column("theta1")], &TrackedOrder::first_orders(5), &VkfConfig::default())
        .unwrap();
    for window in [2048, 4096] {
        let config =
            OrderConfig { stft: StftConfig { window_len: window, ..StftConfig::default() }, ..OrderConfig::default() };
        let stft = order_tracks(&time, &t_norm, &omega1, &config).unwrap();
        let mut worst = 0.0f64;
        let mut compared = 0;
        for (i, &t) in stft.time.iter().enumerate() {
            if stft.rpm[i] <= 300.0 || !cores.iter().any(|&(a, b)| (a..=b).contains(&t)) {
                continue;
            }
            let sample = (t * 2048.0).round() as usize;
            worst = worst.max((vkf.amplitude(1, sample) / stft.amp[1][i] - 1.0).abs());
            compared += 1;
        }
        println!(
            "paper stop, order 2 in the full-contact cores above 300 rev/min ({compared} frames): Vold–Kalman vs STFT {window} pt: {:.2} %",
            100.0 * worst
        );
        assert!(compared > 20, "{compared} frames compared");
        assert!(worst < 0.03, "{worst}");
    }
}

/// The known-answer orders without noise or offset, at shaft angle θ and time t.
fn orders_at(theta: f64, t: f64) -> f64 {
    (0..5).map(|k| amplitude(k, t) * ((k + 1) as f64 * theta + PHASES[k]).sin()).sum()
}

/// The resampled signal is the signal at the resampled angles: orders 1–5 of the run-down
/// (far inside the anti-alias pass band) within 10⁻⁴ of their amplitude, down to 30 rev/min.
#[test]
fn resampling_to_angle_keeps_the_orders() {
    let [time, _, speed, angle] = known_answer();
    let clean: Vec<f64> = time.iter().zip(&angle).map(|(&t, &theta)| 2.0 + orders_at(theta, t)).collect();
    let config = AngleResampling::default();
    let resampled = resample_to_angle(&time, &clean, &speed, Some(&angle), &config).unwrap();
    let revolutions = resampled.len() as f64 / config.samples_per_revolution as f64;
    let truth = RUN_DOWN.angle(RUN_DOWN.duration) / (2.0 * std::f64::consts::PI);
    // It stops at 30 rev/min, the end of the run-down: every revolution but the last sample's.
    assert!((revolutions - truth).abs() < 0.05, "{revolutions} of {truth}");
    // Away from the record's ends, where the kernel is cut.
    let worst = max_or_nan((200..resampled.len() - 200).map(|m| {
        let t = resampled.time[m];
        (resampled.values[m] - 2.0 - orders_at(resampled.angle(m), t)).abs()
    }));
    println!("resampled to {revolutions:.1} revolutions; worst error {worst:.2e}");
    assert!(worst < 1e-4, "{worst}");
    assert!((resampled.rpm[0] - 1050.0).abs() < 1e-9);
}

/// A steady tone far above the angle-domain Nyquist order is filtered out, not folded into
/// the orders: at 600 rev/min, 64 samples per revolution hold 320 Hz, and a 900 Hz tone
/// (order 90) would alias onto order 26.
#[test]
fn the_anti_alias_filter_follows_the_speed() {
    let samples = 12 * SAMPLE_RATE as usize;
    let time: Vec<f64> = (0..samples).map(|i| i as f64 / SAMPLE_RATE).collect();
    let speed = vec![rpm_to_rad_s(600.0); samples];
    let signal: Vec<f64> = time
        .iter()
        .map(|&t| (rpm_to_rad_s(600.0) * t).sin() + (2.0 * std::f64::consts::PI * 900.0 * t).sin())
        .collect();
    let resampled = resample_to_angle(&time, &signal, &speed, None, &AngleResampling::default()).unwrap();
    let spectrum = order_spectrum(&resampled, (590.0, 610.0), SpectrumWindow::Hann).unwrap();
    let (_, folded) = spectrum.peak_near(26.0, 1.0).unwrap();
    let (_, order_1) = spectrum.peak_near(1.0, 0.05).unwrap();
    println!("order 1 {order_1:.5}, around order 26 (the fold of 900 Hz) {folded:.2e}");
    assert!((order_1 - 1.0).abs() < 1e-3 && folded < 1e-4, "{order_1} {folded}");
}

/// Acceptance: the order spectrum of a constant-speed segment of ≥ 100 revolutions puts every
/// order's amplitude within 0.5 % (flat-top window) and its peak at the right order to 0.01.
#[test]
fn order_spectrum_of_a_steady_segment() {
    let rpm = 611.3; // not a round number: the orders fall on no round frequency
    let samples = 11 * SAMPLE_RATE as usize; // 112 revolutions
    let time: Vec<f64> = (0..samples).map(|i| i as f64 / SAMPLE_RATE).collect();
    let speed = vec![rpm_to_rad_s(rpm); samples];
    let noise = noise(samples, 3);
    let signal: Vec<f64> = time
        .iter()
        .zip(&noise)
        .map(|(&t, eta)| {
            let theta = rpm_to_rad_s(rpm) * t;
            2.0 + (0..5).map(|k| AMPLITUDES[k] * ((k + 1) as f64 * theta + PHASES[k]).sin()).sum::<f64>() + eta
        })
        .collect();
    let resampled = resample_to_angle(&time, &signal, &speed, None, &AngleResampling::default()).unwrap();
    let spectrum = order_spectrum(&resampled, (rpm - 1.0, rpm + 1.0), SpectrumWindow::FlatTop).unwrap();
    assert!(spectrum.revolutions >= 100, "{} revolutions", spectrum.revolutions);
    for (k, truth) in AMPLITUDES.iter().enumerate() {
        let order = (k + 1) as f64;
        let (at, peak) = spectrum.peak_near(order, 0.5).unwrap();
        println!("order {order}: peak {peak:.5} (truth {truth}) at order {at:.4}");
        assert!((peak / truth - 1.0).abs() < 0.005, "order {order}: {peak} vs {truth}");
        assert!((at - order).abs() <= 0.01, "order {order} peaks at {at}");
    }
}

/// In the angle domain the run-down's orders stay sharp however fast the speed falls: the
/// spectrum of 1050 → 500 rev/min (≈ 48 revolutions in ≈ 4.3 s) peaks exactly at every order,
/// with the amplitude the flat-top window averages the swing to.
#[test]
fn order_spectrum_of_a_run_down_stays_sharp() {
    let [time, signal, speed, angle] = known_answer();
    let resampled = resample_to_angle(&time, &signal, &speed, Some(&angle), &AngleResampling::default()).unwrap();
    let spectrum = order_spectrum(&resampled, (500.0, 1100.0), SpectrumWindow::FlatTop).unwrap();
    let len = spectrum.revolutions * resampled.samples_per_revolution;
    let first = resampled.time.iter().position(|&t| t == spectrum.time.0).unwrap();
    let window = SpectrumWindow::FlatTop.periodic(len);
    for k in 0..5 {
        let order = (k + 1) as f64;
        let averaged: f64 = (0..len).map(|j| window[j] * amplitude(k, resampled.time[first + j])).sum::<f64>()
            / window.iter().sum::<f64>();
        let (at, peak) = spectrum.peak_near(order, 0.5).unwrap();
        println!(
            "run-down 1050 → 500 rev/min, order {order}: {peak:.5} (window average {averaged:.5}) at order {at:.4}"
        );
        assert!((at - order).abs() < 1e-9, "order {order} peaks at {at}");
        assert!((peak / averaged - 1.0).abs() < 0.005, "order {order}: {peak} vs {averaged}");
    }
}

/// The rpm–order map: a row per frame, speeds falling, the orders' ridges where they belong.
#[test]
fn rpm_order_map_has_the_orders_ridges() {
    let [time, signal, speed, angle] = known_answer();
    let resampled = resample_to_angle(&time, &signal, &speed, Some(&angle), &AngleResampling::default()).unwrap();
    let map = rpm_order_map(&resampled, 8, 2, 10.0).unwrap();
    assert_eq!(map.order.len(), 81);
    assert!(map.rpm.windows(2).all(|w| w[1] < w[0]), "speeds fall");
    for (row, &t) in map.amplitude.iter().zip(&map.time) {
        for k in 0..5 {
            let a = row[8 * (k + 1)];
            // The Hann frame averages the swing over 8 revolutions: well within 5 %.
            assert!((a / amplitude(k, t) - 1.0).abs() < 0.05, "t {t}, order {}: {a}", k + 1);
        }
        assert!(row[8 * 7] < 0.01, "order 7 is not in the signal: {}", row[56]);
    }
}

/// Angle-domain order tracks on the known-answer run-down, with the errors of the three
/// methods side by side.
#[test]
fn angle_domain_tracks_of_the_run_down() {
    let [time, signal, speed, angle] = known_answer();
    let tracks = angle_order_tracks(&time, &signal, &speed, Some(&angle), 5, &AngleTrackConfig::default()).unwrap();
    for floor in [120.0, 300.0] {
        let (errors, rows) = worst_errors(&tracks, 5, floor);
        print_errors(&format!("angle domain, 8 rev frames, above {floor:.0} rev/min ({rows}):"), &errors);
        for (k, (amp, phase)) in errors.iter().enumerate() {
            assert!(*amp < 0.01 && *phase < 0.01, "above {floor}: order {}: {amp} {phase}", k + 1);
        }
    }
    let integrated = angle_order_tracks(&time, &signal, &speed, None, 5, &AngleTrackConfig::default()).unwrap();
    assert_eq!(integrated.time.len(), tracks.time.len());
}

/// `brake-corner analyze --method stft|vkf|angle` on the known-answer run-down.
#[cfg(feature = "cli")]
mod command {
    use super::*;
    use brake_corner::analysis::signals::Table;
    use std::path::{Path, PathBuf};
    use std::process::Command;

    fn analyze(args: &[&str]) -> (bool, String, String) {
        let out = Command::new(env!("CARGO_BIN_EXE_brake-corner")).arg("analyze").args(args).output().unwrap();
        (out.status.success(), String::from_utf8_lossy(&out.stdout).into(), String::from_utf8_lossy(&out.stderr).into())
    }

    fn write_known_answer(dir: &Path) -> PathBuf {
        let [time, signal, speed, angle] = known_answer();
        let names = ["time", "T_norm", "omega1", "theta1"].map(String::from).to_vec();
        let path = dir.join("run-down.csv");
        Table::new(names, vec![time, signal, speed, angle]).unwrap().write_csv(&path).unwrap();
        path
    }

    /// The same columns from every method, and the printed table at 975 rev/min within 1 %
    /// of the truth there (1050 → 975 rev/min takes 0.588 s) from the Vold–Kalman and the
    /// angle domain; the STFT's 5 Hz band is too narrow for this sweep rate (order 5 reads
    /// ≈ 10 % low), so its row is only printed.
    #[test]
    fn every_method_writes_the_same_columns() {
        let dir = tempfile::tempdir().unwrap();
        let input = write_known_answer(dir.path());
        let t_975 = (RUN_DOWN.start - 975.0) / (RUN_DOWN.start - RUN_DOWN.end) * RUN_DOWN.duration;
        for method in ["stft", "vkf", "angle"] {
            let out = dir.path().join(format!("{method}.csv"));
            let (ok, stdout, stderr) = analyze(&[
                input.to_str().unwrap(),
                "--method",
                method,
                "--csv",
                out.to_str().unwrap(),
                "--angle",
                "theta1",
                "--phases",
            ]);
            assert!(ok, "{method}: {stderr}");
            println!("{stdout}");
            let tracks = Table::read_csv(&out).unwrap();
            let mut names = vec!["time".to_string(), "rpm".to_string()];
            names.extend((1..=5).map(|n| format!("order{n}")));
            names.extend((1..=5).map(|n| format!("phase{n}")));
            assert_eq!(tracks.names(), names, "{method}");
            let row_975 = stdout.lines().find(|l| l.trim_start().starts_with("975.0")).unwrap();
            let values: Vec<f64> = row_975.split_whitespace().skip(1).map(|v| v.parse().unwrap()).collect();
            for (k, a) in values.iter().enumerate().filter(|_| method != "stft") {
                let truth = amplitude(k, t_975);
                assert!((a / truth - 1.0).abs() < 0.01, "{method}: {row_975}");
            }
        }
    }

    #[test]
    fn settings_that_do_not_apply_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let input = write_known_answer(dir.path());
        let input = input.to_str().unwrap();
        let (ok, _, stderr) = analyze(&[input, "--method", "angle", "--bandwidth", "3"]);
        assert!(!ok && stderr.contains("--bandwidth has no meaning"), "{stderr}");
        let (ok, _, stderr) = analyze(&[input, "--method", "vkf", "--filter-order", "4"]);
        assert!(!ok && stderr.contains("filter order 4"), "{stderr}");
        let (ok, _, stderr) = analyze(&[input, "--method", "fft"]);
        assert!(!ok && stderr.contains("stft, vkf, angle"), "{stderr}");
        let (ok, _, stderr) = analyze(&[input, "--method", "angle", "--orders", "40"]);
        assert!(!ok && stderr.contains("Nyquist order"), "{stderr}");
    }
}
