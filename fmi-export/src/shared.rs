//! What the FMI 2.0 and FMI 3.0 instances share, in safe Rust: value references checked against
//! the table, the experiment's and a step's arguments, and the FMU states handed out to the
//! importer (handles, the envelope of [`crate::state`]). Each face names its own types and
//! functions in the messages through a [`Face`].

use std::collections::HashMap;

use crate::model::{Experiment, Model, Rejection, Stage};
use crate::phases::{Phase, PhaseTable};
use crate::state::{self, Meta, SavedPhase};
use crate::variables::{Causality, Kind, Variability, Variable};

/// Relative slack for communication points and the stop time: importers that add t += h
/// drift by rounding.
pub const TIME_SLACK: f64 = 1e-9;

/// Values of Integer and Boolean variables pass through a buffer of this many on the stack
/// (reads run after every step: no allocation).
const CHUNK: usize = 32;

/// How one FMI version names what the messages talk about.
#[derive(Clone, Copy, Debug)]
pub struct Face {
    /// The C name of the function that ends initialization.
    pub exit_initialization: &'static str,
    /// The type names of the standard (Real or Float64, Integer or Int32, …).
    pub kind_name: fn(Kind) -> &'static str,
}

/// Reads `vrs` in chunks through `read` into a stack buffer and converts each value to `out`.
fn read_chunked<T: Copy + Default, C>(
    vrs: &[u32],
    out: &mut [C],
    mut read: impl FnMut(&[u32], &mut [T]) -> Result<(), Rejection>,
    convert: impl Fn(T) -> C,
) -> Result<(), Rejection> {
    let mut buffer = [T::default(); CHUNK];
    for (vrs, out) in vrs.chunks(CHUNK).zip(out.chunks_mut(CHUNK)) {
        let values = &mut buffer[..vrs.len()];
        read(vrs, values)?;
        for (slot, &v) in out.iter_mut().zip(values.iter()) {
            *slot = convert(v);
        }
    }
    Ok(())
}

/// The variable with value reference `vr`, which must be of `kind`.
pub fn variable<M: Model>(face: &Face, vr: u32, kind: Kind) -> Result<&'static Variable, Rejection> {
    let v = M::description().by_vr(vr).ok_or_else(|| format!("unknown value reference {vr}"))?;
    if v.kind != kind {
        return Err(format!(
            "{} is a {} variable, not {}",
            v.describe(),
            (face.kind_name)(v.kind),
            (face.kind_name)(kind)
        ));
    }
    Ok(v)
}

/// Checked first, so that a bad reference writes nothing.
pub fn check_readable<M: Model>(face: &Face, vrs: &[u32], kind: Kind) -> Result<(), Rejection> {
    vrs.iter().try_for_each(|&vr| variable::<M>(face, vr, kind).map(|_| ()))
}

/// Checks every variable before any is set: its type, a finite value, and that it may be
/// set now (inputs always; fixed parameters only during setup).
pub fn check_settable<M: Model>(
    face: &Face,
    setup: bool,
    vrs: &[u32],
    kind: Kind,
    value_at: impl Fn(usize) -> f64,
) -> Result<(), Rejection> {
    for (i, &vr) in vrs.iter().enumerate() {
        let v = variable::<M>(face, vr, kind)?;
        let value = value_at(i);
        if !value.is_finite() {
            return Err(format!("{}: value {value} is not a finite number", v.describe()));
        }
        match v.causality {
            Causality::Input => {}
            Causality::Parameter if setup || v.variability == Variability::Tunable => {}
            Causality::Parameter => {
                return Err(format!(
                    "{} is a {:?} parameter: it can be set only before {}",
                    v.describe(),
                    v.variability,
                    face.exit_initialization
                ))
            }
            causality => return Err(format!("{} is {causality:?} and cannot be set", v.describe())),
        }
    }
    Ok(())
}

/// The experiment of fmi2SetupExperiment or fmi3EnterInitializationMode, its times checked.
pub fn experiment(tolerance: Option<f64>, start_time: f64, stop_time: Option<f64>) -> Result<Experiment, Rejection> {
    if !start_time.is_finite() {
        return Err(format!("startTime {start_time} is not a finite number"));
    }
    if let Some(stop) = stop_time {
        if !(stop.is_finite() && stop >= start_time) {
            return Err(format!("stopTime {stop} must be a finite number >= startTime {start_time}"));
        }
    }
    Ok(Experiment { start_time, stop_time, tolerance })
}

/// The end of a communication step from `point` of size `h`, checked: `h` > 0, `point`
/// where the model is (`now`), the end not past the stop time.
pub fn step_end(now: f64, point: f64, h: f64, stop_time: Option<f64>) -> Result<f64, Rejection> {
    if !(h.is_finite() && h > 0.0) {
        return Err(format!("communication step size h = {h} must be a finite number > 0"));
    }
    if !point.is_finite() {
        return Err(format!("communication point {point} is not a finite number"));
    }
    if (point - now).abs() > TIME_SLACK * now.abs().max(h) {
        return Err(format!(
            "communication point {point} s does not continue the last step, which ended at {now} s \
             (set an FMU state to go back)"
        ));
    }
    let end = point + h;
    if let Some(stop) = stop_time {
        if end > stop + TIME_SLACK * stop.abs() {
            return Err(format!("a step to {end} s passes stopTime {stop} s"));
        }
    }
    Ok(end)
}

// ---- FMU states -----------------------------------------------------------------------------

/// One value of one variable through a getter of the model.
fn read_one<T: Copy + Default>(
    vr: u32,
    read: impl FnOnce(&[u32], &mut [T]) -> Result<(), Rejection>,
    widen: impl Fn(T) -> f64,
) -> Result<f64, Rejection> {
    let mut value = [T::default()];
    read(&[vr], &mut value)?;
    Ok(widen(value[0]))
}

/// The input variables' values in table order (what the envelope keeps of them).
fn input_values<M: Model>(model: &mut M) -> Result<Vec<f64>, Rejection> {
    M::description()
        .of(Causality::Input)
        .map(|v| match v.kind {
            Kind::Real => read_one(v.vr, |vr, x| model.get_reals(vr, x), |x| x),
            Kind::Integer => read_one(v.vr, |vr, x| model.get_integers(vr, x), |x| x as f64),
            Kind::Boolean => read_one(v.vr, |vr, x| model.get_booleans(vr, x), |x| f64::from(u8::from(x))),
            Kind::String => Err(format!("{}: String inputs are not implemented", v.describe())),
        })
        .collect()
}

/// The FMU state bytes of `model`: the envelope around the model's own bytes.
pub fn encode_state<M: Model>(
    model: &mut M,
    phase: SavedPhase,
    experiment: Experiment,
    last_successful_time: f64,
) -> Result<Vec<u8>, Rejection> {
    let inputs = input_values(model)?;
    let bytes = model.save_state()?;
    let meta = Meta { phase, experiment, inputs, last_successful_time };
    Ok(state::encode(M::description(), &meta, &bytes))
}

/// The layer's part and the model of FMU state bytes, everything checked: a state taken in a
/// phase that `table` lacks (another FMI version's) is refused.
pub fn decode_state<M: Model>(table: &PhaseTable, bytes: &[u8]) -> Result<(Meta, M), Rejection> {
    let inputs = M::description().of(Causality::Input).count();
    let (meta, model_bytes) = state::decode(M::description(), inputs, bytes)?;
    let phase = Phase::from(meta.phase);
    if !table.phases().contains(phase) {
        return Err(format!("the FMU state was taken in phase {phase:?}, which {} does not have", table.interface()));
    }
    let model = M::restore_state(model_bytes, &meta.experiment, &meta.inputs)?;
    Ok((meta, model))
}

/// The FMU states handed out to the importer, by handle (the address of the boxed bytes).
#[derive(Default)]
pub struct StateStore {
    // Boxed: the box's address stays put while the map grows, so it can serve as the handle.
    #[allow(clippy::box_collection)]
    saved: HashMap<usize, Box<Vec<u8>>>,
}

impl StateStore {
    /// Keeps `bytes` in the handle `existing` (one handed out before) or a new one; returns the
    /// handle.
    pub fn keep(&mut self, existing: Option<usize>, bytes: Vec<u8>) -> usize {
        if let Some(slot) = existing.and_then(|h| self.saved.get_mut(&h)) {
            **slot = bytes;
            return existing.expect("found");
        }
        let boxed = Box::new(bytes);
        let handle = &*boxed as *const Vec<u8> as usize;
        self.saved.insert(handle, boxed);
        handle
    }

    /// The bytes of a handle this store handed out.
    pub fn bytes(&self, handle: usize) -> Result<&[u8], Rejection> {
        self.saved
            .get(&handle)
            .map(|b| b.as_slice())
            .ok_or_else(|| format!("{handle:#x} is not an FMU state of this instance"))
    }

    /// Checks that `existing`, if given, is one of ours (before anything is computed for it).
    pub fn check(&self, existing: Option<usize>) -> Result<(), Rejection> {
        existing.map_or(Ok(()), |handle| self.bytes(handle).map(|_| ()))
    }

    pub fn free(&mut self, handle: usize) -> Result<(), Rejection> {
        self.saved
            .remove(&handle)
            .map(|_| ())
            .ok_or_else(|| format!("{handle:#x} is not an FMU state of this instance"))
    }
}

// ---- what an instance of either face holds ----------------------------------------------------

/// An instance's model, experiment, last successful time and handed-out FMU states, with the
/// calls that read and write them alike in FMI 2.0 and FMI 3.0 (each face adds its phase, its
/// logger and its C types). Every call checks all it is given before it changes anything.
pub struct Core<M: Model> {
    face: Face,
    pub model: M,
    pub experiment: Experiment,
    pub last_successful_time: f64,
    saved: StateStore,
}

impl<M: Model> Core<M> {
    pub fn new(face: Face, model: M) -> Core<M> {
        Core { face, model, experiment: Experiment::NONE, last_successful_time: 0.0, saved: StateStore::default() }
    }

    /// fmi2SetupExperiment / fmi3EnterInitializationMode.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<(), Rejection> {
        let experiment = experiment(tolerance, start_time, stop_time)?;
        self.model.setup_experiment(&experiment)?;
        self.experiment = experiment;
        self.last_successful_time = start_time;
        Ok(())
    }

    /// Back to the start values (handed-out FMU states stay valid).
    pub fn reset(&mut self) {
        self.model.reset();
        self.experiment = Experiment::NONE;
        self.last_successful_time = 0.0;
    }

    /// The end of a communication step from `point` of size `h` (see [`step_end`]).
    pub fn step_end(&mut self, point: f64, h: f64) -> Result<f64, Rejection> {
        step_end(self.model.time()?, point, h, self.experiment.stop_time)
    }

    pub fn get_reals(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), Rejection> {
        check_readable::<M>(&self.face, vrs, Kind::Real)?;
        self.model.get_reals(vrs, out)
    }

    /// Integers as the face's C type (`saturate`: a model's counter may exceed it).
    pub fn get_integers<T>(
        &mut self,
        vrs: &[u32],
        out: &mut [T],
        saturate: impl Fn(i64) -> T,
    ) -> Result<(), Rejection> {
        check_readable::<M>(&self.face, vrs, Kind::Integer)?;
        let model = &mut self.model;
        read_chunked(vrs, out, |vrs, values| model.get_integers(vrs, values), saturate)
    }

    pub fn get_booleans<T>(
        &mut self,
        vrs: &[u32],
        out: &mut [T],
        convert: impl Fn(bool) -> T,
    ) -> Result<(), Rejection> {
        check_readable::<M>(&self.face, vrs, Kind::Boolean)?;
        let model = &mut self.model;
        read_chunked(vrs, out, |vrs, values| model.get_booleans(vrs, values), convert)
    }

    /// No model has String variables yet: every value reference is refused.
    pub fn get_strings(&mut self, vrs: &[u32]) -> Result<(), Rejection> {
        check_readable::<M>(&self.face, vrs, Kind::String)?;
        Err("String variables are not implemented".into())
    }

    fn check_settable(
        &self,
        stage: Stage,
        vrs: &[u32],
        kind: Kind,
        value_at: impl Fn(usize) -> f64,
    ) -> Result<(), Rejection> {
        check_settable::<M>(&self.face, stage == Stage::Setup, vrs, kind, value_at)
    }

    pub fn set_reals(&mut self, stage: Stage, vrs: &[u32], values: &[f64]) -> Result<(), Rejection> {
        self.check_settable(stage, vrs, Kind::Real, |i| values[i])?;
        self.model.set_reals(vrs, values, stage)
    }

    pub fn set_integers(&mut self, stage: Stage, vrs: &[u32], values: &[i32]) -> Result<(), Rejection> {
        self.check_settable(stage, vrs, Kind::Integer, |i| f64::from(values[i]))?;
        let values: Vec<i64> = values.iter().map(|&v| i64::from(v)).collect();
        self.model.set_integers(vrs, &values, stage)
    }

    pub fn set_booleans(&mut self, stage: Stage, vrs: &[u32], values: &[bool]) -> Result<(), Rejection> {
        self.check_settable(stage, vrs, Kind::Boolean, |_| 0.0)?;
        self.model.set_booleans(vrs, values, stage)
    }

    pub fn set_strings(&self, stage: Stage, vrs: &[u32]) -> Result<(), Rejection> {
        self.check_settable(stage, vrs, Kind::String, |_| 0.0)?;
        Err("String variables are not implemented".into())
    }

    /// Input derivatives (FMI 2.0): every variable a Real input, every value finite.
    pub fn set_input_derivatives(&mut self, vrs: &[u32], orders: &[u32], values: &[f64]) -> Result<(), Rejection> {
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = variable::<M>(&self.face, vr, Kind::Real)?;
            if v.causality != Causality::Input {
                return Err(format!("{} is not an input: it has no input derivatives", v.describe()));
            }
            if !value.is_finite() {
                return Err(format!("{}: derivative {value} is not a finite number", v.describe()));
            }
        }
        self.model.set_input_derivatives(vrs, orders, values)
    }

    /// Output derivatives: every variable a Real output.
    pub fn get_output_derivatives(&mut self, vrs: &[u32], orders: &[u32], out: &mut [f64]) -> Result<(), Rejection> {
        for &vr in vrs {
            let v = variable::<M>(&self.face, vr, Kind::Real)?;
            if v.causality != Causality::Output {
                return Err(format!("{} is not an output: it has no output derivatives", v.describe()));
            }
        }
        self.model.get_output_derivatives(vrs, orders, out)
    }

    // ---- FMU states ---------------------------------------------------------------------------

    /// Saves the current state (taken in `phase`) into the handle `existing` (one handed out
    /// before) or a new one; returns the handle.
    pub fn get_state(&mut self, phase: Phase, existing: Option<usize>) -> Result<usize, Rejection> {
        self.saved.check(existing)?;
        let phase = SavedPhase::try_from(phase)?;
        let bytes = encode_state(&mut self.model, phase, self.experiment, self.last_successful_time)?;
        Ok(self.saved.keep(existing, bytes))
    }

    /// Restores the state of `handle`, checked against `table` and by `check`; returns the
    /// phase it was taken in.
    pub fn set_state(
        &mut self,
        table: &PhaseTable,
        handle: usize,
        check: impl Fn(&Meta) -> Result<(), Rejection>,
    ) -> Result<Phase, Rejection> {
        let (meta, model) = decode_state::<M>(table, self.saved.bytes(handle)?)?;
        check(&meta)?;
        self.model = model;
        self.experiment = meta.experiment;
        self.last_successful_time = meta.last_successful_time;
        Ok(meta.phase.into())
    }

    pub fn free_state(&mut self, handle: usize) -> Result<(), Rejection> {
        self.saved.free(handle)
    }

    pub fn serialized_state(&self, handle: usize) -> Result<&[u8], Rejection> {
        self.saved.bytes(handle)
    }

    /// A new handle (or `existing`) for serialized bytes, checked completely first.
    pub fn deserialize_state(
        &mut self,
        table: &PhaseTable,
        bytes: &[u8],
        existing: Option<usize>,
        check: impl Fn(&Meta) -> Result<(), Rejection>,
    ) -> Result<usize, Rejection> {
        self.saved.check(existing)?;
        check(&decode_state::<M>(table, bytes)?.0)?;
        Ok(self.saved.keep(existing, bytes.to_vec()))
    }
}

// ---- Model Exchange: what the ME functions of both faces do ------------------------------------

/// `n` values against the `declared` number of `what`.
fn check_count(n: usize, declared: usize, what: &str) -> Result<(), Rejection> {
    if n == declared {
        Ok(())
    } else {
        Err(format!("{n} values for the {declared} {what} the model description declares"))
    }
}

impl<M: Model> Core<M> {
    /// fmi2SetTime / fmi3SetTime: finite, and not before the experiment's start.
    pub fn set_time(&mut self, time: f64) -> Result<(), Rejection> {
        let start = self.experiment.start_time;
        if !(time.is_finite() && time >= start) {
            return Err(format!("time {time} must be a finite number >= startTime {start}"));
        }
        self.model.set_time(time)
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), Rejection> {
        check_count(x.len(), M::description().continuous_states, "continuous states")?;
        if let Some(bad) = x.iter().position(|v| !v.is_finite()) {
            return Err(format!("x[{bad}] = {} is not a finite number", x[bad]));
        }
        self.model.set_continuous_states(x)
    }

    pub fn continuous_states(&mut self, x: &mut [f64]) -> Result<(), Rejection> {
        check_count(x.len(), M::description().continuous_states, "continuous states")?;
        self.model.continuous_states(x)
    }

    pub fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), Rejection> {
        check_count(dx.len(), M::description().continuous_states, "continuous states")?;
        self.model.derivatives(dx)
    }

    pub fn nominals(&mut self, nominals: &mut [f64]) -> Result<(), Rejection> {
        check_count(nominals.len(), M::description().continuous_states, "continuous states")?;
        self.model.nominals(nominals)
    }

    pub fn event_indicators(&mut self, z: &mut [f64]) -> Result<(), Rejection> {
        check_count(z.len(), M::description().event_indicators, "event indicators")?;
        self.model.event_indicators(z)
    }
}
