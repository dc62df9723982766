//! Benchmark of `brake_corner::sweep`: a Latin hypercube of 1000 stops over b, p_r, X[2] and
//! X[3], run on one thread and on two (stops per second and the speed-up), the peak memory of
//! a sweep of 100 and of 1000 stops, and the same stops run one by one through
//! `brake-corner simulate` — all in this invocation.
//!
//! `cargo bench --bench sweep`; SWEEP_BENCH_STOPS=N changes the 1000 (the memory comparison
//! then takes N/10 and N stops). Each sweep runs in a child process of this benchmark, so its
//! peak resident memory (VmHWM) is its own.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use brake_corner::analysis::orders::{order_tracks, OrderConfig};
use brake_corner::model::Params;
use brake_corner::record::{record, StopAt};
use brake_corner::sim::{Simulation, SolverOptions};
use brake_corner::sweep::stop::SAMPLE_RATE;
use brake_corner::sweep::{run_sweep, Design, SweepOptions};

/// Set in a child: "THREADS STOPS RESULTS" — run that sweep and print its numbers.
const CHILD: &str = "BRAKE_SWEEP_BENCH_CHILD";

/// The hypercube around the paper's stop: backlash 0.2°–0.8°, pressure ±30 %, the two
/// distortion orders that drive judder from none to twice the calibrated amplitude.
fn design(stops: usize) -> Design {
    let paper = Params::paper();
    let toml = format!(
        "design = \"latin-hypercube\"\nstops = {stops}\nseed = 2012\n[parameters]\n\
         b = {{ min = {}, max = {} }}\np_r = {{ min = {}, max = {} }}\n\
         \"X[2]\" = {{ min = 0.0, max = {} }}\n\"X[3]\" = {{ min = 0.0, max = {} }}\n",
        0.2f64.to_radians(),
        0.8f64.to_radians(),
        0.7 * paper.p_nom,
        1.3 * paper.p_nom,
        2.0 * paper.x[1],
        2.0 * paper.x[2],
    );
    Design::from_toml(&toml, "bench.toml").expect("the bench design is valid")
}

/// Peak resident memory of this process [MiB].
fn peak_memory_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let kib = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok());
    kib.map_or(f64::NAN, |k| k / 1024.0)
}

/// CPU time of this process, all threads [s] (utime + stime of /proc/self/stat, in Linux's
/// fixed USER_HZ of 100 ticks per second).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // The fields after the command name in parentheses; utime and stime are fields 14 and 15.
    let after_name = stat.rsplit_once(')').map_or("", |(_, rest)| rest);
    let ticks: Vec<f64> = after_name.split_whitespace().skip(11).take(2).filter_map(|t| t.parse().ok()).collect();
    ticks.iter().sum::<f64>() / 100.0
}

fn child(spec: &str) {
    let [threads, stops, out]: [&str; 3] =
        spec.splitn(3, ' ').collect::<Vec<_>>().try_into().expect("THREADS STOPS PATH");
    let design = design(stops.parse().expect("stops"));
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads.parse().expect("threads")).build().expect("pool");
    let summary =
        pool.install(|| run_sweep(&design, Path::new(out), &SweepOptions::default(), &|_| {})).expect("the sweep runs");
    println!("{} {} {} {}", summary.seconds, summary.failed, peak_memory_mib(), cpu_seconds());
}

struct Swept {
    seconds: f64,
    failed: usize,
    peak_mib: f64,
    cpu_seconds: f64,
}

impl Swept {
    /// Cores the machine gave the sweep on average (CPU time over wall time).
    fn cores(&self) -> f64 {
        self.cpu_seconds / self.seconds
    }
}

fn sweep_in_child(threads: usize, stops: usize, out: &Path) -> Swept {
    let exe = std::env::current_exe().expect("the benchmark's own path");
    let spec = format!("{threads} {stops} {}", out.display());
    let output = Command::new(exe).env(CHILD, spec).output().expect("the child runs");
    assert!(output.status.success(), "child: {}", String::from_utf8_lossy(&output.stderr));
    let text = String::from_utf8_lossy(&output.stdout);
    let numbers: Vec<f64> = text.split_whitespace().filter_map(|w| w.parse().ok()).collect();
    let [seconds, failed, peak_mib, cpu_seconds] = numbers[..] else { panic!("child printed `{text}`") };
    Swept { seconds, failed: failed as usize, peak_mib, cpu_seconds }
}

/// The same stops, one `simulate --json` process each.
fn one_by_one(design: &Design) -> f64 {
    let started = Instant::now();
    for row in design.rows() {
        let mut command = Command::new(env!("CARGO_BIN_EXE_brake-corner"));
        command.arg("simulate").arg("--json");
        for (name, value) in design.columns().iter().zip(row) {
            command.arg("--set").arg(format!("{name}={value}"));
        }
        let output = command.output().expect("simulate runs");
        assert!(output.status.success(), "simulate: {}", String::from_utf8_lossy(&output.stderr));
    }
    started.elapsed().as_secs_f64()
}

/// Where one stop's time goes: the engine and sampling, and the order tracks (best of 5).
fn one_stop_split() -> (f64, f64) {
    let (mut engine, mut orders) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..5 {
        let started = Instant::now();
        let mut sim: Simulation = Simulation::new(Params::paper(), SolverOptions::default()).expect("paper stop");
        let recording = record(&mut sim, SAMPLE_RATE, StopAt::Standstill { max_time: 60.0 }).expect("the stop runs");
        engine = engine.min(started.elapsed().as_secs_f64());
        let column = |name: &str| recording.column(name).unwrap_or_default();
        let (time, t_norm, omega1) = (recording.time(), column("T_norm"), column("omega1"));
        let started = Instant::now();
        order_tracks(&time, &t_norm, &omega1, &OrderConfig::default()).expect("tracks");
        orders = orders.min(started.elapsed().as_secs_f64());
    }
    (engine, orders)
}

fn main() {
    if let Ok(spec) = std::env::var(CHILD) {
        return child(&spec);
    }
    let stops: usize = std::env::var("SWEEP_BENCH_STOPS").ok().and_then(|s| s.parse().ok()).unwrap_or(1000);
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let results = |name: &str| dir.join(format!("sweep-bench-{name}.csv"));

    let (engine, orders) = one_stop_split();
    println!(
        "one paper stop: engine and sampling {:.2} ms, order tracks {:.2} ms (regime table and the rest: the remainder)",
        engine * 1e3,
        orders * 1e3
    );
    let one = sweep_in_child(1, stops, &results("1"));
    let two = sweep_in_child(2, stops, &results("2"));
    let same = std::fs::read(results("1")).ok() == std::fs::read(results("2")).ok();
    println!("Latin hypercube of {stops} stops over b, p_r, X[2], X[3] ({} with an error):", one.failed);
    for (threads, run) in [(1, &one), (2, &two)] {
        println!(
            "  {threads} thread(s): {:>7.2} s  {:>7.1} stops/s  (CPU {:.2} s: {:.2} cores busy on average)",
            run.seconds,
            stops as f64 / run.seconds,
            run.cpu_seconds,
            run.cores()
        );
    }
    println!(
        "  speed-up {:.2}x on two threads (goal >= 1.8x); results identical on 1 and 2 threads: {same}",
        one.seconds / two.seconds
    );
    if two.cores() < 1.8 {
        println!(
            "  note: the machine gave the 2-thread sweep {:.2} cores, so the speed-up measures the load, not the sweep",
            two.cores()
        );
    }
    let few = sweep_in_child(2, stops / 10, &results("few"));
    println!(
        "peak memory on 2 threads: {:.1} MiB for {} stops, {:.1} MiB for {stops} ({:+.1} %, goal: within 20 %)",
        few.peak_mib,
        stops / 10,
        two.peak_mib,
        100.0 * (two.peak_mib / few.peak_mib - 1.0)
    );
    let simulate = one_by_one(&design(stops));
    println!(
        "the same {stops} stops one by one through `brake-corner simulate --json` (regime table, no order tracks): \
         {simulate:.2} s, {:.1} stops/s; the sweep on 1 thread is {:.1}x faster, on 2 threads {:.1}x",
        stops as f64 / simulate,
        simulate / one.seconds,
        simulate / two.seconds
    );
}
