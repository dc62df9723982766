//! The paper-reproduction report: the quasi-linear engine against the closed form,
//! the tables' contents, and `brake-corner report` writing every file.

use std::path::Path;
use std::process::Command;
use std::sync::OnceLock;

use brake_corner::analytic::QuasiLinear;
use brake_corner::model::{rpm_to_rad_s, ClearanceModel, Params};
use brake_corner::paper::{
    TABLE_2_DISTORTION as PAPER_TABLE_2_DISTORTION, TABLE_2_PRESSURE as PAPER_TABLE_2_PRESSURE,
    TABLE_2_TORQUE as PAPER_TABLE_2_TORQUE, TABLE_3 as PAPER_TABLE_3, TABLE_4 as PAPER_TABLE_4,
};
use brake_corner::report::tables::Tables;
use brake_corner::report::{quasi_linear_run, Runs};

fn runs_and_tables() -> &'static (Runs, Tables) {
    static CELL: OnceLock<(Runs, Tables)> = OnceLock::new();
    CELL.get_or_init(|| {
        let runs = Runs::simulate(&Params::paper()).expect("the report's runs");
        let tables = Tables::from_runs(&runs).expect("the report's tables");
        (runs, tables)
    })
}

fn peak_to_peak(values: impl Iterator<Item = f64>) -> f64 {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    hi - lo
}

#[test]
fn quasi_linear_two_dof_matches_the_closed_form_before_the_first_resonance() {
    // The closed form's assumptions made true in the engine: no clearance, C12 = cp = 0.
    let mut params = Params::paper();
    params.clearance = ClearanceModel::None;
    params.set("zeta1", 0.0).unwrap();
    params.set("zeta_pad", 0.0).unwrap();
    let closed = QuasiLinear::from_params(&params).unwrap();
    // Started on the mean motion (δ(0) = (Λ·I1 − Trf)/K12), so that the run carries no free
    // oscillation that the closed form drops.
    let recording = quasi_linear_run(&params).expect("the quasi-linear run");
    let t_norm = recording.column("T_norm").unwrap();
    // Bands above the order-2 resonance (≈ 700 rev/min); the paper compares 1.55 with 1.46 here.
    for (high, low) in [(1000.0, 900.0), (900.0, 800.0), (1040.0, 780.0)] {
        let (t0, t1) = (closed.time_at_rotor_speed(rpm_to_rad_s(high)), closed.time_at_rotor_speed(rpm_to_rad_s(low)));
        let (first, last) = ((t0 * recording.rate).ceil() as usize, (t1 * recording.rate).floor() as usize);
        let numerical = peak_to_peak(t_norm[first..=last].iter().copied());
        let analytical = closed.torque_norm_pp(t0, t1);
        let deviation = numerical / analytical - 1.0;
        println!(
            "{high:.0} → {low:.0} rev/min: T̄pp numerical {numerical:.3}, closed form {analytical:.3} ({:+.1} %)",
            100.0 * deviation
        );
        assert!(deviation.abs() < 0.10, "{high} → {low} rev/min: {numerical} vs {analytical}");
    }
}

#[test]
fn tables_hold_the_model_beside_the_paper() {
    let (runs, tables) = runs_and_tables();
    println!("simulations: {:.2} s", runs.wall_seconds);
    // Table 4: every method shows the paper's six regimes; method B within 10 % of the paper's B.
    for method in tables.table_4.methods() {
        let rows = method.paper_rows().unwrap_or_else(|| panic!("{}:\n{}", method.method, method.regimes.to_text()));
        assert_eq!(rows.len(), 6);
    }
    let b = tables.table_4.method_b.paper_rows().unwrap();
    for (row, paper) in b.iter().zip(PAPER_TABLE_4) {
        assert!(
            (row.t_norm_pp / paper.method_b - 1.0).abs() < 0.10,
            "{}: {} vs {}",
            paper.label,
            row.t_norm_pp,
            paper.method_b
        );
    }
    assert_eq!(tables.contact_switches, 225);
    assert!((tables.standstill_time.unwrap() - 20.197).abs() < 2e-3);
    // Table 3: four bands, high to low, in the order of the stop; finite values.
    let t3 = &tables.table_3;
    assert_eq!(t3.rows.len(), 4);
    for (row, paper) in t3.rows.iter().zip(PAPER_TABLE_3) {
        assert_eq!(row.paper, paper);
        assert!(row.band.rpm_high > row.band.rpm_low, "{row:?}");
        for v in [row.analytical, row.numerical_undamped, row.numerical_damped] {
            assert!(v.is_finite() && v > 0.0, "{row:?}");
        }
    }
    assert!(t3.rows.windows(2).all(|w| w[0].band.rpm_low >= w[1].band.rpm_high - 1.0));
    // Table 2: five orders at both speeds; the order-2 resonance shows at 635 rev/min.
    let t2 = &tables.table_2;
    for signal in [&t2.torque, &t2.pressure, &t2.distortion] {
        assert_eq!(signal.model.len(), 5);
        assert!(signal.model.iter().flatten().all(|v| v.is_finite()), "{signal:?}");
    }
    assert!(t2.torque.model[1][1] > 5.0 * t2.torque.model[1][0], "{:?}", t2.torque.model);
}

#[test]
fn full_contact_quasi_linear_equals_the_nonlinear_model() {
    // In full contact the nonlinear model is the quasi-linear one with its twist shifted by b:
    // over ΩB<Ω1<ΩA the damped quasi-linear T̄pp is Table 4's method-B value.
    let (_, tables) = runs_and_tables();
    let damped = tables.table_3.rows[0].numerical_damped;
    let nonlinear = tables.table_3.nonlinear_first_band_pp;
    println!("ΩB<Ω1<ΩA: quasi-linear ζ1 = 0.008 {damped:.3}, nonlinear method B {nonlinear:.3}");
    assert!((damped / nonlinear - 1.0).abs() < 0.05, "{damped} vs {nonlinear}");
}

fn brake_corner(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_brake-corner")).args(args).output().expect("binary runs")
}

#[test]
fn report_command_writes_the_tables_and_every_figure() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-test-out");
    let _ = std::fs::remove_dir_all(&dir);
    let out = brake_corner(&["report", "--out", dir.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "report failed: {}\n{stdout}", String::from_utf8_lossy(&out.stderr));
    // Timing is printed, not tested.
    println!("{}", stdout.lines().last().unwrap_or_default());
    let figures = [
        "fig_torque_vs_speed.png",
        "fig_stft.png",
        "fig_order_tracks.png",
        "fig_twist_vs_speed.png",
        "fig_envelope.png",
        "fig_order_spectra.png",
        "fig_rpm_order_map.png",
    ];
    for name in figures {
        let bytes = std::fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n") && bytes.len() > 10_000, "{name}: {} bytes", bytes.len());
    }
    let md = std::fs::read_to_string(dir.join("tables.md")).expect("tables.md");
    for name in figures {
        assert!(md.contains(&format!("]({name})")), "tables.md does not show {name}");
    }
    // Every paper value stands in the tables.
    let two_digits = PAPER_TABLE_4
        .iter()
        .flat_map(|r| [r.measured, r.method_a_s1e6, r.method_a_s100, r.method_b])
        .chain(PAPER_TABLE_3.iter().flat_map(|r| [r.measured, r.analytical, r.numerical_undamped, r.numerical_damped]));
    for value in two_digits {
        assert!(md.contains(&format!("{value:.2}")), "tables.md lacks the paper's {value:.2}");
    }
    for table in [PAPER_TABLE_2_TORQUE, PAPER_TABLE_2_PRESSURE, PAPER_TABLE_2_DISTORTION] {
        for value in table.iter().flatten() {
            assert!(md.contains(&format!("/ {value:.3}")), "tables.md lacks the paper's {value:.3}");
        }
    }
    // The disagreements are said in words next to the numbers.
    assert!(md.matches("cannot match the paper").count() >= 2, "{md}");
    assert!(md.contains("standstill") && md.contains("225"), "{md}");
}

#[test]
fn report_rejects_unknown_arguments() {
    let out = brake_corner(&["report", "--bogus"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--bogus"));
    let out = brake_corner(&["report", "stray"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("stray"));
}
