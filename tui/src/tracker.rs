//! The live order tracker, as the dashboard needs it: samples in, a frame of order
//! amplitudes out now and then. The STFT itself lives in `brake_corner::analysis::orders`.

/// One frame of order amplitudes.
#[derive(Clone, Debug, PartialEq)]
pub struct OrderFrame {
    /// Time of the frame's centre [s].
    pub time: f64,
    /// Rotor speed averaged over the frame [rev/min].
    pub rpm: f64,
    /// `amplitude[n-1]`: order n in the signal's units (NaN where it cannot be resolved).
    pub amplitude: Vec<f64>,
}

pub trait OrderTracker {
    /// Adds one sample: time [s], signal, rotor speed [rad/s]. Returns the frame it completes.
    fn push(&mut self, time: f64, signal: f64, speed: f64) -> Option<OrderFrame>;
    /// How far a frame lags the newest sample [s].
    fn lag_seconds(&self) -> f64;
}

/// The window the dashboard tracks orders with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackerWindow {
    /// Window length [samples].
    pub length: usize,
    /// Samples between frames.
    pub hop: usize,
    /// Constant band per order [Hz].
    pub band_hz: f64,
}

impl Default for TrackerWindow {
    /// 2048 points (1 s at 2048 Hz), hop 64, 5 Hz band: see the README for why.
    fn default() -> Self {
        TrackerWindow { length: 2048, hop: 64, band_hz: 5.0 }
    }
}

/// Number of orders shown.
pub const ORDERS: usize = 5;

/// A tracker that never completes a frame (placeholder until the streaming tracker of
/// `brake_corner::analysis::orders` is on main).
pub struct NoTracker;

impl OrderTracker for NoTracker {
    fn push(&mut self, _time: f64, _signal: f64, _speed: f64) -> Option<OrderFrame> {
        None
    }
    fn lag_seconds(&self) -> f64 {
        0.0
    }
}

/// The live tracker for a stream sampled at `sample_rate` [Hz].
pub fn live_tracker(_window: &TrackerWindow, _sample_rate: f64) -> Result<Box<dyn OrderTracker>, String> {
    Ok(Box::new(NoTracker))
}
