//! `brake-corner analyze`: order tracks, the order table at chosen speeds, the STFT map and
//! the signal-against-speed diagram of a recorded CSV (docs/model.md §6).

use std::path::{Path, PathBuf};

use brake_corner::analysis::orders::{
    order_tracks, order_tracks_with_angle, Bandwidth, OrderConfig, OrderTracks, TABLE_2_RPM,
};
use brake_corner::analysis::regimes::centred_average;
use brake_corner::analysis::AnalysisError;
use brake_corner::model::rad_s_to_rpm;
use brake_corner::analysis::signals::{
    write_csv, CsvWriter, Table,
};
use brake_corner::analysis::stft::{
    check_signal, for_each_frame, kept_bins, to_db, StftConfig, Window,
};

use crate::cli;

/// Analyse a recorded CSV: order tracks and table, STFT map, signal against speed
///
/// Order tracks, the order table at chosen speeds, the STFT map and the signal-against-speed
/// diagram of a recorded CSV (docs/model.md §6). Frames lie fully inside the signal; a frame's time is that of its centre sample.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The recorded signal
    #[arg(value_name = "FILE.csv")]
    file: PathBuf,
    /// Column to analyse
    #[arg(long, value_name = "NAME", default_value = "T_norm")]
    signal: String,
    /// Rotor speed column in rad/s
    #[arg(long, value_name = "NAME", default_value = "omega1")]
    speed: String,
    /// Rotor angle column in rad for the phases (default: integrate the speed)
    #[arg(long, value_name = "NAME")]
    angle: Option<String>,
    /// Track orders 1..N
    #[arg(long, value_name = "N", default_value_t = 5)]
    orders: usize,
    /// Band per order: W Hz, or W% of the order's frequency (never narrower than the
    /// window's main lobe)
    #[arg(long, value_name = "W", default_value = "5", value_parser = bandwidth)]
    bandwidth: BandwidthArg,
    /// STFT window length in samples
    #[arg(long = "window", value_name = "N", default_value_t = StftConfig::default().window_len)]
    window_len: usize,
    /// hamming (default), hann or rectangular (all periodic)
    #[arg(long, value_name = "S", value_parser = window_shape)]
    window_shape: Option<Window>,
    /// STFT hop in samples
    #[arg(long, value_name = "N", default_value_t = StftConfig::default().hop)]
    hop: usize,
    /// Do not remove each frame's mean before the FFT
    #[arg(long)]
    keep_mean: bool,
    /// Write time,rpm,order1,...,orderN (amplitudes in the signal's units)
    #[arg(long, value_name = "OUT")]
    csv: Option<PathBuf>,
    /// With --csv: add phase1,...,phaseN [rad] against sin(n*theta1)
    #[arg(long)]
    phases: bool,
    /// Write the STFT map: time,frequency,magnitude,magnitude_db (single-sided amplitude in
    /// signal units, dB re 1.0)
    #[arg(long = "stft", value_name = "OUT")]
    stft_out: Option<PathBuf>,
    /// With --stft: keep bins up to HZ (default: all)
    #[arg(long, value_name = "HZ", value_parser = cli::positive, allow_negative_numbers = true)]
    max_frequency: Option<f64>,
    /// Write time,rpm,SIGNAL with rpm averaged over a centred 0.25 s
    #[arg(long, value_name = "OUT")]
    speed_diagram: Option<PathBuf>,
    /// Speeds [rev/min] of the printed order table
    #[arg(
        long,
        value_name = "R1,R2,...",
        value_delimiter = ',',
        default_values_t = TABLE_2_RPM,
        value_parser = cli::positive,
        allow_negative_numbers = true,
        // A second --at replaces the first list rather than adding to it.
        action = clap::ArgAction::Set
    )]
    at: Vec<f64>,
}

#[derive(Debug, Clone, Copy)]
enum BandwidthArg {
    Hz(f64),
    Percent(f64),
}

fn bandwidth(text: &str) -> Result<BandwidthArg, String> {
    match text.strip_suffix('%') {
        Some(percent) => cli::positive(percent).map(BandwidthArg::Percent),
        None => cli::positive(text).map(BandwidthArg::Hz),
    }
}

fn window_shape(name: &str) -> Result<Window, String> {
    Window::parse(name).ok_or_else(|| "unknown (hamming, hann or rectangular)".into())
}

impl Args {
    fn stft(&self) -> StftConfig {
        let default = StftConfig::default();
        StftConfig {
            window: self.window_shape.unwrap_or(default.window),
            window_len: self.window_len,
            hop: self.hop,
        }
    }
}

/// Runs `analyze`.
pub fn run(options: &Args) -> Result<(), String> {
    if options.orders == 0 {
        return Err("--orders 0: track at least order 1".into());
    }
    let stft = options.stft();
    stft.validate().map_err(|e| e.to_string())?;
    let table = Table::read_csv(&options.file).map_err(|e| e.to_string())?;
    let column = |name: &str| {
        table
            .column(name)
            .map_err(|e| format!("{}: {e}", options.file.display()))
    };
    let time = column("time")?;
    let signal = column(&options.signal)?;
    let speed = column(&options.speed)?;
    let in_file = |e: AnalysisError| located(&options.file, &table, e);
    let sample_rate = check_signal(time, signal, &stft).map_err(in_file)?;
    let config = OrderConfig {
        stft: stft.clone(),
        orders: options.orders,
        bandwidth: match options.bandwidth {
            BandwidthArg::Hz(width) => Bandwidth::Constant(width),
            BandwidthArg::Percent(percent) => Bandwidth::PercentOfOrder {
                percent,
                min_hz: stft.window.main_lobe_bins() * sample_rate / stft.window_len as f64,
            },
        },
        remove_mean: !options.keep_mean,
    };
    let tracks = match &options.angle {
        Some(name) => order_tracks_with_angle(time, signal, speed, column(name)?, &config),
        None => order_tracks(time, signal, speed, &config),
    }
    .map_err(in_file)?;

    if let Some(out) = &options.csv {
        write_tracks(out, &tracks, options.phases)?;
    }
    if let Some(out) = &options.stft_out {
        write_stft(
            out,
            time,
            signal,
            &stft,
            sample_rate,
            options.max_frequency,
        )
        .map_err(in_file)?;
    }
    if let Some(out) = &options.speed_diagram {
        // The regime table's speed axis (docs/model.md §6a): Ω1 averaged over a centred 0.25 s.
        let rpm: Vec<f64> = centred_average(time, speed, 0.125).into_iter().map(rad_s_to_rpm).collect();
        write_csv(
            out,
            &["time", "rpm", &options.signal],
            &[time, &rpm, signal],
        )
        .map_err(|e| e.to_string())?;
    }
    crate::cli::emit(&order_table(options, &config, sample_rate, &tracks));
    Ok(())
}

/// An analysis error, with the file and line of the sample it is about.
fn located(file: &Path, table: &Table, error: AnalysisError) -> String {
    match error.sample_index().and_then(|row| table.line_of_row(row)) {
        Some(line) => format!("{}:{line}: {error}", file.display()),
        None => format!("{}: {error}", file.display()),
    }
}

fn write_tracks(path: &Path, tracks: &OrderTracks, phases: bool) -> Result<(), String> {
    let orders = 1..=tracks.orders();
    let mut names: Vec<String> = ["time".to_string(), "rpm".to_string()].into();
    names.extend(orders.clone().map(|n| format!("order{n}")));
    let mut columns: Vec<&[f64]> = vec![&tracks.time, &tracks.rpm];
    columns.extend(tracks.amp.iter().map(Vec::as_slice));
    if phases {
        names.extend(orders.map(|n| format!("phase{n}")));
        columns.extend(tracks.phase.iter().map(Vec::as_slice));
    }
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    write_csv(path, &names, &columns).map_err(|e| e.to_string())
}

/// Writes the map frame by frame, so its size on disk, not in memory, grows with the signal.
fn write_stft(
    path: &Path,
    time: &[f64],
    signal: &[f64],
    config: &StftConfig,
    sample_rate: f64,
    max_frequency: Option<f64>,
) -> Result<(), AnalysisError> {
    let io = |e: std::io::Error| {
        AnalysisError::BadConfig(format!("cannot write {}: {e}", path.display()))
    };
    let mut out =
        CsvWriter::create(path, &["time", "frequency", "magnitude", "magnitude_db"]).map_err(io)?;
    let kept = kept_bins(config, sample_rate, max_frequency);
    let bin_hz = sample_rate / config.window_len as f64;
    let mut written = Ok(());
    for_each_frame(signal, config, |k, scale, spectrum| {
        let frame_time = time[k * config.hop + config.centre_offset()];
        for (bin, value) in spectrum[..kept].iter().enumerate() {
            let amplitude = scale.amplitude(bin, *value);
            if written.is_ok() {
                written =
                    out.write_row(&[frame_time, bin as f64 * bin_hz, amplitude, to_db(amplitude)]);
            }
        }
    })?;
    written.and_then(|()| out.finish()).map_err(io)
}

fn order_table(
    options: &Args,
    config: &OrderConfig,
    sample_rate: f64,
    tracks: &OrderTracks,
) -> String {
    let band = match options.bandwidth {
        BandwidthArg::Hz(width) => format!("{width} Hz"),
        BandwidthArg::Percent(percent) => format!("{percent} % of the order"),
    };
    let (slowest, fastest) = tracks
        .rpm
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
            (lo.min(*r), hi.max(*r))
        });
    let mut text = format!(
        "{}: {} order amplitudes ({} frames of {} samples, {:?} window, hop {}, band {band}; {:.1}-{:.1} rev/min)\n",
        options.file.display(),
        options.signal,
        tracks.time.len(),
        config.stft.window_len,
        config.stft.window,
        config.stft.hop,
        slowest,
        fastest,
    );
    text += &format!("{:>10}", "rev/min");
    for n in 1..=tracks.orders() {
        text += &format!(" {:>10}", format!("order {n}"));
    }
    text += "\n";
    for rpm in &options.at {
        text += &format!("{rpm:>10.1}");
        match tracks.amplitudes_at(*rpm) {
            Some(amplitudes) => amplitudes
                .iter()
                .for_each(|a| text += &format!(" {a:>10.4}")),
            None => text += "  (speed not reached)",
        }
        text += "\n";
    }
    let separated = config.separated_above_rpm(sample_rate);
    let peaks: Vec<Option<(f64, f64)>> = (1..=tracks.orders())
        .map(|n| tracks.peak(n, separated))
        .collect();
    text += &format!(
        "peaks above {separated:.0} rev/min (below it the bands take in neighbouring orders):\n"
    );
    text += &format!("{:>10}", "peak");
    peaks
        .iter()
        .for_each(|p| text += &format!(" {:>10.4}", p.map_or(f64::NAN, |p| p.1)));
    text += &format!("\n{:>10}", "at rev/min");
    peaks
        .iter()
        .for_each(|p| text += &format!(" {:>10.1}", p.map_or(f64::NAN, |p| p.0)));
    text += "\n";
    text
}
