<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="BrakeCorner"
  guid="{5e0f1c3a-8b2d-4f6e-9a71-c3d4b2e1f0a9}"
  description="Brake-corner judder (Sen, Dreyer &amp; Singh 2012): rotor and flywheel on a shaft with backlash, friction torque modulated by disc thickness variation; every contact switch located inside each step"
  author="BrakeCorner project"
  version="0.1.0"
  license="MIT"
  generationTool="hand-written; fmu/build.rs checks it against the engine"
  variableNamingConvention="structured"
  numberOfEventIndicators="6">
  <ModelExchange
    modelIdentifier="BrakeCorner"
    needsExecutionTool="false"
    completedIntegratorStepNotNeeded="true"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="false"
    canSerializeFMUstate="false"
    providesDirectionalDerivative="false"/>
  <CoSimulation
    modelIdentifier="BrakeCorner"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="true"
    maxOutputDerivativeOrder="2"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s2"><BaseUnit rad="1" s="-2"/></Unit>
    <Unit name="rad/s">
      <BaseUnit rad="1" s="-1"/>
      <DisplayUnit name="rpm" factor="9.549296585513721"/>
    </Unit>
    <Unit name="1/rad"><BaseUnit rad="-1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m2"><BaseUnit m="2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg/m3"><BaseUnit kg="1" m="-3"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="N.m/rad"><BaseUnit kg="1" m="2" s="-2" rad="-1"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="calls that fail: wrong state, bad arguments, engine errors"/>
    <Category name="logStatusWarning" description="calls that succeed with a remark"/>
    <Category name="logStatusDiscard" description="steps the engine could not complete (the simulation ends there)"/>
    <Category name="logEvents" description="every contact switch, stick and slip located inside a step"/>
    <Category name="logCalls" description="the name of every FMI call"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="21" tolerance="1e-9" stepSize="0.00048828125"/>
  <ModelVariables>
    <!-- 1 -->
    <ScalarVariable name="p_r" valueReference="0" description="actuation pressure of the caliper piston" causality="input" variability="continuous">
      <Real unit="Pa" start="170000.0"/>
    </ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="T_ext" valueReference="1" description="external torque on the flywheel, positive along the rotation (a vehicle model driving or loading the corner)" causality="input" variability="continuous">
      <Real unit="N.m" start="0.0"/>
    </ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="b" valueReference="10" description="backlash half-width of the constant-velocity joint" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" max="3.141592653589793" unit="rad" start="0.006981317007977318"/>
    </ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="Omega0" valueReference="11" description="initial speed of rotor and flywheel" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" unit="rad/s" displayUnit="rpm" start="109.95574287564276"/>
    </ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="clearance_model" valueReference="12" description="how the backlash enters: 1 exact events (method B), 2 tanh smoothing (method A), 3 no clearance (quasi-linear)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="s" valueReference="13" description="tanh regularizing factor of method A (clearance_model = 2)" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" unit="1/rad" start="1000000.0"/>
    </ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="p_nom" valueReference="14" description="nominal pressure that defines the normalizing torque Tr" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" unit="Pa" start="170000.0"/>
    </ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="Td" valueReference="15" description="Coulomb drag torque on the flywheel" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" unit="N.m" start="8.278860922638367"/>
    </ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="X[1]" valueReference="16" description="combined distortion amplitude of order 1 (finger side)" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" unit="m" start="6.53837584754388e-07"/>
    </ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="X[2]" valueReference="17" description="combined distortion amplitude of order 2 (finger side)" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" unit="m" start="3.2315742653906e-06"/>
    </ScalarVariable>
    <!-- 11 -->
    <ScalarVariable name="X[3]" valueReference="18" description="combined distortion amplitude of order 3 (finger side)" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" unit="m" start="8.429598815712464e-07"/>
    </ScalarVariable>
    <!-- 12 -->
    <ScalarVariable name="X[4]" valueReference="19" description="combined distortion amplitude of order 4 (finger side)" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" unit="m" start="9.556548044135422e-08"/>
    </ScalarVariable>
    <!-- 13 -->
    <ScalarVariable name="X[5]" valueReference="20" description="combined distortion amplitude of order 5 (finger side)" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" unit="m" start="2.625330474745385e-07"/>
    </ScalarVariable>
    <!-- 14 -->
    <ScalarVariable name="phi[1]" valueReference="21" description="combined distortion phase of order 1 (finger side)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="3.5689659180140354"/>
    </ScalarVariable>
    <!-- 15 -->
    <ScalarVariable name="phi[2]" valueReference="22" description="combined distortion phase of order 2 (finger side)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- 16 -->
    <ScalarVariable name="phi[3]" valueReference="23" description="combined distortion phase of order 3 (finger side)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="5.798975712191604"/>
    </ScalarVariable>
    <!-- 17 -->
    <ScalarVariable name="phi[4]" valueReference="24" description="combined distortion phase of order 4 (finger side)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="5.809676076040462"/>
    </ScalarVariable>
    <!-- 18 -->
    <ScalarVariable name="phi[5]" valueReference="25" description="combined distortion phase of order 5 (finger side)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="5.655699236027609"/>
    </ScalarVariable>
    <!-- 19 -->
    <ScalarVariable name="Xp[1]" valueReference="26" description="piston-side distortion amplitude of order 1" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- 20 -->
    <ScalarVariable name="Xp[2]" valueReference="27" description="piston-side distortion amplitude of order 2" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- 21 -->
    <ScalarVariable name="Xp[3]" valueReference="28" description="piston-side distortion amplitude of order 3" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- 22 -->
    <ScalarVariable name="Xp[4]" valueReference="29" description="piston-side distortion amplitude of order 4" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- 23 -->
    <ScalarVariable name="Xp[5]" valueReference="30" description="piston-side distortion amplitude of order 5" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- 24 -->
    <ScalarVariable name="phip[1]" valueReference="31" description="piston-side distortion phase of order 1" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- 25 -->
    <ScalarVariable name="phip[2]" valueReference="32" description="piston-side distortion phase of order 2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- 26 -->
    <ScalarVariable name="phip[3]" valueReference="33" description="piston-side distortion phase of order 3" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- 27 -->
    <ScalarVariable name="phip[4]" valueReference="34" description="piston-side distortion phase of order 4" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- 28 -->
    <ScalarVariable name="phip[5]" valueReference="35" description="piston-side distortion phase of order 5" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- 29 -->
    <ScalarVariable name="shaft_length" valueReference="40" description="shaft length" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" unit="m" start="1.2"/>
    </ScalarVariable>
    <!-- 30 -->
    <ScalarVariable name="shaft_radius" valueReference="41" description="shaft radius" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" unit="m" start="0.0136"/>
    </ScalarVariable>
    <!-- 31 -->
    <ScalarVariable name="G_shaft" valueReference="42" description="shear modulus of the shaft" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" unit="Pa" start="79300000000.0"/>
    </ScalarVariable>
    <!-- 32 -->
    <ScalarVariable name="rotor_radius" valueReference="43" description="rotor radius (solid disc)" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" unit="m" start="0.16"/>
    </ScalarVariable>
    <!-- 33 -->
    <ScalarVariable name="rotor_thickness" valueReference="44" description="rotor thickness" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" unit="m" start="0.022"/>
    </ScalarVariable>
    <!-- 34 -->
    <ScalarVariable name="rho_rotor" valueReference="45" description="rotor density" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" unit="kg/m3" start="7300.0"/>
    </ScalarVariable>
    <!-- 35 -->
    <ScalarVariable name="inertia_ratio" valueReference="46" description="flywheel to rotor inertia ratio I2/I1" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" start="100.0"/>
    </ScalarVariable>
    <!-- 36 -->
    <ScalarVariable name="zeta1" valueReference="47" description="shaft damping ratio" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" start="0.008"/>
    </ScalarVariable>
    <!-- 37 -->
    <ScalarVariable name="f_pad" valueReference="48" description="pad contact natural frequency with the rotor mass" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" unit="Hz" start="110.0"/>
    </ScalarVariable>
    <!-- 38 -->
    <ScalarVariable name="zeta_pad" valueReference="49" description="pad contact damping ratio" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" start="0.006"/>
    </ScalarVariable>
    <!-- 39 -->
    <ScalarVariable name="mu" valueReference="50" description="friction coefficient" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" start="0.4"/>
    </ScalarVariable>
    <!-- 40 -->
    <ScalarVariable name="R" valueReference="51" description="effective friction radius (a gain on p_r*A)" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" unit="m" start="1.2013633088811764"/>
    </ScalarVariable>
    <!-- 41 -->
    <ScalarVariable name="piston_radius" valueReference="52" description="caliper piston radius" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" unit="m" start="0.0127"/>
    </ScalarVariable>
    <!-- 42 -->
    <ScalarVariable name="K12" valueReference="60" description="torsional stiffness of the shaft G*J/L" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="N.m/rad"/>
    </ScalarVariable>
    <!-- 43 -->
    <ScalarVariable name="I1" valueReference="61" description="rotor inertia" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="kg.m2"/>
    </ScalarVariable>
    <!-- 44 -->
    <ScalarVariable name="I2" valueReference="62" description="flywheel inertia" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="kg.m2"/>
    </ScalarVariable>
    <!-- 45 -->
    <ScalarVariable name="C12" valueReference="63" description="shaft damping 2*zeta1*sqrt(K12*I1)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="N.m.s/rad"/>
    </ScalarVariable>
    <!-- 46 -->
    <ScalarVariable name="kp" valueReference="64" description="pad contact stiffness" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="N/m"/>
    </ScalarVariable>
    <!-- 47 -->
    <ScalarVariable name="cp" valueReference="65" description="pad contact damping" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="N.s/m"/>
    </ScalarVariable>
    <!-- 48 -->
    <ScalarVariable name="A" valueReference="66" description="piston area" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="m2"/>
    </ScalarVariable>
    <!-- 49 -->
    <ScalarVariable name="Trf" valueReference="67" description="mean friction torque of both pads at p_nom, 2*mu*R*p_nom*A" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- 50 -->
    <ScalarVariable name="Tr" valueReference="68" description="normalizing torque mu*R*p_nom*A" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- 51 -->
    <ScalarVariable name="omega_n" valueReference="69" description="torsional natural frequency sqrt(K12/I1)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 52 -->
    <ScalarVariable name="rotor_mass" valueReference="70" description="rotor mass" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="kg"/>
    </ScalarVariable>
    <!-- 53 -->
    <ScalarVariable name="T" valueReference="100" description="shaft torque, positive while braking" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- 54 -->
    <ScalarVariable name="T_norm" valueReference="101" description="shaft torque normalized by Tr" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <!-- 55 -->
    <ScalarVariable name="theta1" valueReference="102" description="rotor angle" causality="output" variability="continuous">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 56 -->
    <ScalarVariable name="omega1" valueReference="103" description="rotor speed" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="rpm"/>
    </ScalarVariable>
    <!-- 57 -->
    <ScalarVariable name="theta2" valueReference="104" description="flywheel angle" causality="output" variability="continuous">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 58 -->
    <ScalarVariable name="omega2" valueReference="105" description="flywheel speed" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="rpm"/>
    </ScalarVariable>
    <!-- 59 -->
    <ScalarVariable name="delta" valueReference="106" description="shaft twist theta1 - theta2" causality="output" variability="continuous">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 60 -->
    <ScalarVariable name="contact" valueReference="107" description="contact side: -1 (flywheel drives rotor), 0 (free flight in the clearance), +1 (rotor drives flywheel)" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <!-- 61 -->
    <ScalarVariable name="events" valueReference="108" description="contact switches (crossings of |delta| = b) so far" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <!-- 62 -->
    <ScalarVariable name="Tf" valueReference="109" description="friction torque on the rotor" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- 63 -->
    <ScalarVariable name="p" valueReference="110" description="pad pressure (p_r*A + kp*x + cp*dx/dt)/A" causality="output" variability="continuous">
      <Real unit="Pa"/>
    </ScalarVariable>
    <!-- 64 -->
    <ScalarVariable name="dtv" valueReference="111" description="distortion at the pads (disc thickness variation)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 65 -->
    <ScalarVariable name="stuck" valueReference="112" description="the rotor is held at standstill" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <!-- 66 -->
    <ScalarVariable name="input_extrapolation" valueReference="53" description="how the inputs are held over a communication step: 0 the values set (default), 1 the midpoint of their linear extrapolation from the last two communication points (for masters that step all FMUs at once)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- 67 -->
    <ScalarVariable name="T_norm_max" valueReference="113" description="largest T_norm over the last communication step (depends on the step by definition)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <!-- 68 -->
    <ScalarVariable name="T_norm_min" valueReference="114" description="smallest T_norm over the last communication step (depends on the step by definition)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <!-- 69 -->
    <ScalarVariable name="impacts_step" valueReference="115" description="entries into contact (either side) in the last communication step" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <!-- 70 -->
    <ScalarVariable name="contact_pos_step" valueReference="116" description="the last communication step held contact on the +b side (rotor drives flywheel) at some time" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <!-- 71 -->
    <ScalarVariable name="free_step" valueReference="117" description="the last communication step held free flight in the clearance at some time" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <!-- 72: Model Exchange, the derivatives of the continuous states [theta1, delta, omega1, omega2] -->
    <ScalarVariable name="der(theta1)" valueReference="118" description="rotor speed (derivative of theta1)" causality="local" variability="continuous">
      <Real unit="rad/s" derivative="55"/>
    </ScalarVariable>
    <!-- 73 -->
    <ScalarVariable name="der(delta)" valueReference="119" description="twist rate omega1 - omega2 (derivative of delta)" causality="local" variability="continuous">
      <Real unit="rad/s" derivative="59"/>
    </ScalarVariable>
    <!-- 74 -->
    <ScalarVariable name="der(omega1)" valueReference="120" description="rotor acceleration (derivative of omega1)" causality="local" variability="continuous">
      <Real unit="rad/s2" derivative="56"/>
    </ScalarVariable>
    <!-- 75 -->
    <ScalarVariable name="der(omega2)" valueReference="121" description="flywheel acceleration (derivative of omega2)" causality="local" variability="continuous">
      <Real unit="rad/s2" derivative="58"/>
    </ScalarVariable>
    <!-- 76 -->
    <ScalarVariable name="coupling" valueReference="54" description="the corner's side of a co-simulation with a partner that holds its input: 0 off (default), 1 the predictive flange (T_ext held at its estimated mean over the step with the partner's identified answer to omega2_pred; for masters that step all FMUs at once; then input_extrapolation acts on p_r only)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- 77 -->
    <ScalarVariable name="omega2_pred" valueReference="122" description="the flange speed to send to the partner's wheel speed: with coupling = 1 the mean of omega2 predicted over the coming step (plus the last step's angle residual), held over it; with coupling = 0 omega2" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="rpm"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="53"/>
      <Unknown index="54"/>
      <Unknown index="55"/>
      <Unknown index="56"/>
      <Unknown index="57"/>
      <Unknown index="58"/>
      <Unknown index="59"/>
      <Unknown index="60"/>
      <Unknown index="61"/>
      <Unknown index="62"/>
      <Unknown index="63"/>
      <Unknown index="64"/>
      <Unknown index="65"/>
      <Unknown index="67"/>
      <Unknown index="68"/>
      <Unknown index="69"/>
      <Unknown index="70"/>
      <Unknown index="71"/>
      <Unknown index="77"/>
    </Outputs>
    <Derivatives>
      <Unknown index="72" dependencies="56"/>
      <Unknown index="73" dependencies="56 58"/>
      <Unknown index="74" dependencies="1 55 56 58 59"/>
      <Unknown index="75" dependencies="2 56 58 59"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
      <Unknown index="46"/>
      <Unknown index="47"/>
      <Unknown index="48"/>
      <Unknown index="49"/>
      <Unknown index="50"/>
      <Unknown index="51"/>
      <Unknown index="52"/>
      <Unknown index="53"/>
      <Unknown index="54"/>
      <Unknown index="55"/>
      <Unknown index="56"/>
      <Unknown index="57"/>
      <Unknown index="58"/>
      <Unknown index="59"/>
      <Unknown index="60"/>
      <Unknown index="61"/>
      <Unknown index="62"/>
      <Unknown index="63"/>
      <Unknown index="64"/>
      <Unknown index="65"/>
      <Unknown index="67"/>
      <Unknown index="68"/>
      <Unknown index="69"/>
      <Unknown index="70"/>
      <Unknown index="71"/>
      <Unknown index="72"/>
      <Unknown index="73"/>
      <Unknown index="74"/>
      <Unknown index="75"/>
      <Unknown index="77"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
