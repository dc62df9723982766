//! A simulation's complete state as portable bytes: plain little-endian numbers behind a magic
//! word and a version, closed by a checksum — never a memory image (a struct with pointers
//! would crash when restored in another process). Restoring gives a simulation that continues
//! bit-identically: parameters, inputs, mode, integrator, the current step's dense output,
//! counters and the event log are all inside.

use std::collections::VecDeque;

use super::{EventRecord, Segment, SegmentDense, SimError, Simulation, SolverOptions, EVENT_LOG_CAPACITY};
use crate::model::{EventKind, InputError, Inputs, Mode, Model, Motion, Params, State};
use crate::solver::{Checkpoint, Dense, Integrator, Method, Stats, MAX_DEGREE};
use state_bytes::{checked_fnv1a, Reader, Truncated, Writer};

const MAGIC: &[u8; 8] = b"BRKCORN\0";
/// Bump when the layout changes; older bytes are then rejected, not misread.
pub const STATE_VERSION: u32 = 2;

/// Why bytes are not a state this build can restore.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StateError {
    #[error("not a BrakeCorner state (bad magic or too short)")]
    NotAState,
    #[error("checksum mismatch (truncated or corrupted)")]
    Checksum,
    #[error("truncated")]
    Truncated,
    #[error("version {found}, this build reads version {expected}", expected = STATE_VERSION)]
    Version { found: u64 },
    #[error("parameter count differs from this build")]
    ParameterCount,
    #[error("input {0}")]
    Input(InputError),
    /// A field whose value no saved state has (the field is named).
    #[error("corrupt {0}")]
    Corrupt(&'static str),
    #[error("event log longer than its capacity")]
    LogTooLong,
    #[error("size differs from the layout of this version")]
    Size,
    #[error("non-finite or non-physical values")]
    NonPhysical,
}

impl From<Truncated> for StateError {
    fn from(_: Truncated) -> StateError {
        StateError::Truncated
    }
}

impl From<Truncated> for SimError {
    fn from(truncated: Truncated) -> SimError {
        StateError::from(truncated).into()
    }
}

/// The engine's compound values in state bytes.
trait WriteEngine {
    fn state(&mut self, y: &State);
    fn option_f64(&mut self, v: Option<f64>);
    fn mode(&mut self, m: &Mode);
    fn stats(&mut self, s: &Stats);
}

impl WriteEngine for Writer {
    fn state(&mut self, y: &State) {
        y.iter().for_each(|&v| self.f64(v));
    }
    fn option_f64(&mut self, v: Option<f64>) {
        self.u64(v.is_some() as u64);
        self.f64(v.unwrap_or(0.0));
    }
    fn mode(&mut self, m: &Mode) {
        self.i64(m.contact as i64);
        self.i64(m.rotor.code() as i64);
        self.i64(m.flywheel.code() as i64);
    }
    fn stats(&mut self, s: &Stats) {
        self.u64(s.accepted);
        self.u64(s.rejected);
        self.u64(s.rhs_evals);
    }
}

trait ReadEngine {
    fn state(&mut self) -> Result<State, StateError>;
    fn option_f64(&mut self) -> Result<Option<f64>, StateError>;
    fn mode(&mut self) -> Result<Mode, StateError>;
    fn stats(&mut self) -> Result<Stats, StateError>;
}

impl ReadEngine for Reader<'_> {
    fn state(&mut self) -> Result<State, StateError> {
        Ok(State::new(self.f64()?, self.f64()?, self.f64()?, self.f64()?))
    }
    fn option_f64(&mut self) -> Result<Option<f64>, StateError> {
        let present = self.u64()?;
        let v = self.f64()?;
        match present {
            0 => Ok(None),
            1 => Ok(Some(v)),
            _ => Err(StateError::Corrupt("optional value")),
        }
    }
    fn mode(&mut self) -> Result<Mode, StateError> {
        let contact = self.i64()?;
        let rotor = Motion::from_code(self.i64()?).ok_or(StateError::Corrupt("rotor motion"))?;
        let flywheel = Motion::from_code(self.i64()?).ok_or(StateError::Corrupt("flywheel motion"))?;
        if !(-1..=1).contains(&contact) {
            return Err(StateError::Corrupt("contact side"));
        }
        Ok(Mode { contact: contact as i8, rotor, flywheel })
    }
    fn stats(&mut self) -> Result<Stats, StateError> {
        Ok(Stats { accepted: self.u64()?, rejected: self.u64()?, rhs_evals: self.u64()? })
    }
}

fn kind_code(kind: Option<EventKind>) -> u64 {
    match kind {
        None => 0,
        Some(EventKind::EnterNegativeContact) => 1,
        Some(EventKind::EnterPositiveContact) => 2,
        Some(EventKind::LeaveContact) => 3,
        Some(EventKind::RotorStops) => 4,
        Some(EventKind::RotorBreaksAway(true)) => 5,
        Some(EventKind::RotorBreaksAway(false)) => 6,
        Some(EventKind::FlywheelStops) => 7,
        Some(EventKind::FlywheelBreaksAway(true)) => 8,
        Some(EventKind::FlywheelBreaksAway(false)) => 9,
    }
}

fn kind_of(code: u64) -> Result<Option<EventKind>, StateError> {
    Ok(match code {
        0 => None,
        1 => Some(EventKind::EnterNegativeContact),
        2 => Some(EventKind::EnterPositiveContact),
        3 => Some(EventKind::LeaveContact),
        4 => Some(EventKind::RotorStops),
        5 => Some(EventKind::RotorBreaksAway(true)),
        6 => Some(EventKind::RotorBreaksAway(false)),
        7 => Some(EventKind::FlywheelStops),
        8 => Some(EventKind::FlywheelBreaksAway(true)),
        9 => Some(EventKind::FlywheelBreaksAway(false)),
        _ => return Err(StateError::Corrupt("event kind")),
    })
}

impl<M: Method<4>> Simulation<M> {
    /// The whole state as versioned, checksummed bytes.
    pub fn save_state(&self) -> Vec<u8> {
        let mut w = Writer::starting_with(MAGIC);
        w.u64(STATE_VERSION as u64);
        let names = Params::names();
        w.u64(names.len() as u64);
        for name in &names {
            w.f64(self.model.params.get(name).unwrap_or(f64::NAN));
        }
        w.f64(self.options.rtol);
        w.f64(self.options.max_step);
        w.u64(self.options.max_steps_per_advance);
        w.f64(self.inputs.p_r);
        w.f64(self.inputs.t_ext);
        w.mode(&self.mode);
        w.f64(self.time);
        let it = self.integrator.checkpoint();
        w.f64(it.t);
        w.state(&it.y);
        w.state(&it.f);
        w.f64(it.h);
        w.stats(&it.stats);
        w.f64(it.last_error);
        match &self.segment {
            None => w.u64(0),
            Some(seg) => {
                w.u64(1);
                let dense = self.dense_of(seg);
                w.f64(dense.t0);
                w.f64(dense.h);
                w.u64(dense.degree as u64);
                dense.coef.iter().for_each(|c| w.state(c));
                w.f64(seg.t_end);
                w.state(&seg.y_end);
                w.u64(kind_code(seg.pending));
            }
        }
        w.u64(self.contact_switches);
        w.u64(self.all_events);
        w.option_f64(self.standstill_time);
        w.option_f64(self.standstill_switches.map(|n| n as f64));
        w.stats(&self.past_stats);
        w.u64(self.log.len() as u64);
        for e in &self.log {
            w.f64(e.time);
            w.u64(kind_code(Some(e.kind)));
            w.mode(&e.mode);
            w.f64(e.delta);
        }
        w.finish_with_fnv1a()
    }

    /// A simulation from bytes of [`Simulation::save_state`]; wrong magic, version, size or
    /// checksum, or values the model rejects, give an error and no simulation.
    pub fn restore_state(bytes: &[u8]) -> Result<Simulation<M>, SimError> {
        if bytes.len() < MAGIC.len() + 16 || &bytes[..MAGIC.len()] != MAGIC {
            return Err(StateError::NotAState.into());
        }
        let body = checked_fnv1a(bytes).ok_or(StateError::Checksum)?;
        let mut r = Reader::new(&body[MAGIC.len()..]);
        let version = r.u64()?;
        if version != STATE_VERSION as u64 {
            return Err(StateError::Version { found: version }.into());
        }
        let names = Params::names();
        if r.u64()? != names.len() as u64 {
            return Err(StateError::ParameterCount.into());
        }
        let mut params = Params::paper();
        for name in &names {
            params.set(name, r.f64()?)?;
        }
        let options = SolverOptions { rtol: r.f64()?, max_step: r.f64()?, max_steps_per_advance: r.u64()? };
        let inputs = Inputs { p_r: r.f64()?, t_ext: r.f64()? };
        inputs.validate().map_err(StateError::Input)?;
        let mode = r.mode()?;
        let time = r.f64()?;
        let model = Model::new(params)?;
        let (t, y, f, h, stats) = (r.f64()?, r.state()?, r.state()?, r.f64()?, r.stats()?);
        let control = options.control();
        let tol = options.tolerances();
        let last_error = r.f64()?;
        let integrator = Integrator::resume(Checkpoint { t, y, f, h, stats, last_error }, tol, control);
        let segment = match r.u64()? {
            0 => None,
            1 => {
                let (t0, h) = (r.f64()?, r.f64()?);
                let degree = r.u64()? as usize;
                if degree > MAX_DEGREE {
                    return Err(StateError::Corrupt("dense output degree").into());
                }
                let mut coef = [State::zeros(); MAX_DEGREE + 1];
                for c in coef.iter_mut() {
                    *c = r.state()?;
                }
                let dense = Dense { t0, h, degree, coef };
                let dense = SegmentDense::Built(dense);
                Some(Segment { dense, t_end: r.f64()?, y_end: r.state()?, pending: kind_of(r.u64()?)? })
            }
            _ => return Err(StateError::Corrupt("segment flag").into()),
        };
        let contact_switches = r.u64()?;
        let all_events = r.u64()?;
        let standstill_time = r.option_f64()?;
        let standstill_switches = r.option_f64()?.map(|n| n as u64);
        let past_stats = r.stats()?;
        let log_len = r.u64()? as usize;
        if log_len > EVENT_LOG_CAPACITY {
            return Err(StateError::LogTooLong.into());
        }
        let mut log = VecDeque::with_capacity(log_len);
        for _ in 0..log_len {
            let time = r.f64()?;
            let kind = kind_of(r.u64()?)?.ok_or(StateError::Corrupt("event record"))?;
            log.push_back(EventRecord { time, kind, mode: r.mode()?, delta: r.f64()? });
        }
        if !r.rest().is_empty() {
            return Err(StateError::Size.into());
        }
        let finite = time.is_finite() && t.is_finite() && h > 0.0 && y.iter().chain(f.iter()).all(|v| v.is_finite());
        let positive_settings = options.rtol > 0.0 && options.max_step > 0.0; // false for NaN
        if !finite || !positive_settings {
            return Err(StateError::NonPhysical.into());
        }
        Ok(Simulation {
            model,
            options,
            inputs,
            mode,
            time,
            integrator,
            segment,
            contact_switches,
            all_events,
            standstill_time,
            standstill_switches,
            log,
            past_stats,
            work_budget: None,
        })
    }
}
