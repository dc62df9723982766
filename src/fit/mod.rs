//! Calibration to a rig: the model's parameters fitted to a measured stop (docs/model.md §8b).
//!
//! A measurement ([`crate::rig::Measurement`]: time, shaft torque, rotor speed or angle) becomes a
//! [`Target`]: its order tracks against rotor speed and its regime table read from the torque.
//! [`fit`] searches the free parameters for the stop whose tracks and table match: a particle
//! swarm over the bounds (its stops on rayon's pool), then a Nelder–Mead polish from the best
//! point, both from `argmin`; then 95 % intervals from the objective's local curvature. The
//! result is a [`FitRecord`], written as FITTED.json. [`tables`] fits the paper's Table 4
//! instead of a measurement.

pub mod objective;
pub mod record;
pub mod ssv;
pub mod synthetic;
pub mod tables;

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use argmin::core::{CostFunction, Executor};
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::ParticleSwarm;
use rand::SeedableRng;

pub use objective::{Features, Target};
pub use record::FitRecord;

use crate::model::{ParamId, Params};

/// A fit that cannot run: the message names the file, column, row or parameter.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct FitError(pub String);

/// Parameters a fit may free: every continuous parameter of `brake-corner params` (the
/// parameter table's continuous and amplitude rows), not the integer `clearance_model` nor an input.
pub fn fittable(name: &str) -> bool {
    ParamId::of(name).is_some_and(|id| id.spec().is_continuous())
}

/// One free parameter and its bounds (SI units).
#[derive(Clone, Debug, PartialEq)]
pub struct FreeParam {
    pub name: String,
    pub lo: f64,
    pub hi: f64,
}

/// Parses `--free` lists: comma-separated `NAME` or `NAME=LO:HI`; without bounds the parameter
/// table's default fit range about the value in `start` ([0.5, 2]× unless the physics says
/// otherwise). Errors name the entry.
pub fn parse_free(lists: &[String], start: &Params) -> Result<Vec<FreeParam>, FitError> {
    let mut free: Vec<FreeParam> = Vec::new();
    for entry in lists.iter().flat_map(|l| l.split(',')).map(str::trim).filter(|e| !e.is_empty()) {
        let (name, bounds) = match entry.split_once('=') {
            Some((name, bounds)) => (name.trim(), Some(bounds)),
            None => (entry, None),
        };
        let Some(spec) = ParamId::of(name).map(ParamId::spec) else {
            return Err(FitError(format!("--free {entry}: unknown parameter `{name}` (see `brake-corner params`)")));
        };
        if spec.is_input() {
            return Err(FitError(format!("--free {entry}: `{name}` is an input, not a parameter")));
        }
        if !fittable(name) {
            return Err(FitError(format!("--free {entry}: `{name}` is an integer choice, not a continuous parameter")));
        }
        if free.iter().any(|f| f.name == name) {
            return Err(FitError(format!("--free {entry}: `{name}` is freed twice")));
        }
        let value = start.get(name).unwrap_or(f64::NAN);
        let (lo, hi) = match bounds {
            Some(text) => {
                let (lo, hi) =
                    text.split_once(':').ok_or_else(|| FitError(format!("--free {entry}: bounds must be LO:HI")))?;
                let number = |t: &str| {
                    t.trim()
                        .parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| FitError(format!("--free {entry}: `{t}` is not a finite number")))
                };
                (number(lo)?, number(hi)?)
            }
            // The parameter table's default fit range about the start value ([0.5, 2]× unless
            // the physics says otherwise).
            None => spec.fit_bounds(value).unwrap_or((0.5 * value, 2.0 * value)),
        };
        if lo >= hi {
            return Err(FitError(format!(
                "--free {entry}: the lower bound {lo} must be below the upper bound {hi}{}",
                if bounds.is_none() { " (the start value is 0: give NAME=LO:HI)" } else { "" }
            )));
        }
        for bound in [lo, hi] {
            let mut probe = start.clone();
            probe.set(name, bound).map_err(|e| FitError(format!("--free {entry}: bound {bound}: {e}")))?;
        }
        free.push(FreeParam { name: name.to_string(), lo, hi });
    }
    if free.is_empty() {
        return Err(FitError("--free: no parameter to fit".into()));
    }
    Ok(free)
}

/// How a fit runs.
#[derive(Clone, Debug, PartialEq)]
pub struct FitOptions {
    /// The seed of the particle swarm.
    pub seed: u64,
    /// Particles of the swarm (0: 8 per free parameter, at least 16).
    pub particles: usize,
    /// Iterations of the swarm.
    pub swarm_iterations: u64,
    /// Iterations of the Nelder–Mead polish.
    pub polish_iterations: u64,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions { seed: 1, particles: 0, swarm_iterations: 22, polish_iterations: 100 }
    }
}

/// Where a running fit is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitProgress {
    pub evaluations: usize,
    /// Evaluations the fit plans (the polish may stop earlier).
    pub planned: usize,
    pub best: f64,
    pub stage: &'static str,
}

/// A fitted point in the search's coordinates: u ∈ [0, 1] per free parameter, log-spaced
/// between positive bounds (a factor 4 range is searched evenly in ratio), linear otherwise.
fn to_value(free: &FreeParam, u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    if free.lo > 0.0 {
        free.lo * (free.hi / free.lo).powf(u)
    } else {
        free.lo + u * (free.hi - free.lo)
    }
}

fn to_unit(free: &FreeParam, value: f64) -> f64 {
    if free.lo > 0.0 {
        (value / free.lo).ln() / (free.hi / free.lo).ln()
    } else {
        (value - free.lo) / (free.hi - free.lo)
    }
}

/// Anything the fit can evaluate: parameters in, weighted residuals out.
pub trait Objective: Sync {
    /// The residuals of a stop with these parameters (their squares sum to the objective).
    fn residuals(&self, params: &Params) -> Vec<f64>;
    /// How many of the residuals are independent (for the intervals).
    fn independent_residuals(&self) -> f64;
}

impl Objective for Target {
    fn residuals(&self, params: &Params) -> Vec<f64> {
        match self.model_features(params) {
            Ok(features) => Target::residuals(self, &features),
            Err(_) => self.failed_residuals(),
        }
    }
    fn independent_residuals(&self) -> f64 {
        Target::independent_residuals(self)
    }
}

/// The evaluations of one fit: counted, the best kept (Ctrl-C returns it), interruptible.
struct Evaluator<'a> {
    objective: &'a dyn Objective,
    base: Params,
    free: &'a [FreeParam],
    evaluations: AtomicUsize,
    best: Mutex<(f64, Vec<f64>)>,
    /// Every point evaluated (cost, u), for the polishes' starts.
    evaluated: Mutex<Vec<(f64, Vec<f64>)>>,
    interrupt: &'a AtomicBool,
    progress: &'a (dyn Fn(FitProgress) + Sync),
    planned: usize,
    stage: Mutex<&'static str>,
}

impl Evaluator<'_> {
    fn params_at(&self, unit: &[f64]) -> Params {
        let mut p = self.base.clone();
        for (f, &u) in self.free.iter().zip(unit) {
            // The bounds were checked as values of the parameter: every point between is one.
            let _ = p.set(&f.name, to_value(f, u));
        }
        p
    }

    fn cost_at(&self, unit: &[f64]) -> f64 {
        let residuals = self.objective.residuals(&self.params_at(unit));
        let cost: f64 = residuals.iter().map(|r| r * r).sum();
        let evaluations = self.evaluations.fetch_add(1, Ordering::Relaxed) + 1;
        let clamped: Vec<f64> = unit.iter().map(|u| u.clamp(0.0, 1.0)).collect();
        self.evaluated.lock().unwrap_or_else(std::sync::PoisonError::into_inner).push((cost, clamped.clone()));
        let best = {
            let mut best = self.best.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
            if cost < best.0 {
                *best = (cost, clamped);
            }
            best.0
        };
        let stage = *self.stage.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        (self.progress)(FitProgress { evaluations, planned: self.planned, best, stage });
        cost
    }

    fn set_stage(&self, stage: &'static str) {
        *self.stage.lock().unwrap_or_else(std::sync::PoisonError::into_inner) = stage;
    }
}

/// argmin's view of the evaluator.
struct Cost<'a, 'b>(&'a Evaluator<'b>);

impl CostFunction for Cost<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, unit: &Self::Param) -> Result<f64, argmin::core::Error> {
        if self.0.interrupt.load(Ordering::Relaxed) {
            return Err(argmin::core::Error::msg("interrupted"));
        }
        Ok(self.0.cost_at(unit))
    }
}

/// What [`fit`] found.
#[derive(Clone, Debug, PartialEq)]
pub struct FitOutcome {
    pub params: Params,
    /// The fitted value and its 95 % interval for every free parameter, in `free`'s order.
    pub values: Vec<f64>,
    pub intervals: Vec<[f64; 2]>,
    pub objective: f64,
    pub evaluations: usize,
    pub wall_s: f64,
    /// The fit was interrupted (Ctrl-C): the best set so far, without intervals.
    pub interrupted: bool,
}

/// Fits `free` (starting from `base`) so that the objective's residuals are least: the swarm,
/// the polish, the intervals. `interrupt` ends it early with the best set so far.
pub fn fit(
    objective: &dyn Objective,
    base: &Params,
    free: &[FreeParam],
    options: &FitOptions,
    interrupt: &AtomicBool,
    progress: &(dyn Fn(FitProgress) + Sync),
) -> Result<FitOutcome, FitError> {
    let started = Instant::now();
    let dims = free.len();
    let particles = if options.particles > 0 { options.particles } else { (8 * dims).max(16) };
    let start: Vec<f64> = free.iter().map(|f| to_unit(f, base.get(&f.name).unwrap_or(f.lo)).clamp(0.0, 1.0)).collect();
    let planned =
        particles * (options.swarm_iterations as usize + 1) + 2 * options.polish_iterations as usize + 2 * dims;
    let evaluator = Evaluator {
        objective,
        base: base.clone(),
        free,
        evaluations: AtomicUsize::new(0),
        best: Mutex::new((f64::INFINITY, start.clone())),
        evaluated: Mutex::new(Vec::new()),
        interrupt,
        progress,
        planned,
        stage: Mutex::new("start"),
    };
    // The start itself, so that the fit never returns worse than where it began.
    evaluator.cost_at(&start);

    evaluator.set_stage("swarm");
    let swarm = ParticleSwarm::new((vec![0.0; dims], vec![1.0; dims]), particles)
        .with_rng_generator(rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(options.seed));
    let _ = Executor::new(Cost(&evaluator), swarm).configure(|state| state.max_iters(options.swarm_iterations)).run();

    if !interrupt.load(Ordering::Relaxed) {
        evaluator.set_stage("polish");
        // Two polishes side by side (Nelder–Mead is sequential: one per core), from the best
        // point and from the best one in another basin, so that a swarm that settled in the
        // wrong valley still has a second start.
        let starts = polish_starts(&evaluator.evaluated.lock().unwrap_or_else(std::sync::PoisonError::into_inner));
        let polish = |start: &Vec<f64>| {
            // A simplex of steps 0.03 in u (≈ 4 % of the value over a factor-4 range).
            let mut simplex = vec![start.clone()];
            for i in 0..dims {
                let mut vertex = start.clone();
                vertex[i] = if vertex[i] + 0.03 <= 1.0 { vertex[i] + 0.03 } else { vertex[i] - 0.03 };
                simplex.push(vertex);
            }
            if let Ok(solver) = NelderMead::new(simplex).with_sd_tolerance(1e-7) {
                let _ = Executor::new(Cost(&evaluator), solver)
                    .configure(|state| state.max_iters(options.polish_iterations))
                    .run();
            }
        };
        match starts.as_slice() {
            [first, second, ..] => {
                rayon::join(|| polish(first), || polish(second));
            }
            [first] => polish(first),
            [] => {}
        }
    }

    let (objective_value, unit) = evaluator.best.lock().unwrap_or_else(std::sync::PoisonError::into_inner).clone();
    let params = evaluator.params_at(&unit);
    let values: Vec<f64> = free.iter().map(|f| params.get(&f.name).unwrap_or(f64::NAN)).collect();
    let interrupted = interrupt.load(Ordering::Relaxed);
    let intervals = if interrupted {
        values.iter().map(|&v| [v, v]).collect()
    } else {
        evaluator.set_stage("intervals");
        intervals_at(&evaluator, &values, objective_value)
    };
    Ok(FitOutcome {
        params,
        values,
        intervals,
        objective: objective_value,
        evaluations: evaluator.evaluations.load(Ordering::Relaxed),
        wall_s: started.elapsed().as_secs_f64(),
        interrupted,
    })
}

/// A second polish starts at least this far (the largest coordinate difference in u, ≈ 15 %
/// of the value over a factor-4 range) from the first.
const OTHER_BASIN: f64 = 0.1;

/// The polishes' starts: the best point evaluated, and the best at least `OTHER_BASIN` from it.
fn polish_starts(evaluated: &[(f64, Vec<f64>)]) -> Vec<Vec<f64>> {
    let by_cost = |a: &&(f64, Vec<f64>), b: &&(f64, Vec<f64>)| a.0.total_cmp(&b.0);
    let Some(best) = evaluated.iter().filter(|e| e.0.is_finite()).min_by(by_cost) else { return Vec::new() };
    let far = |e: &&(f64, Vec<f64>)| {
        crate::numeric::max_or_nan(e.1.iter().zip(&best.1).map(|(a, b)| (a - b).abs())) >= OTHER_BASIN
    };
    let other = evaluated.iter().filter(|e| e.0.is_finite()).filter(far).min_by(by_cost);
    std::iter::once(best).chain(other).map(|e| e.1.clone()).collect()
}

/// Relative step of the central differences of the intervals: large enough to step over the
/// chance of single impacts, small against the intervals it measures.
const INTERVAL_STEP: f64 = 0.02;

/// 95 % intervals from the local curvature (Gauss–Newton): the residuals' Jacobian J by
/// central differences, the residual variance s² = objective / (m_eff − p) with m_eff the
/// independent residuals, covariance s²·(JᵀJ)⁻¹, interval value ± 1.96·σ. An approximation:
/// the residuals are treated as independent and equally uncertain after weighting.
fn intervals_at(evaluator: &Evaluator, values: &[f64], objective: f64) -> Vec<[f64; 2]> {
    use rayon::prelude::*;
    let dims = values.len();
    let steps: Vec<f64> = values
        .iter()
        .zip(evaluator.free)
        .map(|(&v, f)| if v != 0.0 { INTERVAL_STEP * v.abs() } else { INTERVAL_STEP * (f.hi - f.lo) })
        .collect();
    let probes: Vec<(usize, f64)> = (0..dims).flat_map(|i| [(i, 1.0), (i, -1.0)]).collect();
    let columns: Vec<Vec<f64>> = probes
        .par_iter()
        .map(|&(i, sign)| {
            let mut p = evaluator.base.clone();
            for (k, f) in evaluator.free.iter().enumerate() {
                let value = if k == i { values[k] + sign * steps[k] } else { values[k] };
                let _ = p.set(&f.name, value);
            }
            evaluator.evaluations.fetch_add(1, Ordering::Relaxed);
            evaluator.objective.residuals(&p)
        })
        .collect();
    let m = columns[0].len();
    let jacobian =
        nalgebra::DMatrix::from_fn(m, dims, |r, c| (columns[2 * c][r] - columns[2 * c + 1][r]) / (2.0 * steps[c]));
    let independent = evaluator.objective.independent_residuals().max(dims as f64 + 1.0);
    let variance = objective / (independent - dims as f64);
    let information = jacobian.transpose() * &jacobian;
    let covariance = information.try_inverse().map(|inv| inv * variance);
    values
        .iter()
        .enumerate()
        .map(|(i, &v)| match &covariance {
            Some(c) if c[(i, i)].is_finite() && c[(i, i)] >= 0.0 => {
                let half = 1.96 * c[(i, i)].sqrt();
                [v - half, v + half]
            }
            _ => [f64::NEG_INFINITY, f64::INFINITY],
        })
        .collect()
}

/// A stop's own regime table: noise-free, contact from δ, sampled at `rate` to standstill (the
/// record's "clean" T̄pp, and the checks against a truth).
pub fn clean_table(
    params: &Params,
    inputs: crate::model::Inputs,
    rate: f64,
) -> Result<crate::analysis::regimes::RegimeTable, String> {
    use crate::record::{record_for_regimes, StopAt};
    use crate::sim::{Simulation, SolverOptions};
    let mut sim: Simulation =
        Simulation::with_inputs(params.clone(), inputs, SolverOptions::default()).map_err(|e| e.to_string())?;
    let recording =
        record_for_regimes(&mut sim, rate, StopAt::Standstill { max_time: 120.0 }).map_err(|e| e.to_string())?;
    recording.regime_table().map_err(|e| e.to_string())
}
