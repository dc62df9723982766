//! The live order tracker: samples in, a frame of order amplitudes out now and then. The
//! STFT and the bands live in `brake_corner::analysis::orders`; here is only its window.

use brake_corner::analysis::orders::{Bandwidth, OrderConfig, OrderTracker as StreamingTracker};
use brake_corner::analysis::stft::{StftConfig, Window};

pub use brake_corner::analysis::orders::OrderFrame;
pub use brake_corner::analysis::AnalysisError;

/// Order tracking of a stream as the app uses it (the analysis tracker, or a test double).
pub trait OrderTracker {
    /// Adds one sample: time [s], signal, rotor speed [rad/s]. Returns the frame it completes.
    fn push(&mut self, time: f64, signal: f64, speed: f64) -> Result<Option<OrderFrame>, AnalysisError>;
    /// How far a frame lags the newest sample [s].
    fn lag_seconds(&self) -> f64;
    /// Below this rotor speed [rev/min] the bands of neighbouring orders overlap and the
    /// tracks read sums of orders (at standstill every band sits at 0 Hz).
    fn separated_above_rpm(&self) -> f64 {
        0.0
    }
}

/// The analysis module's streaming tracker with the speed its bands stay apart above.
struct LiveTracker {
    inner: StreamingTracker,
    separated_above_rpm: f64,
}

impl OrderTracker for LiveTracker {
    fn push(&mut self, time: f64, signal: f64, speed: f64) -> Result<Option<OrderFrame>, AnalysisError> {
        self.inner.push(time, signal, speed)
    }
    fn lag_seconds(&self) -> f64 {
        self.inner.lag_seconds()
    }
    fn separated_above_rpm(&self) -> f64 {
        self.separated_above_rpm
    }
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

/// The live tracker for a stream sampled at `sample_rate` [Hz]: Hamming window, orders 1..5,
/// constant band, frame mean removed (as the paper's analysis).
pub fn live_tracker(window: &TrackerWindow, sample_rate: f64) -> Result<Box<dyn OrderTracker>, AnalysisError> {
    let config = OrderConfig {
        stft: StftConfig { window: Window::Hamming, window_len: window.length, hop: window.hop },
        orders: ORDERS,
        bandwidth: Bandwidth::Constant(window.band_hz),
        remove_mean: true,
    };
    let separated_above_rpm = config.separated_above_rpm(sample_rate);
    Ok(Box::new(LiveTracker { inner: StreamingTracker::new(&config, sample_rate)?, separated_above_rpm }))
}
