//! Every function that `export_fmu!` exports has the type of the FMI 2.0 standard header
//! (fmi2FunctionTypes.h, as bindgen reads it for the `fmi` crate): a wrong argument type or
//! order fails to compile. The macro is the same for every model, so this holds for the
//! corner's BrakeCorner.fmu as well.

use fmi::fmi2::binding as standard;
// The symbols that `export_fmu!` emitted, with the layer's C types beside them.
use Oscillator::fmi2 as ffi;

macro_rules! same_type {
    ($($name:ident : $ty:ident),* $(,)?) => {
        $( let _: standard::$ty = Some(ffi::$name); )*
    };
}

#[test]
fn exported_functions_have_the_standard_types() {
    same_type!(
        fmi2GetTypesPlatform: fmi2GetTypesPlatformTYPE,
        fmi2GetVersion: fmi2GetVersionTYPE,
        fmi2SetDebugLogging: fmi2SetDebugLoggingTYPE,
        fmi2FreeInstance: fmi2FreeInstanceTYPE,
        fmi2SetupExperiment: fmi2SetupExperimentTYPE,
        fmi2EnterInitializationMode: fmi2EnterInitializationModeTYPE,
        fmi2ExitInitializationMode: fmi2ExitInitializationModeTYPE,
        fmi2Terminate: fmi2TerminateTYPE,
        fmi2Reset: fmi2ResetTYPE,
        fmi2GetReal: fmi2GetRealTYPE,
        fmi2GetInteger: fmi2GetIntegerTYPE,
        fmi2GetBoolean: fmi2GetBooleanTYPE,
        fmi2GetString: fmi2GetStringTYPE,
        fmi2SetReal: fmi2SetRealTYPE,
        fmi2SetInteger: fmi2SetIntegerTYPE,
        fmi2SetBoolean: fmi2SetBooleanTYPE,
        fmi2SetString: fmi2SetStringTYPE,
        fmi2GetFMUstate: fmi2GetFMUstateTYPE,
        fmi2SetFMUstate: fmi2SetFMUstateTYPE,
        fmi2FreeFMUstate: fmi2FreeFMUstateTYPE,
        fmi2SerializedFMUstateSize: fmi2SerializedFMUstateSizeTYPE,
        fmi2SerializeFMUstate: fmi2SerializeFMUstateTYPE,
        fmi2DeSerializeFMUstate: fmi2DeSerializeFMUstateTYPE,
        fmi2GetDirectionalDerivative: fmi2GetDirectionalDerivativeTYPE,
        fmi2SetRealInputDerivatives: fmi2SetRealInputDerivativesTYPE,
        fmi2GetRealOutputDerivatives: fmi2GetRealOutputDerivativesTYPE,
        fmi2DoStep: fmi2DoStepTYPE,
        fmi2CancelStep: fmi2CancelStepTYPE,
        fmi2GetStatus: fmi2GetStatusTYPE,
        fmi2GetRealStatus: fmi2GetRealStatusTYPE,
        fmi2GetIntegerStatus: fmi2GetIntegerStatusTYPE,
        fmi2GetBooleanStatus: fmi2GetBooleanStatusTYPE,
        fmi2GetStringStatus: fmi2GetStringStatusTYPE,
    );
}

#[test]
fn fmi2_instantiate_has_the_standard_type() {
    // But for the callback struct type, whose layout tests/c_types.rs of the layer checks.
    let _: unsafe extern "C" fn(
        standard::fmi2String,
        standard::fmi2Type,
        standard::fmi2String,
        standard::fmi2String,
        *const ffi::fmi2CallbackFunctions,
        standard::fmi2Boolean,
        standard::fmi2Boolean,
    ) -> standard::fmi2Component = ffi::fmi2Instantiate;
}
