<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Oscillator"
  guid="{0b7c5a52-6f1e-4d0a-9c3b-2e8f4a6d1c70}"
  description="Damped harmonic oscillator x'' + 2 zeta omega x' + omega^2 x = F, integrated by classical Runge-Kutta: the fmi-export layer's test model"
  author="BrakeCorner project"
  version="0.1.0"
  license="MIT"
  generationTool="hand-written; build.rs checks it with fmi_export::build"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <ModelExchange
    modelIdentifier="Oscillator"
    completedIntegratorStepNotNeeded="true"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="false"
    canSerializeFMUstate="false"
    providesDirectionalDerivative="false"/>
  <CoSimulation
    modelIdentifier="Oscillator"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>
  <LogCategories>
    <Category name="logStatusError" description="calls that fail: wrong state, bad arguments"/>
    <Category name="logStatusDiscard" description="steps the model could not complete"/>
    <Category name="logCalls" description="the name of every FMI call"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" tolerance="1e-9" stepSize="0.01"/>
  <ModelVariables>
    <!-- 1 -->
    <ScalarVariable name="x" valueReference="0" description="position" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="v" valueReference="1" description="velocity" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="F" valueReference="2" description="force per unit mass" causality="input" variability="continuous">
      <Real start="0"/>
    </ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="omega" valueReference="3" description="undamped natural angular frequency" causality="parameter" variability="fixed" initial="exact">
      <Real start="6.283185307179586"/>
    </ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="zeta" valueReference="4" description="damping ratio (below 1: underdamped)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1"/>
    </ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="x0" valueReference="5" description="initial position" causality="parameter" variability="fixed" initial="exact">
      <Real start="1"/>
    </ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="v0" valueReference="6" description="initial velocity" causality="parameter" variability="fixed" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <!-- 8: Model Exchange, the derivatives of the states x, v -->
    <ScalarVariable name="der(x)" valueReference="7" description="velocity (derivative of x)" causality="local" variability="continuous">
      <Real derivative="1"/>
    </ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="der(v)" valueReference="8" description="acceleration (derivative of v)" causality="local" variability="continuous">
      <Real derivative="2"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1"/>
      <Unknown index="2"/>
    </Outputs>
    <Derivatives>
      <Unknown index="8" dependencies="2"/>
      <Unknown index="9" dependencies="1 2 3"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="1"/>
      <Unknown index="2"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
