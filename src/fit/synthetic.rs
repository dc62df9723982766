//! A synthetic rig measurement made by the engine: what a rig records of a stop (shaft torque
//! with white noise, the rotor angle from an incremental encoder), for the fit's tests, its
//! benchmark and the worked example (`cargo run --release --example rig_measurement`).

use crate::analysis::signals::GaussianNoise;
use crate::model::Params;
use crate::record::{record, StopAt};
use crate::sim::{SimError, Simulation, SolverOptions};

/// The moved parameters of the acceptance measurement, as factors on the paper's set: each
/// 15–40 % away, the impact regimes kept (single-sided, double-sided, single-sided).
pub const ACCEPTANCE_MOVES: [(&str, f64); 4] = [("b", 1.3), ("X[2]", 1.2), ("X[3]", 0.8), ("zeta1", 0.8)];

/// The truth of the acceptance measurement: the paper's set with [`ACCEPTANCE_MOVES`].
pub fn acceptance_truth() -> Params {
    let mut p = Params::paper();
    for (name, factor) in ACCEPTANCE_MOVES {
        let v = p.get(name).unwrap_or(f64::NAN);
        p.set(name, v * factor).expect("the moves are valid parameters");
    }
    p
}

/// How the rig records.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rig {
    /// Samples per second.
    pub rate: f64,
    /// White noise on T, as a fraction of Tr.
    pub noise_of_tr: f64,
    /// Encoder counts per revolution (θ1 is quantized to 2π/counts, rounded down).
    pub counts: u32,
    /// Seconds recorded after the rotor's standstill.
    pub after_standstill: f64,
    pub seed: u64,
}

impl Default for Rig {
    /// The acceptance rig: 2048 Hz, 1 % of Tr, 4096 counts, 0.5 s after standstill.
    fn default() -> Self {
        Rig { rate: 2048.0, noise_of_tr: 0.01, counts: 4096, after_standstill: 0.5, seed: 1 }
    }
}

/// A recorded rig stop: time [s], T [N·m] with its noise, θ1 [rad] as the encoder reads it;
/// and what no rig records, for the checks: the engine's δ and ω1 at the same samples.
#[derive(Clone, Debug, PartialEq)]
pub struct RigRecord {
    pub time: Vec<f64>,
    pub torque: Vec<f64>,
    pub theta1: Vec<f64>,
    pub delta: Vec<f64>,
    pub omega1: Vec<f64>,
}

/// The stop of `truth` as `rig` records it.
pub fn measure(truth: &Params, rig: &Rig) -> Result<RigRecord, SimError> {
    let mut sim: Simulation = Simulation::new(truth.clone(), SolverOptions::default())?;
    let first = record(&mut sim, rig.rate, StopAt::Standstill { max_time: 120.0 })?;
    let end = first.standstill_time.unwrap_or(first.end_time()) + rig.after_standstill;
    let mut sim: Simulation = Simulation::new(truth.clone(), SolverOptions::default())?;
    let recording = record(&mut sim, rig.rate, StopAt::Time(end))?;
    let tr = truth.derived().tr;
    let count = std::f64::consts::TAU / f64::from(rig.counts);
    let mut noise = GaussianNoise::new(rig.seed);
    let time = recording.time();
    let torque = recording
        .column("T")
        .unwrap_or_default()
        .iter()
        .map(|t| t + rig.noise_of_tr * tr * noise.next_value())
        .collect();
    let theta1 = recording.column("theta1").unwrap_or_default().iter().map(|a| (a / count).floor() * count).collect();
    let column = |name: &str| recording.column(name).unwrap_or_default();
    Ok(RigRecord { time, torque, theta1, delta: column("delta"), omega1: column("omega1") })
}
