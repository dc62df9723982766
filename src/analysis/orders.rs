//! Order tracks from the STFT and the known rotor speed (docs/model.md §6).
//!
//! In every STFT frame (see `stft` for the frame convention) the fundamental is
//! f1 = Ω1/2π with Ω1 the rotor speed averaged over the frame's samples; order n is the energy
//! E in a band centred on n·f1, turned into the amplitude of the sinusoid that would carry it:
//! a·sin(…) windowed by w has one-sided band energy E = a²·N·Σw²/4, so a = √(4E / (N·Σw²)).
//! Its phase is that of the band's complex sum at the frame centre, less n·θ1 there: the
//! phase φ of a·sin(n·θ1 + φ). The frame's mean is removed before windowing, so the large
//! offset of T̄ (≈ 2) does not leak into the low orders at low speed.
//!
//! # Window, band and sweep: what is lost, and the trade-off
//! A band must hold the window's main lobe (4 bins for Hamming: 4·fs/N) plus the order's
//! sweep within the window (n·ḟ1·N/fs). The paper's setting (4096 points, 5 Hz) at 4096 Hz is
//! a 1 s window: on a 60 s run-down from 1050 rev/min order 5 sweeps 1.4 Hz, well inside the
//! band (every order within 0.4 % and 0.02 rad above 480 rev/min, test
//! `known_answer_run_down_4096_hz`). On the paper's own stop, sampled at 2048 Hz, 4096 points are 2 s and order 5 sweeps ≈ 9 Hz within the window:
//! the 5 Hz band then reads order 5 ≈ 3.6 % low with a phase error of ≈ 0.13 rad and order 4
//! ≈ 1.2 % low (the Hamming taper keeps it from being worse); a 2048-point (1 s) window with
//! the same 5 Hz band brings every order back within 0.7 % and 0.03 rad (test
//! `paper_stop_needs_a_one_second_window`). An order-proportional band does not fix it: the
//! sweep of order n is n·ḟ1·T whatever the speed, while n·f1 shrinks as the rotor slows.
//!
//! For streaming (the dashboard), a frame is reported when its last sample arrives and is
//! stamped at its centre: the display lags the newest sample by N/(2·fs) (plus up to one hop
//! between reports), and the frequency resolution is fs/N. Halving N halves the lag and the
//! sweep but doubles the main lobe, so the band must widen to ≈ 4·fs/N + n·ḟ1·N/fs — and stay
//! below the order spacing f1, which limits how slow a speed can still be tracked.

use rustfft::num_complex::Complex;

use super::signal_math::{sum, UniformSampling};
use super::stft::{check_signal, FrameClock, FrameRing, FrameTransform, StftConfig};
use super::AnalysisError;
use crate::model::rad_s_to_rpm;

/// Width of the band that collects an order's energy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bandwidth {
    /// Constant width [Hz] (the paper: 5 Hz).
    Constant(f64),
    /// A percentage of the order's frequency n·f1, but never below `min_hz`.
    PercentOfOrder { percent: f64, min_hz: f64 },
}

impl Bandwidth {
    pub fn width_hz(&self, order_frequency: f64) -> f64 {
        match *self {
            Bandwidth::Constant(width) => width,
            Bandwidth::PercentOfOrder { percent, min_hz } => (percent / 100.0 * order_frequency).max(min_hz),
        }
    }
}

/// Order-track settings; the default is the paper's (docs/model.md §6).
#[derive(Debug, Clone, PartialEq)]
pub struct OrderConfig {
    pub stft: StftConfig,
    /// Orders 1..=orders are tracked.
    pub orders: usize,
    pub bandwidth: Bandwidth,
    /// Remove each frame's mean before windowing (keeps the offset out of the low orders).
    pub remove_mean: bool,
}

impl Default for OrderConfig {
    fn default() -> Self {
        OrderConfig { stft: StftConfig::default(), orders: 5, bandwidth: Bandwidth::Constant(5.0), remove_mean: true }
    }
}

impl OrderConfig {
    /// The speed [rev/min] above which no band reaches the main lobe of a neighbouring order
    /// (half band + half main lobe ≤ f1, the order spacing; the sweep within the window is
    /// ignored). Below it the tracks read sums of orders.
    pub fn separated_above_rpm(&self, sample_rate: f64) -> f64 {
        let half_lobe = 0.5 * self.stft.window.main_lobe_bins() * sample_rate / self.stft.window_len as f64;
        let min_f1 = match self.bandwidth {
            Bandwidth::Constant(width) => 0.5 * width + half_lobe,
            Bandwidth::PercentOfOrder { percent, min_hz } => {
                // The top order's half band is percent/100 · N/2 of f1.
                let spare = 1.0 - 0.5 * percent / 100.0 * self.orders as f64;
                if spare <= 0.0 {
                    return f64::INFINITY;
                }
                (half_lobe / spare).max(0.5 * min_hz + half_lobe)
            }
        };
        60.0 * min_f1
    }

    pub fn validate(&self) -> Result<(), AnalysisError> {
        self.stft.validate()?;
        if self.orders == 0 {
            return Err(AnalysisError::BadConfig("no orders to track (orders = 0)".into()));
        }
        let positive = |x: f64| x.is_finite() && x > 0.0;
        let ok = match self.bandwidth {
            Bandwidth::Constant(width) => positive(width),
            Bandwidth::PercentOfOrder { percent, min_hz } => positive(percent) && min_hz.is_finite() && min_hz >= 0.0,
        };
        if !ok {
            return Err(AnalysisError::BadConfig(format!("bandwidth {:?} must be positive", self.bandwidth)));
        }
        Ok(())
    }
}

/// One completed frame of the order tracker.
#[derive(Debug, Clone, PartialEq)]
pub struct OrderFrame {
    /// Time of the frame's centre sample [s].
    pub time: f64,
    /// Rotor speed averaged over the frame [rev/min].
    pub rpm: f64,
    /// `amplitude[n-1]`: order n in the signal's units (NaN if no bin lies in its band).
    pub amplitude: Vec<f64>,
    /// `phase[n-1]`: phase of order n against sin(n·θ1) at the frame centre [rad], in (−π, π].
    pub phase: Vec<f64>,
}

/// Order tracking of a stream, sample by sample, in bounded memory (four rings of one
/// window: signal, speed, angle, time).
///
/// ```
/// use brake_corner::analysis::orders::{OrderConfig, OrderTracker};
/// use brake_corner::analysis::stft::StftConfig;
/// // A dashboard at 2048 Hz: 1 s window, a frame every 1/32 s, stamped 0.5 s behind.
/// let stft = StftConfig { window_len: 2048, hop: 64, ..StftConfig::default() };
/// let mut tracker = OrderTracker::new(&OrderConfig { stft, ..OrderConfig::default() }, 2048.0)?;
/// let mut last = None;
/// for i in 0..4096 {
///     let t = i as f64 / 2048.0;
///     // 100 rad/s, order 2 of amplitude 0.5
///     last = tracker.push(t, 2.0 + 0.5 * (200.0 * t).sin(), 100.0)?.or(last);
/// }
/// let frame = last.unwrap();
/// // Order 1 reads only order 2's leakage through the window's side lobes (≈ 0.4 %).
/// assert!((frame.amplitude[1] - 0.5).abs() < 1e-3 && frame.amplitude[0] < 5e-3);
/// assert_eq!(tracker.lag_seconds(), 0.5);
/// # Ok::<(), brake_corner::analysis::AnalysisError>(())
/// ```
pub struct OrderTracker {
    config: OrderConfig,
    sample_rate: f64,
    transform: FrameTransform,
    clock: FrameClock,
    sampling: UniformSampling,
    signal: FrameRing,
    speed: FrameRing,
    angle: FrameRing,
    time: FrameRing,
    integrated: Option<Integrated>,
}

/// State of the rotor-angle integration (trapezoidal rule, θ1 = 0 at the first sample).
#[derive(Debug, Clone, Copy)]
struct Integrated {
    time: f64,
    speed: f64,
    angle: f64,
}

impl OrderTracker {
    /// A tracker for a stream sampled at `sample_rate` [Hz].
    pub fn new(config: &OrderConfig, sample_rate: f64) -> Result<OrderTracker, AnalysisError> {
        config.validate()?;
        if !(sample_rate.is_finite() && sample_rate > 0.0) {
            return Err(AnalysisError::BadConfig(format!("sample rate {sample_rate} Hz")));
        }
        let n = config.stft.window_len;
        Ok(OrderTracker {
            config: config.clone(),
            sample_rate,
            transform: FrameTransform::new(&config.stft)?,
            clock: FrameClock::new(&config.stft),
            sampling: UniformSampling::new(sample_rate),
            signal: FrameRing::new(n),
            speed: FrameRing::new(n),
            angle: FrameRing::new(n),
            time: FrameRing::new(n),
            integrated: None,
        })
    }

    /// Adds one sample (time [s], signal, rotor speed [rad/s]); the rotor angle is the
    /// integral of the speed from 0 at the first sample. Returns the frame it completes.
    pub fn push(&mut self, time: f64, signal: f64, speed: f64) -> Result<Option<OrderFrame>, AnalysisError> {
        let angle = match self.integrated {
            None => 0.0,
            Some(last) => last.angle + 0.5 * (last.speed + speed) * (time - last.time),
        };
        self.push_with_angle(time, signal, speed, angle)
    }

    /// Adds one sample with the rotor angle θ1 [rad] measured (e.g. an encoder or the FMU's
    /// `theta1`) instead of integrated.
    pub fn push_with_angle(
        &mut self,
        time: f64,
        signal: f64,
        speed: f64,
        angle: f64,
    ) -> Result<Option<OrderFrame>, AnalysisError> {
        let index = self.clock.pushed();
        self.sampling.check(index, time)?;
        for (what, value) in [("signal", signal), ("speed", speed), ("angle", angle)] {
            if !value.is_finite() {
                return Err(AnalysisError::NonFinite { what, index });
            }
        }
        self.integrated = Some(Integrated { time, speed, angle });
        self.signal.push(signal);
        self.speed.push(speed);
        self.angle.push(angle);
        self.time.push(time);
        if !self.clock.tick() {
            return Ok(None);
        }
        self.measure().map(Some)
    }

    fn measure(&mut self) -> Result<OrderFrame, AnalysisError> {
        let n = self.config.stft.window_len;
        let mid = self.config.stft.centre_offset();
        let mean_speed = sum(self.speed.window()) / n as f64;
        let bands = BandGeometry {
            fundamental: mean_speed / (2.0 * std::f64::consts::PI),
            bin_hz: self.sample_rate / n as f64,
            energy_to_amplitude: 4.0 / (n as f64 * self.transform.window_energy()),
        };
        let centre_angle = self.angle.window()[mid];
        let spectrum = self.transform.transform(self.signal.window(), self.config.remove_mean)?;
        let (amplitude, phase) = (1..=self.config.orders)
            .map(|order| bands.measure(spectrum, order, &self.config.bandwidth, centre_angle))
            .unzip();
        Ok(OrderFrame { time: self.time.window()[mid], rpm: rad_s_to_rpm(mean_speed), amplitude, phase })
    }

    /// How far a frame's time stamp lags the newest sample when it is reported [s].
    pub fn lag_seconds(&self) -> f64 {
        (self.config.stft.window_len - self.config.stft.centre_offset()) as f64 / self.sample_rate
    }

    /// Bin spacing fs/N [Hz].
    pub fn frequency_resolution(&self) -> f64 {
        self.sample_rate / self.config.stft.window_len as f64
    }

    pub fn config(&self) -> &OrderConfig {
        &self.config
    }
}

struct BandGeometry {
    fundamental: f64,
    bin_hz: f64,
    energy_to_amplitude: f64,
}

impl BandGeometry {
    /// Amplitude and phase of `order` from the raw, centre-referenced spectrum.
    fn measure(&self, spectrum: &[Complex<f64>], order: usize, bandwidth: &Bandwidth, centre_angle: f64) -> (f64, f64) {
        let centre = order as f64 * self.fundamental;
        let half = 0.5 * bandwidth.width_hz(centre);
        let first = ((centre - half) / self.bin_hz).ceil().max(0.0) as usize;
        let last = ((centre + half) / self.bin_hz).floor();
        if last < first as f64 || first >= spectrum.len() {
            return (f64::NAN, f64::NAN);
        }
        let band = &spectrum[first..=(last as usize).min(spectrum.len() - 1)];
        let energy: f64 = band.iter().map(Complex::norm_sqr).sum();
        let sum: Complex<f64> = band.iter().sum();
        // a·sin(ψ + 2πf·t) has the bin value a/(2i)·e^{iψ}·W (W > 0 on the main lobe), so
        // ψ = arg + π/2; the order's own phase is ψ − n·θ1 at the centre.
        let phase = wrap_phase(sum.arg() + std::f64::consts::FRAC_PI_2 - order as f64 * centre_angle);
        ((energy * self.energy_to_amplitude).sqrt(), phase)
    }
}

/// The angle in (−π, π].
pub fn wrap_phase(angle: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let wrapped = angle - two_pi * (angle / two_pi).round();
    if wrapped <= -std::f64::consts::PI {
        wrapped + two_pi
    } else {
        wrapped
    }
}

/// Order tracks of a recorded signal: one entry per STFT frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct OrderTracks {
    /// Frame centre times [s].
    pub time: Vec<f64>,
    /// Frame-averaged rotor speed [rev/min].
    pub rpm: Vec<f64>,
    /// `amp[n-1][frame]`: the track of order n (signal units).
    pub amp: Vec<Vec<f64>>,
    /// `phase[n-1][frame]`: phase of order n against sin(n·θ1) [rad].
    pub phase: Vec<Vec<f64>>,
}

impl OrderTracks {
    fn with_orders(orders: usize) -> OrderTracks {
        OrderTracks { amp: vec![Vec::new(); orders], phase: vec![Vec::new(); orders], ..Default::default() }
    }

    fn add(&mut self, frame: OrderFrame) {
        self.time.push(frame.time);
        self.rpm.push(frame.rpm);
        for (track, value) in self.amp.iter_mut().zip(frame.amplitude) {
            track.push(value);
        }
        for (track, value) in self.phase.iter_mut().zip(frame.phase) {
            track.push(value);
        }
    }

    pub fn orders(&self) -> usize {
        self.amp.len()
    }

    /// The track of order n (1-based), if tracked.
    pub fn order(&self, n: usize) -> Option<&[f64]> {
        n.checked_sub(1).and_then(|i| self.amp.get(i)).map(Vec::as_slice)
    }

    /// Speed [rev/min] and amplitude of order n's largest value at speeds of at least
    /// `min_rpm`. Below the speed where f1 equals the band width the bands of neighbouring
    /// orders overlap and every track reads their sum, so leave that out (see
    /// [`OrderConfig::separated_above_rpm`]).
    pub fn peak(&self, n: usize, min_rpm: f64) -> Option<(f64, f64)> {
        let track = self.order(n)?;
        track
            .iter()
            .enumerate()
            .filter(|(i, a)| a.is_finite() && self.rpm[*i] >= min_rpm)
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(i, a)| (self.rpm[i], *a))
    }

    /// Order amplitudes at speed `rpm` (Table 2), interpolated linearly in speed between the
    /// first two consecutive frames that bracket it; `None` if the run never passes it.
    pub fn amplitudes_at(&self, rpm: f64) -> Option<Vec<f64>> {
        let i = self.rpm.windows(2).position(|pair| (pair[0] - rpm) * (pair[1] - rpm) <= 0.0)?;
        let (r0, r1) = (self.rpm[i], self.rpm[i + 1]);
        let weight = if r1 == r0 { 0.0 } else { (rpm - r0) / (r1 - r0) };
        Some(self.amp.iter().map(|track| track[i] + weight * (track[i + 1] - track[i])).collect())
    }
}

/// Order tracks of `signal` sampled at `time` (uniform), with the rotor speed `speed` [rad/s]
/// at the same samples; the rotor angle is integrated from the speed (0 at the first sample).
pub fn order_tracks(
    time: &[f64],
    signal: &[f64],
    speed: &[f64],
    config: &OrderConfig,
) -> Result<OrderTracks, AnalysisError> {
    tracks_of(time, signal, speed, None, config)
}

/// As [`order_tracks`], with the rotor angle θ1 [rad] given (for phases against a measured angle).
pub fn order_tracks_with_angle(
    time: &[f64],
    signal: &[f64],
    speed: &[f64],
    angle: &[f64],
    config: &OrderConfig,
) -> Result<OrderTracks, AnalysisError> {
    tracks_of(time, signal, speed, Some(angle), config)
}

fn tracks_of(
    time: &[f64],
    signal: &[f64],
    speed: &[f64],
    angle: Option<&[f64]>,
    config: &OrderConfig,
) -> Result<OrderTracks, AnalysisError> {
    let sample_rate = check_signal(time, signal, &config.stft)?;
    for (what, column) in [("speed", Some(speed)), ("angle", angle)] {
        if let Some(column) = column.filter(|c| c.len() != time.len()) {
            return Err(AnalysisError::LengthMismatch { what, expected: time.len(), found: column.len() });
        }
    }
    let mut tracker = OrderTracker::new(config, sample_rate)?;
    let mut tracks = OrderTracks::with_orders(config.orders);
    for i in 0..time.len() {
        let frame = match angle {
            Some(angle) => tracker.push_with_angle(time[i], signal[i], speed[i], angle[i])?,
            None => tracker.push(time[i], signal[i], speed[i])?,
        };
        if let Some(frame) = frame {
            tracks.add(frame);
        }
    }
    Ok(tracks)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_phase_lands_in_the_half_open_interval() {
        let pi = std::f64::consts::PI;
        assert!((wrap_phase(3.0 * pi) - pi).abs() < 1e-12);
        assert!((wrap_phase(-pi) - pi).abs() < 1e-12);
        assert!((wrap_phase(0.5 + 4.0 * pi) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn interpolates_between_bracketing_frames() {
        let tracks = OrderTracks {
            time: vec![0.0, 1.0, 2.0],
            rpm: vec![1000.0, 950.0, 900.0],
            amp: vec![vec![1.0, 2.0, 4.0]],
            phase: vec![vec![0.0; 3]],
        };
        assert_eq!(tracks.amplitudes_at(975.0), Some(vec![1.5]));
        assert!((tracks.amplitudes_at(910.0).unwrap()[0] - 3.6).abs() < 1e-12);
        assert_eq!(tracks.amplitudes_at(1100.0), None);
        assert_eq!(tracks.peak(1, 0.0), Some((900.0, 4.0)));
        assert_eq!(tracks.peak(1, 920.0), Some((950.0, 2.0)));
        assert_eq!(tracks.peak(2, 0.0), None);
    }
}
