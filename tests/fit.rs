//! Calibration to a rig (docs/model.md §8b): regimes from torque alone, one small fit, and the
//! bad inputs that stop a fit before any stop runs.

use std::path::Path;
use std::process::{Command, Output};

use brake_corner::analysis::contact_from_torque::{regime_table_from_torque, speed_from_angle};
use brake_corner::analysis::regimes::regime_table;
use brake_corner::analysis::signals::write_csv;
use brake_corner::fit::synthetic::{acceptance_truth, measure, Rig, RigRecord};
use brake_corner::paper::PaperComparison;

fn brake_corner(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_brake-corner")).args(args).output().expect("binary runs")
}

fn rig_csv(record: &RigRecord, path: &Path) {
    write_csv(path, &["time", "T", "theta1"], &[&record.time, &record.torque, &record.theta1]).unwrap();
}

#[test]
fn torque_only_regimes_match_the_delta_table_on_the_same_noisy_torque() {
    let truth = acceptance_truth();
    let rig = measure(&truth, &Rig::default()).unwrap();
    let tr = truth.derived().tr;
    let t_norm: Vec<f64> = rig.torque.iter().map(|t| t / tr).collect();
    let by_delta = regime_table(&rig.time, &t_norm, &rig.omega1, &rig.delta, truth.b).unwrap();
    let omega_from_counts = speed_from_angle(&rig.time, &rig.theta1);
    let by_torque = regime_table_from_torque(&rig.time, &t_norm, &omega_from_counts).unwrap();
    assert!((by_torque.noise_sigma / 0.01 - 1.0).abs() < 0.05, "noise {}", by_torque.noise_sigma);
    let kinds = |t: &brake_corner::analysis::regimes::RegimeTable| t.rows.iter().map(|r| r.kind).collect::<Vec<_>>();
    assert_eq!(kinds(&by_torque.table), kinds(&by_delta));
    assert!(PaperComparison::of(by_delta.clone()).matches_paper(), "the acceptance stop keeps the paper's six regimes");
    for (t, d) in by_torque.table.rows.iter().zip(&by_delta.rows).skip(1) {
        assert!((t.rpm_start - d.rpm_start).abs() < 10.0 && (t.rpm_end - d.rpm_end).abs() < 10.0, "{t:?}\n{d:?}");
        assert!((t.t_norm_pp / d.t_norm_pp - 1.0).abs() < 0.01, "{t:?}\n{d:?}");
    }
    // The CLI reads the same file the same way (no delta column: contact from the torque).
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("rig.csv");
    rig_csv(&rig, &csv);
    let out = brake_corner(&["regimes", csv.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = json["rows"].as_array().unwrap();
    assert_eq!(rows.len(), by_torque.table.rows.len());
    for (row, t) in rows.iter().zip(&by_torque.table.rows) {
        assert!((row["t_norm_pp"].as_f64().unwrap() - t.t_norm_pp).abs() < 1e-9);
    }
}

/// One small fit: X[2] alone (the rest set to the truth), recovered within 3 % with its
/// interval around it; FITTED.json, the SSV and `simulate --params` agree with it.
#[test]
fn a_small_fit_recovers_the_order_2_amplitude() {
    let truth = acceptance_truth();
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("rig.csv");
    rig_csv(&measure(&truth, &Rig::default()).unwrap(), &csv);
    let (fitted, ssv) = (dir.path().join("FITTED.json"), dir.path().join("FITTED.ssv"));
    let sets: Vec<String> = ["b", "X[3]", "zeta1"].iter().map(|n| format!("{n}={:?}", truth.get(n).unwrap())).collect();
    let mut args = vec!["fit", csv.to_str().unwrap(), "--free", "X[2]", "--seed", "1"];
    for s in &sets {
        args.extend(["--set", s]);
    }
    args.extend(["--particles", "6", "--swarm-iterations", "4", "--polish-iterations", "12"]);
    args.extend(["--out", fitted.to_str().unwrap(), "--ssv", ssv.to_str().unwrap()]);
    let out = brake_corner(&args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let record: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&fitted).unwrap()).unwrap();
    let x2 = &record["free"]["X[2]"];
    let (value, want) = (x2["value"].as_f64().unwrap(), truth.x[1]);
    assert!((value / want - 1.0).abs() < 0.03, "X[2] = {value}, truth {want}");
    let ci = [x2["ci"][0].as_f64().unwrap(), x2["ci"][1].as_f64().unwrap()];
    assert!(ci[0] < value && value < ci[1] && ci[1] - ci[0] < 0.2 * value, "ci {ci:?}");
    let parameters = record["parameters"].as_object().unwrap();
    assert_eq!(parameters.len(), brake_corner::model::Params::names().len());
    assert_eq!(record["regimes"].as_array().unwrap().len(), 6, "the paper's six after the start-up");
    assert!(std::fs::read_to_string(&ssv).unwrap().contains(r#"name="fitted""#));

    // `simulate --params FITTED.json` is `--set` of each name, bit for bit.
    let (a, b) = (dir.path().join("a.csv"), dir.path().join("b.csv"));
    let by_file = brake_corner(&[
        "simulate",
        "--params",
        fitted.to_str().unwrap(),
        "--stop-time",
        "0.5",
        "--csv",
        a.to_str().unwrap(),
    ]);
    assert!(by_file.status.success(), "{}", String::from_utf8_lossy(&by_file.stderr));
    let mut set_args =
        vec!["simulate".to_string(), "--stop-time".into(), "0.5".into(), "--csv".into(), b.display().to_string()];
    for (name, v) in parameters {
        set_args.extend(["--set".into(), format!("{name}={}", v.as_f64().unwrap())]);
    }
    let by_set = Command::new(env!("CARGO_BIN_EXE_brake-corner")).args(&set_args).output().unwrap();
    assert!(by_set.status.success(), "{}", String::from_utf8_lossy(&by_set.stderr));
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

fn fails_naming(args: &[&str], needle: &str) {
    let started = std::time::Instant::now();
    let out = brake_corner(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(stderr.contains(needle), "{args:?}: stderr does not name `{needle}`: {stderr}");
    // Before any stop runs: a fit's first stop alone takes longer than this.
    assert!(started.elapsed().as_secs_f64() < 2.0, "{args:?} took {:?}", started.elapsed());
}

#[test]
fn bad_input_is_named_before_any_stop_runs() {
    let dir = tempfile::tempdir().unwrap();
    let file = |name: &str, text: &str| {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        path.display().to_string()
    };
    // A record of 6 s (12 288 samples at 2048 Hz) for the --free errors, found before it is read.
    let good: String = std::iter::once("time,T,theta1\n".to_string())
        .chain((0..12288).map(|i| {
            let t = i as f64 / 2048.0;
            format!("{t},{},{}\n", 80.0 + (t * 30.0).sin(), 110.0 * t)
        }))
        .collect();
    let fit = |path: &str, free: &str| vec!["fit".to_string(), path.to_string(), "--free".into(), free.into()];
    let run =
        |args: Vec<String>, needle: &str| fails_naming(&args.iter().map(String::as_str).collect::<Vec<_>>(), needle);
    let ok = file("good.csv", &good);
    run(fit(&file("notorque.csv", "time,theta1\n0,0\n0.1,1\n"), "b"), "torque column");
    run(fit(&file("nospeed.csv", "time,T\n0,0\n0.1,1\n"), "b"), "speed column");
    run(fit(&file("back.csv", "time,T,theta1\n0,1,0\n0.1,1,1\n0.05,1,2\n"), "b"), "does not increase");
    run(fit(&file("uneven.csv", "time,T,theta1\n0,1,0\n0.1,1,1\n0.3,1,2\n0.4,1,3\n"), "b"), "uniform");
    run(fit(&file("nan.csv", "time,T,theta1\n0,1,0\n0.1,NaN,1\n"), "b"), "`T`");
    run(fit(&ok, "no_such"), "no_such");
    run(fit(&ok, "clearance_model"), "clearance_model");
    run(fit(&ok, "p_r"), "input");
    run(fit(&ok, "b=0.01:0.005"), "lower bound");
    run(fit(&ok, "b=0.01:0.01"), "lower bound");
    run(fit(&ok, "b=x:1"), "`x`");
    run(fit(&ok, "X[2]=-1:1"), "X[2]");
    // 1 s is shorter than one order-track window (4096 samples).
    let short: String = good.lines().take(2049).map(|l| format!("{l}\n")).collect();
    run(fit(&file("short.csv", &short), "b"), "too short");
    run(vec!["fit".into(), "--tables".into(), file("t.json", "{}"), "--free".into(), "b".into()], "table_4");
}
