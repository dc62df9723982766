//! The dashboard's plant through the FMI 2.0 API: the real BrakeCorner.fmu (built by
//! `cargo run --release -p fmu`), and the messages for a missing or broken file.

use std::path::{Path, PathBuf};

use brake_corner::model::ClearanceModel;
use brake_tui::fmu_plant::{FmuPlant, FMU_BUILD_COMMAND};
use brake_tui::plant::Plant;

fn real_fmu() -> PathBuf {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/BrakeCorner.fmu");
    assert!(path.is_file(), "no FMU at {}: build it with `{FMU_BUILD_COMMAND}` first", path.display());
    path
}

fn open_error(path: &Path) -> String {
    match FmuPlant::open(path) {
        Ok(_) => panic!("{} opened", path.display()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_missing_fmu_names_the_build_command() {
    let message = open_error(Path::new("/no/such/BrakeCorner.fmu"));
    assert!(message.contains("/no/such/BrakeCorner.fmu") && message.contains(FMU_BUILD_COMMAND), "{message}");
}

#[test]
fn a_file_that_is_no_fmu_is_named_as_such() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("not-an-fmu.fmu");
    std::fs::write(&path, b"just text").unwrap();
    let message = open_error(&path);
    assert!(message.contains("is not an FMI 2.0 FMU"), "{message}");
}

#[test]
fn the_real_fmu_steps_reports_and_takes_the_pressure_live() {
    let mut plant = FmuPlant::open(&real_fmu()).expect("the FMU opens");
    let info = plant.info().clone();
    for name in ["T_norm", "omega1", "contact", "events", "Tf", "stuck"] {
        assert!(info.output_names.iter().any(|n| n == name), "output {name} in {:?}", info.output_names);
    }
    assert_eq!(info.step_size, 1.0 / 2048.0, "DefaultExperiment stepSize");
    assert!((info.omega_n - 146.56).abs() < 0.1, "ωn from K12 and I1: {}", info.omega_n);
    assert_eq!(info.defaults.clearance_model, ClearanceModel::Exact);
    assert!((info.defaults.p_r - 0.17e6).abs() < 1e-6);

    let omega1 = info.output_names.iter().position(|n| n == "omega1").unwrap();
    let tf = info.output_names.iter().position(|n| n == "Tf").unwrap();
    let mut row = vec![0.0; info.output_names.len()];
    plant.read_outputs(&mut row).unwrap();
    let start_speed = row[omega1];
    let h = info.step_size;
    for i in 0..2048u32 {
        plant.do_step(i as f64 * h, h).unwrap();
    }
    plant.read_outputs(&mut row).unwrap();
    assert!(row[omega1] < start_speed, "the rotor slows: {start_speed} -> {}", row[omega1]);

    // The same second with 0.01 MPa more from t = 1 s: Tf one step later is higher by 2·μ·R·Δp·A.
    let mut pressed = FmuPlant::open(&real_fmu()).unwrap();
    for i in 0..2048u32 {
        pressed.do_step(i as f64 * h, h).unwrap();
    }
    pressed.set_pressure(0.18e6).unwrap();
    assert_eq!(pressed.read_pressure().unwrap(), 0.18e6);
    plant.do_step(1.0, h).unwrap();
    pressed.do_step(1.0, h).unwrap();
    let mut pressed_row = row.clone();
    plant.read_outputs(&mut row).unwrap();
    pressed.read_outputs(&mut pressed_row).unwrap();
    let p = brake_corner::model::Params::paper();
    let expected = 2.0 * p.mu * p.r_eff * 0.01e6 * p.derived().area;
    let seen = pressed_row[tf] - row[tf];
    assert!((seen / expected - 1.0).abs() < 0.05, "Tf rose by {seen}, expected ≈ {expected}");

    // A restart with other parameters starts again at t = 0.
    let setup =
        brake_tui::plant::RunSetup { b: 2.0 * info.defaults.b, clearance_model: ClearanceModel::Tanh, ..info.defaults };
    plant.restart(&setup).unwrap();
    plant.read_outputs(&mut row).unwrap();
    assert_eq!(row[omega1], start_speed);
    plant.do_step(0.0, h).unwrap();
}
