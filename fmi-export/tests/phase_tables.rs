//! The four phase tables against the standard, transcribed here independently of src/phases and
//! in the standard's own shape: FMI 2.0 as the matrices "allowed function calls" of FMI 2.0.5
//! §4.2.4 (Co-Simulation) and §3.2.3 (Model Exchange), cell by cell as printed; FMI 3.0 as the
//! "Allowed Function Calls" lists of FMI 3.0.2 §2.3, §3.2 and §4.2, state by state and super
//! state by super state. Every function × every phase is compared (allowed or rejected, and the
//! condition of a conditional cell), then the transitions of the state machine figures.

use std::collections::BTreeMap;

use fmi_export::phases::{table, Condition, Function, Interface, Internal, Phase, PhaseTable, TransitionContext};
use fmi_export::status::Status;

/// The allowed cells of one interface and their conditions.
type Cells = BTreeMap<(Function, Phase), Option<Condition>>;

fn function(name: &str) -> Function {
    Function::from_name(name).unwrap_or_else(|| panic!("the transcription names an unknown function {name}"))
}

/// Every cell where the table and the transcription disagree, one line each.
fn disagreements(table: &PhaseTable, expected: &Cells) -> Vec<String> {
    let mut found = Vec::new();
    for &f in Function::ALL {
        for p in Phase::ALL {
            let want = expected.get(&(f, p));
            let allowed = table.allowed(f, p);
            if allowed != want.is_some() {
                let verdict = if allowed { "allows" } else { "rejects" };
                found.push(format!("{}: the table {verdict} {f} in {p}", table.interface()));
            } else if let Some(condition) = want {
                if table.condition(f, p) != *condition {
                    found.push(format!(
                        "{}: {f} in {p} under {:?}, the standard says {condition:?}",
                        table.interface(),
                        table.condition(f, p)
                    ));
                }
            }
        }
    }
    found
}

fn assert_agrees(interface: Interface, expected: &Cells, phases: &[Phase]) {
    let table = table(interface);
    assert_eq!(table.interface(), interface);
    let found = disagreements(table, expected);
    assert!(found.is_empty(), "{} cells disagree:\n{}", found.len(), found.join("\n"));
    assert_eq!(table.phases().iter().collect::<Vec<_>>(), phases, "{interface}: the states of the machine");
}

// ---- FMI 2.0: the matrices -----------------------------------------------------------------

/// FMI 2.0.5 §4.2.4. Columns: start/end, instantiated, initializationMode, stepComplete,
/// stepInProgress, stepFailed, stepCanceled, terminated, error, fatal. `x` allowed, `.` not,
/// a number: allowed under that note.
const FMI2_CS_MATRIX: &str = "
fmi2GetTypesPlatform              x    x    x    x    x    x    x    x    x    .
fmi2GetVersion                    x    x    x    x    x    x    x    x    x    .
fmi2SetDebugLogging               .    x    x    x    x    x    x    x    x    .
fmi2Instantiate                   x    .    .    .    .    .    .    .    .    .
fmi2FreeInstance                  .    x    x    x    .    x    x    x    x    .
fmi2SetupExperiment               .    x    .    .    .    .    .    .    .    .
fmi2EnterInitializationMode       .    x    .    .    .    .    .    .    .    .
fmi2ExitInitializationMode        .    .    x    .    .    .    .    .    .    .
fmi2Terminate                     .    .    .    x    .    x    .    .    .    .
fmi2Reset                         .    x    x    x    .    x    x    x    x    .
fmi2GetReal                       .    .    2    x    .    8    7    x    7    .
fmi2GetInteger                    .    .    2    x    .    8    7    x    7    .
fmi2GetBoolean                    .    .    2    x    .    8    7    x    7    .
fmi2GetString                     .    .    2    x    .    8    7    x    7    .
fmi2SetReal                       .    1    3    6    .    .    .    .    .    .
fmi2SetInteger                    .    1    3    6    .    .    .    .    .    .
fmi2SetBoolean                    .    1    3    6    .    .    .    .    .    .
fmi2SetString                     .    1    3    6    .    .    .    .    .    .
fmi2GetFMUstate                   .    x    x    x    .    8    7    x    7    .
fmi2SetFMUstate                   .    x    x    x    .    x    x    x    x    .
fmi2FreeFMUstate                  .    x    x    x    .    x    x    x    x    .
fmi2SerializedFMUstateSize        .    x    x    x    .    x    x    x    x    .
fmi2SerializeFMUstate             .    x    x    x    .    x    x    x    x    .
fmi2DeSerializeFMUstate           .    x    x    x    .    x    x    x    x    .
fmi2GetDirectionalDerivative      .    .    x    x    .    8    7    x    7    .
fmi2SetRealInputDerivatives       .    x    x    x    .    .    .    .    .    .
fmi2GetRealOutputDerivatives      .    .    .    x    .    8    x    x    7    .
fmi2DoStep                        .    .    .    x    .    .    .    .    .    .
fmi2CancelStep                    .    .    .    .    x    .    .    .    .    .
fmi2GetStatus                     .    .    .    x    x    x    .    x    .    .
fmi2GetRealStatus                 .    .    .    x    x    x    .    x    .    .
fmi2GetIntegerStatus              .    .    .    x    x    x    .    x    .    .
fmi2GetBooleanStatus              .    .    .    x    x    x    .    x    .    .
fmi2GetStringStatus               .    .    .    x    x    x    .    x    .    .
";

const FMI2_CS_COLUMNS: [Phase; 10] = [
    Phase::StartEnd,
    Phase::Instantiated,
    Phase::InitializationMode,
    Phase::StepComplete,
    Phase::StepInProgress,
    Phase::StepFailed,
    Phase::StepCanceled,
    Phase::Terminated,
    Phase::Error,
    Phase::Fatal,
];

/// The notes under the §4.2.4 matrix.
fn fmi2_cs_note(note: u8) -> Condition {
    match note {
        1 => Condition::InitialExactOrApprox,
        2 => Condition::OutputOrInitialUnknown,
        3 => Condition::InitialExactOrInput,
        6 => Condition::InputOrTunableParameter,
        7 => Condition::DebugOnly,
        8 => Condition::DebugUnlessTerminated,
        _ => panic!("§4.2.4 has no note {note}"),
    }
}

/// FMI 2.0.5 §3.2.3. Columns: start/end, instantiated, initializationMode, eventMode,
/// continuousTimeMode, terminated, error, fatal.
const FMI2_ME_MATRIX: &str = "
fmi2GetTypesPlatform              x    x    x    x    x    x    x    .
fmi2GetVersion                    x    x    x    x    x    x    x    .
fmi2SetDebugLogging               .    x    x    x    x    x    x    .
fmi2Instantiate                   x    .    .    .    .    .    .    .
fmi2FreeInstance                  .    x    x    x    x    x    x    .
fmi2SetupExperiment               .    x    .    .    .    .    .    .
fmi2EnterInitializationMode       .    x    .    .    .    .    .    .
fmi2ExitInitializationMode        .    .    x    .    .    .    .    .
fmi2Terminate                     .    .    .    x    x    .    .    .
fmi2Reset                         .    x    x    x    x    x    x    .
fmi2GetReal                       .    .    2    x    x    x    7    .
fmi2GetInteger                    .    .    2    x    x    x    7    .
fmi2GetBoolean                    .    .    2    x    x    x    7    .
fmi2GetString                     .    .    2    x    x    x    7    .
fmi2SetReal                       .    1    3    4    5    .    .    .
fmi2SetInteger                    .    1    3    4    .    .    .    .
fmi2SetBoolean                    .    1    3    4    .    .    .    .
fmi2SetString                     .    1    3    4    .    .    .    .
fmi2GetFMUstate                   .    x    x    x    x    x    7    .
fmi2SetFMUstate                   .    x    x    x    x    x    x    .
fmi2FreeFMUstate                  .    x    x    x    x    x    x    .
fmi2SerializedFMUstateSize        .    x    x    x    x    x    x    .
fmi2SerializeFMUstate             .    x    x    x    x    x    x    .
fmi2DeSerializeFMUstate           .    x    x    x    x    x    x    .
fmi2GetDirectionalDerivative      .    .    x    x    x    x    7    .
fmi2EnterEventMode                .    .    .    x    x    .    .    .
fmi2NewDiscreteStates             .    .    .    x    .    .    .    .
fmi2EnterContinuousTimeMode       .    .    .    x    .    .    .    .
fmi2CompletedIntegratorStep       .    .    .    .    x    .    .    .
fmi2SetTime                       .    .    .    8    x    .    .    .
fmi2SetContinuousStates           .    .    .    .    x    .    .    .
fmi2GetEventIndicators            .    .    x    x    x    x    7    .
fmi2GetContinuousStates           .    .    x    x    x    x    7    .
fmi2GetDerivatives                .    .    x    x    x    x    7    .
fmi2GetNominalsOfContinuousStates .    x    x    x    x    x    7    .
";

const FMI2_ME_COLUMNS: [Phase; 8] = [
    Phase::StartEnd,
    Phase::Instantiated,
    Phase::InitializationMode,
    Phase::EventMode,
    Phase::ContinuousTimeMode,
    Phase::Terminated,
    Phase::Error,
    Phase::Fatal,
];

/// The notes under the §3.2.3 matrix.
fn fmi2_me_note(note: u8) -> Condition {
    match note {
        1 => Condition::InitialExactOrApprox,
        2 => Condition::OutputOrInitialUnknown,
        3 => Condition::InitialExactOrInput,
        4 => Condition::InputOrTunableParameter,
        5 => Condition::ContinuousInputOrState,
        7 => Condition::DebugOnly,
        8 => Condition::PureDiscreteTime,
        _ => panic!("§3.2.3 has no note {note}"),
    }
}

fn matrix_cells(matrix: &str, columns: &[Phase], note: fn(u8) -> Condition) -> Cells {
    let mut cells = Cells::new();
    for line in matrix.lines().filter(|l| !l.trim().is_empty()) {
        let mut words = line.split_whitespace();
        let f = function(words.next().unwrap());
        let row: Vec<&str> = words.collect();
        assert_eq!(row.len(), columns.len(), "the row of {f}");
        for (cell, &p) in row.iter().zip(columns) {
            let condition = match *cell {
                "." => continue,
                "x" => None,
                number => Some(note(number.parse().unwrap_or_else(|_| panic!("cell {number:?} of {f}")))),
            };
            cells.insert((f, p), condition);
        }
    }
    cells
}

#[test]
fn fmi2_co_simulation_is_the_matrix_of_4_2_4() {
    let cells = matrix_cells(FMI2_CS_MATRIX, &FMI2_CS_COLUMNS, fmi2_cs_note);
    assert_agrees(Interface::Fmi2CoSimulation, &cells, &FMI2_CS_COLUMNS);
}

#[test]
fn fmi2_model_exchange_is_the_matrix_of_3_2_3() {
    let cells = matrix_cells(FMI2_ME_MATRIX, &FMI2_ME_COLUMNS, fmi2_me_note);
    assert_agrees(Interface::Fmi2ModelExchange, &cells, &FMI2_ME_COLUMNS);
}

/// The comparison notices a wrong cell of each kind: one allowed too many, one missing, one
/// with another condition.
#[test]
fn a_wrong_cell_is_found() {
    let mut cells = matrix_cells(FMI2_CS_MATRIX, &FMI2_CS_COLUMNS, fmi2_cs_note);
    cells.insert((Function::Fmi2DoStep, Phase::StepFailed), None);
    cells.remove(&(Function::Fmi2CancelStep, Phase::StepInProgress));
    cells.insert((Function::Fmi2GetReal, Phase::StepCanceled), Some(Condition::DebugUnlessTerminated));
    let found = disagreements(table(Interface::Fmi2CoSimulation), &cells);
    assert_eq!(found.len(), 3, "{found:#?}");
    assert!(found.iter().any(|d| d.contains("rejects fmi2DoStep in stepFailed")), "{found:#?}");
    assert!(found.iter().any(|d| d.contains("allows fmi2CancelStep in stepInProgress")), "{found:#?}");
    assert!(found.iter().any(|d| d.contains("fmi2GetReal in stepCanceled under Some(DebugOnly)")), "{found:#?}");
}

// ---- FMI 3.0: the lists --------------------------------------------------------------------

/// The "Allowed Function Calls" of FMI 3.0.2, state by state, in the order and wording of the
/// text. `[CS]`/`[ME]` marks what the text gives one interface only ("Not allowed in
/// Co-Simulation …", "in Model Exchange only", a state of one interface's chapter); a name in
/// parentheses is the condition the text puts on the call. Lines marked `(erratum)` were added
/// by modelica/fmi-standard#2174 after 3.0.2; `(clock table)` comes from the table of Clock
/// types in §2.2.8, which allows what the Event Mode list leaves out.
const FMI3_LISTS: &str = "
always:
    fmi3GetVersion
start/end:
    fmi3InstantiateModelExchange [ME], fmi3InstantiateCoSimulation [CS]
FMU State Settable:
    fmi3SetDebugLogging, fmi3Reset, fmi3FreeInstance,
    fmi3GetFMUState, fmi3SetFMUState, fmi3FreeFMUState,
    fmi3SerializedFMUStateSize, fmi3SerializeFMUState, fmi3DeserializeFMUState
Instantiated:
    fmi3Set{VariableType} (InitialExactOrApprox),
    fmi3Get{VariableType} (erratum),
    fmi3EnterConfigurationMode (HasStructuralParameters),
    fmi3GetNumberOfContinuousStates [ME], fmi3GetNumberOfEventIndicators [ME],
    fmi3EnterInitializationMode,
    fmi3GetNumberOfVariableDependencies (erratum), fmi3GetVariableDependencies (erratum)
Initialization Mode:
    fmi3Set{VariableType} (InitialExact),
    fmi3Get{VariableType},
    fmi3GetContinuousStateDerivatives [ME], fmi3GetContinuousStates [ME],
    fmi3GetNominalsOfContinuousStates [ME],
    fmi3GetDirectionalDerivative, fmi3GetAdjointDerivative,
    fmi3GetEventIndicators [ME],
    fmi3GetShiftDecimal, fmi3GetShiftFraction,
    fmi3GetIntervalDecimal, fmi3GetIntervalFraction,
    fmi3SetShiftDecimal, fmi3SetShiftFraction,
    fmi3SetIntervalDecimal, fmi3SetIntervalFraction,
    fmi3ExitInitializationMode,
    fmi3GetNumberOfVariableDependencies (erratum), fmi3GetVariableDependencies (erratum)
Initialized:
    fmi3GetNominalsOfContinuousStates [ME],
    fmi3Terminate
Event Mode:
    fmi3Set{VariableType} [CS] (InputOrTunableParameter),
    fmi3Set{VariableType} [ME] (InputTunableParameterOrState),
    fmi3Get{VariableType},
    fmi3SetClock, fmi3GetClock,
    fmi3GetIntervalDecimal, fmi3GetIntervalFraction,
    fmi3SetIntervalDecimal (TunableClock) (clock table), fmi3SetIntervalFraction (TunableClock) (clock table),
    fmi3GetDirectionalDerivative, fmi3GetAdjointDerivative,
    fmi3GetContinuousStates [ME], fmi3GetContinuousStateDerivatives [ME], fmi3GetEventIndicators [ME],
    fmi3GetNumberOfContinuousStates [ME], fmi3GetNumberOfEventIndicators [ME],
    fmi3EvaluateDiscreteStates (ProvidesEvaluateDiscreteStates),
    fmi3UpdateDiscreteStates,
    fmi3EnterConfigurationMode [ME] (HasTunableStructuralParameters),
    fmi3EnterContinuousTimeMode [ME],
    fmi3EnterStepMode [CS],
    fmi3GetNumberOfVariableDependencies (erratum), fmi3GetVariableDependencies (erratum)
Configuration Mode:
    fmi3Set{VariableType} (StructuralParameter),
    fmi3ExitConfigurationMode
Reconfiguration Mode:
    fmi3ExitConfigurationMode,
    fmi3Set{VariableType} (TunableStructuralParameter)
Terminated:
    fmi3Get{VariableType},
    fmi3GetContinuousStateDerivatives [ME], fmi3GetContinuousStates [ME],
    fmi3GetNominalsOfContinuousStates [ME], fmi3GetEventIndicators [ME],
    fmi3GetDirectionalDerivative, fmi3GetAdjointDerivative,
    fmi3GetOutputDerivatives [CS],
    fmi3GetNumberOfVariableDependencies (erratum), fmi3GetVariableDependencies (erratum)
Continuous-Time Mode [ME]:
    fmi3SetTime,
    fmi3Set{VariableType} (ContinuousInputOrState),
    fmi3Get{VariableType},
    fmi3SetContinuousStates,
    fmi3GetContinuousStates, fmi3GetContinuousStateDerivatives, fmi3GetEventIndicators,
    fmi3CompletedIntegratorStep,
    fmi3EnterEventMode,
    fmi3GetDirectionalDerivative, fmi3GetAdjointDerivative,
    fmi3GetNumberOfVariableDependencies (erratum), fmi3GetVariableDependencies (erratum)
Step Mode [CS]:
    fmi3Set{VariableType} (InputOrTunableParameter),
    fmi3Get{VariableType},
    fmi3GetOutputDerivatives,
    fmi3GetDirectionalDerivative, fmi3GetAdjointDerivative,
    fmi3DoStep,
    fmi3EnterEventMode (EventModeUsed),
    fmi3EnterConfigurationMode (HasTunableStructuralParameters),
    fmi3GetNumberOfVariableDependencies (erratum), fmi3GetVariableDependencies (erratum)
Intermediate Update Mode [CS]:
    fmi3Get{VariableType} (IntermediateGet),
    fmi3GetOutputDerivatives (IntermediateGet),
    fmi3Set{VariableType} (IntermediateSet),
    fmi3GetNumberOfVariableDependencies (erratum), fmi3GetVariableDependencies (erratum)
";

/// The types of fmi3Get{VariableType} and fmi3Set{VariableType} (§2.2.7.2).
const VARIABLE_TYPES: [&str; 13] = [
    "Float32", "Float64", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64", "UInt64", "Boolean",
    "String", "Binary",
];

/// The states a heading of [`FMI3_LISTS`] stands for in `interface`, as the three diagrams draw
/// them: "FMU State Settable" encloses Instantiated, Initialization Mode, "Initialized" and
/// Terminated; "Initialized" encloses Event Mode and Step Mode or Continuous-Time Mode;
/// Configuration Mode, Reconfiguration Mode and Intermediate Update Mode lie outside both.
fn fmi3_states(heading: &str, interface: Interface) -> Vec<Phase> {
    let running = match interface {
        Interface::Fmi3CoSimulation => Phase::StepMode,
        _ => Phase::ContinuousTimeMode,
    };
    match heading {
        "always" => fmi3_machine(interface),
        "start/end" => vec![Phase::StartEnd],
        "FMU State Settable" => {
            let mut states = vec![Phase::Instantiated, Phase::InitializationMode, Phase::Terminated];
            states.extend(fmi3_states("Initialized", interface));
            states
        }
        "Initialized" => vec![Phase::EventMode, running],
        "Instantiated" => vec![Phase::Instantiated],
        "Initialization Mode" => vec![Phase::InitializationMode],
        "Event Mode" => vec![Phase::EventMode],
        "Configuration Mode" => vec![Phase::ConfigurationMode],
        "Reconfiguration Mode" => vec![Phase::ReconfigurationMode],
        "Terminated" => vec![Phase::Terminated],
        "Continuous-Time Mode" => vec![Phase::ContinuousTimeMode],
        "Step Mode" => vec![Phase::StepMode],
        "Intermediate Update Mode" => vec![Phase::IntermediateUpdateMode],
        _ => panic!("no state {heading:?}"),
    }
}

/// The states of an FMI 3.0 machine, with the pseudo states before instantiation and after
/// fmi3Fatal.
fn fmi3_machine(interface: Interface) -> Vec<Phase> {
    let mut states = vec![Phase::StartEnd, Phase::Instantiated, Phase::ConfigurationMode, Phase::InitializationMode];
    states.extend(match interface {
        Interface::Fmi3CoSimulation => {
            vec![Phase::EventMode, Phase::StepMode, Phase::IntermediateUpdateMode, Phase::ReconfigurationMode]
        }
        _ => vec![Phase::EventMode, Phase::ContinuousTimeMode, Phase::ReconfigurationMode],
    });
    states.extend([Phase::Terminated, Phase::Fatal]);
    states
}

/// Whether `[CS]`/`[ME]` in `text` excludes `interface`.
fn excluded(text: &str, interface: Interface) -> bool {
    let other = if interface == Interface::Fmi3CoSimulation { "[ME]" } else { "[CS]" };
    text.contains(other)
}

/// A condition by its Rust name, as [`FMI3_LISTS`] writes it.
fn condition(name: &str) -> Condition {
    Condition::ALL.into_iter().find(|c| format!("{c:?}") == name).unwrap_or_else(|| panic!("no condition {name}"))
}

fn list_cells(interface: Interface) -> Cells {
    // A heading starts a line and ends with ':'; its entries run to the next heading.
    let mut sections: Vec<(&str, String)> = Vec::new();
    for line in FMI3_LISTS.lines().filter(|l| !l.trim().is_empty()) {
        match line.strip_suffix(':').filter(|_| !line.starts_with(' ')) {
            Some(heading) => sections.push((heading, String::new())),
            None => sections.last_mut().expect("entries under a heading").1.push_str(line),
        }
    }
    let mut cells = Cells::new();
    for (heading, entries) in sections.iter().filter(|(heading, _)| !excluded(heading, interface)) {
        let states = fmi3_states(heading.split(" [").next().unwrap(), interface);
        for entry in entries.split(',').map(str::trim).filter(|entry| !excluded(entry, interface)) {
            let mut words = entry.split_whitespace();
            let called = words.next().unwrap();
            let condition =
                words.filter_map(|w| w.strip_prefix('(')?.strip_suffix(')')).find(|w| *w != "erratum").map(condition);
            let functions: Vec<Function> = match called.split_once("{VariableType}") {
                Some((prefix, "")) => VARIABLE_TYPES.iter().map(|t| function(&format!("{prefix}{t}"))).collect(),
                _ => vec![function(called)],
            };
            for f in functions {
                for &p in &states {
                    if let Some(before) = cells.insert((f, p), condition) {
                        assert_eq!(before, condition, "{interface}: {f} in {p} listed twice with different conditions");
                    }
                }
            }
        }
    }
    cells
}

#[test]
fn fmi3_co_simulation_is_the_lists_of_2_3_and_4_2() {
    let interface = Interface::Fmi3CoSimulation;
    assert_agrees(interface, &list_cells(interface), &fmi3_machine(interface));
}

#[test]
fn fmi3_model_exchange_is_the_lists_of_2_3_and_3_2() {
    let interface = Interface::Fmi3ModelExchange;
    assert_agrees(interface, &list_cells(interface), &fmi3_machine(interface));
}

/// The lists are read as meant: a heading's entries land in its states only, a tag excludes
/// the other interface, and a super state reaches every state it encloses.
#[test]
fn the_fmi3_lists_are_read_as_meant() {
    let cs = list_cells(Interface::Fmi3CoSimulation);
    let me = list_cells(Interface::Fmi3ModelExchange);
    assert_eq!(cs.get(&(Function::Fmi3DoStep, Phase::StepMode)), Some(&None));
    assert!(!me.contains_key(&(Function::Fmi3DoStep, Phase::StepMode)));
    assert!(!cs.contains_key(&(Function::Fmi3GetContinuousStates, Phase::EventMode)));
    assert_eq!(me.get(&(Function::Fmi3GetContinuousStates, Phase::EventMode)), Some(&None));
    assert_eq!(cs.get(&(Function::Fmi3Terminate, Phase::StepMode)), Some(&None));
    assert!(!cs.contains_key(&(Function::Fmi3Terminate, Phase::IntermediateUpdateMode)));
    assert_eq!(me.get(&(Function::Fmi3SetBinary, Phase::Instantiated)), Some(&Some(Condition::InitialExactOrApprox)));
    assert_eq!(cs.get(&(Function::Fmi3SetInt8, Phase::EventMode)), Some(&Some(Condition::InputOrTunableParameter)));
    let state_too = Some(&Some(Condition::InputTunableParameterOrState));
    assert_eq!(me.get(&(Function::Fmi3SetInt8, Phase::EventMode)), state_too);
    assert!(!me.contains_key(&(Function::Fmi3InstantiateCoSimulation, Phase::StartEnd)));
    assert_eq!(cs.get(&(Function::Fmi3GetVersion, Phase::Fatal)), Some(&None));
    assert!(!cs.contains_key(&(Function::Fmi3FreeInstance, Phase::ConfigurationMode)));
}

/// Condition::ALL, by which the lists name conditions, holds every condition a table uses.
#[test]
fn every_condition_of_the_tables_is_listed() {
    for interface in Interface::ALL {
        for &f in Function::ALL {
            for p in Phase::ALL {
                if let Some(c) = table(interface).condition(f, p) {
                    assert!(Condition::ALL.contains(&c), "{c:?} ({interface}, {f} in {p}) is not in Condition::ALL");
                }
            }
        }
    }
}

// ---- Transitions ---------------------------------------------------------------------------

const PLAIN: TransitionContext = TransitionContext { event_mode_used: false, restored_phase: None };
const EVENTS: TransitionContext = TransitionContext { event_mode_used: true, restored_phase: None };

const fn restoring(phase: Phase) -> TransitionContext {
    TransitionContext { event_mode_used: false, restored_phase: Some(phase) }
}

/// The arrows of the state machine figures (FMI 2.0.5 §3.2.3 and §4.2.4, FMI 3.0.2 §2.3, §3.2
/// and §4.2) and the status rules (FMI 2.0.5 §2.1.3, FMI 3.0.2 §2.2.4): from, call, status,
/// context, to.
#[test]
fn calls_lead_where_the_figures_say() {
    use Function::*;
    use Interface::*;
    use Phase::*;
    use Status::{Discard, Error as Failed, Fatal as Lost, Ok, Warning};
    #[rustfmt::skip]
    let arrows: &[(Interface, Phase, Function, Status, TransitionContext, Phase)] = &[
        (Fmi2CoSimulation, StartEnd, Fmi2Instantiate, Ok, PLAIN, Instantiated),
        // fmi2Instantiate returned NULL: there is no instance.
        (Fmi2CoSimulation, StartEnd, Fmi2Instantiate, Failed, PLAIN, StartEnd),
        (Fmi2CoSimulation, Instantiated, Fmi2SetupExperiment, Ok, PLAIN, Instantiated),
        (Fmi2CoSimulation, Instantiated, Fmi2EnterInitializationMode, Ok, PLAIN, InitializationMode),
        (Fmi2CoSimulation, InitializationMode, Fmi2ExitInitializationMode, Ok, PLAIN, StepComplete),
        (Fmi2CoSimulation, StepComplete, Fmi2DoStep, Ok, PLAIN, StepComplete),
        (Fmi2CoSimulation, StepComplete, Fmi2DoStep, Warning, PLAIN, StepComplete),
        (Fmi2CoSimulation, StepComplete, Fmi2DoStep, Discard, PLAIN, StepFailed),
        (Fmi2CoSimulation, StepComplete, Fmi2DoStep, Failed, PLAIN, Error),
        (Fmi2CoSimulation, StepComplete, Fmi2DoStep, Lost, PLAIN, Fatal),
        (Fmi2CoSimulation, StepComplete, Fmi2SetReal, Discard, PLAIN, StepComplete),
        (Fmi2CoSimulation, StepFailed, Fmi2Terminate, Ok, PLAIN, Terminated),
        (Fmi2CoSimulation, StepComplete, Fmi2Terminate, Ok, PLAIN, Terminated),
        (Fmi2CoSimulation, StepFailed, Fmi2SetFMUstate, Ok, restoring(StepComplete), StepComplete),
        (Fmi2CoSimulation, Terminated, Fmi2Reset, Ok, PLAIN, Instantiated),
        (Fmi2CoSimulation, Terminated, Fmi2GetReal, Failed, PLAIN, Error),
        (Fmi2CoSimulation, Error, Fmi2Reset, Ok, PLAIN, Instantiated),
        (Fmi2CoSimulation, Error, Fmi2FreeInstance, Ok, PLAIN, StartEnd),
        (Fmi2CoSimulation, StepCanceled, Fmi2FreeInstance, Ok, PLAIN, StartEnd),
        // A call the phase does not allow moves nothing but by its status.
        (Fmi2CoSimulation, Instantiated, Fmi2DoStep, Ok, PLAIN, Instantiated),
        (Fmi2CoSimulation, Instantiated, Fmi2DoStep, Failed, PLAIN, Error),
        (Fmi2ModelExchange, InitializationMode, Fmi2ExitInitializationMode, Ok, PLAIN, EventMode),
        (Fmi2ModelExchange, EventMode, Fmi2NewDiscreteStates, Ok, PLAIN, EventMode),
        (Fmi2ModelExchange, EventMode, Fmi2EnterContinuousTimeMode, Ok, PLAIN, ContinuousTimeMode),
        (Fmi2ModelExchange, ContinuousTimeMode, Fmi2CompletedIntegratorStep, Ok, PLAIN, ContinuousTimeMode),
        (Fmi2ModelExchange, ContinuousTimeMode, Fmi2EnterEventMode, Ok, PLAIN, EventMode),
        (Fmi2ModelExchange, EventMode, Fmi2EnterEventMode, Ok, PLAIN, EventMode),
        (Fmi2ModelExchange, ContinuousTimeMode, Fmi2Terminate, Ok, PLAIN, Terminated),
        (Fmi2ModelExchange, ContinuousTimeMode, Fmi2GetDerivatives, Failed, PLAIN, Error),
        (Fmi2ModelExchange, ContinuousTimeMode, Fmi2SetContinuousStates, Discard, PLAIN, ContinuousTimeMode),
        (Fmi2ModelExchange, Error, Fmi2Reset, Ok, PLAIN, Instantiated),
        (Fmi3CoSimulation, StartEnd, Fmi3InstantiateCoSimulation, Ok, PLAIN, Instantiated),
        (Fmi3CoSimulation, StartEnd, Fmi3InstantiateCoSimulation, Failed, PLAIN, StartEnd),
        (Fmi3CoSimulation, Instantiated, Fmi3EnterConfigurationMode, Ok, PLAIN, ConfigurationMode),
        (Fmi3CoSimulation, ConfigurationMode, Fmi3ExitConfigurationMode, Ok, PLAIN, Instantiated),
        (Fmi3CoSimulation, ConfigurationMode, Fmi3SetUInt64, Failed, PLAIN, Terminated),
        (Fmi3CoSimulation, Instantiated, Fmi3EnterInitializationMode, Ok, PLAIN, InitializationMode),
        (Fmi3CoSimulation, InitializationMode, Fmi3ExitInitializationMode, Ok, PLAIN, StepMode),
        (Fmi3CoSimulation, InitializationMode, Fmi3ExitInitializationMode, Ok, EVENTS, EventMode),
        (Fmi3CoSimulation, EventMode, Fmi3UpdateDiscreteStates, Ok, EVENTS, EventMode),
        (Fmi3CoSimulation, EventMode, Fmi3EnterStepMode, Ok, EVENTS, StepMode),
        (Fmi3CoSimulation, StepMode, Fmi3DoStep, Ok, PLAIN, StepMode),
        (Fmi3CoSimulation, StepMode, Fmi3DoStep, Discard, PLAIN, StepMode),
        (Fmi3CoSimulation, StepMode, Fmi3DoStep, Failed, PLAIN, Terminated),
        (Fmi3CoSimulation, StepMode, Fmi3DoStep, Lost, PLAIN, Fatal),
        (Fmi3CoSimulation, StepMode, Fmi3EnterEventMode, Ok, EVENTS, EventMode),
        (Fmi3CoSimulation, StepMode, Fmi3EnterConfigurationMode, Ok, PLAIN, ReconfigurationMode),
        (Fmi3CoSimulation, ReconfigurationMode, Fmi3ExitConfigurationMode, Ok, PLAIN, StepMode),
        (Fmi3CoSimulation, ReconfigurationMode, Fmi3SetInt32, Failed, PLAIN, Terminated),
        (Fmi3CoSimulation, StepMode, Fmi3SetFMUState, Ok, restoring(EventMode), EventMode),
        (Fmi3CoSimulation, StepMode, Fmi3SetFMUState, Ok, PLAIN, StepMode),
        (Fmi3CoSimulation, StepMode, Fmi3Terminate, Ok, PLAIN, Terminated),
        (Fmi3CoSimulation, EventMode, Fmi3Terminate, Ok, EVENTS, Terminated),
        (Fmi3CoSimulation, Terminated, Fmi3GetFloat64, Failed, PLAIN, Terminated),
        (Fmi3CoSimulation, Terminated, Fmi3Reset, Ok, PLAIN, Instantiated),
        (Fmi3CoSimulation, Terminated, Fmi3FreeInstance, Ok, PLAIN, StartEnd),
        (Fmi3CoSimulation, Instantiated, Fmi3DoStep, Ok, PLAIN, Instantiated),
        (Fmi3ModelExchange, StartEnd, Fmi3InstantiateModelExchange, Ok, PLAIN, Instantiated),
        // Model Exchange always enters Event Mode after initialization.
        (Fmi3ModelExchange, InitializationMode, Fmi3ExitInitializationMode, Ok, PLAIN, EventMode),
        (Fmi3ModelExchange, EventMode, Fmi3EnterContinuousTimeMode, Ok, PLAIN, ContinuousTimeMode),
        (Fmi3ModelExchange, ContinuousTimeMode, Fmi3CompletedIntegratorStep, Ok, PLAIN, ContinuousTimeMode),
        (Fmi3ModelExchange, ContinuousTimeMode, Fmi3EnterEventMode, Ok, PLAIN, EventMode),
        (Fmi3ModelExchange, EventMode, Fmi3EnterConfigurationMode, Ok, PLAIN, ReconfigurationMode),
        (Fmi3ModelExchange, ReconfigurationMode, Fmi3ExitConfigurationMode, Ok, PLAIN, EventMode),
        (Fmi3ModelExchange, ContinuousTimeMode, Fmi3Terminate, Ok, PLAIN, Terminated),
        (Fmi3ModelExchange, ContinuousTimeMode, Fmi3GetContinuousStateDerivatives, Discard, PLAIN, ContinuousTimeMode),
        (Fmi3ModelExchange, ContinuousTimeMode, Fmi3SetTime, Failed, PLAIN, Terminated),
        (Fmi3ModelExchange, Terminated, Fmi3Reset, Ok, PLAIN, Instantiated),
    ];
    let wrong: Vec<String> = arrows
        .iter()
        .filter_map(|&(interface, from, call, status, context, to)| {
            let reached = table(interface).after(call, from, status, &context);
            (reached != to)
                .then(|| format!("{interface}: {call} in {from} returning {status:?} led to {reached}, not {to}"))
        })
        .collect();
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// The transitions the FMU takes by itself: fmi2Pending and the end of an asynchronous step in
/// FMI 2.0 CS, fmi3IntermediateUpdateCallback in FMI 3.0 CS.
#[test]
fn the_fmu_moves_by_itself_only_where_the_figures_say() {
    use Interface::*;
    use Phase::*;
    let cases = [
        (Fmi2CoSimulation, StepComplete, Internal::StepPending, Some(StepInProgress)),
        (Fmi2CoSimulation, StepInProgress, Internal::StepFinished(Status::Ok), Some(StepComplete)),
        (Fmi2CoSimulation, StepInProgress, Internal::StepFinished(Status::Discard), Some(StepFailed)),
        (Fmi2CoSimulation, StepInProgress, Internal::StepFinished(Status::Error), Some(Error)),
        (Fmi2CoSimulation, StepFailed, Internal::StepPending, None),
        (Fmi2ModelExchange, EventMode, Internal::StepPending, None),
        (Fmi3CoSimulation, StepMode, Internal::IntermediateUpdate, Some(IntermediateUpdateMode)),
        (Fmi3CoSimulation, IntermediateUpdateMode, Internal::IntermediateUpdateReturned, Some(StepMode)),
        (Fmi3CoSimulation, EventMode, Internal::IntermediateUpdate, None),
        (Fmi3ModelExchange, ContinuousTimeMode, Internal::IntermediateUpdate, None),
    ];
    for (interface, from, what, to) in cases {
        assert_eq!(table(interface).after_internal(from, what), to, "{interface}: {what:?} in {from}");
    }
    assert_eq!(
        table(Fmi2CoSimulation).after(Function::Fmi2CancelStep, StepInProgress, Status::Ok, &PLAIN),
        StepCanceled
    );
}

#[test]
fn a_refused_call_names_the_phases_that_allow_it() {
    let message = table(Interface::Fmi2CoSimulation).check(Function::Fmi2DoStep, Phase::Instantiated).unwrap_err();
    assert_eq!(message.to_string(), "fmi2DoStep is not allowed in phase instantiated (allowed: stepComplete)");
    let message = table(Interface::Fmi3ModelExchange).check(Function::Fmi3DoStep, Phase::EventMode).unwrap_err();
    assert_eq!(
        message.to_string(),
        "fmi3DoStep is not allowed in phase EventMode (not a function of FMI 3.0 Model Exchange)"
    );
    assert!(table(Interface::Fmi3CoSimulation).check(Function::Fmi3DoStep, Phase::StepMode).is_ok());
}
