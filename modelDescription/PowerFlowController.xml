<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="PowerFlowController"
  guid="{8ead67ac-5e71-4809-a01e-6d823fe8967c}"
  description="Generator-torque controller of the wind turbine, paper Sec. III: Indirect Speed Control baseline (law 1) or adaptive Hamiltonian Surface Shaping and Power Flow Control (law 2) with first-order wind estimator, derivative filter, adaptive J_T and K_T estimates, torque limits, rate limit and actuator lag; Hamiltonian (2) and its rate as outputs"
  author="hsspfc-fmu developers"
  version="0.1.0"
  license="MIT OR Apache-2.0"
  generationTool="hsspfc-fmu (Rust)"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="PowerFlowController"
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
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/><DisplayUnit name="rpm" factor="9.549296585513721"/></Unit>
    <Unit name="rad/s2"><BaseUnit s="-2" rad="1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/><DisplayUnit name="kN.m" factor="0.001"/></Unit>
    <Unit name="N.m/s"><BaseUnit kg="1" m="2" s="-3"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="N.m.s2/rad2"><BaseUnit kg="1" m="2" rad="-2"/></Unit>
    <Unit name="N.m.s2/rad3"><BaseUnit kg="1" m="2" rad="-3"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="kg.m2.s2/rad2"><BaseUnit kg="1" m="2" s="2" rad="-2"/></Unit>
    <Unit name="kg/m3"><BaseUnit kg="1" m="-3"/></Unit>
    <Unit name="J"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="W"><BaseUnit kg="1" m="2" s="-3"/><DisplayUnit name="kW" factor="0.001"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Errors: refused calls and arguments, invalid parameters (named by their FMU variable), non-finite inputs, integration failures"/>
    <Category name="logStatusWarning" description="Warnings: a tunable parameter or input set between steps was refused (the previous value stays in use)"/>
    <Category name="logEvents" description="Events of the run: the K_opt in use at initialization, entering and leaving torque saturation"/>
    <Category name="logCalls" description="Every FMI call with its arguments"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="60" stepSize="0.01"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="omega_r" valueReference="0" causality="input" variability="continuous" description="Measured rotor speed (rotor, low-speed shaft); connect WindTurbine.omega_r. Start: the optimal speed lambda_opt v/R = 7.7 x 7/21.65 at 7 m/s"><Real unit="rad/s" start="2.489607390300231" min="0" displayUnit="rpm"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="v_meas" valueReference="1" causality="input" variability="continuous" description="Measured (rotor-effective) wind speed fed to the first-order estimator; start 7 m/s, the paper's mean wind"><Real unit="m/s" start="7" min="0"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="law" valueReference="2" causality="parameter" variability="tunable" description="Control law: 1 = Indirect Speed Control baseline T_g = K_opt w^2 - K_T w, 2 = adaptive HSSPFC u = u_REF + Delta_u (default, the paper's controller). Tunable: a switch between steps is bumpless through the torque actuator state and its rate limit; the estimates are held while law 1 runs"><Integer start="2" min="1" max="2"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="aero_torque_model" valueReference="3" causality="parameter" variability="fixed" description="What law 2 uses for the aerodynamic torque M w^2 it cannot measure: 1 = K_opt w^2, the torque on the optimal C_P curve (default: no anemometer noise in the torque path, exact on the C_P peak, restoring away from it); 2 = 1/2 rho pi R^2 C_P(lambda_hat) v_hat^3 / w from the wind estimate and the built-in CART C_P curve"><Integer start="1" min="1" max="2"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="consistent_reference" valueReference="4" causality="parameter" variability="fixed" description="true (default): omega_ref = lambda_opt v_ref/R with v_ref the derivative filter's low-pass state, so domega_ref_dt is exactly the derivative of the omega_ref tracked and dH/dt = -K_D e^2 holds in changing wind; false: the literal v_ref = v_hat, whose fed-forward derivative lags by tau_d and biases the estimates"><Boolean start="true"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="K_D" valueReference="5" causality="parameter" variability="tunable" description="Derivative (tracking) gain of Delta_u = K_D (w - w_ref). Default 2.5e5: error pole K_D/J_T = 0.64 1/s (1.6 s), 3.5x faster than the ISC loop at 7 m/s, while 0.1 rad/s of error asks only 25 kN.m (15 % of T_g_max). Tunable, from the next step"><Real unit="N.m.s/rad" start="250000.0" min="0"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="gamma_1" valueReference="6" causality="parameter" variability="tunable" description="Inertia adaptation gain: dJ_T_hat/dt = -gamma_1 domega_ref_dt (w - w_ref); 0 = no adaptation. Default 4e5: estimate time constant K_D/(gamma_1 rms(domega_ref_dt)^2) of about 60 s in 7 m/s turbulence, well separated from the 1.6 s tracking loop. Tunable, from the next step"><Real unit="kg.m2.s2/rad2" start="400000.0" min="0"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="gamma_2" valueReference="7" causality="parameter" variability="tunable" description="Damping adaptation gain: dK_T_hat/dt = -gamma_2 w (w - w_ref); 0 = no adaptation. Default 200: time constant K_D/(gamma_2 w^2) of about 200 s at 2.5 rad/s, slow because K_T w is a small term that every torque residual pollutes. Tunable, from the next step"><Real unit="N.m.s2/rad3" start="200.0" min="0"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="tau_v" valueReference="8" causality="parameter" variability="fixed" description="Time constant of the first-order wind estimator v_hat = v_meas/(tau_v s + 1). Default 4 s (corner 0.04 Hz): faster wind costs torque swings beyond the actuator's limits in 7 m/s class-A turbulence (at 1 s the torque is at a limit 81 % of the time, at 4 s about 1 %); must be &gt; 0"><Real unit="s" start="4.0"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="tau_d" valueReference="9" causality="parameter" variability="fixed" description="Time constant of the derivative filter s/(tau_d s + 1) on v_hat that gives dv_hat/dt and domega_ref_dt. Default 0.25 s, a quarter of tau_v: little added lag, v_hat being smooth already; must be &gt; 0"><Real unit="s" start="0.25"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="tau_g" valueReference="10" causality="parameter" variability="fixed" description="Time constant of the generator torque actuator dT_g/dt = (sat(u) - T_g)/tau_g. Default 50 ms: a power-electronic torque loop 30x faster than the tracking loop; the actuator state is what gives T_g no direct feedthrough; must be &gt; 0"><Real unit="s" start="0.05"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="T_g_max" valueReference="11" causality="parameter" variability="fixed" description="Generator torque limit on the rotor shaft: T_g stays in [0, T_g_max]. Default 162 kN.m, the CART's maximum rotor torque (paper Table I); the adaptation freezes at the limit"><Real unit="N.m" start="162000.0" min="0"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="T_g_rate_max" valueReference="12" causality="parameter" variability="fixed" description="Generator torque rate limit. Default 100 kN.m/s: full range in 1.6 s, a drive-train protection rather than a bandwidth limit (tracking asks about 16 kN.m/s per 0.1 rad/s of error); the adaptation freezes while it acts"><Real unit="N.m/s" start="100000.0" min="0"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="rho" valueReference="13" causality="parameter" variability="fixed" description="Air density for K_opt (and aero_torque_model 2). Default 1.225, the standard atmosphere, as the WindTurbine FMU"><Real unit="kg/m3" start="1.225" min="0"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="R" valueReference="14" causality="parameter" variability="fixed" description="Rotor radius for omega_ref = lambda_opt v/R and K_opt. Default 21.65 m, the CART (43.3 m diameter, paper Table I)"><Real unit="m" start="21.65" min="0"/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="lambda_opt" valueReference="15" causality="parameter" variability="fixed" description="Optimal tip-speed ratio, the C_P peak tracked by omega_ref. Default 7.7, paper Table I and the peak of the built-in CART C_P surface"><Real unit="1" start="7.7" min="0"/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="C_p_max" valueReference="16" causality="parameter" variability="fixed" description="Peak power coefficient used for K_opt. Default 0.48001, C_P(7.7, 0) of the built-in CART surface shared with the WindTurbine FMU; at most the Betz limit 16/27"><Real unit="1" start="0.4800119028278747" min="0" max="0.5925925925925926"/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="K_opt" valueReference="17" causality="parameter" variability="fixed" description="Optimal-mode gain of ISC (and of M w^2 in law 2, model 1); 0 (default) = computed 1/2 rho pi R^5 C_p_max / lambda_opt^3 (9623 for the defaults), so the ISC steady state sits on the C_P peak; a positive value overrides it (to study a mistuned ISC)"><Real unit="N.m.s2/rad2" start="0" min="0"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="J_T" valueReference="18" causality="parameter" variability="fixed" description="Nominal rotor-side inertia: the reference value in H of Eq. (2) and in dH_dt. Default 3.9e5 kg.m2, the 2-bladed CART total, as the WindTurbine FMU"><Real unit="kg.m2" start="390000.0" min="0"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="K_T" valueReference="19" causality="parameter" variability="fixed" description="Nominal drive-train damping on the rotor shaft: compensated by ISC (-K_T w) and the reference value in H and dH_dt. Default 400 N.m.s/rad, the WindTurbine FMU's CART value (2.5 kW of loss at 2.49 rad/s)"><Real unit="N.m.s/rad" start="400.0" min="0"/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="J_T_hat_start" valueReference="20" causality="parameter" variability="fixed" description="Initial inertia estimate J_T_hat. Default: the nominal J_T (the best prior knowledge); must lie within [J_T_hat_min, J_T_hat_max]"><Real unit="kg.m2" start="390000.0" min="0"/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="K_T_hat_start" valueReference="21" causality="parameter" variability="fixed" description="Initial damping estimate K_T_hat. Default: the nominal K_T; must lie within [K_T_hat_min, K_T_hat_max]"><Real unit="N.m.s/rad" start="400.0" min="0"/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="J_T_hat_min" valueReference="22" causality="parameter" variability="fixed" description="Lower projection bound of J_T_hat. Default 0.2 J_T: far outside any credible error, it only stops a wound-up estimate; must be &gt; 0"><Real unit="kg.m2" start="78000.0" min="0"/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="J_T_hat_max" valueReference="23" causality="parameter" variability="fixed" description="Upper projection bound of J_T_hat. Default 5 J_T"><Real unit="kg.m2" start="1950000.0" min="0"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="K_T_hat_min" valueReference="24" causality="parameter" variability="fixed" description="Lower projection bound of K_T_hat. Default 0: a passive drive train has no negative damping"><Real unit="N.m.s/rad" start="0.0"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="K_T_hat_max" valueReference="25" causality="parameter" variability="fixed" description="Upper projection bound of K_T_hat. Default 10 K_T"><Real unit="N.m.s/rad" start="4000.0"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="tolerance" valueReference="26" causality="parameter" variability="fixed" description="Relative tolerance of the internal error-controlled integration of the controller states over a communication step (explicit Dormand-Prince 5(4) where the step lies well inside its stability region, Rosenbrock RODAS4 otherwise); a tolerance from fmi2SetupExperiment overrides it. Default 1e-6: the global error is about proportional to it, far below every effect the tests resolve; must lie in (0, 0.1)"><Real unit="1" start="1e-6" min="0"/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="T_g" valueReference="27" causality="output" variability="continuous" initial="calculated" description="Generator torque command on the rotor shaft (connect WindTurbine.T_g): the actuator state, sat(u) through the lag tau_g and the rate limit; no direct feedthrough, so a master may break the controller-turbine loop here"><Real unit="N.m"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="omega_ref" valueReference="28" causality="output" variability="continuous" initial="calculated" description="Speed reference lambda_opt v_ref / R (v_ref = the derivative filter's low-pass state of v_hat if consistent_reference, else v_hat)"><Real unit="rad/s" displayUnit="rpm"/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="domega_ref_dt" valueReference="29" causality="output" variability="continuous" initial="calculated" description="Reference acceleration fed forward, (lambda_opt/R) times the filtered dv_hat/dt"><Real unit="rad/s2"/></ScalarVariable>
    <!-- 31 --><ScalarVariable name="v_hat" valueReference="30" causality="output" variability="continuous" initial="calculated" description="First-order estimate of the wind speed, v_meas/(tau_v s + 1)"><Real unit="m/s"/></ScalarVariable>
    <!-- 32 --><ScalarVariable name="dv_hat_dt" valueReference="31" causality="output" variability="continuous" initial="calculated" description="Filtered derivative of v_hat, s/(tau_d s + 1) applied to v_hat"><Real unit="m/s2"/></ScalarVariable>
    <!-- 33 --><ScalarVariable name="J_T_hat" valueReference="32" causality="output" variability="continuous" initial="calculated" description="Adapted inertia estimate (frozen while law 1 runs or the torque saturates, projected onto its bounds)"><Real unit="kg.m2"/></ScalarVariable>
    <!-- 34 --><ScalarVariable name="K_T_hat" valueReference="33" causality="output" variability="continuous" initial="calculated" description="Adapted damping estimate (frozen while law 1 runs or the torque saturates, projected onto its bounds)"><Real unit="N.m.s/rad"/></ScalarVariable>
    <!-- 35 --><ScalarVariable name="H" valueReference="34" causality="output" variability="continuous" initial="calculated" description="Hamiltonian of Eq. (2): 1/2 J_T (w - w_ref)^2 + 1/2 (J_T_hat - J_T)^2/gamma_1 + 1/2 (K_T_hat - K_T)^2/gamma_2 with the nominal J_T, K_T (a term is dropped when its gain is 0)"><Real unit="J"/></ScalarVariable>
    <!-- 36 --><ScalarVariable name="dH_dt" valueReference="35" causality="output" variability="continuous" initial="calculated" description="dH/dt along the controller's plant model J_T dw/dt = M w^2 - K_T w - T_g with the applied T_g; equals passivity_rate when the model is exact, T_g = u and the reference is consistent"><Real unit="W"/></ScalarVariable>
    <!-- 37 --><ScalarVariable name="passivity_rate" valueReference="36" causality="output" variability="continuous" initial="calculated" description="Passivity rate of Eq. (4) with the parameters cancelled: -K_D (w - w_ref)^2"><Real unit="W"/></ScalarVariable>
    <!-- 38 --><ScalarVariable name="omega_error" valueReference="37" causality="output" variability="continuous" initial="calculated" description="Speed tracking error w - w_ref"><Real unit="rad/s"/></ScalarVariable>
    <!-- 39 --><ScalarVariable name="u" valueReference="38" causality="output" variability="continuous" initial="calculated" description="The law's unsaturated torque command (ISC: K_opt w^2 - K_T w; HSSPFC: M w^2 - K_T_hat w - J_T_hat domega_ref_dt + K_D (w - w_ref))"><Real unit="N.m"/></ScalarVariable>
    <!-- 40 --><ScalarVariable name="T_a_hat" valueReference="39" causality="output" variability="continuous" initial="calculated" description="The aerodynamic torque M w^2 law 2 assumes (aero_torque_model 1: K_opt w^2; 2: from v_hat and C_P)"><Real unit="N.m"/></ScalarVariable>
    <!-- 41 --><ScalarVariable name="saturated" valueReference="40" causality="output" variability="discrete" initial="calculated" description="True while u is outside [0, T_g_max] or the rate limit acts; the adaptation is frozen meanwhile"><Boolean/></ScalarVariable>
    <!-- 42 --><ScalarVariable name="K_opt_used" valueReference="41" causality="calculatedParameter" variability="fixed" initial="calculated" description="The optimal-mode gain in use: K_opt if positive, else 1/2 rho pi R^5 C_p_max / lambda_opt^3"><Real unit="N.m.s2/rad2"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="28" dependencies=""/>
      <Unknown index="29" dependencies=""/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="34" dependencies=""/>
      <Unknown index="35" dependencies="1"/>
      <Unknown index="36" dependencies="1 2"/>
      <Unknown index="37" dependencies="1"/>
      <Unknown index="38" dependencies="1"/>
      <Unknown index="39" dependencies="1"/>
      <Unknown index="40" dependencies="1"/>
      <Unknown index="41" dependencies="1"/>
    </Outputs>
    <InitialUnknowns>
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
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
