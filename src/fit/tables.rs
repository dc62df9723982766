//! Fitting a published regime table instead of a measurement: `fit --tables
//! data/paper-tables.json --column measured` (docs/model.md §8b). The target is Table 4's T̄pp
//! per regime; the model's stop is read with its own contact state (δ), as the paper's model
//! columns were.

use super::{FitError, Objective};
use crate::model::{Inputs, Params};
use crate::paper::PaperComparison;
use crate::record::{record_for_regimes, StopAt};
use crate::sim::{Simulation, SolverOptions};

/// The residual of each regime when the model's regimes are not the paper's six.
const SEQUENCE_MISMATCH: f64 = 1.0;

/// Table 4's T̄pp of one column, the six regimes in the paper's order.
#[derive(Clone, Debug, PartialEq)]
pub struct TableTarget {
    pub labels: Vec<String>,
    pub values: Vec<f64>,
    pub inputs: Inputs,
}

impl TableTarget {
    /// Reads `table_4.rows[].<column>` of a file shaped like data/paper-tables.json.
    pub fn read(path: &std::path::Path, column: &str, inputs: Inputs) -> Result<TableTarget, FitError> {
        let source = path.display();
        let text = std::fs::read_to_string(path).map_err(|e| FitError(format!("--tables {source}: {e}")))?;
        let json: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| FitError(format!("--tables {source}: not JSON: {e}")))?;
        let rows = json
            .pointer("/table_4/rows")
            .and_then(|r| r.as_array())
            .ok_or_else(|| FitError(format!("--tables {source}: no `table_4.rows` array")))?;
        let mut target = TableTarget { labels: Vec::new(), values: Vec::new(), inputs };
        for (i, row) in rows.iter().enumerate() {
            let value = row.get(column).and_then(|v| v.as_f64()).filter(|v| *v > 0.0).ok_or_else(|| {
                FitError(format!("--tables {source}: table_4 row {i}: no positive `{column}` (--column)"))
            })?;
            target.labels.push(row.get("label").and_then(|l| l.as_str()).unwrap_or("?").to_string());
            target.values.push(value);
        }
        if target.values.len() != 6 {
            return Err(FitError(format!("--tables {source}: table_4 has {} rows, not the paper's six", rows.len())));
        }
        Ok(target)
    }

    /// The model's six T̄pp (or None when its regimes are not the paper's six).
    pub fn model_values(&self, params: &Params) -> Option<Vec<f64>> {
        let mut sim: Simulation =
            Simulation::with_inputs(params.clone(), self.inputs, SolverOptions::default()).ok()?;
        sim.set_work_budget(Some(super::objective::WORK_BUDGET_STEPS));
        let recording =
            record_for_regimes(&mut sim, crate::sweep::stop::SAMPLE_RATE, StopAt::Standstill { max_time: 60.0 })
                .ok()?;
        PaperComparison::of(recording.regime_table().ok()?).paper_regime_pp()
    }
}

impl Objective for TableTarget {
    fn residuals(&self, params: &Params) -> Vec<f64> {
        match self.model_values(params) {
            Some(model) => model.iter().zip(&self.values).map(|(m, t)| (m / t).ln()).collect(),
            None => vec![SEQUENCE_MISMATCH; self.values.len()],
        }
    }

    fn independent_residuals(&self) -> f64 {
        self.values.len() as f64
    }
}
