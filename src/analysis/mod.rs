//! Order-domain analysis of recorded or streamed signals (SPEC.md §6, §6a).

pub mod orders;
pub mod regimes;
pub mod signals;
pub mod stft;
