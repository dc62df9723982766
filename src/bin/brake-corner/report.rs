//! `brake-corner report [--out DIR]`: the paper's Tables 2–4 (`tables.md`) and figures (PNG).

use std::path::PathBuf;
use std::time::Instant;

use brake_corner::report::write_report;

const DEFAULT_DIR: &str = "report-out";

/// Write the paper's Tables 2-4 (tables.md) and figures (PNG) into a directory
#[derive(clap::Args)]
pub struct Args {
    /// The directory to write into
    #[arg(long, value_name = "DIR", default_value = DEFAULT_DIR)]
    out: PathBuf,
}

pub fn run(args: &Args) -> Result<(), String> {
    let dir = &args.out;
    let started = Instant::now();
    let summary = write_report(dir)?;
    let tables = &summary.tables;
    match tables.standstill_time {
        Some(t) => println!(
            "method B stop: rotor standstill at t = {t:.4} s after {} contact switches",
            tables.contact_switches
        ),
        None => println!("method B stop: no standstill ({} contact switches)", tables.contact_switches),
    }
    println!("\nTable 4 (T̄pp, this model / paper):");
    for method in tables.table_4.methods() {
        let values: Vec<String> = match method.paper_rows() {
            Some(rows) => rows.iter().zip(method.paper).map(|(r, p)| format!("{:.2}/{p:.2}", r.t_norm_pp)).collect(),
            None => vec!["regime sequence differs from the paper's".into()],
        };
        println!("  {:<26} {}", method.method, values.join("  "));
    }
    println!("\nTable 3 (quasi-linear T̄pp, this model / paper): analytical | numerical ζ1 = 0 | ζ1 = 0.008");
    for r in &tables.table_3.rows {
        println!(
            "  {:<10} {:>4.0}-{:<4.0} rev/min  {:>6.2}/{:<6.2} | {:>6.2}/{:<6.2} | {:>6.2}/{:<6.2}",
            r.paper.label,
            r.band.rpm_high,
            r.band.rpm_low,
            r.analytical,
            r.paper.analytical,
            r.numerical_undamped,
            r.paper.numerical_undamped,
            r.numerical_damped,
            r.paper.numerical_damped
        );
    }
    println!("\nTable 2 (T̄ order amplitudes n = 1..5, this model / paper):");
    for (speed, rpm) in tables.table_2.speeds_rpm.iter().enumerate() {
        let cells: Vec<String> = (0..5)
            .map(|n| {
                format!("{:.3}/{:.3}", tables.table_2.torque.model[n][speed], tables.table_2.torque.paper[n][speed])
            })
            .collect();
        println!("  {rpm:.0} rev/min: {}", cells.join("  "));
    }
    println!("\nwrote:");
    for file in &summary.files {
        println!("  {}", file.display());
    }
    println!(
        "\n{:.2} s in all: simulations {:.2} s, tables {:.2} s, figures {:.2} s",
        started.elapsed().as_secs_f64(),
        summary.simulate_seconds,
        summary.analyse_seconds,
        summary.plot_seconds
    );
    Ok(())
}
