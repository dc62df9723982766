//! `brake-corner regimes FILE.csv`: the regime table of any recorded stop.

pub fn run(_args: &[String]) -> Result<(), String> {
    Err("regimes: waiting for the CSV reader (analysis::signals)".into())
}
