<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="BrushVehicle"
  guid="{0c1e5d2a-6b7f-4f3e-9a41-2d8b5e7c9f10}"
  description="The second quarter vehicle braked through its wheel: a 140 kg mass on a brush tire with transient slip on a straight flat road; a partner of BrakeCorner that holds its input over a communication step (BrakeCorner.omega2_pred -> omega_w, T_wheel -> BrakeCorner.T_ext)"
  author="BrakeCorner project"
  version="0.1.0"
  license="MIT"
  generationTool="hand-written; brush-vehicle-fmu/build.rs checks it against the vehicle"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="BrushVehicle"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="2"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="rad/s">
      <BaseUnit rad="1" s="-1"/>
      <DisplayUnit name="rpm" factor="9.549296585513721"/>
    </Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="km/h" factor="3.6"/>
    </Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="calls that fail: wrong state, bad arguments, vehicle errors"/>
    <Category name="logStatusDiscard" description="steps the vehicle could not complete (the simulation ends there)"/>
    <Category name="logCalls" description="the name of every FMI call"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="21" tolerance="1e-9" stepSize="0.00048828125"/>
  <ModelVariables>
    <!-- 1 -->
    <ScalarVariable name="omega_w" valueReference="0" description="wheel speed, positive forward (from the corner's omega2_pred or omega2); starts at free rolling for the default v0 and r_w" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="rpm" start="109.95574287564276"/>
    </ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="r_w" valueReference="10" description="rolling radius" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.32"/>
    </ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="m" valueReference="11" description="vehicle mass carried by the wheel (Fz = m*g)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="140.0"/>
    </ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="C_x" valueReference="12" description="longitudinal slip stiffness dFx/dkappa at kappa = 0 (the default 12*Fz)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" start="16480.8"/>
    </ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="mu" valueReference="13" description="friction coefficient of the tread on the road (Fx saturates at mu*Fz)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.9"/>
    </ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="sigma" valueReference="15" description="relaxation length of the transient slip" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.25"/>
    </ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="g" valueReference="16" description="gravity" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="9.81"/>
    </ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="v0" valueReference="17" description="start speed (the slip starts at 0, the distance at 0); the default rolls freely at the corner's Omega0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="35.18583772020568"/>
    </ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="c_low" valueReference="18" description="low-speed damping on the slip velocity at rest, fading out to 0 at v_low; 0 turns it off (the default)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" start="0.0"/>
    </ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="v_low" valueReference="19" description="speed below which the low-speed damping fades in" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="1.0"/>
    </ScalarVariable>
    <!-- 11 -->
    <ScalarVariable name="input_extrapolation" valueReference="20" description="how omega_w is held over a communication step: 0 the value set (default), 1 the midpoint of its linear extrapolation from the last two communication points (for masters that step all FMUs at once)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- 12 -->
    <ScalarVariable name="T_wheel" valueReference="100" description="torque of the road on the wheel, positive along the rotation, = -r_w*Fx (to the corner's T_ext)" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- 13 -->
    <ScalarVariable name="v" valueReference="101" description="vehicle speed" causality="output" variability="continuous">
      <Real unit="m/s" displayUnit="km/h"/>
    </ScalarVariable>
    <!-- 14 -->
    <ScalarVariable name="kappa" valueReference="102" description="longitudinal slip (transient), negative while braking" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <!-- 15 -->
    <ScalarVariable name="Fx" valueReference="103" description="longitudinal tire force on the vehicle, negative while braking" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 16 -->
    <ScalarVariable name="x" valueReference="104" description="distance travelled" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
