//! Order-domain analysis of recorded or streamed signals (docs/model.md §6, §6a).

mod error;
pub mod orders;
pub mod regimes;
pub mod signals;
pub mod stft;

pub use error::AnalysisError;
