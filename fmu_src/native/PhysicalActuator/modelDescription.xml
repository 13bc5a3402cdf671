<?xml version="1.0" encoding="UTF-8"?>
<!-- PhysicalActuator, native C: output mass on two antagonistic power-law springs pulled by
     two servo-driven motors.  Variables, units, start values and DefaultExperiment follow
     fmu_src/INTERFACE.md; value references number the variables in the order of its table
     (one numbering across Real and Boolean variables, as the pythonfmu build). -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="PhysicalActuator"
  guid="{92478ef5-55e4-4fea-a34a-7744681ef58d}"
  description="Physical variable stiffness actuator: output mass m on two antagonistic springs f = a s^p pulled by two motors (inertias m1, m2) whose PD servo with spring feed-forward tracks q_d = S^-1(r̄_d, k_d), the demand integrating the rate inputs; RK4 sub-steps of at most max_step with the inputs held"
  author="vsa-embody developers"
  version="0.1.0"
  license="MIT"
  generationTool="vsa-embody native C FMU"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="PhysicalActuator"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="false"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false">
    <SourceFiles>
      <File name="fmi2_glue.c"/>
      <File name="vsa_physical.c"/>
      <File name="model.c"/>
    </SourceFiles>
  </CoSimulation>

  <UnitDefinitions>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="N/(m.s)"><BaseUnit kg="1" s="-3"/></Unit>
    <Unit name="W"><BaseUnit kg="1" m="2" s="-3"/></Unit>
    <Unit name="J"><BaseUnit kg="1" m="2" s="-2"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logStatusError" description="Errors: refused calls and invalid values (always on)"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logCalls" description="Every FMI function call"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="100" stepSize="1e-3"/>

  <ModelVariables>
    <!-- 1 --><ScalarVariable name="mass" valueReference="0" causality="parameter" variability="fixed" initial="exact" description="output inertia m">
      <Real unit="kg" start="1"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="position_start" valueReference="1" causality="parameter" variability="fixed" initial="exact" description="initial output position x1° (r)">
      <Real unit="m" start="-2"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="velocity_start" valueReference="2" causality="parameter" variability="fixed" initial="exact" description="initial output velocity x2°">
      <Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="equilibrium_start" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="initial spring equilibrium x3° (r̄); the motors start at S^-1(x3°, x4°)">
      <Real unit="m" start="-0.1"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="stiffness_start" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="initial stiffness x4° (k), must be &gt; 0">
      <Real unit="N/m" start="3.684210526315789"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="max_step" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="largest internal RK4 sub-step inside one communication step">
      <Real unit="s" start="0.001"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="spring_exponent" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="exponent p &gt; 1 of the spring force law f = a s^p: 2 = antagonistic-quadratic (exact), 3 = antagonistic-cubic">
      <Real start="2"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="spring_constant" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="spring constant a &gt; 0 of f = a s^p [N/m^p]">
      <Real start="0.125"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="motor1_inertia" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="inertia m1 of motor 1 (pulls the output towards -r)">
      <Real unit="kg" start="0.5"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="motor2_inertia" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="inertia m2 of motor 2 (pulls the output towards +r)">
      <Real unit="kg" start="0.5"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="bandwidth" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="servo bandwidth omega [rad/s]: K_p,i = m_i omega^2">
      <Real unit="1/s" start="100"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="damping" valueReference="11" causality="parameter" variability="fixed" initial="exact" description="servo damping ratio zeta &gt; 0: K_d,i = 2 zeta m_i omega">
      <Real start="1"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="spring_feedforward" valueReference="12" causality="parameter" variability="fixed" initial="exact" description="servo adds the spring load dV/dq at the demanded configuration to its PD torque">
      <Boolean start="true"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="equilibrium_rate" valueReference="13" causality="input" variability="continuous" description="u1 = dr̄/dt, held over the communication step">
      <Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="stiffness_rate" valueReference="14" causality="input" variability="continuous" description="u2 = dk/dt, held over the communication step">
      <Real unit="N/(m.s)" start="0"/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="position" valueReference="15" causality="output" variability="continuous" initial="calculated" description="output position x1 = r">
      <Real unit="m"/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="velocity" valueReference="16" causality="output" variability="continuous" initial="calculated" description="output velocity x2 = ṙ">
      <Real unit="m/s"/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="equilibrium" valueReference="17" causality="output" variability="continuous" initial="calculated" description="spring equilibrium x3 = r̄(q) of the actual motor positions">
      <Real unit="m"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="stiffness" valueReference="18" causality="output" variability="continuous" initial="calculated" description="apparent stiffness x4 = k(q) of the actual motor positions">
      <Real unit="N/m"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="force" valueReference="19" causality="output" variability="continuous" initial="calculated" description="spring force on the load F(q, r) = -dV/dr (= x4 (x3 - x1) for p = 2)">
      <Real unit="N"/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="motor1_position" valueReference="20" causality="output" variability="continuous" initial="calculated" description="motor 1 position q1">
      <Real unit="m"/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="motor2_position" valueReference="21" causality="output" variability="continuous" initial="calculated" description="motor 2 position q2">
      <Real unit="m"/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="motor1_velocity" valueReference="22" causality="output" variability="continuous" initial="calculated" description="motor 1 velocity q1'">
      <Real unit="m/s"/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="motor2_velocity" valueReference="23" causality="output" variability="continuous" initial="calculated" description="motor 2 velocity q2'">
      <Real unit="m/s"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="motor1_torque" valueReference="24" causality="output" variability="continuous" initial="calculated" description="servo torque tau1 on motor 1">
      <Real unit="N"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="motor2_torque" valueReference="25" causality="output" variability="continuous" initial="calculated" description="servo torque tau2 on motor 2">
      <Real unit="N"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="motor_power" valueReference="26" causality="output" variability="continuous" initial="calculated" description="mechanical motor power tau1 q1' + tau2 q2'">
      <Real unit="W"/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="motor_work" valueReference="27" causality="output" variability="continuous" initial="calculated" description="E_abs = ∫ abs(tau1 q1' + tau2 q2') dt (motor_work of designs.simulate_physical)">
      <Real unit="J"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="motor_work_per_motor" valueReference="28" causality="output" variability="continuous" initial="calculated" description="E_sum = ∫ abs(tau1 q1') + abs(tau2 q2') dt (motor_work_per_motor of designs.simulate_physical)">
      <Real unit="J"/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="equilibrium_demand" valueReference="29" causality="output" variability="continuous" initial="calculated" description="servo demand r̄_d = ∫ u1 dt">
      <Real unit="m"/></ScalarVariable>
    <!-- 31 --><ScalarVariable name="stiffness_demand" valueReference="30" causality="output" variability="continuous" initial="calculated" description="servo demand k_d = ∫ u2 dt">
      <Real unit="N/m"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <!-- the servo torques and the motor power feed through the inputs (via q'_d);
           everything else is state -->
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies="14 15"/>
      <Unknown index="26" dependencies="14 15"/>
      <Unknown index="27" dependencies="14 15"/>
      <Unknown index="28" dependencies=""/>
      <Unknown index="29" dependencies=""/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <!-- at initialisation every output may depend on every parameter and input -->
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
