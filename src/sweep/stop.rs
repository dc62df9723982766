//! One stop of a sweep, reduced to the numbers of its result row; its time series is dropped
//! before the next stop starts.

use crate::analysis::orders::{order_tracks, OrderConfig};
use crate::analysis::regimes::{ContactKind, RegimeRow};
use crate::analysis::stft::check_signal;
use crate::model::{Inputs, Params};
use crate::record::{record, Recording, StopAt};
use crate::sim::{Simulation, SolverOptions};

/// Samples per second: `brake-corner simulate`'s default, so that a sweep row and the
/// `simulate` run of the same parameters read the same samples.
pub const SAMPLE_RATE: f64 = 2048.0;

/// Integration steps one stop may take: the paper's stop takes 6 187, so this leaves room for
/// stops 150 times its work, while a stiff row (inertia_ratio = 1e-9 takes ≈ 350 000 steps
/// per simulated millisecond) fails in about a second instead of running for hours.
pub const WORK_BUDGET_STEPS: u64 = 1_000_000;

/// The order whose peak a result row reports (the paper's judder order).
const PEAK_ORDER: usize = 2;

/// What one stop gave.
#[derive(Clone, Debug, PartialEq)]
pub struct StopSummary {
    /// Why the stop failed or did not stand still; `None` when it ran to standstill.
    pub error: Option<String>,
    /// The stop's numbers, unless it failed before it ended.
    pub measured: Option<Measured>,
}

/// The numbers of a stop that ran (to standstill or to the stop time).
#[derive(Clone, Debug, PartialEq)]
pub struct Measured {
    pub standstill_time: Option<f64>,
    pub contact_switches: u64,
    /// The largest |T_norm| of the samples.
    pub t_norm_abs_max: f64,
    /// Speed [rev/min] and amplitude of the order-2 track's maximum, read as `brake-corner
    /// analyze` reads it with its defaults (above the speed where neighbouring orders separate);
    /// `None` when the stop is shorter than one STFT window.
    pub order2_peak: Option<(f64, f64)>,
    pub regimes: Vec<RegimeRow>,
}

impl StopSummary {
    pub(crate) fn failed(error: String) -> StopSummary {
        StopSummary { error: Some(error), measured: None }
    }
}

/// The regime's kind as a result column spells it.
pub fn kind_label(row: &RegimeRow) -> &'static str {
    match row.kind {
        _ if row.startup => "start",
        ContactKind::FullContact => "full",
        ContactKind::SingleSided => "single",
        ContactKind::DoubleSided => "double",
    }
}

/// Runs the stop from t = 0 to the rotor's standstill, or to `stop_time` (in s) if it does not
/// stand still before; a failure of the engine is the summary's error.
pub fn run_stop(params: Params, inputs: Inputs, stop_time: f64) -> StopSummary {
    let recorded = Simulation::with_inputs(params, inputs, SolverOptions::default()).and_then(|mut sim: Simulation| {
        sim.set_work_budget(Some(WORK_BUDGET_STEPS));
        record(&mut sim, SAMPLE_RATE, StopAt::Standstill { max_time: stop_time })
    });
    match recorded {
        Ok(recording) => summarise(&recording, stop_time),
        Err(e) => StopSummary::failed(e.to_string()),
    }
}

fn summarise(recording: &Recording, stop_time: f64) -> StopSummary {
    if let Some(bad) = recording.samples.iter().find(|o| !o.values().iter().all(|v| v.is_finite())) {
        return StopSummary::failed(format!("non-finite output at t = {} s", bad.time));
    }
    let time = recording.time();
    let t_norm = recording.column("T_norm").unwrap_or_default();
    let regimes = match recording.regime_table() {
        Ok(table) => table.rows,
        Err(e) => return StopSummary::failed(format!("regime table: {e}")),
    };
    let error = match recording.standstill_time {
        Some(_) => None,
        None => Some(format!("no standstill by t = {stop_time} s")),
    };
    let measured = Measured {
        standstill_time: recording.standstill_time,
        contact_switches: recording.contact_switches,
        t_norm_abs_max: t_norm.iter().fold(0.0, |max, v| v.abs().max(max)),
        order2_peak: order2_peak(&time, &t_norm, &recording.column("omega1").unwrap_or_default()),
        regimes,
    };
    StopSummary { error, measured: Some(measured) }
}
/// `brake-corner analyze`'s peak of order 2 with its defaults (T_norm against omega1, the
/// rotor angle integrated from the speed).
fn order2_peak(time: &[f64], t_norm: &[f64], omega1: &[f64]) -> Option<(f64, f64)> {
    let config = OrderConfig::default();
    let sample_rate = check_signal(time, t_norm, &config.stft).ok()?;
    let tracks = order_tracks(time, t_norm, omega1, &config).ok()?;
    tracks.peak(PEAK_ORDER, config.separated_above_rpm(sample_rate))
}
