//! Benchmark of `brake-corner sensitivity` on the results of 8192 stops: the README study's
//! design (examples/sobol_study.toml) at base 1024 (1024 · 8 rows), its results file with every
//! column of a sweep's and four outputs computed from the rows (no stop is run: the analysis
//! is what is timed), analysed with 1000 bootstrap resamples — in process (`analyze`) and as
//! the command (reading the design and the 8192-row file, best of 3) — against SALib's
//! `sobol.analyze` on the same four outputs with the same resamples, timed in the same run by
//! $BRAKE_PYTHON (default `.venv/bin/python`; the ratio is left out when SALib is missing).
//!
//! `cargo bench --bench sensitivity`

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use brake_corner::sweep::results::{header, number, REGIME_COLUMNS};
use brake_corner::sweep::sensitivity::{analyze, load_design, Options};

const BASE: usize = 1024;

/// Four smooth outputs of the six parameters (each scaled to [0, 1] by its range), with
/// interactions, so that every estimator has work.
fn outputs(u: &[f64]) -> [f64; 4] {
    let s = |x: f64| (std::f64::consts::PI * (2.0 * x - 1.0)).sin();
    [
        18.0 + 3.0 * u[1] + u[0] * u[4],
        s(u[0]) + 7.0 * s(u[2]).powi(2) + 0.1 * (u[3] * 3.0).powi(4) * s(u[0]),
        4.0 + u[2] * u[3] + 0.5 * u[5],
        if u[0] < 0.5 { 5.0 + u[2] * 2.0 } else { 0.0 },
    ]
}

fn main() -> Result<(), String> {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scratch = repo.join("target/bench-sensitivity");
    std::fs::create_dir_all(&scratch).map_err(|e| e.to_string())?;
    let study = std::fs::read_to_string(repo.join("examples/sobol_study.toml")).map_err(|e| e.to_string())?;
    let design_path = scratch.join("design.toml");
    std::fs::write(&design_path, study.replace("base = 512 ", &format!("base = {BASE} ")))
        .map_err(|e| e.to_string())?;
    let (design, layout) = load_design(&design_path).map_err(|e| e.to_string())?;
    assert_eq!(design.rows().len(), 8192, "the study at base {BASE} has 8192 rows");

    // The results file: the sweep's columns, outputs from the rows.
    let ranges: Vec<(f64, f64)> = (0..design.columns().len())
        .map(|c| {
            design.rows().iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| (lo.min(r[c]), hi.max(r[c])))
        })
        .collect();
    let mut text = header(&design).join(",") + "\n";
    let mut y = vec![Vec::new(); 4];
    for (row, values) in design.rows().iter().enumerate() {
        let u: Vec<f64> = values.iter().zip(&ranges).map(|(v, (lo, hi))| (v - lo) / (hi - lo)).collect();
        let [standstill, order2, t_norm, double] = outputs(&u);
        for (column, value) in y.iter_mut().zip([standstill, order2, t_norm, double]) {
            column.push(value);
        }
        let fields: Vec<String> = values.iter().map(|&v| number(v)).collect();
        let kind = if double > 0.0 { "double" } else { "single" };
        let _ = write!(
            text,
            "{row},{},,{},40,{},{},700,2,start,900,800,1.2,{kind},800,500,{}",
            fields.join(","),
            number(standstill),
            number(t_norm),
            number(order2),
            number(double)
        );
        text += &",,,,".repeat(REGIME_COLUMNS - 2);
        text.push('\n');
    }
    let results_path = scratch.join("results.csv");
    std::fs::write(&results_path, &text).map_err(|e| e.to_string())?;

    let options = Options::default();
    let in_process = (0..5)
        .map(|_| {
            let started = Instant::now();
            let report = analyze(&design, &layout, &text, "results.csv", &options).expect("the results match");
            assert_eq!(report.outputs.len(), 4);
            started.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min);
    let cli = env!("CARGO_BIN_EXE_brake-corner");
    let command = (0..3)
        .map(|_| {
            let started = Instant::now();
            let out = Command::new(cli)
                .args(["sensitivity", path(&results_path), "--design", path(&design_path), "--json"])
                .output()
                .expect("brake-corner runs");
            assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
            started.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min);
    let threads = rayon::current_num_threads();
    println!("sensitivity of 8192 stops' results (base {BASE}, D = 6, 4 outputs, 1000 resamples, {threads} threads):");
    println!("  analyze in process  {:8.3} s (best of 5)", in_process);
    println!(
        "  brake-corner sensitivity {:8.3} s (best of 3, reading the design and the results) — {}",
        command,
        if command < 1.0 { "under 1 s" } else { "NOT under 1 s" }
    );
    match salib_seconds(repo, &scratch, &y) {
        Ok(salib) => println!(
            "  SALib sobol.analyze  {salib:8.3} s (the same 4 outputs): the command takes {:.2}× SALib's time",
            command / salib
        ),
        Err(why) => println!("  SALib baseline not run: {why}"),
    }
    Ok(())
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap_or_default()
}

/// SALib's analyze of the four outputs (1000 resamples, no second order), best of 3 [s].
fn salib_seconds(repo: &Path, scratch: &Path, y: &[Vec<f64>]) -> Result<f64, String> {
    let python = std::env::var_os("BRAKE_PYTHON").map(PathBuf::from).unwrap_or_else(|| repo.join(".venv/bin/python"));
    let y_path = scratch.join("y.txt");
    let mut text = String::new();
    for i in 0..y[0].len() {
        let _ = writeln!(text, "{}", y.iter().map(|c| number(c[i])).collect::<Vec<_>>().join(" "));
    }
    std::fs::write(&y_path, text).map_err(|e| e.to_string())?;
    let script = format!(
        "import time, warnings, numpy as np\nfrom SALib.analyze import sobol\nwarnings.simplefilter('ignore')\n\
         Y = np.loadtxt({:?})\nproblem = {{'num_vars': 6, 'names': list('abcdef'), 'bounds': [[0, 1]] * 6}}\n\
         best = 1e9\nfor _ in range(3):\n    t = time.perf_counter()\n    for k in range(4):\n        \
         sobol.analyze(problem, Y[:, k], calc_second_order=False, num_resamples=1000, seed=1)\n    \
         best = min(best, time.perf_counter() - t)\nprint(best)\n",
        path(&y_path)
    );
    let out = Command::new(&python).args(["-c", &script]).output().map_err(|e| format!("{}: {e}", python.display()))?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).lines().last().unwrap_or_default().to_string());
    }
    String::from_utf8_lossy(&out.stdout).trim().parse().map_err(|e| format!("{e}"))
}
