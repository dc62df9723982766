//! Sobol designs and `brake-corner sensitivity`: Ishigami's indices from the design-only rows,
//! a sweep with failing rows, thread-count invariance and resume, bad input named.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use brake_corner::sweep::{run_sweep, Design, SweepOptions};
use serde_json::Value;

fn brake_corner(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_brake-corner")).args(args).output().expect("binary runs")
}

fn succeeded(args: &[&str]) -> String {
    let out = brake_corner(args);
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

/// The message of a run that must fail with exit 2.
fn refused(args: &[&str]) -> String {
    let out = brake_corner(args);
    assert_eq!(out.status.code(), Some(2), "{args:?} did not exit 2: {}", String::from_utf8_lossy(&out.stdout));
    String::from_utf8(out.stderr).unwrap()
}

fn file(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The three phases on [−π, π]: Ishigami's inputs need no mapping.
fn ishigami_design(base: usize) -> String {
    let range = format!("{{ min = {}, max = {} }}", -PI, PI);
    format!(
        "design = \"sobol\"\nbase = {base}\nseed = 2024\nsecond_order = true\n[parameters]\nOmega0 = 50.0\n\
         \"phi[1]\" = {range}\n\"phi[2]\" = {range}\n\"phi[3]\" = {range}\n"
    )
}

fn ishigami(x: &[f64]) -> f64 {
    let (a, b) = (7.0, 0.1);
    x[0].sin() + a * x[1].sin().powi(2) + b * x[2].powi(4) * x[0].sin()
}

/// The design-only rows with Ishigami's y appended (the columns `row`, Omega0, phi[1..3], y).
fn ishigami_results(rows_csv: &Path) -> String {
    let text = std::fs::read_to_string(rows_csv).unwrap();
    let mut lines = text.lines();
    let mut out = format!("{},y\n", lines.next().unwrap());
    for line in lines {
        let x: Vec<f64> = line.split(',').skip(2).map(|f| f.parse().unwrap()).collect();
        out += &format!("{line},{}\n", ishigami(&x));
    }
    out
}

fn index<'a>(output: &'a Value, parameter: &str) -> &'a Value {
    output["indices"].as_array().unwrap().iter().find(|i| i["parameter"] == parameter).unwrap()
}

#[test]
fn ishigamis_indices_from_the_design_only_rows() {
    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path();
    let design = file(dir, "ishigami.toml", &ishigami_design(8192));
    let rows = dir.join("rows.csv");
    succeeded(&["sweep", path(&design), "--design-only", path(&rows)]);
    let rows_text = std::fs::read_to_string(&rows).unwrap();
    assert!(rows_text.starts_with("row,Omega0,phi[1],phi[2],phi[3]\n"));
    assert_eq!(rows_text.lines().count(), 1 + 8192 * (2 * 3 + 2));
    let results = file(dir, "results.csv", &ishigami_results(&rows));

    let args = ["sensitivity", path(&results), "--design", path(&design), "--outputs", "y", "--json"];
    let json = succeeded(&args);
    let report: Value = serde_json::from_str(&json).unwrap();
    assert_eq!(report["design"]["parameters"], serde_json::json!(["phi[1]", "phi[2]", "phi[3]"]));
    assert_eq!((report["bootstrap"].as_u64(), report["confidence"].as_f64()), (Some(1000), Some(0.95)));
    let y = &report["outputs"][0];
    assert_eq!((y["base_points_used"].as_u64(), y["base_points_left_out"].as_u64()), (Some(8192), Some(0)));
    // Analytic: S1 = 0.3139, 0.4424, 0; ST = 0.5576, 0.4424, 0.2437 (docs/model.md §8c).
    let analytic = [("phi[1]", 0.3139, 0.5576), ("phi[2]", 0.4424, 0.4424), ("phi[3]", 0.0, 0.2437)];
    for (parameter, s1, st) in analytic {
        let got = index(y, parameter);
        for (name, exact) in [("S1", s1), ("ST", st)] {
            let (value, half) = (got[name].as_f64().unwrap(), got[format!("{name}_conf")].as_f64().unwrap());
            assert!((value - exact).abs() < 0.02, "{parameter} {name} = {value}, analytic {exact}");
            assert!((value - exact).abs() <= 2.0 * half, "{parameter} {name} = {value} ± {half}, analytic {exact}");
            assert!(half > 0.0 && half < 0.05, "{parameter} {name}_conf = {half}");
        }
    }
    // Second order: only x1 and x3 interact, S13 = ST3 (0.2437).
    for pair in y["S2"].as_array().unwrap() {
        let exact = if pair["parameters"] == serde_json::json!(["phi[1]", "phi[3]"]) { 0.2437 } else { 0.0 };
        let (value, half) = (pair["S2"].as_f64().unwrap(), pair["S2_conf"].as_f64().unwrap());
        assert!((value - exact).abs() <= 2.0 * half.max(0.01), "S2 {} = {value} ± {half}", pair["parameters"]);
    }
    // The same bytes run to run and on one thread.
    assert_eq!(succeeded(&args), json);
    let one = Command::new(env!("CARGO_BIN_EXE_brake-corner")).args(args).env("RAYON_NUM_THREADS", "1").output();
    assert_eq!(String::from_utf8(one.unwrap().stdout).unwrap(), json);
    // The text table names every parameter.
    let table = succeeded(&["sensitivity", path(&results), "--design", path(&design), "--outputs", "y"]);
    assert!(table.contains("y: 8192 base points used, 0 left out") && table.contains("phi[3]"), "{table}");
}

/// Short low-speed stops: rows with the lowest pressures do not stand still by 7 s.
const SHORT_STOPS: &str = "design = \"sobol\"\nbase = 8\nseed = 31\n[parameters]\nOmega0 = 12.0\n\
                           p_r = { min = 2.0e4, max = 2.0e5 }\nmu = { min = 0.2, max = 0.5 }\n";

#[test]
fn a_sweep_with_failing_rows_reports_the_rest_and_names_a_flat_output() {
    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path();
    let design = file(dir, "short.toml", SHORT_STOPS);
    let results = dir.join("results.csv");
    succeeded(&["sweep", path(&design), "--out", path(&results), "--stop-time", "7"]);
    let text = std::fs::read_to_string(&results).unwrap();
    let errors: Vec<bool> = text.lines().skip(1).map(|l| !l.split(',').nth(4).unwrap().is_empty()).collect();
    assert_eq!(errors.len(), 8 * 4);
    let failed_blocks = errors.chunks(4).filter(|block| block.iter().any(|&e| e)).count();
    assert!((1..8).contains(&failed_blocks), "{failed_blocks} of 8 base points with a failing row");

    let report: Value = serde_json::from_str(&succeeded(&[
        "sensitivity",
        path(&results),
        "--design",
        path(&design),
        "--outputs",
        "contact_switches,double_Tpp",
        "--json",
    ]))
    .unwrap();
    let [switches, double] = [0, 1].map(|i| &report["outputs"][i]);
    for output in [switches, double] {
        assert_eq!(output["base_points_left_out"].as_u64(), Some(failed_blocks as u64), "{output}");
        assert_eq!(output["base_points_used"].as_u64(), Some(8 - failed_blocks as u64));
    }
    assert_eq!(switches["zero_variance"], false);
    assert!(index(switches, "p_r")["S1"].as_f64().unwrap().is_finite());
    // At 12 rad/s nothing reaches the double-sided regime: double_Tpp is 0 in every row.
    assert_eq!(double["zero_variance"], true, "{double}");
    assert!(double["indices"].as_array().unwrap().iter().all(|i| i["S1"] == 0.0 && i["S1_conf"].is_null()));
    let table = succeeded(&["sensitivity", path(&results), "--design", path(&design), "--outputs", "double_Tpp"]);
    assert!(table.contains("double_Tpp") && table.contains("zero variance"), "{table}");

    // 7 s stops are shorter than an order track's first window: order2_peak has no value in any
    // row. Of the default outputs it is skipped and named; named explicitly it is refused.
    let defaults: Value =
        serde_json::from_str(&succeeded(&["sensitivity", path(&results), "--design", path(&design), "--json"]))
            .unwrap();
    let analysed: Vec<&str> =
        defaults["outputs"].as_array().unwrap().iter().map(|o| o["output"].as_str().unwrap()).collect();
    assert_eq!(analysed, ["standstill_time", "T_norm_abs_max", "double_Tpp"], "{defaults}");
    assert_eq!(defaults["skipped"][0]["output"], "order2_peak", "{defaults}");
    assert!(defaults["skipped"][0]["reason"].as_str().unwrap().contains("without a value"));
    let message = refused(&["sensitivity", path(&results), "--design", path(&design), "--outputs", "order2_peak"]);
    assert!(message.contains("results.csv") && message.contains("`order2_peak`"), "{message}");
    // A report with nothing skipped has no `skipped` key (the JSON of earlier versions).
    assert!(report.get("skipped").is_none(), "{report}");
}

#[test]
fn a_sobol_sweep_is_the_same_file_on_any_number_of_threads_and_resumed() {
    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path();
    let design = Design::from_toml(SHORT_STOPS, "short.toml").unwrap();
    assert_eq!(design.rows().len(), 8 * 4);
    let options = SweepOptions { stop_time: 7.0, ..SweepOptions::default() };
    let mut files = Vec::new();
    for threads in [1, 2] {
        let out = dir.join(format!("sobol-{threads}.csv"));
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| run_sweep(&design, &out, &options, &|_| {})).unwrap();
        files.push(std::fs::read(&out).unwrap());
    }
    assert_eq!(files[0], files[1]);
    let line_ends: Vec<usize> = files[0].iter().enumerate().filter(|(_, &b)| b == b'\n').map(|(i, _)| i + 1).collect();
    let cut = dir.join("cut.csv");
    std::fs::write(&cut, &files[0][..line_ends[10] + 25]).unwrap();
    let summary = run_sweep(&design, &cut, &SweepOptions { resume: true, ..options }, &|_| {}).unwrap();
    assert_eq!((summary.kept, summary.ran), (10, 22));
    assert_eq!(std::fs::read(&cut).unwrap(), files[0]);
}

#[test]
fn bad_input_is_named_and_exits_2() {
    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path();
    let design = file(dir, "ishigami.toml", &ishigami_design(4));
    let rows = dir.join("rows.csv");
    succeeded(&["sweep", path(&design), "--design-only", path(&rows)]);
    let good = ishigami_results(&rows);
    let lines: Vec<&str> = good.lines().collect();
    let run = |name: &str, text: &str, outputs: &str| {
        let results = file(dir, name, text);
        refused(&["sensitivity", path(&results), "--design", path(&design), "--outputs", outputs])
    };
    // A value other than the design's.
    let mut changed: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    changed[6] = changed[6].replacen(",50,", ",51,", 1);
    let message = run("changed.csv", &(changed.join("\n") + "\n"), "y");
    assert!(message.contains("changed.csv:7") && message.contains("row 5") && message.contains("Omega0"), "{message}");
    // A row twice, a row missing.
    let twice = [&lines[..], &lines[3..4]].concat().join("\n") + "\n";
    let message = run("twice.csv", &twice, "y");
    assert!(message.contains("row 2 again"), "{message}");
    let missing = [&lines[..8], &lines[9..]].concat().join("\n") + "\n";
    let message = run("missing.csv", &missing, "y");
    assert!(message.contains("row 7 is missing"), "{message}");
    // A missing output column, a design column as output.
    assert!(run("good.csv", &good, "y,noise").contains("no output column `noise`"));
    assert!(run("good.csv", &good, "phi[1]").contains("`phi[1]` is not an output"));
    assert!(run("good.csv", &good, "standstill_time").contains("standstill_time"));
    // Not a Sobol design.
    let results = file(dir, "good.csv", &good);
    let grid = file(dir, "grid.toml", "design = \"grid\"\n[parameters]\nb = [0.005, 0.006]\n");
    let message = refused(&["sensitivity", path(&results), "--design", path(&grid), "--outputs", "y"]);
    assert!(message.contains("grid.toml") && message.contains("not a Sobol design"), "{message}");
    let csv = file(dir, "design.csv", "b\n0.005\n");
    assert!(refused(&["sensitivity", path(&results), "--design", path(&csv)]).contains("not a Sobol design"));
    // A bad base, a truncated normal.
    let bad = file(dir, "bad.toml", &ishigami_design(4).replace("base = 4", "base = 6"));
    assert!(refused(&["sweep", path(&bad), "--design-only", path(&rows)]).contains("base = 6: expected a power of 2"));
    let truncated = file(
        dir,
        "truncated.toml",
        "design = \"sobol\"\nbase = 4\nseed = 1\n[parameters]\nmu = { mean = 0.4, sd = 0.05, min = 0.3 }\n",
    );
    assert!(refused(&["sweep", path(&truncated), "--design-only", path(&rows)]).contains("parameters.mu"));
}

#[test]
fn a_sobol_design_maps_normals_through_the_quantile_and_keeps_constants() {
    let text = "design = \"sobol\"\nbase = 1024\nseed = 9\n[parameters]\nmu = { mean = 0.4, sd = 0.02 }\n\
                Omega0 = 30.0\nb = { min = 0.004, max = 0.008 }\n";
    let design = Design::from_toml(text, "normal.toml").unwrap();
    assert_eq!(design.columns(), ["mu", "Omega0", "b"]);
    assert_eq!(design.rows().len(), 1024 * 4);
    let a_rows: Vec<&Vec<f64>> = design.rows().iter().step_by(4).collect();
    let mean = a_rows.iter().map(|r| r[0]).sum::<f64>() / 1024.0;
    let sd = (a_rows.iter().map(|r| (r[0] - mean).powi(2)).sum::<f64>() / 1024.0).sqrt();
    assert!((mean - 0.4).abs() < 1e-4 && (sd - 0.02).abs() < 2e-4, "mean {mean}, sd {sd}");
    assert!(design.rows().iter().all(|r| r[1] == 30.0 && (0.004..0.008).contains(&r[2])));
    assert_eq!(Design::from_toml(text, "again.toml").unwrap().rows(), design.rows());
    assert_ne!(Design::from_toml(&text.replace("seed = 9", "seed = 10"), "x").unwrap().rows(), design.rows());
}
