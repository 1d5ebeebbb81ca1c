<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="WindTurbine"
  guid="{00f5ce3a-b0db-4b4c-94a5-57fe1f9e0b23}"
  description="Variable-speed 2-bladed NREL CART wind turbine (paper Sec. II): aerodynamic torque from C_P(lambda, beta) (built-in analytic CART surface or a ROSCO Cp_Ct_Cq table), one-mass drive train of Eq. (1) or the two-mass model of Fig. 2; generator torque, wind speed and pitch as inputs"
  author="hsspfc-fmu developers"
  version="0.1.0"
  license="MIT OR Apache-2.0"
  generationTool="hsspfc-fmu (Rust)"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="WindTurbine"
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
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="kg/m3"><BaseUnit kg="1" m="-3"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/><DisplayUnit name="rpm" factor="9.549296585513721"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.m/rad"><BaseUnit kg="1" m="2" s="-2" rad="-1"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="N.m.s2/rad2"><BaseUnit kg="1" m="2" rad="-2"/></Unit>
    <Unit name="W"><BaseUnit kg="1" m="2" s="-3"/><DisplayUnit name="kW" factor="0.001"/></Unit>
    <Unit name="pu"/>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="DriveTrain" description="Drive-train model">
      <Enumeration>
        <Item name="one_mass" value="1" description="one-mass, Eq. (1)"/>
        <Item name="two_mass" value="2" description="two-mass with a flexible low-speed shaft (Sec. II, Fig. 2)"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Errors: refused calls and arguments, invalid parameters (named), non-finite inputs, unreadable or malformed C_P tables (file:line: reason)"/>
    <Category name="logStatusWarning" description="Warnings, once per episode: wind speed at or below 0.1 m/s, rotor stalled at standstill (negative net torque)"/>
    <Category name="logEvents" description="Events of the run: the C_P source, C_Pmax, lambda_opt and K_opt found at initialization"/>
    <Category name="logCalls" description="Every FMI call with its arguments"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="120" stepSize="0.01"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="v" valueReference="0" causality="input" variability="continuous" description="Rotor-effective wind speed v of P_a = 1/2 rho pi R^2 C_P v^3 (Sec. II), held over a step"><Real unit="m/s" start="7"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="T_g" valueReference="1" causality="input" variability="continuous" description="Generator torque referred to the rotor (low-speed) shaft, T_g = n_g T_em of Eq. (1)"><Real unit="N.m" start="58650.94"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="beta" valueReference="2" causality="input" variability="continuous" description="Blade pitch angle beta of C_P(lambda, beta); 0 = fine pitch (the C_P peak)"><Real unit="rad" displayUnit="deg" start="0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="R" valueReference="3" causality="parameter" variability="fixed" description="Rotor radius R"><Real unit="m" start="21.65" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 5 --><ScalarVariable name="rho" valueReference="4" causality="parameter" variability="fixed" description="Air density rho"><Real unit="kg/m3" start="1.225" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 6 --><ScalarVariable name="J_T" valueReference="5" causality="parameter" variability="fixed" description="Total drive-train inertia on the rotor shaft, J_T = J_r + n_g^2 J_g of Eq. (1)"><Real unit="kg.m2" start="3.9e5" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 7 --><ScalarVariable name="K_T" valueReference="6" causality="parameter" variability="fixed" description="Total viscous friction on the rotor shaft, K_T = K_r + n_g^2 K_g of Eq. (1)"><Real unit="N.m.s/rad" start="400" min="0"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="n_g" valueReference="7" causality="parameter" variability="fixed" description="Gearbox ratio n_g = omega_g / omega_ls = T_ls / T_hs"><Real unit="1" start="43.165" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 9 --><ScalarVariable name="omega_r_start" valueReference="8" causality="parameter" variability="fixed" description="Initial rotor speed"><Real unit="rad/s" start="2.0" min="0"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="cp_table" valueReference="9" causality="parameter" variability="fixed" description="ROSCO Cp_Ct_Cq rotor-performance file of the C_P surface (pitch in degrees); empty: built-in CART surface"><String start=""/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="P_base" valueReference="10" causality="parameter" variability="fixed" description="Power base of P_e_pu"><Real unit="W" start="600e3" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 12 --><ScalarVariable name="drive_train" valueReference="11" causality="parameter" variability="fixed" description="Drive-train model: 1 = one-mass, Eq. (1); 2 = two-mass with a flexible low-speed shaft (Sec. II, Fig. 2)"><Enumeration declaredType="DriveTrain" start="1"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="J_g" valueReference="12" causality="parameter" variability="fixed" description="Generator inertia on the high-speed shaft (two-mass model only)"><Real unit="kg.m2" start="46" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 14 --><ScalarVariable name="K_g" valueReference="13" causality="parameter" variability="fixed" description="Generator external viscous damping on the high-speed shaft (two-mass model only)"><Real unit="N.m.s/rad" start="0" min="0"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="k_s" valueReference="14" causality="parameter" variability="fixed" description="Low-speed-shaft stiffness k_s of T_ls = k_s theta + c_s (omega_r - omega_g / n_g) (two-mass model only)"><Real unit="N.m/rad" start="2.4e7" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 16 --><ScalarVariable name="c_s" valueReference="15" causality="parameter" variability="fixed" description="Low-speed-shaft torsional damping c_s (two-mass model only)"><Real unit="N.m.s/rad" start="5.0e4" min="0"/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="eta_gen" valueReference="16" causality="parameter" variability="fixed" description="Generator efficiency eta_gen in P_e = eta_gen T_g omega_g / n_g"><Real unit="1" start="1.0" min="0" max="1"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 18 --><ScalarVariable name="tolerance" valueReference="17" causality="parameter" variability="fixed" description="Relative error tolerance of the internal integration; overridden by fmi2SetupExperiment's tolerance"><Real unit="1" start="1e-6" min="0" max="0.1"/><Annotations><Tool name="fmu_export"><Bounds maxExclusive="true" minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 19 --><ScalarVariable name="omega_r" valueReference="18" causality="output" variability="continuous" initial="calculated" description="Rotor (low-speed) speed omega_r, state of Eq. (1); never negative"><Real unit="rad/s" displayUnit="rpm"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="omega_g" valueReference="19" causality="output" variability="continuous" initial="calculated" description="Generator (high-speed) speed: n_g omega_r in the one-mass model, its own state in the two-mass model"><Real unit="rad/s" displayUnit="rpm"/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="T_a" valueReference="20" causality="output" variability="continuous" initial="calculated" description="Aerodynamic torque T_a = P_a/omega_r = 1/2 rho pi R^3 C_Q(lambda, beta) v^2, C_Q = C_P/lambda (Sec. II)"><Real unit="N.m"/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="lambda" valueReference="21" causality="output" variability="continuous" initial="calculated" description="Tip-speed ratio lambda = omega_r R / v (Sec. II), with v taken as at least 0.1 m/s"><Real unit="1"/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="C_p" valueReference="22" causality="output" variability="continuous" initial="calculated" description="Power coefficient C_P(lambda, beta) of the active surface (built-in CART surface or cp_table)"><Real unit="1"/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="P_aero" valueReference="23" causality="output" variability="continuous" initial="calculated" description="Aerodynamic power captured by the rotor, P_a = omega_r T_a = 1/2 rho pi R^2 C_P v^3 (Sec. II)"><Real unit="W" displayUnit="kW"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="P_e" valueReference="24" causality="output" variability="continuous" initial="calculated" description="Electrical power delivered, P_e = eta_gen T_g omega_g / n_g"><Real unit="W" displayUnit="kW"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="P_e_pu" valueReference="25" causality="output" variability="continuous" initial="calculated" description="Electrical power delivered in per unit, P_e / P_base"><Real unit="pu"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="shaft_torque" valueReference="26" causality="output" variability="continuous" initial="calculated" description="Low-speed shaft torque T_ls = k_s theta + c_s (omega_r - omega_g / n_g); T_g in the one-mass model"><Real unit="N.m"/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="C_Pmax" valueReference="27" causality="calculatedParameter" variability="fixed" description="Peak power coefficient of the active C_P surface at beta = 0"><Real unit="1"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="lambda_opt" valueReference="28" causality="calculatedParameter" variability="fixed" description="Tip-speed ratio of the C_P peak at beta = 0"><Real unit="1"/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="K_opt" valueReference="29" causality="calculatedParameter" variability="fixed" description="ISC gain of the active surface, K_opt = 1/2 rho pi R^5 C_Pmax / lambda_opt^3"><Real unit="N.m.s2/rad2"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies="1 3"/>
      <Unknown index="22" dependencies="1"/>
      <Unknown index="23" dependencies="1 3"/>
      <Unknown index="24" dependencies="1 3"/>
      <Unknown index="25" dependencies="2"/>
      <Unknown index="26" dependencies="2"/>
      <Unknown index="27" dependencies="2"/>
    </Outputs>
    <InitialUnknowns>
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
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
