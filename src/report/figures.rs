//! The report's figures (PNG): the paper's Figs 3a/10, 3b, 4/12, 11 and 9 for this model, and
//! two of computed order tracking (docs/model.md §6): order spectra of two regimes and
//! the rpm–order map.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::plot::{
    colour_bar, draw_axes, draw_legend, padded_range, plot_error, slice_extremes, text, RegimeBands, SIZE_WIDE,
};
use super::tables::{tracks_of, Tables};
use super::{Run, Runs};
use crate::analysis::angle_domain::{
    order_spectrum_between, resample_to_angle, rpm_order_map, AngleResampling, AngleSignal, SpectrumWindow,
};
use crate::analysis::regimes::ContactKind;
use crate::analysis::stft::{spectrogram, to_db, StftConfig};
use crate::analytic::QuasiLinear;
use crate::model::{rad_s_to_rpm, ClearanceModel};
use crate::paper::PaperComparison;

/// The speed axis of every speed plot [rev/min] (the stop starts at 1050).
const RPM_AXIS: (f64, f64) = (0.0, 1100.0);
/// Highest frequency of the STFT map [Hz]: order 5 at 1000 rev/min is 83 Hz.
const STFT_MAX_HZ: f64 = 100.0;
/// The STFT map's colour scale [dB re 1.0]: the T̄ orders lie between ≈ 0.003 and 16.
const STFT_DB_RANGE: (f64, f64) = (-50.0, 20.0);
/// Orders drawn in the order-track figure and marked on the STFT map.
const TRACKED_ORDERS: usize = 3;
const MARKED_ORDERS: usize = 5;
/// The order axis of the angle-domain figures: the T̄ orders above 10 are below 10⁻³.
const MAX_ORDER: f64 = 10.0;
/// Revolutions per frame of the rpm–order map (order resolution 1/8) and between frames.
const MAP_REVOLUTIONS: usize = 8;
const MAP_HOP_REVOLUTIONS: usize = 1;
/// Samples per second of the closed form in the envelope figure.
const CLOSED_FORM_RATE: f64 = 2048.0;

const AVERAGED_SPEED: &str = "rotor speed Ω1 [rev/min] (0.25 s average)";

const CURVE_COLOURS: [RGBColor; 5] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

fn new_figure(path: &Path, size: (u32, u32)) -> Result<Area<'_>, String> {
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error)?;
    Ok(root)
}

/// A speed-axis chart with a linear y axis, its mesh drawn and the regimes shaded.
fn speed_chart<'a, 'b>(
    area: &'a Area<'b>,
    caption: &str,
    x_desc: &str,
    y_desc: &str,
    y_range: (f64, f64),
    regimes: Option<&RegimeBands>,
) -> Result<SpeedChart<'a, 'b>, String> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, text(22))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(70)
        .build_cartesian_2d(RPM_AXIS.0..RPM_AXIS.1, y_range.0..y_range.1)
        .map_err(plot_error)?;
    draw_axes(&mut chart, x_desc, y_desc, true)?;
    if let Some(regimes) = regimes {
        regimes.draw(&mut chart, y_range, y_range.1 - 0.01 * (y_range.1 - y_range.0))?;
    }
    Ok(chart)
}

/// Slices of the speed axis for dense curves: 1100 rev/min / 300 ≈ 3.7 rev/min ≈ 0.07 s of the
/// stop, so that every slice holds at least one period of the 23 Hz resonance and its extremes
/// span the full swing.
const CURVE_SLICES: usize = 300;

type SpeedChart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// A dense oscillating curve over the speed axis, drawn as the band its oscillation fills.
fn draw_swing(
    chart: &mut SpeedChart,
    points: impl IntoIterator<Item = (f64, f64)>,
    colour: RGBColor,
    label: &str,
) -> Result<(), String> {
    let extremes = slice_extremes(points, RPM_AXIS, CURVE_SLICES);
    let outline: Vec<(f64, f64)> =
        extremes.iter().map(|&(x, _, hi)| (x, hi)).chain(extremes.iter().rev().map(|&(x, lo, _)| (x, lo))).collect();
    chart
        .draw_series(std::iter::once(Polygon::new(outline, colour.mix(0.85).filled())))
        .map_err(plot_error)?
        .label(label)
        .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 16, y + 6)], colour.mix(0.85).filled()));
    Ok(())
}

fn legend_line(colour: RGBColor) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
}

/// Fig 3a/10: T̄ against speed with the regimes shaded.
fn torque_vs_speed(run: &Run, regimes: &RegimeBands, path: &Path) -> Result<(), String> {
    let root = new_figure(path, SIZE_WIDE)?;
    let t_norm = run.column("T_norm");
    let y_range = padded_range(t_norm.iter().copied(), 0.06);
    let mut chart = speed_chart(
        &root,
        "Fig 3a/10 — normalized shaft torque vs speed (method B, exact events)",
        AVERAGED_SPEED,
        "T / Tr [–]",
        y_range,
        Some(regimes),
    )?;
    draw_swing(
        &mut chart,
        run.rpm.iter().copied().zip(t_norm.iter().copied()),
        CURVE_COLOURS[0],
        "T / Tr (its swing)",
    )?;
    draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    root.present().map_err(plot_error)
}

/// Fig 11: δ/b against speed with the contact boundaries ±1.
fn twist_vs_speed(run: &Run, regimes: &RegimeBands, path: &Path) -> Result<(), String> {
    let root = new_figure(path, SIZE_WIDE)?;
    let b = run.recording.b;
    let twist: Vec<f64> = run.column("delta").iter().map(|d| d / b).collect();
    let y_range = padded_range(twist.iter().copied().chain([-1.0, 1.0]), 0.06);
    let mut chart = speed_chart(
        &root,
        "Fig 11 — relative twist δ/b vs speed (|δ/b| < 1: no contact)",
        AVERAGED_SPEED,
        "δ / b [–]",
        y_range,
        Some(regimes),
    )?;
    draw_swing(&mut chart, run.rpm.iter().copied().zip(twist.iter().copied()), CURVE_COLOURS[0], "δ / b (its swing)")?;
    let boundary = CURVE_COLOURS[1];
    for level in [-1.0, 1.0] {
        chart
            .draw_series(LineSeries::new([(RPM_AXIS.0, level), (RPM_AXIS.1, level)], boundary.stroke_width(2)))
            .map_err(plot_error)?;
    }
    chart
        .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
        .map_err(plot_error)?
        .label("δ = ±b (contact boundaries)")
        .legend(legend_line(boundary));
    draw_legend(&mut chart, SeriesLabelPosition::LowerLeft)?;
    root.present().map_err(plot_error)
}

/// Fig 4/12: order tracks n = 1..3 of T̄ against speed (log scale), regimes shaded.
fn order_tracks_vs_speed(
    run: &Run,
    regimes: &RegimeBands,
    separated_above_rpm: f64,
    path: &Path,
) -> Result<(), String> {
    let tracks = tracks_of(run, &run.column("T_norm"))?;
    let root = new_figure(path, SIZE_WIDE)?;
    let (y0, y1) = (1e-3, 20.0);
    let mut chart = ChartBuilder::on(&root)
        .caption("Fig 4/12 — order tracks of T/Tr (4096-pt Hamming STFT, 5 Hz band per order)", text(22))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(70)
        .build_cartesian_2d(RPM_AXIS.0..RPM_AXIS.1, (y0..y1).log_scale())
        .map_err(plot_error)?;
    draw_axes(&mut chart, "rotor speed Ω1 [rev/min] (frame average)", "order amplitude of T / Tr [–]", true)?;
    regimes.draw(&mut chart, (y0, y1), y1 * 0.9)?;
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(RPM_AXIS.0, y0), (separated_above_rpm, y1)],
            BLACK.mix(0.12).filled(),
        )))
        .map_err(plot_error)?
        .label(format!("below {separated_above_rpm:.0} rev/min: orders share a band"))
        .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 16, y + 6)], BLACK.mix(0.12).filled()));
    for n in 1..=TRACKED_ORDERS {
        let colour = CURVE_COLOURS[n - 1];
        let track = tracks.order(n).unwrap_or(&[]);
        let points = tracks.rpm.iter().copied().zip(track.iter().copied()).filter(|(_, a)| a.is_finite() && *a > 0.0);
        chart
            .draw_series(LineSeries::new(points, colour.stroke_width(2)))
            .map_err(plot_error)?
            .label(format!("order {n}"))
            .legend(legend_line(colour));
    }
    draw_legend(&mut chart, SeriesLabelPosition::LowerLeft)?;
    root.present().map_err(plot_error)
}

/// Fig 3b: the STFT map of T̄, frequency against time, dB re 1.0, with the order lines n·f1.
fn stft_map(run: &Run, resonance_hz: f64, path: &Path) -> Result<(), String> {
    let config = StftConfig::default();
    let time = run.column("time");
    let t_norm = run.column("T_norm");
    let map = spectrogram(&time, &t_norm, &config, Some(STFT_MAX_HZ)).map_err(|e| e.to_string())?;
    let rate = run.recording.rate;
    let half_hop = 0.5 * config.hop as f64 / rate;
    let half_bin = 0.5 * rate / config.window_len as f64;
    let t_end = time.last().copied().unwrap_or(1.0);

    let root = new_figure(path, SIZE_WIDE)?;
    let (plot_area, bar_area) = root.split_horizontally(SIZE_WIDE.0 - 130);
    let mut chart = ChartBuilder::on(&plot_area)
        .caption("Fig 3b — STFT of T/Tr (4096-pt Hamming, hop 98), amplitude in dB re 1.0", text(22))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..t_end, 0.0..STFT_MAX_HZ)
        .map_err(plot_error)?;
    draw_axes(&mut chart, "time [s] (the rotor slows from 1050 rev/min to rest)", "frequency [Hz]", false)?;
    let (db_lo, db_hi) = STFT_DB_RANGE;
    let cells = map.time.iter().zip(&map.amplitude).flat_map(|(&t, column)| {
        map.frequency.iter().zip(column).map(move |(&f, &a)| {
            let colour = ViridisRGB::get_color_normalized(to_db(a).clamp(db_lo, db_hi), db_lo, db_hi);
            Rectangle::new([(t - half_hop, f - half_bin), (t + half_hop, f + half_bin)], colour.filled())
        })
    });
    chart.draw_series(cells).map_err(plot_error)?;
    // Order lines n·f1 from the frame-averaged speed (as the order tracker places its bands).
    let omega1 = run.column("omega1");
    let frame_speed: Vec<(f64, f64)> = map
        .time
        .iter()
        .map(|&t| {
            let centre = ((t * rate).round() as usize).min(omega1.len().saturating_sub(1));
            let lo = centre.saturating_sub(config.centre_offset());
            let hi = (lo + config.window_len).min(omega1.len());
            (t, omega1[lo..hi].iter().sum::<f64>() / (hi - lo).max(1) as f64 / (2.0 * std::f64::consts::PI))
        })
        .collect();
    for n in 1..=MARKED_ORDERS {
        let line = frame_speed.iter().map(|&(t, f1)| (t, n as f64 * f1)).filter(|&(_, f)| f <= STFT_MAX_HZ);
        chart.draw_series(DashedLineSeries::new(line, 6, 6, WHITE.mix(0.7).stroke_width(1))).map_err(plot_error)?;
        if let Some(&(t, f1)) = frame_speed.iter().find(|&&(_, f1)| n as f64 * f1 <= 0.95 * STFT_MAX_HZ) {
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("n = {n}"),
                    (t + 0.1, n as f64 * f1 + 1.5),
                    text(15).color(&WHITE),
                )))
                .map_err(plot_error)?;
        }
    }
    // The torsional resonance ωn/2π, where each order line meets the growth of the response.
    let resonance = [(0.0, resonance_hz), (t_end, resonance_hz)];
    chart.draw_series(DashedLineSeries::new(resonance, 10, 6, RED.stroke_width(2))).map_err(plot_error)?;
    chart
        .draw_series(std::iter::once(Text::new(
            format!("ωn/2π = {resonance_hz:.1} Hz"),
            (0.75 * t_end, resonance_hz + 1.5),
            text(15).color(&WHITE),
        )))
        .map_err(plot_error)?;
    colour_bar(&bar_area, (db_lo, db_hi), "dB re 1.0")?;
    root.present().map_err(plot_error)
}

/// Fig 9: the quasi-linear closed form θa1/b and its torque, with the envelope ±E, against speed.
fn envelope(runs: &Runs, path: &Path) -> Result<(), String> {
    let mut params = runs.params.clone();
    params.clearance = ClearanceModel::None;
    let closed_form = QuasiLinear::from_params(&params).map_err(|e| e.to_string())?;
    let d = params.derived();
    let b = params.b;
    let samples = (closed_form.stop_time() * CLOSED_FORM_RATE) as usize;
    let points: Vec<(f64, f64, f64)> = (0..samples)
        .map(|k| {
            let t = k as f64 / CLOSED_FORM_RATE;
            let (theta, env) = closed_form.theta_a1_and_envelope(t);
            (rad_s_to_rpm(closed_form.rotor_speed(t)), theta, env)
        })
        .collect();

    let root = new_figure(path, (SIZE_WIDE.0, 900))?;
    let (upper, lower) = root.split_vertically(450);
    let mean_torque = closed_form.mean_torque() / d.tr;
    // θa1 twists the shaft against the flywheel: T = mean − K12·θa1 (θa2 ≈ 0).
    let to_torque = d.k12 / d.tr;
    let panels: [(&Area, &str, &str, f64, f64, &str); 2] = [
        (
            &upper,
            "Fig 9a — quasi-linear closed form (no clearance, C12 = cp = 0): θa1/b and envelope ±E/b",
            "θa1 / b [–]",
            1.0 / b,
            0.0,
            "θa1 / b (its swing)",
        ),
        (
            &lower,
            "Fig 9b — its shaft torque T/Tr and envelope mean ± K12·E/Tr",
            "T / Tr [–]",
            -to_torque,
            mean_torque,
            "T / Tr (its swing)",
        ),
    ];
    for (area, caption, y_desc, scale, offset, name) in panels {
        let curve: Vec<(f64, f64)> = points.iter().map(|&(rpm, theta, _)| (rpm, offset + scale * theta)).collect();
        let upper_envelope: Vec<(f64, f64)> =
            points.iter().map(|&(rpm, _, e)| (rpm, offset + scale.abs() * e)).collect();
        let lower_envelope: Vec<(f64, f64)> =
            points.iter().map(|&(rpm, _, e)| (rpm, offset - scale.abs() * e)).collect();
        let y_range = padded_range(upper_envelope.iter().chain(&lower_envelope).map(|p| p.1), 0.05);
        let mut chart = speed_chart(area, caption, "mean rotor speed Ω0 − Λt [rev/min]", y_desc, y_range, None)?;
        draw_swing(&mut chart, curve, CURVE_COLOURS[0], name)?;
        let envelope_colour = CURVE_COLOURS[1];
        for (i, line) in [upper_envelope, lower_envelope].into_iter().enumerate() {
            let series =
                chart.draw_series(LineSeries::new(line, envelope_colour.stroke_width(2))).map_err(plot_error)?;
            if i == 0 {
                series.label("envelope (Eqs 27, 28)").legend(legend_line(envelope_colour));
            }
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    root.present().map_err(plot_error)
}

/// T̄ of the run resampled to rotor angle (64 samples per revolution, down to 30 rev/min).
fn t_norm_by_angle(run: &Run) -> Result<AngleSignal, String> {
    let theta1 = run.column("theta1");
    resample_to_angle(
        &run.column("time"),
        &run.column("T_norm"),
        &run.column("omega1"),
        Some(&theta1),
        &AngleResampling::default(),
    )
    .map_err(|e| e.to_string())
}

/// The order spectra (flat-top window) of T̄ over the first full-contact regime and the
/// double-sided one: sharp orders in the first, the impacts' broadband floor in the second.
fn order_spectra(run: &Run, regimes: &PaperComparison, path: &Path) -> Result<(), String> {
    let by_angle = t_norm_by_angle(run)?;
    let first_of = |kind: ContactKind| regimes.rows().find(|(r, _)| r.kind == kind && !r.startup);
    let first_regimes = [first_of(ContactKind::FullContact), first_of(ContactKind::DoubleSided)];
    let root = new_figure(path, SIZE_WIDE)?;
    let (y0, y1) = (1e-4, 20.0);
    let mut chart = ChartBuilder::on(&root)
        .caption("Order spectra of T/Tr over two regimes (resampled to rotor angle, flat-top window)", text(22))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..MAX_ORDER, (y0..y1).log_scale())
        .map_err(plot_error)?;
    draw_axes(&mut chart, "order of the rotor speed", "amplitude of T / Tr [–]", true)?;
    for (i, (row, paper)) in first_regimes.iter().flatten().enumerate() {
        let spectrum = order_spectrum_between(&by_angle, (row.t_start, row.t_end), SpectrumWindow::FlatTop)
            .map_err(|e| e.to_string())?;
        let colour = CURVE_COLOURS[i];
        let points = spectrum
            .order
            .iter()
            .zip(&spectrum.amplitude)
            .filter(|(o, _)| **o <= MAX_ORDER)
            .map(|(&o, &a)| (o, a.max(y0)));
        let label =
            paper.map_or_else(|| row.kind.label().to_string(), |p| format!("{} ({})", p.label, row.kind.label()));
        chart
            .draw_series(LineSeries::new(points, colour.stroke_width(2)))
            .map_err(plot_error)?
            .label(format!(
                "{label}, {:.0}-{:.0} rev/min, {} revolutions",
                row.rpm_start, row.rpm_end, spectrum.revolutions
            ))
            .legend(legend_line(colour));
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    root.present().map_err(plot_error)
}

/// The rpm–order map of T̄ (8-revolution Hann frames, dB re 1.0), with the torsional
/// resonance ωn/2π as the curve order = 60·fn / rpm that the orders cross.
fn rpm_order_map_figure(run: &Run, resonance_hz: f64, path: &Path) -> Result<(), String> {
    let by_angle = t_norm_by_angle(run)?;
    let map = rpm_order_map(&by_angle, MAP_REVOLUTIONS, MAP_HOP_REVOLUTIONS, MAX_ORDER).map_err(|e| e.to_string())?;
    let root = new_figure(path, SIZE_WIDE)?;
    let (plot_area, bar_area) = root.split_horizontally(SIZE_WIDE.0 - 130);
    let mut chart = ChartBuilder::on(&plot_area)
        .caption("RPM-order map of T/Tr (resampled to rotor angle, 8-revolution Hann frames), dB re 1.0", text(22))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(70)
        .build_cartesian_2d(RPM_AXIS.0..RPM_AXIS.1, 0.0..MAX_ORDER)
        .map_err(plot_error)?;
    draw_axes(&mut chart, "rotor speed Ω1 [rev/min] (frame average)", "order", false)?;
    let (db_lo, db_hi) = STFT_DB_RANGE;
    let half_bin = 0.5 / map.revolutions as f64;
    // Each frame spans half-way to its neighbours on the speed axis.
    let edge = |i: usize, j: usize| 0.5 * (map.rpm[i] + map.rpm[j]);
    let last = map.rpm.len().saturating_sub(1);
    let cells = map.amplitude.iter().enumerate().flat_map(|(i, row)| {
        let (high, low) =
            (if i == 0 { map.rpm[0] } else { edge(i - 1, i) }, if i == last { map.rpm[last] } else { edge(i, i + 1) });
        map.order.iter().zip(row).map(move |(&order, &a)| {
            let colour = ViridisRGB::get_color_normalized(to_db(a).clamp(db_lo, db_hi), db_lo, db_hi);
            Rectangle::new([(low, order - half_bin), (high, order + half_bin)], colour.filled())
        })
    });
    chart.draw_series(cells).map_err(plot_error)?;
    let resonance = (1..=400)
        .map(|i| RPM_AXIS.1 * i as f64 / 400.0)
        .map(|rpm| (rpm, 60.0 * resonance_hz / rpm))
        .filter(|&(_, o)| o <= MAX_ORDER);
    chart.draw_series(DashedLineSeries::new(resonance, 10, 6, RED.stroke_width(2))).map_err(plot_error)?;
    chart
        .draw_series(std::iter::once(Text::new(
            format!("order · f1 = ωn/2π = {resonance_hz:.1} Hz"),
            (270.0, 6.4),
            text(15).color(&WHITE),
        )))
        .map_err(plot_error)?;
    colour_bar(&bar_area, (db_lo, db_hi), "dB re 1.0")?;
    root.present().map_err(plot_error)
}

/// Draws every figure into `dir`; returns the files written.
pub fn draw_all(runs: &Runs, tables: &Tables, dir: &Path) -> Result<Vec<PathBuf>, String> {
    let regimes = RegimeBands::of(&tables.table_4.method_b.regimes);
    let file = |name: &str| dir.join(name);
    let files = [
        file("fig_torque_vs_speed.png"),
        file("fig_stft.png"),
        file("fig_order_tracks.png"),
        file("fig_twist_vs_speed.png"),
        file("fig_envelope.png"),
        file("fig_order_spectra.png"),
        file("fig_rpm_order_map.png"),
    ];
    let resonance_hz = runs.params.derived().omega_n / (2.0 * std::f64::consts::PI);
    torque_vs_speed(&runs.method_b, &regimes, &files[0])?;
    stft_map(&runs.method_b, resonance_hz, &files[1])?;
    order_tracks_vs_speed(&runs.method_b, &regimes, tables.table_2.separated_above_rpm, &files[2])?;
    twist_vs_speed(&runs.method_b, &regimes, &files[3])?;
    envelope(runs, &files[4])?;
    order_spectra(&runs.method_b, &tables.table_4.method_b.regimes, &files[5])?;
    rpm_order_map_figure(&runs.method_b, resonance_hz, &files[6])?;
    Ok(files.to_vec())
}
