//! Benchmark of the full stop (method B, rtol 1e-9) and of the whole `brake-corner simulate`
//! process against the scipy `solve_ivp` reference of the same equations and events
//! (tests/python/scipy_stop.py), all run in this invocation so that the ratios share one load.
//!
//! `cargo bench --bench engine` — prints the stop's wall time, its real-time factor, its ratio
//! to scipy, the time per right-hand-side evaluation and the share of the stop it takes, and the
//! `simulate` process (regime table, no CSV) against scipy's solve. Set BRAKE_PYTHON to the
//! interpreter with scipy (default: .venv/bin/python). `ENGINE_BENCH_PROFILE=N` runs only N
//! stops of the engine, for `perf record`.

use std::hint::black_box;
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::Instant;

use brake_corner::model::{Inputs, Mode, Model, Params, State};
use brake_corner::sim::{EngineMethod, Simulation, SolverOptions};
use brake_corner::solver::dopri5::Dopri5;
use brake_corner::solver::Method;

const RTOL: f64 = 1e-9;
/// Acceptance of issue 13, measured in the same run.
const GOAL_REAL_TIME: f64 = 5000.0;
const GOAL_VS_SCIPY: f64 = 200.0;
const GOAL_PROCESS_VS_SCIPY: f64 = 150.0;

struct Run {
    best_s: f64,
    stop: f64,
    switches: u64,
    steps: u64,
    rejected: u64,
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
    Run {
        best_s: best,
        stop,
        switches,
        steps: stats.accepted + stats.rejected,
        rejected: stats.rejected,
        rhs: stats.rhs_evals,
    }
}

/// The (mode, state) pairs of the stop at 1 kHz: the right-hand side's arguments as the stop
/// meets them.
fn stop_states() -> (Model, Inputs, Vec<(Mode, State)>) {
    let mut sim: Simulation = Simulation::new(Params::paper(), SolverOptions::default()).unwrap();
    let mut states = Vec::new();
    let mut k = 0u32;
    while sim.standstill_time().is_none() {
        sim.advance_to(f64::from(k) * 1e-3).unwrap();
        states.push((sim.mode(), sim.state()));
        k += 1;
    }
    (sim.model().clone(), sim.inputs(), states)
}

/// Best time of one right-hand-side evaluation [s] over the stop's states, as the integrator
/// meets it: each evaluation waits for the one before (a Runge–Kutta stage needs the previous
/// stage's derivative), so this is its latency, not the throughput of independent calls.
fn time_per_rhs() -> f64 {
    let (model, inputs, states) = stop_states();
    let mut best = f64::INFINITY;
    for _ in 0..7 {
        let started = Instant::now();
        let mut last = State::zeros();
        for _ in 0..20 {
            for (mode, y) in &states {
                // + 0·f of the previous call: the same state, but only once that call is done.
                let chained = y + last * 0.0;
                last = model.rhs(mode, &inputs, black_box(&chained));
            }
        }
        black_box(last);
        best = best.min(started.elapsed().as_secs_f64() / (20 * states.len()) as f64);
    }
    best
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

/// Best wall time of the whole `brake-corner simulate` process (the paper's stop and its
/// regime table on stdout, no CSV), when the binary is built with the bench.
fn simulate_process_wall(repeats: usize) -> Option<f64> {
    let exe = option_env!("CARGO_BIN_EXE_brake-corner")?;
    let mut best = f64::INFINITY;
    for _ in 0..repeats {
        let started = Instant::now();
        let status = Command::new(exe).arg("simulate").stdout(Stdio::null()).status().ok()?;
        best = best.min(started.elapsed().as_secs_f64());
        assert!(status.success(), "brake-corner simulate failed");
    }
    Some(best)
}

fn ratio(scipy: Option<f64>, ours: f64) -> String {
    scipy.map_or("n/a".to_string(), |s| format!("{:.0}x", s / ours))
}

fn report(name: &str, r: &Run, scipy: Option<f64>) {
    println!(
        "{name:<28} {:>8.2} ms  RTF {:>7.0}x  vs scipy {:>6}  stop {:.6} s  {} switches  {} steps ({} rejected)  {} rhs",
        r.best_s * 1e3,
        r.stop / r.best_s,
        ratio(scipy, r.best_s),
        r.stop,
        r.switches,
        r.steps,
        r.rejected,
        r.rhs
    );
}

/// "met" or how far a measured factor is from its goal.
fn verdict(measured: f64, goal: f64) -> String {
    if measured >= goal {
        format!("met ({measured:.0}x >= {goal:.0}x)")
    } else {
        format!("NOT met: {measured:.0}x, {:.0} % short of {goal:.0}x", 100.0 * (1.0 - measured / goal))
    }
}

fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map_or("unknown".into(), |l| l.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
}

fn main() {
    if let Some(n) = std::env::var("ENGINE_BENCH_PROFILE").ok().and_then(|v| v.parse().ok()) {
        report("engine (default method)", &run_stop::<EngineMethod>(n), None);
        return;
    }
    println!("load average before: {}", load());
    // Warm up once so that page faults and lazy initialization are out of the timing.
    let _ = run_stop::<EngineMethod>(1);
    let engine_before = run_stop::<EngineMethod>(5);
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
    let engine_after = run_stop::<EngineMethod>(5);
    let engine = if engine_after.best_s < engine_before.best_s { engine_after } else { engine_before };
    let dopri5 = run_stop::<Dopri5<4>>(5);
    let rhs = time_per_rhs();
    let process = simulate_process_wall(10);
    println!("full stop, method B, rtol {RTOL:e}, one core (best of 10 around the scipy run):");
    report("engine (default method)", &engine, scipy);
    report("engine with Dopri5", &dopri5, scipy);
    let rhs_share = rhs * engine.rhs as f64 / engine.best_s;
    println!(
        "right-hand side: {:.1} ns per evaluation; x {} evaluations = {:.2} ms, {:.0} % of the stop",
        rhs * 1e9,
        engine.rhs,
        rhs * engine.rhs as f64 * 1e3,
        100.0 * rhs_share
    );
    match process {
        Some(wall) => println!(
            "`brake-corner simulate` process (regime table, no CSV; best of 10): {:.2} ms, vs scipy solve {}",
            wall * 1e3,
            ratio(scipy, wall)
        ),
        None => println!("`brake-corner simulate` process: binary not built with this bench (feature cli)"),
    }
    println!("load average after: {}", load());
    println!("goals (issue 13):");
    println!("  stop >= {GOAL_REAL_TIME:.0}x real time: {}", verdict(engine.stop / engine.best_s, GOAL_REAL_TIME));
    if let Some(s) = scipy {
        println!("  stop >= {GOAL_VS_SCIPY:.0}x scipy: {}", verdict(s / engine.best_s, GOAL_VS_SCIPY));
        if let Some(wall) = process {
            println!(
                "  simulate process >= {GOAL_PROCESS_VS_SCIPY:.0}x scipy: {}",
                verdict(s / wall, GOAL_PROCESS_VS_SCIPY)
            );
        }
    }
}
