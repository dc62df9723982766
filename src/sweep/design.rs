//! The design of a sweep: its columns (parameters and inputs) and one row of values per stop.

use std::path::Path;

use super::{generate, SweepError};
use crate::analysis::signals::{SignalError, Table};
use crate::model::{Inputs, ParamId, Params, SettingError, Settings};
use crate::sim::{SimError, Simulation, SolverOptions};

/// A table of stops: `rows[i][j]` is the value of `columns[j]` in stop `i`.
#[derive(Clone, Debug, PartialEq)]
pub struct Design {
    /// The file the design came from, for messages.
    source: String,
    columns: Vec<String>,
    rows: Vec<Vec<f64>>,
    /// The file line of every row, when the rows were read rather than generated.
    lines: Option<Vec<usize>>,
    /// The index of `rows[0]` in the whole design, when this is a part of it ([`Design::part`]).
    first_row: usize,
}

impl Design {
    /// A design from columns and rows, every row checked as a stop.
    pub fn new(source: &str, columns: Vec<String>, rows: Vec<Vec<f64>>) -> Result<Design, SweepError> {
        Design::part(source, columns, rows, 0)
    }

    /// Rows `first_row`, `first_row + 1`, … of a larger design, every row checked: results and
    /// messages name the rows by their index in the whole design, so the parts of a sweep run
    /// apart (the Python package's Dask tasks) give the whole sweep's lines.
    pub fn part(
        source: &str,
        columns: Vec<String>,
        rows: Vec<Vec<f64>>,
        first_row: usize,
    ) -> Result<Design, SweepError> {
        Design { source: source.to_string(), columns, rows, lines: None, first_row }.validated()
    }

    /// Reads a design: TOML (`.toml`, see [`generate`]) or CSV (anything else: a header of
    /// parameter and input names, one line of numbers per stop).
    pub fn load(path: &Path) -> Result<Design, SweepError> {
        let source = path.display().to_string();
        if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml")) {
            let text = std::fs::read_to_string(path).map_err(|e| SweepError::Design(format!("{source}: {e}")))?;
            Design::from_toml(&text, &source)
        } else {
            Design::from_csv(path)
        }
    }

    /// A CSV design; errors name the file, the row and the column.
    pub fn from_csv(path: &Path) -> Result<Design, SweepError> {
        let table = Table::read_csv(path).map_err(|e| SweepError::Design(csv_error(path, e)))?;
        let columns = table.names().to_vec();
        let values: Vec<&[f64]> = columns.iter().map(|name| table.column(name).unwrap_or_default()).collect();
        let rows = (0..table.len()).map(|i| values.iter().map(|column| column[i]).collect()).collect();
        let lines = (0..table.len()).filter_map(|i| table.line_of_row(i)).collect();
        Design { source: path.display().to_string(), columns, rows, lines: Some(lines), first_row: 0 }.validated()
    }

    /// A design generated from TOML text ([`generate`]); `source` names it in messages.
    pub fn from_toml(text: &str, source: &str) -> Result<Design, SweepError> {
        let (columns, rows) = generate::from_toml(text).map_err(|e| SweepError::Design(format!("{source}: {e}")))?;
        Design::new(source, columns, rows)
    }

    /// The file the design came from.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The parameter and input names, in the design's order.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// One row of values per stop, in the order of [`Design::columns`].
    pub fn rows(&self) -> &[Vec<f64>] {
        &self.rows
    }

    /// The index in the whole design of row 0 of [`Design::rows`] (0 unless a [`Design::part`]).
    pub fn first_row(&self) -> usize {
        self.first_row
    }

    fn validated(self) -> Result<Design, SweepError> {
        self.validate()?;
        Ok(self)
    }

    /// Checks every column name and every row as the engine would at the start of a stop, so
    /// that a bad row stops the sweep before any stop runs (every constructor calls it).
    fn validate(&self) -> Result<(), SweepError> {
        if self.rows.is_empty() {
            return Err(SweepError::Design(format!("{}: the design has no stops", self.source)));
        }
        // A column is a parameter or an input (`p_r` defaults to `p_nom`, `T_ext` to 0).
        if let Some((index, name)) = self.columns.iter().enumerate().find(|(_, n)| ParamId::of(n).is_none()) {
            return Err(SweepError::Design(format!(
                "{}: header, column {} `{name}`: not a parameter or input (see `brake-corner params`)",
                self.source,
                index + 1
            )));
        }
        for row in 0..self.rows.len() {
            let (params, inputs) = self.stop(row)?;
            Simulation::<crate::sim::EngineMethod>::with_inputs(params, inputs, SolverOptions::default())
                .map_err(|e| self.row_error(row, &sim_error(e)))?;
        }
        Ok(())
    }

    /// The parameters and inputs of stop `row`: the paper's, with the design's values set.
    pub fn stop(&self, row: usize) -> Result<(Params, Inputs), SweepError> {
        let mut settings = Settings::paper();
        for (name, &value) in self.columns.iter().zip(&self.rows[row]) {
            settings.set(name, value).map_err(|e| match e {
                SettingError::Param(e) => self.row_error(row, &format!("column `{name}`: {}", e.problem)),
                SettingError::Input(_) => self.row_error(row, &e.to_string()),
            })?;
        }
        Ok(settings.into_parts())
    }

    fn row_error(&self, row: usize, message: &str) -> SweepError {
        let line = match self.lines.as_ref().and_then(|lines| lines.get(row)) {
            Some(line) => format!(" (line {line})"),
            None => String::new(),
        };
        let row = self.first_row + row;
        SweepError::Design(format!("{} row {row}{line}, {message}", self.source))
    }
}

fn sim_error(error: SimError) -> String {
    match error {
        SimError::Param(e) => format!("column `{}`: {}", e.name, e.problem),
        other => other.to_string(),
    }
}

/// A CSV reading error; a bad number also names its row (counted from 0 after the header).
fn csv_error(path: &Path, error: SignalError) -> String {
    if let SignalError::BadNumber { line, column, text, .. } = &error {
        if let Ok(file) = std::fs::read_to_string(path) {
            let non_blank_before = file.lines().take(line - 1).filter(|l| !l.trim().is_empty()).count();
            let row = non_blank_before.saturating_sub(1);
            return format!(
                "{} row {row} (line {line}), column `{column}`: `{text}` is not a finite number",
                path.display()
            );
        }
    }
    error.to_string()
}
