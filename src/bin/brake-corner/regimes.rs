//! `brake-corner regimes FILE.csv`: the regime table of any recorded stop (from fmpy, a rig,
//! or `simulate`), computed exactly as `simulate` computes its own — or of the corner FMU's
//! step outputs recorded at the communication points of a co-simulation (docs/model.md §8).

use std::path::PathBuf;

use brake_corner::analysis::contact_from_torque::regime_table_from_torque;
use brake_corner::analysis::regimes::{regime_table, regime_table_of_steps};
use brake_corner::analysis::signals::Table;
use brake_corner::paper::PaperComparison;
use brake_corner::rig::Measurement;

use crate::cli;
use crate::simulate::{apply_settings, setting, Setting};

/// Print the regime table of a recorded stop (docs/model.md §6a)
#[derive(clap::Args)]
pub struct Args {
    /// The recorded stop, with the columns time, T_norm, omega1 and delta; or a rig's record
    /// without delta — time, T_norm or T, omega1 or theta1 — whose contact is read from the
    /// torque; or the step outputs time, T_norm_max, T_norm_min, omega1, impacts_step,
    /// contact_pos_step and free_step (flags as 0/1), read instead whenever T_norm_max is a column
    #[arg(value_name = "FILE.csv")]
    file: PathBuf,
    /// The clearance b [rad] the contact is judged with (default: the parameter set's)
    #[arg(long, value_name = "RAD", value_parser = cli::non_negative, allow_negative_numbers = true)]
    b: Option<f64>,
    /// Set a parameter (b for δ; μ, R, p_nom, piston_radius for Tr when the torque is T)
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = setting)]
    sets: Vec<Setting>,
    /// Parameters from a JSON file (FITTED.json or a flat object of names); a --set wins
    #[arg(long = "params", value_name = "FILE")]
    params: Option<PathBuf>,
    /// Print the table as JSON
    #[arg(long)]
    json: bool,
}

/// The column that makes a file one of step outputs.
const STEP_COLUMN: &str = "T_norm_max";

pub fn run(args: &Args) -> Result<(), String> {
    let (params, _) = apply_settings(args.params.as_deref(), &args.sets)?;
    let b = args.b.unwrap_or(params.b);
    let path = args.file.display();
    let table = Table::read_csv(&args.file).map_err(|e| e.to_string())?;
    let column = |name: &str| table.column(name).map_err(|e| e.to_string());
    let regimes = if table.names().iter().any(|n| n == STEP_COLUMN) {
        let [max, min, impacts, positive, free] =
            ["T_norm_max", "T_norm_min", "impacts_step", "contact_pos_step", "free_step"].map(column);
        regime_table_of_steps(column("time")?, max?, min?, column("omega1")?, impacts?, positive?, free?)
    } else if table.names().iter().any(|n| n == "delta") {
        regime_table(column("time")?, column("T_norm")?, column("omega1")?, column("delta")?, b)
    } else {
        // A rig's record: the contact from the torque (docs/model.md §8b).
        let rig = Measurement::from_table(&table, &path.to_string(), params.derived().tr).map_err(|e| e.to_string())?;
        regime_table_from_torque(&rig.time, &rig.t_norm, &rig.omega1).map(|read| read.table)
    }
    .map(PaperComparison::of)
    .map_err(|e| format!("{path}: {e}"))?;
    if args.json {
        crate::outln!("{}", serde_json::to_string_pretty(&regimes).map_err(|e| e.to_string())?);
    } else {
        crate::cli::emit(&regimes.to_text());
    }
    Ok(())
}
