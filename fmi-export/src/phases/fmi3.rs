//! FMI 3.0: the "Allowed Function Calls" of every state and super state of FMI 3.0.2 §2.3
//! (common states), §3.2 (Model Exchange) and §4.2 (Co-Simulation), folded into one row per
//! function, with the transitions of the three state machine diagrams.
//!
//! The diagrams decide which states a super state encloses: "FMU State Settable" holds
//! Instantiated, Initialization Mode, "Initialized" and Terminated; "Initialized" holds Event
//! Mode and Step Mode (CS) or Continuous-Time Mode (ME). Configuration Mode, Reconfiguration
//! Mode and Intermediate Update Mode are drawn outside both, so fmi3SetDebugLogging, fmi3Reset,
//! fmi3FreeInstance, the FMU-state functions and fmi3Terminate are not allowed there.
//!
//! Choices where the standard leaves room:
//! - fmi3GetVersion is allowed in every phase, start/end and fatal included (§2.2.5: "allowed
//!   always and in all interface types"; it takes no instance).
//! - fmi3Get{VariableType} in Instantiated (the start values) and
//!   fmi3GetNumberOfVariableDependencies/fmi3GetVariableDependencies follow the erratum of the
//!   3.0 line after 3.0.2 (modelica/fmi-standard#2174): 3.0.2 lists the dependency functions in
//!   no state at all, and names fmi3Get{VariableType} for Instantiated only in the state's
//!   table of equations.
//! - In Continuous-Time Mode and Intermediate Update Mode the lists allow fmi3Set{VariableType}
//!   (and fmi3Get{VariableType} in Intermediate Update Mode) of every type, under a condition
//!   that only Float32/Float64 variables can meet (only they can be continuous, §2.4.7.4); so
//!   does this table, and the condition rejects the other types.
//! - fmi3SetIntervalDecimal/fmi3SetIntervalFraction are allowed in Event Mode for tunable
//!   Clocks: the Event Mode list omits them, the Clock table of §2.2.8 allows them there.
//! - Co-Simulation enters Reconfiguration Mode from Step Mode only (the Event Mode list gives
//!   fmi3EnterConfigurationMode "in Model Exchange", the Co-Simulation diagram draws the arrow
//!   from Step Mode); Model Exchange from Event Mode only.
//! - fmi3Error leads to Terminated from every phase, Intermediate Update Mode included, for
//!   which the diagram draws no arrow.
//! - fmi3DoStep returning fmi3Discard stays in Step Mode (§2.2.4: "the FMU is in the same state
//!   as before the call").

use super::Condition::{
    ContinuousInputOrState, EventModeUsed, HasStructuralParameters, HasTunableStructuralParameters, InitialExact,
    InitialExactOrApprox, InputOrTunableParameter, InputTunableParameterOrState, IntermediateGet, IntermediateSet,
    ProvidesEvaluateDiscreteStates, StructuralParameter, TunableClock, TunableStructuralParameter,
};
use super::Function::*;
use super::Phase::{
    ConfigurationMode, ContinuousTimeMode, EventMode, Fatal, InitializationMode, Instantiated, IntermediateUpdateMode,
    ReconfigurationMode, StartEnd, StepMode, Terminated,
};
use super::Transition::{ByEventModeUsed, ByPhase, Restore, Stay, To};
use super::{Function, Interface, Phase, PhaseSet, PhaseTable, Row, Rule};

/// fmi3Get{VariableType} (fmi3GetClock is not one of them).
const GET_VALUES: &[Function] = &[
    Fmi3GetFloat32,
    Fmi3GetFloat64,
    Fmi3GetInt8,
    Fmi3GetUInt8,
    Fmi3GetInt16,
    Fmi3GetUInt16,
    Fmi3GetInt32,
    Fmi3GetUInt32,
    Fmi3GetInt64,
    Fmi3GetUInt64,
    Fmi3GetBoolean,
    Fmi3GetString,
    Fmi3GetBinary,
];
/// fmi3Set{VariableType} (fmi3SetClock is not one of them).
const SET_VALUES: &[Function] = &[
    Fmi3SetFloat32,
    Fmi3SetFloat64,
    Fmi3SetInt8,
    Fmi3SetUInt8,
    Fmi3SetInt16,
    Fmi3SetUInt16,
    Fmi3SetInt32,
    Fmi3SetUInt32,
    Fmi3SetInt64,
    Fmi3SetUInt64,
    Fmi3SetBoolean,
    Fmi3SetString,
    Fmi3SetBinary,
];
/// The functions of super state "FMU State Settable" that keep the phase.
const SETTABLE_STAY: &[Function] = &[
    Fmi3SetDebugLogging,
    Fmi3GetFMUState,
    Fmi3FreeFMUState,
    Fmi3SerializedFMUStateSize,
    Fmi3SerializeFMUState,
    Fmi3DeserializeFMUState,
];
const VARIABLE_DEPENDENCIES: &[Function] = &[Fmi3GetNumberOfVariableDependencies, Fmi3GetVariableDependencies];

const fn set(phases: &[Phase]) -> PhaseSet {
    PhaseSet::of(phases)
}

/// The states in which both interfaces allow fmi3Set{VariableType}, besides Event Mode.
const SET_BEFORE_AND_BETWEEN: PhaseSet =
    set(&[Instantiated, ConfigurationMode, InitializationMode, ReconfigurationMode]);

/// Rows that read the same in both tables.
const COMMON_ROWS: &[Row] = &[
    (&[Fmi3EnterInitializationMode], Rule::new(set(&[Instantiated]), To(InitializationMode))),
    (&[Fmi3GetClock, Fmi3SetClock], Rule::new(set(&[EventMode]), Stay)),
    (&[Fmi3GetIntervalDecimal, Fmi3GetIntervalFraction], Rule::new(set(&[InitializationMode, EventMode]), Stay)),
    (
        &[Fmi3SetIntervalDecimal, Fmi3SetIntervalFraction],
        Rule::new(set(&[InitializationMode, EventMode]), Stay).when(&[(EventMode, TunableClock)]),
    ),
    (
        &[Fmi3GetShiftDecimal, Fmi3GetShiftFraction, Fmi3SetShiftDecimal, Fmi3SetShiftFraction],
        Rule::new(set(&[InitializationMode]), Stay),
    ),
    (
        &[Fmi3EvaluateDiscreteStates],
        Rule::new(set(&[EventMode]), Stay).when(&[(EventMode, ProvidesEvaluateDiscreteStates)]),
    ),
    (&[Fmi3UpdateDiscreteStates], Rule::new(set(&[EventMode]), Stay)),
];

/// The states both machines have.
const SHARED_PHASES: PhaseSet = set(&[
    StartEnd,
    Instantiated,
    ConfigurationMode,
    InitializationMode,
    EventMode,
    ReconfigurationMode,
    Terminated,
    Fatal,
]);
/// Super state "FMU State Settable" but for the state between events.
const SETTABLE_SHARED: PhaseSet = set(&[Instantiated, InitializationMode, EventMode, Terminated]);

/// The rows of the instance's life that differ between the interfaces only in their sets:
/// `settable` is super state "FMU State Settable", `initialized` super state "Initialized".
const fn lifetime_rows(
    instantiate: &'static [Function],
    phases: PhaseSet,
    settable: PhaseSet,
    initialized: PhaseSet,
) -> [Row; 7] {
    [
        (&[Fmi3GetVersion], Rule::new(phases, Stay)),
        (instantiate, Rule::new(set(&[StartEnd]), To(Instantiated))),
        (&[Fmi3FreeInstance], Rule::new(settable, To(StartEnd))),
        (&[Fmi3Reset], Rule::new(settable, To(Instantiated))),
        (SETTABLE_STAY, Rule::new(settable, Stay)),
        (&[Fmi3SetFMUState], Rule::new(settable, Restore)),
        (&[Fmi3Terminate], Rule::new(initialized, To(Terminated))),
    ]
}

// ---- Co-Simulation (§2.3, §4.2) ------------------------------------------------------------

const CS_PHASES: PhaseSet = SHARED_PHASES.union(set(&[StepMode, IntermediateUpdateMode]));
/// Super state "FMU State Settable".
const CS_SETTABLE: PhaseSet = SETTABLE_SHARED.union(set(&[StepMode]));
/// Super state "Initialized".
const CS_INITIALIZED: PhaseSet = set(&[EventMode, StepMode]);

pub(super) static CO_SIMULATION: PhaseTable = PhaseTable::new(
    Interface::Fmi3CoSimulation,
    CS_PHASES,
    Terminated,
    &[
        COMMON_ROWS,
        &lifetime_rows(&[Fmi3InstantiateCoSimulation], CS_PHASES, CS_SETTABLE, CS_INITIALIZED),
        &[
            (
                &[Fmi3ExitInitializationMode],
                Rule::new(set(&[InitializationMode]), ByEventModeUsed { used: EventMode, unused: StepMode }),
            ),
            (&[Fmi3EnterStepMode], Rule::new(set(&[EventMode]), To(StepMode))),
            (&[Fmi3EnterEventMode], Rule::new(set(&[StepMode]), To(EventMode)).when(&[(StepMode, EventModeUsed)])),
            (&[Fmi3DoStep], Rule::new(set(&[StepMode]), Stay)),
            (
                &[Fmi3EnterConfigurationMode],
                Rule::new(
                    set(&[Instantiated, StepMode]),
                    ByPhase(&[(Instantiated, ConfigurationMode), (StepMode, ReconfigurationMode)]),
                )
                .when(&[(Instantiated, HasStructuralParameters), (StepMode, HasTunableStructuralParameters)]),
            ),
            (
                &[Fmi3ExitConfigurationMode],
                Rule::new(
                    set(&[ConfigurationMode, ReconfigurationMode]),
                    ByPhase(&[(ConfigurationMode, Instantiated), (ReconfigurationMode, StepMode)]),
                ),
            ),
            (
                GET_VALUES,
                Rule::new(CS_SETTABLE.union(set(&[IntermediateUpdateMode])), Stay)
                    .when(&[(IntermediateUpdateMode, IntermediateGet)]),
            ),
            (
                SET_VALUES,
                Rule::new(SET_BEFORE_AND_BETWEEN.union(set(&[EventMode, StepMode, IntermediateUpdateMode])), Stay)
                    .when(&[
                        (Instantiated, InitialExactOrApprox),
                        (ConfigurationMode, StructuralParameter),
                        (InitializationMode, InitialExact),
                        (ReconfigurationMode, TunableStructuralParameter),
                        (EventMode, InputOrTunableParameter),
                        (StepMode, InputOrTunableParameter),
                        (IntermediateUpdateMode, IntermediateSet),
                    ]),
            ),
            (
                &[Fmi3GetOutputDerivatives],
                Rule::new(set(&[StepMode, IntermediateUpdateMode, Terminated]), Stay)
                    .when(&[(IntermediateUpdateMode, IntermediateGet)]),
            ),
            (
                &[Fmi3GetDirectionalDerivative, Fmi3GetAdjointDerivative],
                Rule::new(set(&[InitializationMode, EventMode, StepMode, Terminated]), Stay),
            ),
            (VARIABLE_DEPENDENCIES, Rule::new(CS_SETTABLE.union(set(&[IntermediateUpdateMode])), Stay)),
        ],
    ],
);

// ---- Model Exchange (§2.3, §3.2) -----------------------------------------------------------

const ME_PHASES: PhaseSet = SHARED_PHASES.union(set(&[ContinuousTimeMode]));
const ME_SETTABLE: PhaseSet = SETTABLE_SHARED.union(set(&[ContinuousTimeMode]));
const ME_INITIALIZED: PhaseSet = set(&[EventMode, ContinuousTimeMode]);

pub(super) static MODEL_EXCHANGE: PhaseTable = PhaseTable::new(
    Interface::Fmi3ModelExchange,
    ME_PHASES,
    Terminated,
    &[
        COMMON_ROWS,
        &lifetime_rows(&[Fmi3InstantiateModelExchange], ME_PHASES, ME_SETTABLE, ME_INITIALIZED),
        &[
            (&[Fmi3ExitInitializationMode], Rule::new(set(&[InitializationMode]), To(EventMode))),
            (&[Fmi3EnterContinuousTimeMode], Rule::new(set(&[EventMode]), To(ContinuousTimeMode))),
            (&[Fmi3EnterEventMode], Rule::new(set(&[ContinuousTimeMode]), To(EventMode))),
            (
                &[Fmi3EnterConfigurationMode],
                Rule::new(
                    set(&[Instantiated, EventMode]),
                    ByPhase(&[(Instantiated, ConfigurationMode), (EventMode, ReconfigurationMode)]),
                )
                .when(&[(Instantiated, HasStructuralParameters), (EventMode, HasTunableStructuralParameters)]),
            ),
            (
                &[Fmi3ExitConfigurationMode],
                Rule::new(
                    set(&[ConfigurationMode, ReconfigurationMode]),
                    ByPhase(&[(ConfigurationMode, Instantiated), (ReconfigurationMode, EventMode)]),
                ),
            ),
            (GET_VALUES, Rule::new(ME_SETTABLE, Stay)),
            (
                SET_VALUES,
                Rule::new(SET_BEFORE_AND_BETWEEN.union(ME_INITIALIZED), Stay).when(&[
                    (Instantiated, InitialExactOrApprox),
                    (ConfigurationMode, StructuralParameter),
                    (InitializationMode, InitialExact),
                    (ReconfigurationMode, TunableStructuralParameter),
                    (EventMode, InputTunableParameterOrState),
                    (ContinuousTimeMode, ContinuousInputOrState),
                ]),
            ),
            (
                &[
                    Fmi3GetDirectionalDerivative,
                    Fmi3GetAdjointDerivative,
                    Fmi3GetContinuousStateDerivatives,
                    Fmi3GetEventIndicators,
                    Fmi3GetContinuousStates,
                    Fmi3GetNominalsOfContinuousStates,
                ],
                Rule::new(set(&[InitializationMode, EventMode, ContinuousTimeMode, Terminated]), Stay),
            ),
            (
                &[Fmi3GetNumberOfContinuousStates, Fmi3GetNumberOfEventIndicators],
                Rule::new(set(&[Instantiated, EventMode]), Stay),
            ),
            (
                &[Fmi3SetTime, Fmi3SetContinuousStates, Fmi3CompletedIntegratorStep],
                Rule::new(set(&[ContinuousTimeMode]), Stay),
            ),
            (VARIABLE_DEPENDENCIES, Rule::new(ME_SETTABLE, Stay)),
        ],
    ],
);
