//! Column tables: CSV in and out, and a synthetic run-down signal for tests and benchmarks.
//!
//! The CSV dialect is the one `simulate`, fmpy and numpy write: a header line of column names
//! (`time,T_norm,...`, optionally prefixed by `#` as `numpy.savetxt` does, names optionally in
//! double quotes), then one line of comma-separated numbers per sample. Blank lines are skipped.
//! Every error names the file, and where it applies the line (1-based) and the column.

use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};

/// What went wrong while reading, writing or querying a [`Table`].
#[derive(Debug, thiserror::Error)]
pub enum SignalError {
    #[error("{}: {message}", .path.display())]
    Io { path: PathBuf, message: String },
    #[error("{}: empty file (expected a header line such as `time,T_norm`)", .path.display())]
    EmptyFile { path: PathBuf },
    #[error("{}:1: bad header: {message}", .path.display())]
    BadHeader { path: PathBuf, message: String },
    #[error("{}:{line}: {found} fields, the header has {expected}", .path.display())]
    FieldCount { path: PathBuf, line: usize, expected: usize, found: usize },
    #[error("{}:{line}: column `{column}`: `{text}` is not a finite number", .path.display())]
    BadNumber { path: PathBuf, line: usize, column: String, text: String },
    #[error("{}:{line}: time {value} does not increase (previous line {previous})", .path.display())]
    TimeNotIncreasing { path: PathBuf, line: usize, previous: f64, value: f64 },
    #[error("no column `{name}`; available: {}", .available.join(", "))]
    MissingColumn { name: String, available: Vec<String> },
    #[error("column `{name}` has {found} values, expected {expected}")]
    ColumnLength { name: String, expected: usize, found: usize },
}

/// Named columns of equal length, as read from (or written to) a CSV file.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
    /// The file line of every row, so that later checks (e.g. uniform sampling) can name it.
    lines: Vec<usize>,
}

impl Table {
    /// A table from names and columns (all of one length).
    pub fn new(names: Vec<String>, columns: Vec<Vec<f64>>) -> Result<Table, SignalError> {
        let rows = columns.first().map_or(0, Vec::len);
        if names.len() != columns.len() {
            return Err(SignalError::ColumnLength {
                name: "(column names)".into(),
                expected: columns.len(),
                found: names.len(),
            });
        }
        for (name, column) in names.iter().zip(&columns) {
            if column.len() != rows {
                return Err(SignalError::ColumnLength { name: name.clone(), expected: rows, found: column.len() });
            }
        }
        // Header on line 1, one row per line after it.
        let lines = (2..rows + 2).collect();
        Ok(Table { names, columns, lines })
    }

    /// Reads a CSV file; if it has a `time` column, checks that time strictly increases.
    pub fn read_csv(path: &Path) -> Result<Table, SignalError> {
        let io_error = |e: std::io::Error| SignalError::Io { path: path.to_path_buf(), message: e.to_string() };
        let reader = BufReader::new(File::open(path).map_err(io_error)?);
        let mut lines = reader.lines().enumerate();
        let names = loop {
            match lines.next() {
                None => return Err(SignalError::EmptyFile { path: path.to_path_buf() }),
                Some((_, text)) => {
                    let text = text.map_err(io_error)?;
                    if !text.trim().is_empty() {
                        break parse_header(path, &text)?;
                    }
                }
            }
        };
        let mut columns: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
        let mut row_lines = Vec::new();
        for (index, text) in lines {
            let text = text.map_err(io_error)?;
            let line = index + 1;
            if text.trim().is_empty() {
                continue;
            }
            let fields: Vec<&str> = text.split(',').collect();
            if fields.len() != names.len() {
                return Err(SignalError::FieldCount {
                    path: path.to_path_buf(),
                    line,
                    expected: names.len(),
                    found: fields.len(),
                });
            }
            for ((field, column), name) in fields.iter().zip(&mut columns).zip(&names) {
                let field = field.trim();
                match field.parse::<f64>() {
                    Ok(value) if value.is_finite() => column.push(value),
                    _ => {
                        return Err(SignalError::BadNumber {
                            path: path.to_path_buf(),
                            line,
                            column: name.clone(),
                            text: field.to_string(),
                        })
                    }
                }
            }
            row_lines.push(line);
        }
        let table = Table { names, columns, lines: row_lines };
        table.check_time_increasing(path)?;
        Ok(table)
    }

    fn check_time_increasing(&self, path: &Path) -> Result<(), SignalError> {
        let Ok(time) = self.column("time") else {
            return Ok(());
        };
        for (row, pair) in time.windows(2).enumerate() {
            if pair[1] <= pair[0] {
                return Err(SignalError::TimeNotIncreasing {
                    path: path.to_path_buf(),
                    line: self.lines[row + 1],
                    previous: pair[0],
                    value: pair[1],
                });
            }
        }
        Ok(())
    }

    /// The column called `name`.
    pub fn column(&self, name: &str) -> Result<&[f64], SignalError> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].as_slice())
            .ok_or_else(|| SignalError::MissingColumn { name: name.to_string(), available: self.names.clone() })
    }

    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Number of rows (samples).
    pub fn len(&self) -> usize {
        self.lines.len()
    }

    pub fn is_empty(&self) -> bool {
        self.lines.is_empty()
    }

    /// The file line that holds row `row` (for error messages about a sample).
    pub fn line_of_row(&self, row: usize) -> Option<usize> {
        self.lines.get(row).copied()
    }

    /// Writes the table as CSV (header line, then one line per row).
    pub fn write_csv(&self, path: &Path) -> Result<(), SignalError> {
        let columns: Vec<&[f64]> = self.columns.iter().map(Vec::as_slice).collect();
        let names: Vec<&str> = self.names.iter().map(String::as_str).collect();
        write_csv(path, &names, &columns)
    }
}

fn parse_header(path: &Path, text: &str) -> Result<Vec<String>, SignalError> {
    let text = text.trim().trim_start_matches('#');
    let names: Vec<String> = text.split(',').map(|field| field.trim().trim_matches('"').to_string()).collect();
    let bad = |message: String| SignalError::BadHeader { path: path.to_path_buf(), message };
    for (i, name) in names.iter().enumerate() {
        if name.is_empty() {
            return Err(bad(format!("column {} has no name", i + 1)));
        }
        if name.parse::<f64>().is_ok() {
            return Err(bad(format!("`{name}` is a number, not a column name (is the header missing?)")));
        }
        if names[..i].contains(name) {
            return Err(bad(format!("column `{name}` appears twice")));
        }
    }
    Ok(names)
}

/// Writes named columns (of one length) as CSV; numbers round-trip exactly.
pub fn write_csv(path: &Path, names: &[&str], columns: &[&[f64]]) -> Result<(), SignalError> {
    let rows = columns.first().map_or(0, |c| c.len());
    if let Some((name, column)) = names.iter().zip(columns).find(|(_, c)| c.len() != rows) {
        return Err(SignalError::ColumnLength { name: name.to_string(), expected: rows, found: column.len() });
    }
    let io_error = |e: std::io::Error| SignalError::Io { path: path.to_path_buf(), message: e.to_string() };
    let mut out = CsvWriter::create(path, names).map_err(io_error)?;
    let mut row = vec![0.0; columns.len()];
    for r in 0..rows {
        for (value, column) in row.iter_mut().zip(columns) {
            *value = column[r];
        }
        out.write_row(&row).map_err(io_error)?;
    }
    out.finish().map_err(io_error)
}

/// Row-by-row CSV output, for results too large to hold as columns (e.g. an STFT map).
pub struct CsvWriter {
    out: BufWriter<File>,
}

impl CsvWriter {
    pub fn create(path: &Path, names: &[&str]) -> std::io::Result<CsvWriter> {
        let mut out = BufWriter::new(File::create(path)?);
        writeln!(out, "{}", names.join(","))?;
        Ok(CsvWriter { out })
    }

    pub fn write_row(&mut self, values: &[f64]) -> std::io::Result<()> {
        for (i, value) in values.iter().enumerate() {
            if i > 0 {
                self.out.write_all(b",")?;
            }
            write_number(&mut self.out, *value)?;
        }
        self.out.write_all(b"\n")
    }

    pub fn finish(mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}

/// Shortest text that parses back to the same f64; exponent form only for very small or large
/// magnitudes (Rust's plain `{}` would print 1e-300 with 300 zeros).
fn write_number(out: &mut impl Write, value: f64) -> std::io::Result<()> {
    write!(out, "{}", CsvNumber(value))
}

/// A number as the project's CSV files write it: the shortest text that parses back to the
/// same value, exponent form outside 1e-5..1e16, and a signed zero as 0.
#[derive(Clone, Copy, Debug)]
pub struct CsvNumber(pub f64);

impl std::fmt::Display for CsvNumber {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let value = self.0;
        if value == 0.0 {
            // A signed zero (e.g. no shaft torque in free flight, −0 N·m) reads better as 0.
            f.write_str("0")
        } else if (1e-5..1e16).contains(&value.abs()) {
            write!(f, "{value}")
        } else {
            write!(f, "{value:e}")
        }
    }
}

/// A synthetic run-down: the rotor speed falls linearly from `rpm_start` to `rpm_end` over
/// `duration`, and the signal carries orders n = 1..N with `amplitudes[n-1]` and
/// `phases[n-1]` (against sin(n·θ1)), an offset, and seeded white Gaussian noise.
/// Samples are generated one at a time, so a benchmark can stream millions of them.
#[derive(Debug, Clone)]
pub struct RunDown {
    pub sample_rate: f64,
    pub duration: f64,
    pub rpm_start: f64,
    pub rpm_end: f64,
    pub amplitudes: Vec<f64>,
    pub phases: Vec<f64>,
    pub offset: f64,
    pub noise_sigma: f64,
    pub seed: u64,
}

/// One sample of a [`RunDown`]: time [s], signal, rotor speed [rad/s], rotor angle [rad].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub time: f64,
    pub signal: f64,
    pub speed: f64,
    pub angle: f64,
}

impl RunDown {
    pub fn len(&self) -> usize {
        (self.duration * self.sample_rate).round() as usize
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Rotor speed [rad/s] at time t.
    pub fn speed_at(&self, time: f64) -> f64 {
        crate::model::rpm_to_rad_s(self.rpm_start + self.rpm_slope() * time)
    }

    /// Rotor angle [rad] at time t (θ1(0) = 0), the exact integral of the speed.
    pub fn angle_at(&self, time: f64) -> f64 {
        crate::model::rpm_to_rad_s(self.rpm_start * time + 0.5 * self.rpm_slope() * time * time)
    }

    fn rpm_slope(&self) -> f64 {
        (self.rpm_end - self.rpm_start) / self.duration
    }

    /// The samples in order (deterministic for a given seed).
    pub fn samples(&self) -> impl Iterator<Item = Sample> + '_ {
        let mut noise = GaussianNoise::new(self.seed);
        (0..self.len()).map(move |i| {
            let time = i as f64 / self.sample_rate;
            let angle = self.angle_at(time);
            let orders: f64 = self
                .amplitudes
                .iter()
                .zip(&self.phases)
                .enumerate()
                .map(|(k, (a, phi))| a * ((k + 1) as f64 * angle + phi).sin())
                .sum();
            let signal = self.offset + orders + self.noise_sigma * noise.next_value();
            Sample { time, signal, speed: self.speed_at(time), angle }
        })
    }

    /// All samples as columns (time, signal, speed, angle).
    pub fn columns(&self) -> [Vec<f64>; 4] {
        let mut columns: [Vec<f64>; 4] = Default::default();
        for s in self.samples() {
            for (column, value) in columns.iter_mut().zip([s.time, s.signal, s.speed, s.angle]) {
                column.push(value);
            }
        }
        columns
    }
}

/// Standard normal deviates from splitmix64 and the Box–Muller transform: enough for a
/// reproducible noise floor, no dependency.
pub struct GaussianNoise {
    state: u64,
    spare: Option<f64>,
}

impl GaussianNoise {
    pub fn new(seed: u64) -> Self {
        GaussianNoise { state: seed, spare: None }
    }

    fn next_uniform(&mut self) -> f64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        // 53 random bits in (0, 1]: never 0, so the logarithm below is finite.
        ((z >> 11) + 1) as f64 / (1u64 << 53) as f64
    }

    pub fn next_value(&mut self) -> f64 {
        if let Some(v) = self.spare.take() {
            return v;
        }
        let radius = (-2.0 * self.next_uniform().ln()).sqrt();
        let angle = 2.0 * std::f64::consts::PI * self.next_uniform();
        self.spare = Some(radius * angle.sin());
        radius * angle.cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scratch file whose name ends in `name`, removed when dropped.
    fn temp_file(name: &str, text: &str) -> tempfile::NamedTempFile {
        let file = tempfile::Builder::new().suffix(&format!("-{name}")).tempfile().unwrap();
        std::fs::write(file.path(), text).unwrap();
        file
    }

    #[test]
    fn reads_columns_and_round_trips() {
        let path = temp_file("ok.csv", "# time, T_norm ,\"omega1\"\n0,2.5,110\n\n0.5,1e-3,109.5\n");
        let table = Table::read_csv(path.path()).unwrap();
        assert_eq!(table.names(), ["time", "T_norm", "omega1"]);
        assert_eq!(table.column("T_norm").unwrap(), [2.5, 1e-3]);
        assert_eq!(table.line_of_row(1), Some(4));
        let copy = temp_file("copy.csv", "");
        table.write_csv(copy.path()).unwrap();
        let again = Table::read_csv(copy.path()).unwrap();
        assert_eq!(again.column("omega1").unwrap(), table.column("omega1").unwrap());
        assert_eq!(again.column("T_norm").unwrap(), table.column("T_norm").unwrap());
    }

    fn error_of(name: &str, text: &str) -> String {
        Table::read_csv(temp_file(name, text).path()).unwrap_err().to_string()
    }

    #[test]
    fn errors_name_file_line_and_column() {
        let e = error_of("num.csv", "time,T_norm\n0,1\n1,x1\n");
        assert!(e.contains("num.csv:3:") && e.contains("`T_norm`") && e.contains("`x1`"), "{e}");
        let e = error_of("nan.csv", "time,T_norm\n0,NaN\n");
        assert!(e.contains("nan.csv:2:") && e.contains("`NaN`"), "{e}");
        let e = error_of("count.csv", "time,T_norm\n0,1\n1,2,3\n");
        assert!(e.contains("count.csv:3:") && e.contains("3 fields") && e.contains("has 2"), "{e}");
        let e = error_of("time.csv", "time,T_norm\n0,1\n1,2\n1,3\n");
        assert!(e.contains("time.csv:4:") && e.contains("does not increase"), "{e}");
        let e = error_of("empty.csv", "\n");
        assert!(e.contains("empty.csv") && e.contains("empty"), "{e}");
        let e = error_of("dup.csv", "time,a,a\n");
        assert!(e.contains("appears twice"), "{e}");
        let e = error_of("nohead.csv", "0,1\n");
        assert!(e.contains("header"), "{e}");
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("does-not-exist.csv");
        let e = Table::read_csv(&missing).unwrap_err().to_string();
        assert!(e.contains("does-not-exist.csv"), "{e}");
    }

    #[test]
    fn missing_column_lists_the_available_ones() {
        let table = Table::new(vec!["time".into(), "T_norm".into()], vec![vec![0.0], vec![1.0]]).unwrap();
        let e = table.column("omega1").unwrap_err().to_string();
        assert_eq!(e, "no column `omega1`; available: time, T_norm");
    }

    #[test]
    fn numbers_round_trip_through_text() {
        for value in [0.1, -3.0e-300, 6.02e23, 1.0 / 3.0, -0.0, 12345.678] {
            let mut text = Vec::new();
            write_number(&mut text, value).unwrap();
            let back: f64 = String::from_utf8(text).unwrap().parse().unwrap();
            assert_eq!(back, value);
        }
    }

    #[test]
    fn noise_has_unit_variance() {
        let mut noise = GaussianNoise::new(7);
        let values: Vec<f64> = (0..200_000).map(|_| noise.next_value()).collect();
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / values.len() as f64;
        assert!(mean.abs() < 0.01 && (var - 1.0).abs() < 0.01, "{mean} {var}");
    }
}
