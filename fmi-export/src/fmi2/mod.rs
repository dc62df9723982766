//! FMI 2.0 Co-Simulation and Model Exchange over any [`Model`]: every common, co-simulation and
//! model-exchange function as a generic Rust function with the C arguments. [`crate::export_fmu!`] emits the `extern "C"`,
//! unmangled symbols that call them for one model type.
//!
//! This is the only layer that touches raw pointers: it turns them into references, slices
//! and strings (a NULL where data is needed is a logged fmi2Error), checks the instance's
//! phase, catches every panic and reports through the importer's logger. The work is done by
//! [`Instance`] in safe Rust.
#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]

pub mod instance;
pub mod types;

use std::ffi::{c_char, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

pub use instance::{Instance, Outcome, StatusKind};
use types::*;

use crate::args::{self, c_text, input_slice, output_slice, text, write_out};
use crate::fmu_state;
use crate::guard::{guarded, Guarded};
use crate::log::LogSink;
use crate::model::{Model, Rejection};
use crate::phases::{Function, Interface};
use crate::shared::Core;
use crate::status::Status;

/// The importer's logger. The message goes as the argument of a "%s" format, so a '%' in it
/// is never read as a conversion.
#[derive(Clone)]
struct CallbackSink {
    logger: Option<fmi2CallbackLogger>,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
}

// The importer's environment pointer is only passed back to its own logger.
unsafe impl Send for CallbackSink {}

impl LogSink for CallbackSink {
    fn log(&self, status: Status, category: &str, message: &str) {
        let Some(logger) = self.logger else { return };
        let (category, message) = (c_text(category), c_text(message));
        unsafe {
            logger(
                self.environment,
                self.instance_name.as_ptr(),
                code(status),
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            )
        };
    }
}

fn code(status: Status) -> fmi2Status {
    status as fmi2Status
}

/// An instance behind an fmi2Component, with a tag that catches pointers that are not ours.
struct Component<M: Model> {
    tag: u64,
    instance: Instance<M>,
}

const TAG: u64 = u64::from_le_bytes(*b"FmiXprt\x02");

unsafe fn component<'a, M: Model>(c: fmi2Component) -> Option<&'a mut Component<M>> {
    let component = (c as *mut Component<M>).as_mut()?;
    (component.tag == TAG).then_some(component)
}

/// The instance behind `c`, for tests and benchmarks inside Rust.
pub unsafe fn instance<'a, M: Model>(c: fmi2Component) -> Option<&'a Instance<M>> {
    component::<M>(c).map(|c| &c.instance)
}

/// Runs `body` on the instance behind `c` after checking the phase for `function`, then takes
/// the table's transition; a rejection is logged and gives fmi2Error without a transition, a
/// panic is caught and leaves the instance in the error phase.
pub unsafe fn with_instance<M: Model>(
    c: fmi2Component,
    function: Function,
    body: impl FnOnce(&mut Instance<M>) -> Outcome,
) -> fmi2Status {
    // Without an instance there is no logger to tell.
    let Some(component) = component::<M>(c) else { return code(Status::Error) };
    match guarded(&mut component.instance, function, true, body) {
        Ok(status) => {
            component.instance.transition(function, status);
            code(status)
        }
        Err(status) => code(status),
    }
}

fn status_kind(code: fmi2StatusKind) -> Result<StatusKind, Rejection> {
    StatusKind::from_code(code).ok_or_else(|| format!("unknown fmi2StatusKind {code}"))
}

// ---- functions without an instance ---------------------------------------------------------

pub fn get_types_platform() -> *const c_char {
    c"default".as_ptr()
}

pub fn get_version() -> *const c_char {
    c"2.0".as_ptr()
}

pub unsafe fn instantiate<M: Model>(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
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
        let refuse = |sink: CallbackSink, why: String| {
            sink.log(Status::Error, "logStatusError", &format!("fmi2Instantiate: {why}"));
            None
        };
        let name = match name {
            Some(name) if !name.is_empty() => name,
            _ => return refuse(sink, "instanceName must be a non-empty string".into()),
        };
        let interface = match fmuType {
            FMI2_CO_SIMULATION => Interface::Fmi2CoSimulation,
            FMI2_MODEL_EXCHANGE if M::description().model_exchange => Interface::Fmi2ModelExchange,
            _ if M::description().model_exchange => {
                return refuse(sink, format!("fmuType {fmuType} is neither Model Exchange (0) nor Co-Simulation (1)"))
            }
            _ => return refuse(sink, format!("fmuType {fmuType}: this FMU implements Co-Simulation (1) only")),
        };
        let guid = M::description().guid;
        match text(fmuGUID, "fmuGUID") {
            Ok(given) if given == guid => {}
            Ok(given) => return refuse(sink, format!("fmuGUID {given} is not this FMU's {guid}")),
            Err(why) => return refuse(sink, why),
        }
        let resources = text(fmuResourceLocation, "fmuResourceLocation").ok();
        // The sink goes into the instance; a model that refuses to start is told through a
        // second one to the same logger.
        let fallback = sink.clone();
        match Instance::<M>::new(&name, Box::new(sink), loggingOn != FMI2_FALSE, resources, interface) {
            Ok(instance) => Some(Box::into_raw(Box::new(Component { tag: TAG, instance })) as fmi2Component),
            Err(why) => refuse(fallback, why),
        }
    })
    .ok()
    .flatten()
    .unwrap_or(std::ptr::null_mut())
}

pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    let status = with_instance::<M>(c, Function::Fmi2FreeInstance, |_| Ok(Status::Ok));
    if status == code(Status::Ok) {
        let component = c as *mut Component<M>;
        // Untagged first, so that a second free of the same pointer is refused.
        (*component).tag = 0;
        let _ = catch_unwind(AssertUnwindSafe(|| drop(Box::from_raw(component))));
    }
}

// ---- setup and phases -----------------------------------------------------------------------

pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    with_instance::<M>(c, Function::Fmi2SetDebugLogging, |inst| {
        inst.set_debug_logging(loggingOn != FMI2_FALSE, &args::categories(categories, nCategories)?)
    })
}

pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    with_instance::<M>(c, Function::Fmi2SetupExperiment, |inst| {
        let tolerance = (toleranceDefined != FMI2_FALSE).then_some(tolerance);
        let stop_time = (stopTimeDefined != FMI2_FALSE).then_some(stopTime);
        inst.setup_experiment(tolerance, startTime, stop_time)
    })
}

pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    with_instance(c, Function::Fmi2EnterInitializationMode, Instance::<M>::enter_initialization_mode)
}

pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    with_instance(c, Function::Fmi2ExitInitializationMode, Instance::<M>::exit_initialization_mode)
}

pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    with_instance(c, Function::Fmi2Terminate, Instance::<M>::terminate)
}

pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    with_instance(c, Function::Fmi2Reset, Instance::<M>::reset)
}

// ---- getting and setting variables ----------------------------------------------------------

/// A get: value references and the output array checked, then `read` on the instance.
unsafe fn get<M: Model, T>(
    c: fmi2Component,
    function: Function,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T,
    read: fn(&mut Instance<M>, &[u32], &mut [T]) -> Outcome,
) -> fmi2Status {
    with_instance::<M>(c, function, |inst| {
        let vrs = input_slice(vr, nvr, "vr[]")?;
        let out = output_slice(value, nvr, "value[]")?;
        read(inst, vrs, out)
    })
}

/// A set: value references and values checked, then `write` on the instance.
unsafe fn set<M: Model, T>(
    c: fmi2Component,
    function: Function,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T,
    write: fn(&mut Instance<M>, &[u32], &[T]) -> Outcome,
) -> fmi2Status {
    with_instance::<M>(c, function, |inst| {
        let vrs = input_slice(vr, nvr, "vr[]")?;
        let values = input_slice(value, nvr, "value[]")?;
        write(inst, vrs, values)
    })
}

pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    get(c, Function::Fmi2GetReal, vr, nvr, value, Instance::<M>::get_reals)
}

pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    get(c, Function::Fmi2GetInteger, vr, nvr, value, Instance::<M>::get_integers)
}

pub unsafe fn get_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    get(c, Function::Fmi2GetBoolean, vr, nvr, value, Instance::<M>::get_booleans)
}

pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    get(c, Function::Fmi2GetString, vr, nvr, value, |inst: &mut Instance<M>, vrs, _| inst.get_strings(vrs))
}

pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    set(c, Function::Fmi2SetReal, vr, nvr, value, Instance::<M>::set_reals)
}

pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    set(c, Function::Fmi2SetInteger, vr, nvr, value, Instance::<M>::set_integers)
}

pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    set(c, Function::Fmi2SetBoolean, vr, nvr, value, Instance::<M>::set_booleans)
}

pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    set(c, Function::Fmi2SetString, vr, nvr, value, |inst: &mut Instance<M>, vrs, _| inst.set_strings(vrs))
}

// ---- FMU states -----------------------------------------------------------------------------

pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    with_instance::<M>(c, Function::Fmi2GetFMUstate, |inst| fmu_state::get(inst, FMUstate, "FMUstate"))
}

pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    with_instance::<M>(c, Function::Fmi2SetFMUstate, |inst| fmu_state::set(inst, FMUstate, "FMUstate"))
}

pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    with_instance::<M>(c, Function::Fmi2FreeFMUstate, |inst| fmu_state::free(inst, FMUstate, "FMUstate"))
}

pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    with_instance::<M>(c, Function::Fmi2SerializedFMUstateSize, |inst| {
        fmu_state::size(inst, FMUstate, size, "FMUstate")
    })
}

pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    with_instance::<M>(c, Function::Fmi2SerializeFMUstate, |inst| {
        fmu_state::serialize(inst, FMUstate, serializedState as *mut u8, size, "FMUstate", "fmi2SerializedFMUstateSize")
    })
}

pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    with_instance::<M>(c, Function::Fmi2DeSerializeFMUstate, |inst| {
        fmu_state::deserialize(inst, serializedState as *const u8, size, FMUstate, "FMUstate")
    })
}

// ---- derivatives: directional ones not provided, input and output ones where the model has them

pub unsafe fn get_directional_derivative<M: Model>(
    c: fmi2Component,
    _vUnknown_ref: *const fmi2ValueReference,
    _nUnknown: usize,
    _vKnown_ref: *const fmi2ValueReference,
    _nKnown: usize,
    _dvKnown: *const fmi2Real,
    _dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    with_instance::<M>(c, Function::Fmi2GetDirectionalDerivative, |_| {
        Err("not provided (providesDirectionalDerivative=\"false\")".into())
    })
}

pub unsafe fn set_real_input_derivatives<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    with_instance::<M>(c, Function::Fmi2SetRealInputDerivatives, |inst| {
        let vrs = input_slice(vr, nvr, "vr[]")?;
        let orders = args::derivative_orders(order, nvr, "order[]")?;
        let values = input_slice(value, nvr, "value[]")?;
        inst.set_input_derivatives(vrs, &orders, values)
    })
}

pub unsafe fn get_real_output_derivatives<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    with_instance::<M>(c, Function::Fmi2GetRealOutputDerivatives, |inst| {
        let vrs = input_slice(vr, nvr, "vr[]")?;
        let orders = args::derivative_orders(order, nvr, "order[]")?;
        let out = output_slice(value, nvr, "value[]")?;
        inst.get_output_derivatives(vrs, &orders, out)
    })
}

// ---- co-simulation --------------------------------------------------------------------------

pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    with_instance::<M>(c, Function::Fmi2DoStep, |inst| inst.do_step(currentCommunicationPoint, communicationStepSize))
}

pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    with_instance::<M>(c, Function::Fmi2CancelStep, |_| Err("no step is in progress: fmi2DoStep is synchronous".into()))
}

pub unsafe fn get_status<M: Model>(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status {
    with_instance::<M>(c, Function::Fmi2GetStatus, |inst| {
        write_out(value, "value", code(inst.status(status_kind(s)?)?))?;
        Ok(Status::Ok)
    })
}

pub unsafe fn get_real_status<M: Model>(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    with_instance::<M>(c, Function::Fmi2GetRealStatus, |inst| {
        write_out(value, "value", inst.real_status(status_kind(s)?)?)?;
        Ok(Status::Ok)
    })
}

pub unsafe fn get_integer_status<M: Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    with_instance::<M>(c, Function::Fmi2GetIntegerStatus, |_| {
        Err(format!("{:?} is not an Integer status (FMI 2.0 defines none)", status_kind(s)?))
    })
}

pub unsafe fn get_boolean_status<M: Model>(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Boolean) -> fmi2Status {
    with_instance::<M>(c, Function::Fmi2GetBooleanStatus, |inst| {
        let terminated = inst.boolean_status(status_kind(s)?)?;
        write_out(value, "value", if terminated { FMI2_TRUE } else { FMI2_FALSE })?;
        Ok(Status::Ok)
    })
}

pub unsafe fn get_string_status<M: Model>(c: fmi2Component, s: fmi2StatusKind, _value: *mut fmi2String) -> fmi2Status {
    with_instance::<M>(c, Function::Fmi2GetStringStatus, |_| {
        Err(format!(
            "{:?}: there is no pending step to describe (fmi2DoStep never returns fmi2Pending)",
            status_kind(s)?
        ))
    })
}

// ---- model exchange --------------------------------------------------------------------------

/// A call that fills `values[n]` through `read` (which checks `n`).
unsafe fn read_vector<M: Model>(
    c: fmi2Component,
    function: Function,
    values: *mut fmi2Real,
    n: usize,
    read: fn(&mut Core<M>, &mut [f64]) -> Result<(), Rejection>,
) -> fmi2Status {
    with_instance::<M>(c, function, |inst| {
        read(inst.exchange(), output_slice(values, n, "values[]")?).map(|()| Status::Ok)
    })
}

pub unsafe fn set_time<M: Model>(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    with_instance::<M>(c, Function::Fmi2SetTime, |inst| inst.exchange().set_time(time).map(|()| Status::Ok))
}

pub unsafe fn set_continuous_states<M: Model>(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status {
    with_instance::<M>(c, Function::Fmi2SetContinuousStates, |inst| {
        inst.exchange().set_continuous_states(input_slice(x, nx, "x[]")?).map(|()| Status::Ok)
    })
}

pub unsafe fn get_continuous_states<M: Model>(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status {
    read_vector(c, Function::Fmi2GetContinuousStates, x, nx, Core::<M>::continuous_states)
}

pub unsafe fn get_derivatives<M: Model>(c: fmi2Component, derivatives: *mut fmi2Real, nx: usize) -> fmi2Status {
    read_vector(c, Function::Fmi2GetDerivatives, derivatives, nx, Core::<M>::derivatives)
}

pub unsafe fn get_nominals_of_continuous_states<M: Model>(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    read_vector(c, Function::Fmi2GetNominalsOfContinuousStates, x_nominal, nx, Core::<M>::nominals)
}

pub unsafe fn get_event_indicators<M: Model>(c: fmi2Component, indicators: *mut fmi2Real, ni: usize) -> fmi2Status {
    read_vector(c, Function::Fmi2GetEventIndicators, indicators, ni, Core::<M>::event_indicators)
}

pub unsafe fn enter_event_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    with_instance::<M>(c, Function::Fmi2EnterEventMode, |_| Ok(Status::Ok))
}

pub unsafe fn new_discrete_states<M: Model>(c: fmi2Component, event_info: *mut fmi2EventInfo) -> fmi2Status {
    with_instance::<M>(c, Function::Fmi2NewDiscreteStates, |inst| {
        let slot = event_info.as_mut().ok_or("fmi2eventInfo is NULL")?;
        let (status, update) = inst.new_discrete_states()?;
        let flag = |b: bool| if b { FMI2_TRUE } else { FMI2_FALSE };
        *slot = fmi2EventInfo {
            newDiscreteStatesNeeded: flag(update.needs_another),
            terminateSimulation: flag(update.terminate),
            nominalsOfContinuousStatesChanged: flag(update.nominals_changed),
            valuesOfContinuousStatesChanged: flag(update.values_changed),
            nextEventTimeDefined: flag(update.next_event_time.is_some()),
            nextEventTime: update.next_event_time.unwrap_or(0.0),
        };
        Ok(status)
    })
}

pub unsafe fn enter_continuous_time_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    with_instance::<M>(c, Function::Fmi2EnterContinuousTimeMode, |_| Ok(Status::Ok))
}

pub unsafe fn completed_integrator_step<M: Model>(
    c: fmi2Component,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    enterEventMode: *mut fmi2Boolean,
    terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    with_instance::<M>(c, Function::Fmi2CompletedIntegratorStep, |inst| {
        // Both pointers first: a NULL one leaves the model untouched.
        enterEventMode.as_mut().ok_or("enterEventMode is NULL")?;
        terminateSimulation.as_mut().ok_or("terminateSimulation is NULL")?;
        let (status, enter) = inst.completed_integrator_step()?;
        write_out(enterEventMode, "enterEventMode", if enter { FMI2_TRUE } else { FMI2_FALSE })?;
        write_out(terminateSimulation, "terminateSimulation", FMI2_FALSE)?;
        Ok(status)
    })
}
