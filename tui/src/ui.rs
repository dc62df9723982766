//! Drawing: the panels of the dashboard from the state of `App`. Nothing here computes
//! physics; it places numbers the plant and the tracker produced.

use brake_corner::numeric::max_or_nan;
use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Block, Chart, Clear, Dataset, GraphType, Paragraph, Widget};
use ratatui::Frame;

use brake_corner::analysis::regimes::ContactKind;
use brake_corner::model::ClearanceModel;

use crate::app::App;
use crate::tracker::ORDERS;

/// One colour per order, the same in the bars and in the tracks.
pub const ORDER_COLORS: [Color; ORDERS] = [Color::Cyan, Color::Red, Color::Green, Color::Yellow, Color::Magenta];
/// Speed axis of the panels [rev/min] (the stop starts at 1050).
pub const MAX_RPM: f64 = 1100.0;
/// Orders whose linear critical speed is marked.
pub const MARKED_ORDERS: [usize; 2] = [2, 3];
/// The order-track chart's range, in decades of T_norm.
const LOG_AMPLITUDE_RANGE: [f64; 2] = [-3.0, 1.0];

/// The contact panel is never narrower than its longest line, "regime  double-sided impacts".
pub const CONTACT_MIN_WIDTH: u16 = 30;

pub fn draw(frame: &mut Frame, app: &App) {
    let [top, charts, status] =
        Layout::vertical([Constraint::Length(9), Constraint::Min(8), Constraint::Length(1)]).areas(frame.area());
    // A quarter of the width for the contact panel, but room for its words at 80 columns;
    // the bars and the speed share the rest as 42 : 33.
    let contact_width = (top.width / 4).max(CONTACT_MIN_WIDTH).min(top.width);
    let [left, contact] = Layout::horizontal([Constraint::Fill(1), Constraint::Length(contact_width)]).areas(top);
    let [bars, speed] = Layout::horizontal([Constraint::Fill(42), Constraint::Fill(33)]).areas(left);
    let [torque, tracks] = Layout::horizontal([Constraint::Percentage(50), Constraint::Percentage(50)]).areas(charts);

    let (lag, rise) = app.bar_timing();
    frame.render_widget(
        OrderBars { now: &app.orders_now, peak: &app.orders_peak, timing: BarTiming { lag: Some(lag), rise } },
        bars,
    );
    let critical: Vec<(usize, f64)> = MARKED_ORDERS.iter().map(|&n| (n, app.critical_rpm(n))).collect();
    frame.render_widget(SpeedPanel { rpm: app.readout().rpm, critical: &critical }, speed);
    frame.render_widget(ContactPanel::of(app), contact);
    draw_torque_vs_speed(frame, app, &critical, torque);
    draw_order_tracks(frame, app, &critical, tracks);
    frame.render_widget(status_line(app), status);
    if app.show_help {
        draw_help(frame);
    }
}

/// A full scale for values up to `max`: 1, 2 or 5 times a power of ten.
pub fn nice_full_scale(max: f64) -> f64 {
    if !(max.is_finite() && max > 0.0) {
        return 1.0;
    }
    let decade = 10f64.powf(max.log10().floor());
    [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * decade).find(|&s| s >= max).unwrap_or(10.0 * decade)
}

/// The first of `candidates` that fits a border `width` cells wide (the last one if none).
pub fn fitting_title(width: u16, candidates: &[String]) -> String {
    let room = usize::from(width.saturating_sub(2));
    candidates.iter().find(|c| c.chars().count() <= room).or(candidates.last()).cloned().unwrap_or_default()
}

/// A duration as the panels state it: milliseconds below a second.
fn duration(seconds: f64) -> String {
    if seconds < 1.0 {
        format!("{:.0} ms", 1e3 * seconds)
    } else {
        format!("{seconds:.2} s")
    }
}

/// How the bars' tracker follows the signal, as the panel states it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BarTiming {
    /// How far a frame lags the newest sample [s].
    pub lag: Option<f64>,
    /// Time to 90 % of a step in amplitude, also the span holding 90 % of the weight [s].
    pub rise: Option<f64>,
}

impl BarTiming {
    /// The panel's title, from long to short.
    fn titles(&self) -> Vec<String> {
        match (self.lag.map(duration), self.rise.map(duration)) {
            (Some(lag), Some(rise)) => vec![
                format!(" Order tracks · T_norm · lag {lag} · 90 % of a step in {rise} "),
                format!(" Orders · lag {lag} · 90 % in {rise} "),
                format!(" Orders · 90 % in {rise} "),
            ],
            (Some(lag), None) => vec![format!(" Order tracks · T_norm · lag {lag} "), format!(" Orders · lag {lag} ")],
            _ => vec![" Order tracks · T_norm ".into(), " Orders ".into()],
        }
    }
}

/// Horizontal bars of the current order amplitudes, with a peak-hold marker.
pub struct OrderBars<'a> {
    pub now: &'a [f64; ORDERS],
    pub peak: &'a [f64; ORDERS],
    pub timing: BarTiming,
}

const PARTIAL_BLOCKS: [&str; 8] = [" ", "▏", "▎", "▍", "▌", "▋", "▊", "▉"];
const PEAK_MARK: &str = "┃";

impl OrderBars<'_> {
    pub fn full_scale(&self) -> f64 {
        let largest = max_or_nan(self.peak.iter().chain(self.now).copied().filter(|v| v.is_finite()));
        nice_full_scale(largest)
    }
}

fn format_amplitude(value: f64) -> String {
    if value.is_finite() {
        format!("{value:.3}")
    } else {
        "—".into()
    }
}

impl Widget for OrderBars<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let scale = self.full_scale();
        let bottom = [
            format!(" full scale {scale} · ┃ peak hold "),
            format!(" full scale {scale} · ┃ peak "),
            format!(" max {scale} "),
        ];
        let block = Block::bordered()
            .title(fitting_title(area.width, &self.timing.titles()))
            .title_bottom(Line::from(fitting_title(area.width, &bottom)).right_aligned());
        let inner = block.inner(area);
        block.render(area, buf);
        const LABEL: u16 = 8; // "order n "
        const VALUE: u16 = 8; // " 12.345"
        if inner.width <= LABEL + VALUE + 2 {
            return;
        }
        let bar_width = inner.width - LABEL - VALUE;
        for (n, color) in ORDER_COLORS.iter().copied().enumerate().take(inner.height as usize) {
            let y = inner.y + n as u16;
            let style = Style::new().fg(color);
            buf.set_string(inner.x, y, format!("order {} ", n + 1), style.add_modifier(Modifier::BOLD));
            let x0 = inner.x + LABEL;
            let eighths = |v: f64| {
                if v.is_finite() {
                    ((v / scale).clamp(0.0, 1.0) * (bar_width as f64 * 8.0)).round() as usize
                } else {
                    0
                }
            };
            let filled = eighths(self.now[n]);
            for cell in 0..bar_width as usize {
                let symbol = match filled.saturating_sub(cell * 8) {
                    0 => "·",
                    e if e >= 8 => "█",
                    e => PARTIAL_BLOCKS[e],
                };
                buf.set_string(
                    x0 + cell as u16,
                    y,
                    symbol,
                    if symbol == "·" { Style::new().dark_gray() } else { style },
                );
            }
            if self.peak[n].is_finite() {
                let at = (eighths(self.peak[n]) / 8).min(bar_width as usize - 1);
                buf.set_string(x0 + at as u16, y, PEAK_MARK, Style::new().white().add_modifier(Modifier::BOLD));
            }
            buf.set_string(x0 + bar_width, y, format!("{:>8}", format_amplitude(self.now[n])), style);
        }
    }
}

/// The rotor speed on a 0..MAX_RPM scale with the marked critical speeds.
pub struct SpeedPanel<'a> {
    pub rpm: f64,
    /// (order, linear critical speed [rev/min]).
    pub critical: &'a [(usize, f64)],
}

fn column_of(rpm: f64, width: u16) -> u16 {
    ((rpm / MAX_RPM).clamp(0.0, 1.0) * (width - 1) as f64).round() as u16
}

impl Widget for SpeedPanel<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let block = Block::bordered().title(" Rotor speed ");
        let inner = block.inner(area);
        block.render(area, buf);
        if inner.width < 12 || inner.height < 4 {
            return;
        }
        let w = inner.width;
        buf.set_string(inner.x + 1, inner.y, format!("{:7.1} rev/min", self.rpm), Style::new().bold().white());
        let at = column_of(self.rpm, w);
        for x in 0..w {
            let (symbol, style) =
                if x <= at { ("━", Style::new().light_blue()) } else { ("─", Style::new().dark_gray()) };
            buf.set_string(inner.x + x, inner.y + 2, symbol, style);
        }
        let mut by_speed = self.critical.to_vec();
        by_speed.sort_by(|a, b| a.1.total_cmp(&b.1));
        // A label that would overlap the one before goes a row down, between the axis ends.
        let mut label_end = [0u16; 2];
        let axis_ends = (1, w.saturating_sub(format!("{MAX_RPM:.0}").len() as u16 + 1));
        for &(order, rpm) in &by_speed {
            let x = column_of(rpm, w);
            buf.set_string(inner.x + x, inner.y + 1, "▼", Style::new().fg(ORDER_COLORS[order - 1]));
            let label = format!("{order}×{rpm:.0}");
            let start = x.saturating_sub(label.len() as u16 / 2).min(w.saturating_sub(label.len() as u16));
            let end = start + label.len() as u16;
            let row = if start >= label_end[0] {
                0
            } else if inner.height > 4 && start >= label_end[1].max(axis_ends.0) && end <= axis_ends.1 {
                1
            } else {
                continue;
            };
            buf.set_string(inner.x + start, inner.y + 3 + row as u16, &label, Style::new().fg(ORDER_COLORS[order - 1]));
            label_end[row] = end + 1;
        }
        if inner.height > 4 {
            buf.set_string(inner.x, inner.y + 4, "0", Style::new().dark_gray());
            let top = format!("{MAX_RPM:.0}");
            buf.set_string(inner.x + w - top.len() as u16, inner.y + 4, top, Style::new().dark_gray());
        }
        if inner.height > 5 {
            let legends = [
                "▼ linear critical speeds n·f1 = ωn/2π".to_string(),
                "▼ critical n·f1 = ωn/2π".into(),
                "▼ n·f1 = ωn/2π".into(),
            ];
            buf.set_string(inner.x, inner.y + 5, fitting_title(w + 2, &legends), Style::new().dark_gray());
        }
    }
}

/// Contact state, regime, event count and the run's settings.
pub struct ContactPanel {
    pub contact: i32,
    pub regime: ContactKind,
    pub events: u64,
    pub stuck: bool,
    pub p_r: f64,
    pub b: f64,
    pub clearance_model: ClearanceModel,
}

impl ContactPanel {
    pub fn of(app: &App) -> ContactPanel {
        let r = app.readout();
        ContactPanel {
            contact: r.contact,
            regime: app.regime(),
            events: r.events,
            stuck: r.stuck,
            p_r: app.setup.p_r,
            b: app.setup.b,
            clearance_model: app.setup.clearance_model,
        }
    }
}

pub fn regime_color(regime: ContactKind) -> Color {
    match regime {
        ContactKind::FullContact => Color::Green,
        ContactKind::SingleSided => Color::Yellow,
        ContactKind::DoubleSided => Color::Red,
    }
}

impl Widget for ContactPanel {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let side = match self.contact {
            -1 => "−1 δ < −b",
            0 => " 0 in clearance",
            1 => "+1 δ > +b",
            _ => "?",
        };
        let name = |s: &'static str| Span::styled(s, Style::new().dark_gray());
        // "exact events (method B)" loses its parenthesis where it would be cut.
        let label = self.clearance_model.label();
        let room = usize::from(area.width.saturating_sub(2 + 8));
        let model = if label.chars().count() <= room { label } else { label.split(" (").next().unwrap_or(label) };
        let lines = vec![
            Line::from(vec![name("contact "), Span::raw(side)]),
            Line::from(vec![
                name("regime  "),
                Span::styled(self.regime.label(), Style::new().fg(regime_color(self.regime)).bold()),
            ]),
            Line::from(vec![name("events  "), Span::raw(self.events.to_string())]),
            Line::from(vec![name("rotor   "), Span::raw(if self.stuck { "at rest" } else { "sliding" })]),
            Line::from(vec![name("p_r     "), Span::raw(format!("{:.3} MPa", self.p_r / 1e6))]),
            Line::from(vec![name("b       "), Span::raw(format!("{:.3}°", self.b.to_degrees()))]),
            Line::from(vec![name("model   "), Span::raw(model)]),
        ];
        Paragraph::new(lines).block(Block::bordered().title(" Contact ")).render(area, buf);
    }
}

fn speed_axis<'a>() -> Axis<'a> {
    Axis::default().title("rev/min").bounds([0.0, MAX_RPM]).labels(["0", "550", "1100"]).style(Style::new().dark_gray())
}

/// Vertical guide lines at the critical speeds, from `low` to `high` on the y axis.
fn critical_lines(critical: &[(usize, f64)], low: f64, high: f64) -> Vec<[(f64, f64); 2]> {
    critical.iter().map(|&(_, rpm)| [(rpm, low), (rpm, high)]).collect()
}

fn guide_datasets<'a>(lines: &'a [[(f64, f64); 2]]) -> impl Iterator<Item = Dataset<'a>> {
    lines.iter().map(|points| {
        Dataset::default()
            .marker(Marker::Braille)
            .graph_type(GraphType::Line)
            .style(Style::new().dark_gray())
            .data(points)
    })
}

fn draw_torque_vs_speed(frame: &mut Frame, app: &App, critical: &[(usize, f64)], area: Rect) {
    let (low, high) = app.torque_range;
    let (low, high) = ((low.min(0.0) - 0.5).floor(), (high.max(4.0) + 0.5).ceil());
    let guides = critical_lines(critical, low, high);
    let mut datasets: Vec<Dataset> = guide_datasets(&guides).collect();
    datasets.push(
        Dataset::default()
            .marker(Marker::Braille)
            .graph_type(GraphType::Scatter)
            .style(Style::new().light_blue())
            .data(&app.torque_speed),
    );
    let chart = Chart::new(datasets)
        .block(Block::bordered().title(fitting_title(
            area.width,
            &[
                " Torque vs rotor speed · T_norm (Fig 3a/10) ".into(),
                " Torque vs speed (Fig 3a/10) ".into(),
                " Torque vs speed ".into(),
            ],
        )))
        .x_axis(speed_axis())
        .y_axis(
            Axis::default()
                .title("T_norm")
                .bounds([low, high])
                .labels([format!("{low:.0}"), format!("{:.0}", 0.5 * (low + high)), format!("{high:.0}")])
                .style(Style::new().dark_gray()),
        );
    frame.render_widget(chart, area);
}

fn draw_order_tracks(frame: &mut Frame, app: &App, critical: &[(usize, f64)], area: Rect) {
    let [low, high] = LOG_AMPLITUDE_RANGE;
    let lag = app.tracker_lag();
    let guides = critical_lines(critical, low, high);
    let tracks: Vec<Vec<(f64, f64)>> = app
        .order_tracks
        .iter()
        .map(|track| track.iter().map(|&(rpm, a)| (rpm, a.log10().clamp(low, high))).collect())
        .collect();
    let mut datasets: Vec<Dataset> = guide_datasets(&guides).collect();
    for (n, track) in tracks.iter().enumerate() {
        datasets.push(
            Dataset::default()
                .name(format!("{}", n + 1))
                .marker(Marker::Braille)
                .graph_type(GraphType::Line)
                .style(Style::new().fg(ORDER_COLORS[n]))
                .data(track),
        );
    }
    let chart = Chart::new(datasets)
        .block(Block::bordered().title(fitting_title(
            area.width,
            &[
                format!(" Order tracks vs speed · log T_norm (Fig 4/12), lag {lag:.2} s "),
                format!(" Order tracks vs speed · lag {lag:.2} s "),
                format!(" Orders vs speed · lag {lag:.2} s "),
            ],
        )))
        .x_axis(speed_axis())
        .y_axis(
            Axis::default()
                .title("T_norm")
                .bounds([low, high])
                .labels(["0.001", "0.01", "0.1", "1", "10"])
                .style(Style::new().dark_gray()),
        );
    frame.render_widget(chart, area);
}

fn status_line(app: &App) -> Paragraph<'static> {
    let state = if app.error.is_some() {
        Span::styled("■ stopped", Style::new().red().bold())
    } else if app.finished {
        Span::styled("■ stop complete", Style::new().green().bold())
    } else if app.paused {
        Span::styled("‖ paused", Style::new().yellow().bold())
    } else {
        Span::styled("▶ running", Style::new().green())
    };
    let mut spans = vec![
        Span::raw(format!(" t {:7.3} s  ", app.readout().time)),
        state,
        Span::raw(format!("  RTF {}× (actual {:.2}×)  {:.0} fps  ", app.rtf, app.achieved_rtf, app.fps)),
        Span::styled("? help  q quit", Style::new().dark_gray()),
    ];
    if let Some(error) = &app.error {
        spans.push(Span::styled(format!("  {error}"), Style::new().red()));
    } else if let Some(message) = &app.message {
        spans.push(Span::styled(format!("  {message}"), Style::new().cyan()));
    }
    Paragraph::new(Line::from(spans))
}

pub const HELP_LINES: [(&str, &str); 11] = [
    ("space", "pause / resume"),
    ("+ / -", "faster / slower (real-time factor)"),
    ("r", "restart the stop"),
    ("p / P", "pressure p_r down / up (live input)"),
    ("b / B", "backlash down / up (restarts)"),
    ("m", "clearance model 1 → 2 → 3 (restarts)"),
    ("s", "save the run as CSV"),
    ("?", "this help (Esc closes)"),
    ("q", "quit"),
    ("", ""),
    ("regime", "over the last 1 s: +1 double, 0 single, else full"),
];

fn draw_help(frame: &mut Frame) {
    let area = frame.area().centered(Constraint::Length(64), Constraint::Length(HELP_LINES.len() as u16 + 2));
    let lines: Vec<Line> = HELP_LINES
        .iter()
        .map(|(key, what)| {
            Line::from(vec![Span::styled(format!("{key:>8}  "), Style::new().bold().yellow()), Span::raw(*what)])
        })
        .collect();
    frame.render_widget(Clear, area);
    frame.render_widget(Paragraph::new(lines).block(Block::bordered().title(" Keys ")), area);
}
