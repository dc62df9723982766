//! The double-sided regime's T̄pp over backlash × pressure: a grid sweep, drawn as a map.
//!
//! `cargo run --release --example sweep_map [-- OUT.png]` (default docs/sweep_double_sided.png);
//! the grid's results go to target/sweep_map.csv. A cell without a double-sided regime is grey.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use brake_corner::model::Params;
use brake_corner::report::plot::{colour_bar, draw_axes, plot_error, register_font, text};
use brake_corner::sweep::results::REGIME_COLUMNS;
use brake_corner::sweep::{run_sweep, Design, SweepOptions};
use plotters::prelude::*;

const BACKLASH_DEG: (f64, f64, usize) = (0.1, 1.0, 10);
const PRESSURE_OF_NOMINAL: (f64, f64, usize) = (0.6, 1.4, 9);

fn steps((from, to, n): (f64, f64, usize)) -> Vec<f64> {
    (0..n).map(|i| from + (to - from) * i as f64 / (n - 1) as f64).collect()
}

/// The largest T̄pp of a row's double-sided regimes, if it has one.
fn double_sided_tpp(row: &HashMap<&str, &str>) -> Option<f64> {
    (0..REGIME_COLUMNS)
        .filter(|k| row.get(format!("regime{k}_kind").as_str()) == Some(&"double"))
        .filter_map(|k| row[format!("regime{k}_Tpp").as_str()].parse::<f64>().ok())
        .reduce(f64::max)
}

fn main() -> Result<(), String> {
    let out = std::env::args().nth(1).map_or_else(|| PathBuf::from("docs/sweep_double_sided.png"), PathBuf::from);
    let p_nom = Params::paper().p_nom;
    let backlash: Vec<f64> = steps(BACKLASH_DEG);
    let pressure: Vec<f64> = steps(PRESSURE_OF_NOMINAL).iter().map(|f| f * p_nom).collect();
    let rows = backlash.iter().flat_map(|b| pressure.iter().map(move |p| vec![b.to_radians(), *p])).collect();
    let design = Design::new("backlash x pressure", vec!["b".into(), "p_r".into()], rows).map_err(|e| e.to_string())?;
    let results = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/sweep_map.csv");
    let summary = run_sweep(&design, &results, &SweepOptions::default(), &|_| {}).map_err(|e| e.to_string())?;
    println!(
        "{} stops in {:.1} s on {} threads -> {}",
        summary.ran,
        summary.seconds,
        summary.threads,
        results.display()
    );

    let text_of_results = std::fs::read_to_string(&results).map_err(|e| e.to_string())?;
    let mut lines = text_of_results.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let tpp: Vec<Option<f64>> =
        lines.map(|line| double_sided_tpp(&header.iter().copied().zip(line.split(',')).collect())).collect();
    let (lo, hi) = tpp.iter().flatten().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));

    register_font()?;
    let root = BitMapBackend::new(&out, (900, 620)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error)?;
    let (plot_area, bar_area) = root.split_horizontally(770);
    let half_b = 0.5 * (backlash[1] - backlash[0]);
    let half_p = 0.5 * (pressure[1] - pressure[0]) / 1e3;
    let mut chart = ChartBuilder::on(&plot_area)
        .caption("double-sided impacts: T̄pp over backlash and pressure", text(20))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(70)
        .build_cartesian_2d(
            backlash[0] - half_b..backlash[backlash.len() - 1] + half_b,
            pressure[0] / 1e3 - half_p..pressure[pressure.len() - 1] / 1e3 + half_p,
        )
        .map_err(plot_error)?;
    draw_axes(&mut chart, "backlash b [°]", "pressure p_r [kPa]", false)?;
    let cells =
        backlash.iter().flat_map(|&b| pressure.iter().map(move |&p| (b, p / 1e3))).zip(&tpp).map(|((b, p), v)| {
            let colour = match v {
                Some(v) => ViridisRGB::get_color_normalized(*v, lo, hi).filled(),
                None => RGBColor(200, 200, 200).filled(),
            };
            Rectangle::new([(b - half_b, p - half_p), (b + half_b, p + half_p)], colour)
        });
    chart.draw_series(cells).map_err(plot_error)?;
    let labels = backlash.iter().flat_map(|&b| pressure.iter().map(move |&p| (b, p / 1e3))).zip(&tpp).filter_map(
        |((b, p), v)| {
            v.map(|v| Text::new(format!("{v:.1}"), (b - 0.6 * half_b, p + 0.3 * half_p), text(13).color(&WHITE)))
        },
    );
    chart.draw_series(labels).map_err(plot_error)?;

    colour_bar(&bar_area, (lo, hi), "T̄pp")?;
    root.present().map_err(plot_error)?;
    println!("wrote {}", out.display());
    Ok(())
}
