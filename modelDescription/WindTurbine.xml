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
    <!-- 1 --><ScalarVariable name="v" valueReference="0" causality="input" variability="continuous" description="Rotor-effective wind speed v of P_a = 1/2 rho pi R^2 C_P v^3 (Sec. II); held over a step; at or below 0.1 m/s lambda is formed with v = 0.1 m/s and T_a goes to zero with v^2 (warned once per episode)"><Real unit="m/s" start="7"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="T_g" valueReference="1" causality="input" variability="continuous" description="Generator torque referred to the rotor (low-speed) shaft, T_g = n_g T_em of Eq. (1); the start value is the ISC torque K_opt w^2 - K_T w at the optimal speed w = 7.7 * 7 / 21.65 rad/s for 7 m/s"><Real unit="N.m" start="58650.94"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="beta" valueReference="2" causality="input" variability="continuous" description="Blade pitch angle beta of C_P(lambda, beta); 0 = fine pitch (the C_P peak)"><Real unit="rad" displayUnit="deg" start="0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="R" valueReference="3" causality="parameter" variability="fixed" description="Rotor radius R (paper Table I: rotor diameter 43.3 m); must be > 0"><Real unit="m" start="21.65" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 5 --><ScalarVariable name="rho" valueReference="4" causality="parameter" variability="fixed" description="Air density rho; 1.225 is the usual sea-level default (NREL CART published studies; the Colorado site at about 1850 m is nearer 1.0); must be > 0"><Real unit="kg/m3" start="1.225" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 6 --><ScalarVariable name="J_T" valueReference="5" causality="parameter" variability="fixed" description="Total drive-train inertia referred to the rotor shaft, J_T = J_r + n_g^2 J_g of Eq. (1) (NREL CART published studies: about 3.9e5 kg.m2 for the 2-bladed machine, generator included); must be > 0"><Real unit="kg.m2" start="3.9e5" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 7 --><ScalarVariable name="K_T" valueReference="6" causality="parameter" variability="fixed" description="Total viscous friction referred to the rotor shaft, K_T = K_r + n_g^2 K_g of Eq. (1) (assumption, no published CART value: 2.5 kW of loss at the 7 m/s optimum, about 1.7 %); must be >= 0"><Real unit="N.m.s/rad" start="400" min="0"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="n_g" valueReference="7" causality="parameter" variability="fixed" description="Gearbox ratio n_g = omega_g / omega_ls = T_ls / T_hs (paper Table I: 43.165); must be > 0"><Real unit="1" start="43.165" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 9 --><ScalarVariable name="omega_r_start" valueReference="8" causality="parameter" variability="fixed" description="Initial rotor speed; the start value lies below the 7 m/s optimum 2.49 rad/s so that the reference run shows the approach to equilibrium; must be >= 0"><Real unit="rad/s" start="2.0" min="0"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="cp_table" valueReference="9" causality="parameter" variability="fixed" description="Empty: the built-in analytic CART C_P surface (Heier/Slootweg form scaled to peak at lambda = 7.7). Otherwise a ROSCO Cp_Ct_Cq.&lt;turbine&gt;.txt rotor-performance file (pitch in degrees); a relative path is resolved against the FMU's resources folder, which ships Cp_Ct_Cq.CART_analytic.txt; a regular file of at most 64 MiB (lines at most 64 KiB, at most 2^20 table entries), FIFOs, devices and folders are refused unread; bicubic-spline interpolation, edge values held outside the table"><String start=""/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="P_base" valueReference="10" causality="parameter" variability="fixed" description="Power base of P_e_pu (paper Table I: 600 kW generator electric power); must be > 0"><Real unit="W" start="600e3" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 12 --><ScalarVariable name="drive_train" valueReference="11" causality="parameter" variability="fixed" description="Drive-train model: 1 = one-mass, Eq. (1); 2 = two-mass of Sec. II, Fig. 2 (J_r = J_T - n_g^2 J_g, K_r = K_T - n_g^2 K_g, flexible low-speed shaft k_s, c_s)"><Enumeration declaredType="DriveTrain" start="1"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="J_g" valueReference="12" causality="parameter" variability="fixed" description="Generator inertia on the high-speed shaft (NREL CART published studies: about 46 kg.m2, 8.6e4 kg.m2 referred to the rotor); two-mass model only; must be > 0 and n_g^2 J_g below J_T"><Real unit="kg.m2" start="46" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 14 --><ScalarVariable name="K_g" valueReference="13" causality="parameter" variability="fixed" description="Generator external viscous damping on the high-speed shaft (assumption: 0, all of K_T lumped on the rotor shaft); two-mass model only; must be >= 0 and n_g^2 K_g at most K_T"><Real unit="N.m.s/rad" start="0" min="0"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="k_s" valueReference="14" causality="parameter" variability="fixed" description="Low-speed-shaft torsional stiffness, T_ls = k_s theta + c_s (omega_r - omega_g / n_g) (a chosen value that puts the free-free drive-train mode at 3.0 Hz; the CART's tuned structural model is in K. A. Stol, NREL/SR-500-32087, 2004); two-mass model only; must be > 0"><Real unit="N.m/rad" start="2.4e7" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 16 --><ScalarVariable name="c_s" valueReference="15" causality="parameter" variability="fixed" description="Low-speed-shaft torsional damping (assumption: about 2 % of critical damping of the drive-train mode); two-mass model only; must be >= 0"><Real unit="N.m.s/rad" start="5.0e4" min="0"/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="eta_gen" valueReference="16" causality="parameter" variability="fixed" description="Generator efficiency in P_e = eta_gen T_g omega_g / n_g (1 = the paper's lossless generator); must lie in (0, 1]"><Real unit="1" start="1.0" min="0" max="1"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 18 --><ScalarVariable name="tolerance" valueReference="17" causality="parameter" variability="fixed" description="Relative local error tolerance of the internal integration (explicit Dormand-Prince 5(4) where the communication step lies well inside its stability region, Rosenbrock RODAS4 otherwise); overridden by a tolerance from fmi2SetupExperiment; must lie in (0, 0.1)"><Real unit="1" start="1e-6" min="0" max="0.1"/><Annotations><Tool name="fmu_export"><Bounds maxExclusive="true" minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 19 --><ScalarVariable name="omega_r" valueReference="18" causality="output" variability="continuous" initial="calculated" description="Rotor (low-speed) speed omega_r, state of Eq. (1); never negative (a rotor pushed backwards at standstill is held)"><Real unit="rad/s" displayUnit="rpm"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="omega_g" valueReference="19" causality="output" variability="continuous" initial="calculated" description="Generator (high-speed) speed omega_g: n_g omega_r in the one-mass model, its own state in the two-mass model"><Real unit="rad/s" displayUnit="rpm"/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="T_a" valueReference="20" causality="output" variability="continuous" initial="calculated" description="Aerodynamic torque T_a = P_a / omega_r = 1/2 rho pi R^3 C_Q(lambda, beta) v^2, C_Q = C_P / lambda (Sec. II; the paper's printed 1/rho is a typo for 1/2 rho); finite at standstill"><Real unit="N.m"/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="lambda" valueReference="21" causality="output" variability="continuous" initial="calculated" description="Tip-speed ratio lambda = omega_r R / v (Sec. II), with v taken as at least 0.1 m/s"><Real unit="1"/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="C_p" valueReference="22" causality="output" variability="continuous" initial="calculated" description="Power coefficient C_P(lambda, beta) of the active surface (built-in CART surface or cp_table)"><Real unit="1"/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="P_aero" valueReference="23" causality="output" variability="continuous" initial="calculated" description="Aerodynamic power captured by the rotor, P_a = omega_r T_a = 1/2 rho pi R^2 C_P v^3 (Sec. II)"><Real unit="W" displayUnit="kW"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="P_e" valueReference="24" causality="output" variability="continuous" initial="calculated" description="Electrical power delivered, P_e = eta_gen T_g omega_g / n_g (= eta_gen T_em omega_g; eta_gen T_g omega_r in the one-mass model)"><Real unit="W" displayUnit="kW"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="P_e_pu" valueReference="25" causality="output" variability="continuous" initial="calculated" description="Electrical power delivered in per unit, P_e / P_base"><Real unit="pu"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="shaft_torque" valueReference="26" causality="output" variability="continuous" initial="calculated" description="Low-speed shaft torque T_ls = k_s theta + c_s (omega_r - omega_g / n_g) of the two-mass model; equal to T_g in the one-mass model (rigid shaft)"><Real unit="N.m"/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="C_Pmax" valueReference="27" causality="calculatedParameter" variability="fixed" description="Peak power coefficient of the active C_P surface at beta = 0 (built-in CART surface: 0.480011903 at lambda = 7.7, paper Table I)"><Real unit="1"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="lambda_opt" valueReference="28" causality="calculatedParameter" variability="fixed" description="Tip-speed ratio of the C_P peak at beta = 0 (built-in CART surface: 7.7, paper Table I)"><Real unit="1"/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="K_opt" valueReference="29" causality="calculatedParameter" variability="fixed" description="ISC gain of the active surface, K_opt = 1/2 rho pi R^5 C_Pmax / lambda_opt^3 (T_g = K_opt omega^2 - K_T omega holds the rotor on the C_P peak; 9623.33 for the built-in surface at rho = 1.225)"><Real unit="N.m.s2/rad2"/></ScalarVariable>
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
