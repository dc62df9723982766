//! A rig measurement (docs/model.md §8b): time, shaft torque and rotor speed or angle, checked
//! and brought to the regime table's and the order tracker's signals. `brake-corner regimes`
//! reads a rig's record with it, and the fit its target.

use crate::analysis::contact_from_torque::speed_from_angle;
use crate::analysis::signal_math::sample_rate_of;
use crate::analysis::signals::Table;

/// A record that cannot be read: the message names the source, the column and the row.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct MeasurementError(pub String);

/// The torque of a measurement as recorded.
#[derive(Clone, Copy, Debug)]
pub enum Torque<'a> {
    /// T [N·m], positive while braking (`simulate`'s sign).
    Absolute(&'a [f64]),
    /// T/Tr.
    Normalized(&'a [f64]),
}

/// The rotor's motion as recorded.
#[derive(Clone, Copy, Debug)]
pub enum Speed<'a> {
    /// ω1 [rad/s].
    Omega(&'a [f64]),
    /// θ1 [rad, unwrapped], e.g. an encoder's counts times 2π/counts per revolution.
    Angle(&'a [f64]),
}

/// A measured stop, its time origin moved to 0.
#[derive(Clone, Debug, PartialEq)]
pub struct Measurement {
    /// Where it came from, for messages.
    pub source: String,
    pub time: Vec<f64>,
    pub t_norm: Vec<f64>,
    /// ω1 as recorded, or from θ1 (`contact_from_torque::speed_from_angle`).
    pub omega1: Vec<f64>,
    /// Samples per second.
    pub rate: f64,
    /// The speed at the first sample [rad/s]: the slope at t = 0 of the parabola through the
    /// angle over 0.1–2 s. The run starts mid-clearance, so the twist settles within the first
    /// tens of ms to a constant the parabola's offset takes up; 2 s average the order
    /// oscillations of ω1 (≈ ±0.5 rad/s) out. On the synthetic measurement it is within
    /// 0.0012 rad/s of the truth (a fit over the first 0.25 s: 0.033 rad/s, enough to move the
    /// impacts' chaotic detail and the objective by 80 times its value at the truth).
    pub omega0: f64,
    /// The rotor's standstill [s], when the record shows it: the first sample at ω1 ≤ 0, or
    /// from an encoder the vertex of the parabola through the angle's last 0.5 s of motion
    /// (the counts stop up to ≈ 40 ms before the rotor does: at 5.5 rad/s² the last count of
    /// 1.5e-3 rad takes that long).
    pub standstill: Option<f64>,
    /// The column names the record was read from (torque, speed).
    pub columns: (&'static str, &'static str),
}

/// The span the start speed is fitted over [s].
const START_FIT: (f64, f64) = (0.1, 2.0);

impl Measurement {
    /// Reads the columns of a CSV table: `time`; `T_norm` or `T`; `omega1` or `theta1` (the
    /// first of each pair wins when both are present); other columns are ignored. `tr` turns T
    /// into T̄.
    pub fn from_table(table: &Table, source: &str, tr: f64) -> Result<Measurement, MeasurementError> {
        let has = |name: &str| table.names().iter().any(|n| n == name);
        let column = |name: &str| table.column(name).map_err(|e| MeasurementError(format!("{source}: {e}")));
        let available = table.names().join(", ");
        if !has("time") {
            return Err(MeasurementError(format!("{source}: no `time` column (columns: {available})")));
        }
        let torque = if has("T_norm") {
            Torque::Normalized(column("T_norm")?)
        } else if has("T") {
            Torque::Absolute(column("T")?)
        } else {
            return Err(MeasurementError(format!("{source}: no torque column `T_norm` or `T` (columns: {available})")));
        };
        let speed = if has("omega1") {
            Speed::Omega(column("omega1")?)
        } else if has("theta1") {
            Speed::Angle(column("theta1")?)
        } else {
            return Err(MeasurementError(format!(
                "{source}: no speed column `omega1` or `theta1` (columns: {available})"
            )));
        };
        Measurement::from_columns(source, column("time")?, torque, speed, tr)
    }

    /// Checks and converts recorded columns (equal lengths, finite values, time strictly
    /// increasing and uniform within 1 %); errors name the source, the column and the row.
    pub fn from_columns(
        source: &str,
        time: &[f64],
        torque: Torque,
        speed: Speed,
        tr: f64,
    ) -> Result<Measurement, MeasurementError> {
        let (torque_name, torque_values) = match torque {
            Torque::Absolute(v) => ("T", v),
            Torque::Normalized(v) => ("T_norm", v),
        };
        let (speed_name, speed_values) = match speed {
            Speed::Omega(v) => ("omega1", v),
            Speed::Angle(v) => ("theta1", v),
        };
        for (name, values) in [("time", time), (torque_name, torque_values), (speed_name, speed_values)] {
            if values.len() != time.len() {
                return Err(MeasurementError(format!(
                    "{source}: column `{name}` has {} rows, `time` has {}",
                    values.len(),
                    time.len()
                )));
            }
            if let Some(row) = values.iter().position(|v| !v.is_finite()) {
                return Err(MeasurementError(format!(
                    "{source}: row {row}, column `{name}`: {} is not a finite number",
                    values[row]
                )));
            }
        }
        if time.len() < 3 {
            return Err(MeasurementError(format!("{source}: {} rows: a record needs at least 3", time.len())));
        }
        let rate = sample_rate_of(time).map_err(|e| MeasurementError(format!("{source}: column `time`: {e}")))?;
        let t0 = time[0];
        let time: Vec<f64> = time.iter().map(|t| t - t0).collect();
        let t_norm: Vec<f64> = match torque {
            Torque::Absolute(v) => v.iter().map(|t| t / tr).collect(),
            Torque::Normalized(v) => v.to_vec(),
        };
        let (omega1, angle) = match speed {
            Speed::Omega(w) => {
                let mut angle = vec![0.0; w.len()];
                for i in 1..w.len() {
                    angle[i] = angle[i - 1] + 0.5 * (w[i] + w[i - 1]) * (time[i] - time[i - 1]);
                }
                (w.to_vec(), angle)
            }
            Speed::Angle(theta) => (speed_from_angle(&time, theta), theta.iter().map(|a| a - theta[0]).collect()),
        };
        let omega0 = quadratic_fit(&time, &angle, START_FIT.0, START_FIT.1).map_or(f64::NAN, |c| c[1]);
        let standstill = match speed {
            Speed::Omega(w) => w.iter().position(|&v| v <= 0.0).map(|i| time[i]),
            Speed::Angle(theta) => last_motion(&time, theta),
        };
        if omega0.is_nan() || omega0 <= 0.0 {
            return Err(MeasurementError(format!(
                "{source}: column `{speed_name}`: the rotor does not turn forward at the start (speed {omega0:.3} rad/s)"
            )));
        }
        Ok(Measurement {
            source: source.to_string(),
            time,
            t_norm,
            omega1,
            rate,
            omega0,
            standstill,
            columns: (torque_name, speed_name),
        })
    }

    /// Seconds from the first to the last sample.
    pub fn duration(&self) -> f64 {
        self.time.last().copied().unwrap_or(0.0)
    }
}

/// The seconds of motion before the last count the standstill parabola is fitted over.
const STANDSTILL_FIT_SECONDS: f64 = 0.5;

/// The standstill of an encoder's angle: where the parabola through the last
/// `STANDSTILL_FIT_SECONDS` before the last count change has its vertex (at least the time of
/// that change, at most 0.1 s after it); None while the angle still changes at the end.
fn last_motion(time: &[f64], theta: &[f64]) -> Option<f64> {
    let n = time.len();
    let last_change = (1..n).rev().find(|&i| theta[i] != theta[i - 1])?;
    if last_change + 1 >= n {
        return None;
    }
    let t_last = time[last_change];
    let c = quadratic_fit(time, theta, t_last - STANDSTILL_FIT_SECONDS, t_last)?;
    // θ = c0 + c1·t + c2·t²: the vertex −c1/(2·c2) where the decelerating rotor stops.
    let vertex = if c[2] < 0.0 { -c[1] / (2.0 * c[2]) } else { t_last };
    Some(vertex.clamp(t_last, t_last + 0.1))
}

/// The least-squares parabola c0 + c1·t + c2·t² through `values` over t0 ≤ t ≤ t1 (at least
/// three samples).
fn quadratic_fit(time: &[f64], values: &[f64], t0: f64, t1: f64) -> Option<[f64; 3]> {
    let a = time.partition_point(|&t| t < t0);
    let b = time.partition_point(|&t| t <= t1).max(a + 3).min(time.len());
    if b < a + 3 {
        return None;
    }
    // Normal equations in the powers of t − t0 (conditioned), shifted back below.
    let mut s = [0.0f64; 5];
    let mut r = [0.0f64; 3];
    for (&t, &v) in time[a..b].iter().zip(&values[a..b]) {
        let x = t - t0;
        let mut power = 1.0;
        for k in 0..5 {
            s[k] += power;
            if k < 3 {
                r[k] += power * v;
            }
            power *= x;
        }
    }
    let m = nalgebra::Matrix3::new(s[0], s[1], s[2], s[1], s[2], s[3], s[2], s[3], s[4]);
    let c = m.lu().solve(&nalgebra::Vector3::new(r[0], r[1], r[2]))?;
    // c0 + c1·(t − t0) + c2·(t − t0)² in powers of t.
    Some([c[0] - c[1] * t0 + c[2] * t0 * t0, c[1] - 2.0 * c[2] * t0, c[2]])
}
