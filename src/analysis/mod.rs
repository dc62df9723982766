//! Order-domain analysis of recorded or streamed signals (docs/model.md §6, §6a).

pub mod angle_domain;
mod banded;
pub mod contact_from_torque;
mod error;
pub mod live_orders;
pub mod orders;
pub mod regimes;
pub mod signal_math;
pub mod signals;
pub mod stft;
pub mod vold_kalman;

pub use error::AnalysisError;
