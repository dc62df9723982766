//! The paper-reproduction report (issue 6): the runs it needs, the paper's Tables 2–4 beside
//! this model's numbers (with the disagreements said in words), and the figures as PNG.
//!
//! Tables are data structs built by functions (so tests can check them) and rendered to
//! Markdown; figures are drawn with plotters into a directory.

pub mod figures;
pub mod plot;
pub mod tables;

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::analysis::signal_math::centred_average;
use crate::analytic::QuasiLinear;
use crate::model::{rad_s_to_rpm, ClearanceModel, Params, State};
use crate::record::{record, record_stop, Recording, StopAt};
use crate::sim::{Simulation, SolverOptions};

/// Samples per second of every run (the FMU's default step 2^-11 s).
pub const SAMPLE_RATE: f64 = 2048.0;
/// Regularizing factors of method A in the paper's Table 4.
pub const SHARP_TANH: f64 = 1e6;
pub const SMOOTH_TANH: f64 = 100.0;
/// Shaft damping ratio of the paper's damped quasi-linear column (Table 3).
pub const DAMPED_ZETA1: f64 = 0.008;
/// The speed axis of the figures and bands: Ω1 averaged over a centred 0.25 s (docs/model.md §6a).
const SPEED_AVERAGE_WINDOW: f64 = 0.25;
/// Longest run [s]; the paper's stop ends at ≈ 20.2 s.
const MAX_RUN_TIME: f64 = 60.0;

/// A recorded run with its speed axis.
#[derive(Clone, Debug)]
pub struct Run {
    pub recording: Recording,
    /// Ω1 averaged over a centred 0.25 s window at every sample [rev/min].
    pub rpm: Vec<f64>,
}

impl Run {
    fn new(recording: Recording) -> Run {
        let time = recording.time();
        let omega1 = recording.column("omega1").unwrap_or_default();
        let rpm = centred_average(&time, &omega1, SPEED_AVERAGE_WINDOW / 2.0).into_iter().map(rad_s_to_rpm).collect();
        Run { recording, rpm }
    }

    /// A named output column (see [`crate::sim::OUTPUT_NAMES`]).
    pub fn column(&self, name: &str) -> Vec<f64> {
        self.recording.column(name).unwrap_or_default()
    }

    /// The averaged speed at time `t` [rev/min] (nearest sample).
    pub fn rpm_at(&self, t: f64) -> f64 {
        let last = self.rpm.len().saturating_sub(1);
        let index = ((t * self.recording.rate).round().max(0.0) as usize).min(last);
        self.rpm.get(index).copied().unwrap_or(f64::NAN)
    }

    /// The first sample whose averaged speed has fallen to `rpm` or below.
    pub fn first_at_or_below(&self, rpm: f64) -> Option<usize> {
        self.rpm.iter().position(|&r| r <= rpm)
    }
}

/// Every run the report reads: the nonlinear stop by both methods and the quasi-linear model.
#[derive(Clone, Debug)]
pub struct Runs {
    pub params: Params,
    /// Method B (exact events), the default stop.
    pub method_b: Run,
    /// Method A, s = 1e6 and s = 100.
    pub method_a_sharp: Run,
    pub method_a_smooth: Run,
    /// No clearance, ζ1 = 0 and ζ1 = 0.008 (pad damping as in the parameters).
    pub quasi_linear_undamped: Run,
    pub quasi_linear_damped: Run,
    /// Wall time of the five runs [s].
    pub wall_seconds: f64,
}

fn with(params: &Params, settings: &[(&str, f64)]) -> Result<Params, String> {
    let mut p = params.clone();
    for &(name, value) in settings {
        p.set(name, value).map_err(|e| e.to_string())?;
    }
    Ok(p)
}

fn stop_of(params: Params) -> Result<Run, String> {
    record_stop(params, SolverOptions::default(), SAMPLE_RATE).map(Run::new).map_err(|e| e.to_string())
}

/// The quasi-linear model (no clearance) started on its mean motion: δ(0) equal to the mean
/// twist (Λ·I1 − Trf)/K12 of Eq 15 and both bodies at Ω0, so that the run carries only θa1
/// from rest, as the closed form does, and no free oscillation from a start off the mean.
pub fn quasi_linear_run(params: &Params) -> Result<Recording, String> {
    let mut p = params.clone();
    p.clearance = ClearanceModel::None;
    let closed_form = QuasiLinear::from_params(&p).map_err(|e| e.to_string())?;
    // θr1(0) with C0 = 0 is the mean twist: the flywheel's mean angle starts at 0.
    let mean_twist = closed_form.theta_r1(0.0);
    let start = State::new(0.0, mean_twist, p.omega0, p.omega0);
    let inputs = crate::model::Inputs { p_r: p.p_nom, t_ext: 0.0 };
    let mut sim: Simulation =
        Simulation::from_state(p, inputs, SolverOptions::default(), Some(start)).map_err(|e| e.to_string())?;
    record(&mut sim, SAMPLE_RATE, StopAt::Standstill { max_time: MAX_RUN_TIME }).map_err(|e| e.to_string())
}

impl Runs {
    pub fn simulate(params: &Params) -> Result<Runs, String> {
        let started = Instant::now();
        let exact = with(params, &[("clearance_model", ClearanceModel::Exact.code() as f64)])?;
        let tanh = ClearanceModel::Tanh.code() as f64;
        let runs = Runs {
            method_b: stop_of(exact)?,
            method_a_sharp: stop_of(with(params, &[("clearance_model", tanh), ("s", SHARP_TANH)])?)?,
            method_a_smooth: stop_of(with(params, &[("clearance_model", tanh), ("s", SMOOTH_TANH)])?)?,
            quasi_linear_undamped: Run::new(quasi_linear_run(&with(params, &[("zeta1", 0.0)])?)?),
            quasi_linear_damped: Run::new(quasi_linear_run(&with(params, &[("zeta1", DAMPED_ZETA1)])?)?),
            params: params.clone(),
            wall_seconds: 0.0,
        };
        Ok(Runs { wall_seconds: started.elapsed().as_secs_f64(), ..runs })
    }
}

/// What `write_report` wrote and how long it took.
#[derive(Clone, Debug)]
pub struct ReportSummary {
    pub files: Vec<PathBuf>,
    pub tables: tables::Tables,
    pub simulate_seconds: f64,
    pub analyse_seconds: f64,
    pub plot_seconds: f64,
}

/// Runs the paper's stop and its variants and writes `tables.md` and the figures into `dir`.
pub fn write_report(dir: &Path) -> Result<ReportSummary, String> {
    // Fail on a missing font before minutes of work, not after.
    plot::register_font()?;
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let runs = Runs::simulate(&Params::paper())?;
    let analysed = Instant::now();
    let tables = tables::Tables::from_runs(&runs)?;
    let analyse_seconds = analysed.elapsed().as_secs_f64();
    let plotted = Instant::now();
    let mut files = figures::draw_all(&runs, &tables, dir)?;
    let plot_seconds = plotted.elapsed().as_secs_f64();
    let markdown = tables.to_markdown(&files, runs.wall_seconds);
    let tables_path = dir.join("tables.md");
    std::fs::write(&tables_path, markdown).map_err(|e| format!("cannot write {}: {e}", tables_path.display()))?;
    files.insert(0, tables_path);
    Ok(ReportSummary { files, tables, simulate_seconds: runs.wall_seconds, analyse_seconds, plot_seconds })
}
