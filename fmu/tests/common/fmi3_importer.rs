//! The FMI 3.0 importer the Rust harness tests share (fmi3_symbols.rs, output_derivatives.rs):
//! BrakeCorner's FMI 3.0 symbols called directly, the log and the intermediate-update callback
//! recorded. Each test uses part of it.
#![allow(dead_code)]

use std::cell::{Cell, RefCell};
use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr::null;

use fmi_export::phases::Phase;
use BrakeCorner::corner::Corner;
use BrakeCorner::fmi3::*;

/// What a callback does at an event (instance, time, canReturnEarly, intermediateVariableGetAllowed):
/// `Some(t)` asks to return early at t.
pub type OnEvent = Box<dyn FnMut(fmi3Instance, f64, bool, bool) -> Option<f64>>;

/// The importer's side: the log, the callback's calls and what it does.
#[derive(Default)]
pub struct Importer {
    pub log: RefCell<Vec<(fmi3Status, String, String)>>,
    pub events: RefCell<Vec<(f64, bool)>>,
    pub on_event: RefCell<Option<OnEvent>>,
    pub instance: Cell<fmi3Instance>,
}

impl Importer {
    pub fn logged(&self, needle: &str) -> bool {
        self.log.borrow().iter().any(|(status, _, message)| *status == fmi3Error && message.contains(needle))
    }

    pub fn errors(&self) -> usize {
        self.log.borrow().iter().filter(|(status, _, _)| *status == fmi3Error).count()
    }

    /// The last message logged with fmi3Error, the log emptied.
    pub fn take_error(&self) -> String {
        let log = self.log.take();
        log.into_iter().rev().find(|(status, _, _)| *status == fmi3Error).map(|(_, _, m)| m).unwrap_or_default()
    }

    pub fn environment(&self) -> fmi3InstanceEnvironment {
        self as *const Importer as *mut c_void
    }
}

pub unsafe extern "C" fn log_message(
    env: *mut c_void,
    status: fmi3Status,
    category: *const c_char,
    message: *const c_char,
) {
    let importer = &*(env as *const Importer);
    let text = |p: *const c_char| CStr::from_ptr(p).to_string_lossy().into_owned();
    importer.log.borrow_mut().push((status, text(category), text(message)));
}

#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn intermediate_update(
    env: *mut c_void,
    time: f64,
    _set_requested: bool,
    get_allowed: bool,
    _step_finished: bool,
    can_return_early: bool,
    requested: *mut bool,
    return_time: *mut f64,
) {
    let importer = &*(env as *const Importer);
    importer.events.borrow_mut().push((time, can_return_early));
    let mut on_event = importer.on_event.borrow_mut();
    if let Some(asked) = on_event.as_mut().and_then(|f| f(importer.instance.get(), time, can_return_early, get_allowed))
    {
        *requested = true;
        *return_time = asked;
    }
}

pub fn token() -> CString {
    CString::new(BrakeCorner::variables::GUID).expect("a token without NUL")
}

/// A Co-Simulation instance for `importer` (NULL if refused), with `required` as its
/// requiredIntermediateVariables.
pub fn instantiate_with(
    importer: &Importer,
    event_mode_used: bool,
    early_return_allowed: bool,
    callback: bool,
    required: &[u32],
) -> fmi3Instance {
    let listed = if required.is_empty() { null() } else { required.as_ptr() };
    let instance = unsafe {
        fmi3InstantiateCoSimulation(
            c"harness".as_ptr(),
            token().as_ptr(),
            null(),
            false,
            false,
            event_mode_used,
            early_return_allowed,
            listed,
            required.len(),
            importer.environment(),
            Some(log_message),
            if callback { Some(intermediate_update) } else { None },
        )
    };
    importer.instance.set(instance);
    instance
}

/// An instance for `importer` (NULL if refused), no intermediate variables listed.
pub fn instantiate(
    importer: &Importer,
    event_mode_used: bool,
    early_return_allowed: bool,
    callback: bool,
) -> fmi3Instance {
    instantiate_with(importer, event_mode_used, early_return_allowed, callback, &[])
}

pub fn phase(instance: fmi3Instance) -> Phase {
    unsafe { fmi_export::fmi3::instance::<Corner>(instance) }.expect("our instance").phase()
}

/// fmi3DoStep with its outputs: (status, eventHandlingNeeded, earlyReturn, lastSuccessfulTime).
pub fn do_step(instance: fmi3Instance, point: f64, h: f64) -> (fmi3Status, bool, bool, f64) {
    let (mut needed, mut terminate, mut early, mut last) = (false, false, false, f64::NAN);
    let status = unsafe { fmi3DoStep(instance, point, h, false, &mut needed, &mut terminate, &mut early, &mut last) };
    (status, needed, early, last)
}
