//! `brake-corner simulate`: one stop, sampled, with its regime table.

use std::path::PathBuf;
use std::time::Instant;

use brake_corner::model::{params_and_inputs, Inputs, Params, Settings, PARAMETERS};
use brake_corner::paper::{PaperColumn, PaperComparison};
use brake_corner::record::{record, record_for_regimes, Recording, StopAt};
use brake_corner::sim::RegimeSignals;
use brake_corner::sim::{Simulation, SolverOptions};

use crate::cli;

/// Run the paper's stop and print its regime table (docs/model.md §6a)
///
/// The stop runs to the rotor's standstill unless --stop-time is given; --csv writes
/// `time,<every output>` at --rate samples per second.
#[derive(clap::Args)]
pub struct Args {
    /// Set a parameter (any name of `brake-corner params`) or an input (p_r, T_ext)
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = setting)]
    sets: Vec<Setting>,
    /// Parameters from a JSON file (FITTED.json or a flat object of names); a --set wins over it
    #[arg(long = "params", value_name = "FILE")]
    params: Option<PathBuf>,
    /// Stop at this time [s] instead of at the rotor's standstill
    #[arg(long, value_name = "S", value_parser = cli::positive, allow_negative_numbers = true)]
    stop_time: Option<f64>,
    /// Samples per second of the CSV and of the regime table
    #[arg(long, value_name = "HZ", default_value_t = 2048.0, value_parser = cli::positive, allow_negative_numbers = true)]
    rate: f64,
    /// The solver's relative tolerance
    #[arg(long, value_name = "R", value_parser = cli::finite, allow_negative_numbers = true)]
    rtol: Option<f64>,
    /// Write the samples to this CSV file
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Print a JSON summary instead of the text
    #[arg(long)]
    json: bool,
}

/// One `--set NAME=VALUE`.
#[derive(Clone, Debug)]
pub(crate) struct Setting {
    pub name: String,
    pub value: f64,
}

pub(crate) fn setting(text: &str) -> Result<Setting, String> {
    let (name, value) = text.split_once('=').ok_or("expected NAME=VALUE")?;
    Ok(Setting { name: name.to_string(), value: cli::finite(value)? })
}

/// Parameters and inputs from a `--params FILE` (each of its names as a `--set`) and then the
/// `--set NAME=VALUE` pairs (a `--set` after the file wins), through the library's one
/// settings constructor.
pub(crate) fn apply_settings(file: Option<&std::path::Path>, sets: &[Setting]) -> Result<(Params, Inputs), String> {
    let mut settings = Settings::paper();
    if let Some(path) = file {
        for (name, value) in brake_corner::params_file::read(path).map_err(|e| format!("--params {e}"))? {
            settings.set(&name, value).map_err(|e| format!("--params {}: {e}", path.display()))?;
        }
    }
    for Setting { name, value } in sets {
        settings.set(name, *value).map_err(|e| format!("--set: {e} (see `brake-corner params`)"))?;
    }
    Ok(settings.into_parts())
}

pub fn run(args: &Args) -> Result<(), String> {
    let (params, inputs) = apply_settings(args.params.as_deref(), &args.sets)?;
    let rate = args.rate;
    let stop = match args.stop_time {
        Some(t) => StopAt::Time(t),
        None => StopAt::Standstill { max_time: 120.0 },
    };
    let mut options = SolverOptions::default();
    if let Some(rtol) = args.rtol {
        options.rtol = rtol;
    }
    let started = Instant::now();
    let mut sim: Simulation = Simulation::with_inputs(params, inputs, options).map_err(|e| e.to_string())?;
    // Without a CSV only the regime table's four signals are sampled: the same table and counts.
    let (summary, table) = match &args.csv {
        Some(path) => {
            let recording = record(&mut sim, rate, stop).map_err(|e| e.to_string())?;
            let summary = Summary::of(&recording, started)?;
            recording.write_csv(path).map_err(|e| e.to_string())?;
            summary
        }
        None => Summary::of(&record_for_regimes(&mut sim, rate, stop).map_err(|e| e.to_string())?, started)?,
    };
    let wall = summary.wall;
    if args.json {
        let json = serde_json::json!({
            "standstill_time": summary.standstill_time,
            "contact_switches": summary.contact_switches,
            "samples": summary.samples,
            "rate": rate,
            "steps": summary.steps,
            "rhs_evals": summary.rhs_evals,
            "wall_s": wall,
            "table": table,
        });
        crate::outln!("{}", serde_json::to_string_pretty(&json).map_err(|e| e.to_string())?);
    } else {
        let p = sim.params();
        crate::outln!(
            "BrakeCorner stop: {}, Ω0 = {:.0} rev/min, b = {:.3}°, p_r = {} Pa",
            p.clearance.label(),
            brake_corner::model::rad_s_to_rpm(p.omega0),
            p.b.to_degrees(),
            inputs.p_r
        );
        match summary.standstill_time {
            Some(t) => {
                crate::outln!("rotor standstill at t = {t:.6} s after {} contact switches", summary.contact_switches)
            }
            None => crate::outln!(
                "no standstill up to t = {:.3} s ({} contact switches)",
                summary.end_time,
                summary.contact_switches
            ),
        }
        crate::outln!("{} samples at {rate} Hz, {} steps, {:.1} ms\n", summary.samples, summary.steps, wall * 1e3);
        crate::cli::emit(&table.to_text_against(PaperColumn::for_model(p.clearance, p.s)));
    }
    Ok(())
}

/// What `simulate` prints of a recorded run, whichever samples it kept.
struct Summary {
    standstill_time: Option<f64>,
    contact_switches: u64,
    samples: usize,
    end_time: f64,
    steps: u64,
    rhs_evals: u64,
    /// Seconds from the start of the run to the end of its recording.
    wall: f64,
}

impl Summary {
    fn of<S: RegimeSignals>(recording: &Recording<S>, started: Instant) -> Result<(Summary, PaperComparison), String> {
        let wall = started.elapsed().as_secs_f64();
        let summary = Summary {
            standstill_time: recording.standstill_time,
            contact_switches: recording.contact_switches,
            samples: recording.samples.len(),
            end_time: recording.end_time(),
            steps: recording.steps,
            rhs_evals: recording.rhs_evals,
            wall,
        };
        Ok((summary, PaperComparison::of(recording.regime_table()?)))
    }
}

/// Every row of the parameter table: name = paper value, unit, description (the inputs last,
/// at their defaults).
pub fn list_params() -> Result<(), String> {
    let (params, inputs) = params_and_inputs([]).map_err(|e| e.to_string())?;
    for row in PARAMETERS {
        let (value, input) = match row.input_slot() {
            Some(slot) => (slot.get(&inputs), " (input)"),
            None => (params.get(row.name).unwrap_or(f64::NAN), ""),
        };
        let unit = if row.unit.is_empty() { String::new() } else { format!(" {}", row.unit) };
        crate::outln!("{} = {value}{unit}{input} — {}", row.name, row.doc);
    }
    Ok(())
}
