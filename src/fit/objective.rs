//! The fit's objective (docs/model.md §8b): the model's stop against the measured one in the
//! order domain — order tracks against rotor speed and the regime table read from torque —
//! both processed alike: the model's T̄ gets the measurement's own noise level before either
//! is read, so that the noise raises the model's T̄pp as it raises the measured one.

use crate::analysis::contact_from_torque::{contact_from_torque, regime_table_from_torque};
use crate::analysis::orders::{order_tracks, OrderConfig, OrderTracks};
use crate::analysis::regimes::{regime_table_of_contact, RegimeRow, RegimeTable};
use crate::analysis::signals::GaussianNoise;
use crate::model::{Inputs, Params};
use crate::record::{record_for_regimes, StopAt};
use crate::rig::Measurement;
use crate::sim::{Simulation, SolverOptions};

/// Integration steps one stop of the fit may take (a sweep's budget: 150 times the paper's stop).
pub const WORK_BUDGET_STEPS: u64 = crate::sweep::stop::WORK_BUDGET_STEPS;

/// The fit's order tracks step 4 times the paper's hop (392 samples, still ≈ 10 frames per
/// 4096-sample window): on the synthetic measurement the objective moves by under 4 % and a
/// stop's analysis takes ≈ 15 % less.
pub const TRACK_HOP_FACTOR: usize = 4;

/// The floor added to order amplitudes before their logarithms are compared [T̄]: below it a
/// track is noise and leakage, and its ratio says nothing.
pub const TRACK_FLOOR: f64 = 0.01;
/// A regime's band is compared in units of this many rev/min of it where the model's regime is
/// of another kind (10 rev/min ≈ 0.2 s of the stop: an edge moves by whole impacts).
pub const EDGE_SCALE_RPM: f64 = 10.0;
/// Weight of one regime's squared log T̄pp ratio against one order track's mean square.
pub const PP_WEIGHT: f64 = 1.0;
/// The largest |log ratio| of one regime's T̄pp (a factor e).
pub const PP_LOG_LIMIT: f64 = 1.0;
/// Weight of one regime's squared band residual (in EDGE_SCALE_RPM).
pub const EDGE_WEIGHT: f64 = 0.01;
/// The standstill time is compared in units of this [s].
pub const STANDSTILL_SCALE: f64 = 0.1;
/// Weight of the squared standstill residual.
pub const STANDSTILL_WEIGHT: f64 = 0.01;
/// The T̄pp residual of a measured regime the model has no regime of its kind for: as large
/// as a T̄pp 35 % off.
pub const MISSING_REGIME: f64 = 0.3;
/// The seed of the noise added to the model's torque: the same for every evaluation, so that
/// the objective is a deterministic function of the parameters.
const MODEL_NOISE_SEED: u64 = 0x0005_EED0_FF17;

/// What the fit compares of a stop.
#[derive(Clone, Debug, PartialEq)]
pub struct Features {
    pub tracks: OrderTracks,
    /// The regime table read from the torque (with the measurement's deadband).
    pub regimes: RegimeTable,
    /// The standstill time, if the stop reached it [s].
    pub standstill: Option<f64>,
}

/// The measured stop as the objective reads it.
#[derive(Clone, Debug)]
pub struct Target {
    pub measurement: Measurement,
    pub features: Features,
    /// The noise on the measured T̄ and the deadband of its contact state.
    pub noise_sigma: f64,
    pub deadband: f64,
    /// The order tracker's settings (the paper's, at `TRACK_HOP_FACTOR` times its hop).
    pub orders: OrderConfig,
    /// Frames of the measured tracks that are compared: above the speed where orders separate.
    pub compared_frames: Vec<usize>,
    /// The inputs of the rig's stop (p_r, T_ext), held constant.
    pub inputs: Inputs,
}

impl Target {
    /// Reads the measured stop; fails when it is shorter than one order-track window or holds
    /// no regime after the start-up.
    pub fn new(measurement: Measurement, inputs: Inputs) -> Result<Target, super::FitError> {
        let mut orders = OrderConfig::default();
        orders.stft.hop *= TRACK_HOP_FACTOR;
        let source = measurement.source.clone();
        let too_short =
            |why: String| super::FitError(format!("{source}: the measurement is too short for a fit: {why}"));
        if measurement.time.len() < orders.stft.window_len {
            return Err(too_short(format!(
                "{} samples, fewer than one order-track window of {}",
                measurement.time.len(),
                orders.stft.window_len
            )));
        }
        let read = regime_table_from_torque(&measurement.time, &measurement.t_norm, &measurement.omega1)
            .map_err(|e| super::FitError(format!("{source}: {e}")))?;
        if !read.table.rows.iter().any(|r| !r.startup) {
            return Err(too_short(format!("its {:.2} s hold no regime after the start-up", measurement.duration())));
        }
        let tracks = order_tracks(&measurement.time, &measurement.t_norm, &measurement.omega1, &orders)
            .map_err(|e| super::FitError(format!("{source}: order tracks: {e}")))?;
        let separated = orders.separated_above_rpm(measurement.rate);
        let compared_frames = (0..tracks.rpm.len()).filter(|&i| tracks.rpm[i] >= separated).collect();
        let standstill = measurement.standstill.or(at_standstill(&measurement.omega1).then_some(read.table.t_end));
        Ok(Target {
            features: Features { tracks, regimes: read.table, standstill },
            measurement,
            noise_sigma: read.noise_sigma,
            deadband: read.deadband,
            orders,
            compared_frames,
            inputs,
        })
    }

    /// `base` with the measured start speed: the fit's start and every stop it runs.
    pub fn start_params(&self, base: &Params) -> Params {
        let mut params = base.clone();
        params.omega0 = self.measurement.omega0;
        params
    }

    /// Runs the model's stop (to standstill if the measurement reaches it, else over its
    /// duration) and reads it as the measurement is read.
    pub fn model_features(&self, params: &Params) -> Result<Features, String> {
        let params = params.clone();
        let stop = match self.features.standstill {
            Some(t) => StopAt::Standstill { max_time: 2.0 * t + 5.0 },
            None => StopAt::Time(self.measurement.duration()),
        };
        let mut sim: Simulation =
            Simulation::with_inputs(params, self.inputs, SolverOptions::default()).map_err(|e| e.to_string())?;
        sim.set_work_budget(Some(WORK_BUDGET_STEPS));
        let recording = record_for_regimes(&mut sim, self.measurement.rate, stop).map_err(|e| e.to_string())?;
        let time: Vec<f64> = recording.samples.iter().map(|s| s.time).collect();
        let omega1: Vec<f64> = recording.samples.iter().map(|s| s.omega1).collect();
        let mut noise = GaussianNoise::new(MODEL_NOISE_SEED);
        let t_norm: Vec<f64> =
            recording.samples.iter().map(|s| s.t_norm + self.noise_sigma * noise.next_value()).collect();
        if let Some(i) = t_norm.iter().position(|v| !v.is_finite()) {
            return Err(format!("non-finite torque at t = {} s", time[i]));
        }
        let contact = contact_from_torque(&t_norm, self.noise_sigma);
        let regimes = regime_table_of_contact(&time, &t_norm, &omega1, &contact).map_err(|e| e.to_string())?;
        let tracks = order_tracks(&time, &t_norm, &omega1, &self.orders).map_err(|e| e.to_string())?;
        Ok(Features { tracks, regimes, standstill: recording.standstill_time })
    }

    /// The weighted residuals of a model stop against the measured one: their squares sum to
    /// the objective. Always the same length, so that they can be differentiated.
    pub fn residuals(&self, model: &Features) -> Vec<f64> {
        let mut out = Vec::new();
        let measured = &self.features;
        // Order tracks: log amplitude ratios at the measured frames' speeds, each order's mean square.
        let frames = self.compared_frames.len().max(1) as f64;
        for &i in &self.compared_frames {
            let model_amplitudes = amplitudes_near(&model.tracks, measured.tracks.rpm[i]);
            for (n, m_track) in measured.tracks.amp.iter().enumerate() {
                let r = match model_amplitudes.as_ref().and_then(|a| a.get(n)) {
                    Some(a) => ((a + TRACK_FLOOR) / (m_track[i] + TRACK_FLOOR)).ln(),
                    None => 1.0, // the model never passes this speed
                };
                out.push(r / frames.sqrt());
            }
        }
        // The regime table, graded so that a regime that appears or vanishes is a step of one
        // regime, not of the whole table: for every measured regime the T̄pp of the model's
        // regime of the same kind that overlaps it most in speed (log ratio), and the speeds
        // inside its band where the model's regime is of another kind (its edges).
        let m_rows = rows_after_startup(&measured.regimes);
        let s_rows = rows_after_startup(&model.regimes);
        for m in &m_rows {
            let (lo, hi) = (m.rpm_end.min(m.rpm_start), m.rpm_end.max(m.rpm_start));
            let overlap =
                |s: &RegimeRow| (hi.min(s.rpm_start.max(s.rpm_end)) - lo.max(s.rpm_end.min(s.rpm_start))).max(0.0);
            let same_kind = s_rows
                .iter()
                .filter(|s| s.kind == m.kind && overlap(s) > 0.0)
                .max_by(|a, b| overlap(a).total_cmp(&overlap(b)));
            out.push(
                PP_WEIGHT.sqrt()
                    * match same_kind {
                        // Bounded: a regime of a few samples (T̄pp ≈ 0) is one wrong regime, not more.
                        Some(s) => {
                            (s.t_norm_pp.max(1e-6) / m.t_norm_pp.max(1e-6)).ln().clamp(-PP_LOG_LIMIT, PP_LOG_LIMIT)
                        }
                        None => MISSING_REGIME,
                    },
            );
            let other_kind: f64 = s_rows.iter().filter(|s| s.kind != m.kind).map(|s| overlap(s)).sum();
            let uncovered = (hi - lo) - s_rows.iter().map(|s| overlap(s)).sum::<f64>();
            out.push(EDGE_WEIGHT.sqrt() * (other_kind + uncovered.max(0.0)) / EDGE_SCALE_RPM);
        }
        if let Some(t) = measured.standstill {
            let r = match model.standstill {
                Some(s) => (s - t) / STANDSTILL_SCALE,
                None => 10.0,
            };
            out.push(STANDSTILL_WEIGHT.sqrt() * r);
        }
        out
    }

    /// Residuals that stand for a stop that failed: as bad as a wrong regime sequence everywhere.
    pub fn failed_residuals(&self) -> Vec<f64> {
        let n = self.residuals(&self.features).len();
        vec![1.0; n]
    }

    /// How many of the residuals are independent, for the confidence intervals: the frames of
    /// a track overlap (hop 98 of a 4096-sample window), so one window's worth of frames is one
    /// independent residual per order; every regime residual counts once.
    pub fn independent_residuals(&self) -> f64 {
        let per_window = self.orders.stft.window_len as f64 / self.orders.stft.hop as f64;
        let track = self.orders.orders as f64 * (self.compared_frames.len() as f64 / per_window).max(1.0);
        let regimes = 2.0 * rows_after_startup(&self.features.regimes).len() as f64;
        track + regimes + f64::from(u8::from(self.features.standstill.is_some()))
    }
}

/// The rows the fit compares: every regime after the start-up.
pub fn rows_after_startup(table: &RegimeTable) -> Vec<&RegimeRow> {
    table.rows.iter().filter(|r| !r.startup).collect()
}

/// Speeds this close [rev/min] beyond the model's first or last frame read that frame: the
/// start speed is estimated (within ≈ 0.01 rev/min), so the first measured frame can lie just
/// above the model's.
const TRACK_EDGE_RPM: f64 = 2.0;

/// The model's order amplitudes at a measured frame's speed (interpolated, or the nearest end
/// frame within `TRACK_EDGE_RPM`).
fn amplitudes_near(tracks: &OrderTracks, rpm: f64) -> Option<Vec<f64>> {
    tracks.amplitudes_at(rpm).or_else(|| {
        [0, tracks.rpm.len().checked_sub(1)?]
            .into_iter()
            .find(|&i| (tracks.rpm[i] - rpm).abs() <= TRACK_EDGE_RPM)
            .map(|i| tracks.amp.iter().map(|track| track[i]).collect())
    })
}

/// Whether the record reaches the rotor's standstill (a sample with ω1 ≤ 0).
fn at_standstill(omega1: &[f64]) -> bool {
    omega1.iter().any(|&w| w <= 0.0)
}
