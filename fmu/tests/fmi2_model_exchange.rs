//! The FMI 2.0 Model Exchange face through the library's own symbols (docs/model-exchange.md):
//! every function in every phase an importer can reach follows the FMI 2.0 ME table — refused
//! with the reason logged and no effect where the table does not allow it, else served with the
//! table's transition or refused with a logged reason.

use std::cell::RefCell;
use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr::{null, null_mut};

use fmi_export::fmi2::types::fmi2EventInfo;
use fmi_export::phases::{table, Function, Interface, Phase, TransitionContext};
use fmi_export::status::Status;
use BrakeCorner::corner::Corner;
use BrakeCorner::fmi2::*;
use BrakeCorner::fmi2_me::*;

/// The log of one instance.
#[derive(Default)]
struct Log(RefCell<Vec<(fmi2Status, String)>>);

impl Log {
    fn logged(&self, needle: &str) -> bool {
        self.0.borrow().iter().any(|(_, m)| m.contains(needle))
    }

    fn errors(&self) -> usize {
        self.0.borrow().iter().filter(|(s, _)| *s == Status::Error as fmi2Status).count()
    }
}

/// The logger, read as the layer calls it: the message is the one argument of "%s", which an
/// x86-64 variadic call passes where a sixth parameter is read (stable Rust defines no variadic
/// functions).
unsafe extern "C" fn logger(
    env: fmi2ComponentEnvironment,
    _instance: fmi2String,
    status: fmi2Status,
    _category: fmi2String,
    _format: fmi2String,
    message: *const c_char,
) {
    let log = &*(env as *const Log);
    log.0.borrow_mut().push((status, CStr::from_ptr(message).to_string_lossy().into_owned()));
}

type Logger6 =
    unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, *const c_char);

fn phase(c: fmi2Component) -> Phase {
    unsafe { fmi_export::fmi2::instance::<Corner>(c) }.expect("our instance").phase()
}

/// A Model Exchange instance in `target`, logging into `log`.
fn in_phase(log: &Log, target: Phase) -> fmi2Component {
    let functions = fmi2CallbackFunctions {
        logger: Some(unsafe { std::mem::transmute::<Logger6, fmi2CallbackLogger>(logger) }),
        componentEnvironment: log as *const Log as *mut c_void,
        ..fmi2CallbackFunctions::default()
    };
    let guid = CString::new(BrakeCorner::variables::GUID).expect("no NUL");
    unsafe {
        let c = fmi2Instantiate(c"me".as_ptr(), FMI2_MODEL_EXCHANGE, guid.as_ptr(), null(), &functions, 0, 0);
        assert!(!c.is_null());
        if target != Phase::Instantiated {
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 21.0), 0);
            assert_eq!(fmi2EnterInitializationMode(c), 0);
        }
        if !matches!(target, Phase::Instantiated | Phase::InitializationMode) {
            assert_eq!(fmi2ExitInitializationMode(c), 0);
        }
        match target {
            Phase::ContinuousTimeMode => assert_eq!(fmi2EnterContinuousTimeMode(c), 0),
            Phase::Terminated => assert_eq!(fmi2Terminate(c), 0),
            _ => {}
        }
        assert_eq!(phase(c), target);
        c
    }
}

const P_R: u32 = 0;
const CONTACT: u32 = 107;

/// Calls `function` with plausible arguments (an input, the state's four values…).
fn invoke(function: Function, c: fmi2Component) -> fmi2Status {
    use Function as F;
    let (real, int) = ([P_R], [CONTACT]);
    let (mut x, mut ints, mut flag, mut state) = ([1.5e5, 0.0, 0.0, 0.0, 0.0, 0.0], [0; 4], [0; 2], null_mut());
    let mut text: [fmi2String; 1] = [null()];
    let mut info = fmi2EventInfo::default();
    let mut bytes = [0 as fmi2Byte; 16];
    let mut size = 0usize;
    let categories: [fmi2String; 0] = [];
    unsafe {
        match function {
            F::Fmi2SetDebugLogging => fmi2SetDebugLogging(c, 1, 0, categories.as_ptr()),
            F::Fmi2SetupExperiment => fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 21.0),
            F::Fmi2EnterInitializationMode => fmi2EnterInitializationMode(c),
            F::Fmi2ExitInitializationMode => fmi2ExitInitializationMode(c),
            F::Fmi2Terminate => fmi2Terminate(c),
            F::Fmi2Reset => fmi2Reset(c),
            F::Fmi2GetReal => fmi2GetReal(c, real.as_ptr(), 1, x.as_mut_ptr()),
            F::Fmi2GetInteger => fmi2GetInteger(c, int.as_ptr(), 1, ints.as_mut_ptr()),
            F::Fmi2GetBoolean => fmi2GetBoolean(c, [112].as_ptr(), 1, flag.as_mut_ptr()),
            F::Fmi2GetString => fmi2GetString(c, real.as_ptr(), 1, text.as_mut_ptr()),
            F::Fmi2SetReal => fmi2SetReal(c, real.as_ptr(), 1, x.as_ptr()),
            F::Fmi2SetInteger => fmi2SetInteger(c, [12].as_ptr(), 1, [1].as_ptr()),
            F::Fmi2SetBoolean => fmi2SetBoolean(c, [112].as_ptr(), 1, flag.as_ptr()),
            F::Fmi2SetString => fmi2SetString(c, real.as_ptr(), 1, text.as_ptr()),
            F::Fmi2GetFMUstate => fmi2GetFMUstate(c, &mut state),
            F::Fmi2SetFMUstate => fmi2SetFMUstate(c, state),
            F::Fmi2FreeFMUstate => fmi2FreeFMUstate(c, &mut state),
            F::Fmi2SerializedFMUstateSize => fmi2SerializedFMUstateSize(c, state, &mut size),
            F::Fmi2SerializeFMUstate => fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), bytes.len()),
            F::Fmi2DeSerializeFMUstate => fmi2DeSerializeFMUstate(c, bytes.as_ptr(), bytes.len(), &mut state),
            F::Fmi2GetDirectionalDerivative => {
                fmi2GetDirectionalDerivative(c, real.as_ptr(), 1, real.as_ptr(), 1, x.as_ptr(), ints.as_mut_ptr() as _)
            }
            F::Fmi2EnterEventMode => fmi2EnterEventMode(c),
            F::Fmi2NewDiscreteStates => fmi2NewDiscreteStates(c, &mut info),
            F::Fmi2EnterContinuousTimeMode => fmi2EnterContinuousTimeMode(c),
            F::Fmi2CompletedIntegratorStep => {
                let (mut enter, mut terminate) = (0, 0);
                fmi2CompletedIntegratorStep(c, 1, &mut enter, &mut terminate)
            }
            F::Fmi2SetTime => fmi2SetTime(c, 0.0),
            F::Fmi2SetContinuousStates => {
                let mut now = [0.0; 4];
                fmi2GetContinuousStates(c, now.as_mut_ptr(), 4);
                fmi2SetContinuousStates(c, now.as_ptr(), 4)
            }
            F::Fmi2GetDerivatives => fmi2GetDerivatives(c, x.as_mut_ptr(), 4),
            F::Fmi2GetEventIndicators => fmi2GetEventIndicators(c, x.as_mut_ptr(), 6),
            F::Fmi2GetContinuousStates => fmi2GetContinuousStates(c, x.as_mut_ptr(), 4),
            F::Fmi2GetNominalsOfContinuousStates => fmi2GetNominalsOfContinuousStates(c, x.as_mut_ptr(), 4),
            F::Fmi2SetRealInputDerivatives => {
                fmi2SetRealInputDerivatives(c, real.as_ptr(), 1, [1].as_ptr(), x.as_ptr())
            }
            F::Fmi2GetRealOutputDerivatives => {
                fmi2GetRealOutputDerivatives(c, real.as_ptr(), 1, [1].as_ptr(), x.as_mut_ptr())
            }
            F::Fmi2DoStep => fmi2DoStep(c, 0.0, 2f64.powi(-11), 1),
            F::Fmi2CancelStep => fmi2CancelStep(c),
            F::Fmi2GetStatus => fmi2GetStatus(c, 0, ints.as_mut_ptr() as *mut fmi2Status),
            F::Fmi2GetRealStatus => fmi2GetRealStatus(c, 2, x.as_mut_ptr()),
            F::Fmi2GetIntegerStatus => fmi2GetIntegerStatus(c, 0, ints.as_mut_ptr()),
            F::Fmi2GetBooleanStatus => fmi2GetBooleanStatus(c, 3, flag.as_mut_ptr()),
            F::Fmi2GetStringStatus => fmi2GetStringStatus(c, 1, text.as_mut_ptr()),
            other => panic!("{other} is not called through an instance here"),
        }
    }
}

#[test]
fn every_function_in_every_reachable_phase_follows_the_fmi2_model_exchange_table() {
    let machine = table(Interface::Fmi2ModelExchange);
    let phases = [
        Phase::Instantiated,
        Phase::InitializationMode,
        Phase::EventMode,
        Phase::ContinuousTimeMode,
        Phase::Terminated,
    ];
    let functions = Function::ALL.iter().copied().filter(|f| {
        !f.is_fmi3()
            && !matches!(
                f,
                Function::Fmi2GetTypesPlatform
                    | Function::Fmi2GetVersion
                    | Function::Fmi2Instantiate
                    | Function::Fmi2FreeInstance
            )
    });
    let mut served = 0;
    for start in phases {
        for function in functions.clone() {
            let log = Log::default();
            let c = in_phase(&log, start);
            let status = invoke(function, c);
            let after = phase(c);
            let what = format!("{function} in {start:?}");
            if !machine.allowed(function, start) {
                assert_eq!(status, Status::Error as fmi2Status, "{what}");
                assert_eq!(after, start, "{what}: a refused call changes nothing");
                assert!(log.logged("illegal call sequence"), "{what}: the reason is logged");
            } else if status == Status::Ok as fmi2Status {
                served += 1;
                let context = TransitionContext { restored_phase: Some(start), ..TransitionContext::default() };
                assert_eq!(after, machine.after(function, start, Status::Ok, &context), "{what}");
            } else {
                assert_eq!(status, Status::Error as fmi2Status, "{what}: a call is served or refused");
                assert_eq!(after, start, "{what}: a refused call changes nothing");
                assert!(log.errors() > 0, "{what}: the reason is logged");
            }
            unsafe { fmi2FreeInstance(c) };
        }
    }
    assert!(served > 60, "{served} calls served");
}
