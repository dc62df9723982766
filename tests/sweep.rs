//! Sweeps against the single-stop commands, reproducible random designs, resuming, bad designs.

use brake_corner::numeric::max_or_nan;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use brake_corner::sweep::{run_sweep, Design, SweepError, SweepOptions};

fn command(args: &[&str]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_brake-corner"));
    command.args(args);
    command
}

fn brake_corner(args: &[&str]) -> Output {
    let out = command(args).output().expect("binary runs");
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    out
}

/// Writes a file into the scratch directory.
fn file(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// The result rows as maps from column name to text (the rows of these tests have no quoted field).
fn result_rows(path: &Path) -> Vec<HashMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    lines
        .map(|line| {
            let fields: Vec<&str> = line.split(',').collect();
            assert_eq!(fields.len(), header.len(), "{line}");
            header.iter().zip(fields).map(|(h, f)| (h.to_string(), f.to_string())).collect()
        })
        .collect()
}

fn number(row: &HashMap<String, String>, column: &str) -> f64 {
    row[column].parse().unwrap_or_else(|_| panic!("{column} = `{}`", row[column]))
}

/// The number of the JSON output: serde_json's default parser can miss the nearest f64 by one
/// unit in the last place, so "the same" allows that one unit.
fn same_as_json(value: f64, json: &serde_json::Value) -> bool {
    let parsed = json.as_f64().unwrap();
    value == parsed || value.to_bits().abs_diff(parsed.to_bits()) == 1
}

fn sweep(design: &Design, out: &Path) {
    let summary = run_sweep(design, out, &SweepOptions::default(), &|_| {}).unwrap();
    assert_eq!((summary.ran, summary.failed), (design.rows().len(), 0));
}

#[test]
fn a_grid_gives_what_simulate_and_analyze_give_stop_by_stop() {
    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path();
    let (b_values, p_values) = (["0.005", "0.009"], ["150000", "200000"]);
    let mut design_text = String::from("b,p_r\n");
    for b in b_values {
        for p in p_values {
            design_text += &format!("{b},{p}\n");
        }
    }
    let design_path = file(dir, "grid.csv", &design_text);
    let results = dir.join("results.csv");
    sweep(&Design::load(&design_path).unwrap(), &results);
    let rows = result_rows(&results);
    assert_eq!(rows.len(), 4);

    for (i, row) in rows.iter().enumerate() {
        let (b, p) = (b_values[i / 2], p_values[i % 2]);
        assert_eq!((row["row"].as_str(), row["b"].as_str(), row["p_r"].as_str()), (i.to_string().as_str(), b, p));
        assert_eq!(row["error"], "");
        let csv = dir.join(format!("stop{i}.csv"));
        let (set_b, set_p) = (format!("b={b}"), format!("p_r={p}"));
        let out =
            brake_corner(&["simulate", "--set", &set_b, "--set", &set_p, "--json", "--csv", csv.to_str().unwrap()]);
        let single: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert!(same_as_json(number(row, "standstill_time"), &single["standstill_time"]), "row {i}");
        assert_eq!(number(row, "contact_switches"), single["contact_switches"].as_f64().unwrap(), "row {i}");
        let table = single["table"]["rows"].as_array().unwrap();
        assert_eq!(number(row, "regime_count"), table.len() as f64, "row {i}");
        for (k, regime) in table.iter().enumerate().take(10) {
            let kind = match (regime["startup"].as_bool().unwrap(), regime["kind"].as_str().unwrap()) {
                (true, _) => "start",
                (false, kind) => kind.split('-').next().unwrap(),
            };
            assert_eq!(row[&format!("regime{k}_kind")], kind, "row {i} regime {k}");
            for (column, key) in [("rpm_hi", "rpm_start"), ("rpm_lo", "rpm_end"), ("Tpp", "t_norm_pp")] {
                let value = number(row, &format!("regime{k}_{column}"));
                assert!(same_as_json(value, &regime[key]), "row {i} regime {k} {column}: {value} vs {}", regime[key]);
            }
        }
        for k in table.len()..10 {
            assert_eq!(row[&format!("regime{k}_kind")], "", "row {i} regime {k}");
        }

        // The stop's own samples: the largest |T_norm|, and analyze's order-2 peak of them.
        let samples = std::fs::read_to_string(&csv).unwrap();
        let t_norm = samples.lines().next().unwrap().split(',').position(|c| c == "T_norm").unwrap();
        let largest = samples.lines().skip(1).map(|l| l.split(',').nth(t_norm).unwrap().parse::<f64>().unwrap().abs());
        assert_eq!(number(row, "T_norm_abs_max"), max_or_nan(largest), "row {i}");
        let analyzed = String::from_utf8(brake_corner(&["analyze", csv.to_str().unwrap()]).stdout).unwrap();
        // The order-2 value of the row that `label` starts (orders 1..5 follow the label).
        let printed = |label: &str| -> f64 {
            let order2 = |l: &str| l.trim_start().strip_prefix(label)?.split_whitespace().nth(1)?.parse().ok();
            analyzed.lines().find_map(order2).unwrap_or_else(|| panic!("no `{label}` row in {analyzed}"))
        };
        // analyze prints the peak to 4 decimals and its speed to 1.
        assert!((number(row, "order2_peak") - printed("peak")).abs() <= 0.5e-4, "row {i}: {analyzed}");
        assert!((number(row, "order2_peak_rpm") - printed("at rev/min")).abs() <= 0.05, "row {i}: {analyzed}");
    }
}

#[test]
fn monte_carlo_with_a_seed_is_reproducible_on_any_number_of_threads() {
    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path();
    let toml = "design = \"monte-carlo\"\nstops = 4\nseed = 2012\n[parameters]\nOmega0 = 40.0\n\
                b = { min = 0.004, max = 0.01 }\np_r = { mean = 1.7e5, sd = 2e4, min = 1e5 }\n";
    let design = Design::from_toml(toml, "mc.toml").unwrap();
    assert_eq!(design, Design::from_toml(toml, "mc.toml").unwrap());
    let other_seed = Design::from_toml(&toml.replace("2012", "2013"), "mc.toml").unwrap();
    assert_ne!(design.rows(), other_seed.rows());
    let mut files = Vec::new();
    for threads in [1, 2] {
        let out = dir.join(format!("mc-{threads}.csv"));
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| sweep(&design, &out));
        files.push(std::fs::read(&out).unwrap());
    }
    assert_eq!(files[0], files[1]);
    assert_eq!(result_rows(&dir.join("mc-1.csv")).len(), 4);
}

#[test]
fn resume_drops_a_half_written_line_and_runs_only_the_missing_rows() {
    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path();
    let toml = "design = \"grid\"\n[parameters]\nOmega0 = 30.0\nb = [0.005, 0.008]\np_r = [1.5e5, 2e5]\n";
    let design = Design::from_toml(toml, "resume.toml").unwrap();
    let whole = dir.join("whole.csv");
    sweep(&design, &whole);
    let complete = std::fs::read(&whole).unwrap();
    // As a kill would leave it: the header, two rows and half of the third.
    let line_ends: Vec<usize> = complete.iter().enumerate().filter(|(_, &b)| b == b'\n').map(|(i, _)| i + 1).collect();
    let cut = dir.join("cut.csv");
    std::fs::write(&cut, &complete[..line_ends[2] + 40]).unwrap();
    let resume = SweepOptions { resume: true, ..SweepOptions::default() };
    let summary = run_sweep(&design, &cut, &resume, &|_| {}).unwrap();
    assert_eq!((summary.kept, summary.ran), (2, 2));
    assert_eq!(std::fs::read(&cut).unwrap(), complete);
    // Resuming a complete file runs nothing and leaves it as it is.
    let summary = run_sweep(&design, &cut, &resume, &|_| {}).unwrap();
    assert_eq!((summary.kept, summary.ran), (4, 0));
    assert_eq!(std::fs::read(&cut).unwrap(), complete);
    // A results file of another design is not resumed.
    let other = Design::from_toml(&toml.replace("0.008", "0.009"), "other.toml").unwrap();
    let error = run_sweep(&other, &cut, &resume, &|_| {}).unwrap_err();
    assert!(matches!(error, SweepError::Results(ref m) if m.contains("other values")), "{error}");
}

#[test]
fn a_stop_that_does_not_stand_still_is_a_row_with_its_error() {
    let scratch = tempfile::tempdir().unwrap();
    // Row 1's external torque drives the flywheel faster than the brake slows it.
    let design = Design::new(
        "driven",
        vec!["Omega0".into(), "T_ext".into()],
        vec![vec![10.0, 0.0], vec![10.0, 500.0], vec![10.0, 0.0]],
    )
    .unwrap();
    let out = scratch.path().join("driven.csv");
    let options = SweepOptions { stop_time: 3.0, ..SweepOptions::default() };
    let summary = run_sweep(&design, &out, &options, &|_| {}).unwrap();
    assert_eq!((summary.ran, summary.failed), (3, 1));
    let rows = result_rows(&out);
    assert_eq!(rows[1]["error"], "no standstill by t = 3 s");
    assert_eq!(rows[1]["standstill_time"], "");
    assert!(number(&rows[1], "contact_switches") > 0.0);
    assert_eq!(
        rows[0],
        rows[2].iter().map(|(k, v)| (k.clone(), if k == "row" { "0".into() } else { v.clone() })).collect()
    );
    assert!(rows[0]["error"].is_empty() && number(&rows[0], "standstill_time") < 3.0);
}

#[test]
fn a_stiff_row_ends_at_its_work_budget_as_a_row_with_its_error() {
    let scratch = tempfile::tempdir().unwrap();
    // Row 1's flywheel is a billion times lighter than the rotor: ≈ 350 000 steps per simulated
    // millisecond, hours to a standstill without the budget.
    let design = Design::new("stiff", vec!["inertia_ratio".into()], vec![vec![0.1], vec![1e-9], vec![0.1]]).unwrap();
    let out = scratch.path().join("stiff.csv");
    let summary = run_sweep(&design, &out, &SweepOptions::default(), &|_| {}).unwrap();
    assert_eq!((summary.ran, summary.failed), (3, 1));
    let rows = result_rows(&out);
    assert!(rows[1]["error"].starts_with("work budget spent: 1000000 integration steps"), "{}", rows[1]["error"]);
    assert!(rows[0]["error"].is_empty() && rows[2]["error"].is_empty());
}

#[test]
fn a_bad_design_names_its_row_and_column() {
    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path();
    let rejected = |name: &str, text: &str| Design::load(&file(dir, name, text)).unwrap_err().to_string();
    let message = rejected("negative.csv", "b,mu\n0.005,0.4\n0.006,0.4\n-0.001,0.4\n");
    assert!(message.contains("row 2") && message.contains("`b`"), "{message}");
    let message = rejected("text.csv", "b,mu\n0.005,0.4\n0.006,high\n");
    assert!(message.contains("row 1") && message.contains("`mu`"), "{message}");
    let message = rejected("unknown.csv", "b,colour\n0.005,1\n");
    assert!(message.contains("`colour`"), "{message}");
    let message = rejected("pressure.csv", "p_r\n1e5\n-2\n");
    assert!(message.contains("row 1") && message.contains("p_r"), "{message}");
    let message = rejected(
        "drawn.toml",
        "design = \"latin-hypercube\"\nstops = 8\nseed = 1\n[parameters]\nzeta1 = { min = -0.01, max = 0.01 }\n",
    );
    assert!(message.contains("row ") && message.contains("`zeta1`"), "{message}");
}

#[test]
fn a_killed_sweep_resumed_gives_the_file_of_an_uninterrupted_one() {
    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path();
    let grid = "design = \"grid\"\n[parameters]\nb = { from = 0.004, to = 0.01, steps = 4 }\np_r = { from = 1.5e5, to = 2.5e5, steps = 8 }\n";
    let design = file(dir, "kill.toml", grid);
    let design = design.to_str().unwrap();
    let whole = dir.join("whole.csv");
    brake_corner(&["sweep", design, "--out", whole.to_str().unwrap()]);
    let stops = std::fs::read_to_string(&whole).unwrap().lines().count() - 1;
    assert_eq!(stops, 32);

    let cut = dir.join("cut.csv");
    let cut_path = cut.to_str().unwrap();
    // One thread, killed once a few rows are out: the rest of the 32 stops are still to come.
    let mut running = command(&["sweep", design, "--out", cut_path]).env("RAYON_NUM_THREADS", "1").spawn().unwrap();
    let rows_written =
        || std::fs::read(&cut).map_or(0, |b| b.iter().filter(|&&c| c == b'\n').count().saturating_sub(1));
    while rows_written() < 3 {
        assert!(running.try_wait().unwrap().is_none(), "the sweep ended before it was killed");
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    running.kill().unwrap();
    running.wait().unwrap();
    let kept = rows_written();
    assert!(kept < stops, "the sweep finished ({kept} rows) before it was killed");

    let resumed = brake_corner(&["sweep", design, "--out", cut_path, "--resume"]);
    let said = String::from_utf8_lossy(&resumed.stdout);
    assert!(said.starts_with(&format!("{} stops", stops - kept)) && said.contains(&format!("{kept} kept")), "{said}");
    assert_eq!(std::fs::read(&cut).unwrap(), std::fs::read(&whole).unwrap());
}

#[test]
fn a_bad_design_is_rejected_before_any_stop_runs() {
    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path();
    // The bad value is in the last row: the first rows must not have run.
    let design = file(dir, "bad.csv", "b,p_r\n0.005,1.5e5\n0.006,1.5e5\n0.007,-1.5e5\n");
    let results = dir.join("results.csv");
    let out = command(&["sweep", design.to_str().unwrap(), "--out", results.to_str().unwrap()]).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains("bad.csv row 2") && stderr.contains("p_r"), "{stderr}");
    assert!(!results.exists(), "results written for a rejected design");
}
