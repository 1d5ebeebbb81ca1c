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
    <!-- 1 --><ScalarVariable name="omega_r" valueReference="0" causality="input" variability="continuous" description="Measured rotor speed (rotor, low-speed shaft); connect WindTurbine.omega_r"><Real unit="rad/s" start="2.489607390300231" displayUnit="rpm"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="v_meas" valueReference="1" causality="input" variability="continuous" description="Measured (rotor-effective) wind speed fed to the first-order estimator"><Real unit="m/s" start="7"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="law" valueReference="2" causality="parameter" variability="tunable" description="Generator-torque law: 1 = ISC, 2 = adaptive HSSPFC (the paper), 3 = TSR-tracking PI, 4 = reduced-gain ISC"><Enumeration declaredType="ControlLaw" start="2"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="aero_torque_model" valueReference="3" causality="parameter" variability="fixed" description="Aerodynamic torque M w^2 that law 2 assumes: 1 = K_opt w^2 (optimal curve); 2 = from the wind estimate"><Enumeration declaredType="AeroTorqueModel" start="1"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="consistent_reference" valueReference="4" causality="parameter" variability="fixed" description="true: omega_ref from the derivative filter's low-pass state of v_hat; false: the literal v_ref = v_hat"><Boolean start="true"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="K_D" valueReference="5" causality="parameter" variability="tunable" description="Derivative (tracking) gain K_D of Delta_u = K_D (w - w_ref) (Sec. III)"><Real unit="N.m.s/rad" start="250000.0" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 7 --><ScalarVariable name="gamma_1" valueReference="6" causality="parameter" variability="tunable" description="Inertia adaptation gain gamma_1: dJ_T_hat/dt = -gamma_1 domega_ref_dt (w - w_ref); 0 = no adaptation"><Real unit="kg.m2.s2/rad2" start="400000.0" min="0"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="gamma_2" valueReference="7" causality="parameter" variability="tunable" description="Damping adaptation gain gamma_2: dK_T_hat/dt = -gamma_2 w (w - w_ref); 0 = no adaptation"><Real unit="N.m.s2/rad3" start="200.0" min="0"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="tau_v" valueReference="8" causality="parameter" variability="fixed" description="Time constant tau_v of the first-order wind estimator v_hat = v_meas/(tau_v s + 1)"><Real unit="s" start="4.0" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 10 --><ScalarVariable name="tau_d" valueReference="9" causality="parameter" variability="fixed" description="Time constant tau_d of the derivative filter s/(tau_d s + 1) on v_hat (gives dv_hat/dt, domega_ref_dt)"><Real unit="s" start="0.25" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 11 --><ScalarVariable name="tau_g" valueReference="10" causality="parameter" variability="fixed" description="Time constant tau_g of the generator torque actuator dT_g/dt = (sat(u) - T_g)/tau_g"><Real unit="s" start="0.05" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 12 --><ScalarVariable name="T_g_max" valueReference="11" causality="parameter" variability="fixed" description="Generator torque limit on the rotor shaft: T_g stays in [0, T_g_max]"><Real unit="N.m" start="162000.0" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 13 --><ScalarVariable name="T_g_rate_max" valueReference="12" causality="parameter" variability="fixed" description="Generator torque rate limit"><Real unit="N.m/s" start="100000.0" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 14 --><ScalarVariable name="rho" valueReference="13" causality="parameter" variability="fixed" description="Air density for K_opt (and aero_torque_model 2)"><Real unit="kg/m3" start="1.225" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 15 --><ScalarVariable name="R" valueReference="14" causality="parameter" variability="fixed" description="Rotor radius for omega_ref = lambda_opt v/R and K_opt"><Real unit="m" start="21.65" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 16 --><ScalarVariable name="lambda_opt" valueReference="15" causality="parameter" variability="fixed" description="Optimal tip-speed ratio, the C_P peak tracked by omega_ref"><Real unit="1" start="7.7" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 17 --><ScalarVariable name="C_p_max" valueReference="16" causality="parameter" variability="fixed" description="Peak power coefficient used for K_opt"><Real unit="1" start="0.4800119028278747" min="0" max="0.5925925925925926"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 18 --><ScalarVariable name="K_opt" valueReference="17" causality="parameter" variability="fixed" description="Optimal-mode gain of ISC (and of M w^2 in law 2, model 1); 0 = computed from rho, R, C_p_max, lambda_opt"><Real unit="N.m.s2/rad2" start="0" min="0"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="J_T" valueReference="18" causality="parameter" variability="fixed" description="Nominal rotor-side inertia: the reference value in H of Eq. (2) and in dH_dt"><Real unit="kg.m2" start="390000.0" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 20 --><ScalarVariable name="K_T" valueReference="19" causality="parameter" variability="fixed" description="Nominal drive-train damping on the rotor shaft: compensated by ISC (-K_T w), reference in H and dH_dt"><Real unit="N.m.s/rad" start="400.0" min="0"/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="J_T_hat_start" valueReference="20" causality="parameter" variability="fixed" description="Initial inertia estimate J_T_hat"><Real unit="kg.m2" start="390000.0" min="0"/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="K_T_hat_start" valueReference="21" causality="parameter" variability="fixed" description="Initial damping estimate K_T_hat"><Real unit="N.m.s/rad" start="400.0" min="0"/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="J_T_hat_min" valueReference="22" causality="parameter" variability="fixed" description="Lower projection bound of J_T_hat"><Real unit="kg.m2" start="195000.0" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 24 --><ScalarVariable name="J_T_hat_max" valueReference="23" causality="parameter" variability="fixed" description="Upper projection bound of J_T_hat"><Real unit="kg.m2" start="585000.0" min="0"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="K_T_hat_min" valueReference="24" causality="parameter" variability="fixed" description="Lower projection bound of K_T_hat"><Real unit="N.m.s/rad" start="200.0"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="K_T_hat_max" valueReference="25" causality="parameter" variability="fixed" description="Upper projection bound of K_T_hat"><Real unit="N.m.s/rad" start="600.0"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="tolerance" valueReference="26" causality="parameter" variability="fixed" description="Relative error tolerance of the internal integration; overridden by fmi2SetupExperiment's tolerance"><Real unit="1" start="1e-6" min="0" max="0.1"/><Annotations><Tool name="fmu_export"><Bounds maxExclusive="true" minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 28 --><ScalarVariable name="T_g" valueReference="27" causality="output" variability="continuous" initial="calculated" description="Generator torque command on the rotor shaft (connect WindTurbine.T_g): the actuator state"><Real unit="N.m"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="omega_ref" valueReference="28" causality="output" variability="continuous" initial="calculated" description="Speed reference lambda_opt v_ref / R (v_ref: see consistent_reference)"><Real unit="rad/s" displayUnit="rpm"/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="domega_ref_dt" valueReference="29" causality="output" variability="continuous" initial="calculated" description="Reference acceleration fed forward, (lambda_opt/R) times the filtered dv_hat/dt"><Real unit="rad/s2"/></ScalarVariable>
    <!-- 31 --><ScalarVariable name="v_hat" valueReference="30" causality="output" variability="continuous" initial="calculated" description="First-order estimate of the wind speed, v_meas/(tau_v s + 1)"><Real unit="m/s"/></ScalarVariable>
    <!-- 32 --><ScalarVariable name="dv_hat_dt" valueReference="31" causality="output" variability="continuous" initial="calculated" description="Filtered derivative of v_hat, s/(tau_d s + 1) applied to v_hat"><Real unit="m/s2"/></ScalarVariable>
    <!-- 33 --><ScalarVariable name="J_T_hat" valueReference="32" causality="output" variability="continuous" initial="calculated" description="Adapted inertia estimate (law 2), projected onto its bounds"><Real unit="kg.m2"/></ScalarVariable>
    <!-- 34 --><ScalarVariable name="K_T_hat" valueReference="33" causality="output" variability="continuous" initial="calculated" description="Adapted damping estimate (law 2), projected onto its bounds"><Real unit="N.m.s/rad"/></ScalarVariable>
    <!-- 35 --><ScalarVariable name="H" valueReference="34" causality="output" variability="continuous" initial="calculated" description="Hamiltonian of Eq. (2) with the nominal J_T, K_T (a term is dropped when its gain is 0)"><Real unit="J"/></ScalarVariable>
    <!-- 36 --><ScalarVariable name="dH_dt" valueReference="35" causality="output" variability="continuous" initial="calculated" description="dH/dt along the controller's plant model J_T dw/dt = M w^2 - K_T w - T_g with the applied T_g"><Real unit="W"/></ScalarVariable>
    <!-- 37 --><ScalarVariable name="passivity_rate" valueReference="36" causality="output" variability="continuous" initial="calculated" description="Passivity rate of Eq. (4) with the parameters cancelled: -K_D (w - w_ref)^2"><Real unit="W"/></ScalarVariable>
    <!-- 38 --><ScalarVariable name="omega_error" valueReference="37" causality="output" variability="continuous" initial="calculated" description="Speed tracking error w - w_ref"><Real unit="rad/s"/></ScalarVariable>
    <!-- 39 --><ScalarVariable name="u" valueReference="38" causality="output" variability="continuous" initial="calculated" description="The law's unsaturated torque command"><Real unit="N.m"/></ScalarVariable>
    <!-- 40 --><ScalarVariable name="T_a_hat" valueReference="39" causality="output" variability="continuous" initial="calculated" description="The aerodynamic torque M w^2 law 2 assumes (aero_torque_model 1: K_opt w^2; 2: from v_hat and C_P)"><Real unit="N.m"/></ScalarVariable>
    <!-- 41 --><ScalarVariable name="saturated" valueReference="40" causality="output" variability="discrete" initial="calculated" description="True while u is outside [floor, ceiling] or the rate limit acts; the adaptation is frozen meanwhile"><Boolean/></ScalarVariable>
    <!-- 42 --><ScalarVariable name="K_opt_used" valueReference="41" causality="calculatedParameter" variability="fixed" initial="calculated" description="The optimal-mode gain in use: K_opt if positive, else 1/2 rho pi R^5 C_p_max / lambda_opt^3"><Real unit="N.m.s2/rad2"/></ScalarVariable>
    <!-- 43 --><ScalarVariable name="P_rated" valueReference="42" causality="parameter" variability="fixed" description="Rated (electrical = mechanical, lossless generator) power; every law caps the torque at P_rated/w"><Real unit="W" start="600000.0" min="0" displayUnit="kW"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 44 --><ScalarVariable name="omega_rated" valueReference="43" causality="parameter" variability="fixed" description="Rated rotor speed: the set point of the pitch loop and the ceiling of omega_ref (laws 2 and 3)"><Real unit="rad/s" start="4.366813788489813" min="0" displayUnit="rpm"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 45 --><ScalarVariable name="omega_cut_in" valueReference="44" causality="parameter" variability="fixed" description="Rotor speed above which the generator is expected to deliver power (zero-power time counter only)"><Real unit="rad/s" start="1.0669745958429562" min="0" displayUnit="rpm"/></ScalarVariable>
    <!-- 46 --><ScalarVariable name="K_reduction" valueReference="45" causality="parameter" variability="fixed" description="Law 4: its gain K as a fraction of K_opt"><Real unit="1" start="0.95" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 47 --><ScalarVariable name="vs_omega_n" valueReference="46" causality="parameter" variability="fixed" description="Law 3: natural frequency of the torque loop"><Real unit="rad/s" start="0.3" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 48 --><ScalarVariable name="vs_zeta" valueReference="47" causality="parameter" variability="fixed" description="Law 3: damping ratio of the torque loop"><Real unit="1" start="0.7" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 49 --><ScalarVariable name="beta_min" valueReference="48" causality="parameter" variability="fixed" description="Lower pitch limit (fine pitch); the pitch stays here below rated"><Real unit="rad" start="0.0" displayUnit="deg"/></ScalarVariable>
    <!-- 50 --><ScalarVariable name="beta_max" valueReference="49" causality="parameter" variability="fixed" description="Upper pitch limit (towards feather)"><Real unit="rad" start="1.3962634015954636" displayUnit="deg"/></ScalarVariable>
    <!-- 51 --><ScalarVariable name="beta_rate_max" valueReference="50" causality="parameter" variability="fixed" description="Pitch rate limit of the actuator"><Real unit="rad/s" start="0.3141592653589793" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 52 --><ScalarVariable name="tau_beta" valueReference="51" causality="parameter" variability="fixed" description="Time constant of the pitch actuator d beta/dt = sat((beta_cmd - beta)/tau_beta, +-beta_rate_max)"><Real unit="s" start="0.1" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 53 --><ScalarVariable name="pitch_omega_n" valueReference="52" causality="parameter" variability="fixed" description="Design natural frequency of the above-rated, gain-scheduled pitch loop"><Real unit="rad/s" start="1.5" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 54 --><ScalarVariable name="pitch_zeta" valueReference="53" causality="parameter" variability="fixed" description="Design damping ratio of the pitch loop"><Real unit="1" start="0.7" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 55 --><ScalarVariable name="braking_limits" valueReference="54" causality="parameter" variability="fixed" description="Laws 2 and 3: bound the inertia feedforward and keep a torque floor; false = the literal laws"><Boolean start="true"/></ScalarVariable>
    <!-- 56 --><ScalarVariable name="feedforward_max" valueReference="55" causality="parameter" variability="fixed" description="Law 2 with braking_limits: bound on |J_T_hat domega_ref_dt|"><Real unit="N.m" start="40000.0" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 57 --><ScalarVariable name="torque_floor_fraction" valueReference="56" causality="parameter" variability="fixed" description="Laws 2 and 3 with braking_limits: torque floor as a fraction of the optimal-curve torque K_opt w^2"><Real unit="1" start="0.2" min="0" max="1"/><Annotations><Tool name="fmu_export"><Bounds maxExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 58 --><ScalarVariable name="adaptation" valueReference="57" causality="parameter" variability="fixed" description="Law 2 adaptation: 1 = the paper's gradient laws; 2 = robust (dead zone, sigma-modification, PE gate)"><Enumeration declaredType="AdaptationLaw" start="2"/></ScalarVariable>
    <!-- 59 --><ScalarVariable name="sigma" valueReference="58" causality="parameter" variability="fixed" description="Robust adaptation: leakage rate sigma of dtheta/dt = -gamma phi e_dz - sigma (theta - theta_nominal)"><Real unit="1/s" start="0.0016666666666666668" min="0"/></ScalarVariable>
    <!-- 60 --><ScalarVariable name="dead_zone" valueReference="59" causality="parameter" variability="fixed" description="Robust adaptation: half-width of the dead zone on the speed error w - w_ref"><Real unit="rad/s" start="0.1" min="0"/></ScalarVariable>
    <!-- 61 --><ScalarVariable name="pe_time_constant" valueReference="60" causality="parameter" variability="fixed" description="Robust adaptation: averaging time of the persistency-of-excitation monitor"><Real unit="s" start="60.0" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 62 --><ScalarVariable name="pe_threshold" valueReference="61" causality="parameter" variability="fixed" description="Robust adaptation: RMS of domega_ref_dt below which the adaptation freezes; 0 = never frozen"><Real unit="rad/s2" start="0.02" min="0"/></ScalarVariable>
    <!-- 63 --><ScalarVariable name="beta" valueReference="62" causality="output" variability="continuous" initial="calculated" description="Blade pitch after the actuator model (position and rate limits), for WindTurbine.beta"><Real unit="rad" displayUnit="deg"/></ScalarVariable>
    <!-- 64 --><ScalarVariable name="beta_cmd" valueReference="63" causality="output" variability="continuous" initial="calculated" description="Pitch command of the gain-scheduled PI controller on w - omega_rated (sampled once per step)"><Real unit="rad" displayUnit="deg"/></ScalarVariable>
    <!-- 65 --><ScalarVariable name="K_p_pitch" valueReference="64" causality="output" variability="continuous" initial="calculated" description="Proportional pitch gain scheduled at the present pitch"><Real unit="s"/></ScalarVariable>
    <!-- 66 --><ScalarVariable name="K_i_pitch" valueReference="65" causality="output" variability="continuous" initial="calculated" description="Integral pitch gain scheduled at the present pitch"><Real unit="1"/></ScalarVariable>
    <!-- 67 --><ScalarVariable name="excitation_rms" valueReference="66" causality="output" variability="continuous" initial="calculated" description="The excitation monitor: RMS of domega_ref_dt over pe_time_constant (law 2)"><Real unit="rad/s2"/></ScalarVariable>
    <!-- 68 --><ScalarVariable name="adaptation_gate" valueReference="67" causality="output" variability="continuous" initial="calculated" description="Persistency-of-excitation gate multiplying the adaptation: 0 frozen, 1 open"><Real unit="1"/></ScalarVariable>
    <!-- 69 --><ScalarVariable name="time_zero_power" valueReference="68" causality="output" variability="continuous" initial="calculated" description="Time with T_g at or below 100 N.m while the rotor is above omega_cut_in (no power delivered)"><Real unit="s"/></ScalarVariable>
    <!-- 70 --><ScalarVariable name="time_at_torque_floor" valueReference="69" causality="output" variability="continuous" initial="calculated" description="Time with u at or below the torque floor (law 2 with braking_limits)"><Real unit="s"/></ScalarVariable>
    <!-- 71 --><ScalarVariable name="time_at_power_limit" valueReference="70" causality="output" variability="continuous" initial="calculated" description="Time with u at or above the rated-power ceiling P_rated/w"><Real unit="s"/></ScalarVariable>
    <!-- 72 --><ScalarVariable name="time_at_torque_max" valueReference="71" causality="output" variability="continuous" initial="calculated" description="Time with u at or above T_g_max where T_g_max is below P_rated/w"><Real unit="s"/></ScalarVariable>
    <!-- 73 --><ScalarVariable name="time_at_torque_rate_limit" valueReference="72" causality="output" variability="continuous" initial="calculated" description="Time with the generator torque at its rate limit"><Real unit="s"/></ScalarVariable>
    <!-- 74 --><ScalarVariable name="time_at_feedforward_limit" valueReference="73" causality="output" variability="continuous" initial="calculated" description="Time with the inertia feedforward at feedforward_max (law 2 with braking_limits)"><Real unit="s"/></ScalarVariable>
    <!-- 75 --><ScalarVariable name="time_at_pitch_rate_limit" valueReference="74" causality="output" variability="continuous" initial="calculated" description="Time with the pitch actuator at its rate limit"><Real unit="s"/></ScalarVariable>
    <!-- 76 --><ScalarVariable name="time_adaptation_frozen" valueReference="75" causality="output" variability="continuous" initial="calculated" description="Time with the adaptation frozen by the excitation monitor (law 2)"><Real unit="s"/></ScalarVariable>
    <!-- 77 --><ScalarVariable name="f_grid" valueReference="76" causality="input" variability="continuous" description="Grid frequency at the plant's terminal (grid model or GridConverter.f_meas); for the frequency support"><Real unit="Hz" start="60" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 78 --><ScalarVariable name="P_ref" valueReference="77" causality="input" variability="continuous" description="Power reference for curtailment and reserve: the power ceiling is min(P_rated, P_ref) (laws 1-4)"><Real unit="W" start="600000.0" min="0" displayUnit="kW"/></ScalarVariable>
    <!-- 79 --><ScalarVariable name="f_n" valueReference="78" causality="parameter" variability="fixed" description="Nominal grid frequency of the frequency support, 50 or 60 Hz"><Real unit="Hz" start="60" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 80 --><ScalarVariable name="frequency_support" valueReference="79" causality="parameter" variability="fixed" description="0 = off (the paper's controller); 1 = synthetic inertia, droop with dead band and LFSM-O on f_grid"><Enumeration declaredType="FrequencySupport" start="0"/></ScalarVariable>
    <!-- 81 --><ScalarVariable name="K_inertia" valueReference="80" causality="parameter" variability="fixed" description="Synthetic inertia gain: Delta P = -K_inertia P_rated (df/dt)/f_n; 0 = no inertial response"><Real unit="s" start="10" min="0"/></ScalarVariable>
    <!-- 82 --><ScalarVariable name="tau_rocof" valueReference="81" causality="parameter" variability="fixed" description="Time constant of the df/dt filter (a filtered derivative exact for ramps)"><Real unit="s" start="0.1" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 83 --><ScalarVariable name="droop" valueReference="82" causality="parameter" variability="fixed" description="Frequency-sensitive droop s: Delta P = -P_rated (f - f_n - dead band)/(s f_n) on the power ceiling P_ref"><Real unit="1" start="0.05" min="0" max="0.12"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 84 --><ScalarVariable name="f_deadband" valueReference="83" causality="parameter" variability="fixed" description="Half-width of the droop's dead band around f_n"><Real unit="Hz" start="0.036" min="0" max="0.5"/></ScalarVariable>
    <!-- 85 --><ScalarVariable name="f_lfsm_o" valueReference="84" causality="parameter" variability="fixed" description="LFSM-O threshold above f_n"><Real unit="Hz" start="0.2" min="0" max="0.5"/></ScalarVariable>
    <!-- 86 --><ScalarVariable name="droop_lfsm_o" valueReference="85" causality="parameter" variability="fixed" description="LFSM-O droop: above the threshold the power falls by P_rated (f - f_n - f_lfsm_o)/(droop_lfsm_o f_n)"><Real unit="1" start="0.05" min="0" max="0.12"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 87 --><ScalarVariable name="dP_support_max" valueReference="86" causality="parameter" variability="fixed" description="Bound of the synthetic-inertia power as a fraction of P_rated"><Real unit="1" start="0.1" min="0" max="0.5"/></ScalarVariable>
    <!-- 88 --><ScalarVariable name="t_support_max" valueReference="87" causality="parameter" variability="fixed" description="Longest inertial support before the speed recovery begins"><Real unit="s" start="10" min="0"/></ScalarVariable>
    <!-- 89 --><ScalarVariable name="omega_support_min" valueReference="88" causality="parameter" variability="fixed" description="Rotor speed below which the inertial support stops and recovery begins"><Real unit="rad/s" start="1.6" min="0" displayUnit="rpm"/></ScalarVariable>
    <!-- 90 --><ScalarVariable name="recovery_rate" valueReference="89" causality="parameter" variability="fixed" description="Ramp of the power back to the tracking law after inertial support, fraction of P_rated per second"><Real unit="1/s" start="0.05" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 91 --><ScalarVariable name="recovery_dip_max" valueReference="90" causality="parameter" variability="fixed" description="Largest dip below the pre-event power during the speed recovery, fraction of P_rated"><Real unit="1" start="0.05" min="0" max="1"/></ScalarVariable>
    <!-- 92 --><ScalarVariable name="rocof" valueReference="91" causality="output" variability="continuous" initial="calculated" description="Filtered rate of change of f_grid (sampled per communication step)"><Real unit="Hz/s"/></ScalarVariable>
    <!-- 93 --><ScalarVariable name="P_support" valueReference="92" causality="output" variability="continuous" initial="calculated" description="Power the frequency support adds to the tracking law's (negative: it takes power away)"><Real unit="W" displayUnit="kW"/></ScalarVariable>
    <!-- 94 --><ScalarVariable name="support_phase" valueReference="93" causality="output" variability="discrete" initial="calculated" description="Inertial response: 0 idle, 1 inertial support, 2 speed recovery"><Integer/></ScalarVariable>
    <!-- 95 --><ScalarVariable name="P_cap" valueReference="94" causality="output" variability="continuous" initial="calculated" description="Power ceiling in use: min(P_rated, P_ref + droop, LFSM-O limit)"><Real unit="W" displayUnit="kW"/></ScalarVariable>
    <!-- 96 --><ScalarVariable name="E_support" valueReference="95" causality="output" variability="continuous" initial="calculated" description="Energy the frequency support has added since the start"><Real unit="J"/></ScalarVariable>
    <!-- 97 --><ScalarVariable name="wind_estimator" valueReference="96" causality="parameter" variability="fixed" description="Wind the controller uses: 0 = the measured v_meas; 1 = the immersion and invariance estimate v_est"><Enumeration declaredType="WindInput" start="0"/></ScalarVariable>
    <!-- 98 --><ScalarVariable name="gamma_wse" valueReference="97" causality="parameter" variability="fixed" description="Gain of the wind-speed estimator, v_est = xi + gamma_wse omega_r"><Real unit="m/rad" start="15" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 99 --><ScalarVariable name="v_est" valueReference="98" causality="output" variability="continuous" initial="calculated" description="Immersion and invariance estimate of the rotor-effective wind (with wind_estimator = 1)"><Real unit="m/s"/></ScalarVariable>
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
