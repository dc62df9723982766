//! The model trait: what a model provides so that the layer can make it an FMU of any of the
//! four faces (FMI 2.0/3.0, Co-Simulation/Model Exchange). The layer does everything the
//! standard asks of every FMU (phases, argument checks, value references against the table,
//! logging, panics, the state envelope); the model sees checked, plain values only.
//!
//! Conventions:
//! - a method that returns `Err` has changed nothing (the layer then returns fmiError with the
//!   message logged, and the instance may be used on);
//! - value references passed in are known, of the method's type, and (for a set) of a
//!   causality and variability that may be set in the current phase; reals are finite;
//! - times are absolute (the experiment's start time included).

use crate::log::Logger;
use crate::variables::Description;

/// What a refused call says (logged by the layer).
pub type Rejection = String;

/// What fmi2SetupExperiment (or fmi3EnterInitializationMode) said.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Experiment {
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
}

impl Experiment {
    /// Before any setup: start at 0, no stop time, the model's own tolerance.
    pub const NONE: Experiment = Experiment { start_time: 0.0, stop_time: None, tolerance: None };
}

/// What the importer passes at instantiation.
#[derive(Clone, Copy, Debug)]
pub struct Instantiation<'a> {
    pub instance_name: &'a str,
    /// The URI of the FMU's resources directory, if the importer gave one.
    pub resource_location: Option<&'a str>,
    /// The importer instantiated Model Exchange: it integrates the continuous states itself
    /// through the hooks below, and the layer never calls [`Model::advance_to`].
    pub model_exchange: bool,
}

/// When values are set: during setup (instantiated, initialization mode: start values the
/// model starts from at the end of initialization) or during the simulation (inputs for the
/// next step, tunable parameters).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    Setup,
    Simulation,
}

/// How far [`Model::advance_to`] may go.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Until {
    /// To the target time, through every event (FMI 2.0 CS, FMI 3.0 CS without early return).
    Target,
    /// To the target time or the first event before it, whichever comes first (FMI 3.0 CS
    /// early return). A model that cannot stop early may go on to the target.
    FirstEvent,
}

/// Where [`Model::advance_to`] ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Stop {
    /// At the target time.
    Reached,
    /// At an event before the target time ([`Until::FirstEvent`] only), before its discrete
    /// update: the variables hold their values just before the event until
    /// [`Model::update_discrete_states`] (or the next `advance_to`) handles it. An `advance_to`
    /// from an event goes past it: the next stop is a later instant.
    Event,
    /// The model could not go on (fmi2Discard: the simulation ends here).
    Failed(String),
    /// The model spent its work budget for one call before the target (the reason names the
    /// budget): the state at the time reached is valid, the step is not complete. FMI 2.0
    /// treats it as [`Stop::Failed`]; FMI 3.0 returns early there where the importer allows
    /// it, and otherwise rolls the step back ([`Model::roll_back_step`]) and returns fmi3Discard.
    WorkBudget(String),
}

/// The result of [`Model::advance_to`]: the time reached and why it stopped there.
#[derive(Clone, Debug, PartialEq)]
pub struct Advance {
    pub time: f64,
    pub stop: Stop,
}

/// What the discrete update at an event says (fmi2NewDiscreteStates / fmi3UpdateDiscreteStates).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DiscreteUpdate {
    /// Call again before leaving event mode.
    pub needs_another: bool,
    pub terminate: bool,
    pub nominals_changed: bool,
    pub values_changed: bool,
    pub next_event_time: Option<f64>,
}

/// What a model offers an FMI 3.0 Co-Simulation importer beyond steps to the target: the
/// capability flags of `<CoSimulation>`, which the layer's generator writes into the FMI 3.0
/// modelDescription.xml (`fmi3::build`) and its FMI 3.0 face holds the importer to.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Fmi3Capabilities {
    /// `advance_to` with [`Until::FirstEvent`] stops at events: fmi3DoStep may return early
    /// there (mightReturnEarlyFromDoStep).
    pub might_return_early_from_do_step: bool,
    /// [`Model::update_discrete_states`] handles the event the model stopped at (hasEventMode).
    pub has_event_mode: bool,
    /// The layer calls the importer's fmi3IntermediateUpdateCallback at every event
    /// (providesIntermediateUpdate).
    pub provides_intermediate_update: bool,
    /// … and returns early where the callback asks it to (canReturnEarlyAfterIntermediateUpdate).
    pub can_return_early_after_intermediate_update: bool,
    /// The continuous inputs marked intermediateUpdate = "true": an importer that lists them in
    /// requiredIntermediateVariables may set them in the callback when it is asked to
    /// (intermediateVariableSetRequested); the model takes them for the rest of the step.
    pub intermediate_inputs: &'static [&'static str],
    /// recommendedIntermediateInputSmoothness (written where there are intermediate inputs): k
    /// asks for intermediate input values that are k times continuously differentiable over
    /// the communication step, 0 continuous (FMI 3.0.2 §4.2.2, §4.4).
    pub intermediate_input_smoothness: u32,
}

impl Fmi3Capabilities {
    /// A model that steps to the target only.
    pub const NONE: Fmi3Capabilities = Fmi3Capabilities {
        might_return_early_from_do_step: false,
        has_event_mode: false,
        provides_intermediate_update: false,
        can_return_early_after_intermediate_update: false,
        intermediate_inputs: &[],
        intermediate_input_smoothness: 0,
    };

    /// A model that locates its events and stops at them: every flag.
    pub const EVENTS: Fmi3Capabilities = Fmi3Capabilities {
        might_return_early_from_do_step: true,
        has_event_mode: true,
        provides_intermediate_update: true,
        can_return_early_after_intermediate_update: true,
        intermediate_inputs: &[],
        intermediate_input_smoothness: 0,
    };
}

/// An FMU's model. Values pass by kind: Real as f64, Integer as i64, Boolean as bool.
pub trait Model: Sized + Send + 'static {
    /// The table generated from the model's modelDescription.xml.
    fn description() -> &'static Description;

    /// The model at its start values.
    fn instantiate(instantiation: &Instantiation) -> Result<Self, Rejection>;

    /// Back to the start values (fmi2Reset).
    fn reset(&mut self);

    /// Validates and keeps the experiment (the layer has checked that the times are finite and
    /// in order).
    fn setup_experiment(&mut self, experiment: &Experiment) -> Result<(), Rejection>;

    /// The end of initialization: from here on the model steps.
    fn exit_initialization_mode(&mut self) -> Result<(), Rejection>;

    /// The model's current time.
    fn time(&mut self) -> Result<f64, Rejection>;

    fn get_reals(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), Rejection>;

    fn get_integers(&mut self, _vrs: &[u32], _values: &mut [i64]) -> Result<(), Rejection> {
        Err("the model has no Integer variables".into())
    }

    fn get_booleans(&mut self, _vrs: &[u32], _values: &mut [bool]) -> Result<(), Rejection> {
        Err("the model has no Boolean variables".into())
    }

    /// Sets all or none: validates every value (inputs and parameters) before it changes one.
    fn set_reals(&mut self, vrs: &[u32], values: &[f64], stage: Stage) -> Result<(), Rejection>;

    fn set_integers(&mut self, _vrs: &[u32], _values: &[i64], _stage: Stage) -> Result<(), Rejection> {
        Err("the model has no Integer variables to set".into())
    }

    fn set_booleans(&mut self, _vrs: &[u32], _values: &[bool], _stage: Stage) -> Result<(), Rejection> {
        Err("the model has no Boolean variables to set".into())
    }

    /// Co-Simulation: advances to `target` (> [`Model::time`]). An `Err` is a refusal that
    /// changed nothing; a step that went wrong on the way is [`Stop::Failed`].
    fn advance_to(&mut self, target: f64, until: Until, log: &Logger) -> Result<Advance, Rejection>;

    /// FMI 2.0 fmi2SetRealInputDerivatives (canInterpolateInputs="true"): the time derivatives
    /// of Real inputs at the current communication point, for the next step (`orders[i]` ≥ 1
    /// the order of `values[i]`). The layer has checked that every `vrs[i]` is a Real input.
    fn set_input_derivatives(&mut self, _vrs: &[u32], _orders: &[u32], _values: &[f64]) -> Result<(), Rejection> {
        Err("not supported (canInterpolateInputs=\"false\")".into())
    }

    /// fmi2GetRealOutputDerivatives / fmi3GetOutputDerivatives (maxOutputDerivativeOrder ≥ 1):
    /// the `orders[i]`-th time derivative (≥ 1) of Real output `vrs[i]` now, the right limit
    /// at an event. The layer has checked that every `vrs[i]` is a Real output.
    fn get_output_derivatives(&mut self, _vrs: &[u32], _orders: &[u32], _values: &mut [f64]) -> Result<(), Rejection> {
        Err("not provided (maxOutputDerivativeOrder is 0)".into())
    }

    /// The start of a communication step: each fmi2DoStep/fmi3DoStep calls it before its
    /// first `advance_to` (the further `advance_to`s of an FMI 3.0 step that stops at events
    /// continue the same step). `rollback`: keep what [`Model::roll_back_step`] needs.
    fn begin_communication_step(&mut self, _rollback: bool) {}

    /// Back to where the communication step began ([`Model::begin_communication_step`] with
    /// `rollback`), as if it had not been taken.
    fn roll_back_step(&mut self) -> Result<(), Rejection> {
        Err("the model cannot take a step back".into())
    }

    /// The model's part of an FMU state. The layer's envelope around it carries the phase,
    /// the experiment and the input values (read through the getters), with a version and a
    /// checksum.
    fn save_state(&mut self) -> Result<Vec<u8>, Rejection>;

    /// A model from [`Model::save_state`]'s bytes, checked completely; `inputs` are the input
    /// variables' values in table order, as they were set when the state was taken.
    fn restore_state(bytes: &[u8], experiment: &Experiment, inputs: &[f64]) -> Result<Self, Rejection>;

    // ---- Model Exchange (the ME faces call these; the defaults make a CS-only model) -----
    //
    // The layer has checked the phase and that every slice has the length the description
    // declares (continuous_states, event_indicators). Discrete states change only in
    // `update_discrete_states` (Event Mode); in Continuous-Time Mode a model evaluates the
    // equations of its current mode, wherever the importer puts the states.

    /// The number of continuous states.
    fn continuous_state_count(&self) -> usize {
        0
    }

    /// The number of event indicators.
    fn event_indicator_count(&self) -> usize {
        0
    }

    fn set_time(&mut self, _time: f64) -> Result<(), Rejection> {
        Err("not a Model Exchange model".into())
    }

    fn continuous_states(&mut self, _x: &mut [f64]) -> Result<(), Rejection> {
        Err("not a Model Exchange model".into())
    }

    fn set_continuous_states(&mut self, _x: &[f64]) -> Result<(), Rejection> {
        Err("not a Model Exchange model".into())
    }

    fn derivatives(&mut self, _dx: &mut [f64]) -> Result<(), Rejection> {
        Err("not a Model Exchange model".into())
    }

    fn event_indicators(&mut self, _z: &mut [f64]) -> Result<(), Rejection> {
        Err("not a Model Exchange model".into())
    }

    /// FMI 3.0 Co-Simulation: what the model offers beyond steps to the target (the generated
    /// `FMI3_CAPABILITIES` of its FMI 3.0 description).
    fn fmi3_capabilities() -> Fmi3Capabilities {
        Fmi3Capabilities::NONE
    }

    /// Model Exchange: the importer completed an integrator step at the current time; `true`
    /// asks it to enter Event Mode now (a step event).
    fn completed_integrator_step(&mut self) -> Result<bool, Rejection> {
        Ok(false)
    }

    /// The discrete update at an event. In Model Exchange: one step of the event iteration at
    /// the current time and states (`needs_another` while a further switch is due). In Co-Simulation (FMI 3.0 Event Mode, and the layer
    /// itself where the importer uses no Event Mode) it handles the event that
    /// [`Model::advance_to`] stopped at, and nothing where there is none.
    fn update_discrete_states(&mut self, _log: &Logger) -> Result<DiscreteUpdate, Rejection> {
        Err("not a Model Exchange model".into())
    }

    /// The nominal magnitudes of the continuous states (1 where the model knows none better).
    fn nominals(&mut self, nominals: &mut [f64]) -> Result<(), Rejection> {
        nominals.fill(1.0);
        Ok(())
    }
}
