//! Computed order tracking: the signal resampled to uniform shaft angle, the order spectrum
//! of a speed interval, the rpm–order map, and order tracks read in the angle domain
//! (docs/model.md §6).
//!
//! # Resampling with an anti-alias filter that follows the speed
//! Sampled at `samples_per_revolution` per revolution, the angle-domain signal holds orders
//! up to half of that (its Nyquist order). In time that is `spr/2 · Ω/2π` Hz, which falls with
//! the speed: a run-down would fold everything above it back into the low orders. Every
//! output sample is therefore a low-pass filtered value of the signal at the instant the shaft
//! passes the sample's angle, the filter a Kaiser-windowed sinc whose cut-off is `cutoff` of
//! the local Nyquist (and at most `cutoff` of the time-domain Nyquist). Its length grows as
//! 1/speed; the work per second of signal does not (fewer output samples need longer kernels),
//! ≈ 2·Z·fs/cutoff multiply-adds for Z zero crossings on each side. Below `min_rpm` no samples
//! are made (the kernel would span seconds and the orders would be below a hertz).
//!
//! The kernel is normalised to unit sum at every output sample, so an offset passes exactly
//! and the record's ends (where the kernel is cut) are extrapolated, not pulled to zero.

use std::borrow::Cow;
use std::sync::Arc;

use realfft::{RealFftPlanner, RealToComplex};
use rustfft::num_complex::Complex;

use super::orders::{wrap_phase, OrderTracks};
use super::signal_math::{sample_rate_of, sum};
use super::AnalysisError;
use crate::model::rad_s_to_rpm;

/// The shaft angle [rad] at every sample, integrated from the speed [rad/s] by the trapezoidal
/// rule from 0 at the first sample (as the STFT tracker integrates it).
pub fn integrate_speed(time: &[f64], speed: &[f64]) -> Vec<f64> {
    let mut angle = Vec::with_capacity(time.len());
    let mut theta = 0.0;
    for i in 0..time.len().min(speed.len()) {
        if i > 0 {
            theta += 0.5 * (speed[i - 1] + speed[i]) * (time[i] - time[i - 1]);
        }
        angle.push(theta);
    }
    angle
}

/// The measured shaft angle, or the speed integrated ([`integrate_speed`]) where there is none.
pub fn measured_or_integrated<'a>(time: &[f64], speed: &[f64], angle: Option<&'a [f64]>) -> Cow<'a, [f64]> {
    angle.map_or_else(|| Cow::Owned(integrate_speed(time, speed)), Cow::Borrowed)
}

/// How a signal is resampled to uniform shaft angle.
#[derive(Debug, Clone, PartialEq)]
pub struct AngleResampling {
    /// Samples per revolution: orders up to half of it are kept.
    pub samples_per_revolution: usize,
    /// The anti-alias cut-off as a fraction of the angle-domain Nyquist (spr/2 orders).
    pub cutoff: f64,
    /// Zero crossings of the windowed sinc on each side of its centre.
    pub zero_crossings: usize,
    /// No samples are made below this speed [rev/min].
    pub min_rpm: f64,
}

impl Default for AngleResampling {
    /// 64 samples per revolution, cut-off at 0.8 of the 32nd order, 16 zero crossings: flat
    /// (< 10⁻⁴) up to order ≈ 21, below −80 dB from order 32 on; down to 30 rev/min.
    fn default() -> Self {
        AngleResampling { samples_per_revolution: 64, cutoff: 0.8, zero_crossings: 16, min_rpm: 30.0 }
    }
}

impl AngleResampling {
    pub fn validate(&self) -> Result<(), AnalysisError> {
        let bad = |what: String| Err(AnalysisError::BadConfig(what));
        if self.samples_per_revolution < 4 {
            return bad(format!("{} samples per revolution (at least 4)", self.samples_per_revolution));
        }
        if !(self.cutoff > 0.0 && self.cutoff <= 1.0) {
            return bad(format!("anti-alias cut-off {} of the Nyquist order (0 < cut-off ≤ 1)", self.cutoff));
        }
        if self.zero_crossings == 0 {
            return bad("an anti-alias kernel of 0 zero crossings".into());
        }
        if !(self.min_rpm.is_finite() && self.min_rpm > 0.0) {
            return bad(format!("lowest resampled speed {} rev/min (must be > 0)", self.min_rpm));
        }
        Ok(())
    }

    /// The angle step [rad].
    pub fn step(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.samples_per_revolution as f64
    }
}

/// A signal sampled at uniform shaft angle.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AngleSignal {
    pub samples_per_revolution: usize,
    /// The shaft angle of the first sample [rad]; sample m is at `start_angle + m·2π/spr`.
    pub start_angle: f64,
    pub values: Vec<f64>,
    /// When the shaft passed each sample's angle [s].
    pub time: Vec<f64>,
    /// The shaft speed there [rev/min] (instantaneous, as the speed signal has it).
    pub rpm: Vec<f64>,
}

impl AngleSignal {
    pub fn len(&self) -> usize {
        self.values.len()
    }

    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    pub fn angle(&self, sample: usize) -> f64 {
        self.start_angle + sample as f64 * 2.0 * std::f64::consts::PI / self.samples_per_revolution as f64
    }

    /// The mean speed [rev/min] over `first..first + len`: revolutions over elapsed time.
    fn mean_rpm(&self, first: usize, len: usize) -> f64 {
        let seconds = self.time[first + len - 1] - self.time[first];
        60.0 * (len - 1) as f64 / self.samples_per_revolution as f64 / seconds
    }
}

/// The Kaiser-windowed sinc, tabulated over [0, Z] zero crossings.
struct Kernel {
    table: Vec<f64>,
    zero_crossings: f64,
}

/// Table points per zero crossing (linear interpolation between them: error < 10⁻⁵).
const KERNEL_DENSITY: usize = 512;
/// Kaiser β of the kernel's window: side lobes below −80 dB.
const KAISER_BETA: f64 = 8.0;

impl Kernel {
    fn new(zero_crossings: usize) -> Kernel {
        let z = zero_crossings as f64;
        let table = (0..=zero_crossings * KERNEL_DENSITY + 1)
            .map(|i| {
                let x = i as f64 / KERNEL_DENSITY as f64;
                if x >= z {
                    return 0.0;
                }
                let sinc = if x == 0.0 { 1.0 } else { (std::f64::consts::PI * x).sin() / (std::f64::consts::PI * x) };
                let r = x / z;
                sinc * bessel_i0(KAISER_BETA * (1.0 - r * r).sqrt()) / bessel_i0(KAISER_BETA)
            })
            .collect();
        Kernel { table, zero_crossings: z }
    }

    /// The kernel at `x` zero crossings from its centre.
    fn at(&self, x: f64) -> f64 {
        let position = x.abs() * KERNEL_DENSITY as f64;
        let i = position as usize;
        if i + 1 >= self.table.len() {
            return 0.0;
        }
        let frac = position - i as f64;
        self.table[i] + frac * (self.table[i + 1] - self.table[i])
    }
}

/// The modified Bessel function I0 from its power series (converges fast for the β used).
fn bessel_i0(x: f64) -> f64 {
    let (mut term, mut total, quarter) = (1.0, 1.0, 0.25 * x * x);
    for k in 1..100 {
        term *= quarter / (k * k) as f64;
        total += term;
        if term < 1e-17 * total {
            break;
        }
    }
    total
}

/// Resamples `signal` (sampled at `time`, uniformly) to uniform shaft angle, with the shaft's
/// `speed` [rad/s] and `angle` [rad] at the same samples (`None`: the speed integrated from 0).
/// The angle must not decrease.
pub fn resample_to_angle(
    time: &[f64],
    signal: &[f64],
    speed: &[f64],
    angle: Option<&[f64]>,
    config: &AngleResampling,
) -> Result<AngleSignal, AnalysisError> {
    config.validate()?;
    for (what, column) in [("signal", Some(signal)), ("speed", Some(speed)), ("angle", angle)] {
        match column {
            Some(column) if column.len() != time.len() => {
                return Err(AnalysisError::LengthMismatch { what, expected: time.len(), found: column.len() })
            }
            Some(column) => {
                if let Some(index) = column.iter().position(|v| !v.is_finite()) {
                    return Err(AnalysisError::NonFinite { what, index });
                }
            }
            None => {}
        }
    }
    let sample_rate = sample_rate_of(time)?;
    let angle = &*measured_or_integrated(time, speed, angle);
    if let Some(index) = angle.windows(2).position(|w| w[1] < w[0]) {
        return Err(AnalysisError::BadConfig(format!(
            "the shaft angle decreases at sample {} (resampling needs a shaft turning one way)",
            index + 1
        )));
    }
    let min_speed = crate::model::rpm_to_rad_s(config.min_rpm);
    let (Some(first), Some(last)) =
        (speed.iter().position(|&w| w >= min_speed), speed.iter().rposition(|&w| w >= min_speed))
    else {
        return Ok(AngleSignal { samples_per_revolution: config.samples_per_revolution, ..AngleSignal::default() });
    };
    let kernel = Kernel::new(config.zero_crossings);
    let spr = config.samples_per_revolution as f64;
    let step = config.step();
    let nyquist_hz = |omega: f64| 0.5 * spr * omega / (2.0 * std::f64::consts::PI);
    let (lowest_cutoff, highest_cutoff) = (config.cutoff * nyquist_hz(min_speed), config.cutoff * 0.5 * sample_rate);
    let mut out = AngleSignal {
        samples_per_revolution: config.samples_per_revolution,
        start_angle: angle[first],
        ..AngleSignal::default()
    };
    let mut i = first;
    for m in 0.. {
        let target = angle[first] + m as f64 * step;
        if target > angle[last] {
            break;
        }
        while i < last && angle[i + 1] <= target {
            i += 1;
        }
        // Where the shaft passes the target: between samples i and i + 1 (linear in angle).
        let frac =
            if i < last && angle[i + 1] > angle[i] { (target - angle[i]) / (angle[i + 1] - angle[i]) } else { 0.0 };
        let next = (i + 1).min(time.len() - 1);
        let position = i as f64 + frac;
        let omega = speed[i] + frac * (speed[next] - speed[i]);
        let cutoff = (config.cutoff * nyquist_hz(omega)).clamp(lowest_cutoff, highest_cutoff);
        // Kernel argument in zero crossings per input sample, and its reach in samples.
        let scale = 2.0 * cutoff / sample_rate;
        let reach = kernel.zero_crossings / scale;
        let from = (position - reach).ceil().max(0.0) as usize;
        let to = ((position + reach).floor() as usize).min(signal.len() - 1);
        let (mut weighted, mut weights) = (0.0, 0.0);
        for (j, x) in signal.iter().enumerate().take(to + 1).skip(from) {
            let w = kernel.at((j as f64 - position) * scale);
            weighted += w * x;
            weights += w;
        }
        out.values.push(weighted / weights);
        out.time.push(time[i] + frac * (time[next] - time[i]));
        out.rpm.push(rad_s_to_rpm(omega));
    }
    Ok(out)
}

/// The window of an order spectrum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpectrumWindow {
    /// Narrow main lobe, side lobes falling fast: the map and the tracks.
    Hann,
    /// Flat top (scipy's `flattop`): amplitudes within 0.01 dB wherever the order falls
    /// between bins, at the price of a main lobe ±5 bins wide.
    FlatTop,
}

impl SpectrumWindow {
    /// The periodic window of `len` points (the cosine sums scipy's `get_window` makes).
    pub fn periodic(self, len: usize) -> Vec<f64> {
        let coefficients: &[f64] = match self {
            SpectrumWindow::Hann => &[0.5, 0.5],
            SpectrumWindow::FlatTop => &[0.21557895, 0.41663158, 0.277263158, 0.083578947, 0.006947368],
        };
        let step = 2.0 * std::f64::consts::PI / len as f64;
        (0..len)
            .map(|m| {
                coefficients
                    .iter()
                    .enumerate()
                    .map(|(k, a)| {
                        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                        sign * a * (step * (k * m) as f64).cos()
                    })
                    .sum()
            })
            .collect()
    }
}

/// Windowed real FFTs of equally long frames of an angle-domain signal.
struct FrameSpectrum {
    window: Vec<f64>,
    window_sum: f64,
    fft: Arc<dyn RealToComplex<f64>>,
    input: Vec<f64>,
    output: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
}

impl FrameSpectrum {
    fn new(len: usize, window: SpectrumWindow) -> FrameSpectrum {
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(len);
        let window = window.periodic(len);
        FrameSpectrum {
            window_sum: window.iter().sum(),
            window,
            input: fft.make_input_vec(),
            output: fft.make_output_vec(),
            scratch: fft.make_scratch_vec(),
            fft,
        }
    }

    /// The raw bins of `frame` with its mean removed, phase referenced to its first sample.
    fn transform(&mut self, frame: &[f64]) -> Result<&[Complex<f64>], AnalysisError> {
        let mean = sum(frame) / frame.len() as f64;
        for ((slot, x), w) in self.input.iter_mut().zip(frame).zip(&self.window) {
            *slot = (x - mean) * w;
        }
        self.fft
            .process_with_scratch(&mut self.input, &mut self.output, &mut self.scratch)
            .map_err(|e| AnalysisError::Fft(e.to_string()))?;
        Ok(&self.output)
    }

    /// Single-sided amplitude of bin `k` in signal units (a sinusoid on a bin reads its
    /// amplitude).
    fn amplitude(&self, k: usize) -> f64 {
        let unpaired = k == 0 || 2 * k == self.window.len();
        let factor = if unpaired { 1.0 } else { 2.0 };
        factor * self.output[k].norm() / self.window_sum
    }
}

/// The amplitude spectrum over order of a stretch of an angle-domain signal.
#[derive(Debug, Clone, PartialEq)]
pub struct OrderSpectrum {
    /// Order of every bin: k / revolutions.
    pub order: Vec<f64>,
    /// Single-sided amplitude in signal units.
    pub amplitude: Vec<f64>,
    /// Whole revolutions analysed.
    pub revolutions: usize,
    /// Mean speed [rev/min] over the first and over the last revolution analysed.
    pub rpm: (f64, f64),
    /// Time [s] of the first and of the last sample analysed.
    pub time: (f64, f64),
}

impl OrderSpectrum {
    /// The largest bin within `half_width` of `order`: (its order, its amplitude).
    pub fn peak_near(&self, order: f64, half_width: f64) -> Option<(f64, f64)> {
        self.order
            .iter()
            .zip(&self.amplitude)
            .filter(|(o, _)| (*o - order).abs() <= half_width)
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(o, a)| (*o, *a))
    }
}

/// The order spectrum of the longest stretch of `signal` whose speed, averaged over one
/// revolution (the instantaneous speed of a rotor in impacts swings by ±100 rev/min), lies in
/// `rpm_range` (low, high) [rev/min]; cut to whole revolutions, mean removed.
pub fn order_spectrum(
    signal: &AngleSignal,
    rpm_range: (f64, f64),
    window: SpectrumWindow,
) -> Result<OrderSpectrum, AnalysisError> {
    let (low, high) = (rpm_range.0.min(rpm_range.1), rpm_range.0.max(rpm_range.1));
    let spr = signal.samples_per_revolution;
    let mut prefix = Vec::with_capacity(signal.len() + 1);
    prefix.push(0.0);
    for rpm in &signal.rpm {
        prefix.push(prefix[prefix.len() - 1] + rpm);
    }
    let averaged = |m: usize| {
        let (from, to) = (m.saturating_sub(spr / 2), (m + spr / 2 + 1).min(signal.len()));
        (prefix[to] - prefix[from]) / (to - from) as f64
    };
    let inside = (0..signal.len()).map(|m| (low..=high).contains(&averaged(m)));
    let (mut best, mut run_start) = ((0, 0), None);
    for (m, inside) in inside.chain([false]).enumerate() {
        match (inside, run_start) {
            (true, None) => run_start = Some(m),
            (false, Some(start)) => {
                if m - start > best.1 - best.0 {
                    best = (start, m);
                }
                run_start = None;
            }
            _ => {}
        }
    }
    spectrum_of(signal, best, window).ok_or_else(|| {
        AnalysisError::BadConfig(format!("the signal has not one whole revolution between {low} and {high} rev/min"))
    })
}

/// The order spectrum of the samples of `signal` between the times `time_range` (from, to)
/// [s], cut to whole revolutions, mean removed.
pub fn order_spectrum_between(
    signal: &AngleSignal,
    time_range: (f64, f64),
    window: SpectrumWindow,
) -> Result<OrderSpectrum, AnalysisError> {
    let first = signal.time.partition_point(|&t| t < time_range.0);
    let end = signal.time.partition_point(|&t| t <= time_range.1);
    spectrum_of(signal, (first, end.max(first)), window).ok_or_else(|| {
        AnalysisError::BadConfig(format!(
            "the signal has not one whole revolution between {} and {} s",
            time_range.0, time_range.1
        ))
    })
}

/// The spectrum of the whole revolutions from sample `first` on within `first..end`; `None`
/// if there is not one.
fn spectrum_of(signal: &AngleSignal, (first, end): (usize, usize), window: SpectrumWindow) -> Option<OrderSpectrum> {
    let spr = signal.samples_per_revolution;
    let revolutions = (end - first) / spr;
    if revolutions == 0 {
        return None;
    }
    let len = revolutions * spr;
    let mut spectrum = FrameSpectrum::new(len, window);
    spectrum.transform(&signal.values[first..first + len]).ok()?;
    let bins = len / 2 + 1;
    Some(OrderSpectrum {
        order: (0..bins).map(|k| k as f64 / revolutions as f64).collect(),
        amplitude: (0..bins).map(|k| spectrum.amplitude(k)).collect(),
        revolutions,
        rpm: (signal.mean_rpm(first, spr), signal.mean_rpm(first + len - spr, spr)),
        time: (signal.time[first], signal.time[first + len - 1]),
    })
}

/// Order spectra frame by frame over speed: the colour map of order amplitude over speed ×
/// order (MATLAB's rpmordermap).
#[derive(Debug, Clone, PartialEq)]
pub struct RpmOrderMap {
    /// Mean speed of every frame [rev/min].
    pub rpm: Vec<f64>,
    /// Time of every frame's centre sample [s].
    pub time: Vec<f64>,
    /// Order of every kept bin.
    pub order: Vec<f64>,
    /// `amplitude[frame][bin]`, single-sided, signal units.
    pub amplitude: Vec<Vec<f64>>,
    pub revolutions: usize,
}

/// The rpm–order map of `signal`: frames of `revolutions` whole revolutions (Hann window,
/// order resolution 1/revolutions), one every `hop_revolutions`, bins up to `max_order`.
pub fn rpm_order_map(
    signal: &AngleSignal,
    revolutions: usize,
    hop_revolutions: usize,
    max_order: f64,
) -> Result<RpmOrderMap, AnalysisError> {
    if revolutions == 0 || hop_revolutions == 0 {
        return Err(AnalysisError::BadConfig(format!(
            "map frames of {revolutions} revolutions every {hop_revolutions} (at least 1 each)"
        )));
    }
    let spr = signal.samples_per_revolution;
    let (len, hop) = (revolutions * spr, hop_revolutions * spr);
    let kept = ((max_order * revolutions as f64).floor() as usize + 1).min(len / 2 + 1);
    let mut map = RpmOrderMap {
        rpm: Vec::new(),
        time: Vec::new(),
        order: (0..kept).map(|k| k as f64 / revolutions as f64).collect(),
        amplitude: Vec::new(),
        revolutions,
    };
    let mut spectrum = FrameSpectrum::new(len, SpectrumWindow::Hann);
    let mut first = 0;
    while first + len <= signal.len() {
        spectrum.transform(&signal.values[first..first + len])?;
        map.amplitude.push((0..kept).map(|k| spectrum.amplitude(k)).collect());
        map.rpm.push(signal.mean_rpm(first, len));
        map.time.push(signal.time[first + len / 2]);
        first += hop;
    }
    Ok(map)
}

/// Settings of the angle-domain order tracks (`analyze --method angle`).
#[derive(Debug, Clone, PartialEq)]
pub struct AngleTrackConfig {
    pub resampling: AngleResampling,
    /// Frame length in whole revolutions: order n sits on bin n·revolutions (Hann window).
    pub revolutions: usize,
    /// Revolutions between frames.
    pub hop_revolutions: usize,
}

impl Default for AngleTrackConfig {
    /// 8 revolutions a frame (0.46 s at 1050 rev/min, 4 s at 120), one frame per revolution.
    fn default() -> Self {
        AngleTrackConfig { resampling: AngleResampling::default(), revolutions: 8, hop_revolutions: 1 }
    }
}

/// Order tracks of orders 1..=`orders` read in the angle domain: every frame of
/// `revolutions` revolutions gives the amplitude at bin n·revolutions and the phase against
/// sin(n·θ) at the frame's centre, the frame's mean speed and its centre time.
pub fn angle_order_tracks(
    time: &[f64],
    signal: &[f64],
    speed: &[f64],
    angle: Option<&[f64]>,
    orders: usize,
    config: &AngleTrackConfig,
) -> Result<OrderTracks, AnalysisError> {
    if orders == 0 {
        return Err(AnalysisError::BadConfig("no orders to track (orders = 0)".into()));
    }
    let resampled = resample_to_angle(time, signal, speed, angle, &config.resampling)?;
    let highest_bin = orders * config.revolutions;
    let len = config.revolutions * resampled.samples_per_revolution;
    if 2 * highest_bin >= len {
        return Err(AnalysisError::BadConfig(format!(
            "order {orders} is above the Nyquist order of {} samples per revolution",
            resampled.samples_per_revolution
        )));
    }
    let map = rpm_order_map(&resampled, config.revolutions, config.hop_revolutions, orders as f64)?;
    let mut tracks = OrderTracks {
        time: map.time.clone(),
        rpm: map.rpm.clone(),
        amp: (1..=orders).map(|n| map.amplitude.iter().map(|row| row[n * config.revolutions]).collect()).collect(),
        phase: vec![Vec::with_capacity(map.time.len()); orders],
    };
    // Phases need the complex bins: a second pass over the same frames.
    let mut spectrum = FrameSpectrum::new(len, SpectrumWindow::Hann);
    let hop = config.hop_revolutions * resampled.samples_per_revolution;
    for frame in 0..map.time.len() {
        let first = frame * hop;
        let bins = spectrum.transform(&resampled.values[first..first + len])?;
        // a·sin(ψ + 2πk·j/N) puts a/(2i)·e^{iψ}·Σw in bin k: ψ = arg + π/2 at the first
        // sample, and the order's phase is ψ − n·θ there.
        let first_angle = resampled.angle(first);
        for (n, track) in tracks.phase.iter_mut().enumerate() {
            let order = (n + 1) as f64;
            let bin = bins[(n + 1) * config.revolutions];
            track.push(wrap_phase(bin.arg() + std::f64::consts::FRAC_PI_2 - order * first_angle));
        }
    }
    Ok(tracks)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numeric::max_or_nan;

    #[test]
    fn the_kernel_is_a_windowed_sinc() {
        let kernel = Kernel::new(16);
        assert_eq!(kernel.at(0.0), 1.0);
        for zero in 1..16 {
            assert!(kernel.at(zero as f64).abs() < 1e-12, "{zero}");
        }
        assert_eq!(kernel.at(16.0), 0.0);
        assert!((bessel_i0(1.0) - 1.266_065_877_752_008_4).abs() < 1e-15);
    }

    #[test]
    fn flat_top_reads_an_order_between_bins() {
        let len = 1024;
        let window = SpectrumWindow::FlatTop.periodic(len);
        // Centred and of unit peak, like scipy's.
        assert!((window[len / 2] - 1.0).abs() < 1e-6 && window[0].abs() < 1e-3);
        let mut spectrum = FrameSpectrum::new(len, SpectrumWindow::FlatTop);
        for offset in [0.0, 0.25, 0.5] {
            let frame: Vec<f64> = (0..len)
                .map(|j| 0.7 * (2.0 * std::f64::consts::PI * (100.0 + offset) * j as f64 / len as f64).sin())
                .collect();
            spectrum.transform(&frame).unwrap();
            let peak = max_or_nan((95..105).map(|k| spectrum.amplitude(k)));
            assert!((peak / 0.7 - 1.0).abs() < 2e-3, "{offset}: {peak}");
        }
    }
}
