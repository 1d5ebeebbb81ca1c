<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="OmibUpfc"
  guid="{6f2b9a4e-3c1d-4e8a-9b7f-0a5c2d1e4b01}"
  description="One machine on an infinite bus with a UPFC and energy storage: swing equation (12), nonlinear PID UPFC laws (13), feedforward (16); Hamiltonian (14) and power-flow terms of (15) as outputs"
  author="hsspfc-fmu developers"
  version="0.1.0"
  license="MIT OR Apache-2.0"
  generationTool="hsspfc-fmu (Rust)"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="OmibUpfc"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1"/>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
    <Unit name="rad.s"><BaseUnit s="1" rad="1"/></Unit>
    <Unit name="s/rad"><BaseUnit s="1" rad="-1"/></Unit>
    <Unit name="1/(rad.s)"><BaseUnit s="-1" rad="-1"/></Unit>
    <Unit name="pu"/>
    <Unit name="pu.s"/>
    <Unit name="pu.rad"/>
    <Unit name="pu.rad/s"/>
    <Unit name="pu.s2/rad"/>
    <Unit name="pu.s/rad"/>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Errors: refused calls and arguments, invalid parameters and inputs"/>
    <Category name="logStatusWarning" description="Warnings: loss of synchronism, integrator trouble"/>
    <Category name="logEvents" description="Events of the run: initial equilibrium, stability margins"/>
    <Category name="logCalls" description="Every FMI call with its arguments"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.001"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="P_m" valueReference="0" causality="input" variability="continuous" description="Mechanical (variable-generation) power into the machine, P_mc of Eq. (12)"><Real unit="pu" start="1.1"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="P_mref" valueReference="1" causality="parameter" variability="fixed" description="Reference mechanical power; sets delta_s = asin(P_mref/P_max) and the feedforward (16)"><Real unit="pu" start="1.1"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="H_inertia" valueReference="2" causality="parameter" variability="fixed" description="Inertia constant H; J = 2H/w0"><Real unit="s" start="0.2268" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 4 --><ScalarVariable name="f_0" valueReference="3" causality="parameter" variability="fixed" description="Nominal grid frequency, w0 = 2 pi f_0"><Real unit="Hz" start="50" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 5 --><ScalarVariable name="E_prime" valueReference="4" causality="parameter" variability="fixed" description="Transient internal voltage E'"><Real unit="pu" start="1.075" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 6 --><ScalarVariable name="V_inf" valueReference="5" causality="parameter" variability="fixed" description="Infinite-bus voltage V"><Real unit="pu" start="1.0" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 7 --><ScalarVariable name="x_L" valueReference="6" causality="parameter" variability="fixed" description="Line reactance x_L, b = 1/x_L"><Real unit="pu" start="0.85" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 8 --><ScalarVariable name="B_damping" valueReference="7" causality="parameter" variability="fixed" description="Mechanical damping B of Eq. (12)"><Real unit="pu.s/rad" start="0.006366197723675814" min="0"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="K_Pe" valueReference="8" causality="parameter" variability="tunable" description="Proportional gain K_Pe of the UPFC nonlinear PID law (13)"><Real unit="1" start="1.0" min="0"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="K_De" valueReference="9" causality="parameter" variability="tunable" description="Derivative (damping) gain of the UPFC law (13)"><Real unit="s/rad" start="0.05" min="0"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="K_Ie" valueReference="10" causality="parameter" variability="tunable" description="Integral gain of the UPFC law (13)"><Real unit="1/(rad.s)" start="5.0" min="0"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="feedback" valueReference="11" causality="parameter" variability="fixed" description="UPFC nonlinear PID feedback (13) on (the paper's delta_1 case)"><Boolean start="true"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="feedforward" valueReference="12" causality="parameter" variability="fixed" description="UPFC feedforward (16) of P_m - P_mref on (with feedback: the paper's delta_2 case)"><Boolean start="false"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="delta_start" valueReference="13" causality="parameter" variability="fixed" description="Initial rotor angle (the faulted initial condition)"><Real unit="rad" displayUnit="deg" start="1.8"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="ddelta_start" valueReference="14" causality="parameter" variability="fixed" description="Initial rotor-angle rate"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="tolerance" valueReference="15" causality="parameter" variability="fixed" description="Relative error tolerance of the internal integration; overridden by fmi2SetupExperiment's tolerance"><Real unit="1" start="1e-6" min="0" max="0.1"/><Annotations><Tool name="fmu_export"><Bounds maxExclusive="true" minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 17 --><ScalarVariable name="delta" valueReference="16" causality="output" variability="continuous" initial="calculated" description="Rotor angle against the infinite bus"><Real unit="rad" displayUnit="deg"/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="ddelta" valueReference="17" causality="output" variability="continuous" initial="calculated" description="Rotor-angle rate (speed deviation from synchronous)"><Real unit="rad/s"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="P_e" valueReference="18" causality="output" variability="continuous" initial="calculated" description="Electrical power delivered to the infinite bus, P_ec sin(delta)"><Real unit="pu"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="P_gen" valueReference="19" causality="output" variability="continuous" initial="calculated" description="Electrical power leaving the machine, Eq. (10): P_ec [(1 + u_e1) sin(delta) - u_e2 cos(delta)]"><Real unit="pu"/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="u_e1" valueReference="20" causality="output" variability="continuous" initial="calculated" description="UPFC control signal u_e1, Eqs. (13) and (16)"><Real unit="1"/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="u_e2" valueReference="21" causality="output" variability="continuous" initial="calculated" description="UPFC control signal u_e2, Eqs. (13) and (16)"><Real unit="1"/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="P_upfc" valueReference="22" causality="output" variability="continuous" initial="calculated" description="Power the UPFC storage injects (+) or stores (-): -P_ec (u_e1 sin(delta) - u_e2 cos(delta))"><Real unit="pu"/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="E_upfc" valueReference="23" causality="output" variability="continuous" initial="calculated" description="Energy the UPFC storage has delivered since the start, integral of P_upfc"><Real unit="pu.s"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="H" valueReference="24" causality="output" variability="continuous" initial="calculated" description="Static-stability Hamiltonian, Eq. (14): J ddelta^2/2 + P_ec (1 + K_Pe)(1 - cos(delta - delta_s))"><Real unit="pu.rad"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="H_total" valueReference="25" causality="output" variability="continuous" initial="calculated" description="Closed-loop energy function, non-increasing for K_Ie = 0 and P_m = P_mref"><Real unit="pu.rad"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="P_diss" valueReference="26" causality="output" variability="continuous" initial="calculated" description="Dissipation rate of Eq. (15), (B + P_ec K_De) ddelta^2"><Real unit="pu.rad/s"/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="P_int" valueReference="27" causality="output" variability="continuous" initial="calculated" description="Integral-action power term of Eq. (15), P_ec K_Ie ddelta times the integral of (delta - delta_s)"><Real unit="pu.rad/s"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="W_diss" valueReference="28" causality="output" variability="continuous" initial="calculated" description="Running integral of P_diss since the start (left side of Eq. 15)"><Real unit="pu.rad"/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="W_int" valueReference="29" causality="output" variability="continuous" initial="calculated" description="Running integral of P_int since the start (Eq. 15 holds while W_diss > -W_int)"><Real unit="pu.rad"/></ScalarVariable>
    <!-- 31 --><ScalarVariable name="int_delta" valueReference="30" causality="output" variability="continuous" initial="calculated" description="Integral of (delta - delta_s), the state of the integral action"><Real unit="rad.s"/></ScalarVariable>
    <!-- 32 --><ScalarVariable name="dynamic_condition" valueReference="31" causality="output" variability="discrete" initial="calculated" description="True while the dynamic stability condition (15) holds along the run: W_diss + W_int >= 0"><Boolean/></ScalarVariable>
    <!-- 33 --><ScalarVariable name="synchronism_lost" valueReference="32" causality="output" variability="discrete" initial="calculated" description="Latched true once delta leaves the interval between the closed loop's unstable equilibria (pole slip)"><Boolean/></ScalarVariable>
    <!-- 34 --><ScalarVariable name="J" valueReference="33" causality="calculatedParameter" variability="fixed" description="Inertia of the swing equation, 2 H / w0"><Real unit="pu.s2/rad"/></ScalarVariable>
    <!-- 35 --><ScalarVariable name="P_max" valueReference="34" causality="calculatedParameter" variability="fixed" description="Maximum transfer power P_ec = E' V / x_L"><Real unit="pu"/></ScalarVariable>
    <!-- 36 --><ScalarVariable name="delta_s" valueReference="35" causality="calculatedParameter" variability="fixed" description="Stable equilibrium angle asin(P_mref / P_max), Eq. (14)"><Real unit="rad" displayUnit="deg"/></ScalarVariable>
    <!-- 37 --><ScalarVariable name="delta_u" valueReference="36" causality="calculatedParameter" variability="fixed" description="Unstable equilibrium of the closed loop above delta_s (pi - delta_s without feedback)"><Real unit="rad" displayUnit="deg"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies="1"/>
      <Unknown index="21" dependencies="1"/>
      <Unknown index="22" dependencies="1"/>
      <Unknown index="23" dependencies="1"/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies=""/>
      <Unknown index="29" dependencies=""/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
      <Unknown index="33" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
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
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
