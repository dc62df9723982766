//! `cargo bench --bench orders`: the order tracker against scipy's ShortTimeFFT plus the same
//! band integration in numpy (benches/orders_scipy.py), on one 4M-sample run-down, and the
//! block-wise Vold–Kalman beside them.
//!
//! The signal is written once to a binary file; then, each timed on that file:
//! - Rust streaming: a child process (this executable again) reads the file in 64k-sample
//!   chunks and pushes every sample through `OrderTracker`; its peak memory is the child's
//!   VmHWM, so nothing the parent holds counts;
//! - Rust batch: `order_tracks` over the whole signal in memory;
//! - Python: `orders_scipy.py` run by $BRAKE_PYTHON (default `.venv/bin/python` in the repo),
//!   peak memory from getrusage;
//! - Rust Vold–Kalman: another child streams the file through `BlockVoldKalman` (5 orders and
//!   the offset, the default 2 Hz band), integrating the speed to the angle as it goes, and
//!   writes every knot; its knots are checked against the run-down's true amplitudes.
//!
//! The tracks of the STFT and scipy are compared (they must agree), then the ratio is printed.

use std::fs::File;
use std::io::{BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::time::Instant;

use brake_corner::analysis::orders::{order_tracks, Bandwidth, OrderConfig, OrderFrame, OrderTracker};
use brake_corner::analysis::signals::RunDown;
use brake_corner::analysis::vold_kalman::{BlockVoldKalman, TrackedOrder, VkfConfig};
use brake_corner::model::rad_s_to_rpm;

const SAMPLES: usize = 4 << 20;
const SAMPLE_RATE: f64 = 4096.0;
const CHUNK: usize = 1 << 16;
const CHILD_ENV: &str = "BRAKE_ORDERS_BENCH_STREAM";
const VKF_CHILD_ENV: &str = "BRAKE_ORDERS_BENCH_VKF";
/// The acceptance's goals for the Vold–Kalman of 4 M samples.
const VKF_GOAL_SECONDS: f64 = 5.0;
const VKF_GOAL_MB: f64 = 1024.0;

fn run_down() -> RunDown {
    RunDown {
        sample_rate: SAMPLE_RATE,
        duration: SAMPLES as f64 / SAMPLE_RATE,
        rpm_start: 1050.0,
        rpm_end: 30.0,
        amplitudes: vec![1.0, 0.7, 0.45, 0.3, 0.2],
        phases: vec![0.3, -1.2, 2.0, -2.6, 0.9],
        offset: 2.0,
        noise_sigma: 0.003,
        seed: 4,
    }
}

fn main() -> ExitCode {
    let result = match (std::env::var(CHILD_ENV), std::env::var(VKF_CHILD_ENV)) {
        (Ok(paths), _) => stream_child(&paths),
        (_, Ok(paths)) => vkf_child(&paths),
        _ => compare(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("orders bench: {message}");
            ExitCode::FAILURE
        }
    }
}

fn compare() -> Result<(), String> {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = repo.join("target").join("bench-orders");
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let signal_path = dir.join("signal.f64");
    write_signal(&signal_path).map_err(|e| format!("{}: {e}", signal_path.display()))?;
    let config = OrderConfig::default();
    let Bandwidth::Constant(bandwidth) = config.bandwidth else {
        return Err("the script takes a constant band only".into());
    };
    println!(
        "order tracks of a {SAMPLES}-sample run-down ({} s at {SAMPLE_RATE} Hz), window {}, hop {}, {} orders, {bandwidth} Hz band",
        SAMPLES as f64 / SAMPLE_RATE,
        config.stft.window_len,
        config.stft.hop,
        config.orders
    );

    // Rust, streaming, in its own process.
    let rust_tracks = dir.join("tracks-rust.f64");
    let report = run_child(CHILD_ENV, &signal_path, &rust_tracks)?;
    let stream_seconds = field(&report, "seconds")?;
    let stream_hwm_mb = field(&report, "vmhwm_mb")?;
    println!("rust streaming : {stream_seconds:8.3} s, peak memory (VmHWM) {stream_hwm_mb:6.1} MB");

    // Rust, batch, in memory.
    let (signal, speed) = read_signal(&signal_path).map_err(|e| e.to_string())?;
    let time: Vec<f64> = (0..signal.len()).map(|i| i as f64 / SAMPLE_RATE).collect();
    let start = Instant::now();
    let batch = order_tracks(&time, &signal, &speed, &config).map_err(|e| e.to_string())?;
    let batch_seconds = start.elapsed().as_secs_f64();
    println!("rust batch     : {batch_seconds:8.3} s ({} frames)", batch.time.len());
    drop((signal, speed, time));

    // Python: scipy ShortTimeFFT + numpy bands.
    let python = std::env::var_os("BRAKE_PYTHON").map(PathBuf::from).unwrap_or_else(|| repo.join(".venv/bin/python"));
    let python_tracks = dir.join("tracks-scipy.f64");
    let script = repo.join("benches").join("orders_scipy.py");
    let wall = Instant::now();
    let output = Command::new(&python)
        .arg(&script)
        .arg(&signal_path)
        .arg(&python_tracks)
        .args(
            [SAMPLE_RATE, config.stft.window_len as f64, config.stft.hop as f64, config.orders as f64, bandwidth]
                .map(|v| v.to_string()),
        )
        .output()
        .map_err(|e| format!("cannot run {} (set BRAKE_PYTHON): {e}", python.display()))?;
    let wall = wall.elapsed().as_secs_f64();
    if !output.status.success() {
        return Err(format!("{} failed: {}", script.display(), String::from_utf8_lossy(&output.stderr)));
    }
    let report = String::from_utf8_lossy(&output.stdout).to_string();
    let scipy_seconds = field(&report, "seconds")?;
    let scipy_mb = field(&report, "peak_rss_mb")?;
    let loaded_mb = field(&report, "rss_after_load_mb")?;
    println!(
        "scipy + numpy  : {scipy_seconds:8.3} s ({wall:.2} s with start-up), peak RSS {scipy_mb:6.1} MB ({loaded_mb:.1} MB after import and load)"
    );

    let difference = max_difference(&read_f64(&rust_tracks)?, &read_f64(&python_tracks)?, config.orders)?;
    println!("largest track difference rust vs scipy: amplitude {:.2e}, phase {:.2e} rad", difference.0, difference.1);
    if difference.0 > 1e-9 || difference.1 > 1e-6 {
        return Err("the Rust and the scipy tracks disagree: the comparison is not like for like".into());
    }
    println!(
        "speed-up over scipy: streaming {:.1}x, batch {:.1}x (goal >= 5x); streaming memory {stream_hwm_mb:.1} MB (goal < 50 MB)",
        scipy_seconds / stream_seconds,
        scipy_seconds / batch_seconds
    );

    // Rust, block-wise Vold–Kalman, streaming in its own process.
    let knots_path = dir.join("knots-vkf.f64");
    let report = run_child(VKF_CHILD_ENV, &signal_path, &knots_path)?;
    let (vkf_seconds, vkf_mb) = (field(&report, "seconds")?, field(&report, "vmhwm_mb")?);
    println!(
        "rust Vold-Kalman: {vkf_seconds:8.3} s, peak memory (VmHWM) {vkf_mb:6.1} MB, {} knots every {} samples, blocks of {} knots ({:.1}x the STFT streaming time; goal < {VKF_GOAL_SECONDS} s, < {VKF_GOAL_MB} MB)",
        field(&report, "knots")?,
        field(&report, "spacing")?,
        field(&report, "block")?,
        vkf_seconds / stream_seconds
    );
    let (amplitude_error, phase_error) = vkf_errors(&read_f64(&knots_path)?, config.orders)?;
    println!(
        "Vold-Kalman against the run-down's truth above 120 rev/min: amplitude {:.3} %, phase {:.4} rad",
        100.0 * amplitude_error,
        phase_error
    );
    if vkf_seconds > VKF_GOAL_SECONDS || vkf_mb > VKF_GOAL_MB {
        println!("(the Vold-Kalman missed its goal on this machine)");
    }
    Ok(())
}

/// Runs this executable as a child with `env` set to the input and output paths; returns the
/// child's one-line JSON report.
fn run_child(env: &str, input: &Path, output: &Path) -> Result<String, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let child = Command::new(exe)
        .env(env, format!("{}\n{}", input.display(), output.display()))
        .output()
        .map_err(|e| format!("cannot start the child ({env}): {e}"))?;
    if !child.status.success() {
        return Err(format!("child ({env}) failed: {}", String::from_utf8_lossy(&child.stderr)));
    }
    Ok(String::from_utf8_lossy(&child.stdout).to_string())
}

/// Worst relative amplitude error and phase error of the knots (sample, then amplitude and
/// phase of every order) above 120 rev/min, against the run-down's constant orders.
fn vkf_errors(knots: &[f64], orders: usize) -> Result<(f64, f64), String> {
    let truth = run_down();
    let width = 1 + 2 * orders;
    if knots.is_empty() || !knots.len().is_multiple_of(width) {
        return Err(format!("{} values are no whole knots", knots.len()));
    }
    let mut worst: (f64, f64) = (0.0, 0.0);
    for knot in knots.chunks_exact(width) {
        let time = knot[0] / SAMPLE_RATE;
        if rad_s_to_rpm(truth.speed_at(time)) <= 120.0 || time > truth.duration {
            continue;
        }
        for n in 0..orders {
            worst.0 = worst.0.max((knot[1 + n] / truth.amplitudes[n] - 1.0).abs());
            let phase = brake_corner::analysis::orders::wrap_phase(knot[1 + orders + n] - truth.phases[n]);
            worst.1 = worst.1.max(phase.abs());
        }
    }
    Ok(worst)
}

/// Calls `visit(index, signal, speed)` for every sample of the file, read in chunks.
fn for_each_sample(path: &str, mut visit: impl FnMut(usize, f64, f64) -> Result<(), String>) -> Result<(), String> {
    let mut input = BufReader::new(File::open(path).map_err(|e| e.to_string())?);
    let mut bytes = vec![0u8; CHUNK * 16];
    let mut index = 0usize;
    loop {
        let read = read_full(&mut input, &mut bytes).map_err(|e| e.to_string())?;
        for pair in bytes[..read].chunks_exact(16) {
            let signal = f64::from_le_bytes(pair[..8].try_into().unwrap_or_default());
            let speed = f64::from_le_bytes(pair[8..].try_into().unwrap_or_default());
            visit(index, signal, speed)?;
            index += 1;
        }
        if read < bytes.len() {
            return Ok(());
        }
    }
}

/// The child: stream the file through the tracker, write the frames, report time and VmHWM.
fn stream_child(paths: &str) -> Result<(), String> {
    let (signal_path, tracks_path) = paths.split_once('\n').ok_or("bad child arguments")?;
    let start = Instant::now();
    let mut output = BufWriter::new(File::create(tracks_path).map_err(|e| e.to_string())?);
    let mut tracker = OrderTracker::new(&OrderConfig::default(), SAMPLE_RATE).map_err(|e| e.to_string())?;
    let mut frames = 0usize;
    for_each_sample(signal_path, |index, signal, speed| {
        if let Some(frame) = tracker.push(index as f64 / SAMPLE_RATE, signal, speed).map_err(|e| e.to_string())? {
            write_frame(&mut output, &frame).map_err(|e| e.to_string())?;
            frames += 1;
        }
        Ok(())
    })?;
    output.flush().map_err(|e| e.to_string())?;
    let seconds = start.elapsed().as_secs_f64();
    println!("{}", serde_json::json!({ "seconds": seconds, "vmhwm_mb": vm_hwm_mb()?, "frames": frames }));
    Ok(())
}

/// The Vold–Kalman child: stream the file through the block-wise solver (the angle the
/// trapezoidal integral of the speed), write every knot as sample, amplitudes, phases.
fn vkf_child(paths: &str) -> Result<(), String> {
    let (signal_path, knots_path) = paths.split_once('\n').ok_or("bad child arguments")?;
    let start = Instant::now();
    let mut output = BufWriter::new(File::create(knots_path).map_err(|e| e.to_string())?);
    let orders = TrackedOrder::first_orders(OrderConfig::default().orders);
    let highest = rad_s_to_rpm(run_down().speed_at(0.0)) / 60.0 * orders.len() as f64;
    let mut vkf =
        BlockVoldKalman::new(&VkfConfig::default(), SAMPLE_RATE, &orders, highest).map_err(|e| e.to_string())?;
    let (mut angle, mut previous_speed, mut knots) = (0.0, None, 0usize);
    let mut write = |knot: brake_corner::analysis::vold_kalman::Knot| -> Result<(), String> {
        let amplitudes = knot.envelopes.iter().map(|z| z.norm());
        let phases = knot.envelopes.iter().map(|z| z.arg());
        for value in std::iter::once(knot.sample as f64).chain(amplitudes).chain(phases) {
            output.write_all(&value.to_le_bytes()).map_err(|e| e.to_string())?;
        }
        knots += 1;
        Ok(())
    };
    for_each_sample(signal_path, |_, signal, speed| {
        if let Some(previous) = previous_speed {
            angle += 0.5 * (previous + speed) / SAMPLE_RATE;
        }
        previous_speed = Some(speed);
        vkf.push(signal, &[angle]).map_err(|e| e.to_string())?;
        vkf.drain().try_for_each(&mut write)
    })?;
    vkf.finish().map_err(|e| e.to_string())?.into_iter().try_for_each(&mut write)?;
    output.flush().map_err(|e| e.to_string())?;
    let seconds = start.elapsed().as_secs_f64();
    let (block, _) = vkf.block_knots();
    println!(
        "{}",
        serde_json::json!({
            "seconds": seconds,
            "vmhwm_mb": vm_hwm_mb()?,
            "knots": knots,
            "spacing": vkf.knot_spacing(),
            "block": block,
        })
    );
    Ok(())
}

fn write_frame(out: &mut impl Write, frame: &OrderFrame) -> std::io::Result<()> {
    for value in [frame.time, frame.rpm].iter().chain(&frame.amplitude).chain(&frame.phase) {
        out.write_all(&value.to_le_bytes())?;
    }
    Ok(())
}

fn write_signal(path: &Path) -> std::io::Result<()> {
    let mut out = BufWriter::new(File::create(path)?);
    for sample in run_down().samples() {
        out.write_all(&sample.signal.to_le_bytes())?;
        out.write_all(&sample.speed.to_le_bytes())?;
    }
    out.flush()
}

fn read_signal(path: &Path) -> Result<(Vec<f64>, Vec<f64>), String> {
    let values = read_f64(path)?;
    Ok(values.chunks_exact(2).map(|pair| (pair[0], pair[1])).unzip())
}

fn read_f64(path: &Path) -> Result<Vec<f64>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(bytes.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().unwrap_or_default())).collect())
}

/// Fills `buffer` as far as the input goes; returns the bytes read.
fn read_full(input: &mut impl Read, buffer: &mut [u8]) -> std::io::Result<usize> {
    let mut filled = 0;
    while filled < buffer.len() {
        match input.read(&mut buffer[filled..])? {
            0 => break,
            n => filled += n,
        }
    }
    Ok(filled)
}

/// Largest |amplitude| and |phase| difference (phase only where the order is not tiny).
fn max_difference(rust: &[f64], scipy: &[f64], orders: usize) -> Result<(f64, f64), String> {
    let width = 2 + 2 * orders;
    if rust.len() != scipy.len() || !rust.len().is_multiple_of(width) {
        return Err(format!("track files differ in size: {} vs {} values", rust.len(), scipy.len()));
    }
    let mut worst: (f64, f64) = (0.0, 0.0);
    for (r, s) in rust.chunks_exact(width).zip(scipy.chunks_exact(width)) {
        for n in 0..orders {
            let (ra, sa) = (r[2 + n], s[2 + n]);
            if ra.is_nan() != sa.is_nan() {
                return Err(format!("at t = {} s order {} is NaN in one only", r[0], n + 1));
            }
            if ra.is_nan() {
                continue;
            }
            worst.0 = worst.0.max((ra - sa).abs());
            if ra > 1e-3 {
                let phase = brake_corner::analysis::orders::wrap_phase(r[2 + orders + n] - s[2 + orders + n]);
                worst.1 = worst.1.max(phase.abs());
            }
        }
        worst.0 = worst.0.max((r[0] - s[0]).abs()).max((r[1] - s[1]).abs() * 1e-3);
    }
    Ok(worst)
}

/// A number from a one-line JSON report (the child's or the Python script's).
fn field(report: &str, name: &str) -> Result<f64, String> {
    serde_json::from_str::<serde_json::Value>(report.trim())
        .ok()
        .and_then(|v| v.get(name).and_then(serde_json::Value::as_f64))
        .ok_or_else(|| format!("no `{name}` in: {report}"))
}

fn vm_hwm_mb() -> Result<f64, String> {
    let status = std::fs::read_to_string("/proc/self/status").map_err(|e| e.to_string())?;
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map(|kb| kb / 1024.0)
        .ok_or_else(|| "no VmHWM in /proc/self/status".into())
}
