//! `brake-corner`: the headless command line (docs/architecture.md, "Headless command line").

use clap::{Parser, Subcommand};

mod analyze;
mod cli;
mod fit;
mod fit_report;
mod regimes;
mod report;
mod sensitivity;
mod simulate;
mod sweep;

/// brake-corner — brake-judder model of Sen, Dreyer & Singh (J. Sound Vib. 2012)
#[derive(Parser)]
#[command(name = "brake-corner", version, arg_required_else_help = true)]
// A repeated option takes its last value, as `--rate 100 --rate 200` always did.
#[command(args_override_self = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    Simulate(simulate::Args),
    Regimes(regimes::Args),
    Analyze(analyze::Args),
    /// List every parameter name with its value
    Params,
    Report(report::Args),
    Sweep(sweep::Args),
    Sensitivity(sensitivity::Args),
    Fit(fit::Args),
}

fn main() {
    let result = match Cli::parse().command {
        Command::Simulate(args) => simulate::run(&args),
        Command::Regimes(args) => regimes::run(&args),
        Command::Analyze(args) => analyze::run(&args),
        Command::Params => simulate::list_params(),
        Command::Report(args) => report::run(&args),
        Command::Sweep(args) => sweep::run(&args),
        Command::Sensitivity(args) => sensitivity::run(&args),
        Command::Fit(args) => fit::run(&args),
    };
    // Usage errors exit 2 from clap; a failed run exits 2 as well.
    if let Err(message) = result {
        eprintln!("brake-corner: {message}");
        std::process::exit(2);
    }
}
