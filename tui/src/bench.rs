//! `--bench N`: N frames rendered into a TestBackend while stepping, timed headless.

use std::time::Instant;

use ratatui::backend::TestBackend;
use ratatui::Terminal;

use crate::app::App;
use crate::plant::PlantError;
use crate::ui;

/// The frame rate the dashboard aims at, and that the benchmark steps for.
pub const TARGET_FPS: f64 = 30.0;

#[derive(Clone, Copy, Debug)]
pub struct BenchReport {
    pub frames: u64,
    pub size: (u16, u16),
    pub wall_seconds: f64,
    pub cpu_seconds: f64,
    pub sim_seconds: f64,
    /// The real-time factor each frame stepped for at [`TARGET_FPS`].
    pub rtf: f64,
}

impl BenchReport {
    pub fn fps(&self) -> f64 {
        self.frames as f64 / self.wall_seconds
    }

    /// Share of one core while running flat out.
    pub fn cpu_share(&self) -> f64 {
        self.cpu_seconds / self.wall_seconds
    }

    /// Share of one core that the dashboard needs at [`TARGET_FPS`] and this real-time factor.
    pub fn cpu_share_at_target(&self) -> f64 {
        self.cpu_seconds / self.frames as f64 * TARGET_FPS
    }
}

impl std::fmt::Display for BenchReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "bench: {} frames of {}x{} cells, each stepping {:.4} s of simulated time ({}x real time at {} fps)",
            self.frames,
            self.size.0,
            self.size.1,
            self.rtf / TARGET_FPS,
            self.rtf,
            TARGET_FPS
        )?;
        writeln!(f, "frames per second: {:.1}", self.fps())?;
        writeln!(
            f,
            "wall time: {:.3} s, CPU time: {:.3} s ({:.0} % of one core flat out)",
            self.wall_seconds,
            self.cpu_seconds,
            100.0 * self.cpu_share()
        )?;
        writeln!(
            f,
            "simulated: {:.3} s = {:.1}x real time flat out",
            self.sim_seconds,
            self.sim_seconds / self.wall_seconds
        )?;
        write!(
            f,
            "at {} fps and {}x real time the dashboard needs {:.0} % of one core",
            TARGET_FPS,
            self.rtf,
            100.0 * self.cpu_share_at_target()
        )
    }
}

/// User plus system CPU time of this process [s], from /proc/self/stat (Linux).
pub fn cpu_seconds() -> f64 {
    // Clock ticks per second: 100 on every Linux this runs on (sysconf(_SC_CLK_TCK)).
    const TICKS_PER_SECOND: f64 = 100.0;
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return f64::NAN;
    };
    // Fields after the parenthesised command name: state is the first, utime the 12th, stime the 13th.
    let Some((_, after_name)) = stat.rsplit_once(')') else {
        return f64::NAN;
    };
    let fields: Vec<&str> = after_name.split_whitespace().collect();
    let ticks = |i: usize| fields.get(i).and_then(|s| s.parse::<f64>().ok()).unwrap_or(f64::NAN);
    (ticks(11) + ticks(12)) / TICKS_PER_SECOND
}

/// Runs `frames` frames at `rtf` into a `width`×`height` TestBackend, restarting the stop
/// whenever it ends.
pub fn run(app: &mut App, frames: u64, rtf: f64, width: u16, height: u16) -> Result<BenchReport, PlantError> {
    let mut terminal = Terminal::new(TestBackend::new(width, height)).map_err(|e| PlantError(e.to_string()))?;
    app.rtf = rtf;
    let steps_per_frame = (rtf / TARGET_FPS / app.step_size()).round() as u64;
    let mut sim_seconds = 0.0;
    let (cpu_start, wall_start) = (cpu_seconds(), Instant::now());
    for _ in 0..frames {
        if app.finished {
            app.restart();
        }
        let before = app.steps();
        app.step_n(steps_per_frame)?;
        sim_seconds += (app.steps() - before) as f64 * app.step_size();
        terminal.draw(|frame| ui::draw(frame, app)).map_err(|e| PlantError(e.to_string()))?;
    }
    Ok(BenchReport {
        frames,
        size: (width, height),
        wall_seconds: wall_start.elapsed().as_secs_f64(),
        cpu_seconds: cpu_seconds() - cpu_start,
        sim_seconds,
        rtf,
    })
}
