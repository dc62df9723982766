//! `cargo bench --bench orders`: the order tracker against scipy's ShortTimeFFT plus the same
//! band integration in numpy (benches/orders_scipy.py), on one 4M-sample run-down.
//!
//! The signal is written once to a binary file; then, each timed on that file:
//! - Rust streaming: a child process (this executable again) reads the file in 64k-sample
//!   chunks and pushes every sample through `OrderTracker`; its peak memory is the child's
//!   VmHWM, so nothing the parent holds counts;
//! - Rust batch: `order_tracks` over the whole signal in memory;
//! - Python: `orders_scipy.py` run by $BRAKE_PYTHON (default `.venv/bin/python` in the repo),
//!   peak memory from getrusage.
//!
//! The tracks of both are compared (they must agree), then the ratio is printed.

use std::fs::File;
use std::io::{BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::time::Instant;

use brake_corner::analysis::orders::{
    order_tracks, Bandwidth, OrderConfig, OrderFrame, OrderTracker,
};
use brake_corner::analysis::signals::RunDown;

const SAMPLES: usize = 4 << 20;
const SAMPLE_RATE: f64 = 4096.0;
const CHUNK: usize = 1 << 16;
const CHILD_ENV: &str = "BRAKE_ORDERS_BENCH_STREAM";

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
    let result = match std::env::var(CHILD_ENV) {
        Ok(paths) => stream_child(&paths),
        Err(_) => compare(),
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
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let child = Command::new(exe)
        .env(
            CHILD_ENV,
            format!("{}\n{}", signal_path.display(), rust_tracks.display()),
        )
        .output()
        .map_err(|e| format!("cannot start the streaming child: {e}"))?;
    if !child.status.success() {
        return Err(format!(
            "streaming child failed: {}",
            String::from_utf8_lossy(&child.stderr)
        ));
    }
    let report = String::from_utf8_lossy(&child.stdout).to_string();
    let stream_seconds = field(&report, "seconds")?;
    let stream_hwm_mb = field(&report, "vmhwm_mb")?;
    println!("rust streaming : {stream_seconds:8.3} s, peak memory (VmHWM) {stream_hwm_mb:6.1} MB");

    // Rust, batch, in memory.
    let (signal, speed) = read_signal(&signal_path).map_err(|e| e.to_string())?;
    let time: Vec<f64> = (0..signal.len()).map(|i| i as f64 / SAMPLE_RATE).collect();
    let start = Instant::now();
    let batch = order_tracks(&time, &signal, &speed, &config).map_err(|e| e.to_string())?;
    let batch_seconds = start.elapsed().as_secs_f64();
    println!(
        "rust batch     : {batch_seconds:8.3} s ({} frames)",
        batch.time.len()
    );
    drop((signal, speed, time));

    // Python: scipy ShortTimeFFT + numpy bands.
    let python = std::env::var_os("BRAKE_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo.join(".venv/bin/python"));
    let python_tracks = dir.join("tracks-scipy.f64");
    let script = repo.join("benches").join("orders_scipy.py");
    let wall = Instant::now();
    let output = Command::new(&python)
        .arg(&script)
        .arg(&signal_path)
        .arg(&python_tracks)
        .args(
            [
                SAMPLE_RATE,
                config.stft.window_len as f64,
                config.stft.hop as f64,
                config.orders as f64,
                bandwidth,
            ]
            .map(|v| v.to_string()),
        )
        .output()
        .map_err(|e| format!("cannot run {} (set BRAKE_PYTHON): {e}", python.display()))?;
    let wall = wall.elapsed().as_secs_f64();
    if !output.status.success() {
        return Err(format!(
            "{} failed: {}",
            script.display(),
            String::from_utf8_lossy(&output.stderr)
        ));
    }
    let report = String::from_utf8_lossy(&output.stdout).to_string();
    let scipy_seconds = field(&report, "seconds")?;
    let scipy_mb = field(&report, "peak_rss_mb")?;
    let loaded_mb = field(&report, "rss_after_load_mb")?;
    println!(
        "scipy + numpy  : {scipy_seconds:8.3} s ({wall:.2} s with start-up), peak RSS {scipy_mb:6.1} MB ({loaded_mb:.1} MB after import and load)"
    );

    let difference = max_difference(
        &read_f64(&rust_tracks)?,
        &read_f64(&python_tracks)?,
        config.orders,
    )?;
    println!(
        "largest track difference rust vs scipy: amplitude {:.2e}, phase {:.2e} rad",
        difference.0, difference.1
    );
    if difference.0 > 1e-9 || difference.1 > 1e-6 {
        return Err(
            "the Rust and the scipy tracks disagree: the comparison is not like for like".into(),
        );
    }
    println!(
        "speed-up over scipy: streaming {:.1}x, batch {:.1}x (goal >= 5x); streaming memory {stream_hwm_mb:.1} MB (goal < 50 MB)",
        scipy_seconds / stream_seconds,
        scipy_seconds / batch_seconds
    );
    Ok(())
}

/// The child: stream the file through the tracker, write the frames, report time and VmHWM.
fn stream_child(paths: &str) -> Result<(), String> {
    let (signal_path, tracks_path) = paths.split_once('\n').ok_or("bad child arguments")?;
    let start = Instant::now();
    let mut input = BufReader::new(File::open(signal_path).map_err(|e| e.to_string())?);
    let mut output = BufWriter::new(File::create(tracks_path).map_err(|e| e.to_string())?);
    let mut tracker =
        OrderTracker::new(&OrderConfig::default(), SAMPLE_RATE).map_err(|e| e.to_string())?;
    let mut bytes = vec![0u8; CHUNK * 16];
    let mut index = 0usize;
    let mut frames = 0usize;
    loop {
        let read = read_full(&mut input, &mut bytes).map_err(|e| e.to_string())?;
        for pair in bytes[..read].chunks_exact(16) {
            let signal = f64::from_le_bytes(pair[..8].try_into().unwrap_or_default());
            let speed = f64::from_le_bytes(pair[8..].try_into().unwrap_or_default());
            if let Some(frame) = tracker
                .push(index as f64 / SAMPLE_RATE, signal, speed)
                .map_err(|e| e.to_string())?
            {
                write_frame(&mut output, &frame).map_err(|e| e.to_string())?;
                frames += 1;
            }
            index += 1;
        }
        if read < bytes.len() {
            break;
        }
    }
    output.flush().map_err(|e| e.to_string())?;
    let seconds = start.elapsed().as_secs_f64();
    println!(
        "{}",
        serde_json::json!({ "seconds": seconds, "vmhwm_mb": vm_hwm_mb()?, "frames": frames })
    );
    Ok(())
}

fn write_frame(out: &mut impl Write, frame: &OrderFrame) -> std::io::Result<()> {
    for value in [frame.time, frame.rpm]
        .iter()
        .chain(&frame.amplitude)
        .chain(&frame.phase)
    {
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
    Ok(values
        .chunks_exact(2)
        .map(|pair| (pair[0], pair[1]))
        .unzip())
}

fn read_f64(path: &Path) -> Result<Vec<f64>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(bytes
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().unwrap_or_default()))
        .collect())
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
        return Err(format!(
            "track files differ in size: {} vs {} values",
            rust.len(),
            scipy.len()
        ));
    }
    let mut worst: (f64, f64) = (0.0, 0.0);
    for (r, s) in rust.chunks_exact(width).zip(scipy.chunks_exact(width)) {
        for n in 0..orders {
            let (ra, sa) = (r[2 + n], s[2 + n]);
            if ra.is_nan() != sa.is_nan() {
                return Err(format!(
                    "at t = {} s order {} is NaN in one only",
                    r[0],
                    n + 1
                ));
            }
            if ra.is_nan() {
                continue;
            }
            worst.0 = worst.0.max((ra - sa).abs());
            if ra > 1e-3 {
                let phase = brake_corner::analysis::orders::wrap_phase(
                    r[2 + orders + n] - s[2 + orders + n],
                );
                worst.1 = worst.1.max(phase.abs());
            }
        }
        worst.0 = worst
            .0
            .max((r[0] - s[0]).abs())
            .max((r[1] - s[1]).abs() * 1e-3);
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
