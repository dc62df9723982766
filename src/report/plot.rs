//! Plotting helpers shared by the figures: the font, the regime shading and the speed axis.

use std::sync::OnceLock;

use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::analysis::regimes::ContactKind;
use crate::paper::PaperComparison;

/// The TTF the figures' text is drawn with (Debian's fonts-dejavu-core, installed by scripts/setup.sh).
pub const FONT_PATH: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
/// The family name the font is registered under.
pub const FONT: &str = "sans-serif";

/// Registers [`FONT_PATH`] once per process (plotters keeps fonts in a global table and needs
/// the bytes for the life of the program, so they are leaked once).
pub fn register_font() -> Result<(), String> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            let bytes = std::fs::read(FONT_PATH).map_err(|e| {
                format!("the report's figures need the font {FONT_PATH} ({e}); install Debian's fonts-dejavu-core (scripts/setup.sh does)")
            })?;
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            plotters::style::register_font(FONT, FontStyle::Normal, bytes)
                .map_err(|_| format!("{FONT_PATH} is not a usable TrueType font"))
        })
        .clone()
}

/// Any plotters error as text.
pub fn plot_error<E: std::fmt::Display>(e: E) -> String {
    format!("plotting: {e}")
}

/// A tick label with no more digits than it needs (10, 2.5, 0.25).
pub fn tick_label(value: &f64) -> String {
    format!("{}", (value * 1000.0).round() / 1000.0)
}

/// Draws a chart's axes in the report's style: labelled, rounded tick labels, no minor grid
/// (and no grid at all when `grid` is false, e.g. under a colour map).
pub fn draw_axes<X, Y>(
    chart: &mut ChartContext<BitMapBackend, Cartesian2d<X, Y>>,
    x_desc: &str,
    y_desc: &str,
    grid: bool,
) -> Result<(), String>
where
    X: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
{
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&tick_label)
        .y_label_formatter(&tick_label)
        .label_style(text(15))
        .axis_desc_style(text(17))
        .light_line_style(WHITE.mix(0.0));
    if !grid {
        mesh.disable_mesh();
    }
    mesh.draw().map_err(plot_error)
}

pub fn text(size: u32) -> TextStyle<'static> {
    (FONT, size).into_font().into()
}

pub const SIZE_WIDE: (u32, u32) = (1100, 600);

/// Fill colours of the contact kinds (light, so the curves stay readable on top).
pub fn kind_colour(kind: ContactKind) -> RGBAColor {
    match kind {
        ContactKind::FullContact => RGBColor(200, 230, 200).mix(0.45),
        ContactKind::SingleSided => RGBColor(255, 190, 90).mix(0.45),
        ContactKind::DoubleSided => RGBColor(240, 110, 110).mix(0.45),
    }
}

/// A regime as a speed interval [rev/min] (low, high), with its kind and label.
#[derive(Clone, Debug)]
pub struct Band {
    pub rpm_low: f64,
    pub rpm_high: f64,
    pub kind: ContactKind,
    pub startup: bool,
}

/// The regime bands of a table and the named boundaries ΩA…ΩF (speed where each of the paper's
/// six regimes starts; ΩA is the start of the first).
pub struct RegimeBands {
    pub bands: Vec<Band>,
    pub boundaries: Vec<(&'static str, f64)>,
}

impl RegimeBands {
    pub fn of(regimes: &PaperComparison) -> RegimeBands {
        let bands = regimes
            .table
            .rows
            .iter()
            .map(|r| Band {
                rpm_low: r.rpm_end.min(r.rpm_start),
                rpm_high: r.rpm_end.max(r.rpm_start),
                kind: r.kind,
                startup: r.startup,
            })
            .collect();
        let names = ["ΩA", "ΩB", "ΩC", "ΩD", "ΩE", "ΩF"];
        let boundaries = regimes
            .paper_regime_rows()
            .map_or_else(Vec::new, |rows| names.iter().zip(rows).map(|(&n, r)| (n, r.rpm_start)).collect());
        RegimeBands { bands, boundaries }
    }

    /// Shades every regime over the chart's height `y_range`, with one legend entry per
    /// contact kind, and marks ΩA…ΩF with dashed lines, their names at height `label_y`.
    pub fn draw<Y: Ranged<ValueType = f64>>(
        &self,
        chart: &mut ChartContext<BitMapBackend, Cartesian2d<RangedCoordf64, Y>>,
        y_range: (f64, f64),
        label_y: f64,
    ) -> Result<(), String> {
        let (y0, y1) = y_range;
        for kind in [ContactKind::FullContact, ContactKind::SingleSided, ContactKind::DoubleSided] {
            let colour = kind_colour(kind);
            let bands = self.bands.iter().filter(move |b| b.kind == kind);
            chart
                .draw_series(bands.map(|b| Rectangle::new([(b.rpm_low, y0), (b.rpm_high, y1)], colour.filled())))
                .map_err(plot_error)?
                .label(kind.label())
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 16, y + 6)], colour.filled()));
        }
        for (i, &(name, rpm)) in self.boundaries.iter().enumerate() {
            chart
                .draw_series(DashedLineSeries::new([(rpm, y0), (rpm, y1)], 4, 4, BLACK.mix(0.5).stroke_width(1)))
                .map_err(plot_error)?;
            // Neighbouring boundaries can be 20 rev/min apart: alternate the names' rows.
            let row_shift = if i % 2 == 1 { 22 } else { 0 };
            let style = text(16).color(&BLACK).pos(Pos::new(HPos::Center, VPos::Top));
            chart
                .draw_series(std::iter::once(EmptyElement::at((rpm, label_y)) + Text::new(name, (0, row_shift), style)))
                .map_err(plot_error)?;
        }
        Ok(())
    }
}

/// A dense curve reduced to its lowest and highest value in each of `slices` equal slices of
/// `x_range`: (slice centre, lowest, highest), in order of x, for the slices it enters. Filled
/// between, it shows what the full curve would at that resolution, without the moiré that
/// thousands of oscillations per pixel column give when the samples are joined one by one.
pub fn slice_extremes(
    points: impl IntoIterator<Item = (f64, f64)>,
    x_range: (f64, f64),
    slices: usize,
) -> Vec<(f64, f64, f64)> {
    let (x0, x1) = x_range;
    let mut extremes = vec![(f64::INFINITY, f64::NEG_INFINITY); slices];
    for (x, y) in points {
        if !(x.is_finite() && y.is_finite()) || x < x0 || x > x1 {
            continue;
        }
        let slice = (((x - x0) / (x1 - x0) * slices as f64) as usize).min(slices - 1);
        let (lo, hi) = &mut extremes[slice];
        *lo = lo.min(y);
        *hi = hi.max(y);
    }
    let width = (x1 - x0) / slices as f64;
    extremes
        .iter()
        .enumerate()
        .filter(|(_, (lo, hi))| lo <= hi)
        .map(|(i, &(lo, hi))| (x0 + width * (i as f64 + 0.5), lo, hi))
        .collect()
}

/// Min and max of finite values, widened by `margin` of the span on both sides.
pub fn padded_range(values: impl IntoIterator<Item = f64>, margin: f64) -> (f64, f64) {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = margin * (hi - lo).max(1e-12);
    (lo - pad, hi + pad)
}

/// The legend box at `position`, readable over the curves.
pub fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(text(16))
        .draw()
        .map_err(|e| plot_error(format!("{e:?}")))
}

/// A vertical viridis colour bar from `lo` to `hi` with its axis named `label`, in `area`
/// (the strip beside a map whose cells are coloured with the same scale).
pub fn colour_bar(area: &DrawingArea<BitMapBackend, Shift>, (lo, hi): (f64, f64), label: &str) -> Result<(), String> {
    let mut bar = ChartBuilder::on(area)
        .margin_top(60)
        .margin_bottom(60)
        .margin_right(10)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(plot_error)?;
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(label)
        .y_label_formatter(&tick_label)
        .label_style(text(14))
        .axis_desc_style(text(15))
        .draw()
        .map_err(plot_error)?;
    let steps = 140;
    let step = (hi - lo) / steps as f64;
    bar.draw_series((0..steps).map(|i| {
        let v = lo + step * i as f64;
        Rectangle::new([(0.0, v), (1.0, v + step)], ViridisRGB::get_color_normalized(v + 0.5 * step, lo, hi).filled())
    }))
    .map_err(plot_error)?;
    Ok(())
}
