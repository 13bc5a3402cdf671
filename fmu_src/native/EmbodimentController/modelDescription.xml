<?xml version="1.0" encoding="UTF-8"?>
<!-- EmbodimentController, native C: the nominal control of eq. 14 and the cost of eq. 13.
     Variables, units, start values and DefaultExperiment follow fmu_src/INTERFACE.md;
     value references number the variables (Real and Boolean alike) in the order of its table. -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="EmbodimentController"
  guid="{cee21ea4-6482-40e1-aa7f-ae830d670df1}"
  description="Minimum-norm control u = -W^-1 A^T (A W^-1 A^T)^-1 (L_f h + lambda h) keeping the VSA on the manifold h = 0 of the desired motion x1'' = phi(x1); integrates the cost terms by the left rectangle rule"
  author="vsa-embody developers"
  version="0.1.0"
  license="MIT"
  generationTool="vsa-embody native C FMU"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="EmbodimentController"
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
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="1/s2"><BaseUnit s="-2"/></Unit>
    <Unit name="1/(m.s2)"><BaseUnit m="-1" s="-2"/></Unit>
    <Unit name="1/(m2.s2)"><BaseUnit m="-2" s="-2"/></Unit>
    <Unit name="1/(m3.s2)"><BaseUnit m="-3" s="-2"/></Unit>
    <Unit name="1/(m4.s2)"><BaseUnit m="-4" s="-2"/></Unit>
    <Unit name="1/(m5.s2)"><BaseUnit m="-5" s="-2"/></Unit>
    <Unit name="1/(m6.s2)"><BaseUnit m="-6" s="-2"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="N/(m.s)"><BaseUnit kg="1" s="-3"/></Unit>
    <Unit name="m2.s"><BaseUnit m="2" s="1"/></Unit>
    <Unit name="N2.s/m2"><BaseUnit kg="2" s="-3"/></Unit>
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
    <!-- 2 --><ScalarVariable name="c0" valueReference="1" causality="parameter" variability="fixed" initial="exact" description="coefficient of x1^0 in phi(x1) = sum c_i x1^i">
      <Real unit="m/s2" start="3.0"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="c1" valueReference="2" causality="parameter" variability="fixed" initial="exact" description="coefficient of x1^1 in phi(x1) = sum c_i x1^i">
      <Real unit="1/s2" start="2.0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="c2" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="coefficient of x1^2 in phi(x1) = sum c_i x1^i">
      <Real unit="1/(m.s2)" start="0.0"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="c3" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="coefficient of x1^3 in phi(x1) = sum c_i x1^i">
      <Real unit="1/(m2.s2)" start="-1.0"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="c4" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="coefficient of x1^4 in phi(x1) = sum c_i x1^i">
      <Real unit="1/(m3.s2)" start="0.0"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="c5" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="coefficient of x1^5 in phi(x1) = sum c_i x1^i">
      <Real unit="1/(m4.s2)" start="0.0"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="c6" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="coefficient of x1^6 in phi(x1) = sum c_i x1^i">
      <Real unit="1/(m5.s2)" start="0.0"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="c7" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="coefficient of x1^7 in phi(x1) = sum c_i x1^i">
      <Real unit="1/(m6.s2)" start="0.0"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="W11" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="control metric W (pseudo mass matrix M~, eq. 9), entry (1,1); W must be SPD">
      <Real start="1.0"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="W12" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="control metric W, entry (1,2) = (2,1)">
      <Real start="0.0"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="W22" valueReference="11" causality="parameter" variability="fixed" initial="exact" description="control metric W, entry (2,2)">
      <Real start="4.0"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="lambda" valueReference="12" causality="parameter" variability="fixed" initial="exact" description="stabilisation gain: dh/dt = -lambda h (0 = the paper's law)">
      <Real unit="1/s" start="0.0"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="fixed_stiffness" valueReference="13" causality="parameter" variability="fixed" initial="exact" description="comparison case u2 = 0">
      <Boolean start="false"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="weight_equilibrium" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="weight of (x3 - x3°)^2 in J (reported preset)">
      <Real start="1.0"/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="weight_stiffness" valueReference="15" causality="parameter" variability="fixed" initial="exact" description="weight of (x4 - x4°)^2 in J">
      <Real start="1.0"/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="weight_control" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="weight of u^T W u in J">
      <Real start="0.0"/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="equilibrium_start" valueReference="17" causality="parameter" variability="fixed" initial="exact" description="x3° for the cost's deviation term">
      <Real unit="m" start="-0.1"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="stiffness_start" valueReference="18" causality="parameter" variability="fixed" initial="exact" description="x4° for the cost's deviation term">
      <Real unit="N/m" start="3.684210526315789"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="position" valueReference="19" causality="input" variability="continuous" description="plant output x1">
      <Real unit="m" start="-2.0"/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="velocity" valueReference="20" causality="input" variability="continuous" description="plant output x2">
      <Real unit="m/s" start="0.0"/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="equilibrium" valueReference="21" causality="input" variability="continuous" description="plant output x3">
      <Real unit="m" start="-0.1"/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="stiffness" valueReference="22" causality="input" variability="continuous" description="plant output x4">
      <Real unit="N/m" start="3.684210526315789"/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="equilibrium_rate" valueReference="23" causality="output" variability="continuous" initial="calculated" description="u1 = dr̄/dt">
      <Real unit="m/s"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="stiffness_rate" valueReference="24" causality="output" variability="continuous" initial="calculated" description="u2 = dk/dt">
      <Real unit="N/(m.s)"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="residual" valueReference="25" causality="output" variability="continuous" initial="calculated" description="manifold residual h = x4 (x3 - x1)/m - phi(x1)">
      <Real unit="m/s2"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="cost" valueReference="26" causality="output" variability="continuous" initial="calculated" description="running cost J = w_eq I_eq + w_k I_k + w_u I_u">
      <Real/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="cost_equilibrium" valueReference="27" causality="output" variability="continuous" initial="calculated" description="I_eq = ∫ (x3 - x3°)^2 dt">
      <Real unit="m2.s"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="cost_stiffness" valueReference="28" causality="output" variability="continuous" initial="calculated" description="I_k = ∫ (x4 - x4°)^2 dt">
      <Real unit="N2.s/m2"/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="cost_control" valueReference="29" causality="output" variability="continuous" initial="calculated" description="I_u = ∫ u^T W u dt">
      <Real/></ScalarVariable>
    <!-- 31 --><ScalarVariable name="hold_compensation" valueReference="30" causality="parameter" variability="fixed" initial="exact" description="hold u from the law at the state predicted half a communication step ahead (second-order zero-order hold); false: u(x(t))">
      <Boolean start="true"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <!-- u and h: direct feedthrough of the plant state; the cost integrals: none -->
      <Unknown index="24" dependencies="20 21 22 23"/>
      <Unknown index="25" dependencies="20 21 22 23"/>
      <Unknown index="26" dependencies="20 22 23"/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies=""/>
      <Unknown index="29" dependencies=""/>
      <Unknown index="30" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies=""/>
      <Unknown index="29" dependencies=""/>
      <Unknown index="30" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
