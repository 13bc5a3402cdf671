<?xml version="1.0" encoding="UTF-8"?>
<!-- VsaActuator, native C: the variable stiffness actuator of eq. 10.
     Variables, units, start values and DefaultExperiment follow fmu_src/INTERFACE.md;
     value references number the variables in the order of its table. -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="VsaActuator"
  guid="{cc9f0ba2-251a-4102-af44-3c55042e6767}"
  description="Variable stiffness actuator (eq. 10): x1' = x2, x2' = x4 (x3 - x1)/m, x3' = u1, x4' = u2; RK4 sub-steps of at most max_step with the inputs held"
  author="vsa-embody developers"
  version="0.1.0"
  license="MIT"
  generationTool="vsa-embody native C FMU"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="VsaActuator"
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
      <File name="vsa_equations.c"/>
      <File name="model.c"/>
    </SourceFiles>
  </CoSimulation>

  <UnitDefinitions>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="N/(m.s)"><BaseUnit kg="1" s="-3"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logStatusError" description="Errors: refused calls and invalid values (always on)"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logCalls" description="Every FMI function call"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="100" stepSize="1e-3"/>

  <ModelVariables>
    <!-- 1 --><ScalarVariable name="mass" valueReference="0" causality="parameter" variability="fixed" initial="exact" description="output inertia m">
      <Real unit="kg" start="1.0"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="position_start" valueReference="1" causality="parameter" variability="fixed" initial="exact" description="initial output position x1° (r)">
      <Real unit="m" start="-2.0"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="velocity_start" valueReference="2" causality="parameter" variability="fixed" initial="exact" description="initial output velocity x2°">
      <Real unit="m/s" start="0.0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="equilibrium_start" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="initial spring equilibrium x3° (r̄)">
      <Real unit="m" start="-0.1"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="stiffness_start" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="initial stiffness x4° (k), must be > 0">
      <Real unit="N/m" start="3.684210526315789"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="max_step" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="largest internal RK4 sub-step inside one communication step">
      <Real unit="s" start="1e-3"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="equilibrium_rate" valueReference="6" causality="input" variability="continuous" description="u1 = dr̄/dt, held over the communication step">
      <Real unit="m/s" start="0.0"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="stiffness_rate" valueReference="7" causality="input" variability="continuous" description="u2 = dk/dt, held over the communication step">
      <Real unit="N/(m.s)" start="0.0"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="position" valueReference="8" causality="output" variability="continuous" initial="calculated" description="output position x1 = r">
      <Real unit="m"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="velocity" valueReference="9" causality="output" variability="continuous" initial="calculated" description="output velocity x2 = ṙ">
      <Real unit="m/s"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="equilibrium" valueReference="10" causality="output" variability="continuous" initial="calculated" description="spring equilibrium x3 = r̄">
      <Real unit="m"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="stiffness" valueReference="11" causality="output" variability="continuous" initial="calculated" description="apparent stiffness x4 = k">
      <Real unit="N/m"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="force" valueReference="12" causality="output" variability="continuous" initial="calculated" description="spring force on the load tau = x4 (x3 - x1)">
      <Real unit="N"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <!-- outputs are states of the plant: no direct feedthrough from u -->
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="9" dependencies="2"/>
      <Unknown index="10" dependencies="3"/>
      <Unknown index="11" dependencies="4"/>
      <Unknown index="12" dependencies="5"/>
      <Unknown index="13" dependencies="2 4 5"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
