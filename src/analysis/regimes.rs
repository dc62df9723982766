//! The regime table (docs/model.md §6a): contact regimes found from the sampled contact state, their
//! speed bands and normalized peak-to-peak torque.
//!
//! Every face (simulate, regimes on an fmpy or rig CSV, the report) computes it here, from
//! samples, so they report the same numbers for the same samples; `crate::paper::compare`
//! sets it beside the published table.

use serde::{Deserialize, Serialize};

use super::signal_math::centred_average;
use super::AnalysisError;
use crate::model::clearance::contact_side;
use crate::model::rad_s_to_rpm;

/// Free-flight or +b contact intervals closer than this belong to one impact regime [s].
const CLUSTER_GAP: f64 = 1.0;
/// A single-sided stretch right after a double-sided regime and shorter than this is its tail [s].
const DOUBLE_SIDED_TAIL: f64 = 5.0;
/// Full-contact regimes are read over [t0 + CORE_MARGIN, t1 − CORE_MARGIN]: 2/(ζ1·ωn) ≈ 1.7 s,
/// past the decay after an impact regime and before the build-up of the next.
const CORE_MARGIN: f64 = 1.7;
/// The core when a full-contact regime is too short for the margins [s].
const SHORT_CORE: f64 = 0.5;
/// The speed axis: rotor speed averaged over a centred window of this length [s].
const SPEED_WINDOW: f64 = 0.25;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ContactKind {
    FullContact,
    SingleSided,
    DoubleSided,
}

impl std::str::FromStr for ContactKind {
    type Err = String;

    /// The kinds as the references' regime tables name them (tests/python/vehicle_reference.py).
    fn from_str(name: &str) -> Result<ContactKind, String> {
        match name {
            "full contact" => Ok(ContactKind::FullContact),
            "single-sided" => Ok(ContactKind::SingleSided),
            "double-sided" => Ok(ContactKind::DoubleSided),
            other => Err(format!("unknown regime kind {other:?}")),
        }
    }
}

impl ContactKind {
    pub fn label(self) -> &'static str {
        match self {
            ContactKind::FullContact => "full contact",
            ContactKind::SingleSided => "single-sided impacts",
            ContactKind::DoubleSided => "double-sided impacts",
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RegimeRow {
    /// The start-up bounce (the run starts mid-clearance): reported apart from the regimes of the stop.
    pub startup: bool,
    pub kind: ContactKind,
    pub t_start: f64,
    pub t_end: f64,
    /// Ω1 (0.25 s average) at the start and the end [rev/min].
    pub rpm_start: f64,
    pub rpm_end: f64,
    /// Peak-to-peak of T_norm over the regime (impacts) or over its core (full contact).
    pub t_norm_pp: f64,
    /// Times the shaft entered contact (either side) inside the regime.
    pub impacts: usize,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RegimeTable {
    pub rows: Vec<RegimeRow>,
    /// Where the table ends: the first sample at rotor standstill, or the last sample [s].
    pub t_end: f64,
    /// Sampled contact-state changes up to `t_end`.
    pub contact_switches: usize,
}

/// Maximal runs of samples where `held` is true, as index ranges [first, last].
fn runs_of(held: &[bool]) -> Vec<(usize, usize)> {
    let mut runs = Vec::new();
    let mut start = None;
    for (i, &h) in held.iter().enumerate() {
        match (h, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                runs.push((s, i - 1));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        runs.push((s, held.len() - 1));
    }
    runs
}

/// Groups index runs whose time gaps are under `gap` into spans [first, last]; a gap that
/// holds one of `barriers` always separates them (free flights before and after a
/// double-sided regime are two clusters, not one across it).
fn cluster(runs: &[(usize, usize)], time: &[f64], gap: f64, barriers: &[(usize, usize)]) -> Vec<(usize, usize)> {
    let mut spans: Vec<(usize, usize)> = Vec::new();
    for &(a, b) in runs {
        match spans.last_mut() {
            Some(last) if time[a] - time[last.1] < gap && !barriers.iter().any(|&(s, e)| last.1 < s && e < a) => {
                last.1 = b
            }
            _ => spans.push((a, b)),
        }
    }
    spans
}

/// max(hi) − min(lo) over a window (0 for an empty one).
fn peak_to_peak(lo: &[f64], hi: &[f64]) -> f64 {
    let low = lo.iter().fold(f64::INFINITY, |m, &v| m.min(v));
    let high = hi.iter().fold(f64::NEG_INFINITY, |m, &v| m.max(v));
    if low.is_finite() {
        high - low
    } else {
        0.0
    }
}

fn index_range(time: &[f64], t0: f64, t1: f64) -> (usize, usize) {
    let a = time.partition_point(|&t| t < t0);
    let b = time.partition_point(|&t| t <= t1);
    (a, b.max(a))
}

/// Where a regime's T̄pp is read (docs/model.md §6a): all of an impact regime; the core
/// [t0 + 1.7 s, t1 − 1.7 s] of a full-contact one, or its central 0.5 s when shorter.
pub fn reading_window(kind: ContactKind, t0: f64, t1: f64) -> (f64, f64) {
    if kind != ContactKind::FullContact {
        return (t0, t1);
    }
    if t1 - t0 - 2.0 * CORE_MARGIN >= SHORT_CORE {
        (t0 + CORE_MARGIN, t1 - CORE_MARGIN)
    } else {
        let middle = 0.5 * (t0 + t1);
        (middle - SHORT_CORE / 2.0, middle + SHORT_CORE / 2.0)
    }
}

impl RegimeRow {
    /// The time span this row's T̄pp is read over.
    pub fn reading_window(&self) -> (f64, f64) {
        reading_window(self.kind, self.t_start, self.t_end)
    }
}

/// What the regime table reads of each sample i (at time[i]): T_norm's bounds and the sides of
/// the clearance held since sample i − 1, and the entries into contact since then. Samples
/// of the state give bounds lo = hi = T_norm and the one side they are on; step outputs give
/// the extremes and sides of the whole communication step.
struct Track<'a> {
    time: &'a [f64],
    omega1: &'a [f64],
    lo: &'a [f64],
    hi: &'a [f64],
    positive: Vec<bool>,
    free: Vec<bool>,
    entries: Vec<usize>,
    switches: usize,
}

/// The checks every input shares: equal lengths (`lengths`: name and length of each further
/// column), at least two samples, increasing time.
fn check_columns(time: &[f64], lengths: [usize; 3]) -> Result<(), AnalysisError> {
    let n = time.len();
    if n < 2 || lengths.iter().any(|&l| l != n) {
        let [t_norm, omega1, delta] = lengths;
        return Err(AnalysisError::RegimeColumns { time: n, t_norm, omega1, delta });
    }
    let increases_at = |i: usize| time[i] > time[i - 1]; // false for NaN
    if let Some(i) = (1..n).find(|&i| !increases_at(i)) {
        return Err(AnalysisError::RegimeTimeNotIncreasing { index: i, previous: time[i - 1], value: time[i] });
    }
    Ok(())
}

/// The regime table of one stop from sampled signals. `b` is the clearance [rad] that decides
/// the contact state of each sample (δ > b, |δ| ≤ b, δ < −b).
pub fn regime_table(
    time: &[f64],
    t_norm: &[f64],
    omega1: &[f64],
    delta: &[f64],
    b: f64,
) -> Result<RegimeTable, AnalysisError> {
    check_columns(time, [t_norm.len(), omega1.len(), delta.len()])?;
    let contact: Vec<i8> = delta.iter().map(|&d| contact_side(d, b)).collect();
    regime_table_of_contact(time, t_norm, omega1, &contact)
}

/// The regime table from the contact state of every sample (−1, 0, +1), however it was found:
/// from δ ([`regime_table`]) or from the torque alone (`contact_from_torque`).
pub fn regime_table_of_contact(
    time: &[f64],
    t_norm: &[f64],
    omega1: &[f64],
    contact: &[i8],
) -> Result<RegimeTable, AnalysisError> {
    check_columns(time, [t_norm.len(), omega1.len(), contact.len()])?;
    let entries = (0..contact.len()).map(|i| usize::from(i > 0 && contact[i] != 0 && contact[i - 1] == 0)).collect();
    let end = standstill_end(omega1);
    let track = Track {
        time,
        omega1,
        lo: t_norm,
        hi: t_norm,
        positive: contact.iter().map(|&c| c == 1).collect(),
        free: contact.iter().map(|&c| c == 0).collect(),
        entries,
        switches: contact[..end].windows(2).filter(|w| w[0] != w[1]).count(),
    };
    Ok(table_of(&track, end))
}

/// The regime table of one stop from the corner's step outputs at every communication point
/// (docs/model.md §8): `t_norm_max`/`t_norm_min`, `impacts` (`impacts_step`), `contact_positive`
/// (`contact_pos_step`) and `free` (`free_step`) over the step that ends at each time, and
/// `omega1` there. Nothing between the communication points is missed, however coarse they
/// are. Contact switches are counted as twice the entries into contact.
pub fn regime_table_of_steps(
    time: &[f64],
    t_norm_max: &[f64],
    t_norm_min: &[f64],
    omega1: &[f64],
    impacts: &[f64],
    contact_positive: &[f64],
    free: &[f64],
) -> Result<RegimeTable, AnalysisError> {
    check_columns(time, [t_norm_max.len(), omega1.len(), impacts.len()])?;
    let n = time.len();
    if [t_norm_min.len(), contact_positive.len(), free.len()].iter().any(|&l| l != n) {
        return Err(AnalysisError::RegimeColumns {
            time: n,
            t_norm: t_norm_min.len(),
            omega1: contact_positive.len(),
            delta: free.len(),
        });
    }
    let end = standstill_end(omega1);
    // A count or a flag: a non-finite or negative value counts as none.
    let count = |v: f64| if v > 0.0 { v as usize } else { 0 };
    let entries: Vec<usize> = impacts.iter().map(|&v| count(v)).collect();
    let track = Track {
        time,
        omega1,
        lo: t_norm_min,
        hi: t_norm_max,
        positive: contact_positive.iter().map(|&v| v > 0.0).collect(),
        free: free.iter().map(|&v| v > 0.0).collect(),
        switches: 2 * entries[1..end].iter().sum::<usize>(),
        entries,
    };
    Ok(table_of(&track, end))
}

/// Comparisons over the stop end at the rotor's standstill (docs/model.md §3): the samples up
/// to the first at rest.
fn standstill_end(omega1: &[f64]) -> usize {
    let n = omega1.len();
    omega1.iter().position(|&w| w <= 0.0).map_or(n, |i| (i + 1).max(2).min(n))
}

fn table_of(track: &Track, end: usize) -> RegimeTable {
    let time = &track.time[..end];
    let speed = centred_average(time, &track.omega1[..end], SPEED_WINDOW / 2.0);

    // Impact regimes: double-sided from +b contacts, single-sided from free flights outside them.
    let positive = cluster(&runs_of(&track.positive[..end]), time, CLUSTER_GAP, &[]);
    let mut impact: Vec<(usize, usize, ContactKind)> =
        positive.iter().map(|&(a, b)| (a, b, ContactKind::DoubleSided)).collect();
    let flights: Vec<(usize, usize)> = runs_of(&track.free[..end])
        .into_iter()
        .filter(|&(a, b)| !impact.iter().any(|&(s, e, _)| a <= e && b >= s))
        .collect();
    // Flights after a double-sided regime are its tail (below), not the end of the
    // single-sided cluster before it (docs/model.md §6a).
    for (a, b) in cluster(&flights, time, CLUSTER_GAP, &positive) {
        impact.push((a, b, ContactKind::SingleSided));
    }
    impact.sort_by_key(|r| r.0);
    // A short single-sided tail right after a double-sided regime is part of it.
    let mut merged: Vec<(usize, usize, ContactKind)> = Vec::new();
    for r in impact {
        if let Some(last) = merged.last_mut() {
            let touching = time[r.0] - time[last.1] < CLUSTER_GAP;
            let short_tail = time[r.1] - time[r.0] < DOUBLE_SIDED_TAIL;
            if last.2 == ContactKind::DoubleSided && r.2 == ContactKind::SingleSided && touching && short_tail {
                last.1 = r.1;
                continue;
            }
            if last.1 >= r.0 {
                last.1 = last.1.max(r.1);
                continue;
            }
        }
        merged.push(r);
    }

    // Full contact fills the rest; a contact gap shorter than the clustering gap between two
    // impact regimes (e.g. the last −b contact of single-sided impacts before the first +b one)
    // is no regime of its own but the end of the earlier one.
    let mut spans: Vec<(usize, usize, ContactKind)> = Vec::new();
    let mut next_free = 0usize;
    for &(a, b, kind) in &merged {
        if a > next_free {
            match spans.last_mut() {
                Some(prev) if prev.2 != ContactKind::FullContact && time[a] - time[prev.1] < CLUSTER_GAP => {
                    prev.1 = a - 1
                }
                _ => spans.push((next_free, a - 1, ContactKind::FullContact)),
            }
        }
        spans.push((a, b, kind));
        next_free = b + 1;
    }
    if next_free < end {
        spans.push((next_free, end - 1, ContactKind::FullContact));
    }

    let mut rows: Vec<RegimeRow> = spans
        .iter()
        .map(|&(a, b, kind)| {
            let (t0, t1) = (time[a], time[b]);
            let window = reading_window(kind, t0, t1);
            let window =
                if kind == ContactKind::FullContact { index_range(time, window.0, window.1) } else { (a, b + 1) };
            // Contact entries after the regime's first sample, up to the one that ends its last interval.
            let impacts = track.entries[a + 1..=(b + 1).min(end - 1)].iter().sum();
            RegimeRow {
                startup: false,
                kind,
                t_start: t0,
                t_end: t1,
                rpm_start: rad_s_to_rpm(speed[a]),
                rpm_end: rad_s_to_rpm(speed[b]),
                t_norm_pp: peak_to_peak(&track.lo[window.0..window.1], &track.hi[window.0..window.1]),
                impacts,
            }
        })
        .collect();
    // The run starts mid-clearance: the first regime, if it is one of impacts, is the start-up bounce.
    if let Some(first) = rows.first_mut() {
        first.startup = first.kind != ContactKind::FullContact;
    }
    RegimeTable { rows, t_end: time[end - 1], contact_switches: track.switches }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic stop sampled at 1 kHz: 0–1 s free flight (start-up), 1–5 s full contact,
    /// 5–8 s single-sided, 8 s to `double_end` double-sided, full contact to 16 s, 16–18 s
    /// single-sided, full contact to the stop at 23 s; with `tail`, the free flights go on for
    /// 0.4 s after the last +b contact. Columns time, T_norm, omega1, delta; b = 0.007.
    fn synthetic_stop(double_end: f64, tail: bool) -> [Vec<f64>; 4] {
        let rate = 1000.0;
        let n = (23.0 * rate) as usize;
        let time: Vec<f64> = (0..n).map(|i| i as f64 / rate).collect();
        let delta = time
            .iter()
            .map(|&t| {
                let phase = (t * 20.0).fract();
                if t < 1.0 {
                    0.0
                } else if (5.0..8.0).contains(&t) || (tail && (double_end..double_end + 0.4).contains(&t)) {
                    if phase < 0.2 {
                        0.0
                    } else {
                        -0.02
                    }
                } else if (8.0..double_end).contains(&t) {
                    if phase < 0.3 {
                        0.02
                    } else if phase < 0.5 {
                        0.0
                    } else {
                        -0.02
                    }
                } else if (16.0..18.0).contains(&t) {
                    if phase < 0.1 {
                        0.0
                    } else {
                        -0.02
                    }
                } else {
                    -0.02
                }
            })
            .collect();
        let t_norm = time.iter().map(|t| 2.0 + (t * 10.0).sin()).collect();
        let omega1 = time.iter().map(|t| 110.0 * (1.0 - t / 23.0) + 1e-9).collect();
        [time, t_norm, omega1, delta]
    }

    #[test]
    fn synthetic_sequence_is_found() {
        let [time, t_norm, omega1, delta] = synthetic_stop(11.0, false);
        let table = regime_table(&time, &t_norm, &omega1, &delta, 0.007).unwrap();
        let kinds: Vec<ContactKind> = table.rows.iter().map(|r| r.kind).collect();
        use ContactKind::*;
        assert_eq!(
            kinds,
            vec![SingleSided, FullContact, SingleSided, DoubleSided, FullContact, SingleSided, FullContact]
        );
        assert!(table.rows[0].startup);
        assert!((table.rows[3].t_start - 8.0).abs() < 0.01);
        assert!((table.rows[3].t_norm_pp - 2.0).abs() < 0.01);
    }

    #[test]
    fn free_flights_after_a_short_double_sided_regime_are_its_tail() {
        // The +b contacts last 0.5 s and the flights go on 0.4 s after them: clustered across
        // the double-sided regime, the flights before and after would swallow it.
        let [time, t_norm, omega1, delta] = synthetic_stop(8.5, true);
        let table = regime_table(&time, &t_norm, &omega1, &delta, 0.007).unwrap();
        let kinds: Vec<ContactKind> = table.rows.iter().map(|r| r.kind).collect();
        use ContactKind::*;
        assert_eq!(
            kinds,
            vec![SingleSided, FullContact, SingleSided, DoubleSided, FullContact, SingleSided, FullContact]
        );
        let (single, double) = (&table.rows[2], &table.rows[3]);
        assert!(single.t_end < 8.0 && (double.t_start - 8.0).abs() < 0.01, "{single:?} {double:?}");
        assert!((double.t_end - 8.9).abs() < 0.06, "the flights after the +b contacts end it: {double:?}");
    }

    #[test]
    fn step_outputs_give_the_table_of_the_samples_inside() {
        // Communication steps of 16 samples: extremes, sides held and entries over each step.
        let [time, t_norm, omega1, delta] = synthetic_stop(11.0, false);
        let samples = regime_table(&time, &t_norm, &omega1, &delta, 0.007).unwrap();
        let contact: Vec<i8> = delta.iter().map(|&d| contact_side(d, 0.007)).collect();
        let ends: Vec<usize> = (0..time.len()).step_by(16).collect();
        let mut columns: [Vec<f64>; 7] = Default::default();
        for (k, &last) in ends.iter().enumerate() {
            let first = if k == 0 { 0 } else { ends[k - 1] };
            let torque = || t_norm[first..=last].iter().copied();
            let held = |side: i8| f64::from(u8::from(contact[first..=last].contains(&side)));
            let entries = (first + 1..=last).filter(|&i| contact[i] != 0 && contact[i - 1] == 0).count();
            let row = [
                time[last],
                torque().fold(f64::MIN, f64::max),
                torque().fold(f64::MAX, f64::min),
                omega1[last],
                entries as f64,
                held(1),
                held(0),
            ];
            columns.iter_mut().zip(row).for_each(|(c, v)| c.push(v));
        }
        let [t, max, min, w, impacts, positive, free] = &columns;
        let steps = regime_table_of_steps(t, max, min, w, impacts, positive, free).unwrap();
        assert_eq!(
            steps.rows.iter().map(|r| r.kind).collect::<Vec<_>>(),
            samples.rows.iter().map(|r| r.kind).collect::<Vec<_>>()
        );
        for (s, r) in steps.rows.iter().zip(&samples.rows).skip(1) {
            assert!((s.t_norm_pp - r.t_norm_pp).abs() < 0.02, "{s:?} vs {r:?}");
            // Boundaries move by up to two steps (32 ms).
            assert!((s.t_start - r.t_start).abs() < 0.035 && s.impacts.abs_diff(r.impacts) <= 1, "{s:?} vs {r:?}");
        }
        assert!(regime_table_of_steps(t, max, &min[1..], w, impacts, positive, free).is_err());
    }

    #[test]
    fn rejects_non_increasing_time() {
        let e = regime_table(&[0.0, 1.0, 1.0], &[0.0; 3], &[1.0; 3], &[0.0; 3], 0.01).unwrap_err();
        assert!(matches!(e, AnalysisError::RegimeTimeNotIncreasing { index: 2, .. }), "{e:?}");
        assert!(e.to_string().contains("sample 2"));
    }
}
