//! The headless command line. This version dispatches only `analyze` (issue 4); the lead
//! merges it with the other subcommands.

use std::process::ExitCode;

mod analyze;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("analyze") => analyze::run(&args[1..]),
        _ => Err("usage: brake-corner analyze FILE.csv [options] (see brake-corner analyze --help)".to_string()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("brake-corner: {message}");
            ExitCode::FAILURE
        }
    }
}
