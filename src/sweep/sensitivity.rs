//! Sobol indices from the results of a Sobol design (docs/model.md §8c): per output and
//! parameter the first-order index S1 (Saltelli 2010), the total index ST (Jansen) and, with
//! second order, S2 (Saltelli 2002), each with the half-width of its 95 % bootstrap interval.
//!
//! The estimators are SALib's `sobol.analyze`: the output is standardized over all rows used,
//! V is the variance (ddof 0) of its A and B rows, S1_i = mean(f(B)·(f(AB^i) − f(A))) / V,
//! ST_i = ½·mean((f(A) − f(AB^i))²) / V, S2_ij = mean(f(BA^i)·f(AB^j) − f(A)·f(B)) / V −
//! S1_i − S1_j, and an estimate is 0 where V ≤ machine epsilon; the half-width is
//! Φ⁻¹(0.975) × the standard deviation (ddof 1) of the estimates over `bootstrap` resamples
//! of the base points. The resamples come from the design's seed (one ChaCha8 stream per
//! resample), so the numbers are the same run to run and on any number of threads.
//!
//! A row with an error, or without a value of the output, leaves its whole base-point block
//! out of that output's indices (counted in `base_points_left_out`).

use std::collections::HashMap;
use std::path::Path;

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;

use super::generate;
use super::results::REGIME_COLUMNS;
use super::sobol::Layout;
use super::{Design, SweepError};

/// The outputs analysed when none are named.
pub const DEFAULT_OUTPUTS: [&str; 4] = ["standstill_time", "order2_peak", "T_norm_abs_max", "double_Tpp"];

/// Bootstrap resamples when none are asked for.
pub const DEFAULT_BOOTSTRAP: usize = 1000;

/// The derived output: the largest `regime{k}_Tpp` of a double-sided regime (0 when none).
pub const DOUBLE_TPP: &str = "double_Tpp";

/// The confidence of the intervals, and Φ⁻¹(0.5 + 0.95 / 2) (scipy's `norm.ppf(0.975)`).
pub const CONFIDENCE: f64 = 0.95;
const Z: f64 = 1.959963984540054;

/// Reads a Sobol design (a TOML with `design = "sobol"`) with its layout.
pub fn load_design(path: &Path) -> Result<(Design, Layout), SweepError> {
    let source = path.display().to_string();
    if !path.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml")) {
        return Err(SweepError::Design(format!(
            "{source}: not a Sobol design (a TOML file with design = \"sobol\" has the base points)"
        )));
    }
    let text = std::fs::read_to_string(path).map_err(|e| SweepError::Design(format!("{source}: {e}")))?;
    let layout = generate::sobol_layout(&text).map_err(|e| SweepError::Design(format!("{source}: {e}")))?;
    let design = Design::from_toml(&text, &source)?;
    Ok((design, layout))
}

/// What to analyse.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Output columns of the results (or [`DOUBLE_TPP`]); None: [`DEFAULT_OUTPUTS`], of which
    /// one with no value in any base point is skipped (named in [`Report::skipped`]) rather than
    /// failing the others. An output named here without a value is an error.
    pub outputs: Option<Vec<String>>,
    /// Bootstrap resamples (at least 2).
    pub bootstrap: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options { outputs: None, bootstrap: DEFAULT_BOOTSTRAP }
    }
}

/// The indices of every output (`brake-corner sensitivity --json` prints this).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    pub design: DesignSummary,
    pub bootstrap: usize,
    pub confidence: f64,
    pub outputs: Vec<OutputIndices>,
    /// Default outputs left out because no base point has a value of them (absent when none).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub skipped: Vec<SkippedOutput>,
}

/// A default output without a value in any usable base point, and why.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SkippedOutput {
    pub output: String,
    pub reason: String,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DesignSummary {
    pub base: usize,
    pub second_order: bool,
    pub parameters: Vec<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OutputIndices {
    pub output: String,
    pub base_points_used: usize,
    pub base_points_left_out: usize,
    /// The output does not vary over the A and B rows used: every index is 0, no interval.
    pub zero_variance: bool,
    pub indices: Vec<Index>,
    #[serde(rename = "S2")]
    pub s2: Vec<PairIndex>,
}

/// A parameter's indices; a `*_conf` is the half-width of the 95 % interval (None when the
/// variance is zero).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[allow(non_snake_case)]
pub struct Index {
    pub parameter: String,
    pub S1: f64,
    pub S1_conf: Option<f64>,
    pub ST: f64,
    pub ST_conf: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
#[allow(non_snake_case)]
pub struct PairIndex {
    pub parameters: [String; 2],
    pub S2: f64,
    pub S2_conf: Option<f64>,
}

/// The indices of `options.outputs` from the results text of `design` (`source` names it in
/// messages). The results must hold each row of the design once, with the design's values.
pub fn analyze(
    design: &Design,
    layout: &Layout,
    results: &str,
    source: &str,
    options: &Options,
) -> Result<Report, String> {
    if options.bootstrap < 2 {
        return Err(format!("bootstrap: {} resamples; at least 2 give an interval", options.bootstrap));
    }
    let defaulted = options.outputs.is_none();
    let names: Vec<String> = match &options.outputs {
        Some(names) => names.clone(),
        None => DEFAULT_OUTPUTS.map(String::from).to_vec(),
    };
    if names.is_empty() {
        return Err("no output named".into());
    }
    let table = ResultsTable::read(design, results, source)?;
    let failed = table.failed_rows();
    let per_block = layout.rows_per_base_point();
    let mut skipped = Vec::new();
    let mut outputs = Vec::new();
    for name in &names {
        let values = table.output(name, design)?;
        let usable: Vec<bool> = (0..layout.base)
            .map(|j| (j * per_block..(j + 1) * per_block).all(|row| !failed[row] && values[row].is_some()))
            .collect();
        let y: Vec<f64> = usable
            .iter()
            .enumerate()
            .filter(|(_, &ok)| ok)
            .flat_map(|(j, _)| values[j * per_block..(j + 1) * per_block].iter().map(|v| v.unwrap_or_default()))
            .collect();
        if y.is_empty() {
            let reason = "every base point has a row with an error or without a value";
            if !defaulted {
                return Err(format!("{source}: output `{name}`: {reason} (name other outputs with --outputs)"));
            }
            skipped.push(SkippedOutput { output: name.clone(), reason: reason.into() });
            continue;
        }
        outputs.push(output_indices(name, &y, layout, options.bootstrap));
    }
    if outputs.is_empty() {
        return Err(format!("{source}: no default output has a value in any base point (name outputs with --outputs)"));
    }
    Ok(Report {
        design: DesignSummary {
            base: layout.base,
            second_order: layout.second_order,
            parameters: layout.parameters.clone(),
        },
        bootstrap: options.bootstrap,
        confidence: CONFIDENCE,
        outputs,
        skipped,
    })
}

/// The indices of one output from its values `y` on the usable base points' blocks, in order.
pub fn output_indices(name: &str, y: &[f64], layout: &Layout, bootstrap: usize) -> OutputIndices {
    let d = layout.parameters.len();
    let per_block = layout.rows_per_base_point();
    let n = y.len() / per_block;
    let blocks = Blocks::of(y, d, layout.second_order);
    let point = blocks.estimate(&(0..n).collect::<Vec<_>>());
    let zero_variance = point.is_none();
    let pairs: Vec<(usize, usize)> = match layout.second_order {
        true => (0..d).flat_map(|i| (i + 1..d).map(move |k| (i, k))).collect(),
        false => Vec::new(),
    };
    let (point, conf) = match point {
        None => (Estimate::zero(d, pairs.len()), None),
        Some(point) => {
            let resamples: Vec<Estimate> = (0..bootstrap)
                .into_par_iter()
                .map(|r| {
                    let picks = resample(layout.seed, r, n);
                    blocks.estimate(&picks).unwrap_or_else(|| Estimate::zero(d, pairs.len()))
                })
                .collect();
            let conf = Estimate::half_widths(&resamples);
            (point, Some(conf))
        }
    };
    let half = |select: &dyn Fn(&Estimate) -> f64| conf.as_ref().map(select);
    OutputIndices {
        output: name.to_string(),
        base_points_used: n,
        base_points_left_out: layout.base - n,
        zero_variance,
        indices: (0..d)
            .map(|i| Index {
                parameter: layout.parameters[i].clone(),
                S1: point.s1[i],
                S1_conf: half(&|c| c.s1[i]),
                ST: point.st[i],
                ST_conf: half(&|c| c.st[i]),
            })
            .collect(),
        s2: pairs
            .iter()
            .enumerate()
            .map(|(p, &(i, k))| PairIndex {
                parameters: [layout.parameters[i].clone(), layout.parameters[k].clone()],
                S2: point.s2[p],
                S2_conf: half(&|c| c.s2[p]),
            })
            .collect(),
    }
}

/// The base points drawn with replacement by resample `r`: its own ChaCha8 stream of the seed.
fn resample(seed: u64, r: usize, n: usize) -> Vec<usize> {
    let mut stream = ChaCha8Rng::seed_from_u64(seed);
    // Stream 0 makes the design's scrambles; resample r reads stream r + 1.
    stream.set_stream(r as u64 + 1);
    (0..n).map(|_| ((u128::from(stream.next_u64()) * n as u128) >> 64) as usize).collect()
}

/// The standardized output split by role: `a[j]`, `b[j]`, `ab[i][j]`, `ba[i][j]` of base point j.
struct Blocks {
    a: Vec<f64>,
    b: Vec<f64>,
    ab: Vec<Vec<f64>>,
    ba: Vec<Vec<f64>>,
}

/// S1, ST (one per parameter) and S2 (one per pair i < k, row by row).
#[derive(Clone, Debug)]
struct Estimate {
    s1: Vec<f64>,
    st: Vec<f64>,
    s2: Vec<f64>,
}

impl Blocks {
    /// Standardizes `y` over all its rows (as SALib does) and splits it.
    fn of(y: &[f64], d: usize, second_order: bool) -> Blocks {
        let mean = y.iter().sum::<f64>() / y.len() as f64;
        let sd = (y.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / y.len() as f64).sqrt();
        let z: Vec<f64> = match sd > 0.0 {
            true => y.iter().map(|v| (v - mean) / sd).collect(),
            false => vec![0.0; y.len()],
        };
        let per_block = if second_order { 2 * d + 2 } else { d + 2 };
        let column = |offset: usize| z.iter().skip(offset).step_by(per_block).copied().collect::<Vec<f64>>();
        Blocks {
            a: column(0),
            b: column(per_block - 1),
            ab: (0..d).map(|i| column(1 + i)).collect(),
            ba: if second_order { (0..d).map(|i| column(1 + d + i)).collect() } else { Vec::new() },
        }
    }

    /// The estimates over the base points `picks` (with repeats); None when the A and B rows
    /// do not vary (SALib's zero for every index).
    fn estimate(&self, picks: &[usize]) -> Option<Estimate> {
        let n = picks.len() as f64;
        let (a, b) = (&self.a, &self.b);
        let min_max = picks
            .iter()
            .flat_map(|&j| [a[j], b[j]])
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
        if min_max.1 - min_max.0 <= f64::EPSILON {
            return None;
        }
        let mean = picks.iter().map(|&j| a[j] + b[j]).sum::<f64>() / (2.0 * n);
        let variance = picks.iter().map(|&j| (a[j] - mean).powi(2) + (b[j] - mean).powi(2)).sum::<f64>() / (2.0 * n);
        let ratio = |sum: f64| if variance > f64::EPSILON { sum / n / variance } else { 0.0 };
        let s1: Vec<f64> = self.ab.iter().map(|ab| ratio(picks.iter().map(|&j| b[j] * (ab[j] - a[j])).sum())).collect();
        let st = self.ab.iter().map(|ab| 0.5 * ratio(picks.iter().map(|&j| (a[j] - ab[j]).powi(2)).sum())).collect();
        let mut s2 = Vec::new();
        for i in 0..self.ba.len() {
            for k in i + 1..self.ba.len() {
                let joint = ratio(picks.iter().map(|&j| self.ba[i][j] * self.ab[k][j] - a[j] * b[j]).sum());
                s2.push(joint - s1[i] - s1[k]);
            }
        }
        Some(Estimate { s1, st, s2 })
    }
}

impl Estimate {
    fn zero(d: usize, pairs: usize) -> Estimate {
        Estimate { s1: vec![0.0; d], st: vec![0.0; d], s2: vec![0.0; pairs] }
    }

    /// Z × the standard deviation (ddof 1) of each estimate over the resamples.
    fn half_widths(resamples: &[Estimate]) -> Estimate {
        let half = |select: &dyn Fn(&Estimate) -> &Vec<f64>, index: usize| {
            let values: Vec<f64> = resamples.iter().map(|e| select(e)[index]).collect();
            let mean = values.iter().sum::<f64>() / values.len() as f64;
            let variance = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (values.len() - 1) as f64;
            Z * variance.sqrt()
        };
        let first = &resamples[0];
        Estimate {
            s1: (0..first.s1.len()).map(|i| half(&|e| &e.s1, i)).collect(),
            st: (0..first.st.len()).map(|i| half(&|e| &e.st, i)).collect(),
            s2: (0..first.s2.len()).map(|i| half(&|e| &e.s2, i)).collect(),
        }
    }
}

/// A results CSV read against its design: every row once, with the design's values.
struct ResultsTable<'a> {
    source: &'a str,
    header: Vec<String>,
    /// Fields of design row `r` (the line that holds it) and its file line.
    rows: Vec<(Vec<String>, usize)>,
}

impl<'a> ResultsTable<'a> {
    fn read(design: &Design, text: &str, source: &'a str) -> Result<ResultsTable<'a>, String> {
        let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
        let header = match lines.next() {
            Some((_, line)) => fields(line),
            None => return Err(format!("{source}: empty, no header")),
        };
        let position: HashMap<&str, usize> = header.iter().enumerate().map(|(i, n)| (n.as_str(), i)).collect();
        let column = |name: &str| {
            position.get(name).copied().ok_or_else(|| {
                format!(
                    "{source}: no column `{name}` (the results of {} have `row` and the design's columns)",
                    design.source()
                )
            })
        };
        let row_column = column("row")?;
        let design_columns = design.columns().iter().map(|c| column(c)).collect::<Result<Vec<usize>, String>>()?;
        let total = design.rows().len();
        let mut rows: Vec<Option<(Vec<String>, usize)>> = vec![None; total];
        for (index, line) in lines {
            let line_number = index + 1;
            let record = fields(line);
            if record.len() != header.len() {
                return Err(format!(
                    "{source}:{line_number}: {} fields, the header has {}",
                    record.len(),
                    header.len()
                ));
            }
            let text = &record[row_column];
            let row: usize = text.trim().parse().ok().filter(|&r| r < total).ok_or_else(|| {
                format!("{source}:{line_number}: row `{text}` is not a row of the design (0 to {})", total - 1)
            })?;
            if let Some((_, first)) = &rows[row] {
                return Err(format!("{source}:{line_number}: row {row} again (first on line {first})"));
            }
            for (name, (&c, &expected)) in design.columns().iter().zip(design_columns.iter().zip(&design.rows()[row])) {
                let field = &record[c];
                if field.trim().parse::<f64>().ok() != Some(expected) {
                    return Err(format!(
                        "{source}:{line_number}: row {row} has {name} = {field}, the design's row {row} has {name} = {}",
                        super::results::number(expected)
                    ));
                }
            }
            rows[row] = Some((record, line_number));
        }
        let rows = rows
            .into_iter()
            .enumerate()
            .map(|(row, found)| {
                found.ok_or_else(|| format!("{source}: row {row} is missing (the design has rows 0 to {})", total - 1))
            })
            .collect::<Result<Vec<_>, String>>()?;
        Ok(ResultsTable { source, header, rows })
    }

    fn position(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// Rows whose `error` is not empty (none when the results have no `error` column).
    fn failed_rows(&self) -> Vec<bool> {
        match self.position("error") {
            Some(c) => self.rows.iter().map(|(record, _)| !record[c].trim().is_empty()).collect(),
            None => vec![false; self.rows.len()],
        }
    }

    /// The output's value in every row (None where empty).
    fn output(&self, name: &str, design: &Design) -> Result<Vec<Option<f64>>, String> {
        let source = self.source;
        if name == "row" || name == "error" || design.columns().iter().any(|c| c == name) {
            return Err(format!("{source}: `{name}` is not an output (it is the row, its error or a design column)"));
        }
        let number = |c: usize, row: usize| -> Result<Option<f64>, String> {
            let (record, line) = &self.rows[row];
            let text = record[c].trim();
            match text {
                "" => Ok(None),
                _ => text.parse::<f64>().ok().filter(|v| v.is_finite()).map(Some).ok_or_else(|| {
                    format!("{source}:{line}: column `{}`: `{text}` is not a finite number", self.header[c])
                }),
            }
        };
        if name == DOUBLE_TPP && self.position(name).is_none() {
            let mut regimes = Vec::new();
            for k in 0..REGIME_COLUMNS {
                let (kind, tpp) = (format!("regime{k}_kind"), format!("regime{k}_Tpp"));
                match (self.position(&kind), self.position(&tpp)) {
                    (Some(kind), Some(tpp)) => regimes.push((kind, tpp)),
                    _ => return Err(format!("{source}: no column `{kind}` or `{tpp}` for the output {DOUBLE_TPP}")),
                }
            }
            return (0..self.rows.len())
                .map(|row| {
                    let mut largest = 0.0_f64;
                    for &(kind, tpp) in &regimes {
                        if self.rows[row].0[kind].trim() == "double" {
                            largest = largest.max(number(tpp, row)?.unwrap_or(0.0));
                        }
                    }
                    Ok(Some(largest))
                })
                .collect();
        }
        let c = self.position(name).ok_or_else(|| format!("{source}: no output column `{name}`"))?;
        (0..self.rows.len()).map(|row| number(c, row)).collect()
    }
}

/// The fields of one CSV line: commas separate, a quoted field may hold commas and `""`.
fn fields(line: &str) -> Vec<String> {
    let mut fields = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = line.trim_end_matches('\r').chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => fields.push(std::mem::take(&mut field)),
            _ => field.push(c),
        }
    }
    fields.push(field);
    fields
}

impl Report {
    /// The JSON of `--json` (pretty, keys in the order of the structs).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// The text table of `brake-corner sensitivity`.
    pub fn to_text(&self) -> String {
        let width = self.design.parameters.iter().map(|p| p.chars().count()).max().unwrap_or(0).max(9);
        let mut text = format!(
            "Sobol indices over {} parameters, base {} ({} second order); ± the half-width of the {} % bootstrap interval ({} resamples)\n",
            self.design.parameters.len(),
            self.design.base,
            if self.design.second_order { "with" } else { "no" },
            self.confidence * 100.0,
            self.bootstrap
        );
        let pm = |conf: Option<f64>| conf.map_or("    –".to_string(), |c| format!("{c:6.3}"));
        for output in &self.outputs {
            text += &format!(
                "\n{}: {} base points used, {} left out",
                output.output, output.base_points_used, output.base_points_left_out
            );
            if output.zero_variance {
                text += &format!("; zero variance: no parameter moves {} (every index 0)\n", output.output);
                continue;
            }
            text += &format!("\n  {:<width$}  {:>7} {:>7}  {:>7} {:>7}\n", "parameter", "S1", "±", "ST", "±");
            for index in &output.indices {
                text += &format!(
                    "  {:<width$}  {:7.3} {:>7}  {:7.3} {:>7}\n",
                    index.parameter,
                    index.S1,
                    pm(index.S1_conf),
                    index.ST,
                    pm(index.ST_conf)
                );
            }
            for pair in &output.s2 {
                let name = format!("{} × {}", pair.parameters[0], pair.parameters[1]);
                text += &format!("  S2 {name:<w$}  {:7.3} {:>7}\n", pair.S2, pm(pair.S2_conf), w = 2 * width);
            }
        }
        for skipped in &self.skipped {
            text += &format!("\n{}: skipped: {}\n", skipped.output, skipped.reason);
        }
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_keep_quoted_commas() {
        assert_eq!(fields("1,\"a, b\",,\"say \"\"x\"\"\"\r"), ["1", "a, b", "", "say \"x\""]);
    }

    #[test]
    fn an_output_that_does_not_vary_has_zero_indices_and_no_interval() {
        let layout = Layout { base: 4, second_order: true, seed: 1, parameters: vec!["b".into(), "mu".into()] };
        let constant = output_indices("flat", &vec![2.5; layout.rows()], &layout, 10);
        assert!(constant.zero_variance);
        assert!(constant.indices.iter().all(|i| i.S1 == 0.0 && i.ST == 0.0 && i.S1_conf.is_none()));
        assert_eq!(constant.s2.len(), 1);
        assert!(constant.s2[0].S2_conf.is_none());
    }

    #[test]
    fn a_parameter_the_output_ignores_has_zero_indices() {
        // y = x1: the AB^2 rows repeat A's output, so x2's estimates are 0 exactly.
        let layout = Layout { base: 64, second_order: false, seed: 3, parameters: vec!["x1".into(), "x2".into()] };
        let unit = super::super::sobol::unit_rows(64, 2, 3, false);
        let y: Vec<f64> = unit.iter().map(|u| u[0]).collect();
        let out = output_indices("y", &y, &layout, 100);
        let (x1, x2) = (&out.indices[0], &out.indices[1]);
        assert!((x1.S1 - 1.0).abs() < 0.05 && (x1.ST - 1.0).abs() < 0.05, "{x1:?}");
        assert_eq!((x2.S1, x2.ST), (0.0, 0.0), "{x2:?}");
        assert!(x1.S1_conf.unwrap() > 0.0 && x2.ST_conf == Some(0.0));
        assert_eq!((out.base_points_used, out.base_points_left_out, out.zero_variance), (64, 0, false));
    }
}
