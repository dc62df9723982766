//! FITTED.json: the fitted parameter set, the free parameters with their bounds and 95 %
//! intervals, the objective, and the regime table measured against fitted.

use std::collections::BTreeMap;

use serde::Serialize;

use super::{FitOutcome, FreeParam};
use crate::analysis::regimes::{ContactKind, RegimeRow};
use crate::model::Params;

/// One free parameter of FITTED.json.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FreeRecord {
    pub value: f64,
    pub lo: f64,
    pub hi: f64,
    /// The 95 % interval (docs/model.md §8b: from the objective's local curvature).
    pub ci: [f64; 2],
}

/// One regime of FITTED.json: the measured row's band and T̄pp, and the fitted stop's T̄pp.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RegimeRecord {
    pub kind: ContactKind,
    pub startup: bool,
    pub rpm_start: f64,
    pub rpm_end: f64,
    pub t_norm_pp_measured: f64,
    /// The fitted stop's T̄pp read as the measurement is read (the measurement's noise added).
    pub t_norm_pp_fitted: Option<f64>,
    /// The fitted stop's own T̄pp (noise-free, contact from δ).
    pub t_norm_pp_fitted_clean: Option<f64>,
}

/// FITTED.json.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FitRecord {
    /// Every non-input parameter of `brake-corner params`, SI units (b in rad).
    pub parameters: BTreeMap<String, f64>,
    pub free: BTreeMap<String, FreeRecord>,
    pub objective: f64,
    pub evaluations: usize,
    pub wall_s: f64,
    /// The fit was interrupted: the best set so far, intervals collapsed to the value.
    pub interrupted: bool,
    pub regimes: Vec<RegimeRecord>,
}

/// Every parameter under its name (the values `--params` sets back).
pub fn parameters_of(params: &Params) -> BTreeMap<String, f64> {
    Params::names().into_iter().filter_map(|name| params.get(&name).map(|v| (name, v))).collect()
}

impl FitRecord {
    /// The record of a fit: `measured` rows against the fitted stop's rows read alike
    /// (`fitted`) and its own noise-free rows (`clean`), matched by position when the kind
    /// sequences agree.
    pub fn new(
        outcome: &FitOutcome,
        free: &[FreeParam],
        measured: &[&RegimeRow],
        fitted: &[&RegimeRow],
        clean: &[&RegimeRow],
    ) -> FitRecord {
        let matched = |rows: &[&RegimeRow], k: usize| {
            let same = rows.len() == measured.len() && rows.iter().zip(measured).all(|(a, b)| a.kind == b.kind);
            same.then(|| rows[k].t_norm_pp)
        };
        FitRecord {
            parameters: parameters_of(&outcome.params),
            free: free
                .iter()
                .zip(outcome.values.iter().zip(&outcome.intervals))
                .map(|(f, (&value, &ci))| (f.name.clone(), FreeRecord { value, lo: f.lo, hi: f.hi, ci }))
                .collect(),
            objective: outcome.objective,
            evaluations: outcome.evaluations,
            wall_s: outcome.wall_s,
            interrupted: outcome.interrupted,
            regimes: measured
                .iter()
                .enumerate()
                .map(|(k, m)| RegimeRecord {
                    kind: m.kind,
                    startup: m.startup,
                    rpm_start: m.rpm_start,
                    rpm_end: m.rpm_end,
                    t_norm_pp_measured: m.t_norm_pp,
                    t_norm_pp_fitted: matched(fitted, k),
                    t_norm_pp_fitted_clean: matched(clean, k),
                })
                .collect(),
        }
    }

    /// The record of a measurement fit: the measured rows against the fitted stop read as the
    /// measurement is read, and against its own noise-free table.
    pub fn of_measurement(
        target: &super::Target,
        outcome: &FitOutcome,
        free: &[FreeParam],
    ) -> Result<FitRecord, String> {
        use super::objective::rows_after_startup;
        let fitted = target.model_features(&outcome.params)?;
        let clean = super::clean_table(&outcome.params, target.inputs, target.measurement.rate)?;
        Ok(FitRecord::new(
            outcome,
            free,
            &rows_after_startup(&target.features.regimes),
            &rows_after_startup(&fitted.regimes),
            &rows_after_startup(&clean),
        ))
    }

    /// The record as pretty JSON (infinite interval ends, where the curvature gives none, as null).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }
}
