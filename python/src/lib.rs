//! `brakecorner._native`: the engine, the analyses and the sweep's stops of the `brake-corner`
//! crate for the Python package (`python/brakecorner`). The package's Python code gives these
//! functions their keyword signatures and result types; here every engine call runs with the
//! GIL released (`Python::detach`), every error is a Python exception, and a panic of the
//! engine is caught as a `RuntimeError` before it can reach the interpreter.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::{Arc, Mutex, PoisonError};

use brake_corner::analysis::angle_domain::{angle_order_tracks, AngleResampling, AngleTrackConfig};
use brake_corner::analysis::orders::{order_tracks, Bandwidth, OrderConfig, OrderTracks};
use brake_corner::analysis::regimes::regime_table;
use brake_corner::analysis::signal_math::sample_rate_of;
use brake_corner::analysis::stft::{check_signal, StftConfig};
use brake_corner::analysis::vold_kalman::{vkf_order_tracks, VkfConfig, DEFAULT_BAND_HZ};
use brake_corner::analysis::AnalysisError;
use brake_corner::model::{params_and_inputs, Inputs, Params, PARAMETERS};
use brake_corner::paper::PaperComparison;
use brake_corner::record::{record, record_with, Recording, StopAt};
use brake_corner::sim::{SimError, Simulation, SolverOptions, OUTPUT_NAMES};
use brake_corner::sweep::{results, run_rows, Design};
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `brake-corner simulate`'s cap on a stop that runs to the rotor's standstill [s].
const STANDSTILL_CAP: f64 = 120.0;

/// Most samples one `simulate` keeps (≈ 11 GB): `record` reserves the whole run's samples up
/// front, and a reservation the machine cannot give aborts the process instead of raising.
const MAX_SAMPLES: f64 = 1e8;

/// Most orders `order_tracks` tracks: far beyond any signal's resolution, and a bound on the
/// tracks it allocates (a failed allocation would abort the interpreter).
const MAX_ORDERS: usize = 1000;

/// Runs `work` without the GIL; a panic inside is a `RuntimeError`, not an abort.
fn detached<T: Send>(py: Python<'_>, work: impl FnOnce() -> PyResult<T> + Send) -> PyResult<T> {
    py.detach(|| catch_unwind(AssertUnwindSafe(work))).unwrap_or_else(|panic| {
        let message = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        Err(PyRuntimeError::new_err(format!("brakecorner: internal error (panic): {message}")))
    })
}

fn value_error(error: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(error.to_string())
}

/// The engine's errors: a bad parameter or input is the caller's (ValueError), the rest is the
/// run's (RuntimeError).
fn sim_error(error: SimError) -> PyErr {
    match error {
        SimError::Param(_) | SimError::Input(_) | SimError::BadOptions(_) | SimError::BadSampleRate(_) => {
            value_error(error)
        }
        other => PyRuntimeError::new_err(other.to_string()),
    }
}

/// The paper's parameters with `settings` set, and the inputs, as `brake-corner simulate
/// --set NAME=VALUE` makes them (the library's one settings constructor).
fn parameters_and_inputs(settings: &[(String, f64)]) -> PyResult<(Params, Inputs)> {
    params_and_inputs(settings.iter().map(|(name, value)| (name.as_str(), *value))).map_err(value_error)
}

/// An input's changes: `values[i]` holds from `times[i]` on (zero-order hold).
struct Schedule {
    name: String,
    times: Vec<f64>,
    values: Vec<f64>,
}

/// The input changes of all schedules, in time order: (time, input name, value).
fn input_changes(schedules: &[Schedule]) -> PyResult<Vec<(f64, &str, f64)>> {
    let mut changes = Vec::new();
    for Schedule { name, times, values } in schedules {
        if !["p_r", "T_ext"].contains(&name.as_str()) {
            return Err(value_error(format!("inputs: `{name}` is not an input (p_r or T_ext)")));
        }
        if times.len() != values.len() || times.is_empty() {
            return Err(value_error(format!("inputs[{name:?}]: times and values must be of one length > 0")));
        }
        if !times.iter().all(|t| t.is_finite() && *t >= 0.0) || times.windows(2).any(|w| w[1] <= w[0]) {
            return Err(value_error(format!("inputs[{name:?}]: times must be finite, >= 0 and increasing")));
        }
        changes.extend(times.iter().zip(values).map(|(&t, &v)| (t, name.as_str(), v)));
    }
    changes.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(changes)
}

/// `record` with the inputs changed on the way: each change is applied at its own time, before
/// the sample at that time.
fn record_scheduled(
    sim: &mut Simulation,
    rate: f64,
    stop: StopAt,
    changes: &[(f64, &str, f64)],
) -> Result<Recording, SimError> {
    let mut pending = changes.iter().peekable();
    let apply_until = |sim: &mut Simulation, t: f64| -> Result<(), SimError> {
        while let Some(&(at, name, value)) = pending.next_if(|change| change.0 <= t) {
            sim.advance_to(at)?;
            let mut inputs = sim.inputs();
            match name {
                "p_r" => inputs.p_r = value,
                _ => inputs.t_ext = value,
            }
            sim.set_inputs(inputs)?;
        }
        Ok(())
    };
    // A change at t applies before the sample at t (those at t = 0 before the first sample).
    record_with(sim, rate, stop, apply_until)
}

/// One stop: `brake-corner simulate` with `settings` as its `--set`s (constant inputs take
/// its very path, `record`), returned as a dict the package wraps in a `Result`.
#[pyfunction]
#[pyo3(signature = (settings, schedules, stop_time, rate, rtol))]
fn simulate<'py>(
    py: Python<'py>,
    settings: Vec<(String, f64)>,
    schedules: Vec<(String, Vec<f64>, Vec<f64>)>,
    stop_time: Option<f64>,
    rate: f64,
    rtol: f64,
) -> PyResult<Bound<'py, PyDict>> {
    if !(rate.is_finite() && rate > 0.0) {
        return Err(value_error(format!("rate: must be a positive number (got {rate})")));
    }
    if let Some(t) = stop_time.filter(|t| !(t.is_finite() && *t > 0.0)) {
        return Err(value_error(format!("stop_time: must be a positive number (got {t})")));
    }
    let samples = stop_time.unwrap_or(STANDSTILL_CAP) * rate;
    if samples > MAX_SAMPLES {
        return Err(value_error(format!(
            "rate: {rate} samples/s over {} s are {samples:.3e} samples, more than {MAX_SAMPLES:e} kept in memory",
            stop_time.unwrap_or(STANDSTILL_CAP)
        )));
    }
    let (params, inputs) = parameters_and_inputs(&settings)?;
    let schedules: Vec<Schedule> =
        schedules.into_iter().map(|(name, times, values)| Schedule { name, times, values }).collect();
    let changes = input_changes(&schedules)?;
    let stop = stop_time.map_or(StopAt::Standstill { max_time: STANDSTILL_CAP }, StopAt::Time);
    let options = SolverOptions { rtol, ..SolverOptions::default() };
    let (recording, table) = detached(py, || {
        let mut sim: Simulation = Simulation::with_inputs(params, inputs, options).map_err(sim_error)?;
        let recording = match changes.is_empty() {
            true => record(&mut sim, rate, stop),
            false => record_scheduled(&mut sim, rate, stop, &changes),
        }
        .map_err(sim_error)?;
        let table = recording.regime_table().map_err(|e| PyRuntimeError::new_err(format!("regime table: {e}")))?;
        let table = PaperComparison::of(table);
        let table = serde_json::to_string(&table).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok((recording, table))
    })?;
    let columns = PyDict::new(py);
    columns.set_item("time", recording.time().into_pyarray(py))?;
    for name in OUTPUT_NAMES {
        columns.set_item(name, recording.column(name).unwrap_or_default().into_pyarray(py))?;
    }
    let result = PyDict::new(py);
    result.set_item("columns", columns)?;
    result.set_item("standstill_time", recording.standstill_time)?;
    result.set_item("contact_switches", recording.contact_switches)?;
    result.set_item("steps", recording.steps)?;
    result.set_item("rhs_evals", recording.rhs_evals)?;
    result.set_item("regime_table", table)?;
    Ok(result)
}

/// The regime table (docs/model.md §6a) of sampled signals, as JSON (`brake-corner regimes
/// --json`'s serialisation).
#[pyfunction]
fn regimes(
    py: Python<'_>,
    time: PyReadonlyArray1<f64>,
    t_norm: PyReadonlyArray1<f64>,
    omega1: PyReadonlyArray1<f64>,
    delta: PyReadonlyArray1<f64>,
    b: Option<f64>,
) -> PyResult<String> {
    let b = b.unwrap_or(Params::paper().b);
    let (time, t_norm, omega1, delta) = (time.as_slice()?, t_norm.as_slice()?, omega1.as_slice()?, delta.as_slice()?);
    detached(py, || {
        let table = PaperComparison::of(regime_table(time, t_norm, omega1, delta, b).map_err(value_error)?);
        serde_json::to_string(&table).map_err(|e| PyRuntimeError::new_err(e.to_string()))
    })
}

/// An order tracker's band: W Hz, or W % of the order's frequency (never below `min_hz`).
fn band(hz: Option<f64>, percent: Option<f64>, default_hz: f64, min_hz: f64) -> Bandwidth {
    match (hz, percent) {
        (_, Some(percent)) => Bandwidth::PercentOfOrder { percent, min_hz },
        (Some(width), None) => Bandwidth::Constant(width),
        (None, None) => Bandwidth::Constant(default_hz),
    }
}

/// The order tracks of `brake-corner analyze --method METHOD` with these options, on a signal
/// sampled at `rate` from t = 0 (the times of a CSV that `simulate` wrote).
#[pyfunction]
#[pyo3(signature = (signal, speed, rate, orders, bandwidth_hz, bandwidth_percent, window, hop, method))]
#[allow(clippy::too_many_arguments)]
fn order_tracks_of<'py>(
    py: Python<'py>,
    signal: PyReadonlyArray1<f64>,
    speed: PyReadonlyArray1<f64>,
    rate: f64,
    orders: usize,
    bandwidth_hz: Option<f64>,
    bandwidth_percent: Option<f64>,
    window: usize,
    hop: Option<usize>,
    method: &str,
) -> PyResult<Bound<'py, PyDict>> {
    if !(1..=MAX_ORDERS).contains(&orders) {
        return Err(value_error(format!("orders: track orders 1 to N with 1 <= N <= {MAX_ORDERS} (got {orders})")));
    }
    if !(rate.is_finite() && rate > 0.0) {
        return Err(value_error(format!("rate: must be a positive number (got {rate})")));
    }
    let (signal, speed) = (signal.as_slice()?, speed.as_slice()?);
    if signal.len() != speed.len() {
        return Err(value_error(format!("speed: {} samples, signal: {}", speed.len(), signal.len())));
    }
    let time: Vec<f64> = (0..signal.len()).map(|k| k as f64 / rate).collect();
    let hop = hop.unwrap_or(StftConfig::default().hop);
    let stft = StftConfig { window_len: window, hop, ..StftConfig::default() };
    let analysis = |e: AnalysisError| value_error(e);
    let tracks: OrderTracks = detached(py, || match method {
        "stft" => {
            stft.validate().map_err(analysis)?;
            let sample_rate = check_signal(&time, signal, &stft).map_err(analysis)?;
            let main_lobe = stft.window.main_lobe_bins() * sample_rate / stft.window_len as f64;
            let bandwidth = band(bandwidth_hz, bandwidth_percent, 5.0, main_lobe);
            let config = OrderConfig { stft: stft.clone(), orders, bandwidth, remove_mean: true };
            order_tracks(&time, signal, speed, &config).map_err(analysis)
        }
        "vkf" => {
            let bandwidth = band(bandwidth_hz, bandwidth_percent, DEFAULT_BAND_HZ, 1.0);
            let config = VkfConfig { bandwidth, ..VkfConfig::default() };
            config.validate().map_err(analysis)?;
            sample_rate_of(&time).map_err(analysis)?;
            vkf_order_tracks(&time, signal, speed, None, orders, hop, &config).map_err(analysis)
        }
        "angle" if bandwidth_hz.is_some() || bandwidth_percent.is_some() => {
            Err(value_error("bandwidth: has no meaning for method \"angle\" (its orders sit on bins)"))
        }
        "angle" => {
            let config = AngleTrackConfig { resampling: AngleResampling::default(), ..AngleTrackConfig::default() };
            angle_order_tracks(&time, signal, speed, None, orders, &config).map_err(analysis)
        }
        other => Err(value_error(format!("method: `{other}` is not stft, vkf or angle"))),
    })?;
    let result = PyDict::new(py);
    result.set_item("time", tracks.time.into_pyarray(py))?;
    result.set_item("rpm", tracks.rpm.into_pyarray(py))?;
    let arrays = |tracks: Vec<Vec<f64>>| -> Vec<Bound<'py, PyArray1<f64>>> {
        tracks.into_iter().map(|track| track.into_pyarray(py)).collect()
    };
    result.set_item("amplitude", arrays(tracks.amp))?;
    result.set_item("phase", arrays(tracks.phase))?;
    Ok(result)
}

/// A row of `parameter_table`: name, the paper's value (an input's default), unit, description
/// and causality ("parameter" or "input").
type ParameterRow = (&'static str, f64, &'static str, &'static str, &'static str);

/// Every row of the parameter table (`brake-corner params`).
#[pyfunction]
fn parameter_table() -> PyResult<Vec<ParameterRow>> {
    let (params, inputs) = params_and_inputs([]).map_err(value_error)?;
    Ok(PARAMETERS
        .iter()
        .map(|row| match row.input_slot() {
            Some(slot) => (row.name, slot.get(&inputs), row.unit, row.doc, "input"),
            None => (row.name, params.get(row.name).unwrap_or(f64::NAN), row.unit, row.doc, "parameter"),
        })
        .collect())
}

fn sweep_error(error: brake_corner::sweep::SweepError) -> PyErr {
    value_error(error)
}

/// A design file (CSV or TOML, `brake-corner sweep`'s formats) as (columns, rows), checked.
#[pyfunction]
fn load_design(path: std::path::PathBuf) -> PyResult<(Vec<String>, Vec<Vec<f64>>)> {
    let design = Design::load(&path).map_err(sweep_error)?;
    Ok((design.columns().to_vec(), design.rows().to_vec()))
}

/// Checks a design as `brake-corner sweep` does before any stop runs (ValueError naming the
/// row and the column) and returns the header of its results.
#[pyfunction]
fn check_design(py: Python<'_>, source: &str, columns: Vec<String>, rows: Vec<Vec<f64>>) -> PyResult<Vec<String>> {
    let design = detached(py, || Design::new(source, columns, rows).map_err(sweep_error))?;
    Ok(results::header(&design))
}

/// One rayon pool per thread count, made once per process: the tasks of one Dask worker share
/// it, so a worker never runs more engine threads than it has.
fn pool(threads: usize) -> PyResult<Arc<rayon::ThreadPool>> {
    static POOLS: Mutex<Vec<(usize, Arc<rayon::ThreadPool>)>> = Mutex::new(Vec::new());
    let mut pools = POOLS.lock().unwrap_or_else(PoisonError::into_inner);
    if let Some((_, pool)) = pools.iter().find(|(n, _)| *n == threads) {
        return Ok(pool.clone());
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start {threads} threads: {e}")))?;
    let pool = Arc::new(pool);
    pools.push((threads, pool.clone()));
    Ok(pool)
}

/// The result lines (`brake-corner sweep`'s, with newlines) of a part of a design: rows
/// `first_row`, `first_row + 1`, … of the whole, run on `threads` threads.
#[pyfunction]
fn run_part(
    py: Python<'_>,
    columns: Vec<String>,
    rows: Vec<Vec<f64>>,
    first_row: usize,
    stop_time: f64,
    threads: usize,
) -> PyResult<Vec<String>> {
    if !(stop_time.is_finite() && stop_time > 0.0) {
        return Err(value_error(format!("stop_time: must be a positive number (got {stop_time})")));
    }
    let pool = pool(threads.max(1))?;
    detached(py, || {
        let design = Design::part("design", columns, rows, first_row).map_err(sweep_error)?;
        let all: Vec<usize> = (0..design.rows().len()).collect();
        Ok(pool.install(|| run_rows(&design, &all, stop_time)))
    })
}

/// `brake-corner fit` on arrays: the measurement (`torque_kind` "T" or "T_norm", `speed_kind`
/// "omega1" or "theta1"), the free list and the settings of the start; FITTED.json's text.
#[pyfunction]
#[pyo3(signature = (time, torque, speed, torque_kind, speed_kind, free, settings, seed, particles, swarm_iterations, polish_iterations))]
#[allow(clippy::too_many_arguments)]
fn fit(
    py: Python<'_>,
    time: PyReadonlyArray1<f64>,
    torque: PyReadonlyArray1<f64>,
    speed: PyReadonlyArray1<f64>,
    torque_kind: &str,
    speed_kind: &str,
    free: Vec<String>,
    settings: Vec<(String, f64)>,
    seed: u64,
    particles: usize,
    swarm_iterations: u64,
    polish_iterations: u64,
) -> PyResult<String> {
    use brake_corner::fit::{self as calibration, FitOptions, FitRecord, Target};
    use brake_corner::rig::{Measurement, Speed, Torque};
    let (base, inputs) = parameters_and_inputs(&settings)?;
    let (time, torque, speed) = (time.as_slice()?, torque.as_slice()?, speed.as_slice()?);
    let torque = match torque_kind {
        "T" => Torque::Absolute(torque),
        "T_norm" => Torque::Normalized(torque),
        other => return Err(value_error(format!("torque_is={other:?}: expected \"T\" or \"T_norm\""))),
    };
    let speed = match speed_kind {
        "omega1" => Speed::Omega(speed),
        "theta1" => Speed::Angle(speed),
        other => return Err(value_error(format!("speed_is={other:?}: expected \"omega1\" or \"theta1\""))),
    };
    let free = calibration::parse_free(&free, &base).map_err(value_error)?;
    let measurement =
        Measurement::from_columns("measurement", time, torque, speed, base.derived().tr).map_err(value_error)?;
    let target = Target::new(measurement, inputs).map_err(value_error)?;
    let base = target.start_params(&base);
    let options = FitOptions { seed, particles, swarm_iterations, polish_iterations };
    detached(py, || {
        let never = std::sync::atomic::AtomicBool::new(false);
        let outcome = calibration::fit(&target, &base, &free, &options, &never, &|_| {}).map_err(value_error)?;
        let record = FitRecord::of_measurement(&target, &outcome, &free).map_err(PyRuntimeError::new_err)?;
        Ok(record.to_json())
    })
}

/// The Sobol indices of a Sobol design's results: `brake-corner sensitivity --json`'s JSON for
/// the results CSV text `results` (`source` names it in messages) and the design file.
#[pyfunction]
#[pyo3(signature = (results, source, design, outputs, bootstrap))]
fn sensitivity(
    py: Python<'_>,
    results: String,
    source: String,
    design: std::path::PathBuf,
    outputs: Option<Vec<String>>,
    bootstrap: usize,
) -> PyResult<String> {
    use brake_corner::sweep::sensitivity::{analyze, load_design, Options};
    detached(py, || {
        let (design, layout) = load_design(&design).map_err(sweep_error)?;
        let options = Options { outputs, bootstrap };
        Ok(analyze(&design, &layout, &results, &source, &options).map_err(value_error)?.to_json())
    })
}

#[pymodule]
fn _native(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add_function(wrap_pyfunction!(simulate, module)?)?;
    module.add_function(wrap_pyfunction!(regimes, module)?)?;
    module.add_function(wrap_pyfunction!(order_tracks_of, module)?)?;
    module.add_function(wrap_pyfunction!(parameter_table, module)?)?;
    module.add_function(wrap_pyfunction!(load_design, module)?)?;
    module.add_function(wrap_pyfunction!(check_design, module)?)?;
    module.add_function(wrap_pyfunction!(run_part, module)?)?;
    module.add_function(wrap_pyfunction!(fit, module)?)?;
    module.add_function(wrap_pyfunction!(sensitivity, module)?)?;
    module.add("OUTPUT_NAMES", OUTPUT_NAMES.to_vec())?;
    Ok(())
}
