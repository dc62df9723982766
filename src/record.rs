//! Sampled runs: a `Simulation` read at a fixed rate, as named columns (the CLI's CSV, the
//! report's figures and tables, the tests).

use crate::analysis::regimes::{regime_table, RegimeTable};
use crate::analysis::signals::{CsvWriter, SignalError};
use crate::analysis::AnalysisError;
use crate::model::Params;
use crate::sim::{
    Outputs, RegimeSample, RegimeSignals, SimError, Simulation, SolverOptions, OUTPUT_COUNT, OUTPUT_NAMES,
};

/// Where a recorded run ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StopAt {
    /// At the first sample at or after the rotor's standstill (at most `max_time`).
    Standstill { max_time: f64 },
    /// At this time.
    Time(f64),
}

/// A run sampled at `rate` per second from t = 0: every output ([`Outputs`]), or only what
/// the regime table reads ([`RegimeSample`], `record_for_regimes`).
#[derive(Clone, Debug)]
pub struct Recording<S = Outputs> {
    pub rate: f64,
    pub samples: Vec<S>,
    /// Rotor standstill time, if reached.
    pub standstill_time: Option<f64>,
    /// Contact switches located by the engine up to standstill (or the end of the run).
    pub contact_switches: u64,
    /// The engine's work.
    pub steps: u64,
    pub rhs_evals: u64,
    /// The clearance, for finding the contact state of the samples again.
    pub b: f64,
}

impl<S: RegimeSignals> Recording<S> {
    /// The regime table (docs/model.md §6a) of the samples.
    pub fn regime_table(&self) -> Result<RegimeTable, AnalysisError> {
        let samples: Vec<RegimeSample> = self.samples.iter().map(S::regime_sample).collect();
        let column = |signal: fn(&RegimeSample) -> f64| samples.iter().map(signal).collect::<Vec<f64>>();
        regime_table(&column(|s| s.time), &column(|s| s.t_norm), &column(|s| s.omega1), &column(|s| s.delta), self.b)
    }

    /// The time of the last sample (0 for none).
    pub fn end_time(&self) -> f64 {
        self.samples.last().map_or(0.0, |s| s.regime_sample().time)
    }
}

impl Recording {
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        if name == "time" {
            return Some(self.samples.iter().map(|o| o.time).collect());
        }
        let index = OUTPUT_NAMES.iter().position(|&n| n == name)?;
        Some(self.samples.iter().map(|o| o.values()[index]).collect())
    }

    pub fn time(&self) -> Vec<f64> {
        self.column("time").unwrap_or_default()
    }

    /// Writes `time,<every output>` as CSV (numbers round-trip exactly).
    pub fn write_csv(&self, path: &std::path::Path) -> Result<(), SignalError> {
        let io = |e: std::io::Error| SignalError::Io { path: path.to_path_buf(), message: e.to_string() };
        let mut names = vec!["time"];
        names.extend(OUTPUT_NAMES);
        let mut out = CsvWriter::create(path, &names).map_err(io)?;
        let mut row = [0.0; OUTPUT_COUNT + 1];
        for o in &self.samples {
            row[0] = o.time;
            row[1..].copy_from_slice(&o.values());
            out.write_row(&row).map_err(io)?;
        }
        out.finish().map_err(io)
    }
}

/// Runs `sim` from its current state, sampling at k/rate (k = 0, 1, …) until `stop`.
pub fn record(sim: &mut Simulation, rate: f64, stop: StopAt) -> Result<Recording, SimError> {
    record_with(sim, rate, stop, |_, _| Ok(()))
}

/// `record`, with `before_sample(sim, t)` called before the engine advances to each sample
/// time t (an input schedule applies its changes there; with constant inputs it does nothing).
pub fn record_with(
    sim: &mut Simulation,
    rate: f64,
    stop: StopAt,
    before_sample: impl FnMut(&mut Simulation, f64) -> Result<(), SimError>,
) -> Result<Recording, SimError> {
    sample_run(sim, rate, stop, before_sample, Simulation::outputs)
}

/// `record` keeping only the regime table's four signals: the same table, standstill and
/// counts without the pads' series and the whole outputs at every sample (`simulate` without
/// a CSV).
pub fn record_for_regimes(sim: &mut Simulation, rate: f64, stop: StopAt) -> Result<Recording<RegimeSample>, SimError> {
    sample_run(sim, rate, stop, |_, _| Ok(()), Simulation::regime_sample)
}

/// The sampling loop of every recording: `before_sample`, then the engine to t, then `sample`.
fn sample_run<S>(
    sim: &mut Simulation,
    rate: f64,
    stop: StopAt,
    mut before_sample: impl FnMut(&mut Simulation, f64) -> Result<(), SimError>,
    sample: impl Fn(&Simulation) -> S,
) -> Result<Recording<S>, SimError> {
    if !(rate > 0.0 && rate.is_finite()) {
        return Err(SimError::BadSampleRate(rate));
    }
    let max_time = match stop {
        StopAt::Standstill { max_time } => max_time,
        StopAt::Time(t) => t,
    };
    let mut samples = Vec::with_capacity((max_time * rate) as usize + 2);
    // Sample times from an integer counter: t = k/rate never drifts.
    let mut k: u64 = 0;
    loop {
        let t = k as f64 / rate;
        if t > max_time * (1.0 + 1e-12) {
            break;
        }
        before_sample(sim, t)?;
        sim.advance_to(t)?;
        samples.push(sample(sim));
        if matches!(stop, StopAt::Standstill { .. }) && sim.standstill_time().is_some_and(|ts| t >= ts) {
            break;
        }
        k += 1;
    }
    let stats = sim.stats();
    Ok(Recording {
        rate,
        samples,
        standstill_time: sim.standstill_time(),
        contact_switches: sim.standstill_switches().unwrap_or(sim.contact_switches()),
        steps: stats.accepted + stats.rejected,
        rhs_evals: stats.rhs_evals,
        b: sim.params().b,
    })
}

/// The paper's stop with these parameters, sampled to standstill.
pub fn record_stop(params: Params, options: SolverOptions, rate: f64) -> Result<Recording, SimError> {
    let mut sim = Simulation::new(params, options)?;
    record(&mut sim, rate, StopAt::Standstill { max_time: 60.0 })
}
