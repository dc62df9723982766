//! The results CSV: its columns, one line per stop, and reading back what a killed sweep wrote.
//!
//! Columns: `row` (the design's row index, from 0), the design's own columns, `error` (empty
//! when the stop ran to standstill), `standstill_time`, `contact_switches`, `T_norm_abs_max`,
//! `order2_peak`, `order2_peak_rpm`, `regime_count`, and for k = 0…9 `regime{k}_kind`
//! (start/full/single/double), `regime{k}_rpm_hi`, `regime{k}_rpm_lo` and `regime{k}_Tpp`
//! (docs/model.md §6a; empty where a stop has fewer regimes). `rpm_hi` and `rpm_lo` are the
//! table's speeds at the regime's start and end: the stop runs down, but the 0.25 s average can
//! rise across a short regime, and the columns keep the table's numbers as they are.
//! Numbers round-trip exactly.
//!
//! CSV only, no Parquet: a row is ≈ 1 kB, so a study of 10⁵ stops is 100 MB of text that
//! every tool here reads (`Table::read_csv`, numpy, pandas), while the arrow/parquet crates
//! would add a large dependency tree and minutes of build for a smaller file.

use std::collections::BTreeSet;

use super::stop::{kind_label, StopSummary};
use super::Design;
use crate::analysis::signals::CsvNumber;

/// Regimes with columns of their own (`regime_count` counts them all).
pub const REGIME_COLUMNS: usize = 10;

const SUMMARY_COLUMNS: [&str; 6] =
    ["standstill_time", "contact_switches", "T_norm_abs_max", "order2_peak", "order2_peak_rpm", "regime_count"];

/// The header of the results of `design`.
pub fn header(design: &Design) -> Vec<String> {
    let mut names = vec!["row".to_string()];
    names.extend(design.columns().iter().cloned());
    names.push("error".into());
    names.extend(SUMMARY_COLUMNS.map(String::from));
    for k in 0..REGIME_COLUMNS {
        names.extend(["kind", "rpm_hi", "rpm_lo", "Tpp"].map(|field| format!("regime{k}_{field}")));
    }
    names
}

/// The result line of stop `row` (with its newline).
pub fn line(design: &Design, row: usize, summary: &StopSummary) -> String {
    let mut fields = design_fields(design, row);
    fields.push(summary.error.as_deref().map_or(String::new(), quoted));
    let regimes = summary.measured.as_ref().map_or(&[][..], |m| &m.regimes[..]);
    match &summary.measured {
        Some(m) => fields.extend([
            optional(m.standstill_time),
            m.contact_switches.to_string(),
            number(m.t_norm_abs_max),
            optional(m.order2_peak.map(|(_, amplitude)| amplitude)),
            optional(m.order2_peak.map(|(rpm, _)| rpm)),
            m.regimes.len().to_string(),
        ]),
        None => fields.extend(std::iter::repeat_n(String::new(), SUMMARY_COLUMNS.len())),
    }
    for k in 0..REGIME_COLUMNS {
        match regimes.get(k) {
            Some(regime) => fields.extend([
                kind_label(regime).to_string(),
                number(regime.rpm_start),
                number(regime.rpm_end),
                number(regime.t_norm_pp),
            ]),
            None => fields.extend(std::iter::repeat_n(String::new(), 4)),
        }
    }
    fields.join(",") + "\n"
}

/// The design's own rows as CSV text: `row` and the design's columns (`sweep --design-only`),
/// the numbers as a result line writes them.
pub fn design_csv(design: &Design) -> String {
    let mut text =
        std::iter::once("row").chain(design.columns().iter().map(String::as_str)).collect::<Vec<_>>().join(",");
    text.push('\n');
    for row in 0..design.rows().len() {
        text += &design_fields(design, row).join(",");
        text.push('\n');
    }
    text
}

/// `row` (its index in the whole design) and the design's values, as they start a result line.
fn design_fields(design: &Design, row: usize) -> Vec<String> {
    let mut fields = vec![(design.first_row() + row).to_string()];
    fields.extend(design.rows()[row].iter().map(|&v| number(v)));
    fields
}

/// Shortest text that parses back to the same number, as every CSV of the project writes it.
pub fn number(value: f64) -> String {
    CsvNumber(value).to_string()
}

fn optional(value: Option<f64>) -> String {
    value.map_or(String::new(), number)
}

/// A CSV field for free text: quoted when it holds a comma or a quote, on one line.
fn quoted(text: &str) -> String {
    let one_line = text.replace(['\n', '\r'], " ");
    if one_line.contains([',', '"']) {
        format!("\"{}\"", one_line.replace('"', "\"\""))
    } else {
        one_line
    }
}

/// What an earlier run of the same design left in the results file.
#[derive(Debug, PartialEq)]
pub struct Written {
    /// Bytes of complete lines; a half-written last line after them is to be cut off.
    pub keep_bytes: usize,
    /// Rows that have their line.
    pub rows: BTreeSet<usize>,
}

/// Reads a results file's `contents` against `design`: the header must be this design's, and
/// every complete line a row of it with the design's values.
pub fn written(design: &Design, contents: &[u8], source: &str) -> Result<Written, String> {
    let keep_bytes = contents.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let text = std::str::from_utf8(&contents[..keep_bytes]).map_err(|e| format!("{source}: not text ({e})"))?;
    let mut lines = text.lines();
    let expected = header(design).join(",");
    match lines.next() {
        None => return Ok(Written { keep_bytes: 0, rows: BTreeSet::new() }),
        Some(found) if found != expected => {
            return Err(format!(
                "{source}: its header is not that of this design's results; resume only with the design that made it"
            ))
        }
        Some(_) => {}
    }
    let mut rows = BTreeSet::new();
    for (index, text) in lines.enumerate() {
        let line = index + 2;
        let fields: Vec<&str> = text.splitn(design.columns().len() + 2, ',').collect();
        let row: usize = fields[0].parse().ok().filter(|&r| r < design.rows().len()).ok_or_else(|| {
            format!("{source}:{line}: `{}` is not a row of the design (0 to {})", fields[0], design.rows().len() - 1)
        })?;
        let own = design_fields(design, row);
        if fields.len() < own.len() + 1 || fields[..own.len()] != own {
            return Err(format!("{source}:{line}: row {row} was run with other values than the design's row {row}"));
        }
        rows.insert(row);
    }
    Ok(Written { keep_bytes, rows })
}
