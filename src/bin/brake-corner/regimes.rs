//! `brake-corner regimes FILE.csv`: the regime table of any recorded stop (from fmpy, a rig,
//! or `simulate`), computed exactly as `simulate` computes its own.

use std::path::Path;

use brake_corner::analysis::regimes::regime_table;
use brake_corner::analysis::signals::Table;
use brake_corner::model::Params;

use crate::cli;

pub fn run(args: &[String]) -> Result<(), String> {
    let parsed = cli::parse(args, &["--b"], &["--json"])?;
    let [path] = parsed.positional.as_slice() else {
        return Err("regimes: expected one CSV file (columns time, T_norm, omega1, delta)".into());
    };
    let b = match parsed.number("--b")? {
        Some(b) if b < 0.0 => return Err(format!("--b: the clearance must be >= 0 (got {b})")),
        Some(b) => b,
        None => Params::paper().b,
    };
    let table = Table::read_csv(Path::new(path)).map_err(|e| e.to_string())?;
    let column = |name: &str| table.column(name).map_err(|e| e.to_string());
    let regimes = regime_table(column("time")?, column("T_norm")?, column("omega1")?, column("delta")?, b)
        .map_err(|e| format!("{path}: {e}"))?;
    if parsed.has("--json") {
        println!("{}", serde_json::to_string_pretty(&regimes).map_err(|e| e.to_string())?);
    } else {
        print!("{}", regimes.to_text());
    }
    Ok(())
}
