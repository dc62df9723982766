//! The live order trackers: samples in, a frame of order amplitudes out now and then. The
//! estimators live in `brake_corner::analysis` (`orders` for the STFT bands, `live_orders` for
//! the low-lag fit); here are only the settings the dashboard gives them.

use brake_corner::analysis::live_orders::{LowLagConfig, LowLagTracker};
use brake_corner::analysis::orders::{Bandwidth, OrderConfig, OrderTracker as StreamingTracker};
use brake_corner::analysis::stft::{StftConfig, Window};

pub use brake_corner::analysis::orders::OrderFrame;
pub use brake_corner::analysis::AnalysisError;

/// Order tracking of a stream as the app uses it (the analysis trackers, or a test double).
pub trait OrderTracker {
    /// Adds one sample: time [s], signal, rotor speed [rad/s]. Returns the frame it completes.
    fn push(&mut self, time: f64, signal: f64, speed: f64) -> Result<Option<OrderFrame>, AnalysisError>;
    /// How far a frame lags the newest sample [s].
    fn lag_seconds(&self) -> f64;
    /// Below this rotor speed [rev/min] the tracks are no single order's (the STFT's bands
    /// overlap; the low-lag fit cannot tell neighbouring orders apart in its short memory).
    fn separated_above_rpm(&self) -> f64 {
        0.0
    }
    /// Time to 90 % of a step in amplitude [s], where the tracker says.
    fn rise_seconds(&self) -> Option<f64> {
        None
    }
}

/// The analysis module's streaming STFT tracker with the speed its bands stay apart above.
struct StftTracker {
    inner: StreamingTracker,
    separated_above_rpm: f64,
}

impl OrderTracker for StftTracker {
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

impl OrderTracker for LowLagTracker {
    fn push(&mut self, time: f64, signal: f64, speed: f64) -> Result<Option<OrderFrame>, AnalysisError> {
        LowLagTracker::push(self, time, signal, speed)
    }
    fn lag_seconds(&self) -> f64 {
        LowLagTracker::lag_seconds(self)
    }
    fn separated_above_rpm(&self) -> f64 {
        self.config().separated_above_rpm()
    }
    fn rise_seconds(&self) -> Option<f64> {
        Some(LowLagTracker::rise_seconds(self))
    }
}

/// The window the dashboard's order-track chart is tracked with.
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

/// The STFT tracker of the order-track chart for a stream sampled at `sample_rate` [Hz]:
/// Hamming window, orders 1..5, constant band, frame mean removed (as the paper's analysis).
pub fn stft_tracker(window: &TrackerWindow, sample_rate: f64) -> Result<Box<dyn OrderTracker>, AnalysisError> {
    let config = OrderConfig {
        stft: StftConfig { window: Window::Hamming, window_len: window.length, hop: window.hop },
        orders: ORDERS,
        bandwidth: Bandwidth::Constant(window.band_hz),
        remove_mean: true,
    };
    let separated_above_rpm = config.separated_above_rpm(sample_rate);
    Ok(Box::new(StftTracker { inner: StreamingTracker::new(&config, sample_rate)?, separated_above_rpm }))
}

/// The low-lag tracker of the bars: orders 1..5 and the offset fitted with a memory of time
/// constant `time_constant` [s], a frame every `hop` samples.
pub fn low_lag_tracker(
    time_constant: f64,
    hop: usize,
    sample_rate: f64,
) -> Result<Box<dyn OrderTracker>, AnalysisError> {
    let config = LowLagConfig { orders: ORDERS, time_constant, hop };
    Ok(Box::new(LowLagTracker::new(&config, sample_rate)?))
}
