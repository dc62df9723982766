//! Short-time Fourier transform (docs/model.md §6, Eq 1).
//!
//! Conventions (the same as `scipy.signal.ShortTimeFFT(win, hop, fs, mfft=N)` called with
//! `k_offset = N // 2`, `p0 = 0`, `p1 = frame_count`):
//! - frames lie fully inside the signal: frame k covers samples `k·hop .. k·hop + N`, and
//!   there are `(len − N) / hop + 1` of them;
//! - a frame's time is that of its centre sample `k·hop + N/2` (N/2 rounded down);
//! - the window is periodic (`scipy.signal.get_window(name, N)`, `fftbins=True`);
//! - phases are referenced to the frame centre (scipy's default `phase_shift = 0`): the frame
//!   is rolled by N/2 before the FFT, so a cosine peaking at the centre has phase 0;
//! - the amplitude spectrum is single-sided and in signal units: `2·|X_k| / Σw` (only `|X_k|/Σw`
//!   at DC and, for even N, at Nyquist), so a sinusoid of amplitude a centred on a bin reads a
//!   there (scipy: `fft_mode='onesided2X', scale_to='magnitude'`); dB are re 1.0.

use std::sync::Arc;

use realfft::{RealFftPlanner, RealToComplex};
use rustfft::num_complex::Complex;

use super::signal_math::{sample_rate_of, sum};
use super::AnalysisError;

/// Window shapes, all periodic (DFT-even), as `scipy.signal.get_window` makes them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Window {
    Hamming,
    Hann,
    Rectangular,
}

impl Window {
    pub fn periodic(self, len: usize) -> Vec<f64> {
        let (a0, a1) = match self {
            Window::Hamming => (0.54, 0.46),
            Window::Hann => (0.5, 0.5),
            Window::Rectangular => (1.0, 0.0),
        };
        let step = 2.0 * std::f64::consts::PI / len as f64;
        (0..len).map(|m| a0 - a1 * (step * m as f64).cos()).collect()
    }

    /// Full width of the main lobe in bins: an order band narrower than this (plus the
    /// order's sweep within the window) loses part of the order's energy.
    pub fn main_lobe_bins(self) -> f64 {
        match self {
            Window::Hamming | Window::Hann => 4.0,
            Window::Rectangular => 2.0,
        }
    }

    pub fn parse(name: &str) -> Option<Window> {
        match name.to_ascii_lowercase().as_str() {
            "hamming" => Some(Window::Hamming),
            "hann" | "hanning" => Some(Window::Hann),
            "rectangular" | "boxcar" | "rect" => Some(Window::Rectangular),
            _ => None,
        }
    }
}

/// STFT settings; the default is the paper's: 4096-point Hamming window, hop 98 (97.6 % overlap).
#[derive(Debug, Clone, PartialEq)]
pub struct StftConfig {
    pub window: Window,
    pub window_len: usize,
    pub hop: usize,
}

impl Default for StftConfig {
    fn default() -> Self {
        StftConfig { window: Window::Hamming, window_len: 4096, hop: 98 }
    }
}

impl StftConfig {
    pub fn validate(&self) -> Result<(), AnalysisError> {
        if self.window_len < 2 {
            return Err(AnalysisError::BadConfig(format!(
                "window length {} (needs at least 2 samples)",
                self.window_len
            )));
        }
        if self.hop == 0 {
            return Err(AnalysisError::BadConfig("hop 0 (needs at least 1 sample)".into()));
        }
        Ok(())
    }

    /// Number of frames fully inside a signal of `samples` samples.
    pub fn frame_count(&self, samples: usize) -> usize {
        if samples < self.window_len {
            0
        } else {
            (samples - self.window_len) / self.hop + 1
        }
    }

    /// Offset of a frame's centre sample from its first sample.
    pub fn centre_offset(&self) -> usize {
        self.window_len / 2
    }

    /// Number of single-sided bins (N/2 + 1).
    pub fn bin_count(&self) -> usize {
        self.window_len / 2 + 1
    }
}

/// The windowed real FFT of one frame, with the phase referenced to the frame centre.
pub struct FrameTransform {
    window: Vec<f64>,
    fft: Arc<dyn RealToComplex<f64>>,
    input: Vec<f64>,
    spectrum: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
    window_sum: f64,
    window_energy: f64,
}

impl FrameTransform {
    pub fn new(config: &StftConfig) -> Result<FrameTransform, AnalysisError> {
        config.validate()?;
        let window = config.window.periodic(config.window_len);
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(config.window_len);
        Ok(FrameTransform {
            window_sum: window.iter().sum(),
            window_energy: window.iter().map(|w| w * w).sum(),
            input: fft.make_input_vec(),
            spectrum: fft.make_output_vec(),
            scratch: fft.make_scratch_vec(),
            window,
            fft,
        })
    }

    pub fn len(&self) -> usize {
        self.window.len()
    }

    pub fn is_empty(&self) -> bool {
        self.window.is_empty()
    }

    /// Σ w (the coherent gain times N).
    pub fn window_sum(&self) -> f64 {
        self.window_sum
    }

    /// Σ w² (the energy gain times N).
    pub fn window_energy(&self) -> f64 {
        self.window_energy
    }

    /// The N/2 + 1 raw DFT bins of `frame` (exactly one window long) times the window,
    /// after removing the frame's mean if `remove_mean`; phase referenced to the centre.
    pub fn transform(&mut self, frame: &[f64], remove_mean: bool) -> Result<&[Complex<f64>], AnalysisError> {
        let n = self.window.len();
        if frame.len() != n {
            return Err(AnalysisError::LengthMismatch { what: "frame", expected: n, found: frame.len() });
        }
        let mean = if remove_mean { sum(frame) / n as f64 } else { 0.0 };
        // Rolling by N/2 (sample `mid` goes to index 0) puts the phase reference at the centre.
        let mid = n / 2;
        let (early, late) = frame.split_at(mid);
        let (window_early, window_late) = self.window.split_at(mid);
        let (first, second) = self.input.split_at_mut(n - mid);
        for ((slot, x), w) in first.iter_mut().zip(late).zip(window_late) {
            *slot = (x - mean) * w;
        }
        for ((slot, x), w) in second.iter_mut().zip(early).zip(window_early) {
            *slot = (x - mean) * w;
        }
        self.fft
            .process_with_scratch(&mut self.input, &mut self.spectrum, &mut self.scratch)
            .map_err(|e| AnalysisError::Fft(e.to_string()))?;
        Ok(&self.spectrum)
    }

    pub fn scale(&self) -> SpectrumScale {
        SpectrumScale { window_len: self.window.len(), window_sum: self.window_sum }
    }
}

/// Turns raw bins into the single-sided amplitude spectrum (signal units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectrumScale {
    window_len: usize,
    window_sum: f64,
}

impl SpectrumScale {
    /// Single-sided amplitude of bin `k` with raw value `value`.
    pub fn amplitude(&self, k: usize, value: Complex<f64>) -> f64 {
        let unpaired = k == 0 || (self.window_len.is_multiple_of(2) && k == self.window_len / 2);
        let factor = if unpaired { 1.0 } else { 2.0 };
        factor * value.norm() / self.window_sum
    }
}

/// A length-N window over a stream, stored twice over (`data[i] == data[i + N]`) so that the
/// newest N samples are always one contiguous slice, oldest first, without copying.
#[derive(Debug, Clone)]
pub struct FrameRing {
    data: Vec<f64>,
    next: usize,
}

impl FrameRing {
    pub fn new(len: usize) -> FrameRing {
        FrameRing { data: vec![0.0; 2 * len], next: 0 }
    }

    pub fn push(&mut self, value: f64) {
        let len = self.data.len() / 2;
        self.data[self.next] = value;
        self.data[self.next + len] = value;
        self.next += 1;
        if self.next == len {
            self.next = 0;
        }
    }

    /// The last N samples pushed, oldest first (zeros before N have been pushed).
    pub fn window(&self) -> &[f64] {
        &self.data[self.next..self.next + self.data.len() / 2]
    }
}

/// Counts pushed samples and says when a frame (`k·hop .. k·hop + N`) is complete.
#[derive(Debug, Clone)]
pub struct FrameClock {
    pushed: usize,
    next_frame_end: usize,
    hop: usize,
}

impl FrameClock {
    pub fn new(config: &StftConfig) -> FrameClock {
        FrameClock { pushed: 0, next_frame_end: config.window_len, hop: config.hop }
    }

    /// Call once per pushed sample; true when that sample completes a frame.
    pub fn tick(&mut self) -> bool {
        self.pushed += 1;
        if self.pushed == self.next_frame_end {
            self.next_frame_end += self.hop;
            true
        } else {
            false
        }
    }

    pub fn pushed(&self) -> usize {
        self.pushed
    }
}

/// STFT of a stream, sample by sample, keeping one window of samples.
pub struct StreamingStft {
    transform: FrameTransform,
    ring: FrameRing,
    clock: FrameClock,
}

impl StreamingStft {
    pub fn new(config: &StftConfig) -> Result<StreamingStft, AnalysisError> {
        Ok(StreamingStft {
            transform: FrameTransform::new(config)?,
            ring: FrameRing::new(config.window_len),
            clock: FrameClock::new(config),
        })
    }

    /// Adds one sample; returns the raw spectrum of the frame it completes, if any.
    pub fn push(&mut self, value: f64) -> Result<Option<&[Complex<f64>]>, AnalysisError> {
        self.ring.push(value);
        if !self.clock.tick() {
            return Ok(None);
        }
        self.transform.transform(self.ring.window(), false).map(Some)
    }

    pub fn transform(&self) -> &FrameTransform {
        &self.transform
    }
}

/// Calls `visit(frame_index, scale, raw_spectrum)` for every frame fully inside `signal`.
pub fn for_each_frame(
    signal: &[f64],
    config: &StftConfig,
    mut visit: impl FnMut(usize, SpectrumScale, &[Complex<f64>]),
) -> Result<(), AnalysisError> {
    let mut transform = FrameTransform::new(config)?;
    let scale = transform.scale();
    for k in 0..config.frame_count(signal.len()) {
        let start = k * config.hop;
        visit(k, scale, transform.transform(&signal[start..start + config.window_len], false)?);
    }
    Ok(())
}

/// An amplitude spectrogram (single-sided, signal units), bins from 0 Hz up to a limit.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrogram {
    /// Time of every frame (its centre sample).
    pub time: Vec<f64>,
    /// Frequency of every kept bin [Hz].
    pub frequency: Vec<f64>,
    /// `amplitude[frame][bin]`.
    pub amplitude: Vec<Vec<f64>>,
}

/// The amplitude spectrogram of `signal` sampled at `time` (uniform), keeping bins up to
/// `max_frequency` (all if `None`). Memory grows with frames × kept bins: for long signals
/// use `for_each_frame` and write frames as they come.
pub fn spectrogram(
    time: &[f64],
    signal: &[f64],
    config: &StftConfig,
    max_frequency: Option<f64>,
) -> Result<Spectrogram, AnalysisError> {
    let sample_rate = check_signal(time, signal, config)?;
    let kept = kept_bins(config, sample_rate, max_frequency);
    let bin_hz = sample_rate / config.window_len as f64;
    let mut result = Spectrogram {
        time: Vec::new(),
        frequency: (0..kept).map(|k| k as f64 * bin_hz).collect(),
        amplitude: Vec::new(),
    };
    for_each_frame(signal, config, |k, scale, spectrum| {
        result.time.push(time[k * config.hop + config.centre_offset()]);
        result.amplitude.push(spectrum[..kept].iter().enumerate().map(|(bin, x)| scale.amplitude(bin, *x)).collect());
    })?;
    Ok(result)
}

/// Number of bins from 0 Hz up to `max_frequency` (all N/2 + 1 if `None`).
pub fn kept_bins(config: &StftConfig, sample_rate: f64, max_frequency: Option<f64>) -> usize {
    let all = config.bin_count();
    match max_frequency {
        Some(f) => ((f * config.window_len as f64 / sample_rate).floor() as usize + 1).min(all),
        None => all,
    }
}

/// dB re 1.0; zero maps to −6000 dB (floored at 1e-300) rather than −∞, so files stay numeric.
pub fn to_db(amplitude: f64) -> f64 {
    20.0 * amplitude.max(1e-300).log10()
}

/// Checks that `time` and `signal` match, hold at least one window, are finite, and that time
/// is uniformly sampled; returns the sample rate.
pub fn check_signal(time: &[f64], signal: &[f64], config: &StftConfig) -> Result<f64, AnalysisError> {
    config.validate()?;
    if signal.len() != time.len() {
        return Err(AnalysisError::LengthMismatch { what: "signal", expected: time.len(), found: signal.len() });
    }
    if time.len() < config.window_len {
        return Err(AnalysisError::TooShort { samples: time.len(), window: config.window_len });
    }
    if let Some(index) = signal.iter().position(|x| !x.is_finite()) {
        return Err(AnalysisError::NonFinite { what: "signal", index });
    }
    sample_rate_of(time)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hamming_is_periodic() {
        let w = Window::Hamming.periodic(8);
        assert!((w[0] - 0.08).abs() < 1e-15 && (w[4] - 1.0).abs() < 1e-15);
        assert!((w[1] - w[7]).abs() < 1e-15);
    }

    #[test]
    fn sinusoid_on_a_bin_reads_its_amplitude_and_centre_phase() {
        let config = StftConfig { window_len: 64, hop: 7, window: Window::Hamming };
        let mut transform = FrameTransform::new(&config).unwrap();
        // cos peaking at the centre sample (32): phase 0 at bin 5.
        let frame: Vec<f64> =
            (0..64).map(|m| 0.7 * (2.0 * std::f64::consts::PI * 5.0 * (m as f64 - 32.0) / 64.0).cos()).collect();
        let x = transform.transform(&frame, false).unwrap()[5];
        assert!((transform.scale().amplitude(5, x) - 0.7).abs() < 1e-12);
        assert!(x.arg().abs() < 1e-12);
    }

    #[test]
    fn streaming_frames_equal_batch_frames() {
        let config = StftConfig { window_len: 32, hop: 5, window: Window::Hann };
        let signal: Vec<f64> = (0..200).map(|i| ((i * i) as f64 * 0.01).sin()).collect();
        let mut batch = Vec::new();
        for_each_frame(&signal, &config, |_, _, s| batch.push(s.to_vec())).unwrap();
        assert_eq!(batch.len(), config.frame_count(signal.len()));
        let mut stream = StreamingStft::new(&config).unwrap();
        let mut streamed = Vec::new();
        for x in &signal {
            if let Some(s) = stream.push(*x).unwrap() {
                streamed.push(s.to_vec());
            }
        }
        assert_eq!(batch, streamed);
    }

    #[test]
    fn sampling_errors_name_the_sample() {
        assert_eq!(sample_rate_of(&[0.0, 0.5, 1.0]), Ok(2.0));
        let e = sample_rate_of(&[0.0, 0.5, 0.5, 1.5]).unwrap_err();
        assert_eq!(e.sample_index(), Some(2));
        let mut time: Vec<f64> = (0..100).map(|i| i as f64 * 0.1).collect();
        time[50] += 0.05;
        let e = sample_rate_of(&time).unwrap_err();
        assert!(matches!(e, AnalysisError::NonUniform { index: 50, .. }), "{e}");
        let bad = StftConfig { hop: 0, ..StftConfig::default() };
        assert!(FrameTransform::new(&bad).is_err());
    }
}
