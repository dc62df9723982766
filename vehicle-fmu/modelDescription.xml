<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="QuarterVehicle"
  guid="{4771febd-be54-4901-9b07-f7a04c46a2ce}"
  description="Quarter vehicle braked through its wheel: a mass on a Magic-Formula tire with transient slip on a straight flat road; the partner of BrakeCorner in a vehicle co-simulation (BrakeCorner.omega2 -> omega_w, T_wheel -> BrakeCorner.T_ext)"
  author="BrakeCorner project"
  version="0.1.0"
  license="MIT"
  generationTool="hand-written; vehicle-fmu/build.rs checks it against the vehicle"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="QuarterVehicle"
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
    <ScalarVariable name="omega_w" valueReference="0" description="wheel speed, positive forward (from the corner's omega2); starts at free rolling for the default v0 and r_w" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="rpm" start="109.95574287564276"/>
    </ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="r_w" valueReference="10" description="rolling radius" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.3"/>
    </ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="m" valueReference="11" description="vehicle mass carried by the wheel (Fz = m*g); the default makes I_w + m*r_w^2 the rig's flywheel" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="172.5862168499617"/>
    </ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="B" valueReference="12" description="Magic Formula stiffness factor" causality="parameter" variability="fixed" initial="exact">
      <Real start="10.0"/>
    </ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="C" valueReference="13" description="Magic Formula shape factor" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.9"/>
    </ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="D" valueReference="14" description="Magic Formula peak factor (peak friction coefficient)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="sigma" valueReference="15" description="relaxation length of the transient slip" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.3"/>
    </ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="g" valueReference="16" description="gravity" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="9.81"/>
    </ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="v0" valueReference="17" description="start speed (the slip starts at 0, the distance at 0); the default rolls freely at the corner's Omega0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="32.98672286269282"/>
    </ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="c_low" valueReference="18" description="low-speed damping on the slip velocity at rest, fading out to 0 at v_low; 0 turns it off (the default)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" start="0.0"/>
    </ScalarVariable>
    <!-- 11 -->
    <ScalarVariable name="v_low" valueReference="19" description="speed below which the low-speed damping fades in" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="1.0"/>
    </ScalarVariable>
    <!-- 12 -->
    <ScalarVariable name="input_extrapolation" valueReference="20" description="how omega_w is held over a communication step: 0 the value set (default), 1 the midpoint of its linear extrapolation from the last two communication points (for masters that step all FMUs at once)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- 13 -->
    <ScalarVariable name="T_wheel" valueReference="100" description="torque of the road on the wheel, positive along the rotation, = -r_w*Fx (to the corner's T_ext)" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- 14 -->
    <ScalarVariable name="v" valueReference="101" description="vehicle speed" causality="output" variability="continuous">
      <Real unit="m/s" displayUnit="km/h"/>
    </ScalarVariable>
    <!-- 15 -->
    <ScalarVariable name="kappa" valueReference="102" description="longitudinal slip (transient), negative while braking" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <!-- 16 -->
    <ScalarVariable name="Fx" valueReference="103" description="longitudinal tire force on the vehicle, negative while braking" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 17 -->
    <ScalarVariable name="x" valueReference="104" description="distance travelled" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
