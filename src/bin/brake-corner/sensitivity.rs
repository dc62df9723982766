//! `brake-corner sensitivity RESULTS.csv --design DESIGN.toml`: Sobol indices of a Sobol
//! design's results, as a table, as JSON, or as a bar chart.

use std::path::{Path, PathBuf};

use brake_corner::report::plot::{plot_error, register_font, text, tick_label};
use brake_corner::sweep::sensitivity::{analyze, load_design, Index, Options, Report, DEFAULT_BOOTSTRAP};
use plotters::prelude::*;

/// Sobol indices (S1, ST, S2) of a Sobol design's results, with bootstrap intervals (README,
/// "Which parameter matters")
///
/// RESULTS.csv holds each row of the design once (`brake-corner sweep`'s results, or any file
/// with `row`, the design's columns and output columns); a row with a non-empty `error` leaves
/// its base point out. The estimators are SALib's sobol.analyze; the ± is the half-width of the
/// 95 % bootstrap interval, resampled from the design's seed.
#[derive(clap::Args)]
pub struct Args {
    /// The results of the design
    #[arg(value_name = "RESULTS.csv")]
    results: PathBuf,
    /// The Sobol design (TOML, design = "sobol") the results were run from
    #[arg(long, value_name = "DESIGN.toml")]
    design: PathBuf,
    /// Output columns to analyse (any numeric column that is not a design column, or
    /// double_Tpp: the largest T̄pp of a double-sided regime, 0 when none) [default:
    /// standstill_time,order2_peak,T_norm_abs_max,double_Tpp; of these, one with no value in
    /// any base point is skipped and named]
    #[arg(long, value_name = "NAME,...", value_delimiter = ',')]
    outputs: Option<Vec<String>>,
    /// Bootstrap resamples of the base points
    #[arg(long, value_name = "B", default_value_t = DEFAULT_BOOTSTRAP)]
    bootstrap: usize,
    /// Print the indices as JSON
    #[arg(long)]
    json: bool,
    /// Also draw S1 and ST with their intervals as a bar chart (PNG)
    #[arg(long, value_name = "FILE.png")]
    plot: Option<PathBuf>,
}

pub fn run(args: &Args) -> Result<(), String> {
    let (design, layout) = load_design(&args.design).map_err(|e| e.to_string())?;
    let source = args.results.display().to_string();
    let results = std::fs::read_to_string(&args.results).map_err(|e| format!("{source}: {e}"))?;
    let options = Options { outputs: args.outputs.clone(), bootstrap: args.bootstrap };
    let report = analyze(&design, &layout, &results, &source, &options)?;
    if let Some(png) = &args.plot {
        draw(&report, png)?;
    }
    match args.json {
        true => crate::outln!("{}", report.to_json()),
        false => crate::cli::emit(&report.to_text()),
    }
    Ok(())
}

/// One panel per output: S1 and ST of every parameter as bars, the 95 % intervals as whiskers.
fn draw(report: &Report, png: &Path) -> Result<(), String> {
    register_font()?;
    let panel_height = 300;
    let size = (120 + 110 * report.design.parameters.len() as u32, panel_height * report.outputs.len() as u32);
    let root = BitMapBackend::new(png, (size.0.max(640), size.1)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error)?;
    let panels = root.split_evenly((report.outputs.len(), 1));
    let d = report.design.parameters.len();
    let (s1_colour, st_colour) = (RGBColor(60, 110, 180), RGBColor(230, 140, 40));
    for (panel, output) in panels.iter().zip(&report.outputs) {
        let whisker = |value: f64, conf: Option<f64>| (value - conf.unwrap_or(0.0), value + conf.unwrap_or(0.0));
        let extremes = output
            .indices
            .iter()
            .flat_map(|i| [whisker(i.S1, i.S1_conf), whisker(i.ST, i.ST_conf)])
            .fold((0.0_f64, 1.0_f64), |(lo, hi), (a, b)| (lo.min(a), hi.max(b)));
        let y_range = extremes.0 - 0.05..extremes.1 + 0.05;
        let caption = match output.zero_variance {
            true => format!("{}: zero variance, no parameter moves it", output.output),
            false => format!(
                "{} ({} base points, {} left out)",
                output.output, output.base_points_used, output.base_points_left_out
            ),
        };
        let mut chart = ChartBuilder::on(panel)
            .caption(caption, text(17))
            .margin(10)
            .x_label_area_size(28)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..d as f64, y_range.clone())
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_label_formatter(&tick_label)
            .light_line_style(WHITE.mix(0.0))
            .y_desc("index")
            .label_style(text(13))
            .axis_desc_style(text(14))
            .draw()
            .map_err(plot_error)?;
        type Of = fn(&Index) -> (f64, Option<f64>);
        let series: [(&str, RGBColor, f64, Of); 2] = [
            ("S1 (alone)", s1_colour, 0.15, |i| (i.S1, i.S1_conf)),
            ("ST (with interactions)", st_colour, 0.5, |i| (i.ST, i.ST_conf)),
        ];
        for (label, colour, offset, of) in series {
            let bars = output.indices.iter().enumerate().map(|(i, index)| {
                let x = i as f64 + offset;
                Rectangle::new([(x, 0.0), (x + 0.33, of(index).0)], colour.filled())
            });
            chart
                .draw_series(bars)
                .map_err(plot_error)?
                .label(label)
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], colour.filled()));
            let whiskers = output.indices.iter().enumerate().filter_map(|(i, index)| {
                let (value, conf) = of(index);
                let x = i as f64 + offset + 0.165;
                conf.map(|c| PathElement::new([(x, value - c), (x, value + c)], BLACK.stroke_width(2)))
            });
            chart.draw_series(whiskers).map_err(plot_error)?;
        }
        chart
            .configure_series_labels()
            .label_font(text(13))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK.mix(0.3))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(plot_error)?;
        // The parameters' names under their bars, on the panel (the chart clips its own area).
        for (i, name) in report.design.parameters.iter().enumerate() {
            let (px, py) = chart.backend_coord(&(i as f64 + 0.5, y_range.start));
            let style = text(14).pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Top,
            ));
            root.draw(&Text::new(name.clone(), (px, py + 6), style)).map_err(plot_error)?;
        }
    }
    root.present().map_err(plot_error)
}
