//! Vold–Kalman order tracking, second generation: every order's complex envelope, all orders
//! at once, from a sparse banded least-squares solve (docs/model.md §6).
//!
//! # The model
//! The signal is the sum of the tracked orders, an optional slowly varying offset and noise:
//!
//! y(t) = c(t) + Σ_k [a_k(t)·cos(n_k·θ_k(t)) + b_k(t)·sin(n_k·θ_k(t))] + η(t)
//!
//! (the data equation), with θ_k the angle of order k's shaft and n_k its order, and every
//! coefficient c, a_k, b_k smooth: its p-th difference is small (the structural equation).
//! The estimate minimises Σ_t η(t)² + Σ λ·(∇^p a)² over all coefficients together, so orders
//! whose frequencies meet (close orders, crossing shafts) are told apart by their phase
//! histories, not by a band. Writing the order as a sine with the cosine and sine parts real
//! keeps the negative-frequency image of every order in the model, so low orders at low speed
//! are not biased by their own mirror (a one-sided complex envelope neglects it). The complex
//! envelope z_k = b_k + i·a_k carries amplitude |z_k| and phase arg z_k against sin(n_k·θ_k):
//! the order is |z_k|·sin(n_k·θ_k + arg z_k), the convention of `orders::OrderTracks`.
//!
//! # Bandwidth
//! At a steady speed the solve is, for each order, a low-pass filter of the demodulated
//! signal with the response 1 / (1 + λ·|2 sin(π f h)|^{2p} / g): flat, then falling with 6p dB
//! per octave. λ is set so that the response is 1/√2 (−3 dB) at half the band on either side
//! of the order's frequency: a `Bandwidth::Constant(2.0)` order passes n·f1 ± 1 Hz. A band
//! proportional to the order is set at every knot from the order's frequency there.
//!
//! # Knots and blocks: why the solve is cheap and well conditioned
//! An envelope 2 Hz wide needs no value at every sample: the coefficients are piecewise
//! linear between knots every `L` samples (64 knots per 1/f_c, f_c the half band), fitted to
//! every sample. At 4096 Hz and a 2 Hz band that is 64 samples per knot. The same smoothness
//! at the sample rate would put λ ≈ 4·10¹⁰ (10¹³ for a 0.5 Hz band) beside data terms of ½,
//! and rounding the band's sums would cost most of the digits the amplitudes need. The knot
//! system is banded (width 2m − 1 for m coefficients per knot, and at least p·m), solved by a
//! band Cholesky, in overlapping blocks: each block keeps only its knots at least 4/f_c from
//! a cut, where the filter's memory has decayed below 10⁻⁵, so memory is bounded by the
//! block, not by the record. With `knot_spacing: Some(1)` the solve is the classic
//! Vold–Kalman at the sample rate.

use crate::numeric::max_or_nan;
use std::collections::VecDeque;

use rustfft::num_complex::Complex;

use super::angle_domain::measured_or_integrated;
use super::banded::SymmetricBand;
use super::orders::{wrap_phase, Bandwidth, OrderTracks};
use super::signal_math::{centred_average, sample_rate_of};
use super::AnalysisError;
use crate::model::rad_s_to_rpm;

/// Knots per 1/f_c of the widest band (f_c half the band): the linear interpolation between
/// knots then loses < 0.2 % of an envelope component at the band edge, nothing below it.
const KNOTS_PER_CUTOFF: f64 = 64.0;
/// Block overlap in 1/f_c of the narrowest band: the filter's memory has decayed to < 10⁻⁵.
const OVERLAP_CUTOFFS: f64 = 4.0;
/// A block is this many overlaps long (a quarter of every solve is overlap).
const BLOCK_OVERLAPS: usize = 8;
/// Added to the diagonal, relative to a knot's data weight: keeps the system definite where
/// the orders cannot be told apart (standstill), far too small to bias anything else.
const RIDGE: f64 = 1e-10;

/// One order to track: `order` times the angle of shaft `shaft` (0 for the rotor).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackedOrder {
    pub shaft: usize,
    pub order: f64,
}

impl TrackedOrder {
    /// Orders 1..=count of shaft 0.
    pub fn first_orders(count: usize) -> Vec<TrackedOrder> {
        (1..=count).map(|n| TrackedOrder { shaft: 0, order: n as f64 }).collect()
    }
}

/// The default band [Hz]: see [`VkfConfig`].
pub const DEFAULT_BAND_HZ: f64 = 2.0;

/// Vold–Kalman settings; the default tracks with a 2 Hz band, p = 2, and the offset: the
/// time resolution of a 1 s STFT window (on the paper's stop they agree within 1 %), orders
/// a band apart from 120 rev/min.
#[derive(Debug, Clone, PartialEq)]
pub struct VkfConfig {
    /// Full −3 dB width of each order's pass band, centred on the order's frequency. A
    /// proportional band needs `min_hz > 0` (the offset's band, and the floor at standstill).
    pub bandwidth: Bandwidth,
    /// p, the order of the difference the structural equation keeps small (1, 2 or 3): the
    /// response falls with 6p dB per octave outside the band.
    pub filter_order: usize,
    /// Track a slowly varying offset with the orders (the signal's mean, T̄ ≈ 2): left out,
    /// it leaks into order 1 at low speed.
    pub track_offset: bool,
    /// Samples between knots (`None`: 64 knots per 1/f_c of the widest band).
    pub knot_spacing: Option<usize>,
}

impl Default for VkfConfig {
    fn default() -> Self {
        VkfConfig {
            bandwidth: Bandwidth::Constant(DEFAULT_BAND_HZ),
            filter_order: 2,
            track_offset: true,
            knot_spacing: None,
        }
    }
}

impl VkfConfig {
    pub fn validate(&self) -> Result<(), AnalysisError> {
        let bad = |what: String| Err(AnalysisError::BadConfig(what));
        if !(1..=3).contains(&self.filter_order) {
            return bad(format!("Vold–Kalman filter order {} (1, 2 or 3)", self.filter_order));
        }
        let positive = |x: f64| x.is_finite() && x > 0.0;
        let ok = match self.bandwidth {
            Bandwidth::Constant(width) => positive(width),
            Bandwidth::PercentOfOrder { percent, min_hz } => positive(percent) && positive(min_hz),
        };
        if !ok {
            return bad(format!(
                "Vold–Kalman bandwidth {:?}: positive, and a proportional band needs min_hz > 0",
                self.bandwidth
            ));
        }
        if self.knot_spacing == Some(0) {
            return bad("knot spacing 0 (at least 1 sample)".into());
        }
        Ok(())
    }

    /// The narrowest band any order can get [Hz] (at standstill, or the offset's).
    fn narrowest_hz(&self) -> f64 {
        match self.bandwidth {
            Bandwidth::Constant(width) => width,
            Bandwidth::PercentOfOrder { min_hz, .. } => min_hz,
        }
    }

    /// The speed [rev/min] above which the pass bands of neighbouring orders of one shaft do
    /// not overlap (f1 ≥ one band of the highest order). Below it the solve still separates
    /// orders by their phases, but with less and less data to do it.
    pub fn separated_above_rpm(&self, orders: usize) -> f64 {
        let f1 = match self.bandwidth {
            Bandwidth::Constant(width) => width,
            // The top order's band is percent/100 · N · f1: below f1 while that is below 1.
            Bandwidth::PercentOfOrder { percent, min_hz } if percent / 100.0 * (orders as f64) < 1.0 => min_hz,
            Bandwidth::PercentOfOrder { .. } => return f64::INFINITY,
        };
        60.0 * f1
    }
}

/// The solution at one knot: the offset and every order's complex envelope z = b + i·a.
#[derive(Debug, Clone, PartialEq)]
pub struct Knot {
    /// The sample the knot sits on.
    pub sample: usize,
    pub offset: f64,
    pub envelopes: Vec<Complex<f64>>,
}

/// Where every coefficient sits and how strongly it is smoothed.
#[derive(Debug, Clone)]
struct Layout {
    orders: Vec<TrackedOrder>,
    shafts: usize,
    offset: bool,
    /// Coefficients per knot: the offset (if tracked), then cos and sin part of every order.
    components: usize,
    spacing: usize,
    sample_rate: f64,
    filter_order: usize,
    bandwidth: Bandwidth,
    /// For an integer order n ≥ 2: the earlier orders n − 1 and 1 of its shaft, if tracked.
    phasor_from: Vec<Option<(usize, usize)>>,
    /// Σ over an interval's samples of φ0² + φ1² and of φ0·φ1 (hat functions φ0 = 1 − s,
    /// φ1 = s): a knot's data weight and its coupling to the next.
    hat_diagonal: f64,
    hat_coupling: f64,
}

impl Layout {
    fn new(config: &VkfConfig, sample_rate: f64, orders: &[TrackedOrder], spacing: usize) -> Layout {
        let offset = config.track_offset;
        let (mut hat_diagonal, mut hat_coupling) = (0.0, 0.0);
        for r in 0..spacing {
            let s = r as f64 / spacing as f64;
            hat_diagonal += (1.0 - s).powi(2) + s * s;
            hat_coupling += s * (1.0 - s);
        }
        let earlier =
            |k: usize, order: f64| (0..k).find(|&j| orders[j].shaft == orders[k].shaft && orders[j].order == order);
        let phasor_from = (0..orders.len())
            .map(|k| {
                let n = orders[k].order;
                if n < 2.0 || n.fract() != 0.0 {
                    return None;
                }
                earlier(k, n - 1.0).zip(earlier(k, 1.0))
            })
            .collect();
        Layout {
            phasor_from,
            orders: orders.to_vec(),
            shafts: orders.iter().map(|o| o.shaft + 1).max().unwrap_or(1),
            offset,
            components: usize::from(offset) + 2 * orders.len(),
            spacing,
            sample_rate,
            filter_order: config.filter_order,
            bandwidth: config.bandwidth,
            hat_diagonal,
            hat_coupling,
        }
    }

    fn first_order_component(&self) -> usize {
        usize::from(self.offset)
    }

    /// The regressors at one sample: 1, then cos and sin of n_k·θ_k for every order.
    fn regressors(&self, angles: &[f64], out: &mut [f64]) {
        let first = self.first_order_component();
        if self.offset {
            out[0] = 1.0;
        }
        for (k, order) in self.orders.iter().enumerate() {
            let (sin, cos) = match self.phasor_from[k] {
                // e^{inθ} = e^{i(n−1)θ}·e^{iθ}: a complex product instead of a sin_cos.
                Some((lower, unit)) => {
                    let (c1, s1) = (out[first + 2 * lower], out[first + 2 * lower + 1]);
                    let (c2, s2) = (out[first + 2 * unit], out[first + 2 * unit + 1]);
                    (s1 * c2 + c1 * s2, c1 * c2 - s1 * s2)
                }
                None => (order.order * angles[order.shaft]).sin_cos(),
            };
            out[first + 2 * k] = cos;
            out[first + 2 * k + 1] = sin;
        }
    }

    /// The order (index into `orders`) a coefficient belongs to; `None` for the offset.
    fn order_of(&self, component: usize) -> Option<usize> {
        component.checked_sub(self.first_order_component()).map(|c| c / 2)
    }

    /// λ of a coefficient whose order runs at `frequency` [Hz] (0 for the offset).
    fn weight(&self, frequency: f64, is_offset: bool) -> f64 {
        let half_band = 0.5 * self.bandwidth.width_hz(frequency);
        let knot_step = self.spacing as f64 / self.sample_rate;
        let x = (std::f64::consts::PI * half_band * knot_step).min(std::f64::consts::FRAC_PI_2);
        // The data weight of one knot at the band edge: a cos or sin regressor averages 1/2.
        let share = if is_offset { 1.0 } else { 0.5 };
        let data = share * (self.hat_diagonal + 2.0 * self.hat_coupling * (2.0 * x).cos());
        (std::f64::consts::SQRT_2 - 1.0) * data / (2.0 * x.sin()).powi(2 * self.filter_order as i32)
    }
}

/// One knot interval's contribution to the normal equations: the three packed symmetric
/// m×m blocks Σ φa·φb·r·rᵀ (r the regressors), Σ φa·y·r, and the shafts' mean speeds.
#[derive(Debug, Clone)]
struct Interval {
    s00: Vec<f64>,
    s01: Vec<f64>,
    s11: Vec<f64>,
    r0: Vec<f64>,
    r1: Vec<f64>,
    /// Mean angular speed of every shaft over the interval [rad/s].
    rates: Vec<f64>,
}

impl Interval {
    fn new(components: usize, shafts: usize) -> Interval {
        let packed = components * (components + 1) / 2;
        Interval {
            s00: vec![0.0; packed],
            s01: vec![0.0; packed],
            s11: vec![0.0; packed],
            r0: vec![0.0; components],
            r1: vec![0.0; components],
            rates: vec![0.0; shafts],
        }
    }

    /// Adds one sample at relative position s ∈ [0, 1) between the interval's knots.
    fn add(&mut self, regressors: &[f64], signal: f64, s: f64) {
        let (w00, w01, w11) = ((1.0 - s) * (1.0 - s), s * (1.0 - s), s * s);
        let mut start = 0;
        for (p, &rp) in regressors.iter().enumerate() {
            let row = &regressors[p..];
            let end = start + row.len();
            let (a, b, c) = (&mut self.s00[start..end], &mut self.s01[start..end], &mut self.s11[start..end]);
            for (((rq, a), b), c) in row.iter().zip(a).zip(b).zip(c) {
                let e = rp * rq;
                *a += w00 * e;
                *b += w01 * e;
                *c += w11 * e;
            }
            start = end;
        }
        let (y0, y1) = ((1.0 - s) * signal, s * signal);
        for ((r0, r1), r) in self.r0.iter_mut().zip(&mut self.r1).zip(regressors) {
            *r0 += y0 * r;
            *r1 += y1 * r;
        }
    }
}

/// Block-wise Vold–Kalman of a stream: samples in, knots out (in order, each once), in
/// memory bounded by one block of knot intervals whatever the length of the record.
///
/// ```
/// use brake_corner::analysis::vold_kalman::{BlockVoldKalman, TrackedOrder, VkfConfig};
/// // Order 2 of a shaft at 10 rev/s, amplitude 0.5, phase 0.3, sampled at 1024 Hz for 8 s.
/// let orders = TrackedOrder::first_orders(2);
/// let mut vkf = BlockVoldKalman::new(&VkfConfig::default(), 1024.0, &orders, 20.0)?;
/// let mut knots = Vec::new();
/// for i in 0..8192 {
///     let theta = 2.0 * std::f64::consts::PI * 10.0 * i as f64 / 1024.0;
///     vkf.push(0.5 * (2.0 * theta + 0.3).sin(), &[theta])?;
///     knots.extend(vkf.drain());
/// }
/// knots.extend(vkf.finish()?);
/// let middle = &knots[knots.len() / 2];
/// assert!((middle.envelopes[1].norm() - 0.5).abs() < 1e-6);
/// assert!((middle.envelopes[1].arg() - 0.3).abs() < 1e-6);
/// assert!(middle.envelopes[0].norm() < 1e-6);
/// # Ok::<(), brake_corner::analysis::AnalysisError>(())
/// ```
pub struct BlockVoldKalman {
    layout: Layout,
    overlap: usize,
    block: usize,
    regressors: Vec<f64>,
    open: Interval,
    open_samples: usize,
    /// The angles at the last sample of the previous interval and the samples since then.
    anchor: Option<(Vec<f64>, usize)>,
    last_angles: Vec<f64>,
    closed: VecDeque<Interval>,
    /// Index of the knot interval `closed[0]`.
    first_closed: usize,
    /// The first knot of the next block to solve.
    block_start: usize,
    ready: VecDeque<Knot>,
    samples: usize,
    finished: bool,
}

impl BlockVoldKalman {
    /// A solver for orders of shafts whose angles are pushed with every sample, at
    /// `sample_rate` [Hz]; `max_order_frequency` [Hz] is the highest n·f any tracked order
    /// reaches (it sizes the knots for a proportional band; a constant band ignores it).
    pub fn new(
        config: &VkfConfig,
        sample_rate: f64,
        orders: &[TrackedOrder],
        max_order_frequency: f64,
    ) -> Result<BlockVoldKalman, AnalysisError> {
        config.validate()?;
        if !(sample_rate.is_finite() && sample_rate > 0.0) {
            return Err(AnalysisError::BadConfig(format!("sample rate {sample_rate} Hz")));
        }
        if orders.is_empty() && !config.track_offset {
            return Err(AnalysisError::BadConfig("no orders to track".into()));
        }
        if let Some(bad) = orders.iter().find(|o| !(o.order.is_finite() && o.order > 0.0)) {
            return Err(AnalysisError::BadConfig(format!("order {} (must be positive)", bad.order)));
        }
        let widest = config.bandwidth.width_hz(max_order_frequency.max(0.0)).max(config.narrowest_hz());
        let spacing = config
            .knot_spacing
            .unwrap_or_else(|| ((sample_rate / (KNOTS_PER_CUTOFF * 0.5 * widest)).floor() as usize).max(1));
        let knot_rate = sample_rate / spacing as f64;
        let overlap = ((OVERLAP_CUTOFFS / (0.5 * config.narrowest_hz()) * knot_rate).ceil() as usize)
            .max(config.filter_order + 1);
        let layout = Layout::new(config, sample_rate, orders, spacing);
        Ok(BlockVoldKalman {
            regressors: vec![0.0; layout.components],
            open: Interval::new(layout.components, layout.shafts),
            last_angles: vec![0.0; layout.shafts],
            layout,
            overlap,
            block: BLOCK_OVERLAPS * overlap,
            open_samples: 0,
            anchor: None,
            closed: VecDeque::new(),
            first_closed: 0,
            block_start: 0,
            ready: VecDeque::new(),
            samples: 0,
            finished: false,
        })
    }

    /// Samples between knots.
    pub fn knot_spacing(&self) -> usize {
        self.layout.spacing
    }

    /// Knots per block, and how many of them at each cut are solved again by the next block.
    pub fn block_knots(&self) -> (usize, usize) {
        (self.block, self.overlap)
    }

    /// Adds one sample: the signal and the angle [rad] of every shaft (`angles[shaft]`).
    pub fn push(&mut self, signal: f64, angles: &[f64]) -> Result<(), AnalysisError> {
        let index = self.samples;
        if self.finished {
            return Err(AnalysisError::BadConfig("sample pushed after finish".into()));
        }
        if angles.len() != self.layout.shafts {
            return Err(AnalysisError::LengthMismatch {
                what: "shaft angles",
                expected: self.layout.shafts,
                found: angles.len(),
            });
        }
        if !signal.is_finite() {
            return Err(AnalysisError::NonFinite { what: "signal", index });
        }
        if angles.iter().any(|a| !a.is_finite()) {
            return Err(AnalysisError::NonFinite { what: "angle", index });
        }
        match &mut self.anchor {
            None => self.anchor = Some((angles.to_vec(), 0)),
            Some((_, steps)) => *steps += 1,
        }
        self.layout.regressors(angles, &mut self.regressors);
        let s = self.open_samples as f64 / self.layout.spacing as f64;
        self.open.add(&self.regressors, signal, s);
        self.open_samples += 1;
        self.samples += 1;
        self.last_angles.copy_from_slice(angles);
        if self.open_samples == self.layout.spacing {
            self.close_interval();
            let available = self.first_closed + self.closed.len();
            if available - self.block_start >= self.block {
                let start = self.block_start;
                let keep_from = if start == 0 { 0 } else { start + self.overlap };
                self.solve(start, start + self.block, keep_from, start + self.block - self.overlap)?;
                self.block_start = start + self.block - 2 * self.overlap;
                while self.first_closed < self.block_start {
                    self.closed.pop_front();
                    self.first_closed += 1;
                }
            }
        }
        Ok(())
    }

    /// The knots solved so far and not yet taken.
    pub fn drain(&mut self) -> impl Iterator<Item = Knot> + '_ {
        self.ready.drain(..)
    }

    /// Solves what is left; returns the remaining knots, the last one at or after the last
    /// sample.
    pub fn finish(&mut self) -> Result<Vec<Knot>, AnalysisError> {
        if self.finished {
            return Ok(Vec::new());
        }
        self.finished = true;
        if self.samples < 2 {
            return Err(AnalysisError::TooShort { samples: self.samples, window: 2 });
        }
        if self.open_samples > 0 {
            self.close_interval();
        }
        let start = self.block_start;
        let last_knot = self.first_closed + self.closed.len();
        let keep_from = if start == 0 { 0 } else { start + self.overlap };
        self.solve(start, last_knot, keep_from, last_knot + 1)?;
        self.closed.clear();
        Ok(self.ready.drain(..).collect())
    }

    fn close_interval(&mut self) {
        let shafts = self.layout.shafts;
        let mut interval = std::mem::replace(&mut self.open, Interval::new(self.layout.components, shafts));
        if let Some((anchor, steps)) = &mut self.anchor {
            if *steps > 0 {
                let seconds = *steps as f64 / self.layout.sample_rate;
                for (rate, (now, then)) in interval.rates.iter_mut().zip(self.last_angles.iter().zip(anchor.iter())) {
                    *rate = (now - then) / seconds;
                }
            }
            anchor.copy_from_slice(&self.last_angles);
            *steps = 0;
        }
        self.open_samples = 0;
        self.closed.push_back(interval);
    }

    fn interval(&self, index: usize) -> &Interval {
        &self.closed[index - self.first_closed]
    }

    /// The frequency [Hz] of `order` over the intervals `first..first + count`.
    fn order_frequency(&self, order: &TrackedOrder, first: usize, count: usize) -> f64 {
        let rate: f64 = (first..first + count).map(|j| self.interval(j).rates[order.shaft]).sum::<f64>() / count as f64;
        (order.order * rate).abs() / (2.0 * std::f64::consts::PI)
    }

    /// Solves the knots `first..=last` from the intervals between them; queues the knots
    /// `keep_from..keep_to`.
    fn solve(&mut self, first: usize, last: usize, keep_from: usize, keep_to: usize) -> Result<(), AnalysisError> {
        let layout = &self.layout;
        let m = layout.components;
        let p = layout.filter_order;
        let knots = last - first + 1;
        let band = (2 * m - 1).max(p * m);
        let mut matrix = SymmetricBand::zeros(knots * m, band.min(knots * m - 1));
        let mut rhs = vec![0.0; knots * m];
        let at = |knot: usize, component: usize| (knot - first) * m + component;
        for j in first..last {
            let interval = self.interval(j);
            let mut index = 0;
            for p_ in 0..m {
                for q in p_..m {
                    matrix.add(at(j, q), at(j, p_), interval.s00[index]);
                    matrix.add(at(j + 1, q), at(j + 1, p_), interval.s11[index]);
                    matrix.add(at(j + 1, p_), at(j, q), interval.s01[index]);
                    if q != p_ {
                        matrix.add(at(j + 1, q), at(j, p_), interval.s01[index]);
                    }
                    index += 1;
                }
                rhs[at(j, p_)] += interval.r0[p_];
                rhs[at(j + 1, p_)] += interval.r1[p_];
            }
        }
        let differences = difference_coefficients(p);
        for j in (first..=last).take_while(|j| j + p <= last) {
            for component in 0..m {
                let weight = match layout.order_of(component) {
                    None => layout.weight(0.0, true),
                    Some(k) => layout.weight(self.order_frequency(&layout.orders[k], j, p), false),
                };
                for (a, da) in differences.iter().enumerate() {
                    for (b, db) in differences.iter().enumerate().take(a + 1) {
                        matrix.add(at(j + a, component), at(j + b, component), weight * da * db);
                    }
                }
            }
        }
        let ridge = RIDGE * 0.5 * layout.hat_diagonal;
        for i in 0..knots * m {
            matrix.add(i, i, ridge);
        }
        matrix.cholesky()?.solve(&mut rhs);
        let first_order = layout.first_order_component();
        for knot in keep_from.max(first)..keep_to.min(last + 1) {
            let values = &rhs[at(knot, 0)..at(knot, 0) + m];
            self.ready.push_back(Knot {
                sample: knot * layout.spacing,
                offset: if layout.offset { values[0] } else { 0.0 },
                envelopes: values[first_order..].chunks_exact(2).map(|ab| Complex::new(ab[1], ab[0])).collect(),
            });
        }
        Ok(())
    }
}

/// The coefficients of the p-th backward difference ∇^p (1, 2 or 3).
fn difference_coefficients(p: usize) -> Vec<f64> {
    match p {
        1 => vec![-1.0, 1.0],
        2 => vec![1.0, -2.0, 1.0],
        _ => vec![-1.0, 3.0, -3.0, 1.0],
    }
}

/// The Vold–Kalman solution of a record: every order's envelope at every sample.
#[derive(Debug, Clone, PartialEq)]
pub struct OrderEnvelopes {
    samples: usize,
    spacing: usize,
    orders: Vec<TrackedOrder>,
    knots: Vec<Knot>,
}

impl OrderEnvelopes {
    /// Samples of the record.
    pub fn len(&self) -> usize {
        self.samples
    }

    pub fn is_empty(&self) -> bool {
        self.samples == 0
    }

    pub fn orders(&self) -> &[TrackedOrder] {
        &self.orders
    }

    /// Samples between knots.
    pub fn knot_spacing(&self) -> usize {
        self.spacing
    }

    pub fn knots(&self) -> &[Knot] {
        &self.knots
    }

    fn between<T>(&self, sample: usize, value: impl Fn(&Knot) -> T) -> T
    where
        T: std::ops::Mul<f64, Output = T> + std::ops::Add<Output = T>,
    {
        let j = sample / self.spacing;
        let s = (sample - j * self.spacing) as f64 / self.spacing as f64;
        value(&self.knots[j]) * (1.0 - s) + value(&self.knots[j + 1]) * s
    }

    /// Complex envelope of order `k` (index into `orders`) at `sample`: amplitude and phase
    /// against sin(n·θ).
    pub fn envelope(&self, k: usize, sample: usize) -> Complex<f64> {
        self.between(sample, |knot| knot.envelopes[k])
    }

    pub fn amplitude(&self, k: usize, sample: usize) -> f64 {
        self.envelope(k, sample).norm()
    }

    /// Phase of order `k` against sin(n·θ) [rad], in (−π, π].
    pub fn phase(&self, k: usize, sample: usize) -> f64 {
        wrap_phase(self.envelope(k, sample).arg())
    }

    /// The tracked offset at `sample` (0 if it was not tracked).
    pub fn offset(&self, sample: usize) -> f64 {
        self.between(sample, |knot| knot.offset)
    }

    /// The order waveform of order `k` in time: its part of the signal, sample by sample,
    /// given the angle of its shaft at every sample.
    pub fn waveform(&self, k: usize, shaft_angle: &[f64]) -> Vec<f64> {
        let order = self.orders[k].order;
        shaft_angle
            .iter()
            .take(self.samples)
            .enumerate()
            .map(|(i, theta)| (self.envelope(k, i) * Complex::from_polar(1.0, order * theta)).im)
            .collect()
    }
}

/// Vold–Kalman envelopes of `orders` in `signal` sampled at `sample_rate` [Hz], with the angle
/// [rad] of every shaft at every sample (`angles[shaft][sample]`), solved block-wise.
pub fn vold_kalman(
    signal: &[f64],
    sample_rate: f64,
    angles: &[&[f64]],
    orders: &[TrackedOrder],
    config: &VkfConfig,
) -> Result<OrderEnvelopes, AnalysisError> {
    for angle in angles {
        if angle.len() != signal.len() {
            return Err(AnalysisError::LengthMismatch { what: "angle", expected: signal.len(), found: angle.len() });
        }
    }
    let max_order_frequency =
        max_or_nan(orders.iter().filter_map(|o| angles.get(o.shaft).map(|a| (o.order, a))).map(|(order, angle)| {
            let step = max_or_nan(angle.windows(2).map(|w| (w[1] - w[0]).abs()));
            order * step * sample_rate / (2.0 * std::f64::consts::PI)
        }));
    let mut solver = BlockVoldKalman::new(config, sample_rate, orders, max_order_frequency)?;
    if angles.len() < solver.layout.shafts {
        return Err(AnalysisError::BadConfig(format!(
            "orders of {} shafts but {} angle signals",
            solver.layout.shafts,
            angles.len()
        )));
    }
    let mut at = vec![0.0; solver.layout.shafts];
    let mut knots = Vec::new();
    for (i, &y) in signal.iter().enumerate() {
        for (slot, angle) in at.iter_mut().zip(angles) {
            *slot = angle[i];
        }
        solver.push(y, &at)?;
        knots.extend(solver.drain());
    }
    knots.extend(solver.finish()?);
    Ok(OrderEnvelopes { samples: signal.len(), spacing: solver.knot_spacing(), orders: orders.to_vec(), knots })
}

/// Vold–Kalman order tracks of orders 1..=`orders` of a recorded signal, in the shape of the
/// STFT tracker's: a row every `hop` samples from the first, the rotor speed [rev/min]
/// averaged over a centred 0.25 s (the regime table's speed axis, docs/model.md §6a). The
/// rotor angle is `angle` or, if `None`, the speed [rad/s] integrated from 0.
pub fn vkf_order_tracks(
    time: &[f64],
    signal: &[f64],
    speed: &[f64],
    angle: Option<&[f64]>,
    orders: usize,
    hop: usize,
    config: &VkfConfig,
) -> Result<OrderTracks, AnalysisError> {
    if hop == 0 {
        return Err(AnalysisError::BadConfig("hop 0 (needs at least 1 sample)".into()));
    }
    if orders == 0 {
        return Err(AnalysisError::BadConfig("no orders to track (orders = 0)".into()));
    }
    for (what, column) in [("signal", signal), ("speed", speed)] {
        if column.len() != time.len() {
            return Err(AnalysisError::LengthMismatch { what, expected: time.len(), found: column.len() });
        }
    }
    let sample_rate = sample_rate_of(time)?;
    if let Some(index) = speed.iter().position(|v| !v.is_finite()) {
        return Err(AnalysisError::NonFinite { what: "speed", index });
    }
    let angle = &*measured_or_integrated(time, speed, angle);
    let envelopes = vold_kalman(signal, sample_rate, &[angle], &TrackedOrder::first_orders(orders), config)?;
    let rpm = centred_average(time, speed, 0.125);
    let rows: Vec<usize> = (0..time.len()).step_by(hop).collect();
    let mut tracks = OrderTracks {
        time: rows.iter().map(|&i| time[i]).collect(),
        rpm: rows.iter().map(|&i| rad_s_to_rpm(rpm[i])).collect(),
        amp: Vec::with_capacity(orders),
        phase: Vec::with_capacity(orders),
    };
    for k in 0..orders {
        tracks.amp.push(rows.iter().map(|&i| envelopes.amplitude(k, i)).collect());
        tracks.phase.push(rows.iter().map(|&i| envelopes.phase(k, i)).collect());
    }
    Ok(tracks)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Orders 1 and 2 of a steady shaft with an offset, exactly in the model: every knot
    /// reads them.
    #[test]
    fn steady_orders_are_read_exactly() {
        let fs = 512.0;
        let omega = 2.0 * std::f64::consts::PI * 7.3;
        let angle: Vec<f64> = (0..4096).map(|i| omega * i as f64 / fs).collect();
        let signal: Vec<f64> =
            angle.iter().map(|t| 2.0 + 0.8 * (t + 0.4).sin() + 0.3 * (2.0 * t - 1.1).sin()).collect();
        let envelopes =
            vold_kalman(&signal, fs, &[&angle], &TrackedOrder::first_orders(2), &VkfConfig::default()).unwrap();
        for i in (0..signal.len()).step_by(97) {
            assert!((envelopes.amplitude(0, i) - 0.8).abs() < 1e-6, "{i}");
            assert!((envelopes.phase(0, i) - 0.4).abs() < 1e-6, "{i}");
            assert!((envelopes.amplitude(1, i) - 0.3).abs() < 1e-6, "{i}");
            assert!((envelopes.phase(1, i) + 1.1).abs() < 1e-6, "{i}");
            assert!((envelopes.offset(i) - 2.0).abs() < 1e-6, "{i}");
        }
        let wave = envelopes.waveform(1, &angle);
        assert!((wave[1000] - 0.3 * (2.0 * angle[1000] - 1.1).sin()).abs() < 1e-6);
    }

    /// Knots every L samples solve the same problem as a knot at every sample (the classic
    /// Vold–Kalman), to well within what any acceptance asks, at a rate where the classic one
    /// is still well conditioned.
    #[test]
    fn knots_change_nothing_measurable_against_the_sample_rate_solve() {
        let fs = 256.0;
        let n = 2048;
        let angle: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                2.0 * std::f64::consts::PI * (6.0 * t - 0.2 * t * t)
            })
            .collect();
        let signal: Vec<f64> = angle
            .iter()
            .enumerate()
            .map(|(i, a)| {
                let t = i as f64 / fs;
                (1.0 + 0.3 * (0.4 * t).sin()) * (a + 0.2).sin() + 0.5 * (3.0 * a).cos() + 0.05 * (97.0 * t).sin()
            })
            .collect();
        let solve = |spacing| {
            let config =
                VkfConfig { bandwidth: Bandwidth::Constant(2.0), knot_spacing: Some(spacing), ..VkfConfig::default() };
            vold_kalman(&signal, fs, &[&angle], &TrackedOrder::first_orders(3), &config).unwrap()
        };
        let (exact, knotted) = (solve(1), solve(2));
        let automatic = vold_kalman(
            &signal,
            fs,
            &[&angle],
            &TrackedOrder::first_orders(3),
            &VkfConfig { bandwidth: Bandwidth::Constant(2.0), ..VkfConfig::default() },
        )
        .unwrap();
        assert!(automatic.knot_spacing() > 1);
        for i in 200..n - 200 {
            for k in 0..3 {
                let e = exact.envelope(k, i);
                for other in [&knotted, &automatic] {
                    let d = (other.envelope(k, i) - e).norm();
                    assert!(d < 2e-3, "sample {i}, order {}: {d}", k + 1);
                }
            }
        }
    }

    /// A block-wise solve equals one solve over the whole record away from nothing but
    /// rounding: the overlap is long enough for the filter's memory to have died out.
    #[test]
    fn blocks_agree_with_one_solve() {
        let fs = 128.0;
        let n = 20_000;
        let angle: Vec<f64> = (0..n).map(|i| 2.0 * std::f64::consts::PI * 3.1 * i as f64 / fs).collect();
        let signal: Vec<f64> = angle
            .iter()
            .enumerate()
            .map(|(i, a)| (1.0 + 0.5 * (i as f64 * 0.002).sin()) * a.sin() + 0.1 * ((i * i) as f64 * 1e-5).sin())
            .collect();
        let config = VkfConfig { knot_spacing: Some(4), ..VkfConfig::default() };
        let orders = TrackedOrder::first_orders(2);
        let blocks = vold_kalman(&signal, fs, &[&angle], &orders, &config).unwrap();
        let mut solver = BlockVoldKalman::new(&config, fs, &orders, 0.0).unwrap();
        let (block, overlap) = solver.block_knots();
        assert!(n / 4 > 2 * block, "the record must span several blocks");
        // One block over everything: the same solver with a block longer than the record.
        solver.block = n;
        solver.overlap = overlap;
        for (y, a) in signal.iter().zip(&angle) {
            solver.push(*y, &[*a]).unwrap();
        }
        let whole = solver.finish().unwrap();
        assert_eq!(whole.len(), blocks.knots().len());
        let worst = max_or_nan(
            whole
                .iter()
                .zip(blocks.knots())
                .flat_map(|(a, b)| a.envelopes.iter().zip(&b.envelopes).map(|(x, y)| (x - y).norm())),
        );
        assert!(worst < 1e-6, "{worst}");
    }

    #[test]
    fn bad_settings_are_errors() {
        let orders = TrackedOrder::first_orders(1);
        for config in [
            VkfConfig { filter_order: 0, ..VkfConfig::default() },
            VkfConfig { filter_order: 4, ..VkfConfig::default() },
            VkfConfig { bandwidth: Bandwidth::Constant(0.0), ..VkfConfig::default() },
            VkfConfig { bandwidth: Bandwidth::PercentOfOrder { percent: 5.0, min_hz: 0.0 }, ..VkfConfig::default() },
            VkfConfig { knot_spacing: Some(0), ..VkfConfig::default() },
        ] {
            assert!(BlockVoldKalman::new(&config, 100.0, &orders, 10.0).is_err(), "{config:?}");
        }
        let mut solver = BlockVoldKalman::new(&VkfConfig::default(), 100.0, &orders, 10.0).unwrap();
        assert!(solver.push(f64::NAN, &[0.0]).is_err());
        assert!(solver.push(1.0, &[0.0, 1.0]).is_err());
        assert!(solver.finish().is_err(), "no samples");
        assert!(vold_kalman(&[1.0; 10], 100.0, &[&[0.0; 9]], &orders, &VkfConfig::default()).is_err());
    }
}
