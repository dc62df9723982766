//! The runner: stops on rayon's pool, result lines written in design order as they complete.

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, PoisonError};
use std::time::Instant;

use super::stop::{run_stop, StopSummary};
use super::{results, Design, SweepError};

/// How a sweep runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepOptions {
    /// A stop that has not stood still by this time (in s) ends there, with an error that says so.
    pub stop_time: f64,
    /// Keep the rows the results file already has and run only the others.
    pub resume: bool,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions { stop_time: 60.0, resume: false }
    }
}

/// Where a running sweep is, after each written row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// Rows of this run written so far.
    pub written: usize,
    /// Rows this run has to write.
    pub total: usize,
    /// Finished rows with an error.
    pub failed: usize,
}

/// What a sweep did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepSummary {
    /// Stops run (and written) by this call.
    pub ran: usize,
    /// Of those, stops with an error.
    pub failed: usize,
    /// Rows the results file had already (with `resume`).
    pub kept: usize,
    pub threads: usize,
    pub seconds: f64,
}

/// Runs every stop of `design` that `out` does not have yet (all of them unless
/// `options.resume`) on rayon's current pool (`RAYON_NUM_THREADS` threads by default), and
/// writes their lines to `out` in design order. A line is written as soon as every line before
/// it is, so a sweep that is killed leaves complete rows behind (and at most one half-written
/// line, which `resume` drops). `progress` is called after every written row.
pub fn run_sweep(
    design: &Design,
    out: &Path,
    options: &SweepOptions,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<SweepSummary, SweepError> {
    if !(options.stop_time.is_finite() && options.stop_time > 0.0) {
        return Err(SweepError::Options(format!("stop time {} s: must be > 0", options.stop_time)));
    }
    let started = Instant::now();
    let (file, kept) = open_results(design, out, options.resume)?;
    let todo: Vec<usize> = (0..design.rows().len()).filter(|row| !kept.contains(row)).collect();
    let writer = Mutex::new(InOrder { file, next: 0, pending: BTreeMap::new(), failed: 0 });
    let next_position = AtomicUsize::new(0);
    let write_failed = AtomicBool::new(false);
    let write_error = Mutex::new(None);
    rayon::broadcast(|_| {
        while !write_failed.load(Ordering::Relaxed) {
            let position = next_position.fetch_add(1, Ordering::Relaxed);
            let Some(&row) = todo.get(position) else { break };
            let summary = run_guarded(design, row, options.stop_time);
            let line = results::line(design, row, &summary);
            let mut writer = writer.lock().unwrap_or_else(PoisonError::into_inner);
            match writer.add(position, line, summary.error.is_some()) {
                Ok(()) => progress(Progress { written: writer.next, total: todo.len(), failed: writer.failed }),
                Err(e) => {
                    write_failed.store(true, Ordering::Relaxed);
                    *write_error.lock().unwrap_or_else(PoisonError::into_inner) = Some(e);
                }
            }
        }
    });
    if let Some(e) = write_error.into_inner().unwrap_or_else(PoisonError::into_inner) {
        return Err(SweepError::Results(format!("{}: {e}", out.display())));
    }
    let writer = writer.into_inner().unwrap_or_else(PoisonError::into_inner);
    Ok(SweepSummary {
        ran: writer.next,
        failed: writer.failed,
        kept: kept.len(),
        threads: rayon::current_num_threads(),
        seconds: started.elapsed().as_secs_f64(),
    })
}

/// Runs the stops `rows` of `design` on rayon's current pool and returns their result lines
/// (with newlines) in the order of `rows`: a part of a sweep kept in memory, for a caller that
/// ships the lines elsewhere (the Python package's Dask tasks) instead of writing a file.
pub fn run_rows(design: &Design, rows: &[usize], stop_time: f64) -> Vec<String> {
    use rayon::prelude::*;
    rows.par_iter().map(|&row| results::line(design, row, &run_guarded(design, row, stop_time))).collect()
}

/// One stop; a panic in the engine is that stop's error, not the end of the sweep.
fn run_guarded(design: &Design, row: usize, stop_time: f64) -> StopSummary {
    let (params, inputs) = match design.stop(row) {
        Ok(setup) => setup,
        Err(e) => return StopSummary::failed(e.to_string()),
    };
    catch_unwind(AssertUnwindSafe(|| run_stop(params, inputs, stop_time))).unwrap_or_else(|panic| {
        let message = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        StopSummary::failed(format!("internal error (panic): {message}"))
    })
}

/// The results file ready for appending, with the rows it already has.
fn open_results(
    design: &Design,
    out: &Path,
    resume: bool,
) -> Result<(File, std::collections::BTreeSet<usize>), SweepError> {
    let source = out.display().to_string();
    let io = |e: std::io::Error| SweepError::Results(format!("{source}: {e}"));
    let existing = match resume {
        true => match std::fs::read(out) {
            Ok(contents) => Some(results::written(design, &contents, &source).map_err(SweepError::Results)?),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
            Err(e) => return Err(io(e)),
        },
        false => None,
    };
    match existing {
        Some(written) if written.keep_bytes > 0 => {
            let file = OpenOptions::new().write(true).open(out).map_err(io)?;
            // Cut a half-written last line; the next line starts where it did.
            file.set_len(written.keep_bytes as u64).map_err(io)?;
            let file = OpenOptions::new().append(true).open(out).map_err(io)?;
            Ok((file, written.rows))
        }
        _ => {
            let mut file = File::create(out).map_err(io)?;
            file.write_all((results::header(design).join(",") + "\n").as_bytes()).map_err(io)?;
            Ok((file, Default::default()))
        }
    }
}

/// The reorder buffer: lines by their position in this run, written as soon as they are next.
struct InOrder {
    file: File,
    /// Position of the next line to write (= lines written).
    next: usize,
    pending: BTreeMap<usize, String>,
    failed: usize,
}

impl InOrder {
    fn add(&mut self, position: usize, line: String, failed: bool) -> std::io::Result<()> {
        self.pending.insert(position, line);
        let mut ready = String::new();
        while let Some(line) = self.pending.remove(&self.next) {
            ready += &line;
            self.next += 1;
        }
        self.failed += usize::from(failed);
        // Unbuffered: one write per batch, in the file (not in this process) when it returns.
        self.file.write_all(ready.as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_run_apart_give_the_lines_of_the_whole_sweep() {
        let toml = "design = \"grid\"\n[parameters]\nOmega0 = 20.0\np_r = [6e5, 9e5, 1.2e6]\n";
        let whole = Design::from_toml(toml, "parts.toml").unwrap();
        let scratch = tempfile::tempdir().unwrap();
        let out = scratch.path().join("whole.csv");
        run_sweep(&whole, &out, &SweepOptions::default(), &|_| {}).unwrap();
        let written = std::fs::read_to_string(&out).unwrap();
        let expected: Vec<&str> = written.split_inclusive('\n').skip(1).collect();

        let (columns, rows) = (whole.columns().to_vec(), whole.rows().to_vec());
        let head = Design::part("parts", columns.clone(), rows[..1].to_vec(), 0).unwrap();
        let tail = Design::part("parts", columns.clone(), rows[1..].to_vec(), 1).unwrap();
        let mut lines = run_rows(&head, &[0], 60.0);
        lines.extend(run_rows(&tail, &[0, 1], 60.0));
        assert_eq!(lines, expected);

        let bad = Design::part("parts", columns, vec![rows[0].clone(), vec![20.0, -1.0]], 7).unwrap_err();
        assert!(bad.to_string().contains("row 8"), "{bad}");
    }
}
