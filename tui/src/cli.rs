//! Command-line options.

use std::path::PathBuf;

use clap::Parser;

use crate::app::DEFAULT_RTF;
use crate::tracker::TrackerWindow;

pub const DEFAULT_FMU: &str = "target/fmu/BrakeCorner.fmu";
/// The real-time factor the benchmark steps at (the acceptance target).
pub const BENCH_RTF: f64 = 20.0;

/// Watch a BrakeCorner stop live in the terminal (or benchmark it headless)
#[derive(Parser, Clone, Debug, PartialEq)]
#[command(name = "brake-tui")]
// A repeated option takes its last value, as it always did.
#[command(args_override_self = true)]
pub struct Options {
    /// The FMU to open
    #[arg(long, value_name = "PATH", default_value = DEFAULT_FMU)]
    pub fmu: PathBuf,
    /// Step the engine in-process instead of an FMU
    #[arg(long)]
    pub engine: bool,
    /// Real-time factor to start with (the 20 s stop in about 27 s at 0.75)
    #[arg(long, value_name = "X", default_value_t = DEFAULT_RTF, value_parser = positive, allow_negative_numbers = true)]
    pub rtf: f64,
    /// Order-tracker window [samples] (2048 = 1 s at 2048 Hz)
    #[arg(long = "window", value_name = "N", default_value_t = TrackerWindow::default().length)]
    pub window_length: usize,
    /// Samples between tracker frames
    #[arg(long, value_name = "N", default_value_t = TrackerWindow::default().hop)]
    pub hop: usize,
    /// Band per order [Hz]
    #[arg(long, value_name = "HZ", default_value_t = TrackerWindow::default().band_hz, allow_negative_numbers = true)]
    pub band: f64,
    /// Headless: N frames into a test backend at 20x real time; prints fps and CPU time
    #[arg(long, value_name = "N")]
    pub bench: Option<u64>,
    /// With --bench: the size of the test backend
    #[arg(long, value_name = "WxH", default_value = "160x48", value_parser = size)]
    pub bench_size: (u16, u16),
}

impl Options {
    /// The order-tracker window the options ask for.
    pub fn window(&self) -> TrackerWindow {
        TrackerWindow { length: self.window_length, hop: self.hop, band_hz: self.band }
    }
}

fn positive(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err("must be a positive number".into()),
    }
}

fn size(text: &str) -> Result<(u16, u16), String> {
    let not_a_size = || format!("`{text}` is not WxH");
    let (w, h) = text.split_once('x').ok_or_else(not_a_size)?;
    Ok((w.parse().map_err(|_| not_a_size())?, h.parse().map_err(|_| not_a_size())?))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &[&str]) -> Result<Options, clap::Error> {
        Options::try_parse_from(std::iter::once("brake-tui").chain(args.iter().copied()))
    }

    #[test]
    fn defaults_are_the_dashboards() {
        let options = parse(&[]).unwrap();
        assert_eq!(options.fmu, PathBuf::from(DEFAULT_FMU));
        assert!(!options.engine);
        assert_eq!(options.rtf, DEFAULT_RTF);
        assert_eq!(options.window(), TrackerWindow::default());
        assert_eq!((options.bench, options.bench_size), (None, (160, 48)));
    }

    #[test]
    fn every_option_is_read_and_the_last_of_a_repeated_one_wins() {
        let options = parse(&[
            "--fmu",
            "x.fmu",
            "--engine",
            "--rtf",
            "2",
            "--rtf",
            "5",
            "--window",
            "1024",
            "--hop",
            "32",
            "--band",
            "2.5",
            "--bench",
            "60",
            "--bench-size",
            "80x24",
        ])
        .unwrap();
        assert_eq!(options.fmu, PathBuf::from("x.fmu"));
        assert!(options.engine);
        assert_eq!(options.rtf, 5.0);
        assert_eq!(options.window(), TrackerWindow { length: 1024, hop: 32, band_hz: 2.5 });
        assert_eq!((options.bench, options.bench_size), (Some(60), (80, 24)));
    }

    #[test]
    fn bad_values_are_usage_errors_that_name_the_option() {
        for (args, needle) in [
            (&["--rtf", "0"][..], "--rtf"),
            (&["--rtf", "-1"], "--rtf"),
            (&["--rtf", "NaN"], "--rtf"),
            (&["--window", "many"], "--window"),
            (&["--bench-size", "80"], "not WxH"),
            (&["--bench-size", "80xy"], "not WxH"),
            (&["--frobnicate"], "--frobnicate"),
        ] {
            let error = parse(args).unwrap_err();
            assert_eq!(error.exit_code(), 2, "{args:?}");
            assert!(error.to_string().contains(needle), "{args:?}: {error}");
        }
    }
}
