//! FMI 3.0 Co-Simulation and Model Exchange over any [`Model`]: every function of fmi3Functions.h
//! as a generic Rust function with the C arguments; [`crate::export_fmu!`] emits the unmangled
//! symbols that call them for one model type. Model Exchange is instantiated where the model
//! description declares it (each instance follows its interface's phase table); Scheduled
//! Execution is not: fmi3InstantiateScheduledExecution returns NULL and tells the logger, and
//! its functions are allowed in no phase.
//!
//! Like [`crate::fmi2`], this is the only part that touches raw pointers; [`Instance`] does the
//! work in safe Rust. fmi3DoStep runs in pieces ([`instance::Progress`]): between them, with no
//! borrow of the instance alive, the importer's intermediate-update callback may call back
//! into the FMU (its gets and sets are checked against Intermediate Update Mode).
#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]

#[cfg(feature = "build")]
pub mod build;
pub mod instance;
pub mod types;

use std::ffi::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};

pub use instance::{Importer, Instance, Outcome, Progress, StepResult};
use types::*;

use crate::args::{self, c_text, input_slice, output_slice, text};
use crate::fmu_state;
use crate::guard::{guarded, Guarded};
use crate::log::LogSink;
use crate::model::{Model, Rejection};
use crate::phases::{Function, Interface};
use crate::shared::Core;
use crate::status::Status;

/// The value reference of the independent variable `time` in every FMI 3.0 description the
/// layer generates: the table's value references stay below it (`build`).
pub const TIME_VR: u32 = 4096;

/// The value reference of the event indicator `i` (from 0) of a Model Exchange FMU: the layer's
/// variables after `time` (FMI 3.0 makes every event indicator a variable).
pub const fn event_indicator_vr(i: usize) -> u32 {
    TIME_VR + 1 + i as u32
}

/// The event indicator a value reference names, if it is one of the layer's.
pub fn event_indicator_index(vr: u32) -> Option<usize> {
    vr.checked_sub(TIME_VR + 1).map(|i| i as usize)
}

/// The importer's logger (FMI 3.0 passes the message as it is: no format string).
#[derive(Clone)]
struct CallbackSink {
    logger: fmi3LogMessageCallback,
    environment: fmi3InstanceEnvironment,
}

// The importer's environment pointer is only passed back to its own callbacks.
unsafe impl Send for CallbackSink {}

impl LogSink for CallbackSink {
    fn log(&self, status: Status, category: &str, message: &str) {
        let Some(logger) = self.logger else { return };
        let (category, message) = (c_text(category), c_text(message));
        unsafe { logger(self.environment, code(status), category.as_ptr(), message.as_ptr()) };
    }
}

fn code(status: Status) -> fmi3Status {
    status as fmi3Status
}

/// An instance behind an fmi3Instance, with a tag that catches pointers that are not ours (an
/// FMI 2.0 component of the same library included), and the importer's callback. The tag comes
/// first (`repr(C)`), so that it is read before anything else is assumed of the memory.
#[repr(C)]
struct Component<M: Model> {
    tag: u64,
    instance: Instance<M>,
    intermediate_update: fmi3IntermediateUpdateCallback,
    environment: fmi3InstanceEnvironment,
}

const TAG: u64 = u64::from_le_bytes(*b"FmiXprt\x03");

unsafe fn component<'a, M: Model>(instance: fmi3Instance) -> Option<&'a mut Component<M>> {
    if instance.is_null() || (instance as *const u64).read_unaligned() != TAG {
        return None;
    }
    (instance as *mut Component<M>).as_mut()
}

/// The instance behind `instance`, for tests and benchmarks inside Rust.
pub unsafe fn instance<'a, M: Model>(instance: fmi3Instance) -> Option<&'a Instance<M>> {
    component::<M>(instance).map(|c| &c.instance)
}

/// Runs `body` on the instance behind `instance` (see [`guarded`]); no instance: fmi3Error.
unsafe fn call<M: Model, T>(
    instance: fmi3Instance,
    function: Function,
    checked: bool,
    body: impl FnOnce(&mut Instance<M>) -> Result<T, Rejection>,
) -> Result<T, fmi3Status> {
    // Without an instance there is no logger to tell.
    let component = component::<M>(instance).ok_or(code(Status::Error))?;
    guarded(&mut component.instance, function, checked, body).map_err(code)
}

/// Takes the table's transition of `function` having returned `status`.
unsafe fn transition<M: Model>(instance: fmi3Instance, function: Function, status: Status) -> fmi3Status {
    if let Some(component) = component::<M>(instance) {
        component.instance.transition(function, status);
    }
    code(status)
}

/// Runs `body` after the phase check and takes the table's transition after it.
pub unsafe fn with_instance<M: Model>(
    instance: fmi3Instance,
    function: Function,
    body: impl FnOnce(&mut Instance<M>) -> Outcome,
) -> fmi3Status {
    match call(instance, function, true, body) {
        Ok(status) => transition::<M>(instance, function, status),
        Err(status) => status,
    }
}

// ---- functions without an instance ---------------------------------------------------------

pub fn get_version() -> *const c_char {
    c"3.0".as_ptr()
}

/// What instantiating either interface checks and builds: the name, the token, then the
/// interface's own arguments (`importer`), and the instance; NULL with the reason logged.
unsafe fn instantiate<M: Model>(
    function: Function,
    interface: Interface,
    (instanceName, instantiationToken, resourcePath, loggingOn): (fmi3String, fmi3String, fmi3String, fmi3Boolean),
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    importer: impl FnOnce() -> Result<(Importer, fmi3IntermediateUpdateCallback, Vec<u32>), Rejection>,
) -> fmi3Instance {
    catch_unwind(AssertUnwindSafe(|| {
        let sink = CallbackSink { logger: logMessage, environment: instanceEnvironment };
        let refuse = |why: String| {
            sink.log(Status::Error, "logStatusError", &format!("{function}: {why}"));
            None
        };
        let name = match text(instanceName, "instanceName") {
            Ok(name) if !name.trim().is_empty() => name,
            Ok(_) => return refuse("instanceName must be a non-empty string".into()),
            Err(why) => return refuse(why),
        };
        let token = M::description().guid;
        match text(instantiationToken, "instantiationToken") {
            Ok(given) if given == token => {}
            Ok(given) => return refuse(format!("instantiationToken {given} is not this FMU's {token}")),
            Err(why) => return refuse(why),
        }
        let (importer, intermediate_update, required) = match importer() {
            Ok(arguments) => arguments,
            Err(why) => return refuse(why),
        };
        let resources = text(resourcePath, "resourcePath").ok();
        let instance = Instance::<M>::new(name, Box::new(sink.clone()), loggingOn, resources, importer, interface)
            .and_then(|mut instance| instance.require_intermediate(&required).map(|()| instance));
        match instance {
            Ok(instance) => {
                let component = Component { tag: TAG, instance, intermediate_update, environment: instanceEnvironment };
                Some(Box::into_raw(Box::new(component)) as fmi3Instance)
            }
            Err(why) => refuse(why),
        }
    }))
    .ok()
    .flatten()
    .unwrap_or(std::ptr::null_mut())
}

pub unsafe fn instantiate_co_simulation<M: Model>(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    earlyReturnAllowed: fmi3Boolean,
    requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    intermediateUpdate: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let common = (instanceName, instantiationToken, resourcePath, loggingOn);
    instantiate::<M>(
        Function::Fmi3InstantiateCoSimulation,
        Interface::Fmi3CoSimulation,
        common,
        instanceEnvironment,
        logMessage,
        || {
            let required = input_slice(
                requiredIntermediateVariables,
                nRequiredIntermediateVariables,
                "requiredIntermediateVariables",
            )?;
            let importer = Importer {
                event_mode_used: eventModeUsed,
                early_return_allowed: earlyReturnAllowed,
                intermediate_update: intermediateUpdate.is_some(),
            };
            Ok((importer, intermediateUpdate, required.to_vec()))
        },
    )
}

/// The instantiation functions of the interfaces this FMU does not implement: NULL, and the
/// reason to the logger if there is one.
unsafe fn refuse_instantiation(
    function: Function,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    let sink = CallbackSink { logger: logMessage, environment: instanceEnvironment };
    let why = format!("{function}: this FMU does not implement the interface (see modelDescription.xml)");
    let _ = catch_unwind(AssertUnwindSafe(|| sink.log(Status::Error, "logStatusError", &why)));
    std::ptr::null_mut()
}

pub unsafe fn instantiate_model_exchange<M: Model>(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    if !M::description().model_exchange {
        return refuse_instantiation(Function::Fmi3InstantiateModelExchange, instanceEnvironment, logMessage);
    }
    let common = (instanceName, instantiationToken, resourcePath, loggingOn);
    instantiate::<M>(
        Function::Fmi3InstantiateModelExchange,
        Interface::Fmi3ModelExchange,
        common,
        instanceEnvironment,
        logMessage,
        || Ok((Importer::default(), None, Vec::new())),
    )
}

pub unsafe fn instantiate_scheduled_execution<M: Model>(
    _instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    _loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _clockUpdate: fmi3ClockUpdateCallback,
    _lockPreemption: fmi3LockPreemptionCallback,
    _unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    refuse_instantiation(Function::Fmi3InstantiateScheduledExecution, instanceEnvironment, logMessage)
}

pub unsafe fn free_instance<M: Model>(instance: fmi3Instance) {
    let status = with_instance::<M>(instance, Function::Fmi3FreeInstance, |_| Ok(Status::Ok));
    if status == code(Status::Ok) {
        let component = instance as *mut Component<M>;
        // Untagged first, so that a second free of the same pointer is refused.
        (*component).tag = 0;
        let _ = catch_unwind(AssertUnwindSafe(|| drop(Box::from_raw(component))));
    }
}

// ---- setup and phases -----------------------------------------------------------------------

pub unsafe fn set_debug_logging<M: Model>(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    with_instance::<M>(instance, Function::Fmi3SetDebugLogging, |inst| {
        inst.set_debug_logging(loggingOn, &args::categories(categories, nCategories)?)
    })
}

pub unsafe fn enter_initialization_mode<M: Model>(
    instance: fmi3Instance,
    toleranceDefined: fmi3Boolean,
    tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    with_instance::<M>(instance, Function::Fmi3EnterInitializationMode, |inst| {
        inst.enter_initialization_mode(
            toleranceDefined.then_some(tolerance),
            startTime,
            stopTimeDefined.then_some(stopTime),
        )
    })
}

pub unsafe fn exit_initialization_mode<M: Model>(instance: fmi3Instance) -> fmi3Status {
    with_instance(instance, Function::Fmi3ExitInitializationMode, Instance::<M>::exit_initialization_mode)
}

pub unsafe fn enter_event_mode<M: Model>(instance: fmi3Instance) -> fmi3Status {
    with_instance::<M>(instance, Function::Fmi3EnterEventMode, |_| Ok(Status::Ok))
}

pub unsafe fn enter_step_mode<M: Model>(instance: fmi3Instance) -> fmi3Status {
    with_instance::<M>(instance, Function::Fmi3EnterStepMode, |_| Ok(Status::Ok))
}

pub unsafe fn terminate<M: Model>(instance: fmi3Instance) -> fmi3Status {
    with_instance::<M>(instance, Function::Fmi3Terminate, |_| Ok(Status::Ok))
}

pub unsafe fn reset<M: Model>(instance: fmi3Instance) -> fmi3Status {
    with_instance(instance, Function::Fmi3Reset, Instance::<M>::reset)
}

pub unsafe fn update_discrete_states<M: Model>(
    instance: fmi3Instance,
    discreteStatesNeedUpdate: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
    valuesOfContinuousStatesChanged: *mut fmi3Boolean,
    nextEventTimeDefined: *mut fmi3Boolean,
    nextEventTime: *mut fmi3Float64,
) -> fmi3Status {
    with_instance::<M>(instance, Function::Fmi3UpdateDiscreteStates, |inst| {
        let outs = [
            (discreteStatesNeedUpdate, "discreteStatesNeedUpdate"),
            (terminateSimulation, "terminateSimulation"),
            (nominalsOfContinuousStatesChanged, "nominalsOfContinuousStatesChanged"),
            (valuesOfContinuousStatesChanged, "valuesOfContinuousStatesChanged"),
            (nextEventTimeDefined, "nextEventTimeDefined"),
        ];
        if let Some((_, name)) = outs.iter().find(|(p, _)| p.is_null()) {
            return Err(format!("{name} is NULL"));
        }
        if nextEventTime.is_null() {
            return Err("nextEventTime is NULL".into());
        }
        let update = inst.update_discrete_states()?;
        let values = [
            update.needs_another,
            update.terminate,
            update.nominals_changed,
            update.values_changed,
            update.next_event_time.is_some(),
        ];
        for ((pointer, _), value) in outs.into_iter().zip(values) {
            *pointer = value;
        }
        *nextEventTime = update.next_event_time.unwrap_or(0.0);
        Ok(Status::Ok)
    })
}

// ---- getting and setting variables ----------------------------------------------------------

/// The value references and the number of values: every variable is a scalar, so nValues must
/// equal nValueReferences.
unsafe fn references<'a>(vr: *const fmi3ValueReference, nvr: usize, nValues: usize) -> Result<&'a [u32], Rejection> {
    if nValues != nvr {
        return Err(format!("nValues = {nValues}, but the {nvr} variables are scalars (nValues must be {nvr})"));
    }
    input_slice(vr, nvr, "valueReferences[]")
}

/// A get: value references and the output array checked, then `read` on the instance.
unsafe fn get<M: Model, T>(
    instance: fmi3Instance,
    function: Function,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut T,
    nValues: usize,
    read: impl FnOnce(&mut Instance<M>, &[u32], &mut [T]) -> Outcome,
) -> fmi3Status {
    with_instance::<M>(instance, function, |inst| {
        let vrs = references(vr, nvr, nValues)?;
        let out = output_slice(values, nvr, "values[]")?;
        read(inst, vrs, out)
    })
}

/// A set: value references and values checked, then `write` on the instance.
unsafe fn set<M: Model, T>(
    instance: fmi3Instance,
    function: Function,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const T,
    nValues: usize,
    write: impl FnOnce(&mut Instance<M>, &[u32], &[T]) -> Outcome,
) -> fmi3Status {
    with_instance::<M>(instance, function, |inst| {
        let vrs = references(vr, nvr, nValues)?;
        let values = input_slice(values, nvr, "values[]")?;
        write(inst, vrs, values)
    })
}

pub unsafe fn get_float64<M: Model>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    get(instance, Function::Fmi3GetFloat64, vr, nvr, values, nValues, Instance::<M>::get_float64)
}

pub unsafe fn get_int32<M: Model>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    get(instance, Function::Fmi3GetInt32, vr, nvr, values, nValues, Instance::<M>::get_int32)
}

pub unsafe fn get_boolean<M: Model>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    get(instance, Function::Fmi3GetBoolean, vr, nvr, values, nValues, Instance::<M>::get_boolean)
}

pub unsafe fn get_string<M: Model>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3String,
    nValues: usize,
) -> fmi3Status {
    get(instance, Function::Fmi3GetString, vr, nvr, values, nValues, |inst: &mut Instance<M>, vrs, _| {
        inst.get_string(vrs)
    })
}

pub unsafe fn set_float64<M: Model>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    set(instance, Function::Fmi3SetFloat64, vr, nvr, values, nValues, Instance::<M>::set_float64)
}

pub unsafe fn set_int32<M: Model>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    set(instance, Function::Fmi3SetInt32, vr, nvr, values, nValues, Instance::<M>::set_int32)
}

pub unsafe fn set_boolean<M: Model>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    // Read as bytes: a C bool that is neither 0 nor 1 must not become a Rust bool.
    set(
        instance,
        Function::Fmi3SetBoolean,
        vr,
        nvr,
        values as *const u8,
        nValues,
        |inst: &mut Instance<M>, vrs, bytes| {
            let values: Vec<bool> = bytes.iter().map(|&b| b != 0).collect();
            inst.set_boolean(vrs, &values)
        },
    )
}

pub unsafe fn set_string<M: Model>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3String,
    nValues: usize,
) -> fmi3Status {
    set(instance, Function::Fmi3SetString, vr, nvr, values, nValues, |inst: &mut Instance<M>, vrs, _| {
        inst.set_string(vrs)
    })
}

/// The gets and sets of the types no variable has (Float32, the other integers, Binary): the
/// value references are checked (NULL, count) and every one is refused with its real type.
pub unsafe fn refuse_type<M: Model>(
    instance: fmi3Instance,
    function: Function,
    type_name: &str,
    vr: *const fmi3ValueReference,
    nvr: usize,
    nValues: usize,
) -> fmi3Status {
    with_instance::<M>(instance, function, |inst| inst.refuse_type(references(vr, nvr, nValues)?, type_name))
}

pub unsafe fn get_binary<M: Model>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    _valueSizes: *mut usize,
    _values: *mut fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    refuse_type::<M>(instance, Function::Fmi3GetBinary, "Binary", vr, nvr, nValues)
}

pub unsafe fn set_binary<M: Model>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    _valueSizes: *const usize,
    _values: *const fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    refuse_type::<M>(instance, Function::Fmi3SetBinary, "Binary", vr, nvr, nValues)
}

/// fmi3GetOutputDerivatives (FMI 3.0.2 §4.1.2): the `orders[i]`-th derivative of each Float64
/// output, from the model's [`Model::get_output_derivatives`] as fmi2GetRealOutputDerivatives
/// (every variable is a scalar: nValues = nValueReferences).
pub unsafe fn get_output_derivatives<M: Model>(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    orders: *const fmi3Int32,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    with_instance::<M>(instance, Function::Fmi3GetOutputDerivatives, |inst| {
        let vrs = references(valueReferences, nValueReferences, nValues)?;
        let orders = args::derivative_orders(orders, nValueReferences, "orders[]")?;
        let out = output_slice(values, nValues, "values[]")?;
        inst.get_output_derivatives(vrs, &orders, out)
    })
}

/// Functions about what this FMU has none of (Clocks, structural parameters, dependencies,
/// partial derivatives): after the phase check, fmi3Error with `why`.
pub unsafe fn not_provided<M: Model>(instance: fmi3Instance, function: Function, why: &str) -> fmi3Status {
    with_instance::<M>(instance, function, |_| Err(why.to_string()))
}

// ---- FMU states -----------------------------------------------------------------------------

pub unsafe fn get_fmu_state<M: Model>(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    with_instance::<M>(instance, Function::Fmi3GetFMUState, |inst| fmu_state::get(inst, FMUState, "FMUState"))
}

pub unsafe fn set_fmu_state<M: Model>(instance: fmi3Instance, FMUState: fmi3FMUState) -> fmi3Status {
    with_instance::<M>(instance, Function::Fmi3SetFMUState, |inst| fmu_state::set(inst, FMUState, "FMUState"))
}

pub unsafe fn free_fmu_state<M: Model>(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    with_instance::<M>(instance, Function::Fmi3FreeFMUState, |inst| fmu_state::free(inst, FMUState, "FMUState"))
}

pub unsafe fn serialized_fmu_state_size<M: Model>(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    with_instance::<M>(instance, Function::Fmi3SerializedFMUStateSize, |inst| {
        fmu_state::size(inst, FMUState, size, "FMUState")
    })
}

pub unsafe fn serialize_fmu_state<M: Model>(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    with_instance::<M>(instance, Function::Fmi3SerializeFMUState, |inst| {
        fmu_state::serialize(inst, FMUState, serializedState, size, "FMUState", "fmi3SerializedFMUStateSize")
    })
}

pub unsafe fn deserialize_fmu_state<M: Model>(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    with_instance::<M>(instance, Function::Fmi3DeserializeFMUState, |inst| {
        fmu_state::deserialize(inst, serializedState, size, FMUState, "FMUState")
    })
}

// ---- co-simulation --------------------------------------------------------------------------

/// fmi3DoStep's output arguments, checked before the step starts.
struct StepOutputs {
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
}

impl StepOutputs {
    fn check(&self) -> Result<(), Rejection> {
        let missing = [
            (self.event_handling_needed.is_null(), "eventHandlingNeeded"),
            (self.terminate_simulation.is_null(), "terminateSimulation"),
            (self.early_return.is_null(), "earlyReturn"),
            (self.last_successful_time.is_null(), "lastSuccessfulTime"),
        ];
        match missing.iter().find(|(null, _)| *null) {
            Some((_, name)) => Err(format!("{name} is NULL")),
            None => Ok(()),
        }
    }

    unsafe fn write(&self, result: &StepResult) {
        *self.event_handling_needed = result.event_handling_needed;
        *self.terminate_simulation = result.terminate_simulation;
        *self.early_return = result.early_return;
        *self.last_successful_time = result.last_successful_time;
    }
}

pub unsafe fn do_step<M: Model>(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    let outputs = StepOutputs {
        event_handling_needed: eventHandlingNeeded,
        terminate_simulation: terminateSimulation,
        early_return: earlyReturn,
        last_successful_time: lastSuccessfulTime,
    };
    let function = Function::Fmi3DoStep;
    let mut progress = call::<M, Progress>(instance, function, true, |inst| {
        outputs.check()?;
        inst.begin_step(currentCommunicationPoint, communicationStepSize)?;
        inst.continue_step()
    });
    loop {
        match progress {
            Err(status) => return status,
            Ok(Progress::Done(result)) => {
                outputs.write(&result);
                return transition::<M>(instance, function, Status::Ok);
            }
            Ok(Progress::Failed) => return transition::<M>(instance, function, Status::Error),
            Ok(Progress::Discarded) => return transition::<M>(instance, function, Status::Discard),
            Ok(Progress::IntermediateUpdate { time, can_return_early, get_allowed, set_requested }) => {
                let Some(component) = component::<M>(instance) else { return code(Status::Error) };
                let (callback, environment) = (component.intermediate_update, component.environment);
                let (mut requested, mut requested_time) = (false, time);
                if let Some(callback) = callback {
                    // No borrow of the instance is alive here: the importer may call back in.
                    callback(
                        environment,
                        time,
                        set_requested,
                        get_allowed,
                        true,
                        can_return_early,
                        &mut requested,
                        &mut requested_time,
                    );
                }
                progress = call::<M, Progress>(instance, function, false, |inst| {
                    match inst.intermediate_update_returned(requested, requested_time)? {
                        Some(done) => Ok(done),
                        None => inst.continue_step(),
                    }
                });
            }
        }
    }
}

// ---- model exchange --------------------------------------------------------------------------

/// A call that fills `values[n]` through `read` (which checks `n`).
unsafe fn read_vector<M: Model>(
    instance: fmi3Instance,
    function: Function,
    values: *mut fmi3Float64,
    n: usize,
    read: fn(&mut Core<M>, &mut [f64]) -> Result<(), Rejection>,
) -> fmi3Status {
    with_instance::<M>(instance, function, |inst| {
        read(inst.exchange(), output_slice(values, n, "values[]")?).map(|()| Status::Ok)
    })
}

/// A count of the model description (`what` names the argument).
unsafe fn write_count<M: Model>(
    instance: fmi3Instance,
    function: Function,
    out: *mut usize,
    count: usize,
    what: &str,
) -> fmi3Status {
    with_instance::<M>(instance, function, |_| args::write_out(out, what, count).map(|()| Status::Ok))
}

pub unsafe fn enter_continuous_time_mode<M: Model>(instance: fmi3Instance) -> fmi3Status {
    with_instance::<M>(instance, Function::Fmi3EnterContinuousTimeMode, |_| Ok(Status::Ok))
}

pub unsafe fn completed_integrator_step<M: Model>(
    instance: fmi3Instance,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    enterEventMode: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
) -> fmi3Status {
    with_instance::<M>(instance, Function::Fmi3CompletedIntegratorStep, |inst| {
        // Both pointers first: a NULL one leaves the model untouched.
        enterEventMode.as_mut().ok_or("enterEventMode is NULL")?;
        terminateSimulation.as_mut().ok_or("terminateSimulation is NULL")?;
        let enter = inst.exchange().model.completed_integrator_step()?;
        args::write_out(enterEventMode, "enterEventMode", enter)?;
        args::write_out(terminateSimulation, "terminateSimulation", false)?;
        Ok(Status::Ok)
    })
}

pub unsafe fn set_time<M: Model>(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status {
    with_instance::<M>(instance, Function::Fmi3SetTime, |inst| inst.exchange().set_time(time).map(|()| Status::Ok))
}

pub unsafe fn set_continuous_states<M: Model>(instance: fmi3Instance, x: *const fmi3Float64, n: usize) -> fmi3Status {
    with_instance::<M>(instance, Function::Fmi3SetContinuousStates, |inst| {
        inst.exchange().set_continuous_states(input_slice(x, n, "continuousStates[]")?).map(|()| Status::Ok)
    })
}

pub unsafe fn get_continuous_state_derivatives<M: Model>(
    instance: fmi3Instance,
    dx: *mut fmi3Float64,
    n: usize,
) -> fmi3Status {
    read_vector(instance, Function::Fmi3GetContinuousStateDerivatives, dx, n, Core::<M>::derivatives)
}

pub unsafe fn get_event_indicators<M: Model>(instance: fmi3Instance, z: *mut fmi3Float64, n: usize) -> fmi3Status {
    read_vector(instance, Function::Fmi3GetEventIndicators, z, n, Core::<M>::event_indicators)
}

pub unsafe fn get_continuous_states<M: Model>(instance: fmi3Instance, x: *mut fmi3Float64, n: usize) -> fmi3Status {
    read_vector(instance, Function::Fmi3GetContinuousStates, x, n, Core::<M>::continuous_states)
}

pub unsafe fn get_nominals_of_continuous_states<M: Model>(
    instance: fmi3Instance,
    nominals: *mut fmi3Float64,
    n: usize,
) -> fmi3Status {
    read_vector(instance, Function::Fmi3GetNominalsOfContinuousStates, nominals, n, Core::<M>::nominals)
}

pub unsafe fn get_number_of_event_indicators<M: Model>(instance: fmi3Instance, n: *mut usize) -> fmi3Status {
    let count = M::description().event_indicators;
    write_count::<M>(instance, Function::Fmi3GetNumberOfEventIndicators, n, count, "nEventIndicators")
}

pub unsafe fn get_number_of_continuous_states<M: Model>(instance: fmi3Instance, n: *mut usize) -> fmi3Status {
    let count = M::description().continuous_states;
    write_count::<M>(instance, Function::Fmi3GetNumberOfContinuousStates, n, count, "nContinuousStates")
}
