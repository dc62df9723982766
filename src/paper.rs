//! The paper's Tables 2, 3 and 4 (docs/model.md §5): the numbers this model is compared with.
//!
//! They live once, in `data/paper-tables.json`, compiled in and parsed on first use; the
//! comparison of a regime table with Table 4 ([`compare`]), the report and the tests read them
//! from here. The fixed-size fields make a table of the wrong shape fail to parse rather than be
//! read short. This module reads the analysis; the analysis never reads it.

use std::sync::LazyLock;

use serde::{Deserialize, Serialize};

use crate::analysis::regimes::ContactKind;
use crate::model::N_ORDERS;

pub mod compare;
pub use compare::{PaperColumn, PaperComparison};

const PAPER_TABLES_JSON: &str = include_str!("../data/paper-tables.json");

/// A Table 3 row: T̄pp of the quasi-linear model (no clearance) over one speed band.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Table3Row {
    /// The speed band, e.g. `ΩB<Ω1<ΩA`.
    pub label: &'static str,
    pub measured: f64,
    pub analytical: f64,
    /// Numerical, ζ1 = 0.
    pub numerical_undamped: f64,
    /// Numerical, ζ1 = 0.008.
    pub numerical_damped: f64,
}

/// A Table 4 row: T̄pp of the nonlinear model in one speed regime.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Table4Row {
    /// The speed band, e.g. `ΩC<Ω1<ΩB`.
    pub label: &'static str,
    /// The kind of contact the paper names for the regime: [`PaperComparison`] expects the six
    /// in this order. Not serialized: the rows stand in the JSON outputs as they always did.
    #[serde(skip_serializing)]
    pub contact: ContactKind,
    pub measured: f64,
    /// Method A (tanh smoothing), s = 1e6.
    pub method_a_s1e6: f64,
    /// Method A, s = 100.
    pub method_a_s100: f64,
    /// Method B (exact switching).
    pub method_b: f64,
}

#[derive(Deserialize)]
struct Table2 {
    speeds_rpm: [f64; 2],
    torque: [[f64; 2]; N_ORDERS],
    pressure: [[f64; 2]; N_ORDERS],
    distortion: [[f64; 2]; N_ORDERS],
}

// The rows borrow their labels from the compiled-in JSON, which lives for the whole program.
#[derive(Deserialize)]
#[serde(bound(deserialize = "'de: 'static"))]
struct Rows3 {
    rows: [Table3Row; 4],
}

#[derive(Deserialize)]
#[serde(bound(deserialize = "'de: 'static"))]
struct Rows4 {
    rows: [Table4Row; 6],
}

#[derive(Deserialize)]
#[serde(bound(deserialize = "'de: 'static"))]
struct PaperTables {
    table_2: Table2,
    table_3: Rows3,
    table_4: Rows4,
}

static TABLES: LazyLock<PaperTables> =
    LazyLock::new(|| serde_json::from_str(PAPER_TABLES_JSON).expect("data/paper-tables.json is part of the build"));

/// One table as a constant that reads like the array it replaced — `for row in TABLE_4`,
/// `TABLE_4.iter()`, `TABLE_4[i]`, `TABLE_4.len()` — while its numbers come from the JSON.
#[derive(Clone, Copy)]
pub struct Rows<T: 'static>(fn() -> &'static [T]);

impl<T> Rows<T> {
    pub fn as_slice(self) -> &'static [T] {
        (self.0)()
    }
    pub fn iter(self) -> std::slice::Iter<'static, T> {
        self.as_slice().iter()
    }
}

impl<T> std::ops::Deref for Rows<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        (self.0)()
    }
}

impl<T: Copy> IntoIterator for Rows<T> {
    type Item = T;
    type IntoIter = std::iter::Copied<std::slice::Iter<'static, T>>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter().copied()
    }
}

/// The speeds of Table 2 [rev/min]: before the resonance and at the order-2 resonance.
pub const TABLE_2_RPM: Rows<f64> = Rows(|| &TABLES.table_2.speeds_rpm);
/// Table 2, measured T̄ order amplitudes, `[order − 1][speed]` at [`TABLE_2_RPM`].
pub const TABLE_2_TORQUE: Rows<[f64; 2]> = Rows(|| &TABLES.table_2.torque);
/// Table 2, measured p̄ (line pressure / nominal pressure).
pub const TABLE_2_PRESSURE: Rows<[f64; 2]> = Rows(|| &TABLES.table_2.pressure);
/// Table 2, measured Δx̄ (distortion / mean |Δx|).
pub const TABLE_2_DISTORTION: Rows<[f64; 2]> = Rows(|| &TABLES.table_2.distortion);
/// Table 3, the quasi-linear model, in the order of the stop.
pub const TABLE_3: Rows<Table3Row> = Rows(|| &TABLES.table_3.rows);
/// Table 4, the nonlinear model, in the order the regimes occur on the stop.
pub const TABLE_4: Rows<Table4Row> = Rows(|| &TABLES.table_4.rows);

#[cfg(test)]
mod tests {
    use super::*;
    use ContactKind::*;

    #[test]
    fn the_tables_hold_the_papers_structure() {
        // The paper's regime sequence: full, single-sided, double-sided, full, single-sided, full.
        let kinds: Vec<ContactKind> = TABLE_4.iter().map(|r| r.contact).collect();
        assert_eq!(kinds, [FullContact, SingleSided, DoubleSided, FullContact, SingleSided, FullContact]);
        // Table 3 reads the measured torque of Table 4's regimes 1, 3, 4 and 5 (its second band
        // spans both impact regimes of the order-2 resonance, whose peak is the double-sided one).
        let measured: Vec<f64> = TABLE_3.iter().map(|r| r.measured).collect();
        assert_eq!(measured, [0, 2, 3, 4].map(|i| TABLE_4[i].measured));
        assert_eq!(TABLE_3[0].label, TABLE_4[0].label);
        // At 635 rev/min order 2 excites the resonance: the largest torque amplitude of Table 2.
        let largest = TABLE_2_TORQUE.iter().flatten().fold(0.0_f64, |m, &v| m.max(v));
        assert_eq!(largest, TABLE_2_TORQUE[1][1]);
    }

    /// The rows of the Markdown table that follows `marker` in docs/model.md §5, as cells.
    fn documented_rows(marker: &str) -> Vec<Vec<String>> {
        let doc = include_str!("../docs/model.md");
        let section = doc.split("\n## 5.").nth(1).and_then(|s| s.split("\n## 6.").next()).expect("docs/model.md §5");
        let after = section.split(marker).nth(1).unwrap_or_else(|| panic!("{marker} in docs/model.md §5"));
        after
            .lines()
            .skip_while(|l| !l.starts_with('|'))
            .take_while(|l| l.starts_with('|'))
            .skip(2) // header and separator
            .map(|l| l.split('|').map(str::trim).filter(|c| !c.is_empty()).map(String::from).collect())
            .collect()
    }

    fn numbers(cells: &[String]) -> Vec<f64> {
        cells
            .iter()
            .map(|c| c.parse().unwrap_or_else(|_| panic!("`{c}` in docs/model.md §5 is not a number")))
            .collect()
    }

    #[test]
    fn the_documented_tables_are_these() {
        let table_4 = documented_rows("**Table 4**");
        assert_eq!(table_4.len(), TABLE_4.len());
        for (cells, row) in table_4.iter().zip(TABLE_4) {
            assert_eq!((cells[0].as_str(), cells[1].as_str()), (row.label, row.contact.label()));
            let values = [row.measured, row.method_a_s1e6, row.method_a_s100, row.method_b];
            assert_eq!(numbers(&cells[2..]), values, "{}", row.label);
        }
        let table_3 = documented_rows("**Table 3**");
        assert_eq!(table_3.len(), TABLE_3.len());
        for (cells, row) in table_3.iter().zip(TABLE_3) {
            assert_eq!(cells[0], row.label);
            let values = [row.measured, row.analytical, row.numerical_undamped, row.numerical_damped];
            assert_eq!(numbers(&cells[1..]), values, "{}", row.label);
        }
        let table_2 = documented_rows("**Table 2**");
        assert_eq!(table_2.len(), N_ORDERS);
        let signals = [TABLE_2_TORQUE, TABLE_2_PRESSURE, TABLE_2_DISTORTION];
        for (n, cells) in table_2.iter().enumerate() {
            assert_eq!(cells[0], (n + 1).to_string());
            let values: Vec<f64> = signals.iter().flat_map(|s| s[n]).collect();
            assert_eq!(numbers(&cells[1..]), values, "order {}", n + 1);
        }
    }
}
