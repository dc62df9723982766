//! brake-tui: watch a BrakeCorner stop live in the terminal (or benchmark it headless).

use std::process::ExitCode;
use std::time::{Duration, Instant};

use clap::Parser as _;
use crossterm::event::{self, Event, KeyEventKind};
use ratatui::DefaultTerminal;

use brake_tui::app::{App, TrackerFactory};
use brake_tui::cli::{Options, BENCH_RTF};
use brake_tui::fmu_plant::FmuPlant;
use brake_tui::plant::{Plant, PlantError};
use brake_tui::sim_plant::SimPlant;
use brake_tui::tracker::{low_lag_tracker, stft_tracker};
use brake_tui::{bench, ui};

/// One frame every 32 ms: a little over 30 frames per second.
const FRAME: Duration = Duration::from_millis(32);
/// Wall time a frame may spend stepping; the rest draws and waits for keys.
const STEP_BUDGET: Duration = Duration::from_millis(24);

fn open(options: &Options) -> Result<App, PlantError> {
    let plant: Box<dyn Plant> =
        if options.engine { Box::new(SimPlant::paper()?) } else { Box::new(FmuPlant::open(&options.fmu)?) };
    let (window, sample_rate) = (options.window(), 1.0 / plant.info().step_size);
    let (time_constant, hop) = (options.time_constant, options.hop);
    // Check the settings once here, so that the factories' later calls cannot fail.
    stft_tracker(&window, sample_rate).map_err(|e| PlantError(format!("order tracker: {e}")))?;
    low_lag_tracker(time_constant, hop, sample_rate).map_err(|e| PlantError(format!("bar tracker: {e}")))?;
    let chart: TrackerFactory = Box::new(move || stft_tracker(&window, sample_rate).expect("checked at start"));
    let mut app = App::new(plant, chart)?;
    if !options.stft_bars {
        let bars: TrackerFactory =
            Box::new(move || low_lag_tracker(time_constant, hop, sample_rate).expect("checked at start"));
        app = app.with_bar_tracker(bars);
    }
    app.rtf = options.rtf;
    Ok(app)
}

fn run_dashboard(terminal: &mut DefaultTerminal, app: &mut App) -> std::io::Result<()> {
    let mut last_frame = Instant::now();
    // Frames start on a fixed cadence, so time spent drawing does not lower the frame rate.
    let mut deadline = last_frame;
    while !app.quit {
        let frame_start = Instant::now();
        let wall = frame_start.duration_since(last_frame).as_secs_f64();
        last_frame = frame_start;
        app.advance(wall, STEP_BUDGET);
        terminal.draw(|frame| ui::draw(frame, app))?;
        app.frame_drawn(wall);
        deadline = (deadline + FRAME).max(frame_start);
        while !app.quit && event::poll(deadline.saturating_duration_since(Instant::now()))? {
            if let Event::Key(key) = event::read()? {
                if key.kind == KeyEventKind::Press {
                    app.handle_key(key);
                }
            }
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    // Usage errors exit 2 from clap, as they always did.
    let options = Options::parse();
    let mut app = match open(&options) {
        Ok(app) => app,
        Err(e) => {
            eprintln!("brake-tui: {e}");
            return ExitCode::FAILURE;
        }
    };
    if let Some(frames) = options.bench {
        let (width, height) = options.bench_size;
        return match bench::run(&mut app, frames, BENCH_RTF, width, height) {
            Ok(report) => {
                println!("{report}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("brake-tui: {e}");
                ExitCode::FAILURE
            }
        };
    }
    // ratatui::run restores the terminal on return and (through its hook) on panic.
    let outcome = ratatui::run(|terminal| run_dashboard(terminal, &mut app));
    if let Err(e) = outcome {
        eprintln!("brake-tui: terminal: {e}");
        return ExitCode::FAILURE;
    }
    if let Some(error) = &app.error {
        eprintln!("brake-tui: the run stopped: {error}");
    }
    ExitCode::SUCCESS
}
