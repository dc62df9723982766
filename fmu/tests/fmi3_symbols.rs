//! The FMI 3.0 symbols of BrakeCorner driven from a Rust harness, the importer no library
//! provides: the intermediate-update callback (what it may and may not call inside, the early
//! return it asks for), every function in every reachable phase against the FMI 3.0 CS table,
//! NULL and foreign pointers, garbage FMU states, refused instantiations, a failed step. Every
//! bad call returns fmi3Error with a logged reason and never crashes.

use std::cell::{Cell, RefCell};
use std::ffi::{c_char, CStr};
use std::ptr::{null, null_mut};

use fmi_export::phases::{table, Function, Interface, Phase, TransitionContext};
use fmi_export::status::Status;
use BrakeCorner::fmi3::*;

#[path = "common/fmi3_importer.rs"]
mod fmi3_importer;
use fmi3_importer::{do_step, instantiate, log_message, phase, token, Importer};

const H: f64 = 1.0 / 2048.0;
const T: u32 = 100; // output `T`, Float64
const P_R: u32 = 0; // input `p_r`, Float64
const CONTACT: u32 = 107; // output `contact`, Int32
const STUCK: u32 = 112; // output `stuck`, Boolean
const INERTIA_RATIO: u32 = 46; // parameter `inertia_ratio`
const F_PAD: u32 = 48; // parameter `f_pad`
const TIME: u32 = fmi_export::fmi3::TIME_VR; // the independent variable `time`

/// An instance in `phase` (event_mode_used for Event Mode).
fn in_phase(importer: &Importer, target: Phase) -> fmi3Instance {
    let instance = instantiate(importer, target == Phase::EventMode, false, false);
    assert!(!instance.is_null());
    unsafe {
        if target == Phase::Instantiated {
            return instance;
        }
        assert_eq!(fmi3EnterInitializationMode(instance, false, 0.0, 0.0, true, 21.0), fmi3OK);
        if target == Phase::InitializationMode {
            return instance;
        }
        assert_eq!(fmi3ExitInitializationMode(instance), fmi3OK);
        if target == Phase::Terminated {
            assert_eq!(fmi3Terminate(instance), fmi3OK);
        }
    }
    assert_eq!(phase(instance), target);
    instance
}

/// Scratch arguments of the right shapes: valid pointers, one valid value reference.
struct Scratch {
    real: [f64; 4],
    int: [i32; 4],
    boolean: [bool; 4],
    bytes: [u8; 16],
    sizes: [usize; 4],
    pointers: [*const c_char; 4],
    state: fmi3FMUState,
    flags: [bool; 6],
}

impl Scratch {
    fn new() -> Scratch {
        Scratch {
            real: [1.5e5, 0.0, 0.0, 0.0],
            int: [0; 4],
            boolean: [false; 4],
            bytes: [0; 16],
            sizes: [0; 4],
            pointers: [c"x".as_ptr(); 4],
            state: null_mut(),
            flags: [false; 6],
        }
    }
}

/// Calls `function` on `instance` with plausible arguments (a Float64 input, a state slot…).
fn invoke(function: Function, i: fmi3Instance, s: &mut Scratch) -> fmi3Status {
    use Function as F;
    let (vr_real, vr_int, vr_bool) = ([P_R], [CONTACT], [STUCK]);
    let (r, n) = (vr_real.as_ptr(), 1);
    let [a, b, c, d, e, f] = &mut s.flags;
    unsafe {
        match function {
            F::Fmi3SetDebugLogging => fmi3SetDebugLogging(i, true, 0, null()),
            F::Fmi3EnterInitializationMode => fmi3EnterInitializationMode(i, false, 0.0, 0.0, true, 21.0),
            F::Fmi3ExitInitializationMode => fmi3ExitInitializationMode(i),
            F::Fmi3EnterEventMode => fmi3EnterEventMode(i),
            F::Fmi3Terminate => fmi3Terminate(i),
            F::Fmi3Reset => fmi3Reset(i),
            F::Fmi3GetFloat32 => fmi3GetFloat32(i, r, n, s.real.as_mut_ptr() as *mut f32, n),
            F::Fmi3GetFloat64 => fmi3GetFloat64(i, r, n, s.real.as_mut_ptr(), n),
            F::Fmi3GetInt8 => fmi3GetInt8(i, r, n, s.bytes.as_mut_ptr() as *mut i8, n),
            F::Fmi3GetUInt8 => fmi3GetUInt8(i, r, n, s.bytes.as_mut_ptr(), n),
            F::Fmi3GetInt16 => fmi3GetInt16(i, r, n, s.int.as_mut_ptr() as *mut i16, n),
            F::Fmi3GetUInt16 => fmi3GetUInt16(i, r, n, s.int.as_mut_ptr() as *mut u16, n),
            F::Fmi3GetInt32 => fmi3GetInt32(i, vr_int.as_ptr(), n, s.int.as_mut_ptr(), n),
            F::Fmi3GetUInt32 => fmi3GetUInt32(i, r, n, s.int.as_mut_ptr() as *mut u32, n),
            F::Fmi3GetInt64 => fmi3GetInt64(i, r, n, s.real.as_mut_ptr() as *mut i64, n),
            F::Fmi3GetUInt64 => fmi3GetUInt64(i, r, n, s.real.as_mut_ptr() as *mut u64, n),
            F::Fmi3GetBoolean => fmi3GetBoolean(i, vr_bool.as_ptr(), n, s.boolean.as_mut_ptr(), n),
            F::Fmi3GetString => fmi3GetString(i, r, n, s.pointers.as_mut_ptr(), n),
            F::Fmi3GetBinary => fmi3GetBinary(i, r, n, s.sizes.as_mut_ptr(), s.pointers.as_mut_ptr() as *mut _, n),
            F::Fmi3GetClock => fmi3GetClock(i, r, n, s.boolean.as_mut_ptr()),
            F::Fmi3SetFloat32 => fmi3SetFloat32(i, r, n, s.real.as_ptr() as *const f32, n),
            F::Fmi3SetFloat64 => fmi3SetFloat64(i, r, n, s.real.as_ptr(), n),
            F::Fmi3SetInt8 => fmi3SetInt8(i, r, n, s.bytes.as_ptr() as *const i8, n),
            F::Fmi3SetUInt8 => fmi3SetUInt8(i, r, n, s.bytes.as_ptr(), n),
            F::Fmi3SetInt16 => fmi3SetInt16(i, r, n, s.int.as_ptr() as *const i16, n),
            F::Fmi3SetUInt16 => fmi3SetUInt16(i, r, n, s.int.as_ptr() as *const u16, n),
            F::Fmi3SetInt32 => fmi3SetInt32(i, vr_int.as_ptr(), n, s.int.as_ptr(), n),
            F::Fmi3SetUInt32 => fmi3SetUInt32(i, r, n, s.int.as_ptr() as *const u32, n),
            F::Fmi3SetInt64 => fmi3SetInt64(i, r, n, s.real.as_ptr() as *const i64, n),
            F::Fmi3SetUInt64 => fmi3SetUInt64(i, r, n, s.real.as_ptr() as *const u64, n),
            F::Fmi3SetBoolean => fmi3SetBoolean(i, vr_bool.as_ptr(), n, s.boolean.as_ptr(), n),
            F::Fmi3SetString => fmi3SetString(i, r, n, s.pointers.as_ptr(), n),
            F::Fmi3SetBinary => fmi3SetBinary(i, r, n, s.sizes.as_ptr(), s.pointers.as_ptr() as *const _, n),
            F::Fmi3SetClock => fmi3SetClock(i, r, n, s.boolean.as_ptr()),
            F::Fmi3GetNumberOfVariableDependencies => fmi3GetNumberOfVariableDependencies(i, T, s.sizes.as_mut_ptr()),
            F::Fmi3GetVariableDependencies => fmi3GetVariableDependencies(
                i,
                T,
                s.sizes.as_mut_ptr(),
                s.int.as_mut_ptr() as *mut u32,
                s.sizes.as_mut_ptr(),
                s.int.as_mut_ptr() as *mut fmi3DependencyKind,
                0,
            ),
            F::Fmi3GetFMUState => fmi3GetFMUState(i, &mut s.state),
            F::Fmi3SetFMUState => fmi3SetFMUState(i, s.state),
            F::Fmi3FreeFMUState => fmi3FreeFMUState(i, &mut s.state),
            F::Fmi3SerializedFMUStateSize => fmi3SerializedFMUStateSize(i, s.state, s.sizes.as_mut_ptr()),
            F::Fmi3SerializeFMUState => fmi3SerializeFMUState(i, s.state, s.bytes.as_mut_ptr(), s.bytes.len()),
            F::Fmi3DeserializeFMUState => fmi3DeserializeFMUState(i, s.bytes.as_ptr(), s.bytes.len(), &mut s.state),
            F::Fmi3GetDirectionalDerivative | F::Fmi3GetAdjointDerivative => {
                let g = if function == F::Fmi3GetDirectionalDerivative {
                    fmi3GetDirectionalDerivative
                } else {
                    fmi3GetAdjointDerivative
                };
                let (seed, mut out) = ([1.0], [0.0]);
                g(i, [T].as_ptr(), 1, r, 1, seed.as_ptr(), 1, out.as_mut_ptr(), 1)
            }
            F::Fmi3EnterConfigurationMode => fmi3EnterConfigurationMode(i),
            F::Fmi3ExitConfigurationMode => fmi3ExitConfigurationMode(i),
            F::Fmi3GetIntervalDecimal => {
                fmi3GetIntervalDecimal(i, r, n, s.real.as_mut_ptr(), s.int.as_mut_ptr() as *mut _)
            }
            F::Fmi3GetIntervalFraction => {
                let (counters, resolutions) = (s.real.as_mut_ptr() as *mut u64, s.sizes.as_mut_ptr() as *mut u64);
                fmi3GetIntervalFraction(i, r, n, counters, resolutions, s.int.as_mut_ptr() as *mut _)
            }
            F::Fmi3GetShiftDecimal => fmi3GetShiftDecimal(i, r, n, s.real.as_mut_ptr()),
            F::Fmi3GetShiftFraction => {
                fmi3GetShiftFraction(i, r, n, s.real.as_mut_ptr() as *mut u64, s.sizes.as_mut_ptr() as *mut u64)
            }
            F::Fmi3SetIntervalDecimal => fmi3SetIntervalDecimal(i, r, n, s.real.as_ptr()),
            F::Fmi3SetIntervalFraction => {
                fmi3SetIntervalFraction(i, r, n, s.real.as_ptr() as *const u64, s.sizes.as_ptr() as *const u64)
            }
            F::Fmi3SetShiftDecimal => fmi3SetShiftDecimal(i, r, n, s.real.as_ptr()),
            F::Fmi3SetShiftFraction => {
                fmi3SetShiftFraction(i, r, n, s.real.as_ptr() as *const u64, s.sizes.as_ptr() as *const u64)
            }
            F::Fmi3EvaluateDiscreteStates => fmi3EvaluateDiscreteStates(i),
            F::Fmi3UpdateDiscreteStates => {
                let mut next = 0.0;
                fmi3UpdateDiscreteStates(i, a, b, c, d, e, &mut next)
            }
            F::Fmi3EnterContinuousTimeMode => fmi3EnterContinuousTimeMode(i),
            F::Fmi3CompletedIntegratorStep => fmi3CompletedIntegratorStep(i, false, a, b),
            F::Fmi3SetTime => fmi3SetTime(i, 0.0),
            F::Fmi3SetContinuousStates => fmi3SetContinuousStates(i, s.real.as_ptr(), 4),
            F::Fmi3GetContinuousStateDerivatives => fmi3GetContinuousStateDerivatives(i, s.real.as_mut_ptr(), 4),
            F::Fmi3GetEventIndicators => fmi3GetEventIndicators(i, s.real.as_mut_ptr(), 4),
            F::Fmi3GetContinuousStates => fmi3GetContinuousStates(i, s.real.as_mut_ptr(), 4),
            F::Fmi3GetNominalsOfContinuousStates => fmi3GetNominalsOfContinuousStates(i, s.real.as_mut_ptr(), 4),
            F::Fmi3GetNumberOfEventIndicators => fmi3GetNumberOfEventIndicators(i, s.sizes.as_mut_ptr()),
            F::Fmi3GetNumberOfContinuousStates => fmi3GetNumberOfContinuousStates(i, s.sizes.as_mut_ptr()),
            F::Fmi3EnterStepMode => fmi3EnterStepMode(i),
            F::Fmi3GetOutputDerivatives => {
                fmi3GetOutputDerivatives(i, [T].as_ptr(), 1, [1].as_ptr(), s.real.as_mut_ptr(), 1)
            }
            F::Fmi3DoStep => {
                let mut last = 0.0;
                fmi3DoStep(i, 0.0, H, false, a, b, f, &mut last)
            }
            F::Fmi3ActivateModelPartition => fmi3ActivateModelPartition(i, 0, 0.0),
            other => panic!("{other} is not called through an instance here"),
        }
    }
}

/// The fmi3 functions that take an instance (not the instantiation functions, fmi3GetVersion
/// or fmi3FreeInstance).
fn instance_functions() -> impl Iterator<Item = Function> {
    Function::ALL.iter().copied().filter(|f| {
        f.is_fmi3()
            && !matches!(
                f,
                Function::Fmi3GetVersion
                    | Function::Fmi3FreeInstance
                    | Function::Fmi3InstantiateCoSimulation
                    | Function::Fmi3InstantiateModelExchange
                    | Function::Fmi3InstantiateScheduledExecution
            )
    })
}

/// Calls every function in every phase of `phases` on a fresh instance (`in_phase`) and holds
/// the outcome to `interface`'s table: refused where it does not allow the call (logged, no
/// effect), else served with the table's transition or refused with a logged reason.
fn follows_the_table(interface: Interface, phases: &[Phase], in_phase: fn(&Importer, Phase) -> fmi3Instance) -> usize {
    let machine = table(interface);
    let mut served = 0;
    for &start in phases {
        for function in instance_functions() {
            let importer = Importer::default();
            let instance = in_phase(&importer, start);
            let status = invoke(function, instance, &mut Scratch::new());
            let after = phase(instance);
            let what = format!("{function} in {start:?} ({interface})");
            if !machine.allowed(function, start) {
                assert_eq!(status, fmi3Error, "{what}");
                assert_eq!(after, start, "{what}: a refused call changes nothing");
                assert!(importer.logged("illegal call sequence"), "{what}: the reason is logged");
            } else if status == fmi3OK {
                served += 1;
                let context =
                    TransitionContext { event_mode_used: start == Phase::EventMode, restored_phase: Some(start) };
                assert_eq!(after, machine.after(function, start, Status::Ok, &context), "{what}");
            } else {
                assert_eq!(status, fmi3Error, "{what}: a call is served or refused");
                assert_eq!(after, start, "{what}: a refused call changes nothing");
                assert!(importer.errors() > 0, "{what}: the reason is logged");
            }
            unsafe { fmi3FreeInstance(instance) };
        }
    }
    served
}

#[test]
fn every_function_in_every_reachable_phase_follows_the_fmi3_co_simulation_table() {
    let phases = [Phase::Instantiated, Phase::InitializationMode, Phase::EventMode, Phase::StepMode, Phase::Terminated];
    let served = follows_the_table(Interface::Fmi3CoSimulation, &phases, in_phase);
    assert!(served > 40, "{served} calls served");
}

/// A Model Exchange instance in `target`.
fn in_model_exchange_phase(importer: &Importer, target: Phase) -> fmi3Instance {
    let instance = unsafe {
        fmi3InstantiateModelExchange(
            c"harness".as_ptr(),
            token().as_ptr(),
            null(),
            false,
            false,
            importer.environment(),
            Some(log_message),
        )
    };
    assert!(!instance.is_null());
    unsafe {
        if target != Phase::Instantiated {
            assert_eq!(fmi3EnterInitializationMode(instance, false, 0.0, 0.0, true, 21.0), fmi3OK);
        }
        if !matches!(target, Phase::Instantiated | Phase::InitializationMode) {
            assert_eq!(fmi3ExitInitializationMode(instance), fmi3OK);
        }
        match target {
            Phase::ContinuousTimeMode => assert_eq!(fmi3EnterContinuousTimeMode(instance), fmi3OK),
            Phase::Terminated => assert_eq!(fmi3Terminate(instance), fmi3OK),
            _ => {}
        }
    }
    assert_eq!(phase(instance), target);
    instance
}

#[test]
fn every_function_in_every_reachable_phase_follows_the_fmi3_model_exchange_table() {
    let phases = [
        Phase::Instantiated,
        Phase::InitializationMode,
        Phase::EventMode,
        Phase::ContinuousTimeMode,
        Phase::Terminated,
    ];
    let served = follows_the_table(Interface::Fmi3ModelExchange, &phases, in_model_exchange_phase);
    assert!(served > 40, "{served} calls served");
}

#[test]
fn the_callback_sees_every_event_cannot_misuse_the_instance_and_ends_the_step_where_it_asks() {
    let importer = Importer::default();
    let instance = instantiate(&importer, false, true, true);
    let refused = RefCell::new(Vec::new());
    let asked = Cell::new(None);
    let refused_ref = &refused as *const RefCell<Vec<(Function, fmi3Status)>>;
    let asked_ref = &asked as *const Cell<Option<f64>>;
    *importer.on_event.borrow_mut() = Some(Box::new(move |i, time, can_return_early, _| {
        assert!(can_return_early);
        let (refused, asked) = unsafe { (&*refused_ref, &*asked_ref) };
        if refused.borrow().is_empty() {
            // Nothing may be called in Intermediate Update Mode: no variable is listed in
            // requiredIntermediateVariables, and the lifetime functions are not allowed.
            for function in instance_functions() {
                let status = invoke(function, i, &mut Scratch::new());
                refused.borrow_mut().push((function, status));
            }
            unsafe { fmi3FreeInstance(i) };
            assert_eq!(phase(i), Phase::IntermediateUpdateMode, "still alive and in Intermediate Update Mode");
            return None;
        }
        // At the second event: return a little later than the event.
        asked.get().is_none().then(|| {
            asked.set(Some(time + H / 8.0));
            time + H / 8.0
        })
    }));
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(instance, false, 0.0, 0.0, true, 21.0), fmi3OK);
        assert_eq!(fmi3ExitInitializationMode(instance), fmi3OK);
    }
    let mut t = 0.0;
    let last = loop {
        let (status, needed, early, last) = do_step(instance, t, 0.25);
        assert_eq!((status, needed), (fmi3OK, false));
        if early {
            break last;
        }
        t = last;
    };
    assert!(refused.borrow().iter().all(|(_, status)| *status == fmi3Error), "{:?}", refused.borrow());
    assert!(importer.logged("IntermediateUpdateMode"));
    let events = importer.events.borrow().clone();
    assert_eq!(events.len(), 2, "{events:?}");
    assert_eq!(Some(last), asked.get(), "the step returned where the callback asked");
    assert_eq!(phase(instance), Phase::StepMode);
    // The step goes on from there.
    let (status, _, _, next) = do_step(instance, last, 0.25);
    assert!(status == fmi3OK && next > last);
    unsafe { fmi3FreeInstance(instance) };
}

#[test]
fn a_null_or_foreign_instance_is_refused_by_every_function() {
    let mut foreign = Box::new([0u64; 64]);
    // An FMI 2.0 component of the same library is not an FMI 3.0 instance either.
    let importer = Importer::default();
    let fmi2 = {
        let functions = BrakeCorner::fmi2::fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: null_mut(),
        };
        let name = c"fmi2";
        unsafe { BrakeCorner::fmi2::fmi2Instantiate(name.as_ptr(), 1, token().as_ptr(), null(), &functions, 0, 0) }
    };
    assert!(!fmi2.is_null());
    for instance in [null_mut(), foreign.as_mut_ptr() as fmi3Instance, fmi2] {
        for function in instance_functions() {
            assert_eq!(invoke(function, instance, &mut Scratch::new()), fmi3Error, "{function}");
        }
        unsafe { fmi3FreeInstance(instance) };
    }
    unsafe { BrakeCorner::fmi2::fmi2FreeInstance(fmi2) };
    assert_eq!(importer.errors(), 0);
}

/// One call of a case table.
type Call<'a> = dyn Fn() -> fmi3Status + 'a;

#[test]
fn null_arguments_are_refused_with_the_reason() {
    let importer = Importer::default();
    let instance = in_phase(&importer, Phase::StepMode);
    let vr = [T];
    let cases: Vec<(&str, Box<Call<'_>>)> = vec![
        (
            "valueReferences[] is NULL",
            Box::new(|| unsafe { fmi3GetFloat64(instance, null(), 1, [0.0].as_mut_ptr(), 1) }),
        ),
        ("values[] is NULL", Box::new(|| unsafe { fmi3GetFloat64(instance, vr.as_ptr(), 1, null_mut(), 1) })),
        ("nValues", Box::new(|| unsafe { fmi3GetFloat64(instance, vr.as_ptr(), 1, [0.0; 2].as_mut_ptr(), 2) })),
        ("values[] is NULL", Box::new(|| unsafe { fmi3SetFloat64(instance, [P_R].as_ptr(), 1, null(), 1) })),
        (
            "eventHandlingNeeded is NULL",
            Box::new(|| unsafe {
                let (mut b, mut t) = ([false; 2], 0.0);
                fmi3DoStep(instance, 0.0, H, false, null_mut(), &mut b[0], &mut b[1], &mut t)
            }),
        ),
        (
            "lastSuccessfulTime is NULL",
            Box::new(|| unsafe {
                let mut b = [false; 3];
                let p = b.as_mut_ptr();
                fmi3DoStep(instance, 0.0, H, false, p, p.add(1), p.add(2), null_mut())
            }),
        ),
        ("FMUState is NULL", Box::new(|| unsafe { fmi3GetFMUState(instance, null_mut()) })),
        ("FMUState is NULL", Box::new(|| unsafe { fmi3SetFMUState(instance, null_mut()) })),
        (
            "size is NULL",
            Box::new(|| unsafe {
                let mut state = null_mut();
                assert_eq!(fmi3GetFMUState(instance, &mut state), fmi3OK);
                fmi3SerializedFMUStateSize(instance, state, null_mut())
            }),
        ),
        (
            "serializedState is NULL",
            Box::new(|| unsafe { fmi3DeserializeFMUState(instance, null(), 10, &mut null_mut()) }),
        ),
        ("categories[] is NULL", Box::new(|| unsafe { fmi3SetDebugLogging(instance, true, 2, null()) })),
        ("values[] is NULL", Box::new(|| unsafe { fmi3GetBoolean(instance, [STUCK].as_ptr(), 1, null_mut(), 1) })),
    ];
    for (needle, call) in cases {
        importer.log.borrow_mut().clear();
        assert_eq!(call(), fmi3Error, "{needle}");
        assert!(importer.logged(needle), "{needle}: {:?}", importer.log.borrow());
        assert_eq!(phase(instance), Phase::StepMode);
    }
    unsafe { fmi3FreeInstance(instance) };
}

#[test]
fn bad_model_exchange_arguments_are_refused_with_the_reason_and_change_nothing() {
    let importer = Importer::default();
    let instance = in_model_exchange_phase(&importer, Phase::ContinuousTimeMode);
    let mut x = [0.0; 6];
    unsafe { assert_eq!(fmi3GetContinuousStates(instance, x.as_mut_ptr(), 4), fmi3OK) };
    let before = x;
    let cases: Vec<(&str, Box<Call<'_>>)> = vec![
        ("continuousStates[] is NULL", Box::new(|| unsafe { fmi3SetContinuousStates(instance, null(), 4) })),
        (
            "3 values for the 4 continuous states",
            Box::new(|| unsafe { fmi3SetContinuousStates(instance, [0.0; 3].as_ptr(), 3) }),
        ),
        (
            "x[2] = inf is not a finite number",
            Box::new(|| unsafe { fmi3SetContinuousStates(instance, [0.0, 0.0, f64::INFINITY, 0.0].as_ptr(), 4) }),
        ),
        (
            "5 values for the 6 event indicators",
            Box::new(|| unsafe { fmi3GetEventIndicators(instance, [0.0; 5].as_mut_ptr(), 5) }),
        ),
        ("values[] is NULL", Box::new(|| unsafe { fmi3GetContinuousStateDerivatives(instance, null_mut(), 4) })),
        ("must be a finite number", Box::new(|| unsafe { fmi3SetTime(instance, f64::NAN) })),
        (
            "enterEventMode is NULL",
            Box::new(|| unsafe { fmi3CompletedIntegratorStep(instance, true, null_mut(), &mut false) }),
        ),
    ];
    for (needle, call) in cases {
        importer.log.borrow_mut().clear();
        assert_eq!(call(), fmi3Error, "{needle}");
        assert!(importer.logged(needle), "{needle}: {:?}", importer.log.borrow());
        assert_eq!(phase(instance), Phase::ContinuousTimeMode);
    }
    unsafe { assert_eq!(fmi3GetContinuousStates(instance, x.as_mut_ptr(), 4), fmi3OK) };
    assert_eq!(x, before, "the refusals changed nothing");
    unsafe { fmi3FreeInstance(instance) };
}

#[test]
fn garbage_and_foreign_fmu_states_are_refused() {
    let importer = Importer::default();
    let instance = in_phase(&importer, Phase::StepMode);
    let mut bogus = [0u8; 64];
    let handle = bogus.as_mut_ptr() as fmi3FMUState;
    unsafe {
        assert_eq!(fmi3SetFMUState(instance, handle), fmi3Error);
        assert!(importer.logged("is not an FMU state of this instance"));
        let mut size = 0;
        assert_eq!(fmi3SerializedFMUStateSize(instance, handle, &mut size), fmi3Error);
        let mut state = null_mut();
        let garbage: Vec<u8> = (0..5000u32).map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8).collect();
        assert_eq!(fmi3DeserializeFMUState(instance, garbage.as_ptr(), garbage.len(), &mut state), fmi3Error);
        assert!(state.is_null());
        // A state taken in Event Mode cannot go into an instance without Event Mode.
        let other = Importer::default();
        let event_mode = in_phase(&other, Phase::EventMode);
        let mut taken = null_mut();
        assert_eq!(fmi3GetFMUState(event_mode, &mut taken), fmi3OK);
        assert_eq!(fmi3SerializedFMUStateSize(event_mode, taken, &mut size), fmi3OK);
        let mut bytes = vec![0u8; size];
        assert_eq!(fmi3SerializeFMUState(event_mode, taken, bytes.as_mut_ptr(), size), fmi3OK);
        assert_eq!(fmi3DeserializeFMUState(instance, bytes.as_ptr(), size, &mut state), fmi3Error);
        assert!(importer.logged("Event Mode"));
        // Truncated by one byte: the checksum fails.
        assert_eq!(fmi3DeserializeFMUState(event_mode, bytes.as_ptr(), size - 1, &mut state), fmi3Error);
        assert_eq!(fmi3DeserializeFMUState(event_mode, bytes.as_ptr(), size, &mut state), fmi3OK);
        assert_eq!(fmi3SetFMUState(event_mode, state), fmi3OK);
        fmi3FreeInstance(event_mode);
        // The instance is unharmed.
        assert_eq!(do_step(instance, 0.0, H).0, fmi3OK);
        fmi3FreeInstance(instance);
    }
}

#[test]
fn refused_instantiations_return_null_and_say_why() {
    let importer = Importer::default();
    let env = importer.environment();
    let instantiate_with = |name: *const c_char, token: *const c_char, required: &[u32]| unsafe {
        fmi3InstantiateCoSimulation(
            name,
            token,
            null(),
            false,
            false,
            false,
            false,
            required.as_ptr(),
            required.len(),
            env,
            Some(log_message),
            None,
        )
    };
    let good = token();
    let cases: [(&str, fmi3Instance); 5] = [
        ("instanceName is NULL", instantiate_with(null(), good.as_ptr(), &[])),
        ("non-empty", instantiate_with(c"  ".as_ptr(), good.as_ptr(), &[])),
        ("is not this FMU's", instantiate_with(c"x".as_ptr(), c"{0}".as_ptr(), &[])),
        ("instantiationToken is NULL", instantiate_with(c"x".as_ptr(), null(), &[])),
        ("unknown value reference 9999", instantiate_with(c"x".as_ptr(), good.as_ptr(), &[T, 9999])),
    ];
    for (needle, instance) in cases {
        assert!(instance.is_null(), "{needle}");
        assert!(importer.logged(needle), "{needle}: {:?}", importer.log.borrow());
    }
    unsafe {
        // Model Exchange is served (docs/model-exchange.md), with the same checks.
        let me =
            fmi3InstantiateModelExchange(c"x".as_ptr(), c"{0}".as_ptr(), null(), false, false, env, Some(log_message));
        let served =
            fmi3InstantiateModelExchange(c"x".as_ptr(), good.as_ptr(), null(), false, false, env, Some(log_message));
        assert!(!served.is_null());
        fmi3FreeInstance(served);
        let se = fmi3InstantiateScheduledExecution(
            c"x".as_ptr(),
            good.as_ptr(),
            null(),
            false,
            false,
            env,
            Some(log_message),
            None,
            None,
            None,
        );
        assert!(me.is_null() && se.is_null());
    }
    assert!(importer.logged("fmi3InstantiateModelExchange") && importer.logged("fmi3InstantiateScheduledExecution"));
    assert_eq!(unsafe { CStr::from_ptr(fmi3GetVersion()) }, c"3.0");
}

#[test]
fn a_step_the_engine_cannot_finish_is_fmi3_error_and_terminates() {
    // A pad contact at 1e12 Hz: the integrator's step size falls below rounding.
    let importer = Importer::default();
    let instance = in_phase(&importer, Phase::InitializationMode);
    unsafe {
        assert_eq!(fmi3SetFloat64(instance, [F_PAD].as_ptr(), 1, [1e12].as_ptr(), 1), fmi3OK);
        assert_eq!(fmi3ExitInitializationMode(instance), fmi3OK);
    }
    assert_eq!(do_step(instance, 0.0, 1.0 / 128.0).0, fmi3Error);
    assert!(importer.logged("too small"));
    assert_eq!(phase(instance), Phase::Terminated);
    let mut value = [0.0];
    assert_eq!(
        unsafe { fmi3GetFloat64(instance, [T].as_ptr(), 1, value.as_mut_ptr(), 1) },
        fmi3OK,
        "outputs stay readable"
    );
    assert_eq!(unsafe { fmi3Reset(instance) }, fmi3OK);
    unsafe { fmi3FreeInstance(instance) };
}

#[test]
fn a_step_beyond_the_work_budget_is_taken_back_with_fmi3_discard() {
    // A flywheel of 1e-13 kg·m² makes the shaft mode ≈ 2e8 rad/s: 1/128 s needs more
    // integration steps than one call may take (docs/fmi3.md, "Bounded work").
    let importer = Importer::default();
    let instance = in_phase(&importer, Phase::InitializationMode);
    unsafe {
        assert_eq!(fmi3SetFloat64(instance, [INERTIA_RATIO].as_ptr(), 1, [1e-12].as_ptr(), 1), fmi3OK);
        assert_eq!(fmi3ExitInitializationMode(instance), fmi3OK);
    }
    let mut before = [0.0; 2];
    unsafe { fmi3GetFloat64(instance, [T, TIME].as_ptr(), 2, before.as_mut_ptr(), 2) };
    assert_eq!(do_step(instance, 0.0, 1.0 / 128.0).0, fmi3Discard);
    let discarded = |needle: &str| {
        importer.log.borrow().iter().any(|(status, _, message)| *status == fmi3Discard && message.contains(needle))
    };
    assert!(discarded("MAX_STEPS_PER_CALL") && discarded("taken back"), "{:?}", importer.log.borrow());
    // fmi3Discard: the FMU is where it was before the call (FMI 3.0.2 §2.2.3), in Step Mode.
    assert_eq!(phase(instance), Phase::StepMode);
    let mut after = [0.0; 2];
    unsafe { fmi3GetFloat64(instance, [T, TIME].as_ptr(), 2, after.as_mut_ptr(), 2) };
    assert_eq!(after.map(f64::to_bits), before.map(f64::to_bits));
    // A shorter step goes on.
    let (status, _, _, last) = do_step(instance, 0.0, 1e-6);
    assert_eq!((status, last), (fmi3OK, 1e-6));
    unsafe { fmi3FreeInstance(instance) };
}
