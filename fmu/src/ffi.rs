//! The FMI 2.0 C ABI: every common and co-simulation function, `extern "C"` and unmangled.
//! This is the only layer that touches raw pointers: it turns them into references, slices
//! and strings (a NULL where data is needed is a logged fmi2Error), checks the instance's
//! phase, catches every panic and reports through the importer's logger. The work is done by
//! [`Instance`] in safe Rust.
#![allow(non_camel_case_types, non_snake_case, clippy::missing_safety_doc)]

use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::instance::{Function, Instance, LogSink, Rejection, Status, StatusKind};
use crate::variables::{Kind, GUID};

pub type fmi2Component = *mut c_void;
pub type fmi2ComponentEnvironment = *mut c_void;
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = c_uint;
pub type fmi2Real = f64;
pub type fmi2Integer = c_int;
pub type fmi2Boolean = c_int;
pub type fmi2String = *const c_char;
pub type fmi2Byte = c_char;
// C enums: unsigned int, as the standard's headers compile on Linux x86-64.
pub type fmi2Status = c_uint;
pub type fmi2Type = c_uint;
pub type fmi2StatusKind = c_uint;

const FMI2_CO_SIMULATION: fmi2Type = 1;
const FMI2_TRUE: fmi2Boolean = 1;
const FMI2_FALSE: fmi2Boolean = 0;

pub type fmi2CallbackLogger = unsafe extern "C" fn(
    componentEnvironment: fmi2ComponentEnvironment,
    instanceName: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
    ...
);

#[repr(C)]
pub struct fmi2CallbackFunctions {
    pub logger: Option<fmi2CallbackLogger>,
    pub allocateMemory: Option<unsafe extern "C" fn(nobj: usize, size: usize) -> *mut c_void>,
    pub freeMemory: Option<unsafe extern "C" fn(obj: *mut c_void)>,
    pub stepFinished: Option<unsafe extern "C" fn(componentEnvironment: fmi2ComponentEnvironment, status: fmi2Status)>,
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// No callbacks at all (the FMU then logs nothing): for callers inside Rust.
impl Default for fmi2CallbackFunctions {
    fn default() -> Self {
        fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        }
    }
}

/// The importer's logger. The message goes as the argument of a "%s" format, so a '%' in it
/// is never read as a conversion.
struct CallbackSink {
    logger: Option<fmi2CallbackLogger>,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
}

// The importer's environment pointer is only passed back to its own logger.
unsafe impl Send for CallbackSink {}

fn c_text(text: &str) -> CString {
    CString::new(text.replace('\0', " ")).expect("NUL bytes replaced")
}

impl LogSink for CallbackSink {
    fn log(&self, status: Status, category: &str, message: &str) {
        let Some(logger) = self.logger else { return };
        let (category, message) = (c_text(category), c_text(message));
        unsafe {
            logger(
                self.environment,
                self.instance_name.as_ptr(),
                status as fmi2Status,
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            )
        };
    }
}

/// An instance behind an fmi2Component, with a tag that catches pointers that are not ours.
struct Component {
    tag: u64,
    instance: Instance,
}

const TAG: u64 = u64::from_le_bytes(*b"BrkCrnr\x02");

unsafe fn component<'a>(c: fmi2Component) -> Option<&'a mut Component> {
    let component = (c as *mut Component).as_mut()?;
    (component.tag == TAG).then_some(component)
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without message".into())
}

/// Runs `body` on the instance behind `c` after checking the phase for `function`; a
/// rejection is logged and gives fmi2Error, a panic is caught and leaves the instance in the
/// error phase.
unsafe fn with_instance(
    c: fmi2Component,
    function: Function,
    body: impl FnOnce(&mut Instance) -> Result<Status, Rejection>,
) -> fmi2Status {
    // Without an instance there is no logger to tell.
    let Some(component) = component(c) else { return Status::Error as fmi2Status };
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        let instance = &mut component.instance;
        if instance.logs("logCalls") {
            instance.log(Status::Ok, "logCalls", &function.name());
        }
        instance.check_phase(function)?;
        body(instance)
    }));
    let instance = &mut component.instance;
    let (status, message) = match outcome {
        Ok(Ok(status)) => return status as fmi2Status,
        Ok(Err(reason)) => (Status::Error, format!("{}: {reason}", function.name())),
        Err(payload) => {
            instance.enter_error_phase();
            let why = panic_message(&*payload);
            (Status::Error, format!("{}: internal error ({why}); the instance is in the error phase", function.name()))
        }
    };
    instance.log(status, "logStatusError", &message);
    status as fmi2Status
}

unsafe fn input_slice<'a, T>(ptr: *const T, len: usize, what: &str) -> Result<&'a [T], Rejection> {
    match (len, ptr.is_null()) {
        (0, _) => Ok(&[]),
        (_, true) => Err(format!("{what} is NULL")),
        _ => Ok(std::slice::from_raw_parts(ptr, len)),
    }
}

unsafe fn output_slice<'a, T>(ptr: *mut T, len: usize, what: &str) -> Result<&'a mut [T], Rejection> {
    match (len, ptr.is_null()) {
        (0, _) => Ok(&mut []),
        (_, true) => Err(format!("{what} is NULL")),
        _ => Ok(std::slice::from_raw_parts_mut(ptr, len)),
    }
}

unsafe fn write_out<T>(ptr: *mut T, what: &str, value: T) -> Result<(), Rejection> {
    let slot = ptr.as_mut().ok_or_else(|| format!("{what} is NULL"))?;
    *slot = value;
    Ok(())
}

unsafe fn text<'a>(ptr: fmi2String, what: &str) -> Result<&'a str, Rejection> {
    if ptr.is_null() {
        return Err(format!("{what} is NULL"));
    }
    CStr::from_ptr(ptr).to_str().map_err(|_| format!("{what} is not UTF-8"))
}

fn status_kind(code: fmi2StatusKind) -> Result<StatusKind, Rejection> {
    StatusKind::from_code(code).ok_or_else(|| format!("unknown fmi2StatusKind {code}"))
}

fn handle(state: fmi2FMUstate) -> Option<usize> {
    (!state.is_null()).then_some(state as usize)
}

// ---- functions without an instance ---------------------------------------------------------

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    _fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    catch_unwind(|| {
        // canNotUseMemoryManagementFunctions: only the logger is used.
        let functions = functions.as_ref()?;
        let name = text(instanceName, "instanceName").ok().map(str::to_string);
        let sink = CallbackSink {
            logger: functions.logger,
            environment: functions.componentEnvironment,
            instance_name: c_text(name.as_deref().unwrap_or("")),
        };
        let refuse = |why: String| {
            sink.log(Status::Error, "logStatusError", &format!("fmi2Instantiate: {why}"));
            None
        };
        let name = match name {
            Some(name) if !name.is_empty() => name,
            _ => return refuse("instanceName must be a non-empty string".into()),
        };
        if fmuType != FMI2_CO_SIMULATION {
            return refuse(format!("fmuType {fmuType}: this FMU implements Co-Simulation (1) only"));
        }
        match text(fmuGUID, "fmuGUID") {
            Ok(guid) if guid == GUID => {}
            Ok(guid) => return refuse(format!("fmuGUID {guid} is not this FMU's {GUID}")),
            Err(why) => return refuse(why),
        }
        let instance = Instance::new(&name, Box::new(sink), loggingOn != FMI2_FALSE);
        Some(Box::into_raw(Box::new(Component { tag: TAG, instance })) as fmi2Component)
    })
    .ok()
    .flatten()
    .unwrap_or(std::ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    let status = with_instance(c, Function::FreeInstance, |_| Ok(Status::Ok));
    if status == Status::Ok as fmi2Status {
        let component = c as *mut Component;
        // Untagged first, so that a second free of the same pointer is refused.
        (*component).tag = 0;
        let _ = catch_unwind(AssertUnwindSafe(|| drop(Box::from_raw(component))));
    }
}

// ---- setup and phases -----------------------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    with_instance(c, Function::SetDebugLogging, |inst| {
        let pointers = input_slice(categories, nCategories, "categories[]")?;
        let names: Vec<&str> = pointers.iter().map(|&p| text(p, "a category")).collect::<Result<_, _>>()?;
        inst.set_debug_logging(loggingOn != FMI2_FALSE, &names)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    with_instance(c, Function::SetupExperiment, |inst| {
        let tolerance = (toleranceDefined != FMI2_FALSE).then_some(tolerance);
        let stop_time = (stopTimeDefined != FMI2_FALSE).then_some(stopTime);
        inst.setup_experiment(tolerance, startTime, stop_time)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    with_instance(c, Function::EnterInitializationMode, Instance::enter_initialization_mode)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    with_instance(c, Function::ExitInitializationMode, Instance::exit_initialization_mode)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    with_instance(c, Function::Terminate, Instance::terminate)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    with_instance(c, Function::Reset, Instance::reset)
}

// ---- getting and setting variables ----------------------------------------------------------

unsafe fn get_variables<T>(
    c: fmi2Component,
    function: Function,
    kind: Kind,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T,
    convert: fn(f64) -> T,
) -> fmi2Status {
    with_instance(c, function, |inst| {
        let vrs = input_slice(vr, nvr, "vr[]")?;
        let out = output_slice(value, nvr, "value[]")?;
        inst.get_values(kind, vrs, out, convert)
    })
}

unsafe fn set_variables<T: Copy>(
    c: fmi2Component,
    function: Function,
    kind: Kind,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T,
    convert: fn(T) -> Option<f64>,
) -> fmi2Status {
    with_instance(c, function, |inst| {
        let vrs = input_slice(vr, nvr, "vr[]")?;
        let values = input_slice(value, nvr, "value[]")?;
        inst.set_values(kind, vrs, values, convert)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Real) -> fmi2Status {
    get_variables(c, Function::GetReal, Kind::Real, vr, nvr, value, |v| v)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Integer) -> fmi2Status {
    // Saturating: the switch counter is a u64 in the engine.
    get_variables(c, Function::GetInteger, Kind::Integer, vr, nvr, value, |v| v as fmi2Integer)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Boolean) -> fmi2Status {
    get_variables(c, Function::GetBoolean, Kind::Boolean, vr, nvr, value, |v| if v != 0.0 { FMI2_TRUE } else { FMI2_FALSE })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2String) -> fmi2Status {
    // No String variables: any value reference is refused before a conversion is needed.
    get_variables(c, Function::GetString, Kind::String, vr, nvr, value, |_| std::ptr::null())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Real) -> fmi2Status {
    set_variables(c, Function::SetReal, Kind::Real, vr, nvr, value, Some)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Integer) -> fmi2Status {
    set_variables(c, Function::SetInteger, Kind::Integer, vr, nvr, value, |v| Some(f64::from(v)))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Boolean) -> fmi2Status {
    set_variables(c, Function::SetBoolean, Kind::Boolean, vr, nvr, value, |v| Some(if v != FMI2_FALSE { 1.0 } else { 0.0 }))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2String) -> fmi2Status {
    set_variables(c, Function::SetString, Kind::String, vr, nvr, value, |_| None)
}

// ---- FMU states -----------------------------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    with_instance(c, Function::GetFMUstate, |inst| {
        let slot = FMUstate.as_mut().ok_or("FMUstate is NULL")?;
        *slot = inst.get_state(handle(*slot))? as fmi2FMUstate;
        Ok(Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    with_instance(c, Function::SetFMUstate, |inst| inst.set_state(handle(FMUstate).ok_or("FMUstate is NULL")?))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    with_instance(c, Function::FreeFMUstate, |inst| {
        let slot = FMUstate.as_mut().ok_or("FMUstate is NULL")?;
        let Some(state) = handle(*slot) else { return Ok(Status::Ok) };
        inst.free_state(state)?;
        *slot = std::ptr::null_mut();
        Ok(Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(c: fmi2Component, FMUstate: fmi2FMUstate, size: *mut usize) -> fmi2Status {
    with_instance(c, Function::SerializedFMUstateSize, |inst| {
        let bytes = inst.serialized_state(handle(FMUstate).ok_or("FMUstate is NULL")?)?;
        write_out(size, "size", bytes.len())?;
        Ok(Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    with_instance(c, Function::SerializeFMUstate, |inst| {
        let bytes = inst.serialized_state(handle(FMUstate).ok_or("FMUstate is NULL")?)?;
        if size < bytes.len() {
            return Err(format!("size {size} is less than the {} bytes of fmi2SerializedFMUstateSize", bytes.len()));
        }
        let out = output_slice(serializedState as *mut u8, bytes.len(), "serializedState")?;
        out.copy_from_slice(bytes);
        Ok(Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    with_instance(c, Function::DeSerializeFMUstate, |inst| {
        let bytes = input_slice(serializedState as *const u8, size, "serializedState")?;
        let slot = FMUstate.as_mut().ok_or("FMUstate is NULL")?;
        *slot = inst.deserialize_state(bytes, handle(*slot))? as fmi2FMUstate;
        Ok(Status::Ok)
    })
}

// ---- not provided (the capability flags say so) ---------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _vUnknown_ref: *const fmi2ValueReference,
    _nUnknown: usize,
    _vKnown_ref: *const fmi2ValueReference,
    _nKnown: usize,
    _dvKnown: *const fmi2Real,
    _dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    with_instance(c, Function::GetDirectionalDerivative, |_| Err("not provided (providesDirectionalDerivative=\"false\")".into()))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    with_instance(c, Function::SetRealInputDerivatives, |_| Err("not supported (canInterpolateInputs=\"false\")".into()))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    with_instance(c, Function::GetRealOutputDerivatives, |_| Err("not provided (maxOutputDerivativeOrder is 0)".into()))
}

// ---- co-simulation --------------------------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    with_instance(c, Function::DoStep, |inst| inst.do_step(currentCommunicationPoint, communicationStepSize))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    with_instance(c, Function::CancelStep, |_| Err("no step is in progress: fmi2DoStep is synchronous".into()))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status {
    with_instance(c, Function::GetStatus, |inst| {
        write_out(value, "value", inst.status(status_kind(s)?)? as fmi2Status)?;
        Ok(Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    with_instance(c, Function::GetRealStatus, |inst| {
        write_out(value, "value", inst.real_status(status_kind(s)?)?)?;
        Ok(Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(c: fmi2Component, s: fmi2StatusKind, _value: *mut fmi2Integer) -> fmi2Status {
    with_instance(c, Function::GetIntegerStatus, |_| Err(format!("{:?} is not an Integer status (FMI 2.0 defines none)", status_kind(s)?)))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Boolean) -> fmi2Status {
    with_instance(c, Function::GetBooleanStatus, |inst| {
        let terminated = inst.boolean_status(status_kind(s)?)?;
        write_out(value, "value", if terminated { FMI2_TRUE } else { FMI2_FALSE })?;
        Ok(Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(c: fmi2Component, s: fmi2StatusKind, _value: *mut fmi2String) -> fmi2Status {
    with_instance(c, Function::GetStringStatus, |_| {
        Err(format!("{:?}: there is no pending step to describe (fmi2DoStep never returns fmi2Pending)", status_kind(s)?))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::instance::Phase;

    fn instantiate() -> fmi2Component {
        let callbacks = fmi2CallbackFunctions::default();
        let guid = CString::new(GUID).unwrap();
        let c = unsafe { fmi2Instantiate(c"unit".as_ptr(), FMI2_CO_SIMULATION, guid.as_ptr(), std::ptr::null(), &callbacks, 0, 0) };
        assert!(!c.is_null());
        c
    }

    #[test]
    fn a_panic_is_caught_and_leaves_the_instance_in_the_error_phase() {
        let c = instantiate();
        unsafe {
            let status = with_instance(c, Function::SetDebugLogging, |_| panic!("deliberate"));
            assert_eq!(status, Status::Error as fmi2Status);
            assert_eq!(component(c).unwrap().instance.phase(), Phase::Error);
            // Only what the error phase allows: no setup, but a reset.
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Error as fmi2Status);
            assert_eq!(fmi2Reset(c), Status::Ok as fmi2Status);
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok as fmi2Status);
            fmi2FreeInstance(c);
        }
    }

    #[test]
    fn pointers_that_are_not_instances_are_refused() {
        let mut not_an_instance = [0u64; 64];
        let c = not_an_instance.as_mut_ptr() as fmi2Component;
        unsafe {
            assert_eq!(fmi2Reset(c), Status::Error as fmi2Status);
            fmi2FreeInstance(c);
        }
        assert_eq!(not_an_instance, [0; 64], "nothing was written");
    }
}
