//! Order tracking beyond the STFT (issue 16) against known answers: Vold–Kalman envelopes of a
//! fast synthetic run-down and of two crossing shafts, and its agreement with the STFT tracker
//! on the paper's stop (docs/order-tracking.md).

use brake_corner::analysis::orders::{order_tracks, wrap_phase, OrderConfig, OrderTracks};
use brake_corner::analysis::regimes::ContactKind;
use brake_corner::analysis::signals::RunDown;
use brake_corner::analysis::stft::StftConfig;
use brake_corner::analysis::vold_kalman::{vkf_order_tracks, vold_kalman, TrackedOrder, VkfConfig};
use brake_corner::model::{rpm_to_rad_s, Params};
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
const RUN_DOWN: Ramp = Ramp {
    start: 1050.0,
    end: 30.0,
    duration: 8.0,
};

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
            let orders: f64 = (0..5)
                .map(|k| amplitude(k, t) * ((k + 1) as f64 * theta + PHASES[k]).sin())
                .sum();
            2.0 + orders + eta
        })
        .collect();
    [time, signal, speed, angle]
}

/// Worst relative amplitude error and worst phase error [rad] of every order over the rows
/// of `tracks` above `min_rpm` (true speed at the row's time); also the rows' count.
fn worst_errors(tracks: &OrderTracks, orders: usize, min_rpm: f64) -> (Vec<(f64, f64)>, usize) {
    let rows: Vec<usize> = (0..tracks.time.len())
        .filter(|&i| RUN_DOWN.rpm(tracks.time[i]) > min_rpm)
        .collect();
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
            stft: StftConfig {
                window_len: stft_window,
                ..StftConfig::default()
            },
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
    let vkf = vkf_order_tracks(
        &time,
        &signal,
        &speed,
        Some(&angle),
        5,
        16,
        &VkfConfig::default(),
    )
    .unwrap();
    let (errors, _) = worst_errors(&vkf, 3, 60.0);
    print_errors("Vold–Kalman 2 Hz, p = 2, above 60 rev/min:", &errors);
    for (k, (amp, _)) in errors.iter().enumerate() {
        assert!(*amp < 0.02, "order {}: amplitude error {amp}", k + 1);
    }
    // The speed integrated by the tracker instead of the exact angle changes nothing that shows.
    let integrated =
        vkf_order_tracks(&time, &signal, &speed, None, 5, 16, &VkfConfig::default()).unwrap();
    let (errors, _) = worst_errors(&integrated, 3, 60.0);
    assert!(errors.iter().all(|(amp, _)| *amp < 0.02), "{errors:?}");
}

/// Acceptance: order 2 of the rotor and order 1 of a second shaft whose speed sweeps up through
/// twice the rotor's are kept apart within 2 % outside ±0.2 s of the crossing; tracked one at
/// a time, they are not (the premise: the joint solve is what separates them).
#[test]
fn crossing_orders_of_two_shafts_are_kept_apart() {
    let second = Ramp {
        start: 600.0,
        end: 1800.0,
        duration: RUN_DOWN.duration,
    };
    // 2·(1050 − 127.5 t) = 600 + 150 t.
    let crossing = (2.0 * RUN_DOWN.start - second.start)
        / (2.0 * (RUN_DOWN.start - RUN_DOWN.end) / RUN_DOWN.duration
            + (second.end - second.start) / second.duration);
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
            2.0 + truth(1, t) * (2.0 * rotor[i] + PHASES[1]).sin()
                + truth(0, t) * (shaft[i] + PHASES[0]).sin()
                + eta
        })
        .collect();
    let orders = [
        TrackedOrder {
            shaft: 0,
            order: 2.0,
        },
        TrackedOrder {
            shaft: 1,
            order: 1.0,
        },
    ];
    let config = VkfConfig::default();
    let joint = vold_kalman(&signal, SAMPLE_RATE, &[&rotor, &shaft], &orders, &config).unwrap();
    let alone: Vec<_> = orders
        .iter()
        .map(|order| {
            vold_kalman(&signal, SAMPLE_RATE, &[&rotor, &shaft], &[*order], &config).unwrap()
        })
        .collect();
    let truths = [1, 0];
    let worst = |away: f64, error: &dyn Fn(usize, usize) -> f64| {
        (0..2)
            .map(|k| {
                (0..samples)
                    .step_by(8)
                    .filter(|&i| (time[i] - crossing).abs() > away)
                    .map(|i| error(k, i))
                    .fold(0.0, f64::max)
            })
            .collect::<Vec<f64>>()
    };
    let joint_error = worst(0.2, &|k, i| {
        (joint.amplitude(k, i) / truth(truths[k], time[i]) - 1.0).abs()
    });
    let alone_error = worst(0.2, &|k, i| {
        (alone[k].amplitude(0, i) / truth(truths[k], time[i]) - 1.0).abs()
    });
    let joint_phase = worst(0.2, &|k, i| {
        wrap_phase(joint.phase(k, i) - PHASES[truths[k]]).abs()
    });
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
        assert!(
            alone_error[k] > 0.1,
            "tracked alone, component {k} should suffer: {}",
            alone_error[k]
        );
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
    assert!(cores.len() >= 2, "{}", table.to_text());
    let vkf = vold_kalman(
        &t_norm,
        2048.0,
        &[&column("theta1")],
        &TrackedOrder::first_orders(5),
        &VkfConfig::default(),
    )
    .unwrap();
    for window in [2048, 4096] {
        let config = OrderConfig {
            stft: StftConfig {
                window_len: window,
                ..StftConfig::default()
            },
            ..OrderConfig::default()
        };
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
