//! The C layer's argument checks: raw pointers to slices, references and strings, where a NULL
//! that should carry data is a rejection (logged, fmiError), never a crash.
//!
//! Safety of all of them: a pointer that is not NULL must point to what the standard says
//! (`len` valid elements, a NUL-terminated string) for as long as the result is used; that is
//! the importer's part of the contract.
#![allow(clippy::missing_safety_doc)]

use std::ffi::{c_char, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::log::Logger;
use crate::model::{Model, Rejection};
use crate::phases::{Function, Status};
use crate::shared::Core;

pub unsafe fn input_slice<'a, T>(ptr: *const T, len: usize, what: &str) -> Result<&'a [T], Rejection> {
    match (len, ptr.is_null()) {
        (0, _) => Ok(&[]),
        (_, true) => Err(format!("{what} is NULL")),
        _ => Ok(std::slice::from_raw_parts(ptr, len)),
    }
}

pub unsafe fn output_slice<'a, T>(ptr: *mut T, len: usize, what: &str) -> Result<&'a mut [T], Rejection> {
    match (len, ptr.is_null()) {
        (0, _) => Ok(&mut []),
        (_, true) => Err(format!("{what} is NULL")),
        _ => Ok(std::slice::from_raw_parts_mut(ptr, len)),
    }
}

pub unsafe fn write_out<T>(ptr: *mut T, what: &str, value: T) -> Result<(), Rejection> {
    let slot = ptr.as_mut().ok_or_else(|| format!("{what} is NULL"))?;
    *slot = value;
    Ok(())
}

pub unsafe fn text<'a>(ptr: *const c_char, what: &str) -> Result<&'a str, Rejection> {
    if ptr.is_null() {
        return Err(format!("{what} is NULL"));
    }
    CStr::from_ptr(ptr).to_str().map_err(|_| format!("{what} is not UTF-8"))
}

/// The names of fmi2SetDebugLogging's / fmi3SetDebugLogging's categories.
pub unsafe fn categories<'a>(categories: *const *const c_char, n: usize) -> Result<Vec<&'a str>, Rejection> {
    input_slice(categories, n, "categories[]")?.iter().map(|&p| text(p, "a category")).collect()
}

/// A message for the importer's logger (a NUL inside would cut it short).
pub fn c_text(text: &str) -> CString {
    CString::new(text.replace('\0', " ")).expect("NUL bytes replaced")
}

/// An instance of either face as the C layer guards its calls.
pub trait Guarded {
    fn logger(&self) -> &Logger;

    fn log(&self, status: Status, category: &str, message: &str) {
        self.logger().log(status, category, message);
    }

    fn logs(&self, category: &str) -> bool {
        self.logger().logs(category)
    }

    /// Is `function` allowed in the current phase?
    fn check_phase(&self, function: Function) -> Result<(), Rejection>;
    /// The phase table's transition of `function` having returned `status`.
    fn transition(&mut self, function: Function, status: Status);
}

/// Runs `body` on `instance` (after logCalls and the phase check for `function`, where
/// `checked`), catching panics: a rejection is logged and gives `Err(Status::Error)` without a
/// transition, a panic leads to the error phase.
pub fn guarded<I: Guarded, T>(
    instance: &mut I,
    function: Function,
    checked: bool,
    body: impl FnOnce(&mut I) -> Result<T, Rejection>,
) -> Result<T, Status> {
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        if checked {
            if instance.logs("logCalls") {
                instance.log(Status::Ok, "logCalls", function.name());
            }
            instance.check_phase(function)?;
        }
        body(instance)
    }));
    let message = match outcome {
        Ok(Ok(value)) => return Ok(value),
        Ok(Err(reason)) => format!("{function}: {reason}"),
        Err(payload) => {
            instance.transition(function, Status::Error);
            let why = panic_message(&*payload);
            format!("{function}: internal error ({why}); the instance is in the error phase")
        }
    };
    instance.log(Status::Error, "logStatusError", &message);
    Err(Status::Error)
}

/// The message of a caught panic.
pub fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without message".into())
}

// ---- FMU states: the handles and bytes of the six state functions of both faces -------------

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

/// The functions' bodies; `what` is the standard's name of the state argument ("FMUstate" in
/// FMI 2.0, "FMUState" in FMI 3.0).
pub mod fmu_state {
    use super::*;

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
}
