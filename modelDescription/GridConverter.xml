<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="GridConverter"
  guid="{3c7e9a52-1f4b-4d6e-9b8a-7e2d5c0f1a63}"
  description="Grid-side converter of a converter-fed wind plant for RMS (phasor) grid models: one turbine's electrical power in, the aggregated plant of N_turbines out as P and Q on the system base, with reactive-power modes, a current limit with active or reactive priority, fault ride-through with reactive current k_frt dV, active-power recovery after a dip, a DC chopper that accounts for the power the grid cannot take, and a frequency measurement for the controller"
  author="hsspfc-fmu developers"
  version="0.1.0"
  license="MIT OR Apache-2.0"
  generationTool="hsspfc-fmu (Rust)"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="GridConverter"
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
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="W"><BaseUnit kg="1" m="2" s="-3"/><DisplayUnit name="kW" factor="0.001"/><DisplayUnit name="MW" factor="1e-06"/></Unit>
    <Unit name="var"><BaseUnit kg="1" m="2" s="-3"/><DisplayUnit name="Mvar" factor="1e-06"/></Unit>
    <Unit name="VA"><BaseUnit kg="1" m="2" s="-3"/><DisplayUnit name="MVA" factor="1e-06"/></Unit>
    <Unit name="J"><BaseUnit kg="1" m="2" s="-2"/><DisplayUnit name="MJ" factor="1e-06"/></Unit>
    <Unit name="pu"/>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="ReactivePowerMode" description="Reactive-power control">
      <Enumeration>
        <Item name="Q_ref" value="0" description="Q = Q_ref"/>
        <Item name="power_factor" value="1" description="constant power factor power_factor"/>
        <Item name="Q_V_droop" value="2" description="Q(V) droop about V_ref"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Errors: refused calls and arguments, invalid parameters and inputs"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logEvents" description="Events of the run: a voltage dip begins or ends, the active power has recovered"/>
    <Category name="logCalls" description="Every FMI call with its arguments"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="5" stepSize="0.01"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="P_e" valueReference="0" causality="input" variability="continuous" description="Electrical power of one turbine (connect WindTurbine.P_e); negative values count as 0"><Real unit="W" start="300000" displayUnit="kW"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="V_t" valueReference="1" causality="input" variability="continuous" description="Terminal voltage magnitude on the grid's nominal voltage"><Real unit="pu" start="1" min="0"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="f_grid" valueReference="2" causality="input" variability="continuous" description="Terminal frequency from the grid model; measured into f_meas"><Real unit="Hz" start="60" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 4 --><ScalarVariable name="Q_ref" valueReference="3" causality="input" variability="continuous" description="Reactive-power reference on S_base, generator sign (q_mode 0)"><Real unit="pu" start="0"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="N_turbines" valueReference="4" causality="parameter" variability="fixed" description="Number of identical turbines aggregated into the plant"><Integer start="1" min="1" max="100000"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="S_n" valueReference="5" causality="parameter" variability="fixed" description="Converter rating per turbine"><Real unit="VA" start="666700" min="1" displayUnit="MVA"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="S_base" valueReference="6" causality="parameter" variability="fixed" description="System base of P_inj and Q_inj (and of Q_ref)"><Real unit="VA" start="100000000" min="1" displayUnit="MVA"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="f_n" valueReference="7" causality="parameter" variability="fixed" description="Nominal grid frequency (50 or 60 Hz)"><Real unit="Hz" start="60" min="1"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="q_mode" valueReference="8" causality="parameter" variability="fixed" description="Reactive power: 0 = Q_ref; 1 = constant power factor power_factor; 2 = Q(V) droop about V_ref"><Enumeration declaredType="ReactivePowerMode" start="0"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="power_factor" valueReference="9" causality="parameter" variability="fixed" description="q_mode 1: power factor; positive injects Q (over-excited), negative absorbs"><Real unit="1" start="1" min="-1" max="1"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="V_ref" valueReference="10" causality="parameter" variability="fixed" description="q_mode 2: voltage set point of the Q(V) droop"><Real unit="pu" start="1" min="0"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="Q_V_droop" valueReference="11" causality="parameter" variability="fixed" description="q_mode 2: voltage deviation asking full reactive current: Q = (V_ref - V_t)/Q_V_droop pu of the rating"><Real unit="1" start="0.05" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 13 --><ScalarVariable name="I_max" valueReference="12" causality="parameter" variability="fixed" description="Converter current limit, pu of the rating"><Real unit="pu" start="1.1" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 14 --><ScalarVariable name="V_frt" valueReference="13" causality="parameter" variability="fixed" description="Voltage below which the converter is in fault ride-through"><Real unit="pu" start="0.9" min="0" max="1"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="k_frt" valueReference="14" causality="parameter" variability="fixed" description="Fault ride-through: extra reactive current k_frt (V_pre - V_t), pu of the rating, reactive priority"><Real unit="1" start="2" min="0" max="10"/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="P_recovery_rate" valueReference="15" causality="parameter" variability="fixed" description="Ramp of the active-power limit after a dip, pu of the rating per second"><Real unit="1/s" start="1" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 17 --><ScalarVariable name="T_pll" valueReference="16" causality="parameter" variability="fixed" description="Time constant of the frequency measurement f_meas"><Real unit="s" start="0.02" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 18 --><ScalarVariable name="P_inj" valueReference="17" causality="output" variability="continuous" initial="calculated" description="Active power into the grid on S_base, generator sign"><Real unit="pu"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="Q_inj" valueReference="18" causality="output" variability="continuous" initial="calculated" description="Reactive power into the grid on S_base, generator sign (positive = over-excited)"><Real unit="pu"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="I_p" valueReference="19" causality="output" variability="continuous" initial="calculated" description="Active current, pu of the plant rating N_turbines S_n"><Real unit="pu"/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="I_q" valueReference="20" causality="output" variability="continuous" initial="calculated" description="Reactive current, pu of the plant rating (positive = over-excited)"><Real unit="pu"/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="P_plant" valueReference="21" causality="output" variability="continuous" initial="calculated" description="Active power of the plant into the grid"><Real unit="W" displayUnit="MW"/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="Q_plant" valueReference="22" causality="output" variability="continuous" initial="calculated" description="Reactive power of the plant into the grid"><Real unit="var" displayUnit="Mvar"/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="P_limit" valueReference="23" causality="output" variability="continuous" initial="calculated" description="Active power one turbine may deliver now; connect PowerFlowController.P_ref to curtail in and after a dip"><Real unit="W" displayUnit="kW"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="P_chopper" valueReference="24" causality="output" variability="continuous" initial="calculated" description="Power the DC chopper dissipates: the turbines' power the grid does not take"><Real unit="W" displayUnit="kW"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="E_chopper" valueReference="25" causality="output" variability="continuous" initial="calculated" description="Energy dissipated by the DC chopper since the start"><Real unit="J" displayUnit="MJ"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="f_meas" valueReference="26" causality="output" variability="continuous" initial="calculated" description="Measured frequency, f_grid through the lag T_pll (connect PowerFlowController.f_grid)"><Real unit="Hz"/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="frt_active" valueReference="27" causality="output" variability="discrete" initial="calculated" description="True while V_t is below V_frt"><Boolean/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="18" dependencies="1 2"/>
      <Unknown index="19" dependencies="1 2 4"/>
      <Unknown index="20" dependencies="1 2"/>
      <Unknown index="21" dependencies="1 2 4"/>
      <Unknown index="22" dependencies="1 2"/>
      <Unknown index="23" dependencies="1 2 4"/>
      <Unknown index="24" dependencies="2"/>
      <Unknown index="25" dependencies="1 2"/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies="2"/>
    </Outputs>
    <InitialUnknowns>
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
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
