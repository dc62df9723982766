//! The dashboard's state and what the keys do. It steps the plant in an integer-counted loop,
//! keeps the histories the panels draw, and knows nothing of terminals.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use brake_corner::analysis::regimes::ContactKind;
use brake_corner::model::ClearanceModel;
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

use crate::plant::{Plant, PlantError, RunSetup};
use crate::tracker::{OrderFrame, OrderTracker, ORDERS};

/// Real-time factors offered by + and −.
pub const SPEED_LADDER: [f64; 12] = [0.1, 0.25, 0.5, 0.75, 1.0, 2.0, 5.0, 10.0, 20.0, 30.0, 50.0, 100.0];
/// The paper's 20 s stop then takes about 27 s to watch.
pub const DEFAULT_RTF: f64 = 0.75;
/// Pressure change per p / P [Pa].
pub const PRESSURE_STEP: f64 = 0.01e6;
/// Highest pressure P offers [Pa] (about three times the paper's).
pub const PRESSURE_MAX: f64 = 0.5e6;
/// Backlash change per b / B [rad] (0.05°).
pub const BACKLASH_STEP: f64 = 0.05 * std::f64::consts::PI / 180.0;
/// How far back the regime looks at the contact state [s].
pub const REGIME_MEMORY: f64 = 1.0;
/// Every n-th sample goes into the torque-vs-speed plot (512 Hz: ≈ 22 points per 23 Hz cycle).
const TORQUE_SPEED_DECIMATION: u64 = 4;
/// A run ends this long after the rotor comes to rest [s] ...
const AFTER_STANDSTILL: f64 = 0.5;
/// ... or at this time, whichever comes first [s].
pub const MAX_RUN_TIME: f64 = 300.0;
/// The displayed frame rate and real-time factor are averages over this much wall time [s].
const RATE_WINDOW: f64 = 0.5;

/// The model the m key switches to: exact → tanh → none → exact.
pub fn next_clearance_model(model: ClearanceModel) -> ClearanceModel {
    match model {
        ClearanceModel::Exact => ClearanceModel::Tanh,
        ClearanceModel::Tanh => ClearanceModel::None,
        ClearanceModel::None => ClearanceModel::Exact,
    }
}

/// Where the outputs the dashboard reads sit in the outputs row.
struct Columns {
    t_norm: usize,
    omega1: usize,
    contact: usize,
    events: usize,
    tf: usize,
    stuck: usize,
}

impl Columns {
    fn find(names: &[String]) -> Result<Columns, PlantError> {
        let at = |name: &str| {
            names.iter().position(|n| n == name).ok_or_else(|| PlantError(format!("the plant has no output `{name}`")))
        };
        Ok(Columns {
            t_norm: at("T_norm")?,
            omega1: at("omega1")?,
            contact: at("contact")?,
            events: at("events")?,
            tf: at("Tf")?,
            stuck: at("stuck")?,
        })
    }
}

/// The newest values, as the panels show them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Readout {
    pub time: f64,
    pub t_norm: f64,
    pub rpm: f64,
    pub contact: i32,
    pub events: u64,
    /// Friction torque [N·m].
    pub tf: f64,
    pub stuck: bool,
}

/// Frames, wall time and simulated time since the rates were last shown.
#[derive(Default)]
struct RateWindow {
    frames: u64,
    wall_seconds: f64,
    sim_seconds: f64,
}

/// Makes a fresh order tracker for a run (a restart starts its window anew).
pub type TrackerFactory = Box<dyn Fn() -> Box<dyn OrderTracker>>;

pub struct App {
    plant: Box<dyn Plant>,
    make_tracker: TrackerFactory,
    tracker: Box<dyn OrderTracker>,
    columns: Columns,
    row: Vec<f64>,
    /// The run's settings; `p_r` follows the live pressure.
    pub setup: RunSetup,
    step_size: f64,
    steps: u64,
    /// Simulated time owed to the wall clock, not yet stepped [s].
    owed_sim_time: f64,
    readout: Readout,
    /// Every step: time, then the outputs (the CSV rows).
    recording: Vec<f64>,
    /// (rev/min, T_norm), decimated.
    pub torque_speed: Vec<(f64, f64)>,
    /// Smallest and largest T_norm so far (the plot's range).
    pub torque_range: (f64, f64),
    /// Per order: (rev/min, amplitude) of every tracker frame.
    pub order_tracks: [Vec<(f64, f64)>; ORDERS],
    pub orders_now: [f64; ORDERS],
    pub orders_peak: [f64; ORDERS],
    last_free_flight: Option<f64>,
    last_positive_contact: Option<f64>,
    standstill_at: Option<f64>,
    pub rtf: f64,
    pub paused: bool,
    pub finished: bool,
    pub show_help: bool,
    pub quit: bool,
    pub fps: f64,
    pub achieved_rtf: f64,
    rates: RateWindow,
    /// A note for the status line (e.g. where the CSV went).
    pub message: Option<String>,
    /// What stopped the stepping.
    pub error: Option<String>,
}

fn clean_orders() -> [f64; ORDERS] {
    [f64::NAN; ORDERS]
}

impl App {
    /// A dashboard on an opened plant, with its run already initialized at the plant's defaults.
    pub fn new(plant: Box<dyn Plant>, make_tracker: TrackerFactory) -> Result<App, PlantError> {
        let info = plant.info();
        let columns = Columns::find(&info.output_names)?;
        let row = vec![0.0; info.output_names.len()];
        let (setup, step_size) = (info.defaults, info.step_size);
        let tracker = make_tracker();
        let mut app = App {
            plant,
            make_tracker,
            tracker,
            columns,
            row,
            setup,
            step_size,
            steps: 0,
            owed_sim_time: 0.0,
            readout: Readout::default(),
            recording: Vec::new(),
            torque_speed: Vec::new(),
            torque_range: (0.0, 0.0),
            order_tracks: Default::default(),
            orders_now: clean_orders(),
            orders_peak: clean_orders(),
            last_free_flight: None,
            last_positive_contact: None,
            standstill_at: None,
            rtf: DEFAULT_RTF,
            paused: false,
            finished: false,
            show_help: false,
            quit: false,
            fps: 0.0,
            achieved_rtf: 0.0,
            rates: RateWindow::default(),
            message: None,
            error: None,
        };
        app.read_back()?;
        Ok(app)
    }

    pub fn plant(&mut self) -> &mut dyn Plant {
        self.plant.as_mut()
    }

    pub fn source(&self) -> &str {
        &self.plant.info().source
    }

    pub fn step_size(&self) -> f64 {
        self.step_size
    }

    /// Communication steps taken in this run.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    pub fn time(&self) -> f64 {
        self.steps as f64 * self.step_size
    }

    pub fn readout(&self) -> Readout {
        self.readout
    }

    pub fn tracker_lag(&self) -> f64 {
        self.tracker.lag_seconds()
    }

    /// Rows recorded in this run (one per step, plus the start).
    pub fn recorded_rows(&self) -> usize {
        self.recording.len() / (self.row.len() + 1)
    }

    /// Linear critical speed of order n [rev/min]: n·f1 = ωn/2π.
    pub fn critical_rpm(&self, order: usize) -> f64 {
        60.0 * self.plant.info().omega_n / (2.0 * std::f64::consts::PI * order as f64)
    }

    /// The kind of contact over the last [`REGIME_MEMORY`] seconds, decided from the contact
    /// output (the regime table's kinds, docs/model.md §6a).
    pub fn regime(&self) -> ContactKind {
        let now = self.readout.time;
        let recent = |seen: Option<f64>| seen.is_some_and(|t| now - t <= REGIME_MEMORY);
        if recent(self.last_positive_contact) {
            ContactKind::DoubleSided
        } else if recent(self.last_free_flight) {
            ContactKind::SingleSided
        } else {
            ContactKind::FullContact
        }
    }

    fn running(&self) -> bool {
        !(self.paused || self.finished || self.error.is_some())
    }

    /// Steps as far as `wall_seconds` of wall time at the current real-time factor asks, but
    /// for at most `budget` of wall time (what cannot be done in time is dropped, so a slow
    /// machine runs slower instead of falling ever further behind). Returns the steps taken.
    pub fn advance(&mut self, wall_seconds: f64, budget: Duration) -> u64 {
        if !self.running() {
            self.owed_sim_time = 0.0;
            return 0;
        }
        self.owed_sim_time += wall_seconds * self.rtf;
        let wanted = (self.owed_sim_time / self.step_size).floor() as u64;
        let started = Instant::now();
        let mut taken = 0;
        while taken < wanted && self.running() {
            if let Err(e) = self.step_once() {
                self.error = Some(e.to_string());
                break;
            }
            taken += 1;
            if taken % 64 == 0 && started.elapsed() > budget {
                break;
            }
        }
        self.owed_sim_time = if taken < wanted { 0.0 } else { self.owed_sim_time - taken as f64 * self.step_size };
        self.rates.sim_seconds += taken as f64 * self.step_size;
        taken
    }

    /// Counts a drawn frame that took `wall_seconds` since the previous one.
    pub fn frame_drawn(&mut self, wall_seconds: f64) {
        let r = &mut self.rates;
        r.frames += 1;
        r.wall_seconds += wall_seconds;
        if r.wall_seconds >= RATE_WINDOW {
            self.fps = r.frames as f64 / r.wall_seconds;
            self.achieved_rtf = r.sim_seconds / r.wall_seconds;
            *r = RateWindow::default();
        }
    }

    /// Takes `n` steps now, whatever the clock says (tests, benchmarks).
    pub fn step_n(&mut self, n: u64) -> Result<(), PlantError> {
        for _ in 0..n {
            if !self.running() {
                break;
            }
            self.step_once()?;
        }
        Ok(())
    }

    fn step_once(&mut self) -> Result<(), PlantError> {
        let t = self.time();
        self.plant.do_step(t, self.step_size)?;
        self.steps += 1;
        self.read_back()
    }

    /// Reads the outputs at the current step and updates everything that follows from them.
    fn read_back(&mut self) -> Result<(), PlantError> {
        self.plant.read_outputs(&mut self.row)?;
        let time = self.time();
        let c = &self.columns;
        self.readout = Readout {
            time,
            t_norm: self.row[c.t_norm],
            rpm: brake_corner::model::rad_s_to_rpm(self.row[c.omega1]),
            contact: self.row[c.contact] as i32,
            events: self.row[c.events] as u64,
            tf: self.row[c.tf],
            stuck: self.row[c.stuck] != 0.0,
        };
        let omega1 = self.row[c.omega1];
        self.recording.push(time);
        self.recording.extend_from_slice(&self.row);
        let r = self.readout;
        if self.steps.is_multiple_of(TORQUE_SPEED_DECIMATION) {
            self.torque_speed.push((r.rpm, r.t_norm));
            self.torque_range = (self.torque_range.0.min(r.t_norm), self.torque_range.1.max(r.t_norm));
        }
        match r.contact {
            0 => self.last_free_flight = Some(time),
            1 => self.last_positive_contact = Some(time),
            _ => {}
        }
        match self.tracker.push(time, r.t_norm, omega1) {
            Ok(Some(frame)) => self.take_frame(&frame),
            Ok(None) => {}
            // The run goes on without order tracks; the status line says why.
            Err(e) => self.message = Some(format!("order tracker: {e}")),
        }
        if r.stuck && self.standstill_at.is_none() {
            self.standstill_at = Some(time);
        }
        let rested = self.standstill_at.is_some_and(|t| time >= t + AFTER_STANDSTILL);
        if rested || time >= MAX_RUN_TIME {
            self.finished = true;
        }
        Ok(())
    }

    fn take_frame(&mut self, frame: &OrderFrame) {
        if frame.rpm < self.tracker.separated_above_rpm() {
            // The bands overlap here (all sit at 0 Hz at standstill): no order to show.
            self.orders_now = clean_orders();
            return;
        }
        for (n, amplitude) in frame.amplitude.iter().copied().take(ORDERS).enumerate() {
            self.orders_now[n] = amplitude;
            if amplitude.is_finite() {
                self.order_tracks[n].push((frame.rpm, amplitude));
                // The peak starts as NaN (no frame yet).
                if self.orders_peak[n].is_nan() || self.orders_peak[n] < amplitude {
                    self.orders_peak[n] = amplitude;
                }
            }
        }
    }

    /// A fresh run at t = 0 with the current settings.
    pub fn restart(&mut self) {
        self.error = None;
        if let Err(e) = self.plant.restart(&self.setup) {
            self.error = Some(e.to_string());
            return;
        }
        self.tracker = (self.make_tracker)();
        self.steps = 0;
        self.owed_sim_time = 0.0;
        self.recording.clear();
        self.torque_speed.clear();
        self.torque_range = (0.0, 0.0);
        self.order_tracks.iter_mut().for_each(Vec::clear);
        self.orders_now = clean_orders();
        self.orders_peak = clean_orders();
        self.last_free_flight = None;
        self.last_positive_contact = None;
        self.standstill_at = None;
        self.finished = false;
        if let Err(e) = self.read_back() {
            self.error = Some(e.to_string());
        }
    }

    /// Sets the pressure input live (clamped to 0 ..= [`PRESSURE_MAX`]).
    pub fn set_pressure(&mut self, p_r: f64) {
        let p_r = p_r.clamp(0.0, PRESSURE_MAX);
        match self.plant.set_pressure(p_r) {
            Ok(()) => self.setup.p_r = p_r,
            Err(e) => self.error = Some(e.to_string()),
        }
    }

    fn change_speed(&mut self, faster: bool) {
        let position = SPEED_LADDER.iter().position(|&f| f >= self.rtf - 1e-9).unwrap_or(SPEED_LADDER.len() - 1);
        let next = if faster { (position + 1).min(SPEED_LADDER.len() - 1) } else { position.saturating_sub(1) };
        self.rtf = SPEED_LADDER[next];
    }

    fn restart_with(&mut self, setup: RunSetup) {
        self.setup = setup;
        self.restart();
    }

    pub fn handle_key(&mut self, key: KeyEvent) {
        if key.modifiers.contains(KeyModifiers::CONTROL) && key.code == KeyCode::Char('c') {
            self.quit = true;
            return;
        }
        let setup = self.setup;
        match key.code {
            KeyCode::Char('q') => self.quit = true,
            KeyCode::Char('?') => self.show_help = !self.show_help,
            KeyCode::Esc => self.show_help = false,
            KeyCode::Char(' ') => self.paused = !self.paused,
            KeyCode::Char('+') | KeyCode::Char('=') => self.change_speed(true),
            KeyCode::Char('-') | KeyCode::Char('_') => self.change_speed(false),
            KeyCode::Char('r') => self.restart(),
            KeyCode::Char('p') => self.set_pressure(setup.p_r - PRESSURE_STEP),
            KeyCode::Char('P') => self.set_pressure(setup.p_r + PRESSURE_STEP),
            KeyCode::Char('b') => self.restart_with(RunSetup { b: (setup.b - BACKLASH_STEP).max(0.0), ..setup }),
            KeyCode::Char('B') => self.restart_with(RunSetup { b: setup.b + BACKLASH_STEP, ..setup }),
            KeyCode::Char('m') => {
                let next = next_clearance_model(setup.clearance_model);
                self.restart_with(RunSetup { clearance_model: next, ..setup })
            }
            KeyCode::Char('s') => {
                let path = PathBuf::from(self.csv_name());
                self.message = Some(match self.save_csv(&path) {
                    Ok(rows) => format!("saved {rows} rows to {}", path.display()),
                    Err(e) => format!("could not save {}: {e}", path.display()),
                });
            }
            _ => {}
        }
    }

    /// A file name that tells the run's settings and does not overwrite an earlier save.
    pub fn csv_name(&self) -> String {
        let stamp =
            std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
        format!(
            "brakecorner-p{:.0}kPa-b{:.3}deg-m{}-{stamp}.csv",
            self.setup.p_r / 1e3,
            self.setup.b.to_degrees(),
            self.setup.clearance_model.code()
        )
    }

    /// Writes `time,<outputs>` for every step of the run; returns the rows written.
    pub fn save_csv(&self, path: &Path) -> std::io::Result<usize> {
        use std::io::Write;
        let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
        writeln!(out, "time,{}", self.plant.info().output_names.join(","))?;
        let width = self.row.len() + 1;
        for row in self.recording.chunks(width) {
            let line: Vec<String> = row.iter().map(|v| v.to_string()).collect();
            writeln!(out, "{}", line.join(","))?;
        }
        out.flush()?;
        Ok(self.recording.len() / width)
    }
}
