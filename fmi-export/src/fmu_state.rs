//! The FMU-state functions of both faces (get, set, free, serialize, deserialize): their bodies
//! over the handles the importer passes; `what` is the standard's name of the state argument
//! ("FMUstate" in FMI 2.0, "FMUState" in FMI 3.0). What depends on the face (its phases, what
//! it refuses of a state) is the instance's, behind [`FmuStates`].

#![allow(clippy::missing_safety_doc)]

use std::ffi::c_void;

use crate::args::{input_slice, output_slice, write_out};
use crate::model::{Model, Rejection};
use crate::shared::Core;
use crate::status::Status;

/// The FMU-state calls of an instance, as the C functions of FMI 2.0 and FMI 3.0 make them;
/// what depends on the face (its phases, what it refuses of a state) is the instance's.
pub trait FmuStates {
    type Model: Model;

    fn core(&self) -> &Core<Self::Model>;
    fn core_mut(&mut self) -> &mut Core<Self::Model>;

    /// Saves the current state into the handle `existing` or a new one; returns the handle.
    fn get_state(&mut self, existing: Option<usize>) -> Result<usize, Rejection>;

    fn set_state(&mut self, handle: usize) -> Result<Status, Rejection>;

    /// A handle (`existing` or a new one) for serialized bytes, checked completely first.
    fn deserialize_state(&mut self, bytes: &[u8], existing: Option<usize>) -> Result<usize, Rejection>;

    fn free_state(&mut self, handle: usize) -> Result<Status, Rejection> {
        self.core_mut().free_state(handle).map(|()| Status::Ok)
    }

    fn serialized_state(&self, handle: usize) -> Result<&[u8], Rejection> {
        self.core().serialized_state(handle)
    }
}

/// A state handle as the importer passes it (NULL: none).
fn handle(state: *mut c_void) -> Option<usize> {
    (!state.is_null()).then_some(state as usize)
}

/// fmi2GetFMUstate / fmi3GetFMUState: the state goes into the handle in `slot` (a new one
/// where it is NULL).
pub unsafe fn get(states: &mut impl FmuStates, slot: *mut *mut c_void, what: &str) -> Result<Status, Rejection> {
    let slot = slot.as_mut().ok_or_else(|| format!("{what} is NULL"))?;
    *slot = states.get_state(handle(*slot))? as *mut c_void;
    Ok(Status::Ok)
}

pub unsafe fn set(states: &mut impl FmuStates, state: *mut c_void, what: &str) -> Result<Status, Rejection> {
    states.set_state(handle(state).ok_or_else(|| format!("{what} is NULL"))?)
}

/// Frees the state in `slot` and sets it to NULL (a NULL state is nothing to free).
pub unsafe fn free(states: &mut impl FmuStates, slot: *mut *mut c_void, what: &str) -> Result<Status, Rejection> {
    let slot = slot.as_mut().ok_or_else(|| format!("{what} is NULL"))?;
    let Some(state) = handle(*slot) else { return Ok(Status::Ok) };
    states.free_state(state)?;
    *slot = std::ptr::null_mut();
    Ok(Status::Ok)
}

pub unsafe fn size(
    states: &impl FmuStates,
    state: *mut c_void,
    size: *mut usize,
    what: &str,
) -> Result<Status, Rejection> {
    let bytes = states.serialized_state(handle(state).ok_or_else(|| format!("{what} is NULL"))?)?;
    write_out(size, "size", bytes.len())?;
    Ok(Status::Ok)
}

/// The bytes into `out` of `size` bytes (`size_function` tells how many are needed).
pub unsafe fn serialize(
    states: &impl FmuStates,
    state: *mut c_void,
    out: *mut u8,
    size: usize,
    what: &str,
    size_function: &str,
) -> Result<Status, Rejection> {
    let bytes = states.serialized_state(handle(state).ok_or_else(|| format!("{what} is NULL"))?)?;
    if size < bytes.len() {
        return Err(format!("size {size} is less than the {} bytes of {size_function}", bytes.len()));
    }
    output_slice(out, bytes.len(), "serializedState")?.copy_from_slice(bytes);
    Ok(Status::Ok)
}

pub unsafe fn deserialize(
    states: &mut impl FmuStates,
    bytes: *const u8,
    size: usize,
    slot: *mut *mut c_void,
    what: &str,
) -> Result<Status, Rejection> {
    let bytes = input_slice(bytes, size, "serializedState")?;
    let slot = slot.as_mut().ok_or_else(|| format!("{what} is NULL"))?;
    *slot = states.deserialize_state(bytes, handle(*slot))? as *mut c_void;
    Ok(Status::Ok)
}
