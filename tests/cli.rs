//! The command line as a user meets it: results, and clear errors with a non-zero exit.

use std::process::{Command, Output};

fn brake_corner(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_brake-corner")).args(args).output().expect("binary runs")
}

fn fails_naming(args: &[&str], needle: &str) {
    let out = brake_corner(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} succeeded");
    assert!(stderr.contains(needle), "{args:?}: stderr does not name `{needle}`: {stderr}");
}

#[test]
fn bad_parameters_are_named() {
    fails_naming(&["simulate", "--set", "no_such_thing=1"], "no_such_thing");
    fails_naming(&["simulate", "--set", "mu=abc"], "mu");
    fails_naming(&["simulate", "--set", "inertia_ratio=-100"], "inertia_ratio");
    fails_naming(&["simulate", "--set", "rho_rotor=-7300"], "rho_rotor");
    fails_naming(&["simulate", "--set", "b=-0.001"], "`b`");
    fails_naming(&["simulate", "--set", "b=NaN"], "b");
    // The physical ranges (issue 21): b below half a turn, the pads' distortions below the
    // rotor's thickness; exit 2 like every bad input.
    fails_naming(&["simulate", "--set", "b=4"], "`b`: must be in [0, 3.14159");
    fails_naming(&["simulate", "--set", "X[1]=0.015", "--set", "Xp[1]=0.015"], "rotor_thickness");
    assert_eq!(brake_corner(&["simulate", "--set", "b=4"]).status.code(), Some(2));
    fails_naming(&["simulate", "--set", "clearance_model=7"], "clearance_model");
    fails_naming(&["simulate", "--set", "p_r=-1"], "p_r");
    fails_naming(&["simulate", "--rate", "0"], "--rate");
    fails_naming(&["simulate", "--bogus"], "--bogus");
    fails_naming(&["frobnicate"], "frobnicate");
}

#[test]
fn usage_errors_and_failed_runs_exit_2_and_help_exits_0() {
    let usage_errors: [&[&str]; 5] =
        [&[], &["frobnicate"], &["simulate", "--bogus"], &["regimes"], &["analyze", "run.csv", "--orders", "five"]];
    for args in usage_errors {
        assert_eq!(brake_corner(args).status.code(), Some(2), "{args:?}");
    }
    assert_eq!(brake_corner(&["regimes", "/no/such/file.csv"]).status.code(), Some(2));
    for args in [&["--help"][..], &["help"], &["analyze", "--help"]] {
        let out = brake_corner(args);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success() && stdout.contains("Usage: brake-corner"), "{args:?}: {stdout}");
    }
}

#[test]
fn bad_files_are_named() {
    let dir = tempfile::tempdir().unwrap();
    fails_naming(&["regimes", "/no/such/file.csv"], "/no/such/file.csv");
    let missing = dir.path().join("missing-column.csv");
    std::fs::write(&missing, "time,T_norm,delta\n0,1,0\n0.1,1,0\n").unwrap();
    fails_naming(&["regimes", missing.to_str().unwrap()], "omega1");
    // Without delta it is a rig's record, read from the torque: it needs a speed column.
    let rig = dir.path().join("rig-no-speed.csv");
    std::fs::write(&rig, "time,T_norm\n0,1\n0.1,1\n").unwrap();
    fails_naming(&["regimes", rig.to_str().unwrap()], "speed column `omega1` or `theta1`");
    let garbled = dir.path().join("garbled.csv");
    std::fs::write(&garbled, "time,T_norm,omega1,delta\n0,1,2,0\n0.1,x,2,0\n").unwrap();
    fails_naming(&["regimes", garbled.to_str().unwrap()], "garbled.csv:3: column `T_norm`");
}

#[test]
fn simulate_json_and_regimes_of_its_csv_agree() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("stop.csv");
    let out = brake_corner(&["simulate", "--json", "--csv", csv.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let sim: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(sim["contact_switches"], 225);
    let out = brake_corner(&["regimes", csv.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let table: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(table["rows"], sim["table"]["rows"]);
    let header = std::fs::read_to_string(&csv).unwrap();
    assert!(header.starts_with("time,T,T_norm,theta1,omega1,theta2,omega2,delta,contact,events,Tf,p,dtv,stuck\n"));
}
