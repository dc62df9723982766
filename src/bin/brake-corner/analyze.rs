//! `brake-corner analyze`: order tracks, the order table at chosen speeds, the STFT map and
//! the signal-against-speed diagram of a recorded CSV (SPEC.md §6).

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

const USAGE: &str = "\
usage: brake-corner analyze FILE.csv [options]
  --signal NAME        column to analyse (default T_norm)
  --speed NAME         rotor speed column in rad/s (default omega1)
  --angle NAME         rotor angle column in rad for the phases (default: integrate the speed)
  --orders N           track orders 1..N (default 5)
  --bandwidth W        band per order: W Hz (default 5), or W% of the order's frequency
                       (never narrower than the window's main lobe)
  --window N           STFT window length in samples (default 4096)
  --window-shape S     hamming (default), hann or rectangular (all periodic)
  --hop N              STFT hop in samples (default 98)
  --keep-mean          do not remove each frame's mean before the FFT
  --csv OUT            write time,rpm,order1,...,orderN (amplitudes in the signal's units)
  --phases             with --csv: add phase1,...,phaseN [rad] against sin(n*theta1)
  --stft OUT           write the STFT map: time,frequency,magnitude,magnitude_db
                       (single-sided amplitude in signal units, dB re 1.0)
  --max-frequency HZ   with --stft: keep bins up to HZ (default: all)
  --speed-diagram OUT  write time,rpm,SIGNAL with rpm averaged over a centred 0.25 s
  --at R1,R2,...       speeds [rev/min] of the printed order table (default 975,635)
frames lie fully inside the signal; a frame's time is that of its centre sample";

#[derive(Debug, Clone, Copy)]
enum BandwidthArg {
    Hz(f64),
    Percent(f64),
}

#[derive(Debug)]
struct Options {
    file: PathBuf,
    signal: String,
    speed: String,
    angle: Option<String>,
    orders: usize,
    bandwidth: BandwidthArg,
    stft: StftConfig,
    remove_mean: bool,
    csv: Option<PathBuf>,
    phases: bool,
    stft_out: Option<PathBuf>,
    max_frequency: Option<f64>,
    speed_diagram: Option<PathBuf>,
    at: Vec<f64>,
}

/// Runs `analyze` with the arguments after the word `analyze`.
pub fn run(args: &[String]) -> Result<(), String> {
    if args.iter().any(|a| a == "--help" || a == "-h") {
        crate::outln!("{USAGE}");
        return Ok(());
    }
    let options = parse(args)?;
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
    let sample_rate = check_signal(time, signal, &options.stft).map_err(in_file)?;
    let config = OrderConfig {
        stft: options.stft.clone(),
        orders: options.orders,
        bandwidth: match options.bandwidth {
            BandwidthArg::Hz(width) => Bandwidth::Constant(width),
            BandwidthArg::Percent(percent) => Bandwidth::PercentOfOrder {
                percent,
                min_hz: options.stft.window.main_lobe_bins() * sample_rate
                    / options.stft.window_len as f64,
            },
        },
        remove_mean: options.remove_mean,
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
            &options.stft,
            sample_rate,
            options.max_frequency,
        )
        .map_err(in_file)?;
    }
    if let Some(out) = &options.speed_diagram {
        // The regime table's speed axis (SPEC §6a): Ω1 averaged over a centred 0.25 s.
        let rpm: Vec<f64> = centred_average(time, speed, 0.125).into_iter().map(rad_s_to_rpm).collect();
        write_csv(
            out,
            &["time", "rpm", &options.signal],
            &[time, &rpm, signal],
        )
        .map_err(|e| e.to_string())?;
    }
    crate::cli::emit(&order_table(&options, &config, sample_rate, &tracks));
    Ok(())
}

/// An analysis error, with the file and line of the sample it is about.
fn located(file: &Path, table: &Table, error: AnalysisError) -> String {
    match error.sample_index().and_then(|row| table.line_of_row(row)) {
        Some(line) => format!("{}:{line}: {error}", file.display()),
        None => format!("{}: {error}", file.display()),
    }
}

fn parse(args: &[String]) -> Result<Options, String> {
    let mut file = None;
    let mut options = Options {
        file: PathBuf::new(),
        signal: "T_norm".into(),
        speed: "omega1".into(),
        angle: None,
        orders: 5,
        bandwidth: BandwidthArg::Hz(5.0),
        stft: StftConfig::default(),
        remove_mean: true,
        csv: None,
        phases: false,
        stft_out: None,
        max_frequency: None,
        speed_diagram: None,
        at: TABLE_2_RPM.to_vec(),
    };
    let mut rest = args.iter();
    while let Some(arg) = rest.next() {
        let mut value = || {
            rest.next()
                .ok_or_else(|| format!("{arg} needs a value\n{USAGE}"))
        };
        match arg.as_str() {
            "--signal" => options.signal = value()?.clone(),
            "--speed" => options.speed = value()?.clone(),
            "--angle" => options.angle = Some(value()?.clone()),
            "--orders" => options.orders = number(arg, value()?)?,
            "--bandwidth" => options.bandwidth = bandwidth(value()?)?,
            "--window" => options.stft.window_len = number(arg, value()?)?,
            "--window-shape" => {
                let name = value()?;
                options.stft.window = Window::parse(name).ok_or_else(|| {
                    format!("--window-shape {name}: unknown (hamming, hann or rectangular)")
                })?
            }
            "--hop" => options.stft.hop = number(arg, value()?)?,
            "--keep-mean" => options.remove_mean = false,
            "--csv" => options.csv = Some(value()?.into()),
            "--phases" => options.phases = true,
            "--stft" => options.stft_out = Some(value()?.into()),
            "--max-frequency" => options.max_frequency = Some(positive(arg, value()?)?),
            "--speed-diagram" => options.speed_diagram = Some(value()?.into()),
            "--at" => {
                options.at = value()?
                    .split(',')
                    .map(|s| positive(arg, s))
                    .collect::<Result<_, _>>()?;
            }
            flag if flag.starts_with("--") => {
                return Err(format!("unknown option {flag}\n{USAGE}"))
            }
            path if file.is_none() => file = Some(PathBuf::from(path)),
            extra => {
                return Err(format!(
                    "unexpected argument `{extra}` (one FILE.csv only)\n{USAGE}"
                ))
            }
        }
    }
    options.file = file.ok_or_else(|| format!("no FILE.csv given\n{USAGE}"))?;
    if options.orders == 0 {
        return Err("--orders 0: track at least order 1".into());
    }
    options.stft.validate().map_err(|e| e.to_string())?;
    Ok(options)
}

fn number<T: std::str::FromStr>(option: &str, text: &str) -> Result<T, String> {
    text.trim()
        .parse()
        .map_err(|_| format!("{option} {text}: not a valid number"))
}

fn positive(option: &str, text: &str) -> Result<f64, String> {
    match number::<f64>(option, text)? {
        v if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("{option} {text}: must be a positive number")),
    }
}

fn bandwidth(text: &str) -> Result<BandwidthArg, String> {
    match text.strip_suffix('%') {
        Some(percent) => positive("--bandwidth", percent).map(BandwidthArg::Percent),
        None => positive("--bandwidth", text).map(BandwidthArg::Hz),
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
    options: &Options,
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
