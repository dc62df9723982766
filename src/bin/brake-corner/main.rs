//! `brake-corner`: the headless command line (ARCHITECTURE.md, "Headless command line").

mod analyze;
mod cli;
mod regimes;
mod simulate;

const USAGE: &str = "\
brake-corner — brake-judder model of Sen, Dreyer & Singh (J. Sound Vib. 2012)

usage:
  brake-corner simulate [--set NAME=VALUE]... [--stop-time S] [--rate HZ] [--rtol R] [--csv FILE] [--json]
  brake-corner regimes FILE.csv [--b RAD] [--json]
  brake-corner analyze FILE.csv [--signal T_norm] [--speed omega1] [--orders 5] [--bandwidth 5] [--csv OUT]
                                (see brake-corner analyze --help)
  brake-corner params            list every parameter name with its value

simulate runs the paper's stop (to the rotor's standstill unless --stop-time is given),
writes `time,<every output>` at HZ samples per second (default 2048) to FILE and prints the
regime table of SPEC.md §6a. NAME is any parameter of `brake-corner params` or an input
(p_r, T_ext).";

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("simulate") => simulate::run(&args[1..]),
        Some("regimes") => regimes::run(&args[1..]),
        Some("analyze") => analyze::run(&args[1..]),
        Some("params") => simulate::list_params(),
        Some("-h") | Some("--help") | Some("help") => {
            println!("{USAGE}");
            Ok(())
        }
        Some(other) => Err(format!("unknown command `{other}`\n\n{USAGE}")),
        None => Err(USAGE.to_string()),
    };
    if let Err(message) = result {
        eprintln!("brake-corner: {message}");
        std::process::exit(2);
    }
}
