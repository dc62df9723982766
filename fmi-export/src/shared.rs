//! What the FMI 2.0 and FMI 3.0 instances share, in safe Rust: value references checked against
//! the table, the experiment's and a step's arguments, and the FMU states handed out to the
//! importer (handles, the envelope of [`crate::state`]). Each face names its own types and
//! functions in the messages through a [`Face`].

use std::collections::HashMap;

use crate::model::{Experiment, Model, Rejection};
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
pub fn read_chunked<T: Copy + Default, C>(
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
