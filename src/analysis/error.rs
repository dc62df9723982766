//! The one error type of the analysis functions.

/// Errors of the analysis functions (configuration and input signals).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    #[error("bad analysis setting: {0}")]
    BadConfig(String),
    #[error("{what} has {found} samples, expected {expected}")]
    LengthMismatch { what: &'static str, expected: usize, found: usize },
    #[error("{samples} samples are fewer than one window of {window}")]
    TooShort { samples: usize, window: usize },
    #[error("sample {index}: {what} is not a finite number")]
    NonFinite { what: &'static str, index: usize },
    #[error("sample {index}: time {value} does not increase (previous {previous})")]
    NotIncreasing { index: usize, previous: f64, value: f64 },
    #[error("sample {index}: time step {step} s differs from the uniform {expected} s by more than 1 %")]
    NonUniform { index: usize, step: f64, expected: f64 },
    #[error("FFT failed: {0}")]
    Fft(String),
    /// The regime table's columns (their lengths) are not equally long or shorter than 2.
    #[error(
        "regime table needs equally long columns of at least 2 samples (time {time}, T_norm {t_norm}, omega1 {omega1}, delta {delta})"
    )]
    RegimeColumns { time: usize, t_norm: usize, omega1: usize, delta: usize },
    #[error("time is not increasing at sample {index} (t = {value} after {previous})")]
    RegimeTimeNotIncreasing { index: usize, previous: f64, value: f64 },
}

impl AnalysisError {
    /// The sample the error is about, if any (a caller with a file maps it to a line).
    pub fn sample_index(&self) -> Option<usize> {
        match self {
            AnalysisError::NonFinite { index, .. }
            | AnalysisError::NotIncreasing { index, .. }
            | AnalysisError::NonUniform { index, .. }
            | AnalysisError::RegimeTimeNotIncreasing { index, .. } => Some(*index),
            _ => None,
        }
    }
}

/// Callers that still report in strings (the CLI, the report) keep using `?`.
impl From<AnalysisError> for String {
    fn from(e: AnalysisError) -> String {
        e.to_string()
    }
}
