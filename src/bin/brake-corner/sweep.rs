//! `brake-corner sweep DESIGN --out RESULTS.csv`: every stop of a design, on every core.

use std::io::IsTerminal;
use std::path::PathBuf;

use brake_corner::sweep::{results, run_sweep, Design, SweepOptions};
use indicatif::{ProgressBar, ProgressStyle};

use crate::cli;

/// Run every stop of a design into one results CSV (README, "Sweeps")
///
/// DESIGN is a CSV (a header of parameter and input names of `brake-corner params`, one line
/// of numbers per stop) or a TOML file that generates one: design = "grid", "latin-hypercube",
/// "monte-carlo" or "sobol" (Saltelli's rows, for `brake-corner sensitivity`). Stops run on
/// RAYON_NUM_THREADS threads (default: every core); the rows are written in design order as
/// they complete.
#[derive(clap::Args)]
pub struct Args {
    /// The design (.csv, or .toml)
    #[arg(value_name = "DESIGN")]
    design: PathBuf,
    /// The results CSV
    #[arg(long, value_name = "RESULTS.csv", required_unless_present = "design_only")]
    out: Option<PathBuf>,
    /// Write the design's rows (`row` and the design's columns) to ROWS.csv and run no stop,
    /// for another evaluator
    #[arg(long, value_name = "ROWS.csv", conflicts_with_all = ["out", "resume"])]
    design_only: Option<PathBuf>,
    /// Keep the rows RESULTS.csv already has and run only the missing ones
    #[arg(long)]
    resume: bool,
    /// A stop that has not stood still by this time [s] ends there, with an error that says so
    #[arg(long, value_name = "S", default_value_t = 60.0, value_parser = cli::positive, allow_negative_numbers = true)]
    stop_time: f64,
}

pub fn run(args: &Args) -> Result<(), String> {
    let design = Design::load(&args.design).map_err(|e| e.to_string())?;
    if let Some(rows) = &args.design_only {
        std::fs::write(rows, results::design_csv(&design)).map_err(|e| format!("{}: {e}", rows.display()))?;
        crate::outln!("{} rows of {} in {}", design.rows().len(), args.design.display(), rows.display());
        return Ok(());
    }
    let out = args.out.as_ref().ok_or("--out RESULTS.csv is needed")?;
    let options = SweepOptions { stop_time: args.stop_time, resume: args.resume };
    let bar = progress_bar(design.rows().len() as u64);
    let summary = run_sweep(&design, out, &options, &|progress| {
        bar.set_length(progress.total as u64);
        bar.set_position(progress.written as u64);
        if progress.failed > 0 {
            bar.set_message(format!("{} failed", progress.failed));
        }
    })
    .map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    let kept = match summary.kept {
        0 => String::new(),
        kept => format!(" ({kept} kept from before)"),
    };
    crate::outln!(
        "{} stops in {:.2} s on {} thread{} ({:.1} stops/s), {} with an error; results in {}{kept}",
        summary.ran,
        summary.seconds,
        summary.threads,
        if summary.threads == 1 { "" } else { "s" },
        summary.ran as f64 / summary.seconds.max(1e-9),
        summary.failed,
        out.display()
    );
    Ok(())
}

/// A bar with rate and ETA on a terminal; nothing at all when stderr is a file or a pipe.
fn progress_bar(stops: u64) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let style = ProgressStyle::with_template("{wide_bar} {pos}/{len} stops {per_sec} ETA {eta} {msg}")
        .unwrap_or_else(|_| ProgressStyle::default_bar());
    ProgressBar::new(stops).with_style(style)
}
