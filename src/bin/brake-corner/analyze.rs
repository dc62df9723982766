//! `brake-corner analyze`: order tracks (STFT bands, Vold–Kalman or the angle domain), the
//! order table at chosen speeds, the STFT map and the signal-against-speed diagram of a
//! recorded CSV (docs/model.md §6).

use std::path::{Path, PathBuf};

use brake_corner::analysis::angle_domain::{angle_order_tracks, AngleResampling, AngleTrackConfig};
use brake_corner::analysis::orders::{order_tracks, order_tracks_with_angle, Bandwidth, OrderConfig, OrderTracks};
use brake_corner::analysis::signal_math::{centred_average, sample_rate_of};
use brake_corner::analysis::signals::{write_csv, CsvWriter, Table};
use brake_corner::analysis::stft::{check_signal, for_each_frame, kept_bins, to_db, StftConfig, Window};
use brake_corner::analysis::vold_kalman::{vkf_order_tracks, VkfConfig, DEFAULT_BAND_HZ};
use brake_corner::analysis::AnalysisError;
use brake_corner::model::rad_s_to_rpm;
use brake_corner::paper::TABLE_2_RPM;

use crate::cli;

/// Analyse a recorded CSV: order tracks and table, STFT map, signal against speed
///
/// Order tracks, the order table at chosen speeds, the STFT map and the signal-against-speed
/// diagram of a recorded CSV (docs/model.md §6). Frames lie fully inside the signal; a frame's time is that of its centre sample.
/// The tracks come from the STFT's bands (the paper's method), a Vold–Kalman filter (all
/// orders at once, a row every --hop samples) or the signal resampled to rotor angle (a frame
/// of --revolutions every revolution); docs/model.md §6 says what each can and cannot.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The recorded signal
    #[arg(value_name = "FILE.csv")]
    file: PathBuf,
    /// Order tracker: stft (bands in a short-time FFT), vkf (Vold–Kalman) or angle (computed
    /// order tracking)
    #[arg(long, value_enum, default_value_t = Method::Stft)]
    method: Method,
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
    /// Band per order: W Hz, or W% of the order's frequency (stft: 5 Hz, never narrower than
    /// the window's main lobe; vkf: the -3 dB width, 2 Hz, never narrower than 1 Hz)
    #[arg(long, value_name = "W", value_parser = bandwidth)]
    bandwidth: Option<BandwidthArg>,
    /// vkf: the order p of the difference the envelopes keep small (1, 2 or 3)
    #[arg(long, value_name = "P", default_value_t = VkfConfig::default().filter_order)]
    filter_order: usize,
    /// angle: revolutions per frame (order resolution 1/R)
    #[arg(long, value_name = "R", default_value_t = AngleTrackConfig::default().revolutions)]
    revolutions: usize,
    /// angle: samples per revolution of the resampled signal
    #[arg(long, value_name = "S", default_value_t = AngleResampling::default().samples_per_revolution)]
    samples_per_rev: usize,
    /// STFT window length in samples
    #[arg(long = "window", value_name = "N", default_value_t = StftConfig::default().window_len)]
    window_len: usize,
    /// hamming (default), hann or rectangular (all periodic)
    #[arg(long, value_name = "S", value_parser = window_shape)]
    window_shape: Option<Window>,
    /// STFT hop in samples (vkf: samples between rows)
    #[arg(long, value_name = "N", default_value_t = StftConfig::default().hop)]
    hop: usize,
    /// Do not remove each frame's mean before the FFT (vkf: do not track the offset; angle:
    /// always removed)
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

#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
enum Method {
    Stft,
    Vkf,
    Angle,
}

/// The band of a proportional Vold–Kalman band at standstill, and of the offset [Hz].
const VKF_MIN_BAND_HZ: f64 = 1.0;

/// The STFT band the paper uses [Hz].
const STFT_BAND_HZ: f64 = 5.0;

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
        StftConfig { window: self.window_shape.unwrap_or(default.window), window_len: self.window_len, hop: self.hop }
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
    let column = |name: &str| table.column(name).map_err(|e| format!("{}: {e}", options.file.display()));
    let time = column("time")?;
    let signal = column(&options.signal)?;
    let speed = column(&options.speed)?;
    let in_file = |e: AnalysisError| located(&options.file, &table, e);
    let tracker = Tracker::of(options, &stft, time, signal).map_err(in_file)?;
    let angle = options.angle.as_deref().map(column).transpose()?;
    let tracks = match &tracker.settings {
        Settings::Stft(config) => match angle {
            Some(angle) => order_tracks_with_angle(time, signal, speed, angle, config),
            None => order_tracks(time, signal, speed, config),
        },
        Settings::Vkf(config) => vkf_order_tracks(time, signal, speed, angle, options.orders, options.hop, config),
        Settings::Angle(config) => angle_order_tracks(time, signal, speed, angle, options.orders, config),
    }
    .map_err(in_file)?;
    let sample_rate = tracker.sample_rate;

    if let Some(out) = &options.csv {
        write_tracks(out, &tracks, options.phases)?;
    }
    if let Some(out) = &options.stft_out {
        write_stft(out, time, signal, &stft, sample_rate, options.max_frequency).map_err(in_file)?;
    }
    if let Some(out) = &options.speed_diagram {
        // The regime table's speed axis (docs/model.md §6a): Ω1 averaged over a centred 0.25 s.
        let rpm: Vec<f64> = centred_average(time, speed, 0.125).into_iter().map(rad_s_to_rpm).collect();
        write_csv(out, &["time", "rpm", &options.signal], &[time, &rpm, signal]).map_err(|e| e.to_string())?;
    }
    crate::cli::emit(&order_table(options, &tracker, &tracks));
    Ok(())
}

/// The chosen tracker's settings.
enum Settings {
    Stft(OrderConfig),
    Vkf(VkfConfig),
    Angle(AngleTrackConfig),
}

/// The tracker the options ask for, on a signal of this sample rate.
struct Tracker {
    settings: Settings,
    sample_rate: f64,
}

impl Tracker {
    fn of(options: &Args, stft: &StftConfig, time: &[f64], signal: &[f64]) -> Result<Tracker, AnalysisError> {
        let band = |default_hz: f64, min_hz: f64| match options.bandwidth {
            None => Bandwidth::Constant(default_hz),
            Some(BandwidthArg::Hz(width)) => Bandwidth::Constant(width),
            Some(BandwidthArg::Percent(percent)) => Bandwidth::PercentOfOrder { percent, min_hz },
        };
        let (settings, sample_rate) = match options.method {
            Method::Stft => {
                let sample_rate = check_signal(time, signal, stft)?;
                let main_lobe = stft.window.main_lobe_bins() * sample_rate / stft.window_len as f64;
                let config = OrderConfig {
                    stft: stft.clone(),
                    orders: options.orders,
                    bandwidth: band(STFT_BAND_HZ, main_lobe),
                    remove_mean: !options.keep_mean,
                };
                (Settings::Stft(config), sample_rate)
            }
            Method::Vkf => {
                let config = VkfConfig {
                    bandwidth: band(DEFAULT_BAND_HZ, VKF_MIN_BAND_HZ),
                    filter_order: options.filter_order,
                    track_offset: !options.keep_mean,
                    knot_spacing: None,
                };
                config.validate()?;
                (Settings::Vkf(config), sample_rate_of(time)?)
            }
            Method::Angle => {
                if options.bandwidth.is_some() {
                    return Err(AnalysisError::BadConfig(
                        "--bandwidth has no meaning for --method angle (its orders sit on bins: --revolutions sets the resolution)".into(),
                    ));
                }
                let config = AngleTrackConfig {
                    resampling: AngleResampling {
                        samples_per_revolution: options.samples_per_rev,
                        ..AngleResampling::default()
                    },
                    revolutions: options.revolutions,
                    ..AngleTrackConfig::default()
                };
                config.resampling.validate()?;
                (Settings::Angle(config), sample_rate_of(time)?)
            }
        };
        Ok(Tracker { settings, sample_rate })
    }

    /// What the tracks are, for the table's first line.
    fn describe(&self, options: &Args, rows: usize) -> String {
        let band = match options.bandwidth {
            Some(BandwidthArg::Percent(percent)) => format!("{percent} % of the order"),
            Some(BandwidthArg::Hz(width)) => format!("{width} Hz"),
            None => match &self.settings {
                Settings::Vkf(_) => format!("{} Hz", DEFAULT_BAND_HZ),
                _ => format!("{STFT_BAND_HZ} Hz"),
            },
        };
        match &self.settings {
            Settings::Stft(config) => format!(
                "{rows} frames of {} samples, {:?} window, hop {}, band {band}",
                config.stft.window_len, config.stft.window, config.stft.hop
            ),
            Settings::Vkf(config) => {
                format!("Vold-Kalman, band {band}, p = {}, a row every {} samples", config.filter_order, options.hop)
            }
            Settings::Angle(config) => format!(
                "{rows} frames of {} revolutions at {} samples per revolution, Hann window",
                config.revolutions, config.resampling.samples_per_revolution
            ),
        }
    }

    /// The speed below which the tracks are no single order's, and why.
    fn separated_above(&self, orders: usize) -> (f64, &'static str) {
        match &self.settings {
            Settings::Stft(config) => {
                (config.separated_above_rpm(self.sample_rate), "below it the bands take in neighbouring orders")
            }
            Settings::Vkf(config) => (config.separated_above_rpm(orders), "below it the orders' pass bands overlap"),
            Settings::Angle(config) => (config.resampling.min_rpm, "below it the signal is not resampled"),
        }
    }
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
    let io = |e: std::io::Error| AnalysisError::BadConfig(format!("cannot write {}: {e}", path.display()));
    let mut out = CsvWriter::create(path, &["time", "frequency", "magnitude", "magnitude_db"]).map_err(io)?;
    let kept = kept_bins(config, sample_rate, max_frequency);
    let bin_hz = sample_rate / config.window_len as f64;
    let mut written = Ok(());
    for_each_frame(signal, config, |k, scale, spectrum| {
        let frame_time = time[k * config.hop + config.centre_offset()];
        for (bin, value) in spectrum[..kept].iter().enumerate() {
            let amplitude = scale.amplitude(bin, *value);
            if written.is_ok() {
                written = out.write_row(&[frame_time, bin as f64 * bin_hz, amplitude, to_db(amplitude)]);
            }
        }
    })?;
    written.and_then(|()| out.finish()).map_err(io)
}

fn order_table(options: &Args, tracker: &Tracker, tracks: &OrderTracks) -> String {
    let (slowest, fastest) =
        tracks.rpm.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| (lo.min(*r), hi.max(*r)));
    let mut text = format!(
        "{}: {} order amplitudes ({}; {:.1}-{:.1} rev/min)\n",
        options.file.display(),
        options.signal,
        tracker.describe(options, tracks.time.len()),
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
            Some(amplitudes) => amplitudes.iter().for_each(|a| text += &format!(" {a:>10.4}")),
            None => text += "  (speed not reached)",
        }
        text += "\n";
    }
    let (separated, why) = tracker.separated_above(tracks.orders());
    let peaks: Vec<Option<(f64, f64)>> = (1..=tracks.orders()).map(|n| tracks.peak(n, separated)).collect();
    text += &format!("peaks above {separated:.0} rev/min ({why}):\n");
    text += &format!("{:>10}", "peak");
    peaks.iter().for_each(|p| text += &format!(" {:>10.4}", p.map_or(f64::NAN, |p| p.1)));
    text += &format!("\n{:>10}", "at rev/min");
    peaks.iter().for_each(|p| text += &format!(" {:>10.1}", p.map_or(f64::NAN, |p| p.0)));
    text += "\n";
    text
}
