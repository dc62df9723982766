//! Every function of the FMI 2.0 and FMI 3.0 C APIs, in the order of the standard headers
//! (fmi2Functions.h of FMI 2.0.5, fmi3Functions.h of FMI 3.0.2).

/// Declares [`Function`] and its C names from one list, so the two cannot drift apart.
macro_rules! functions {
    ($($variant:ident = $name:literal,)*) => {
        /// An FMI function, named after its C symbol (`Fmi2DoStep` is `fmi2DoStep`).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Function {
            $($variant,)*
        }

        impl Function {
            /// All functions, FMI 2.0 first, each in its header's order.
            pub const ALL: &'static [Function] = &[$(Function::$variant,)*];

            /// The C name, as in the standard's headers.
            pub const fn name(self) -> &'static str {
                match self {
                    $(Function::$variant => $name,)*
                }
            }
        }
    };
}

functions! {
    // FMI 2.0, common to both interfaces (fmi2Functions.h §2.1)
    Fmi2GetTypesPlatform = "fmi2GetTypesPlatform",
    Fmi2GetVersion = "fmi2GetVersion",
    Fmi2SetDebugLogging = "fmi2SetDebugLogging",
    Fmi2Instantiate = "fmi2Instantiate",
    Fmi2FreeInstance = "fmi2FreeInstance",
    Fmi2SetupExperiment = "fmi2SetupExperiment",
    Fmi2EnterInitializationMode = "fmi2EnterInitializationMode",
    Fmi2ExitInitializationMode = "fmi2ExitInitializationMode",
    Fmi2Terminate = "fmi2Terminate",
    Fmi2Reset = "fmi2Reset",
    Fmi2GetReal = "fmi2GetReal",
    Fmi2GetInteger = "fmi2GetInteger",
    Fmi2GetBoolean = "fmi2GetBoolean",
    Fmi2GetString = "fmi2GetString",
    Fmi2SetReal = "fmi2SetReal",
    Fmi2SetInteger = "fmi2SetInteger",
    Fmi2SetBoolean = "fmi2SetBoolean",
    Fmi2SetString = "fmi2SetString",
    Fmi2GetFMUstate = "fmi2GetFMUstate",
    Fmi2SetFMUstate = "fmi2SetFMUstate",
    Fmi2FreeFMUstate = "fmi2FreeFMUstate",
    Fmi2SerializedFMUstateSize = "fmi2SerializedFMUstateSize",
    Fmi2SerializeFMUstate = "fmi2SerializeFMUstate",
    Fmi2DeSerializeFMUstate = "fmi2DeSerializeFMUstate",
    Fmi2GetDirectionalDerivative = "fmi2GetDirectionalDerivative",
    // FMI 2.0 Model Exchange only (§3.2)
    Fmi2EnterEventMode = "fmi2EnterEventMode",
    Fmi2NewDiscreteStates = "fmi2NewDiscreteStates",
    Fmi2EnterContinuousTimeMode = "fmi2EnterContinuousTimeMode",
    Fmi2CompletedIntegratorStep = "fmi2CompletedIntegratorStep",
    Fmi2SetTime = "fmi2SetTime",
    Fmi2SetContinuousStates = "fmi2SetContinuousStates",
    Fmi2GetDerivatives = "fmi2GetDerivatives",
    Fmi2GetEventIndicators = "fmi2GetEventIndicators",
    Fmi2GetContinuousStates = "fmi2GetContinuousStates",
    Fmi2GetNominalsOfContinuousStates = "fmi2GetNominalsOfContinuousStates",
    // FMI 2.0 Co-Simulation only (§4.2)
    Fmi2SetRealInputDerivatives = "fmi2SetRealInputDerivatives",
    Fmi2GetRealOutputDerivatives = "fmi2GetRealOutputDerivatives",
    Fmi2DoStep = "fmi2DoStep",
    Fmi2CancelStep = "fmi2CancelStep",
    Fmi2GetStatus = "fmi2GetStatus",
    Fmi2GetRealStatus = "fmi2GetRealStatus",
    Fmi2GetIntegerStatus = "fmi2GetIntegerStatus",
    Fmi2GetBooleanStatus = "fmi2GetBooleanStatus",
    Fmi2GetStringStatus = "fmi2GetStringStatus",
    // FMI 3.0, common to all interfaces (fmi3Functions.h §2.2, §2.3)
    Fmi3GetVersion = "fmi3GetVersion",
    Fmi3SetDebugLogging = "fmi3SetDebugLogging",
    Fmi3InstantiateModelExchange = "fmi3InstantiateModelExchange",
    Fmi3InstantiateCoSimulation = "fmi3InstantiateCoSimulation",
    Fmi3InstantiateScheduledExecution = "fmi3InstantiateScheduledExecution",
    Fmi3FreeInstance = "fmi3FreeInstance",
    Fmi3EnterInitializationMode = "fmi3EnterInitializationMode",
    Fmi3ExitInitializationMode = "fmi3ExitInitializationMode",
    Fmi3EnterEventMode = "fmi3EnterEventMode",
    Fmi3Terminate = "fmi3Terminate",
    Fmi3Reset = "fmi3Reset",
    Fmi3GetFloat32 = "fmi3GetFloat32",
    Fmi3GetFloat64 = "fmi3GetFloat64",
    Fmi3GetInt8 = "fmi3GetInt8",
    Fmi3GetUInt8 = "fmi3GetUInt8",
    Fmi3GetInt16 = "fmi3GetInt16",
    Fmi3GetUInt16 = "fmi3GetUInt16",
    Fmi3GetInt32 = "fmi3GetInt32",
    Fmi3GetUInt32 = "fmi3GetUInt32",
    Fmi3GetInt64 = "fmi3GetInt64",
    Fmi3GetUInt64 = "fmi3GetUInt64",
    Fmi3GetBoolean = "fmi3GetBoolean",
    Fmi3GetString = "fmi3GetString",
    Fmi3GetBinary = "fmi3GetBinary",
    Fmi3GetClock = "fmi3GetClock",
    Fmi3SetFloat32 = "fmi3SetFloat32",
    Fmi3SetFloat64 = "fmi3SetFloat64",
    Fmi3SetInt8 = "fmi3SetInt8",
    Fmi3SetUInt8 = "fmi3SetUInt8",
    Fmi3SetInt16 = "fmi3SetInt16",
    Fmi3SetUInt16 = "fmi3SetUInt16",
    Fmi3SetInt32 = "fmi3SetInt32",
    Fmi3SetUInt32 = "fmi3SetUInt32",
    Fmi3SetInt64 = "fmi3SetInt64",
    Fmi3SetUInt64 = "fmi3SetUInt64",
    Fmi3SetBoolean = "fmi3SetBoolean",
    Fmi3SetString = "fmi3SetString",
    Fmi3SetBinary = "fmi3SetBinary",
    Fmi3SetClock = "fmi3SetClock",
    Fmi3GetNumberOfVariableDependencies = "fmi3GetNumberOfVariableDependencies",
    Fmi3GetVariableDependencies = "fmi3GetVariableDependencies",
    Fmi3GetFMUState = "fmi3GetFMUState",
    Fmi3SetFMUState = "fmi3SetFMUState",
    Fmi3FreeFMUState = "fmi3FreeFMUState",
    Fmi3SerializedFMUStateSize = "fmi3SerializedFMUStateSize",
    Fmi3SerializeFMUState = "fmi3SerializeFMUState",
    Fmi3DeserializeFMUState = "fmi3DeserializeFMUState",
    Fmi3GetDirectionalDerivative = "fmi3GetDirectionalDerivative",
    Fmi3GetAdjointDerivative = "fmi3GetAdjointDerivative",
    Fmi3EnterConfigurationMode = "fmi3EnterConfigurationMode",
    Fmi3ExitConfigurationMode = "fmi3ExitConfigurationMode",
    Fmi3GetIntervalDecimal = "fmi3GetIntervalDecimal",
    Fmi3GetIntervalFraction = "fmi3GetIntervalFraction",
    Fmi3GetShiftDecimal = "fmi3GetShiftDecimal",
    Fmi3GetShiftFraction = "fmi3GetShiftFraction",
    Fmi3SetIntervalDecimal = "fmi3SetIntervalDecimal",
    Fmi3SetIntervalFraction = "fmi3SetIntervalFraction",
    Fmi3SetShiftDecimal = "fmi3SetShiftDecimal",
    Fmi3SetShiftFraction = "fmi3SetShiftFraction",
    Fmi3EvaluateDiscreteStates = "fmi3EvaluateDiscreteStates",
    Fmi3UpdateDiscreteStates = "fmi3UpdateDiscreteStates",
    // FMI 3.0 Model Exchange only (§3.2)
    Fmi3EnterContinuousTimeMode = "fmi3EnterContinuousTimeMode",
    Fmi3CompletedIntegratorStep = "fmi3CompletedIntegratorStep",
    Fmi3SetTime = "fmi3SetTime",
    Fmi3SetContinuousStates = "fmi3SetContinuousStates",
    Fmi3GetContinuousStateDerivatives = "fmi3GetContinuousStateDerivatives",
    Fmi3GetEventIndicators = "fmi3GetEventIndicators",
    Fmi3GetContinuousStates = "fmi3GetContinuousStates",
    Fmi3GetNominalsOfContinuousStates = "fmi3GetNominalsOfContinuousStates",
    Fmi3GetNumberOfEventIndicators = "fmi3GetNumberOfEventIndicators",
    Fmi3GetNumberOfContinuousStates = "fmi3GetNumberOfContinuousStates",
    // FMI 3.0 Co-Simulation only (§4.2)
    Fmi3EnterStepMode = "fmi3EnterStepMode",
    Fmi3GetOutputDerivatives = "fmi3GetOutputDerivatives",
    Fmi3DoStep = "fmi3DoStep",
    // FMI 3.0 Scheduled Execution only (§5.2)
    Fmi3ActivateModelPartition = "fmi3ActivateModelPartition",
}

impl Function {
    /// The function with this C name.
    pub fn from_name(name: &str) -> Option<Function> {
        Function::ALL.iter().copied().find(|f| f.name() == name)
    }

    /// An FMI 3.0 function (the others are FMI 2.0's).
    pub fn is_fmi3(self) -> bool {
        self.name().starts_with("fmi3")
    }
}

impl std::fmt::Display for Function {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
