//! Benchmark of the full stop (method B, rtol 1e-9) against the scipy `solve_ivp` reference of
//! the same equations and events (tests/python/scipy_stop.py), both run in this invocation.
//!
//! `cargo bench --bench engine` — prints wall time, real-time factor and the ratio to scipy.
//! Set BRAKE_PYTHON to the interpreter with scipy (default: .venv/bin/python).

use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

use brake_corner::model::Params;
use brake_corner::sim::{Simulation, SolverOptions};
use brake_corner::solver::dopri5::Dopri5;
use brake_corner::solver::Method;

const RTOL: f64 = 1e-9;

struct Run {
    best_s: f64,
    stop: f64,
    switches: u64,
    steps: u64,
    rhs: u64,
}

fn run_stop<M: Method<4>>(repeats: usize) -> Run {
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..repeats {
        let started = Instant::now();
        let mut sim: Simulation<M> =
            Simulation::new(Params::paper(), SolverOptions { rtol: RTOL, ..SolverOptions::default() }).unwrap();
        let stop = sim.run_to_standstill(30.0).unwrap().expect("the rotor stops");
        best = best.min(started.elapsed().as_secs_f64());
        last = Some((stop, sim.standstill_switches().unwrap_or(0), sim.stats()));
    }
    let (stop, switches, stats) = last.expect("at least one run");
    Run { best_s: best, stop, switches, steps: stats.accepted + stats.rejected, rhs: stats.rhs_evals }
}

fn python() -> PathBuf {
    std::env::var_os("BRAKE_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(".venv/bin/python"))
}

fn scipy_wall() -> Result<(f64, u64), String> {
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/python/scipy_stop.py");
    let out = Command::new(python())
        .arg(&script)
        .args(["--rtol", &RTOL.to_string(), "--json", "--repeat", "3"])
        .output()
        .map_err(|e| format!("cannot run {}: {e} (set BRAKE_PYTHON)", python().display()))?;
    if !out.status.success() {
        return Err(format!("scipy baseline failed: {}", String::from_utf8_lossy(&out.stderr)));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().rev().find(|l| l.trim_start().starts_with('{')).ok_or("no JSON from scipy")?;
    let v: serde_json::Value = serde_json::from_str(line).map_err(|e| e.to_string())?;
    Ok((v["wall_s"].as_f64().ok_or("no wall_s")?, v["events"].as_u64().unwrap_or(0)))
}

fn report(name: &str, r: &Run, scipy: Option<f64>) {
    let ratio = scipy.map_or("n/a".to_string(), |s| format!("{:.0}x", s / r.best_s));
    println!(
        "{name:<28} {:>8.2} ms  RTF {:>7.0}x  vs scipy {ratio:>6}  stop {:.6} s  {} switches  {} steps  {} rhs",
        r.best_s * 1e3,
        r.stop / r.best_s,
        r.stop,
        r.switches,
        r.steps,
        r.rhs
    );
}

fn main() {
    // Warm up once so that page faults and lazy initialization are out of the timing.
    let _ = run_stop::<brake_corner::sim::EngineMethod>(1);
    let engine_before = run_stop::<brake_corner::sim::EngineMethod>(5);
    let scipy = match scipy_wall() {
        Ok((wall, events)) => {
            println!(
                "scipy solve_ivp DOP853 (rtol {RTOL:e}): {:.3} s, {events} switches (sign check at step ends)",
                wall
            );
            Some(wall)
        }
        Err(e) => {
            println!("scipy baseline unavailable: {e}");
            None
        }
    };
    let engine_after = run_stop::<brake_corner::sim::EngineMethod>(5);
    let engine = if engine_after.best_s < engine_before.best_s { engine_after } else { engine_before };
    let dopri5 = run_stop::<Dopri5<4>>(5);
    println!("full stop, method B, rtol {RTOL:e}, one core (best of 10 around the scipy run):");
    report("engine (default method)", &engine, scipy);
    report("engine with Dopri5", &dopri5, scipy);
    println!("goals: >= 200x scipy, >= 3000x real time");
}
