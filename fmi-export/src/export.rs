//! [`export_fmu!`]: the C symbols of a set of interfaces for one model type.

/// Exports the C functions of the listed interfaces for the model type `$model` (a type that
/// implements [`crate::model::Model`]), as unmangled `extern "C"` functions of the invoking
/// crate (a cdylib: one FMU per library), in a module per interface (`fmi2` for
/// `Fmi2CoSimulation`) so that Rust code can call them too. Each calls the layer's generic
/// function of the same name; the crate itself writes no `extern "C"` code.
///
/// ```ignore
/// fmi_export::export_fmu!(crate::Oscillator, [Fmi2CoSimulation]);
/// ```
///
/// Interfaces: `Fmi2CoSimulation` (module `fmi2`: the common and co-simulation functions),
/// `Fmi2ModelExchange` (module `fmi2_me`: the ten model-exchange functions; it comes with
/// `Fmi2CoSimulation`, whose common functions serve both types: fmi2Instantiate picks the phase
/// table by fmuType) and `Fmi3` (module `fmi3`: every function of fmi3Functions.h, Co-Simulation
/// and Model Exchange, the latter served where the model description declares it; Scheduled
/// Execution refused). Function names are per version, so one library exports an FMI 2.0 and an
/// FMI 3.0 set side by side.
#[macro_export]
macro_rules! export_fmu {
    (@Fmi2CoSimulation $model:ty) => {
        /// The FMI 2.0 Co-Simulation functions of this FMU.
        #[allow(non_snake_case)]
        pub mod fmi2 {
            #[allow(unused_imports)]
            use super::*;
            pub use $crate::fmi2::types::*;

            /// fmi2GetTypesPlatform.
            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const ::std::ffi::c_char {
                $crate::fmi2::get_types_platform()
            }

            /// fmi2GetVersion.
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const ::std::ffi::c_char {
                $crate::fmi2::get_version()
            }

            $crate::export_fmu!(@forward fmi2 $model;
            fn fmi2Instantiate(instance_name: fmi2String, fmu_type: fmi2Type, guid: fmi2String, resources: fmi2String,
                functions: *const fmi2CallbackFunctions, visible: fmi2Boolean, logging_on: fmi2Boolean) -> fmi2Component
                = instantiate;
            fn fmi2FreeInstance(c: fmi2Component) -> () = free_instance;
            fn fmi2SetDebugLogging(c: fmi2Component, logging_on: fmi2Boolean, n: usize, categories: *const fmi2String) -> fmi2Status
                = set_debug_logging;
            fn fmi2SetupExperiment(c: fmi2Component, tolerance_defined: fmi2Boolean, tolerance: fmi2Real, start: fmi2Real,
                stop_defined: fmi2Boolean, stop: fmi2Real) -> fmi2Status = setup_experiment;
            fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status = enter_initialization_mode;
            fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status = exit_initialization_mode;
            fn fmi2Terminate(c: fmi2Component) -> fmi2Status = terminate;
            fn fmi2Reset(c: fmi2Component) -> fmi2Status = reset;
            fn fmi2GetReal(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Real) -> fmi2Status = get_real;
            fn fmi2GetInteger(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Integer) -> fmi2Status = get_integer;
            fn fmi2GetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Boolean) -> fmi2Status = get_boolean;
            fn fmi2GetString(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2String) -> fmi2Status = get_string;
            fn fmi2SetReal(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Real) -> fmi2Status = set_real;
            fn fmi2SetInteger(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Integer) -> fmi2Status = set_integer;
            fn fmi2SetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Boolean) -> fmi2Status = set_boolean;
            fn fmi2SetString(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2String) -> fmi2Status = set_string;
            fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status = get_fmu_state;
            fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status = set_fmu_state;
            fn fmi2FreeFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status = free_fmu_state;
            fn fmi2SerializedFMUstateSize(c: fmi2Component, state: fmi2FMUstate, size: *mut usize) -> fmi2Status
                = serialized_fmu_state_size;
            fn fmi2SerializeFMUstate(c: fmi2Component, state: fmi2FMUstate, bytes: *mut fmi2Byte, size: usize) -> fmi2Status
                = serialize_fmu_state;
            fn fmi2DeSerializeFMUstate(c: fmi2Component, bytes: *const fmi2Byte, size: usize, state: *mut fmi2FMUstate) -> fmi2Status
                = deserialize_fmu_state;
            fn fmi2GetDirectionalDerivative(c: fmi2Component, unknown: *const fmi2ValueReference, n_unknown: usize,
                known: *const fmi2ValueReference, n_known: usize, dv_known: *const fmi2Real, dv_unknown: *mut fmi2Real) -> fmi2Status
                = get_directional_derivative;
            fn fmi2SetRealInputDerivatives(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, order: *const fmi2Integer,
                v: *const fmi2Real) -> fmi2Status = set_real_input_derivatives;
            fn fmi2GetRealOutputDerivatives(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, order: *const fmi2Integer,
                v: *mut fmi2Real) -> fmi2Status = get_real_output_derivatives;
            fn fmi2DoStep(c: fmi2Component, point: fmi2Real, h: fmi2Real, no_set_prior: fmi2Boolean) -> fmi2Status = do_step;
            fn fmi2CancelStep(c: fmi2Component) -> fmi2Status = cancel_step;
            fn fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, v: *mut fmi2Status) -> fmi2Status = get_status;
            fn fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, v: *mut fmi2Real) -> fmi2Status = get_real_status;
            fn fmi2GetIntegerStatus(c: fmi2Component, s: fmi2StatusKind, v: *mut fmi2Integer) -> fmi2Status = get_integer_status;
            fn fmi2GetBooleanStatus(c: fmi2Component, s: fmi2StatusKind, v: *mut fmi2Boolean) -> fmi2Status = get_boolean_status;
            fn fmi2GetStringStatus(c: fmi2Component, s: fmi2StatusKind, v: *mut fmi2String) -> fmi2Status = get_string_status;
            );
        }
    };
    (@Fmi3 $model:ty) => {
        /// The FMI 3.0 functions of this FMU (Co-Simulation; the others refuse).
        #[allow(non_snake_case)]
        pub mod fmi3 {
            #[allow(unused_imports)]
            use super::*;
            pub use $crate::fmi3::types::*;
            use $crate::phases::Function as F;

            /// fmi3GetVersion.
            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> *const ::std::ffi::c_char {
                $crate::fmi3::get_version()
            }

            $crate::export_fmu!(@forward fmi3 $model;
            fn fmi3InstantiateCoSimulation(name: fmi3String, token: fmi3String, resources: fmi3String, visible: fmi3Boolean,
                logging_on: fmi3Boolean, event_mode_used: fmi3Boolean, early_return_allowed: fmi3Boolean,
                required: *const fmi3ValueReference, n_required: usize, environment: fmi3InstanceEnvironment,
                log_message: fmi3LogMessageCallback, intermediate_update: fmi3IntermediateUpdateCallback) -> fmi3Instance
                = instantiate_co_simulation;
            fn fmi3InstantiateModelExchange(name: fmi3String, token: fmi3String, resources: fmi3String, visible: fmi3Boolean,
                logging_on: fmi3Boolean, environment: fmi3InstanceEnvironment, log_message: fmi3LogMessageCallback) -> fmi3Instance
                = instantiate_model_exchange;
            fn fmi3InstantiateScheduledExecution(name: fmi3String, token: fmi3String, resources: fmi3String, visible: fmi3Boolean,
                logging_on: fmi3Boolean, environment: fmi3InstanceEnvironment, log_message: fmi3LogMessageCallback,
                clock_update: fmi3ClockUpdateCallback, lock: fmi3LockPreemptionCallback, unlock: fmi3UnlockPreemptionCallback)
                -> fmi3Instance = instantiate_scheduled_execution;
            fn fmi3FreeInstance(instance: fmi3Instance) -> () = free_instance;
            fn fmi3SetDebugLogging(instance: fmi3Instance, logging_on: fmi3Boolean, n: usize, categories: *const fmi3String)
                -> fmi3Status = set_debug_logging;
            fn fmi3EnterInitializationMode(instance: fmi3Instance, tolerance_defined: fmi3Boolean, tolerance: fmi3Float64,
                start: fmi3Float64, stop_defined: fmi3Boolean, stop: fmi3Float64) -> fmi3Status = enter_initialization_mode;
            fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status = exit_initialization_mode;
            fn fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status = enter_event_mode;
            fn fmi3EnterStepMode(instance: fmi3Instance) -> fmi3Status = enter_step_mode;
            fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status = terminate;
            fn fmi3Reset(instance: fmi3Instance) -> fmi3Status = reset;
            fn fmi3UpdateDiscreteStates(instance: fmi3Instance, need_update: *mut fmi3Boolean, terminate: *mut fmi3Boolean,
                nominals_changed: *mut fmi3Boolean, values_changed: *mut fmi3Boolean, next_defined: *mut fmi3Boolean,
                next: *mut fmi3Float64) -> fmi3Status = update_discrete_states;
            fn fmi3GetFloat64(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Float64, n: usize)
                -> fmi3Status = get_float64;
            fn fmi3GetInt32(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Int32, n: usize)
                -> fmi3Status = get_int32;
            fn fmi3GetBoolean(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Boolean, n: usize)
                -> fmi3Status = get_boolean;
            fn fmi3GetString(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3String, n: usize)
                -> fmi3Status = get_string;
            fn fmi3GetBinary(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, sizes: *mut usize,
                v: *mut fmi3Binary, n: usize) -> fmi3Status = get_binary;
            fn fmi3SetFloat64(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Float64, n: usize)
                -> fmi3Status = set_float64;
            fn fmi3SetInt32(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Int32, n: usize)
                -> fmi3Status = set_int32;
            fn fmi3SetBoolean(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Boolean, n: usize)
                -> fmi3Status = set_boolean;
            fn fmi3SetString(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3String, n: usize)
                -> fmi3Status = set_string;
            fn fmi3SetBinary(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, sizes: *const usize,
                v: *const fmi3Binary, n: usize) -> fmi3Status = set_binary;
            fn fmi3GetFMUState(instance: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status = get_fmu_state;
            fn fmi3SetFMUState(instance: fmi3Instance, state: fmi3FMUState) -> fmi3Status = set_fmu_state;
            fn fmi3FreeFMUState(instance: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status = free_fmu_state;
            fn fmi3SerializedFMUStateSize(instance: fmi3Instance, state: fmi3FMUState, size: *mut usize) -> fmi3Status
                = serialized_fmu_state_size;
            fn fmi3SerializeFMUState(instance: fmi3Instance, state: fmi3FMUState, bytes: *mut fmi3Byte, size: usize)
                -> fmi3Status = serialize_fmu_state;
            fn fmi3DeserializeFMUState(instance: fmi3Instance, bytes: *const fmi3Byte, size: usize, state: *mut fmi3FMUState)
                -> fmi3Status = deserialize_fmu_state;
            fn fmi3EnterContinuousTimeMode(instance: fmi3Instance) -> fmi3Status = enter_continuous_time_mode;
            fn fmi3CompletedIntegratorStep(instance: fmi3Instance, no_set_prior: fmi3Boolean, enter_event_mode: *mut fmi3Boolean,
                terminate: *mut fmi3Boolean) -> fmi3Status = completed_integrator_step;
            fn fmi3SetTime(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status = set_time;
            fn fmi3SetContinuousStates(instance: fmi3Instance, x: *const fmi3Float64, n: usize) -> fmi3Status
                = set_continuous_states;
            fn fmi3GetContinuousStateDerivatives(instance: fmi3Instance, dx: *mut fmi3Float64, n: usize) -> fmi3Status
                = get_continuous_state_derivatives;
            fn fmi3GetEventIndicators(instance: fmi3Instance, z: *mut fmi3Float64, n: usize) -> fmi3Status
                = get_event_indicators;
            fn fmi3GetContinuousStates(instance: fmi3Instance, x: *mut fmi3Float64, n: usize) -> fmi3Status
                = get_continuous_states;
            fn fmi3GetNominalsOfContinuousStates(instance: fmi3Instance, nominals: *mut fmi3Float64, n: usize) -> fmi3Status
                = get_nominals_of_continuous_states;
            fn fmi3GetNumberOfEventIndicators(instance: fmi3Instance, n: *mut usize) -> fmi3Status
                = get_number_of_event_indicators;
            fn fmi3GetNumberOfContinuousStates(instance: fmi3Instance, n: *mut usize) -> fmi3Status
                = get_number_of_continuous_states;
            fn fmi3GetOutputDerivatives(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize,
                orders: *const fmi3Int32, v: *mut fmi3Float64, n: usize) -> fmi3Status = get_output_derivatives;
            fn fmi3DoStep(instance: fmi3Instance, point: fmi3Float64, h: fmi3Float64, no_set_prior: fmi3Boolean,
                event_handling_needed: *mut fmi3Boolean, terminate: *mut fmi3Boolean, early_return: *mut fmi3Boolean,
                last_successful_time: *mut fmi3Float64) -> fmi3Status = do_step;
            );

            // The types no variable has: refused with the variable's real type.
            $crate::export_fmu!(@with fmi3 $model;
            fn fmi3GetFloat32(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3Float32, n: usize)
                -> fmi3Status => refuse_type(instance, F::Fmi3GetFloat32, "Float32", vr, nvr, n);
            fn fmi3GetInt8(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3Int8, n: usize)
                -> fmi3Status => refuse_type(instance, F::Fmi3GetInt8, "Int8", vr, nvr, n);
            fn fmi3GetUInt8(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3UInt8, n: usize)
                -> fmi3Status => refuse_type(instance, F::Fmi3GetUInt8, "UInt8", vr, nvr, n);
            fn fmi3GetInt16(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3Int16, n: usize)
                -> fmi3Status => refuse_type(instance, F::Fmi3GetInt16, "Int16", vr, nvr, n);
            fn fmi3GetUInt16(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3UInt16, n: usize)
                -> fmi3Status => refuse_type(instance, F::Fmi3GetUInt16, "UInt16", vr, nvr, n);
            fn fmi3GetUInt32(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3UInt32, n: usize)
                -> fmi3Status => refuse_type(instance, F::Fmi3GetUInt32, "UInt32", vr, nvr, n);
            fn fmi3GetInt64(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3Int64, n: usize)
                -> fmi3Status => refuse_type(instance, F::Fmi3GetInt64, "Int64", vr, nvr, n);
            fn fmi3GetUInt64(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3UInt64, n: usize)
                -> fmi3Status => refuse_type(instance, F::Fmi3GetUInt64, "UInt64", vr, nvr, n);
            fn fmi3SetFloat32(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3Float32, n: usize)
                -> fmi3Status => refuse_type(instance, F::Fmi3SetFloat32, "Float32", vr, nvr, n);
            fn fmi3SetInt8(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3Int8, n: usize)
                -> fmi3Status => refuse_type(instance, F::Fmi3SetInt8, "Int8", vr, nvr, n);
            fn fmi3SetUInt8(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3UInt8, n: usize)
                -> fmi3Status => refuse_type(instance, F::Fmi3SetUInt8, "UInt8", vr, nvr, n);
            fn fmi3SetInt16(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3Int16, n: usize)
                -> fmi3Status => refuse_type(instance, F::Fmi3SetInt16, "Int16", vr, nvr, n);
            fn fmi3SetUInt16(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3UInt16, n: usize)
                -> fmi3Status => refuse_type(instance, F::Fmi3SetUInt16, "UInt16", vr, nvr, n);
            fn fmi3SetUInt32(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3UInt32, n: usize)
                -> fmi3Status => refuse_type(instance, F::Fmi3SetUInt32, "UInt32", vr, nvr, n);
            fn fmi3SetInt64(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3Int64, n: usize)
                -> fmi3Status => refuse_type(instance, F::Fmi3SetInt64, "Int64", vr, nvr, n);
            fn fmi3SetUInt64(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3UInt64, n: usize)
                -> fmi3Status => refuse_type(instance, F::Fmi3SetUInt64, "UInt64", vr, nvr, n);
            );

            // What the FMU has none of: after the phase check, fmi3Error with the reason.
            $crate::export_fmu!(@with fmi3 $model;
            fn fmi3GetClock(instance: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize, _v: *mut fmi3Clock)
                -> fmi3Status => not_provided(instance, F::Fmi3GetClock, NO_CLOCKS);
            fn fmi3SetClock(instance: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize, _v: *const fmi3Clock)
                -> fmi3Status => not_provided(instance, F::Fmi3SetClock, NO_CLOCKS);
            fn fmi3GetIntervalDecimal(instance: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize,
                _intervals: *mut fmi3Float64, _qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status
                => not_provided(instance, F::Fmi3GetIntervalDecimal, NO_CLOCKS);
            fn fmi3GetIntervalFraction(instance: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize,
                _counters: *mut fmi3UInt64, _resolutions: *mut fmi3UInt64, _qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status
                => not_provided(instance, F::Fmi3GetIntervalFraction, NO_CLOCKS);
            fn fmi3GetShiftDecimal(instance: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize, _shifts: *mut fmi3Float64)
                -> fmi3Status => not_provided(instance, F::Fmi3GetShiftDecimal, NO_CLOCKS);
            fn fmi3GetShiftFraction(instance: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize,
                _counters: *mut fmi3UInt64, _resolutions: *mut fmi3UInt64) -> fmi3Status
                => not_provided(instance, F::Fmi3GetShiftFraction, NO_CLOCKS);
            fn fmi3SetIntervalDecimal(instance: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize,
                _intervals: *const fmi3Float64) -> fmi3Status => not_provided(instance, F::Fmi3SetIntervalDecimal, NO_CLOCKS);
            fn fmi3SetIntervalFraction(instance: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize,
                _counters: *const fmi3UInt64, _resolutions: *const fmi3UInt64) -> fmi3Status
                => not_provided(instance, F::Fmi3SetIntervalFraction, NO_CLOCKS);
            fn fmi3SetShiftDecimal(instance: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize,
                _shifts: *const fmi3Float64) -> fmi3Status => not_provided(instance, F::Fmi3SetShiftDecimal, NO_CLOCKS);
            fn fmi3SetShiftFraction(instance: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize,
                _counters: *const fmi3UInt64, _resolutions: *const fmi3UInt64) -> fmi3Status
                => not_provided(instance, F::Fmi3SetShiftFraction, NO_CLOCKS);
            fn fmi3EvaluateDiscreteStates(instance: fmi3Instance) -> fmi3Status
                => not_provided(instance, F::Fmi3EvaluateDiscreteStates, "not provided (providesEvaluateDiscreteStates = false)");
            fn fmi3EnterConfigurationMode(instance: fmi3Instance) -> fmi3Status
                => not_provided(instance, F::Fmi3EnterConfigurationMode, "the FMU has no structural parameters");
            fn fmi3ExitConfigurationMode(instance: fmi3Instance) -> fmi3Status
                => not_provided(instance, F::Fmi3ExitConfigurationMode, "the FMU has no structural parameters");
            fn fmi3GetNumberOfVariableDependencies(instance: fmi3Instance, _vr: fmi3ValueReference, _n: *mut usize)
                -> fmi3Status => not_provided(instance, F::Fmi3GetNumberOfVariableDependencies, NO_DEPENDENCIES);
            fn fmi3GetVariableDependencies(instance: fmi3Instance, _dependent: fmi3ValueReference,
                _element_indices_of_dependent: *mut usize, _independents: *mut fmi3ValueReference,
                _element_indices_of_independents: *mut usize, _kinds: *mut fmi3DependencyKind, _n: usize) -> fmi3Status
                => not_provided(instance, F::Fmi3GetVariableDependencies, NO_DEPENDENCIES);
            fn fmi3GetDirectionalDerivative(instance: fmi3Instance, _unknowns: *const fmi3ValueReference, _n_unknowns: usize,
                _knowns: *const fmi3ValueReference, _n_knowns: usize, _seed: *const fmi3Float64, _n_seed: usize,
                _sensitivity: *mut fmi3Float64, _n_sensitivity: usize) -> fmi3Status
                => not_provided(instance, F::Fmi3GetDirectionalDerivative, "not provided (providesDirectionalDerivatives = false)");
            fn fmi3GetAdjointDerivative(instance: fmi3Instance, _unknowns: *const fmi3ValueReference, _n_unknowns: usize,
                _knowns: *const fmi3ValueReference, _n_knowns: usize, _seed: *const fmi3Float64, _n_seed: usize,
                _sensitivity: *mut fmi3Float64, _n_sensitivity: usize) -> fmi3Status
                => not_provided(instance, F::Fmi3GetAdjointDerivative, "not provided (providesAdjointDerivatives = false)");
            // Scheduled Execution: the phase check refuses it.
            fn fmi3ActivateModelPartition(instance: fmi3Instance, _clock: fmi3ValueReference, _time: fmi3Float64) -> fmi3Status
                => not_provided(instance, F::Fmi3ActivateModelPartition, NOT_CS);
            );

            const NO_CLOCKS: &str = "the FMU has no Clocks";
            const NO_DEPENDENCIES: &str = "not provided (the ModelStructure lists no dependencies)";
            const NOT_CS: &str = "a Scheduled Execution function; this FMU implements Co-Simulation and Model Exchange";
        }
    };
    (@Fmi2ModelExchange $model:ty) => {
        /// The FMI 2.0 Model Exchange functions of this FMU (the common ones are in `fmi2`).
        #[allow(non_snake_case)]
        pub mod fmi2_me {
            #[allow(unused_imports)]
            use super::*;
            use $crate::fmi2::types::*;

            $crate::export_fmu!(@forward fmi2 $model;
            fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status = set_time;
            fn fmi2SetContinuousStates(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status
                = set_continuous_states;
            fn fmi2GetDerivatives(c: fmi2Component, derivatives: *mut fmi2Real, nx: usize) -> fmi2Status = get_derivatives;
            fn fmi2GetEventIndicators(c: fmi2Component, indicators: *mut fmi2Real, ni: usize) -> fmi2Status
                = get_event_indicators;
            fn fmi2GetContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status = get_continuous_states;
            fn fmi2GetNominalsOfContinuousStates(c: fmi2Component, x_nominal: *mut fmi2Real, nx: usize) -> fmi2Status
                = get_nominals_of_continuous_states;
            fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status = enter_event_mode;
            fn fmi2NewDiscreteStates(c: fmi2Component, event_info: *mut fmi2EventInfo) -> fmi2Status = new_discrete_states;
            fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status = enter_continuous_time_mode;
            fn fmi2CompletedIntegratorStep(c: fmi2Component, no_set_prior: fmi2Boolean, enter_event_mode: *mut fmi2Boolean,
                terminate: *mut fmi2Boolean) -> fmi2Status = completed_integrator_step;
            );
        }
    };
    // One symbol per line, calling the layer's function `$target` in `$module` for the model
    // type with the same arguments.
    (@forward $module:ident $model:ty; $(fn $name:ident($($arg:ident: $ty:ty),* $(,)?) -> $ret:ty = $target:ident;)*) => {
        $(
            #[doc = concat!(stringify!($name), ".")]
            #[no_mangle]
            #[allow(clippy::missing_safety_doc, clippy::too_many_arguments, clippy::unused_unit)]
            pub unsafe extern "C" fn $name($($arg: $ty),*) -> $ret {
                $crate::$module::$target::<$model>($($arg),*)
            }
        )*
    };
    // One symbol per line, calling `$target` in `$module` with the arguments given.
    (@with $module:ident $model:ty; $(fn $name:ident($($arg:ident: $ty:ty),* $(,)?) -> $ret:ty => $target:ident($($e:expr),* $(,)?);)*) => {
        $(
            #[doc = concat!(stringify!($name), ".")]
            #[no_mangle]
            #[allow(clippy::missing_safety_doc, clippy::too_many_arguments)]
            pub unsafe extern "C" fn $name($($arg: $ty),*) -> $ret {
                $crate::$module::$target::<$model>($($e),*)
            }
        )*
    };
    (@$other:ident $model:ty) => {
        compile_error!(concat!("export_fmu!: the layer does not export ", stringify!($other), " yet"));
    };
    ($model:ty, [$($interface:ident),+ $(,)?]) => {
        $( $crate::export_fmu!(@$interface $model); )+
    };
}
