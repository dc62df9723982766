//! Command-line options.

use std::path::PathBuf;

use crate::app::DEFAULT_RTF;
use crate::tracker::TrackerWindow;

pub const USAGE: &str = "usage: brake-tui [--fmu PATH] [--engine] [--rtf X] [--window N] [--hop N] [--band HZ]
                 [--bench FRAMES [--bench-size WxH]]
  --fmu PATH     the FMU to open (default target/fmu/BrakeCorner.fmu)
  --engine       step the engine in-process instead of an FMU
  --rtf X        real-time factor to start with (default 0.75: the 20 s stop in about 27 s)
  --window N     order-tracker window [samples] (default 2048 = 1 s at 2048 Hz)
  --hop N        samples between tracker frames (default 64)
  --band HZ      band per order [Hz] (default 5)
  --bench N      headless: N frames into a test backend at 20x real time; prints fps and CPU time";

pub const DEFAULT_FMU: &str = "target/fmu/BrakeCorner.fmu";
/// The real-time factor the benchmark steps at (the acceptance target).
pub const BENCH_RTF: f64 = 20.0;

#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    pub fmu: PathBuf,
    pub engine: bool,
    pub rtf: f64,
    pub window: TrackerWindow,
    pub bench: Option<u64>,
    pub bench_size: (u16, u16),
}

impl Default for Options {
    fn default() -> Self {
        Options {
            fmu: PathBuf::from(DEFAULT_FMU),
            engine: false,
            rtf: DEFAULT_RTF,
            window: TrackerWindow::default(),
            bench: None,
            bench_size: (160, 48),
        }
    }
}

fn number<T: std::str::FromStr>(flag: &str, value: Option<String>) -> Result<T, String> {
    let value = value.ok_or_else(|| format!("{flag} needs a value"))?;
    value.parse().map_err(|_| format!("{flag}: `{value}` is not a valid number"))
}

impl Options {
    /// Parses the arguments after the program name; `Ok(None)` asks for the usage text.
    pub fn parse(args: impl IntoIterator<Item = String>) -> Result<Option<Options>, String> {
        let mut options = Options::default();
        let mut args = args.into_iter();
        while let Some(flag) = args.next() {
            match flag.as_str() {
                "--fmu" => options.fmu = args.next().ok_or("--fmu needs a path")?.into(),
                "--engine" => options.engine = true,
                "--rtf" => options.rtf = number(&flag, args.next())?,
                "--window" => options.window.length = number(&flag, args.next())?,
                "--hop" => options.window.hop = number(&flag, args.next())?,
                "--band" => options.window.band_hz = number(&flag, args.next())?,
                "--bench" => options.bench = Some(number(&flag, args.next())?),
                "--bench-size" => {
                    let value = args.next().ok_or("--bench-size needs WxH")?;
                    let (w, h) = value.split_once('x').ok_or_else(|| format!("--bench-size: `{value}` is not WxH"))?;
                    options.bench_size = (number("--bench-size", Some(w.into()))?, number("--bench-size", Some(h.into()))?);
                }
                "-h" | "--help" => return Ok(None),
                other => return Err(format!("unknown argument `{other}`")),
            }
        }
        if !(options.rtf.is_finite() && options.rtf > 0.0) {
            return Err(format!("--rtf must be a positive number (got {})", options.rtf));
        }
        Ok(Some(options))
    }
}
