//! Parameter sweeps: many stops from one design, on every core, into one results CSV.
//!
//! A [`Design`] is a table of stops: one row per stop, one column per parameter of
//! [`Params::names`](crate::model::Params::names) or input (`p_r`, `T_ext`). It is read from a
//! CSV file or generated from a TOML file ([`generate`]: a full grid, a Latin hypercube or
//! Monte Carlo with a seed). Every row is checked before the first stop runs; then
//! [`run_sweep`] runs each stop to the rotor's standstill (capped at a stop time) on rayon's
//! pool and writes one result line per stop, in design order, as soon as the rows before it are
//! written ([`results`] has the columns). Nothing of a stop's time series outlives the stop, so
//! memory does not grow with the number of stops, and a killed sweep loses no written row:
//! `resume` keeps them and runs the rest.
//!
//! ```
//! use brake_corner::sweep::{run_sweep, Design, SweepOptions};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let toml = "design = \"grid\"\n[parameters]\nOmega0 = 20.0\np_r = [6e5, 9e5]\n";
//! let design = Design::from_toml(toml, "quick.toml")?;
//! let out = std::env::temp_dir().join(format!("sweep-doc-{}.csv", std::process::id()));
//! let summary = run_sweep(&design, &out, &SweepOptions::default(), &|_| {})?;
//! assert_eq!((summary.ran, summary.failed), (2, 0));
//! let text = std::fs::read_to_string(&out)?;
//! assert!(text.starts_with("row,Omega0,p_r,error,standstill_time,"));
//! # std::fs::remove_file(&out)?;
//! # Ok(())
//! # }
//! ```

pub mod design;
pub mod generate;
pub mod results;
mod runner;
pub mod sensitivity;
pub mod sobol;
pub mod stop;

pub use design::Design;
pub use runner::{run_rows, run_sweep, Progress, SweepOptions, SweepSummary};

use std::fmt;

/// Why a sweep did not run (a stop that fails is a result row, not one of these).
#[derive(Debug, Clone, PartialEq)]
pub enum SweepError {
    /// The design file: unreadable, malformed, or a row that cannot be a stop. The message
    /// names the file and, where it applies, the row and the column.
    Design(String),
    /// The results file could not be read, written or resumed.
    Results(String),
    /// A sweep option out of range.
    Options(String),
}

impl fmt::Display for SweepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SweepError::Design(message) | SweepError::Results(message) | SweepError::Options(message) => {
                f.write_str(message)
            }
        }
    }
}

impl std::error::Error for SweepError {}
