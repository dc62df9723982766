//! Order tracks against known answers (synthetic run-downs), streaming against batch, and
//! the `analyze` command.

use brake_corner::analysis::orders::{
    order_tracks, order_tracks_with_angle, wrap_phase, Bandwidth, OrderConfig, OrderTracker, OrderTracks,
};
use brake_corner::analysis::signals::{RunDown, Table};
use brake_corner::analysis::stft::{spectrogram, StftConfig};
use brake_corner::paper::TABLE_2_RPM;

const AMPLITUDES: [f64; 5] = [1.0, 0.7, 0.45, 0.3, 0.2];
const PHASES: [f64; 5] = [0.3, -1.2, 2.0, -2.6, 0.9];

/// Orders 1..5 on an offset of 2 (like T̄), white noise σ = 0.3 % of the largest amplitude.
fn run_down(sample_rate: f64, duration: f64, rpm_end: f64) -> RunDown {
    RunDown {
        sample_rate,
        duration,
        rpm_start: 1050.0,
        rpm_end,
        amplitudes: AMPLITUDES.to_vec(),
        phases: PHASES.to_vec(),
        offset: 2.0,
        noise_sigma: 0.003 * AMPLITUDES[0],
        seed: 20120601,
    }
}

/// Worst relative amplitude error and worst phase error [rad] of every order above `min_rpm`.
fn worst_errors(tracks: &OrderTracks, min_rpm: f64) -> Vec<(f64, f64)> {
    let frames: Vec<usize> = (0..tracks.rpm.len()).filter(|&i| tracks.rpm[i] > min_rpm).collect();
    assert!(frames.len() > 100, "only {} frames above {min_rpm} rev/min", frames.len());
    (0..AMPLITUDES.len())
        .map(|k| {
            frames.iter().fold((0.0f64, 0.0f64), |(amp, phase), &i| {
                let amp_error = (tracks.amp[k][i] / AMPLITUDES[k] - 1.0).abs();
                let phase_error = wrap_phase(tracks.phase[k][i] - PHASES[k]).abs();
                (amp.max(amp_error), phase.max(phase_error))
            })
        })
        .collect()
}

fn tracks_of(signal: &RunDown, config: &OrderConfig) -> OrderTracks {
    let [time, x, speed, _] = signal.columns();
    order_tracks(&time, &x, &speed, config).unwrap()
}

fn print_errors(title: &str, errors: &[(f64, f64)]) {
    println!("{title}");
    for (k, (amp, phase)) in errors.iter().enumerate() {
        println!("  order {}: amplitude {:.3} %, phase {:.4} rad", k + 1, 100.0 * amp, phase);
    }
}

#[test]
fn known_answer_run_down_4096_hz() {
    let tracks = tracks_of(&run_down(4096.0, 60.0, 30.0), &OrderConfig::default());
    let errors = worst_errors(&tracks, 480.0);
    print_errors("4096 Hz, 60 s run-down, default settings, above 480 rev/min:", &errors);
    for (k, (amp, phase)) in errors.iter().enumerate() {
        let tolerance = if k < 3 { 0.01 } else { 0.02 };
        assert!(*amp < tolerance, "order {}: amplitude error {amp}", k + 1);
        assert!(*phase < 0.05, "order {}: phase error {phase}", k + 1);
    }
}

/// The paper's stop is sampled at 2048 Hz and lasts ≈ 20 s: 4096 points are a 2 s window in
/// which order 5 sweeps ≈ 9 Hz, more than the 5 Hz band. The loss is reported (and must
/// exist, or this test's premise is wrong); a 1 s window (2048 points) fixes it.
#[test]
fn paper_stop_needs_a_one_second_window() {
    let stop = run_down(2048.0, 20.0, 0.0);
    let paper = worst_errors(&tracks_of(&stop, &OrderConfig::default()), 480.0);
    print_errors("2048 Hz, 20 s stop, 4096-point (2 s) window, 5 Hz band, above 480 rev/min:", &paper);
    assert!(paper[4].0 > 0.02 && paper[4].1 > 0.05, "expected a visible loss at order 5: {:?}", paper[4]);

    let one_second =
        OrderConfig { stft: StftConfig { window_len: 2048, ..StftConfig::default() }, ..OrderConfig::default() };
    let fixed = worst_errors(&tracks_of(&stop, &one_second), 480.0);
    print_errors("same stop, 2048-point (1 s) window, 5 Hz band:", &fixed);
    for (k, (amp, phase)) in fixed.iter().enumerate() {
        let tolerance = if k < 3 { 0.01 } else { 0.02 };
        assert!(*amp < tolerance && *phase < 0.05, "order {}: {amp} {phase}", k + 1);
    }
}

/// A steady sinusoid at order n reads its amplitude whatever its offset from the bins.
#[test]
fn steady_orders_read_their_amplitude() {
    for rpm in [600.0, 611.3, 777.7, 1000.0, 1022.5] {
        let steady =
            RunDown { rpm_start: rpm, rpm_end: rpm, noise_sigma: 0.0, duration: 3.0, ..run_down(4096.0, 3.0, rpm) };
        let tracks = tracks_of(&steady, &OrderConfig::default());
        for (k, truth) in AMPLITUDES.iter().enumerate() {
            for a in &tracks.amp[k] {
                assert!((a / truth - 1.0).abs() < 2e-3, "{rpm} rev/min, order {}: {a} vs {truth}", k + 1);
            }
        }
    }
}

#[test]
fn table_2_speeds_interpolate_the_run_down() {
    let tracks = tracks_of(&run_down(4096.0, 60.0, 30.0), &OrderConfig::default());
    for rpm in TABLE_2_RPM {
        let amplitudes = tracks.amplitudes_at(rpm).unwrap();
        for (a, truth) in amplitudes.iter().zip(AMPLITUDES) {
            assert!((a / truth - 1.0).abs() < 0.01, "{rpm} rev/min: {a} vs {truth}");
        }
    }
    assert!(tracks.amplitudes_at(1100.0).is_none());
}

#[test]
fn streaming_in_any_chunks_equals_batch() {
    let signal = run_down(2048.0, 6.0, 800.0);
    let config = OrderConfig {
        stft: StftConfig { window_len: 1024, hop: 37, ..StftConfig::default() },
        ..OrderConfig::default()
    };
    let batch = tracks_of(&signal, &config);
    let mut tracker = OrderTracker::new(&config, 2048.0).unwrap();
    let mut frames = Vec::new();
    for s in signal.samples() {
        frames.extend(tracker.push(s.time, s.signal, s.speed).unwrap());
    }
    assert_eq!(frames.len(), batch.time.len());
    for (i, frame) in frames.iter().enumerate() {
        assert_eq!(frame.time, batch.time[i]);
        assert_eq!(frame.rpm, batch.rpm[i]);
        for k in 0..5 {
            assert_eq!(frame.amplitude[k], batch.amp[k][i]);
            assert_eq!(frame.phase[k], batch.phase[k][i]);
        }
    }
    assert!((tracker.lag_seconds() - 0.25).abs() < 1e-12);
    assert_eq!(tracker.frequency_resolution(), 2.0);
}

#[test]
fn measured_angle_gives_the_integrated_phases() {
    let signal = run_down(4096.0, 5.0, 900.0);
    let [time, x, speed, angle] = signal.columns();
    let integrated = order_tracks(&time, &x, &speed, &OrderConfig::default()).unwrap();
    let measured = order_tracks_with_angle(&time, &x, &speed, &angle, &OrderConfig::default()).unwrap();
    for (a, b) in integrated.phase.iter().flatten().zip(measured.phase.iter().flatten()) {
        assert!(wrap_phase(a - b).abs() < 1e-9, "{a} {b}");
    }
}

#[test]
fn peaks_are_taken_where_the_orders_are_separated() {
    let config = OrderConfig::default();
    // 5 Hz band, Hamming main lobe 4 Hz at 4096 points / 4096 Hz: f1 >= 2.5 + 2 Hz.
    assert!((config.separated_above_rpm(4096.0) - 270.0).abs() < 1e-9);
    let tracks = tracks_of(&run_down(4096.0, 60.0, 30.0), &config);
    // Below the separation speed the bands sum neighbouring orders and the tracks rise.
    let (rpm, _) = tracks.peak(1, 0.0).unwrap();
    assert!(rpm < 270.0, "{rpm}");
    for (k, truth) in AMPLITUDES.iter().enumerate() {
        let (_, peak) = tracks.peak(k + 1, config.separated_above_rpm(4096.0)).unwrap();
        assert!((peak / truth - 1.0).abs() < 0.02, "order {}: {peak}", k + 1);
    }
    let wide = OrderConfig { bandwidth: Bandwidth::PercentOfOrder { percent: 40.0, min_hz: 5.0 }, ..config };
    assert_eq!(wide.separated_above_rpm(4096.0), f64::INFINITY);
}

#[test]
fn order_proportional_band_is_an_option() {
    let config =
        OrderConfig { bandwidth: Bandwidth::PercentOfOrder { percent: 30.0, min_hz: 5.0 }, ..OrderConfig::default() };
    let errors = worst_errors(&tracks_of(&run_down(4096.0, 60.0, 30.0), &config), 600.0);
    for (k, (amp, _)) in errors.iter().enumerate() {
        assert!(*amp < 0.02, "order {}: {amp}", k + 1);
    }
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let [mut time, mut x, speed, _] = run_down(4096.0, 2.0, 1000.0).columns();
    let config = OrderConfig::default();
    assert!(order_tracks(&time[..100], &x[..100], &speed[..100], &config).is_err());
    assert!(order_tracks(&time, &x[1..], &speed, &config).is_err());
    assert!(order_tracks(&time, &x, &speed[1..], &config).is_err());
    x[5000] = f64::NAN;
    let e = order_tracks(&time, &x, &speed, &config).unwrap_err();
    assert_eq!(e.sample_index(), Some(5000));
    x[5000] = 0.0;
    time[6000] = time[5999];
    let e = order_tracks(&time, &x, &speed, &config).unwrap_err();
    assert_eq!(e.sample_index(), Some(6000), "{e}");
    assert!(order_tracks(&time, &x, &speed, &OrderConfig { orders: 0, ..config.clone() }).is_err());
    assert!(OrderTracker::new(&config, 0.0).is_err());
    let mut tracker = OrderTracker::new(&config, 4096.0).unwrap();
    tracker.push(0.0, 1.0, 100.0).unwrap();
    assert!(tracker.push(0.0, 1.0, 100.0).is_err());
}

#[test]
fn spectrogram_peaks_at_the_orders() {
    let steady = RunDown { rpm_start: 600.0, rpm_end: 600.0, ..run_down(4096.0, 2.0, 600.0) };
    let [time, x, _, _] = steady.columns();
    let map = spectrogram(&time, &x, &StftConfig::default(), Some(100.0)).unwrap();
    assert_eq!(map.frequency.len(), 101);
    assert_eq!(map.time[0], time[2048]);
    // 600 rev/min: orders at 10, 20, ... Hz, on bins; the offset is not removed here.
    for (k, truth) in AMPLITUDES.iter().enumerate() {
        let a = map.amplitude[0][10 * (k + 1)];
        assert!((a / truth - 1.0).abs() < 0.01, "order {}: {a}", k + 1);
    }
    assert!((map.amplitude[0][0] - 2.0).abs() < 0.01);
}

mod command {
    use super::*;
    use std::path::{Path, PathBuf};
    use std::process::Command;

    fn analyze(args: &[&str]) -> (bool, String, String) {
        let out = Command::new(env!("CARGO_BIN_EXE_brake-corner")).arg("analyze").args(args).output().unwrap();
        (out.status.success(), String::from_utf8_lossy(&out.stdout).into(), String::from_utf8_lossy(&out.stderr).into())
    }

    fn write_run_down(dir: &Path) -> PathBuf {
        let [time, x, speed, angle] = run_down(4096.0, 60.0, 30.0).columns();
        let table =
            Table::new(["time", "T_norm", "omega1", "theta1"].map(String::from).to_vec(), vec![time, x, speed, angle])
                .unwrap();
        let path = dir.join("run-down.csv");
        table.write_csv(&path).unwrap();
        path
    }

    #[test]
    fn writes_tracks_and_prints_the_order_table() {
        let dir = tempfile::tempdir().unwrap();
        let input = write_run_down(dir.path());
        let out = dir.path().join("tracks.csv");
        let (ok, stdout, stderr) =
            analyze(&[input.to_str().unwrap(), "--csv", out.to_str().unwrap(), "--angle", "theta1", "--phases"]);
        assert!(ok, "{stderr}");
        println!("{stdout}");
        let tracks = Table::read_csv(&out).unwrap();
        let names = ["time", "rpm", "order1", "order2", "order3", "order4", "order5", "phase1"];
        assert_eq!(&tracks.names()[..8], names);
        let row_975 = stdout.lines().find(|l| l.trim_start().starts_with("975.0")).unwrap();
        let values: Vec<f64> = row_975.split_whitespace().skip(1).map(|v| v.parse().unwrap()).collect();
        for (a, truth) in values.iter().zip(AMPLITUDES) {
            assert!((a / truth - 1.0).abs() < 0.01, "{row_975}");
        }
    }

    #[test]
    fn errors_name_what_is_wrong() {
        let dir = tempfile::tempdir().unwrap();
        let input = write_run_down(dir.path());
        let input = input.to_str().unwrap();
        let (ok, _, stderr) = analyze(&[input, "--signal", "torque"]);
        assert!(!ok && stderr.contains("no column `torque`") && stderr.contains("T_norm, omega1"), "{stderr}");
        let (ok, _, stderr) = analyze(&["/nonexistent/run.csv"]);
        assert!(!ok && stderr.contains("/nonexistent/run.csv"), "{stderr}");
        let (ok, _, stderr) = analyze(&[input, "--orders", "five"]);
        assert!(!ok && stderr.contains("'five' for '--orders"), "{stderr}");
        let (ok, _, stderr) = analyze(&[input, "--window", "1000000"]);
        assert!(!ok && stderr.contains("fewer than one window"), "{stderr}");
        let short = dir.path().join("gap.csv");
        // Sample 10 (line 12) is 0.2 s late on a 0.5 s grid.
        let rows: String =
            (0..40).map(|i| format!("{},1,1\n", i as f64 * 0.5 + if i == 10 { 0.2 } else { 0.0 })).collect();
        std::fs::write(&short, format!("time,T_norm,omega1\n{rows}")).unwrap();
        let (ok, _, stderr) = analyze(&[short.to_str().unwrap(), "--window", "4", "--hop", "1"]);
        assert!(!ok && stderr.contains("gap.csv:12:"), "{stderr}");
    }
}
