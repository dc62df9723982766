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
/// Interfaces: `Fmi2CoSimulation`. The FMI 2.0 Model Exchange and FMI 3.0 faces come with
/// their issues; their functions are named fmi2…/fmi3…, so one library can export an FMI 2.0
/// and an FMI 3.0 set side by side.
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

            $crate::export_fmu!(@fmi2 $model;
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
    // One symbol per line, calling the layer's function `$target` for the model type.
    (@fmi2 $model:ty; $(fn $name:ident($($arg:ident: $ty:ty),* $(,)?) -> $ret:ty = $target:ident;)*) => {
        $(
            #[doc = concat!(stringify!($name), ".")]
            #[no_mangle]
            #[allow(clippy::missing_safety_doc, clippy::too_many_arguments, clippy::unused_unit)]
            pub unsafe extern "C" fn $name($($arg: $ty),*) -> $ret {
                $crate::fmi2::$target::<$model>($($arg),*)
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
