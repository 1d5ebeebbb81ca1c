<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="PowerFlowController"
  guid="{8ead67ac-5e71-4809-a01e-6d823fe8967c}"
  description="Generator-torque and pitch controller of the wind turbine from cut-in to cut-out: paper Sec. III's Indirect Speed Control baseline (law 1) or adaptive Hamiltonian Surface Shaping and Power Flow Control (law 2), ROSCO's TSR-tracking PI torque control (law 3) or K w^2 with the reduced gain (law 4), under a rated-power ceiling with a gain-scheduled PI pitch controller and pitch actuator above rated; with first-order wind estimator, derivative filter, adaptive J_T and K_T estimates, torque limits, rate limit and actuator lag; Hamiltonian (2) and its rate as outputs"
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
    <Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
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
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="Hz/s"><BaseUnit s="-2"/></Unit>
    <Unit name="m/rad"><BaseUnit m="1" rad="-1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="ControlLaw" description="Generator-torque law">
      <Enumeration>
        <Item name="ISC" value="1" description="Indirect Speed Control T_g = K_opt w^2 - K_T w (paper Sec. III)"/>
        <Item name="HSSPFC" value="2" description="adaptive Hamiltonian surface shaping power flow control (the paper)"/>
        <Item name="TSR_PI" value="3" description="tip-speed-ratio tracking PI torque control (ROSCO)"/>
        <Item name="reduced_gain" value="4" description="K w^2 - K_T w with K = K_reduction K_opt"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="AeroTorqueModel" description="What law 2 takes for the aerodynamic torque">
      <Enumeration>
        <Item name="optimal_curve" value="1" description="K_opt w^2, the torque on the optimal C_P curve"/>
        <Item name="wind_estimate" value="2" description="1/2 rho pi R^2 C_P(lambda_hat) v_hat^3 / w from the wind estimate"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="AdaptationLaw" description="Adaptation of law 2">
      <Enumeration>
        <Item name="paper" value="1" description="the paper's gradient laws as printed"/>
        <Item name="robust" value="2" description="dead zone, sigma-modification and the excitation gate"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="FrequencySupport" description="Frequency support on f_grid">
      <Enumeration>
        <Item name="off" value="0" description="none (the paper's controller)"/>
        <Item name="inertia_droop" value="1" description="synthetic inertia, droop with dead band and LFSM-O"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="WindInput" description="Wind the controller uses">
      <Enumeration>
        <Item name="measured" value="0" description="the measured v_meas"/>
        <Item name="estimated" value="1" description="the immersion and invariance estimate v_est"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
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
    <!-- 3 --><ScalarVariable name="law" valueReference="2" causality="parameter" variability="tunable" description="Generator-torque law (every law runs under the rated-power ceiling P_rated/w and the pitch loop): 1 = Indirect Speed Control T_g = K_opt w^2 - K_T w (paper Sec. III); 2 = adaptive HSSPFC u = u_REF + Delta_u (default, the paper's controller; non-adaptive with gamma_1 = gamma_2 = 0); 3 = ROSCO's tip-speed-ratio tracking PI torque control on w - w_ref (Abbas et al., Wind Energ. Sci. 7, 2022); 4 = K w^2 - K_T w with the optimally reduced gain K = K_reduction K_opt (Johnson et al., IEEE Control Systems Magazine 26(3), 2006). Tunable: a switch between steps is bumpless through the torque actuator state and its rate limit (law 3's integral starts at the applied torque); the estimates are held while another law runs"><Enumeration declaredType="ControlLaw" start="2"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="aero_torque_model" valueReference="3" causality="parameter" variability="fixed" description="What law 2 uses for the aerodynamic torque M w^2 it cannot measure: 1 = K_opt w^2, the torque on the optimal C_P curve (default: no anemometer noise in the torque path, exact on the C_P peak, restoring away from it); 2 = 1/2 rho pi R^2 C_P(lambda_hat) v_hat^3 / w from the wind estimate and the built-in CART C_P curve"><Enumeration declaredType="AeroTorqueModel" start="1"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="consistent_reference" valueReference="4" causality="parameter" variability="fixed" description="true (default): omega_ref = lambda_opt v_ref/R with v_ref the derivative filter's low-pass state, so domega_ref_dt is exactly the derivative of the omega_ref tracked and dH/dt = -K_D e^2 holds in changing wind; false: the literal v_ref = v_hat, whose fed-forward derivative lags by tau_d and biases the estimates"><Boolean start="true"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="K_D" valueReference="5" causality="parameter" variability="tunable" description="Derivative (tracking) gain of Delta_u = K_D (w - w_ref). Default 2.5e5: error pole K_D/J_T = 0.64 1/s (1.6 s), 3.5x faster than the ISC loop at 7 m/s, while 0.1 rad/s of error asks only 25 kN.m (15 % of T_g_max). Tunable, from the next step"><Real unit="N.m.s/rad" start="250000.0" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 7 --><ScalarVariable name="gamma_1" valueReference="6" causality="parameter" variability="tunable" description="Inertia adaptation gain: dJ_T_hat/dt = -gamma_1 domega_ref_dt (w - w_ref); 0 = no adaptation. Default 4e5: estimate time constant K_D/(gamma_1 rms(domega_ref_dt)^2) of about 60 s in 7 m/s turbulence, well separated from the 1.6 s tracking loop. Tunable, from the next step"><Real unit="kg.m2.s2/rad2" start="400000.0" min="0"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="gamma_2" valueReference="7" causality="parameter" variability="tunable" description="Damping adaptation gain: dK_T_hat/dt = -gamma_2 w (w - w_ref); 0 = no adaptation. Default 200: time constant K_D/(gamma_2 w^2) of about 200 s at 2.5 rad/s, slow because K_T w is a small term that every torque residual pollutes. Tunable, from the next step"><Real unit="N.m.s2/rad3" start="200.0" min="0"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="tau_v" valueReference="8" causality="parameter" variability="fixed" description="Time constant of the first-order wind estimator v_hat = v_meas/(tau_v s + 1). Default 4 s (corner 0.04 Hz): faster wind costs torque swings beyond the actuator's limits in 7 m/s class-A turbulence (at 1 s the torque is at a limit 81 % of the time, at 4 s about 1 %); must be &gt; 0"><Real unit="s" start="4.0" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 10 --><ScalarVariable name="tau_d" valueReference="9" causality="parameter" variability="fixed" description="Time constant of the derivative filter s/(tau_d s + 1) on v_hat that gives dv_hat/dt and domega_ref_dt. Default 0.25 s, a quarter of tau_v: little added lag, v_hat being smooth already; must be &gt; 0"><Real unit="s" start="0.25" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 11 --><ScalarVariable name="tau_g" valueReference="10" causality="parameter" variability="fixed" description="Time constant of the generator torque actuator dT_g/dt = (sat(u) - T_g)/tau_g. Default 50 ms: a power-electronic torque loop 30x faster than the tracking loop; the actuator state is what gives T_g no direct feedthrough; must be &gt; 0"><Real unit="s" start="0.05" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 12 --><ScalarVariable name="T_g_max" valueReference="11" causality="parameter" variability="fixed" description="Generator torque limit on the rotor shaft: T_g stays in [0, T_g_max]. Default 162 kN.m, the CART's maximum rotor torque (paper Table I); the adaptation freezes at the limit"><Real unit="N.m" start="162000.0" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 13 --><ScalarVariable name="T_g_rate_max" valueReference="12" causality="parameter" variability="fixed" description="Generator torque rate limit. Default 100 kN.m/s: full range in 1.6 s, a drive-train protection rather than a bandwidth limit (tracking asks about 16 kN.m/s per 0.1 rad/s of error); the adaptation freezes while it acts"><Real unit="N.m/s" start="100000.0" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 14 --><ScalarVariable name="rho" valueReference="13" causality="parameter" variability="fixed" description="Air density for K_opt (and aero_torque_model 2). Default 1.225, the standard atmosphere, as the WindTurbine FMU"><Real unit="kg/m3" start="1.225" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 15 --><ScalarVariable name="R" valueReference="14" causality="parameter" variability="fixed" description="Rotor radius for omega_ref = lambda_opt v/R and K_opt. Default 21.65 m, the CART (43.3 m diameter, paper Table I)"><Real unit="m" start="21.65" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 16 --><ScalarVariable name="lambda_opt" valueReference="15" causality="parameter" variability="fixed" description="Optimal tip-speed ratio, the C_P peak tracked by omega_ref. Default 7.7, paper Table I and the peak of the built-in CART C_P surface"><Real unit="1" start="7.7" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 17 --><ScalarVariable name="C_p_max" valueReference="16" causality="parameter" variability="fixed" description="Peak power coefficient used for K_opt. Default 0.48001, C_P(7.7, 0) of the built-in CART surface shared with the WindTurbine FMU; at most the Betz limit 16/27"><Real unit="1" start="0.4800119028278747" min="0" max="0.5925925925925926"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 18 --><ScalarVariable name="K_opt" valueReference="17" causality="parameter" variability="fixed" description="Optimal-mode gain of ISC (and of M w^2 in law 2, model 1); 0 (default) = computed 1/2 rho pi R^5 C_p_max / lambda_opt^3 (9623 for the defaults), so the ISC steady state sits on the C_P peak; a positive value overrides it (to study a mistuned ISC)"><Real unit="N.m.s2/rad2" start="0" min="0"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="J_T" valueReference="18" causality="parameter" variability="fixed" description="Nominal rotor-side inertia: the reference value in H of Eq. (2) and in dH_dt. Default 3.9e5 kg.m2, the 2-bladed CART total, as the WindTurbine FMU"><Real unit="kg.m2" start="390000.0" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 20 --><ScalarVariable name="K_T" valueReference="19" causality="parameter" variability="fixed" description="Nominal drive-train damping on the rotor shaft: compensated by ISC (-K_T w) and the reference value in H and dH_dt. Default 400 N.m.s/rad, the WindTurbine FMU's CART value (2.5 kW of loss at 2.49 rad/s)"><Real unit="N.m.s/rad" start="400.0" min="0"/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="J_T_hat_start" valueReference="20" causality="parameter" variability="fixed" description="Initial inertia estimate J_T_hat. Default: the nominal J_T (the best prior knowledge); must lie within [J_T_hat_min, J_T_hat_max]"><Real unit="kg.m2" start="390000.0" min="0"/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="K_T_hat_start" valueReference="21" causality="parameter" variability="fixed" description="Initial damping estimate K_T_hat. Default: the nominal K_T; must lie within [K_T_hat_min, K_T_hat_max]"><Real unit="N.m.s/rad" start="400.0" min="0"/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="J_T_hat_min" valueReference="22" causality="parameter" variability="fixed" description="Lower projection bound of J_T_hat. Default 0.5 J_T: a rotor inertia is known to better than 50 % from its blade masses, so the bound only catches a wound-up estimate; must be &gt; 0"><Real unit="kg.m2" start="195000.0" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 24 --><ScalarVariable name="J_T_hat_max" valueReference="23" causality="parameter" variability="fixed" description="Upper projection bound of J_T_hat. Default 1.5 J_T"><Real unit="kg.m2" start="585000.0" min="0"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="K_T_hat_min" valueReference="24" causality="parameter" variability="fixed" description="Lower projection bound of K_T_hat. Default 0.5 K_T"><Real unit="N.m.s/rad" start="200.0"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="K_T_hat_max" valueReference="25" causality="parameter" variability="fixed" description="Upper projection bound of K_T_hat. Default 1.5 K_T"><Real unit="N.m.s/rad" start="600.0"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="tolerance" valueReference="26" causality="parameter" variability="fixed" description="Relative tolerance of the internal error-controlled integration of the controller states over a communication step (explicit Dormand-Prince 5(4) where the step lies well inside its stability region, Rosenbrock RODAS4 otherwise); a tolerance from fmi2SetupExperiment overrides it. Default 1e-6: the global error is about proportional to it, far below every effect the tests resolve; must lie in (0, 0.1)"><Real unit="1" start="1e-6" min="0" max="0.1"/><Annotations><Tool name="fmu_export"><Bounds maxExclusive="true" minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 28 --><ScalarVariable name="T_g" valueReference="27" causality="output" variability="continuous" initial="calculated" description="Generator torque command on the rotor shaft (connect WindTurbine.T_g): the actuator state, sat(u) through the lag tau_g and the rate limit; no direct feedthrough, so a master may break the controller-turbine loop here"><Real unit="N.m"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="omega_ref" valueReference="28" causality="output" variability="continuous" initial="calculated" description="Speed reference lambda_opt v_ref / R (v_ref = the derivative filter's low-pass state of v_hat if consistent_reference, else v_hat)"><Real unit="rad/s" displayUnit="rpm"/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="domega_ref_dt" valueReference="29" causality="output" variability="continuous" initial="calculated" description="Reference acceleration fed forward, (lambda_opt/R) times the filtered dv_hat/dt"><Real unit="rad/s2"/></ScalarVariable>
    <!-- 31 --><ScalarVariable name="v_hat" valueReference="30" causality="output" variability="continuous" initial="calculated" description="First-order estimate of the wind speed, v_meas/(tau_v s + 1)"><Real unit="m/s"/></ScalarVariable>
    <!-- 32 --><ScalarVariable name="dv_hat_dt" valueReference="31" causality="output" variability="continuous" initial="calculated" description="Filtered derivative of v_hat, s/(tau_d s + 1) applied to v_hat"><Real unit="m/s2"/></ScalarVariable>
    <!-- 33 --><ScalarVariable name="J_T_hat" valueReference="32" causality="output" variability="continuous" initial="calculated" description="Adapted inertia estimate (law 2; frozen while another law runs, the torque saturates or the excitation gate is closed; projected onto its bounds)"><Real unit="kg.m2"/></ScalarVariable>
    <!-- 34 --><ScalarVariable name="K_T_hat" valueReference="33" causality="output" variability="continuous" initial="calculated" description="Adapted damping estimate (law 2; frozen while another law runs, the torque saturates or the excitation gate is closed; projected onto its bounds)"><Real unit="N.m.s/rad"/></ScalarVariable>
    <!-- 35 --><ScalarVariable name="H" valueReference="34" causality="output" variability="continuous" initial="calculated" description="Hamiltonian of Eq. (2): 1/2 J_T (w - w_ref)^2 + 1/2 (J_T_hat - J_T)^2/gamma_1 + 1/2 (K_T_hat - K_T)^2/gamma_2 with the nominal J_T, K_T (a term is dropped when its gain is 0)"><Real unit="J"/></ScalarVariable>
    <!-- 36 --><ScalarVariable name="dH_dt" valueReference="35" causality="output" variability="continuous" initial="calculated" description="dH/dt along the controller's plant model J_T dw/dt = M w^2 - K_T w - T_g with the applied T_g; equals passivity_rate when the model is exact, T_g = u and the reference is consistent"><Real unit="W"/></ScalarVariable>
    <!-- 37 --><ScalarVariable name="passivity_rate" valueReference="36" causality="output" variability="continuous" initial="calculated" description="Passivity rate of Eq. (4) with the parameters cancelled: -K_D (w - w_ref)^2"><Real unit="W"/></ScalarVariable>
    <!-- 38 --><ScalarVariable name="omega_error" valueReference="37" causality="output" variability="continuous" initial="calculated" description="Speed tracking error w - w_ref"><Real unit="rad/s"/></ScalarVariable>
    <!-- 39 --><ScalarVariable name="u" valueReference="38" causality="output" variability="continuous" initial="calculated" description="The law's unsaturated torque command (ISC: K_opt w^2 - K_T w; HSSPFC: M w^2 - K_T_hat w - J_T_hat domega_ref_dt + K_D (w - w_ref))"><Real unit="N.m"/></ScalarVariable>
    <!-- 40 --><ScalarVariable name="T_a_hat" valueReference="39" causality="output" variability="continuous" initial="calculated" description="The aerodynamic torque M w^2 law 2 assumes (aero_torque_model 1: K_opt w^2; 2: from v_hat and C_P)"><Real unit="N.m"/></ScalarVariable>
    <!-- 41 --><ScalarVariable name="saturated" valueReference="40" causality="output" variability="discrete" initial="calculated" description="True while u is outside [floor, ceiling] (floor: 0, or torque_floor_fraction K_opt w^2 for law 2 with braking_limits; ceiling: min(T_g_max, P_rated/w), so true throughout region 3) or the rate limit acts; the adaptation is frozen meanwhile"><Boolean/></ScalarVariable>
    <!-- 42 --><ScalarVariable name="K_opt_used" valueReference="41" causality="calculatedParameter" variability="fixed" initial="calculated" description="The optimal-mode gain in use: K_opt if positive, else 1/2 rho pi R^5 C_p_max / lambda_opt^3"><Real unit="N.m.s2/rad2"/></ScalarVariable>
    <!-- 43 --><ScalarVariable name="P_rated" valueReference="42" causality="parameter" variability="fixed" description="Rated (electrical = mechanical, lossless generator) power. Every law caps the torque at P_rated/w, so the turbine delivers constant power above rated; default 600 kW, the CART rating (paper Table I)"><Real unit="W" start="600000.0" min="0" displayUnit="kW"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 44 --><ScalarVariable name="omega_rated" valueReference="43" causality="parameter" variability="fixed" description="Rated rotor speed: the set point of the pitch loop and the ceiling of omega_ref (laws 2 and 3). Default 41.7 rpm = 4.367 rad/s, the CART rotor at its generator's 1800 rpm through the 43.165 gearbox"><Real unit="rad/s" start="4.366813788489813" min="0" displayUnit="rpm"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 45 --><ScalarVariable name="omega_cut_in" valueReference="44" causality="parameter" variability="fixed" description="Rotor speed above which the generator is expected to deliver power; only for the zero-power time counter. Default lambda_opt 3/R = 1.067 rad/s, the optimal speed at the 3 m/s cut-in wind"><Real unit="rad/s" start="1.0669745958429562" min="0" displayUnit="rpm"/></ScalarVariable>
    <!-- 46 --><ScalarVariable name="K_reduction" valueReference="45" causality="parameter" variability="fixed" description="Law 4: its gain K as a fraction of K_opt. A gain below K_opt lets the rotor speed up sooner in gusts and gains energy in turbulent wind (Johnson et al. 2006). Default 0.95, the optimum of a sweep 0.6-1.0 over 1 h of the 7 m/s class-A wind (seeds 1-3; +0.17 % over K_opt, 0.9 and 1.0 are 0.05 and 0.17 % below it)"><Real unit="1" start="0.95" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 47 --><ScalarVariable name="vs_omega_n" valueReference="46" causality="parameter" variability="fixed" description="Law 3: natural frequency of the torque loop. Its speed reference is omega_ref capped at 0.97 omega_rated (ROSCO's torque-loop reference below the pitch loop's), so that above rated its integral winds up to the power ceiling. Gains K_p = 2 vs_zeta vs_omega_n J_T - K_opt w_ref, K_i = vs_omega_n^2 J_T place the poles of the rotor linearised on the optimal curve (ROSCO's VS PI tuning); default 0.3 rad/s"><Real unit="rad/s" start="0.3" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 48 --><ScalarVariable name="vs_zeta" valueReference="47" causality="parameter" variability="fixed" description="Law 3: damping ratio of the torque loop; default 0.7"><Real unit="1" start="0.7" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 49 --><ScalarVariable name="beta_min" valueReference="48" causality="parameter" variability="fixed" description="Lower pitch limit (fine pitch); the pitch stays here below rated"><Real unit="rad" start="0.0" displayUnit="deg"/></ScalarVariable>
    <!-- 50 --><ScalarVariable name="beta_max" valueReference="49" causality="parameter" variability="fixed" description="Upper pitch limit (towards feather); default 80 deg, beyond what 25 m/s needs (about 31 deg on the built-in surface)"><Real unit="rad" start="1.3962634015954636" displayUnit="deg"/></ScalarVariable>
    <!-- 51 --><ScalarVariable name="beta_rate_max" valueReference="50" causality="parameter" variability="fixed" description="Pitch rate limit of the actuator; default 18 deg/s, the upper end of hydraulic pitch rates (at 10 deg/s the rotor overspeeds by 13-18 % in class-A turbulence at 20-25 m/s)"><Real unit="rad/s" start="0.3141592653589793" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 52 --><ScalarVariable name="tau_beta" valueReference="51" causality="parameter" variability="fixed" description="Time constant of the pitch actuator d beta/dt = sat((beta_cmd - beta)/tau_beta, +-beta_rate_max); default 0.1 s; must be &gt; 0"><Real unit="s" start="0.1" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 53 --><ScalarVariable name="pitch_omega_n" valueReference="52" causality="parameter" variability="fixed" description="Design natural frequency of the above-rated pitch loop. The gains are scheduled on the pitch angle from dP/dbeta of the C_P surface at the rated operating point of each pitch (ROSCO's method): K_p = -(2 zeta omega_n + A)/B, K_i = -omega_n^2/B with A = (dT_a/dw + P_rated/w^2)/J_T, B = (dP/dbeta)/(w_rated J_T); default 1.5 rad/s (at 0.6 rad/s the rotor overspeeds by up to 18 % in class-A turbulence at 25 m/s, at 1.5 rad/s by 9 %)"><Real unit="rad/s" start="1.5" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 54 --><ScalarVariable name="pitch_zeta" valueReference="53" causality="parameter" variability="fixed" description="Design damping ratio of the pitch loop; default 0.7"><Real unit="1" start="0.7" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 55 --><ScalarVariable name="braking_limits" valueReference="54" causality="parameter" variability="fixed" description="Laws 2 and 3. true (default): law 2's inertia feedforward J_T_hat domega_ref_dt is bounded by feedforward_max and the torque never falls below torque_floor_fraction K_opt w^2, so the rotor is not over-braked in a lull and the generator never stops delivering; false: the paper's literal law (and ROSCO's PI with a zero torque floor), u clamped at 0 only"><Boolean start="true"/></ScalarVariable>
    <!-- 56 --><ScalarVariable name="feedforward_max" valueReference="55" causality="parameter" variability="fixed" description="Law 2 with braking_limits: bound on |J_T_hat domega_ref_dt|; default 40 kN.m, two thirds of the optimal-curve torque at 7 m/s"><Real unit="N.m" start="40000.0" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 57 --><ScalarVariable name="torque_floor_fraction" valueReference="56" causality="parameter" variability="fixed" description="Laws 2 and 3 with braking_limits: the torque floor as a fraction of the optimal-curve torque K_opt w^2; the adaptation freezes at the floor. Default 0.2, from a sweep 0-0.5 over 1 h of the 7 m/s class-A wind (seeds 1-3): 0 leaves 68-77 s per hour at zero power, 0.05-0.5 none, and the lower the floor the more energy (0.2: +0.2 % over 0.5). Law 2 releases it while the rotor is below 0.65 omega_ref (fully at 0.5 omega_ref), so that a rotor near stall can be unloaded; in [0, 1)"><Real unit="1" start="0.2" min="0" max="1"/><Annotations><Tool name="fmu_export"><Bounds maxExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 58 --><ScalarVariable name="adaptation" valueReference="57" causality="parameter" variability="fixed" description="Law 2 adaptation: 1 = the paper's gradient laws as printed (projection and the freeze at the torque limits only); 2 (default) = robust: the same laws driven by the dead-zoned error (Ioannou and Sun, Robust Adaptive Control, 1996, Sec. 8.5), with sigma-modification leakage toward J_T, K_T (Ioannou and Kokotovic 1983) and the persistency-of-excitation gate"><Enumeration declaredType="AdaptationLaw" start="2"/></ScalarVariable>
    <!-- 59 --><ScalarVariable name="sigma" valueReference="58" causality="parameter" variability="fixed" description="Robust adaptation: sigma-modification leakage rate, dtheta/dt = -gamma phi e_dz - sigma (theta - theta_nominal) for J_T_hat and K_T_hat; default 1/600 1/s: a bias stays bounded by 600 s of its drift rate; 0 = no leakage"><Real unit="1/s" start="0.0016666666666666668" min="0"/></ScalarVariable>
    <!-- 60 --><ScalarVariable name="dead_zone" valueReference="59" causality="parameter" variability="fixed" description="Robust adaptation: half-width of the dead zone on the speed error w - w_ref; the adaptation sees only the part beyond it. Default 0.1 rad/s = 25 kN.m / K_D: the error that an unmodelled torque of 25 kN.m (the gap between K_opt w^2 and the true aerodynamic torque off the C_P peak in gusts) leaves against K_D, so that such torque is not read as a parameter error"><Real unit="rad/s" start="0.1" min="0"/></ScalarVariable>
    <!-- 61 --><ScalarVariable name="pe_time_constant" valueReference="60" causality="parameter" variability="fixed" description="Robust adaptation: averaging time of the persistency-of-excitation monitor, a first-order low pass of domega_ref_dt^2 sampled per step; default 60 s, of the order of the inertia estimate's time constant; must be &gt; 0"><Real unit="s" start="60.0" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 62 --><ScalarVariable name="pe_threshold" valueReference="61" causality="parameter" variability="fixed" description="Robust adaptation: RMS of domega_ref_dt below which the adaptation freezes (fully open at twice it, linear between); default 0.02 rad/s2; 0 = never frozen"><Real unit="rad/s2" start="0.02" min="0"/></ScalarVariable>
    <!-- 63 --><ScalarVariable name="beta" valueReference="62" causality="output" variability="continuous" initial="calculated" description="Blade pitch after the actuator model (position and rate limits), for WindTurbine.beta; beta_min below rated; starts at the steady pitch of the start wind"><Real unit="rad" displayUnit="deg"/></ScalarVariable>
    <!-- 64 --><ScalarVariable name="beta_cmd" valueReference="63" causality="output" variability="continuous" initial="calculated" description="Pitch command of the gain-scheduled PI controller on w - omega_rated (sampled once per communication step)"><Real unit="rad" displayUnit="deg"/></ScalarVariable>
    <!-- 65 --><ScalarVariable name="K_p_pitch" valueReference="64" causality="output" variability="continuous" initial="calculated" description="Proportional pitch gain scheduled at the present pitch"><Real unit="s"/></ScalarVariable>
    <!-- 66 --><ScalarVariable name="K_i_pitch" valueReference="65" causality="output" variability="continuous" initial="calculated" description="Integral pitch gain scheduled at the present pitch"><Real unit="1"/></ScalarVariable>
    <!-- 67 --><ScalarVariable name="excitation_rms" valueReference="66" causality="output" variability="continuous" initial="calculated" description="The excitation monitor: RMS of domega_ref_dt over pe_time_constant (law 2)"><Real unit="rad/s2"/></ScalarVariable>
    <!-- 68 --><ScalarVariable name="adaptation_gate" valueReference="67" causality="output" variability="continuous" initial="calculated" description="The persistency-of-excitation gate multiplying the adaptation: 0 frozen, 1 open (always 1 with adaptation = 1)"><Real unit="1"/></ScalarVariable>
    <!-- 69 --><ScalarVariable name="time_zero_power" valueReference="68" causality="output" variability="continuous" initial="calculated" description="Time with T_g at or below 100 N.m while the rotor is above omega_cut_in: the generator delivering nothing"><Real unit="s"/></ScalarVariable>
    <!-- 70 --><ScalarVariable name="time_at_torque_floor" valueReference="69" causality="output" variability="continuous" initial="calculated" description="Time with u at or below the torque floor (law 2 with braking_limits: torque_floor_fraction K_opt w^2; else 0)"><Real unit="s"/></ScalarVariable>
    <!-- 71 --><ScalarVariable name="time_at_power_limit" valueReference="70" causality="output" variability="continuous" initial="calculated" description="Time with u at or above the rated-power ceiling P_rated/w"><Real unit="s"/></ScalarVariable>
    <!-- 72 --><ScalarVariable name="time_at_torque_max" valueReference="71" causality="output" variability="continuous" initial="calculated" description="Time with u at or above T_g_max where T_g_max is below P_rated/w"><Real unit="s"/></ScalarVariable>
    <!-- 73 --><ScalarVariable name="time_at_torque_rate_limit" valueReference="72" causality="output" variability="continuous" initial="calculated" description="Time with the generator torque at its rate limit"><Real unit="s"/></ScalarVariable>
    <!-- 74 --><ScalarVariable name="time_at_feedforward_limit" valueReference="73" causality="output" variability="continuous" initial="calculated" description="Time with the inertia feedforward at feedforward_max (law 2 with braking_limits)"><Real unit="s"/></ScalarVariable>
    <!-- 75 --><ScalarVariable name="time_at_pitch_rate_limit" valueReference="74" causality="output" variability="continuous" initial="calculated" description="Time with the pitch actuator at its rate limit"><Real unit="s"/></ScalarVariable>
    <!-- 76 --><ScalarVariable name="time_adaptation_frozen" valueReference="75" causality="output" variability="continuous" initial="calculated" description="Time with the adaptation frozen by the excitation monitor (law 2)"><Real unit="s"/></ScalarVariable>
    <!-- 77 --><ScalarVariable name="f_grid" valueReference="76" causality="input" variability="continuous" description="Grid frequency at the plant's terminal (from the grid model, or GridConverter.f_meas); used by the frequency support only; must be positive and finite"><Real unit="Hz" start="60" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 78 --><ScalarVariable name="P_ref" valueReference="77" causality="input" variability="continuous" description="Power reference for curtailment and reserve: the power ceiling is min(P_rated, P_ref); below rated wind the rotor speeds up and the pitch sheds the rest, so the plant keeps a reserve; laws 1-4. Start: the default P_rated (raise it with P_rated)"><Real unit="W" start="600000.0" min="0" displayUnit="kW"/></ScalarVariable>
    <!-- 79 --><ScalarVariable name="f_n" valueReference="78" causality="parameter" variability="fixed" description="Nominal grid frequency of the frequency support, 50 or 60 Hz"><Real unit="Hz" start="60" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 80 --><ScalarVariable name="frequency_support" valueReference="79" causality="parameter" variability="fixed" description="0 = off (the paper's controller); 1 = synthetic inertia, droop with dead band and LFSM-O on f_grid"><Enumeration declaredType="FrequencySupport" start="0"/></ScalarVariable>
    <!-- 81 --><ScalarVariable name="K_inertia" valueReference="80" causality="parameter" variability="fixed" description="Synthetic inertia gain: Delta P = -K_inertia P_rated (df/dt)/f_n, twice the inertia constant H of the machine emulated; 0 = no inertial response"><Real unit="s" start="10" min="0"/></ScalarVariable>
    <!-- 82 --><ScalarVariable name="tau_rocof" valueReference="81" causality="parameter" variability="fixed" description="Time constant of the df/dt filter (a filtered derivative exact for ramps)"><Real unit="s" start="0.1" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 83 --><ScalarVariable name="droop" valueReference="82" causality="parameter" variability="fixed" description="Frequency-sensitive droop s: Delta P = -P_rated (f - f_n - dead band)/(s f_n) on the power ceiling P_ref (RfG Art. 15(2)(d): 2-12 %)"><Real unit="1" start="0.05" min="0" max="0.12"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 84 --><ScalarVariable name="f_deadband" valueReference="83" causality="parameter" variability="fixed" description="Half-width of the droop's dead band around f_n (RfG Art. 15(2)(d): 0-500 mHz)"><Real unit="Hz" start="0.036" min="0" max="0.5"/></ScalarVariable>
    <!-- 85 --><ScalarVariable name="f_lfsm_o" valueReference="84" causality="parameter" variability="fixed" description="LFSM-O threshold above f_n (RfG Art. 13(2): 50.2-50.5 Hz on 50 Hz)"><Real unit="Hz" start="0.2" min="0" max="0.5"/></ScalarVariable>
    <!-- 86 --><ScalarVariable name="droop_lfsm_o" valueReference="85" causality="parameter" variability="fixed" description="LFSM-O droop: above the threshold the power falls from its value at the threshold by P_rated (f - f_n - f_lfsm_o)/(droop_lfsm_o f_n) (RfG Art. 13(2): 2-12 %)"><Real unit="1" start="0.05" min="0" max="0.12"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 87 --><ScalarVariable name="dP_support_max" valueReference="86" causality="parameter" variability="fixed" description="Bound of the synthetic-inertia power as a fraction of P_rated (GE WindINERTIA: about 10 %)"><Real unit="1" start="0.1" min="0" max="0.5"/></ScalarVariable>
    <!-- 88 --><ScalarVariable name="t_support_max" valueReference="87" causality="parameter" variability="fixed" description="Longest inertial support before the speed recovery begins"><Real unit="s" start="10" min="0"/></ScalarVariable>
    <!-- 89 --><ScalarVariable name="omega_support_min" valueReference="88" causality="parameter" variability="fixed" description="Rotor speed below which the inertial support stops and recovery begins"><Real unit="rad/s" start="1.6" min="0" displayUnit="rpm"/></ScalarVariable>
    <!-- 90 --><ScalarVariable name="recovery_rate" valueReference="89" causality="parameter" variability="fixed" description="Ramp of the power back to the tracking law after inertial support, fraction of P_rated per second; must be positive"><Real unit="1/s" start="0.05" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 91 --><ScalarVariable name="recovery_dip_max" valueReference="90" causality="parameter" variability="fixed" description="Largest dip below the pre-event power during the speed recovery, fraction of P_rated"><Real unit="1" start="0.05" min="0" max="1"/></ScalarVariable>
    <!-- 92 --><ScalarVariable name="rocof" valueReference="91" causality="output" variability="continuous" initial="calculated" description="Filtered rate of change of f_grid (sampled per communication step)"><Real unit="Hz/s"/></ScalarVariable>
    <!-- 93 --><ScalarVariable name="P_support" valueReference="92" causality="output" variability="continuous" initial="calculated" description="Power the frequency support adds to the tracking law's (negative: it takes power away)"><Real unit="W" displayUnit="kW"/></ScalarVariable>
    <!-- 94 --><ScalarVariable name="support_phase" valueReference="93" causality="output" variability="discrete" initial="calculated" description="Inertial response: 0 idle, 1 inertial support, 2 speed recovery"><Integer/></ScalarVariable>
    <!-- 95 --><ScalarVariable name="P_cap" valueReference="94" causality="output" variability="continuous" initial="calculated" description="Power ceiling in use: min(P_rated, P_ref + droop, LFSM-O limit)"><Real unit="W" displayUnit="kW"/></ScalarVariable>
    <!-- 96 --><ScalarVariable name="E_support" valueReference="95" causality="output" variability="continuous" initial="calculated" description="Energy the frequency support has added since the start"><Real unit="J"/></ScalarVariable>
    <!-- 97 --><ScalarVariable name="wind_estimator" valueReference="96" causality="parameter" variability="fixed" description="Wind the controller uses: 0 = the measured v_meas (default); 1 = the immersion and invariance estimate v_est from omega_r, T_g and beta (ROSCO's WSE), v_meas then only seeds it at the start"><Enumeration declaredType="WindInput" start="0"/></ScalarVariable>
    <!-- 98 --><ScalarVariable name="gamma_wse" valueReference="97" causality="parameter" variability="fixed" description="Gain of the wind-speed estimator, v_est = xi + gamma_wse omega_r: convergence time constant J_T/(gamma_wse dT_a/dv), about 1 s at 7 m/s; must be positive"><Real unit="m/rad" start="15" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 99 --><ScalarVariable name="v_est" valueReference="98" causality="output" variability="continuous" initial="calculated" description="The immersion and invariance estimate of the rotor-effective wind (with wind_estimator = 1; its start value otherwise)"><Real unit="m/s"/></ScalarVariable>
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
      <Unknown index="63" dependencies=""/>
      <Unknown index="64" dependencies=""/>
      <Unknown index="65" dependencies=""/>
      <Unknown index="66" dependencies=""/>
      <Unknown index="67" dependencies=""/>
      <Unknown index="68" dependencies=""/>
      <Unknown index="69" dependencies=""/>
      <Unknown index="70" dependencies=""/>
      <Unknown index="71" dependencies=""/>
      <Unknown index="72" dependencies=""/>
      <Unknown index="73" dependencies=""/>
      <Unknown index="74" dependencies=""/>
      <Unknown index="75" dependencies=""/>
      <Unknown index="76" dependencies=""/>
      <Unknown index="92" dependencies=""/>
      <Unknown index="93" dependencies=""/>
      <Unknown index="94" dependencies=""/>
      <Unknown index="95" dependencies=""/>
      <Unknown index="96" dependencies=""/>
      <Unknown index="99" dependencies=""/>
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
      <Unknown index="63"/>
      <Unknown index="64"/>
      <Unknown index="65"/>
      <Unknown index="66"/>
      <Unknown index="67"/>
      <Unknown index="68"/>
      <Unknown index="69"/>
      <Unknown index="70"/>
      <Unknown index="71"/>
      <Unknown index="72"/>
      <Unknown index="73"/>
      <Unknown index="74"/>
      <Unknown index="75"/>
      <Unknown index="76"/>
      <Unknown index="92"/>
      <Unknown index="93"/>
      <Unknown index="94"/>
      <Unknown index="95"/>
      <Unknown index="96"/>
      <Unknown index="99"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
