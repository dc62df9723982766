//! The regime table (docs/model.md §6a): contact regimes found from the sampled contact state, their
//! speed bands and normalized peak-to-peak torque, beside the paper's Table 4.
//!
//! Every face (simulate, regimes on an fmpy or rig CSV, the report) computes it here, from
//! samples, so they report the same numbers for the same samples.

use serde::{Deserialize, Serialize};

use super::AnalysisError;
use crate::model::clearance::contact_side;
use crate::model::rad_s_to_rpm;
use crate::paper::{Table4Row, TABLE_4};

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
    /// The start-up bounce (the run starts mid-clearance): reported apart from the paper's six.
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
    /// The paper's row, where the regime sequence matches the paper's.
    pub paper: Option<Table4Row>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RegimeTable {
    pub rows: Vec<RegimeRow>,
    /// The regimes after the start-up are the paper's six, in its order.
    pub matches_paper: bool,
    /// Where the table ends: the first sample at rotor standstill, or the last sample [s].
    pub t_end: f64,
    /// Sampled contact-state changes up to `t_end`.
    pub contact_switches: usize,
}

/// The centred moving average of `values` over ±half_window in time.
pub fn centred_average(time: &[f64], values: &[f64], half_window: f64) -> Vec<f64> {
    let n = time.len();
    let mut prefix = Vec::with_capacity(n + 1);
    prefix.push(0.0);
    for v in values {
        prefix.push(prefix.last().unwrap() + v);
    }
    let (mut lo, mut hi) = (0usize, 0usize);
    (0..n)
        .map(|i| {
            while time[lo] < time[i] - half_window {
                lo += 1;
            }
            while hi + 1 < n && time[hi + 1] <= time[i] + half_window {
                hi += 1;
            }
            (prefix[hi + 1] - prefix[lo]) / (hi + 1 - lo) as f64
        })
        .collect()
}

/// Maximal runs of samples in one contact state, as index ranges [first, last].
fn runs_of(contact: &[i8], state: i8) -> Vec<(usize, usize)> {
    let mut runs = Vec::new();
    let mut start = None;
    for (i, &c) in contact.iter().enumerate() {
        match (c == state, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                runs.push((s, i - 1));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        runs.push((s, contact.len() - 1));
    }
    runs
}

/// Groups index runs whose time gaps are under `gap` into spans [first, last].
fn cluster(runs: &[(usize, usize)], time: &[f64], gap: f64) -> Vec<(usize, usize)> {
    let mut spans: Vec<(usize, usize)> = Vec::new();
    for &(a, b) in runs {
        match spans.last_mut() {
            Some(last) if time[a] - time[last.1] < gap => last.1 = b,
            _ => spans.push((a, b)),
        }
    }
    spans
}

fn peak_to_peak(values: &[f64]) -> f64 {
    let (lo, hi) = values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    if lo.is_finite() {
        hi - lo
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

/// The regime table of one stop from sampled signals. `b` is the clearance [rad] that decides
/// the contact state of each sample (δ > b, |δ| ≤ b, δ < −b).
pub fn regime_table(
    time: &[f64],
    t_norm: &[f64],
    omega1: &[f64],
    delta: &[f64],
    b: f64,
) -> Result<RegimeTable, AnalysisError> {
    let n = time.len();
    if n < 2 || t_norm.len() != n || omega1.len() != n || delta.len() != n {
        return Err(AnalysisError::RegimeColumns {
            time: n,
            t_norm: t_norm.len(),
            omega1: omega1.len(),
            delta: delta.len(),
        });
    }
    let increases_at = |i: usize| time[i] > time[i - 1]; // false for NaN
    if let Some(i) = (1..n).find(|&i| !increases_at(i)) {
        return Err(AnalysisError::RegimeTimeNotIncreasing { index: i, previous: time[i - 1], value: time[i] });
    }
    // Comparisons over the stop end at the rotor's standstill (docs/model.md §3).
    let end = omega1.iter().position(|&w| w <= 0.0).map_or(n, |i| (i + 1).max(2).min(n));
    let (time, t_norm, omega1, delta) = (&time[..end], &t_norm[..end], &omega1[..end], &delta[..end]);
    let contact: Vec<i8> = delta.iter().map(|&d| contact_side(d, b)).collect();
    let switches = contact.windows(2).filter(|w| w[0] != w[1]).count();
    let speed = centred_average(time, omega1, SPEED_WINDOW / 2.0);

    // Impact regimes: double-sided from +b contacts, single-sided from free flights outside them.
    let mut impact: Vec<(usize, usize, ContactKind)> = cluster(&runs_of(&contact, 1), time, CLUSTER_GAP)
        .into_iter()
        .map(|(a, b)| (a, b, ContactKind::DoubleSided))
        .collect();
    let flights: Vec<(usize, usize)> =
        runs_of(&contact, 0).into_iter().filter(|&(a, b)| !impact.iter().any(|&(s, e, _)| a <= e && b >= s)).collect();
    for (a, b) in cluster(&flights, time, CLUSTER_GAP) {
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
            let impacts = (a + 1..=(b + 1).min(end - 1)).filter(|&i| contact[i] != 0 && contact[i - 1] == 0).count();
            RegimeRow {
                startup: false,
                kind,
                t_start: t0,
                t_end: t1,
                rpm_start: rad_s_to_rpm(speed[a]),
                rpm_end: rad_s_to_rpm(speed[b]),
                t_norm_pp: peak_to_peak(&t_norm[window.0..window.1]),
                impacts,
                paper: None,
            }
        })
        .collect();
    // The run starts mid-clearance: the first regime, if it is one of impacts, is the start-up bounce.
    if let Some(first) = rows.first_mut() {
        first.startup = first.kind != ContactKind::FullContact;
    }
    let paper_rows: Vec<&mut RegimeRow> = rows.iter_mut().filter(|r| !r.startup).collect();
    let matches_paper =
        paper_rows.len() == TABLE_4.len() && paper_rows.iter().zip(TABLE_4).all(|(r, paper)| r.kind == paper.contact);
    if matches_paper {
        for (row, paper) in paper_rows.into_iter().zip(TABLE_4) {
            row.paper = Some(paper);
        }
    }
    Ok(RegimeTable { rows, matches_paper, t_end: time[end - 1], contact_switches: switches })
}

/// Which of the paper's Table 4 columns a run is compared with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PaperColumn {
    Measured,
    MethodAS1e6,
    MethodAS100,
    MethodB,
}

impl PaperColumn {
    /// The column of the paper's model closest to this clearance model and tanh factor.
    pub fn for_model(clearance: crate::model::ClearanceModel, s: f64) -> PaperColumn {
        use crate::model::ClearanceModel;
        match clearance {
            ClearanceModel::Tanh if s == 100.0 => PaperColumn::MethodAS100,
            ClearanceModel::Tanh if s == 1e6 => PaperColumn::MethodAS1e6,
            _ => PaperColumn::MethodB,
        }
    }
    pub fn label(self) -> &'static str {
        match self {
            PaperColumn::Measured => "measured",
            PaperColumn::MethodAS1e6 => "paper A 1e6",
            PaperColumn::MethodAS100 => "paper A 100",
            PaperColumn::MethodB => "paper B",
        }
    }
    pub fn value(self, row: &Table4Row) -> f64 {
        match self {
            PaperColumn::Measured => row.measured,
            PaperColumn::MethodAS1e6 => row.method_a_s1e6,
            PaperColumn::MethodAS100 => row.method_a_s100,
            PaperColumn::MethodB => row.method_b,
        }
    }
}

impl RegimeTable {
    /// The paper's six regimes' peak-to-peak values, in order (when the sequence matches).
    pub fn paper_regime_pp(&self) -> Option<Vec<f64>> {
        self.matches_paper.then(|| self.rows.iter().filter(|r| !r.startup).map(|r| r.t_norm_pp).collect())
    }

    /// The table as aligned text, compared with the paper's method-B column.
    pub fn to_text(&self) -> String {
        self.to_text_against(PaperColumn::MethodB)
    }

    /// The table as aligned text, compared with one of the paper's columns.
    pub fn to_text_against(&self, column: PaperColumn) -> String {
        let mut out = String::new();
        out.push_str(&format!(
            "{:<2} {:<10} {:<21} {:>16} {:>9} {:>8} {:>11} {:>9} {:>7}\n",
            "#",
            "regime",
            "contact",
            "speed [rev/min]",
            "T̄pp",
            "impacts",
            column.label(),
            "measured",
            "Δ"
        ));
        for (i, r) in self.rows.iter().enumerate() {
            let label = if r.startup { "start-up" } else { r.paper.map_or("-", |p| p.label) };
            let (paper_b, measured, diff) = match r.paper {
                Some(p) => (
                    format!("{:.2}", column.value(&p)),
                    format!("{:.2}", p.measured),
                    format!("{:+.1}%", 100.0 * (r.t_norm_pp / column.value(&p) - 1.0)),
                ),
                None => ("-".into(), "-".into(), "-".into()),
            };
            out.push_str(&format!(
                "{:<2} {:<10} {:<21} {:>7.0} → {:>5.0} {:>9.2} {:>8} {:>11} {:>9} {:>7}\n",
                i,
                label,
                r.kind.label(),
                r.rpm_start,
                r.rpm_end,
                r.t_norm_pp,
                r.impacts,
                paper_b,
                measured,
                diff
            ));
        }
        if !self.matches_paper {
            out.push_str("note: the regime sequence differs from the paper's six; no paper column\n");
        }
        out.push_str(&format!(
            "up to t = {:.4} s (rotor standstill or end of data): {} sampled contact switches\n",
            self.t_end, self.contact_switches
        ));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centred_average_of_a_ramp_is_the_ramp_inside() {
        let time: Vec<f64> = (0..1000).map(|i| i as f64 * 0.01).collect();
        let avg = centred_average(&time, &time, 0.125);
        assert!((avg[500] - time[500]).abs() < 1e-12);
        assert!(avg[0] > time[0]); // truncated window at the edge
    }

    #[test]
    fn synthetic_sequence_is_found() {
        // 0–1 s free flight (start-up), 1–5 s full contact, 5–8 s single-sided, 8–11 s
        // double-sided, 11–16 s full, 16–18 s single-sided, 18–23 s full, stop at 23 s.
        let rate = 1000.0;
        let n = (23.0 * rate) as usize;
        let b = 0.007;
        let mut time = Vec::new();
        let mut delta = Vec::new();
        for i in 0..n {
            let t = i as f64 / rate;
            let phase = (t * 20.0).fract();
            let d = if t < 1.0 {
                0.0
            } else if (5.0..8.0).contains(&t) {
                if phase < 0.2 {
                    0.0
                } else {
                    -0.02
                }
            } else if (8.0..11.0).contains(&t) {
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
            };
            time.push(t);
            delta.push(d);
        }
        let t_norm: Vec<f64> = time.iter().map(|t| 2.0 + (t * 10.0).sin()).collect();
        let omega1: Vec<f64> = time.iter().map(|t| 110.0 * (1.0 - t / 23.0) + 1e-9).collect();
        let table = regime_table(&time, &t_norm, &omega1, &delta, b).unwrap();
        let kinds: Vec<ContactKind> = table.rows.iter().map(|r| r.kind).collect();
        use ContactKind::*;
        assert_eq!(
            kinds,
            vec![SingleSided, FullContact, SingleSided, DoubleSided, FullContact, SingleSided, FullContact]
        );
        assert!(table.rows[0].startup);
        assert!(table.matches_paper);
        assert!((table.rows[3].t_start - 8.0).abs() < 0.01);
        assert!((table.rows[3].t_norm_pp - 2.0).abs() < 0.01);
    }

    #[test]
    fn rejects_non_increasing_time() {
        let e = regime_table(&[0.0, 1.0, 1.0], &[0.0; 3], &[1.0; 3], &[0.0; 3], 0.01).unwrap_err();
        assert!(matches!(e, AnalysisError::RegimeTimeNotIncreasing { index: 2, .. }), "{e:?}");
        assert!(e.to_string().contains("sample 2"));
    }
}
