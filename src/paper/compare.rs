//! A regime table beside the paper's Table 4 (docs/model.md §6a): which of its rows are the
//! paper's six regimes, and the table printed against one of the paper's columns.
//!
//! The analysis finds regimes from samples and knows nothing of the paper; every face that
//! shows the paper's values (simulate, regimes, the report, the Python package, the fit of a
//! published table) wraps the analysis's table here.

use serde::{Serialize, Serializer};

use super::{Table4Row, TABLE_4};
use crate::analysis::regimes::{ContactKind, RegimeRow, RegimeTable};
use crate::model::ClearanceModel;

/// A regime table and where its rows meet the paper's Table 4.
#[derive(Clone, Debug, PartialEq)]
pub struct PaperComparison {
    pub table: RegimeTable,
    /// The indices into `table.rows` of the paper's six regimes, in Table 4's order; `None`
    /// when the regime sequence is not the paper's.
    six: Option<Vec<usize>>,
}

impl PaperComparison {
    pub fn of(table: RegimeTable) -> PaperComparison {
        let six = paper_regimes_of(&table.rows);
        PaperComparison { table, six }
    }

    /// The regimes after the start-up are the paper's six, in its order.
    pub fn matches_paper(&self) -> bool {
        self.six.is_some()
    }

    /// The paper's row of the table's row `index`, where the regime sequence matches the paper's.
    pub fn paper_row(&self, index: usize) -> Option<Table4Row> {
        let six = self.six.as_ref()?;
        six.iter().position(|&i| i == index).map(|k| TABLE_4[k])
    }

    /// Every row of the table with its paper row.
    pub fn rows(&self) -> impl Iterator<Item = (&RegimeRow, Option<Table4Row>)> {
        self.table.rows.iter().enumerate().map(|(i, row)| (row, self.paper_row(i)))
    }

    /// The rows that are the paper's six regimes, in order (when the sequence matches).
    pub fn paper_regime_rows(&self) -> Option<Vec<&RegimeRow>> {
        self.six.as_ref().map(|six| six.iter().map(|&i| &self.table.rows[i]).collect())
    }

    /// The paper's six regimes' peak-to-peak values, in order (when the sequence matches).
    pub fn paper_regime_pp(&self) -> Option<Vec<f64>> {
        self.paper_regime_rows().map(|rows| rows.iter().map(|r| r.t_norm_pp).collect())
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
        for (i, (r, paper)) in self.rows().enumerate() {
            let label = if r.startup { "start-up" } else { paper.map_or("-", |p| p.label) };
            let (paper_value, measured, diff) = match paper {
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
                paper_value,
                measured,
                diff
            ));
        }
        if !self.matches_paper() {
            out.push_str("note: the regime sequence differs from the paper's six; no paper column\n");
        }
        for (i, (r, _)) in
            self.rows().enumerate().filter(|(_, (r, paper))| self.matches_paper() && !r.startup && paper.is_none())
        {
            out.push_str(&format!(
                "note: regime {i} ({}, {:.0} → {:.0} rev/min) has no paper row: the paper reads it as part of the regime before it, whose paper value is compared with that regime's own part only\n",
                r.kind.label(),
                r.rpm_start,
                r.rpm_end
            ));
        }
        out.push_str(&format!(
            "up to t = {:.4} s (rotor standstill or end of data): {} sampled contact switches\n",
            self.table.t_end, self.table.contact_switches
        ));
        out
    }
}

/// The JSON every face writes (`simulate --json`'s `table`, `regimes --json`, the Python
/// package's `regime_table`): the analysis's table with each row's paper row and
/// `matches_paper`, in the field order these outputs have always had.
impl Serialize for PaperComparison {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        #[derive(Serialize)]
        struct Row<'a> {
            #[serde(flatten)]
            regime: &'a RegimeRow,
            paper: Option<Table4Row>,
        }
        #[derive(Serialize)]
        struct Table<'a> {
            rows: Vec<Row<'a>>,
            matches_paper: bool,
            t_end: f64,
            contact_switches: usize,
        }
        Table {
            rows: self.rows().map(|(regime, paper)| Row { regime, paper }).collect(),
            matches_paper: self.matches_paper(),
            t_end: self.table.t_end,
            contact_switches: self.table.contact_switches,
        }
        .serialize(serializer)
    }
}

/// The rows that are the paper's six regimes, in order, or None when the sequence is not the
/// paper's (docs/model.md §6a). Every row after the start-up is one of the six, except an
/// impact regime right after a matched impact regime: the paper reads that stretch of impacts
/// as one regime where the table splits it (e.g. a few +b contacts late in ΩF), and the extra
/// row is shown without a paper value.
fn paper_regimes_of(rows: &[RegimeRow]) -> Option<Vec<usize>> {
    let mut matched = Vec::with_capacity(TABLE_4.len());
    let mut previous_is_impact = false;
    for (i, row) in rows.iter().enumerate().filter(|(_, r)| !r.startup) {
        let impact = row.kind != ContactKind::FullContact;
        if TABLE_4.get(matched.len()).is_some_and(|paper| paper.contact == row.kind) {
            matched.push(i);
        } else if !(impact && previous_is_impact) {
            return None;
        }
        previous_is_impact = impact;
    }
    (matched.len() == TABLE_4.len()).then_some(matched)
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
    pub fn for_model(clearance: ClearanceModel, s: f64) -> PaperColumn {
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

#[cfg(test)]
mod tests {
    use super::*;
    use ContactKind::{DoubleSided as D, FullContact as F, SingleSided as S};

    /// A table of rows of the given kinds (the first a start-up bounce), for the paper matching alone.
    fn table_of(kinds: &[ContactKind]) -> RegimeTable {
        let rows = kinds
            .iter()
            .enumerate()
            .map(|(i, &kind)| RegimeRow {
                startup: i == 0,
                kind,
                t_start: i as f64,
                t_end: i as f64 + 1.0,
                rpm_start: 1000.0 - 100.0 * i as f64,
                rpm_end: 900.0 - 100.0 * i as f64,
                t_norm_pp: 1.0 + i as f64,
                impacts: 0,
            })
            .collect();
        RegimeTable { rows, t_end: kinds.len() as f64, contact_switches: 0 }
    }

    #[test]
    fn an_impact_regime_after_a_paper_impact_regime_keeps_the_labels() {
        assert_eq!(paper_regimes_of(&table_of(&[S, F, S, D, F, S, F]).rows), Some(vec![1, 2, 3, 4, 5, 6]));
        // Method A at s = 100: ΩF split into single- then double-sided impacts.
        assert_eq!(paper_regimes_of(&table_of(&[S, F, S, D, F, S, D, F]).rows), Some(vec![1, 2, 3, 4, 5, 7]));
        // An extra full-contact regime, an extra impact regime after full contact, a missing
        // regime or one more at the end are other sequences.
        for kinds in
            [&[S, F, S, D, F, F, S, F][..], &[S, F, D, S, D, F, S, F], &[S, F, S, D, F, S], &[S, F, S, D, F, S, F, S]]
        {
            assert_eq!(paper_regimes_of(&table_of(kinds).rows), None, "{kinds:?}");
        }
    }

    #[test]
    fn the_paper_rows_follow_the_matched_regimes() {
        let split = PaperComparison::of(table_of(&[S, F, S, D, F, S, D, F]));
        assert!(split.matches_paper());
        let labels: Vec<Option<&str>> = split.rows().map(|(_, p)| p.map(|p| p.label)).collect();
        let table_4: Vec<&str> = TABLE_4.iter().map(|r| r.label).collect();
        assert_eq!(labels[..6].iter().flatten().copied().collect::<Vec<_>>(), table_4[..5]);
        assert_eq!((labels[0], labels[6], labels[7]), (None, None, Some(table_4[5])));
        assert_eq!(split.paper_regime_pp(), Some(vec![2.0, 3.0, 4.0, 5.0, 6.0, 8.0]));
        assert!(split.to_text().contains("note: regime 6 (double-sided impacts"), "{}", split.to_text());

        let other = PaperComparison::of(table_of(&[S, F, S, D, F, F, S, F]));
        assert!(!other.matches_paper() && other.paper_regime_rows().is_none());
        assert!(other.rows().all(|(_, p)| p.is_none()));
        assert!(other.to_text().contains("differs from the paper's six"));
    }

    #[test]
    fn the_json_has_the_rows_paper_values_in_place() {
        let json = serde_json::to_string(&PaperComparison::of(table_of(&[S, F, S, D, F, S, F]))).unwrap();
        let start = r#"{"rows":[{"startup":true,"kind":"single-sided","t_start":0.0,"t_end":1.0,"rpm_start":1000.0,"rpm_end":900.0,"t_norm_pp":1.0,"impacts":0,"paper":null},{"startup":false,"kind":"full-contact","#;
        assert!(json.starts_with(start), "{json}");
        let first = TABLE_4[0];
        assert!(json.contains(&format!(r#""impacts":0,"paper":{{"label":"{}","measured":"#, first.label)), "{json}");
        assert!(json.ends_with(r#"],"matches_paper":true,"t_end":7.0,"contact_switches":0}"#), "{json}");
    }
}
