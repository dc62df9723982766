//! `brake-corner fit`: the model calibrated to a rig measurement, or to the paper's Table 4
//! (docs/model.md §8b). Every input is checked before the first stop runs.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use brake_corner::analysis::signals::Table;
use brake_corner::fit::record::FitRecord;
use brake_corner::fit::tables::TableTarget;
use brake_corner::fit::{clean_table, fit, parse_free, ssv, FitOptions, FitOutcome, FitProgress, Objective, Target};
use brake_corner::paper::PaperComparison;
use brake_corner::rig::Measurement;

use crate::simulate::{apply_settings, setting, Setting};

/// Fit free parameters to a measured stop (order tracks and regime table; docs/model.md §8b)
#[derive(clap::Args)]
pub struct Args {
    /// The measurement: time, T or T_norm, omega1 or theta1 (as `simulate --csv` writes them)
    #[arg(value_name = "MEASURED.csv", required_unless_present = "tables")]
    file: Option<PathBuf>,
    /// Free parameters: NAME or NAME=LO:HI, comma-separated (SI units, b in rad); without
    /// bounds [0.5, 2]× the start value
    #[arg(long = "free", value_name = "LIST", required = true)]
    free: Vec<String>,
    /// Set a parameter or input of the start (any name of `brake-corner params`)
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = setting)]
    sets: Vec<Setting>,
    /// Start from a JSON parameter file (FITTED.json or a flat object); a --set wins
    #[arg(long = "params", value_name = "FILE")]
    params: Option<PathBuf>,
    /// Write FITTED.json here (default: stdout)
    #[arg(long, value_name = "FITTED.json")]
    out: Option<PathBuf>,
    /// Also write the fitted set as an SSP 1.0 parameter-values file (ParameterSet "fitted")
    #[arg(long, value_name = "FITTED.ssv")]
    ssv: Option<PathBuf>,
    /// Write measured-vs-fitted figures, the objective's profiles and a Markdown table here
    #[arg(long, value_name = "DIR")]
    report: Option<PathBuf>,
    /// The seed of the particle swarm
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Fit a published regime table instead of a measurement (data/paper-tables.json's shape)
    #[arg(long, value_name = "FILE", conflicts_with = "file")]
    tables: Option<PathBuf>,
    /// The column of --tables' Table 4 to fit
    #[arg(long, value_name = "NAME", default_value = "measured", requires = "tables")]
    column: String,
    /// Particles of the swarm (default 8 per free parameter, at least 16)
    #[arg(long, value_name = "N", default_value_t = 0)]
    particles: usize,
    /// Iterations of the swarm
    #[arg(long, value_name = "N", default_value_t = FitOptions::default().swarm_iterations)]
    swarm_iterations: u64,
    /// Iterations of the Nelder–Mead polish
    #[arg(long, value_name = "N", default_value_t = FitOptions::default().polish_iterations)]
    polish_iterations: u64,
}

pub fn run(args: &Args) -> Result<(), String> {
    let (base, inputs) = apply_settings(args.params.as_deref(), &args.sets)?;
    let free = parse_free(&args.free, &base).map_err(|e| e.to_string())?;
    let options = FitOptions {
        seed: args.seed,
        particles: args.particles,
        swarm_iterations: args.swarm_iterations,
        polish_iterations: args.polish_iterations,
    };
    // Everything is read and checked here, before the first stop.
    let (objective, base): (Box<dyn Objective>, _) = match (&args.file, &args.tables) {
        (Some(path), _) => {
            let source = path.display().to_string();
            let table = Table::read_csv(path).map_err(|e| e.to_string())?;
            let measurement = Measurement::from_table(&table, &source, base.derived().tr).map_err(|e| e.to_string())?;
            let target = Target::new(measurement, inputs).map_err(|e| e.to_string())?;
            let base = target.start_params(&base);
            (Box::new(target), base)
        }
        (None, Some(tables)) => {
            (Box::new(TableTarget::read(tables, &args.column, inputs).map_err(|e| e.to_string())?), base)
        }
        (None, None) => return Err("give MEASURED.csv or --tables FILE".into()),
    };

    let interrupt = Arc::new(AtomicBool::new(false));
    {
        let interrupt = interrupt.clone();
        // A second Ctrl-C while the last stops finish ends the process at once.
        let _ = ctrlc::set_handler(move || {
            if interrupt.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
        });
    }
    let bar = progress_bar();
    let on_progress = |p: FitProgress| {
        if let Some(bar) = &bar {
            bar.set_length(p.planned.max(p.evaluations) as u64);
            bar.set_position(p.evaluations as u64);
            bar.set_message(format!("{} · best {:.4e}", p.stage, p.best));
        }
    };
    let outcome =
        fit(objective.as_ref(), &base, &free, &options, &interrupt, &on_progress).map_err(|e| e.to_string())?;
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    if outcome.interrupted {
        eprintln!("brake-corner fit: interrupted: writing the best set so far ({} stops)", outcome.evaluations);
    }

    let record = match (&args.file, &args.tables) {
        (Some(_), _) => {
            // The measurement again (cheap), for the record's rows.
            let target = rebuild_target(args, &base, inputs)?;
            FitRecord::of_measurement(&target, &outcome, &free)?
        }
        _ => record_of_table(&outcome, &free, &args.tables, &args.column, inputs)?,
    };
    let json = record.to_json();
    match &args.out {
        Some(path) => std::fs::write(path, json + "\n").map_err(|e| format!("{}: {e}", path.display()))?,
        None => crate::outln!("{json}"),
    }
    if let Some(path) = &args.ssv {
        let text = ssv::ssv(&outcome.params).map_err(|e| e.to_string())?;
        std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    if let Some(dir) = &args.report {
        let target = match &args.file {
            Some(_) => Some(rebuild_target(args, &base, inputs)?),
            None => None,
        };
        crate::fit_report::write(dir, objective.as_ref(), target.as_ref(), &outcome, &free, &record)?;
    }
    Ok(())
}

fn rebuild_target(
    args: &Args,
    base: &brake_corner::model::Params,
    inputs: brake_corner::model::Inputs,
) -> Result<Target, String> {
    let path = args.file.as_ref().ok_or("no measurement")?;
    let table = Table::read_csv(path).map_err(|e| e.to_string())?;
    let measurement =
        Measurement::from_table(&table, &path.display().to_string(), base.derived().tr).map_err(|e| e.to_string())?;
    Target::new(measurement, inputs).map_err(|e| e.to_string())
}

/// FITTED.json of a Table 4 fit: the table's values as the measured column.
fn record_of_table(
    outcome: &FitOutcome,
    free: &[brake_corner::fit::FreeParam],
    tables: &Option<PathBuf>,
    column: &str,
    inputs: brake_corner::model::Inputs,
) -> Result<FitRecord, String> {
    let path = tables.as_ref().ok_or("no --tables")?;
    let target = TableTarget::read(path, column, inputs).map_err(|e| e.to_string())?;
    let clean = PaperComparison::of(clean_table(&outcome.params, inputs, brake_corner::sweep::stop::SAMPLE_RATE)?);
    let rows = clean.paper_regime_rows().unwrap_or_default();
    let mut record = FitRecord::new(outcome, free, &rows, &rows, &rows);
    for (row, value) in record.regimes.iter_mut().zip(&target.values) {
        row.t_norm_pp_measured = *value;
        row.t_norm_pp_fitted = row.t_norm_pp_fitted_clean;
    }
    Ok(record)
}

/// indicatif's bar on a terminal (stderr), none otherwise.
fn progress_bar() -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(1);
    let style =
        indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} stops ({per_sec}) {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
    bar.set_style(style);
    Some(bar)
}
