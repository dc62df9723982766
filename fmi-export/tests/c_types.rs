//! The layer's C types against the standard headers (fmi2/fmi3 *FunctionTypes.h and
//! *PlatformTypes.h, as bindgen reads them for the `fmi` crate): a type that differs fails to
//! compile, a struct whose layout differs fails the test.

use fmi::fmi2::binding as standard2;
use fmi::fmi3::binding as standard3;
use fmi_export::fmi2::types as ours2;
use fmi_export::fmi3::types as ours3;

/// Compiles only where both names denote the same type.
macro_rules! same_types {
    ($standard:ident, $ours:ident: $($name:ident),* $(,)?) => {
        $( let _: fn($standard::$name) -> $ours::$name = |value| value; )*
    };
}

#[test]
fn fmi2_types_are_the_headers_types() {
    same_types!(standard2, ours2: fmi2Component, fmi2ComponentEnvironment, fmi2FMUstate, fmi2ValueReference,
        fmi2Real, fmi2Integer, fmi2Boolean, fmi2String, fmi2Byte, fmi2Status, fmi2Type, fmi2StatusKind);
    assert_eq!(ours2::FMI2_CO_SIMULATION, standard2::fmi2Type_fmi2CoSimulation);
    assert_eq!(ours2::FMI2_MODEL_EXCHANGE, standard2::fmi2Type_fmi2ModelExchange);
}

#[test]
fn fmi3_types_are_the_headers_types() {
    same_types!(standard3, ours3: fmi3Instance, fmi3InstanceEnvironment, fmi3FMUState, fmi3ValueReference,
        fmi3Float32, fmi3Float64, fmi3Int8, fmi3UInt8, fmi3Int16, fmi3UInt16, fmi3Int32, fmi3UInt32, fmi3Int64,
        fmi3UInt64, fmi3Boolean, fmi3Char, fmi3String, fmi3Byte, fmi3Binary, fmi3Clock, fmi3Status,
        fmi3DependencyKind, fmi3IntervalQualifier, fmi3LogMessageCallback, fmi3ClockUpdateCallback,
        fmi3IntermediateUpdateCallback, fmi3LockPreemptionCallback, fmi3UnlockPreemptionCallback);
    let statuses = [ours3::fmi3OK, ours3::fmi3Warning, ours3::fmi3Discard, ours3::fmi3Error, ours3::fmi3Fatal];
    let standard = [
        standard3::fmi3Status_fmi3OK,
        standard3::fmi3Status_fmi3Warning,
        standard3::fmi3Status_fmi3Discard,
        standard3::fmi3Status_fmi3Error,
        standard3::fmi3Status_fmi3Fatal,
    ];
    assert_eq!(statuses, standard);
}

#[test]
fn the_callback_struct_of_fmi2_instantiate_has_the_standard_layout() {
    use ours2::fmi2CallbackFunctions as Ours;
    use standard2::fmi2CallbackFunctions as Theirs;
    use std::mem::{align_of, offset_of, size_of};
    assert_eq!((size_of::<Ours>(), align_of::<Ours>()), (size_of::<Theirs>(), align_of::<Theirs>()));
    assert_eq!(offset_of!(Ours, logger), offset_of!(Theirs, logger));
    assert_eq!(offset_of!(Ours, allocateMemory), offset_of!(Theirs, allocateMemory));
    assert_eq!(offset_of!(Ours, freeMemory), offset_of!(Theirs, freeMemory));
    assert_eq!(offset_of!(Ours, stepFinished), offset_of!(Theirs, stepFinished));
    assert_eq!(offset_of!(Ours, componentEnvironment), offset_of!(Theirs, componentEnvironment));
}
