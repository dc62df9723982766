//! FMI 2.0: the tables of §4.2.4 (Co-Simulation) and §3.2.3 (Model Exchange) of FMI 2.0.5,
//! row by row, with the transitions of the two state machine figures.
//!
//! Choices where the standard leaves room:
//! - fmi2Error leads to the error phase from every phase, also from terminated (the figures
//!   start that arrow at "slave/modelUnderEvaluation", which does not enclose terminated; §2.1.3
//!   says without exception that "the simulation cannot be continued with this FMU instance").
//! - The fatal column is empty in both tables, even for fmi2GetTypesPlatform and
//!   fmi2GetVersion; so is this table.
//! - fmi2SetTime in eventMode (note 8, pure discrete-time FMUs) "exits the current event mode
//!   and sets the time for the next event instant"; the figure then enters Event Mode again
//!   through fmi2EnterEventMode, which the table allows in eventMode. So fmi2SetTime keeps the
//!   phase.
//! - stepInProgress is entered when fmi2DoStep returns fmi2Pending and left when the
//!   asynchronous step ends ("computation done"); both are [`Internal`] transitions.

use super::Condition::{
    ContinuousInputOrState, DebugOnly, DebugUnlessTerminated, InitialExactOrApprox, InitialExactOrInput,
    InputOrTunableParameter, OutputOrInitialUnknown, PureDiscreteTime,
};
use super::Function::*;
use super::Phase::{
    ContinuousTimeMode, Error, EventMode, Fatal, InitializationMode, Instantiated, StartEnd, StepCanceled,
    StepComplete, StepFailed, StepInProgress, Terminated,
};
use super::Transition::{Restore, Stay, Step, To};
use super::{Condition, Function, Interface, Phase, PhaseSet, PhaseTable, Row, Rule};

const GET_VALUES: &[Function] = &[Fmi2GetReal, Fmi2GetInteger, Fmi2GetBoolean, Fmi2GetString];
const SET_VALUES: &[Function] = &[Fmi2SetReal, Fmi2SetInteger, Fmi2SetBoolean, Fmi2SetString];
/// The FMU state functions other than fmi2GetFMUstate and fmi2SetFMUstate.
const FMU_STATE_OTHERS: &[Function] =
    &[Fmi2FreeFMUstate, Fmi2SerializedFMUstateSize, Fmi2SerializeFMUstate, Fmi2DeSerializeFMUstate];
const STATUS: &[Function] =
    &[Fmi2GetStatus, Fmi2GetRealStatus, Fmi2GetIntegerStatus, Fmi2GetBooleanStatus, Fmi2GetStringStatus];

const fn set(phases: &[Phase]) -> PhaseSet {
    PhaseSet::of(phases)
}

/// Rows that read the same in both tables.
const COMMON_ROWS: &[Row] = &[
    (&[Fmi2Instantiate], Rule::new(set(&[StartEnd]), To(Instantiated))),
    (&[Fmi2SetupExperiment], Rule::new(set(&[Instantiated]), Stay)),
    (&[Fmi2EnterInitializationMode], Rule::new(set(&[Instantiated]), To(InitializationMode))),
];

// ---- Co-Simulation (§4.2.4) ----------------------------------------------------------------

/// Where an instance exists and its state may be set (all but start/end, stepInProgress and
/// fatal).
const CS_SETTABLE: PhaseSet =
    set(&[Instantiated, InitializationMode, StepComplete, StepFailed, StepCanceled, Terminated, Error]);
/// The columns of fmi2GetReal and its kin.
const CS_READABLE: PhaseSet = set(&[InitializationMode, StepComplete, StepFailed, StepCanceled, Terminated, Error]);
const CS_READ_CONDITIONS: &[(Phase, Condition)] =
    &[(StepFailed, DebugUnlessTerminated), (StepCanceled, DebugOnly), (Error, DebugOnly)];

pub(super) static CO_SIMULATION: PhaseTable = PhaseTable::new(
    Interface::Fmi2CoSimulation,
    set(&[
        StartEnd,
        Instantiated,
        InitializationMode,
        StepComplete,
        StepInProgress,
        StepFailed,
        StepCanceled,
        Terminated,
        Error,
        Fatal,
    ]),
    Error,
    &[
        COMMON_ROWS,
        &[
            (
                &[Fmi2GetTypesPlatform, Fmi2GetVersion],
                Rule::new(CS_SETTABLE.union(set(&[StartEnd, StepInProgress])), Stay),
            ),
            (&[Fmi2SetDebugLogging], Rule::new(CS_SETTABLE.union(set(&[StepInProgress])), Stay)),
            (&[Fmi2FreeInstance], Rule::new(CS_SETTABLE, To(StartEnd))),
            (&[Fmi2ExitInitializationMode], Rule::new(set(&[InitializationMode]), To(StepComplete))),
            (&[Fmi2Terminate], Rule::new(set(&[StepComplete, StepFailed]), To(Terminated))),
            (&[Fmi2Reset], Rule::new(CS_SETTABLE, To(Instantiated))),
            (
                GET_VALUES,
                Rule::new(CS_READABLE, Stay).when(&[
                    (InitializationMode, OutputOrInitialUnknown),
                    (StepFailed, DebugUnlessTerminated),
                    (StepCanceled, DebugOnly),
                    (Error, DebugOnly),
                ]),
            ),
            (
                SET_VALUES,
                Rule::new(set(&[Instantiated, InitializationMode, StepComplete]), Stay).when(&[
                    (Instantiated, InitialExactOrApprox),
                    (InitializationMode, InitialExactOrInput),
                    (StepComplete, InputOrTunableParameter),
                ]),
            ),
            (&[Fmi2GetFMUstate], Rule::new(CS_SETTABLE, Stay).when(CS_READ_CONDITIONS)),
            (FMU_STATE_OTHERS, Rule::new(CS_SETTABLE, Stay)),
            (&[Fmi2SetFMUstate], Rule::new(CS_SETTABLE, Restore)),
            (&[Fmi2GetDirectionalDerivative], Rule::new(CS_READABLE, Stay).when(CS_READ_CONDITIONS)),
            (&[Fmi2SetRealInputDerivatives], Rule::new(set(&[Instantiated, InitializationMode, StepComplete]), Stay)),
            (
                &[Fmi2GetRealOutputDerivatives],
                Rule::new(set(&[StepComplete, StepFailed, StepCanceled, Terminated, Error]), Stay)
                    .when(&[(StepFailed, DebugUnlessTerminated), (Error, DebugOnly)]),
            ),
            (&[Fmi2DoStep], Rule::new(set(&[StepComplete]), Step { done: StepComplete, discarded: StepFailed })),
            (&[Fmi2CancelStep], Rule::new(set(&[StepInProgress]), To(StepCanceled))),
            (STATUS, Rule::new(set(&[StepComplete, StepInProgress, StepFailed, Terminated]), Stay)),
        ],
    ],
);

// ---- Model Exchange (§3.2.3) ---------------------------------------------------------------

const ME_SETTABLE: PhaseSet =
    set(&[Instantiated, InitializationMode, EventMode, ContinuousTimeMode, Terminated, Error]);
const ME_READABLE: PhaseSet = set(&[InitializationMode, EventMode, ContinuousTimeMode, Terminated, Error]);
const ME_DEBUG_IN_ERROR: &[(Phase, Condition)] = &[(Error, DebugOnly)];

pub(super) static MODEL_EXCHANGE: PhaseTable = PhaseTable::new(
    Interface::Fmi2ModelExchange,
    set(&[StartEnd, Instantiated, InitializationMode, EventMode, ContinuousTimeMode, Terminated, Error, Fatal]),
    Error,
    &[
        COMMON_ROWS,
        &[
            (&[Fmi2GetTypesPlatform, Fmi2GetVersion], Rule::new(ME_SETTABLE.union(set(&[StartEnd])), Stay)),
            (&[Fmi2SetDebugLogging], Rule::new(ME_SETTABLE, Stay)),
            (&[Fmi2FreeInstance], Rule::new(ME_SETTABLE, To(StartEnd))),
            // §2.1.6: "the FMU enters Event Mode implicitly".
            (&[Fmi2ExitInitializationMode], Rule::new(set(&[InitializationMode]), To(EventMode))),
            (&[Fmi2Terminate], Rule::new(set(&[EventMode, ContinuousTimeMode]), To(Terminated))),
            (&[Fmi2Reset], Rule::new(ME_SETTABLE, To(Instantiated))),
            (
                GET_VALUES,
                Rule::new(ME_READABLE, Stay).when(&[(InitializationMode, OutputOrInitialUnknown), (Error, DebugOnly)]),
            ),
            (
                &[Fmi2SetReal],
                Rule::new(set(&[Instantiated, InitializationMode, EventMode, ContinuousTimeMode]), Stay).when(&[
                    (Instantiated, InitialExactOrApprox),
                    (InitializationMode, InitialExactOrInput),
                    (EventMode, InputOrTunableParameter),
                    (ContinuousTimeMode, ContinuousInputOrState),
                ]),
            ),
            (
                &[Fmi2SetInteger, Fmi2SetBoolean, Fmi2SetString],
                Rule::new(set(&[Instantiated, InitializationMode, EventMode]), Stay).when(&[
                    (Instantiated, InitialExactOrApprox),
                    (InitializationMode, InitialExactOrInput),
                    (EventMode, InputOrTunableParameter),
                ]),
            ),
            (&[Fmi2GetFMUstate], Rule::new(ME_SETTABLE, Stay).when(ME_DEBUG_IN_ERROR)),
            (FMU_STATE_OTHERS, Rule::new(ME_SETTABLE, Stay)),
            (&[Fmi2SetFMUstate], Rule::new(ME_SETTABLE, Restore)),
            (
                &[Fmi2GetDirectionalDerivative, Fmi2GetEventIndicators, Fmi2GetContinuousStates, Fmi2GetDerivatives],
                Rule::new(ME_READABLE, Stay).when(ME_DEBUG_IN_ERROR),
            ),
            (&[Fmi2EnterEventMode], Rule::new(set(&[EventMode, ContinuousTimeMode]), To(EventMode))),
            (&[Fmi2NewDiscreteStates], Rule::new(set(&[EventMode]), Stay)),
            (&[Fmi2EnterContinuousTimeMode], Rule::new(set(&[EventMode]), To(ContinuousTimeMode))),
            (&[Fmi2CompletedIntegratorStep], Rule::new(set(&[ContinuousTimeMode]), Stay)),
            (
                &[Fmi2SetTime],
                Rule::new(set(&[EventMode, ContinuousTimeMode]), Stay).when(&[(EventMode, PureDiscreteTime)]),
            ),
            (&[Fmi2SetContinuousStates], Rule::new(set(&[ContinuousTimeMode]), Stay)),
            (&[Fmi2GetNominalsOfContinuousStates], Rule::new(ME_SETTABLE, Stay).when(ME_DEBUG_IN_ERROR)),
        ],
    ],
);
