//! The C layer's argument checks: raw pointers to slices, references and strings, where a NULL
//! that should carry data is a rejection (logged, fmiError), never a crash.
//!
//! Safety of all of them: a pointer that is not NULL must point to what the standard says
//! (`len` valid elements, a NUL-terminated string) for as long as the result is used; that is
//! the importer's part of the contract.
#![allow(clippy::missing_safety_doc)]

use std::ffi::{c_char, CStr, CString};

use crate::model::Rejection;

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

/// The orders of fmi2SetRealInputDerivatives, fmi2GetRealOutputDerivatives and
/// fmi3GetOutputDerivatives (fmi2Integer and fmi3Int32 are both `int`): `len` of them, each ≥ 1.
pub unsafe fn derivative_orders(ptr: *const i32, len: usize, what: &str) -> Result<Vec<u32>, Rejection> {
    input_slice(ptr, len, what)?
        .iter()
        .map(|&k| u32::try_from(k).ok().filter(|&k| k >= 1).ok_or_else(|| format!("derivative order {k} must be ≥ 1")))
        .collect()
}

/// The names of fmi2SetDebugLogging's / fmi3SetDebugLogging's categories.
pub unsafe fn categories<'a>(categories: *const *const c_char, n: usize) -> Result<Vec<&'a str>, Rejection> {
    input_slice(categories, n, "categories[]")?.iter().map(|&p| text(p, "a category")).collect()
}

/// A message for the importer's logger (a NUL inside would cut it short).
pub fn c_text(text: &str) -> CString {
    CString::new(text.replace('\0', " ")).expect("NUL bytes replaced")
}
