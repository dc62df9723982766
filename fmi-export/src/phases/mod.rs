//! The state machines of the four FMI interfaces as data: for every function, the phases in
//! which an importer may call it (and under which condition), and the phase it leads to.
//!
//! | interface | table | follows |
//! |---|---|---|
//! | FMI 2.0 Co-Simulation | `fmi2.rs` `CO_SIMULATION` | FMI 2.0.5 §4.2.4, the table "allowed function calls" and the state machine figure |
//! | FMI 2.0 Model Exchange | `fmi2.rs` `MODEL_EXCHANGE` | FMI 2.0.5 §3.2.3, the table and the state machine figure |
//! | FMI 3.0 Co-Simulation | `fmi3.rs` `CO_SIMULATION` | FMI 3.0.2 §2.3 (common states, Configuration and Reconfiguration Mode, Event Mode) and §4.2 (Step Mode, Intermediate Update Mode), the diagrams of both |
//! | FMI 3.0 Model Exchange | `fmi3.rs` `MODEL_EXCHANGE` | FMI 3.0.2 §2.3 and §3.2 (Continuous-Time Mode), the diagrams of both |
//!
//! FMI 2.0 gives a matrix (function × state); FMI 3.0 gives, for every state and super state,
//! a list of "Allowed Function Calls" and a UML diagram whose super states ("FMU State
//! Settable", "Initialized") contribute their functions to every state they enclose. Where
//! the text is silent, unclear or contradicts itself, each table says what it chose (see the
//! module docs of `fmi2.rs` and `fmi3.rs`).
//!
//! What a table does not decide: the numbered conditions of the FMI 2.0 matrix and the
//! restrictions of the FMI 3.0 lists ("only for variables with …") are given as a
//! [`Condition`] per cell for the layer to check against the variable; sequencing rules inside a
//! phase (FMI 2.0 CS §4.2.4 and FMI 3.0 Step Mode: no get after a set without a step in between)
//! are not phases and are not here; nor are the capability flags that allow a function at all
//! (canGetAndSetFMUState, providesDirectionalDerivative…), nor FMI 3.0's rule that a clocked
//! variable is read and written only while its Clock is active.
//!
//! Transitions: a call that returns [`Status::Ok`] or [`Status::Warning`] takes its
//! function's transition (FMI 3.0 §2.3: "the transition is taken if the function call returns
//! successfully"); [`Status::Discard`] leaves the phase as it was (FMI 3.0 §2.2.4: "the FMU is in
//! the same state as before the call"), except fmi2DoStep, which then leads to stepFailed;
//! [`Status::Error`] leads to the error phase of FMI 2.0 and to Terminated in FMI 3.0 (§2.3
//! "FMU State Settable"); [`Status::Fatal`] leads to the fatal phase, where nothing may be
//! called but fmi3GetVersion, which needs no instance. A layer that keeps a refused call free of effects (this project's convention for
//! bad calls) simply does not ask [`PhaseTable::after`] about the refusal.

mod fmi2;
mod fmi3;
mod function;

use crate::status::Status;
use std::fmt;

pub use function::Function;

/// The four interfaces of FMI 2.0 and FMI 3.0 that the layer serves (FMI 3.0 Scheduled
/// Execution is not one of them: its functions are in [`Function`] and allowed nowhere).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Interface {
    Fmi2CoSimulation,
    Fmi2ModelExchange,
    Fmi3CoSimulation,
    Fmi3ModelExchange,
}

impl Interface {
    pub const ALL: [Interface; 4] = [
        Interface::Fmi2CoSimulation,
        Interface::Fmi2ModelExchange,
        Interface::Fmi3CoSimulation,
        Interface::Fmi3ModelExchange,
    ];

    pub fn is_fmi3(self) -> bool {
        matches!(self, Interface::Fmi3CoSimulation | Interface::Fmi3ModelExchange)
    }
}

impl fmt::Display for Interface {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Interface::Fmi2CoSimulation => "FMI 2.0 Co-Simulation",
            Interface::Fmi2ModelExchange => "FMI 2.0 Model Exchange",
            Interface::Fmi3CoSimulation => "FMI 3.0 Co-Simulation",
            Interface::Fmi3ModelExchange => "FMI 3.0 Model Exchange",
        })
    }
}

/// The states of the four state machines, united. Which of them an interface has is
/// [`PhaseTable::phases`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Phase {
    /// Before fmi2Instantiate/fmi3Instantiate… and after fmi2FreeInstance/fmi3FreeInstance
    /// (the column "start, end" of the FMI 2.0 tables; the initial and final pseudo states of
    /// the FMI 3.0 diagrams).
    StartEnd,
    Instantiated,
    /// FMI 3.0: structural parameters may be set, before initialization.
    ConfigurationMode,
    InitializationMode,
    /// FMI 2.0 CS: the last fmi2DoStep completed (or initialization has just ended).
    StepComplete,
    /// FMI 2.0 CS: fmi2DoStep returned fmi2Pending and runs on.
    StepInProgress,
    /// FMI 2.0 CS: fmi2DoStep returned fmi2Discard.
    StepFailed,
    /// FMI 2.0 CS: an asynchronous step was canceled by fmi2CancelStep.
    StepCanceled,
    EventMode,
    ContinuousTimeMode,
    /// FMI 3.0 CS: between communication points and events.
    StepMode,
    /// FMI 3.0 CS: inside fmi3IntermediateUpdateCallback, called by the FMU during fmi3DoStep.
    IntermediateUpdateMode,
    /// FMI 3.0: tunable structural parameters may be set, during the simulation.
    ReconfigurationMode,
    Terminated,
    /// FMI 2.0: a function returned fmi2Error (FMI 3.0 goes to Terminated instead).
    Error,
    /// A function returned fmi2Fatal/fmi3Fatal: "the importer must not call any other function
    /// for any instance of the FMU" (FMI 3.0 §2.2.4; FMI 2.0 §2.1.3 alike).
    Fatal,
}

impl Phase {
    pub const ALL: [Phase; 16] = [
        Phase::StartEnd,
        Phase::Instantiated,
        Phase::ConfigurationMode,
        Phase::InitializationMode,
        Phase::StepComplete,
        Phase::StepInProgress,
        Phase::StepFailed,
        Phase::StepCanceled,
        Phase::EventMode,
        Phase::ContinuousTimeMode,
        Phase::StepMode,
        Phase::IntermediateUpdateMode,
        Phase::ReconfigurationMode,
        Phase::Terminated,
        Phase::Error,
        Phase::Fatal,
    ];

    /// The name as the standard of `interface` writes it: FMI 2.0 names its states in
    /// lower camel case ("stepComplete", "initializationMode"), FMI 3.0 in upper camel case
    /// ("StepMode", "InitializationMode").
    pub fn name(self, interface: Interface) -> &'static str {
        if interface.is_fmi3() {
            self.fmi3_name().unwrap_or_else(|| self.fmi2_name().unwrap_or("?"))
        } else {
            self.fmi2_name().unwrap_or_else(|| self.fmi3_name().unwrap_or("?"))
        }
    }

    fn fmi2_name(self) -> Option<&'static str> {
        Some(match self {
            Phase::StartEnd => "start/end",
            Phase::Instantiated => "instantiated",
            Phase::InitializationMode => "initializationMode",
            Phase::StepComplete => "stepComplete",
            Phase::StepInProgress => "stepInProgress",
            Phase::StepFailed => "stepFailed",
            Phase::StepCanceled => "stepCanceled",
            Phase::EventMode => "eventMode",
            Phase::ContinuousTimeMode => "continuousTimeMode",
            Phase::Terminated => "terminated",
            Phase::Error => "error",
            Phase::Fatal => "fatal",
            Phase::ConfigurationMode | Phase::StepMode | Phase::IntermediateUpdateMode | Phase::ReconfigurationMode => {
                return None
            }
        })
    }

    fn fmi3_name(self) -> Option<&'static str> {
        Some(match self {
            Phase::StartEnd => "start/end",
            Phase::Instantiated => "Instantiated",
            Phase::ConfigurationMode => "ConfigurationMode",
            Phase::InitializationMode => "InitializationMode",
            Phase::EventMode => "EventMode",
            Phase::ContinuousTimeMode => "ContinuousTimeMode",
            Phase::StepMode => "StepMode",
            Phase::IntermediateUpdateMode => "IntermediateUpdateMode",
            Phase::ReconfigurationMode => "ReconfigurationMode",
            Phase::Terminated => "Terminated",
            Phase::Fatal => "Fatal",
            Phase::StepComplete | Phase::StepInProgress | Phase::StepFailed | Phase::StepCanceled | Phase::Error => {
                return None
            }
        })
    }

    const fn bit(self) -> u32 {
        1 << self as u32
    }
}

/// Without an interface: FMI 3.0's spelling for the phases FMI 3.0 has, FMI 2.0's for the
/// others. Messages about a call use [`Phase::name`] with the instance's interface.
impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name(Interface::Fmi3CoSimulation))
    }
}

impl fmt::Debug for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

/// A set of phases.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct PhaseSet(u32);

impl PhaseSet {
    pub const EMPTY: PhaseSet = PhaseSet(0);

    pub const fn of(phases: &[Phase]) -> PhaseSet {
        let mut bits = 0;
        let mut i = 0;
        while i < phases.len() {
            bits |= phases[i].bit();
            i += 1;
        }
        PhaseSet(bits)
    }

    pub const fn union(self, other: PhaseSet) -> PhaseSet {
        PhaseSet(self.0 | other.0)
    }

    pub const fn contains(self, phase: Phase) -> bool {
        self.0 & phase.bit() != 0
    }

    pub const fn is_subset_of(self, other: PhaseSet) -> bool {
        self.0 & !other.0 == 0
    }

    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The phases in the order of [`Phase::ALL`].
    pub fn iter(self) -> impl Iterator<Item = Phase> {
        Phase::ALL.into_iter().filter(move |p| self.contains(*p))
    }
}

impl fmt::Debug for PhaseSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_set().entries(self.iter()).finish()
    }
}

/// The condition under which a call is allowed in a phase, where the standard allows it only
/// for some variables, some FMUs or some importers. The table only records it; the layer checks
/// it against the model description and the instantiation arguments.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Condition {
    /// FMI 2.0 note 1, FMI 3.0 Instantiated: a variable with variability ≠ "constant" that has
    /// initial = "exact" or "approx".
    InitialExactOrApprox,
    /// FMI 2.0 note 2: a variable with causality = "output" or listed under
    /// `<ModelStructure><InitialUnknowns>`.
    OutputOrInitialUnknown,
    /// FMI 2.0 note 3: a variable with variability ≠ "constant" that has initial = "exact", or
    /// causality = "input".
    InitialExactOrInput,
    /// FMI 3.0 Initialization Mode: a variable with variability ≠ "constant" and
    /// initial = "exact" (inputs, parameters and states with initial = "exact" included).
    InitialExact,
    /// FMI 2.0 notes 4 (ME) and 6 (CS), FMI 3.0 Step Mode and CS Event Mode: a variable with
    /// causality = "input", or causality = "parameter" and variability = "tunable".
    InputOrTunableParameter,
    /// FMI 3.0 ME Event Mode: an input, a tunable parameter, or a continuous-time state with
    /// reinit = false (the state "in Model Exchange only", as the erratum after 3.0.2 says).
    InputTunableParameterOrState,
    /// FMI 2.0 note 5, FMI 3.0 Continuous-Time Mode: an input with variability = "continuous",
    /// or a continuous-time state (in FMI 3.0 only Float32/Float64 variables, §2.4.7.4).
    ContinuousInputOrState,
    /// FMI 2.0 note 7: always, but the values retrieved are for debugging only.
    DebugOnly,
    /// FMI 2.0 CS note 8: always, but unless the status is fmi2Terminated the values retrieved
    /// are for debugging only.
    DebugUnlessTerminated,
    /// FMI 2.0 ME note 8: only for a pure discrete-time FMU, after fmi2NewDiscreteStates
    /// returned newDiscreteStatesNeeded = false at least once.
    PureDiscreteTime,
    /// FMI 3.0 Configuration Mode: a structural parameter (variability "fixed" or "tunable").
    StructuralParameter,
    /// FMI 3.0 Reconfiguration Mode: a structural parameter with variability = "tunable".
    TunableStructuralParameter,
    /// FMI 3.0 Intermediate Update Mode, fmi3Get… and fmi3GetOutputDerivatives: only variables
    /// with intermediateUpdate = "true" (continuous, so Float32/Float64) named in
    /// requiredIntermediateVariables, and only when the callback said
    /// intermediateVariableGetAllowed.
    IntermediateGet,
    /// FMI 3.0 Intermediate Update Mode, fmi3Set…: only continuous inputs with
    /// intermediateUpdate = "true" named in requiredIntermediateVariables, and only when the
    /// callback said intermediateVariableSetRequested.
    IntermediateSet,
    /// FMI 3.0 CS fmi3EnterEventMode: only if fmi3InstantiateCoSimulation had
    /// eventModeUsed = true.
    EventModeUsed,
    /// FMI 3.0 fmi3EnterConfigurationMode in Instantiated: only if the FMU has structural
    /// parameters.
    HasStructuralParameters,
    /// FMI 3.0 fmi3EnterConfigurationMode after initialization: only if the FMU has tunable
    /// structural parameters.
    HasTunableStructuralParameters,
    /// FMI 3.0 fmi3EvaluateDiscreteStates: only if the FMU has
    /// providesEvaluateDiscreteStates = true.
    ProvidesEvaluateDiscreteStates,
    /// FMI 3.0 fmi3SetIntervalDecimal/fmi3SetIntervalFraction in Event Mode: a tunable periodic
    /// Clock that has intervalDecimal (the Clock table of FMI 3.0 §2.2.8).
    TunableClock,
}

impl Condition {
    pub const ALL: [Condition; 19] = [
        Condition::InitialExactOrApprox,
        Condition::OutputOrInitialUnknown,
        Condition::InitialExactOrInput,
        Condition::InitialExact,
        Condition::InputOrTunableParameter,
        Condition::InputTunableParameterOrState,
        Condition::ContinuousInputOrState,
        Condition::DebugOnly,
        Condition::DebugUnlessTerminated,
        Condition::PureDiscreteTime,
        Condition::StructuralParameter,
        Condition::TunableStructuralParameter,
        Condition::IntermediateGet,
        Condition::IntermediateSet,
        Condition::EventModeUsed,
        Condition::HasStructuralParameters,
        Condition::HasTunableStructuralParameters,
        Condition::ProvidesEvaluateDiscreteStates,
        Condition::TunableClock,
    ];
}

/// What a transition depends on beyond the function, its status and the phase.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TransitionContext {
    /// FMI 3.0 CS: eventModeUsed of fmi3InstantiateCoSimulation; fmi3ExitInitializationMode
    /// leads to EventMode if true, to StepMode if false (FMI 3.0 §2.3 Initialization Mode).
    pub event_mode_used: bool,
    /// fmi2SetFMUstate/fmi3SetFMUState: the phase in which the restored state was taken
    /// ("fmi2SetFMUstate transitions to the given state", FMI 2.0 figures of §3.2.3 and
    /// §4.2.4). `None` keeps the phase.
    pub restored_phase: Option<Phase>,
}

/// A transition the FMU takes by itself, not on a call of the importer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Internal {
    /// FMI 2.0 CS: fmi2DoStep returned fmi2Pending (not a [`Status`]: the layer steps
    /// synchronously), so the step goes on asynchronously.
    StepPending,
    /// FMI 2.0 CS: the asynchronous step ended with this status ("computation done").
    StepFinished(Status),
    /// FMI 3.0 CS: the FMU calls fmi3IntermediateUpdateCallback from within fmi3DoStep.
    IntermediateUpdate,
    /// FMI 3.0 CS: fmi3IntermediateUpdateCallback returned.
    IntermediateUpdateReturned,
}

/// Where a successful call (fmi2OK/fmi3OK or a warning) leads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Transition {
    Stay,
    To(Phase),
    /// fmi2DoStep: `done` on success, `discarded` on fmi2Discard.
    Step {
        done: Phase,
        discarded: Phase,
    },
    /// FMI 3.0 CS fmi3ExitInitializationMode.
    ByEventModeUsed {
        used: Phase,
        unused: Phase,
    },
    /// The target depends on the phase the call was made in: (from, to).
    ByPhase(&'static [(Phase, Phase)]),
    /// fmi2SetFMUstate/fmi3SetFMUState: to [`TransitionContext::restored_phase`].
    Restore,
}

/// One function of a table: where it may be called and where it leads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Rule {
    allowed: PhaseSet,
    /// The cells of `allowed` that hold only under a condition.
    conditions: &'static [(Phase, Condition)],
    transition: Transition,
}

impl Rule {
    const NEVER: Rule = Rule { allowed: PhaseSet::EMPTY, conditions: &[], transition: Transition::Stay };

    const fn new(allowed: PhaseSet, transition: Transition) -> Rule {
        Rule { allowed, conditions: &[], transition }
    }

    const fn when(self, conditions: &'static [(Phase, Condition)]) -> Rule {
        Rule { conditions, ..self }
    }
}

/// Functions that share a rule.
type Row = (&'static [Function], Rule);

const FUNCTIONS: usize = Function::ALL.len();

/// The state machine of one interface.
#[derive(Debug)]
pub struct PhaseTable {
    interface: Interface,
    phases: PhaseSet,
    /// Where fmi2Error/fmi3Error leads.
    error_phase: Phase,
    /// Indexed by `Function as usize`; functions the interface lacks are [`Rule::NEVER`].
    rules: [Rule; FUNCTIONS],
}

impl PhaseTable {
    /// Builds a table from groups of rows, checking them at compile time: every function at most
    /// once, every phase one of the interface's, every condition on an allowed cell.
    const fn new(interface: Interface, phases: PhaseSet, error_phase: Phase, groups: &[&[Row]]) -> PhaseTable {
        let mut rules = [Rule::NEVER; FUNCTIONS];
        let mut listed = [false; FUNCTIONS];
        let mut g = 0;
        while g < groups.len() {
            let rows = groups[g];
            let mut r = 0;
            while r < rows.len() {
                let (functions, rule) = rows[r];
                assert!(rule.allowed.is_subset_of(phases), "a rule names a phase the interface does not have");
                let mut c = 0;
                while c < rule.conditions.len() {
                    assert!(
                        rule.allowed.contains(rule.conditions[c].0),
                        "a condition on a phase where the call is not allowed"
                    );
                    c += 1;
                }
                let mut f = 0;
                while f < functions.len() {
                    let i = functions[f] as usize;
                    assert!(!listed[i], "a function is listed twice");
                    listed[i] = true;
                    rules[i] = rule;
                    f += 1;
                }
                r += 1;
            }
            g += 1;
        }
        PhaseTable { interface, phases, error_phase, rules }
    }

    pub fn interface(&self) -> Interface {
        self.interface
    }

    /// The states of this interface's state machine.
    pub fn phases(&self) -> PhaseSet {
        self.phases
    }

    fn rule(&self, function: Function) -> &Rule {
        &self.rules[function as usize]
    }

    /// The phases in which `function` may be called (empty if the interface lacks it).
    pub fn allowed_phases(&self, function: Function) -> PhaseSet {
        self.rule(function).allowed
    }

    /// May `function` be called in `phase`? True also where the standard allows it under a
    /// [`Condition`], which [`PhaseTable::condition`] names.
    pub fn allowed(&self, function: Function, phase: Phase) -> bool {
        self.rule(function).allowed.contains(phase)
    }

    /// The condition under which `function` is allowed in `phase`, if it is allowed only under
    /// one.
    pub fn condition(&self, function: Function, phase: Phase) -> Option<Condition> {
        self.rule(function).conditions.iter().find(|(p, _)| *p == phase).map(|(_, c)| *c)
    }

    pub fn check(&self, function: Function, phase: Phase) -> Result<(), PhaseError> {
        if self.allowed(function, phase) {
            Ok(())
        } else {
            Err(PhaseError { interface: self.interface, function, phase })
        }
    }

    /// The phase after `function`, called in `phase`, returned `status`. For a call that is not
    /// allowed in `phase` only the status counts (an error still leads to the error phase).
    pub fn after(&self, function: Function, phase: Phase, status: Status, context: &TransitionContext) -> Phase {
        match status {
            Status::Fatal => Phase::Fatal,
            // A failed fmi2Instantiate/fmi3Instantiate… returns NULL: there is no instance.
            Status::Error if matches!(phase, Phase::StartEnd | Phase::Fatal) => phase,
            Status::Error => self.error_phase,
            _ if !self.allowed(function, phase) => phase,
            Status::Discard => match self.rule(function).transition {
                Transition::Step { discarded, .. } => discarded,
                _ => phase,
            },
            Status::Ok | Status::Warning => match self.rule(function).transition {
                Transition::Stay => phase,
                Transition::To(next) => next,
                Transition::Step { done, .. } => done,
                Transition::ByEventModeUsed { used, unused } => {
                    if context.event_mode_used {
                        used
                    } else {
                        unused
                    }
                }
                Transition::ByPhase(pairs) => {
                    pairs.iter().find(|(from, _)| *from == phase).map_or(phase, |(_, to)| *to)
                }
                Transition::Restore => context.restored_phase.unwrap_or(phase),
            },
        }
    }

    /// The phase after a transition the FMU takes by itself, or `None` where this interface
    /// has no such transition from `phase`.
    pub fn after_internal(&self, phase: Phase, what: Internal) -> Option<Phase> {
        match (self.interface, phase, what) {
            (Interface::Fmi2CoSimulation, Phase::StepComplete, Internal::StepPending) => Some(Phase::StepInProgress),
            (Interface::Fmi2CoSimulation, Phase::StepInProgress, Internal::StepFinished(status)) => {
                Some(self.after(Function::Fmi2DoStep, Phase::StepComplete, status, &TransitionContext::default()))
            }
            (Interface::Fmi3CoSimulation, Phase::StepMode, Internal::IntermediateUpdate) => {
                Some(Phase::IntermediateUpdateMode)
            }
            (Interface::Fmi3CoSimulation, Phase::IntermediateUpdateMode, Internal::IntermediateUpdateReturned) => {
                Some(Phase::StepMode)
            }
            _ => None,
        }
    }
}

/// The table of an interface.
pub fn table(interface: Interface) -> &'static PhaseTable {
    match interface {
        Interface::Fmi2CoSimulation => &fmi2::CO_SIMULATION,
        Interface::Fmi2ModelExchange => &fmi2::MODEL_EXCHANGE,
        Interface::Fmi3CoSimulation => &fmi3::CO_SIMULATION,
        Interface::Fmi3ModelExchange => &fmi3::MODEL_EXCHANGE,
    }
}

/// A call in a phase that does not allow it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PhaseError {
    pub interface: Interface,
    pub function: Function,
    pub phase: Phase,
}

impl fmt::Display for PhaseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let allowed = table(self.interface).allowed_phases(self.function);
        write!(f, "{} is not allowed in phase {}", self.function, self.phase.name(self.interface))?;
        if allowed.is_empty() {
            return write!(f, " (not a function of {})", self.interface);
        }
        let names: Vec<&str> = allowed.iter().map(|p| p.name(self.interface)).collect();
        write!(f, " (allowed: {})", names.join(", "))
    }
}

impl std::error::Error for PhaseError {}
