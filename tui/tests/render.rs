//! Render tests: the panels drawn into ratatui's TestBackend.

mod common;

use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::widgets::Widget;
use ratatui::Terminal;

use brake_corner::analysis::regimes::ContactKind;
use brake_corner::model::ClearanceModel;
use brake_tui::app::App;
use brake_tui::ui::{self, nice_full_scale, ContactPanel, OrderBars, SpeedPanel};

use common::*;

fn rows(buffer: &Buffer) -> Vec<String> {
    let area = buffer.area;
    (area.y..area.y + area.height)
        .map(|y| (area.x..area.x + area.width).map(|x| buffer[(x, y)].symbol().to_string()).collect())
        .collect()
}

fn render(widget: impl Widget, width: u16, height: u16) -> Vec<String> {
    let mut buffer = Buffer::empty(Rect::new(0, 0, width, height));
    widget.render(buffer.area, &mut buffer);
    rows(&buffer)
}

fn screen(app: &App, width: u16, height: u16) -> String {
    let mut terminal = Terminal::new(TestBackend::new(width, height)).unwrap();
    terminal.draw(|frame| ui::draw(frame, app)).unwrap();
    rows(terminal.backend().buffer()).join("\n")
}

#[test]
fn full_scale_is_one_two_or_five_times_a_decade() {
    assert_eq!(nice_full_scale(3.659), 5.0);
    assert_eq!(nice_full_scale(0.31), 0.5);
    assert_eq!(nice_full_scale(1.0), 1.0);
    assert_eq!(nice_full_scale(0.0), 1.0);
    assert_eq!(nice_full_scale(f64::NAN), 1.0);
}

#[test]
fn bars_are_labelled_and_scaled_with_value_and_peak_marker() {
    let now = [0.2, 2.5, 0.5, f64::NAN, 0.01];
    let peak = [0.3, 4.0, 0.5, f64::NAN, 0.02];
    // 66 wide: 64 inside the border = 8 label + 48 bar + 8 value.
    let lines = render(OrderBars { now: &now, peak: &peak }, 66, 8);
    let bar_width = 48;
    assert!(lines[7].contains("full scale 5"), "scale in the bottom border: {}", lines[7]);
    for (n, line) in lines.iter().enumerate().take(6).skip(1) {
        assert!(line.contains(&format!("order {n}")), "row {n} labelled: {line}");
    }
    assert!(lines[2].trim_end_matches('│').trim_end().ends_with("2.500"), "value shown: {}", lines[2]);
    assert!(lines[4].contains('—'), "an unresolved order shows a dash: {}", lines[4]);
    // 2.5 of 5 fills half the bar; the peak 4.0 sits at 80 %.
    let bar: Vec<char> = lines[2].chars().skip(1 + 8).take(bar_width).collect();
    let full = bar.iter().filter(|&&c| c == '█').count();
    assert_eq!(full, bar_width / 2, "order 2 bar: {}", lines[2]);
    let marker = bar.iter().position(|&c| c == '┃').expect("peak marker");
    assert_eq!(marker, (0.8 * bar_width as f64).round() as usize);
    let order1: Vec<char> = lines[1].chars().skip(9).take(bar_width).collect();
    let order1_full = order1.iter().filter(|&&c| c == '█').count();
    assert_eq!(order1_full, (0.2 / 5.0 * bar_width as f64) as usize, "order 1 bar: {}", lines[1]);
}

#[test]
fn speed_panel_marks_the_critical_speeds_of_orders_2_and_3() {
    let critical = [(2, 700.0), (3, 466.7)];
    let text = render(SpeedPanel { rpm: 812.4, critical: &critical }, 52, 8).join("\n");
    assert!(text.contains("812.4 rev/min"), "{text}");
    assert!(text.contains("2×700") && text.contains("3×467"), "{text}");
    assert_eq!(text.matches('▼').count(), 3, "two markers and the legend: {text}");
}

#[test]
fn contact_panel_names_the_regime_and_counts_events() {
    for (regime, words) in [
        (ContactKind::FullContact, "full contact"),
        (ContactKind::SingleSided, "single-sided impacts"),
        (ContactKind::DoubleSided, "double-sided impacts"),
    ] {
        let panel = ContactPanel {
            contact: 1,
            regime,
            events: 137,
            stuck: false,
            p_r: 0.17e6,
            b: 6.98e-3,
            clearance_model: ClearanceModel::Exact,
        };
        let text = render(panel, 40, 9).join("\n");
        assert!(text.contains(words), "{text}");
        assert!(text.contains(ClearanceModel::Exact.label()), "the library's name of the model: {text}");
        assert!(
            text.contains("137") && text.contains("+1") && text.contains("0.170 MPa") && text.contains("0.400°"),
            "{text}"
        );
    }
}

#[test]
fn dashboard_shows_the_regime_decided_from_the_contact_output() {
    // Free flight (contact 0) for 0.2 s around t = 1 s, then contact again.
    let mut app = scripted_app(|t| if (1.0..1.2).contains(&t) { 0 } else { -1 });
    app.step_n(2400).unwrap(); // 1.17 s
    assert!(screen(&app, 160, 48).contains("single-sided impacts"));
    app.step_n(2048 * 2).unwrap(); // 3.17 s: free flight more than 1 s ago
    assert!(screen(&app, 160, 48).contains("full contact"));
}

#[test]
fn dashboard_draws_bars_from_the_tracker_and_the_status_line() {
    let mut app = scripted_app(always_in_contact);
    app.step_n(1024).unwrap();
    let text = screen(&app, 160, 48);
    assert!(text.contains("3.659"), "order 2 value from the tracker:\n{text}");
    assert!(text.contains("order 5") && text.contains("0.104"), "{text}");
    assert!(text.contains("rev/min") && text.contains("RTF 0.75×"), "{text}");
    assert!(text.contains("Torque vs rotor speed") && text.contains("Order tracks vs speed"), "{text}");
}

#[test]
fn help_overlay_lists_the_keys() {
    let mut app = scripted_app(always_in_contact);
    assert!(!screen(&app, 120, 40).contains("pause / resume"));
    app.show_help = true;
    let text = screen(&app, 120, 40);
    for words in [
        "Keys",
        "pause / resume",
        "restart",
        "pressure p_r",
        "backlash",
        "clearance model",
        "save the run as CSV",
        "quit",
    ] {
        assert!(text.contains(words), "help names `{words}`:\n{text}");
    }
}

#[test]
fn small_and_odd_sizes_draw_without_panicking() {
    let mut app = scripted_app(always_in_contact);
    app.step_n(300).unwrap();
    for (w, h) in [(20, 5), (40, 12), (80, 24), (1, 1), (300, 90)] {
        screen(&app, w, h);
    }
}
