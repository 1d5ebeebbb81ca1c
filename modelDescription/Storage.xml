<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Storage"
  guid="{8d2f6b41-5c3e-4a97-b0e8-1f7a9c4d2e65}"
  description="Energy storage at the wind plant's bus: energy capacity, power limit, state-of-charge limits and one-way efficiency; it dispatches the paper's feedforward P_mref - P_wind (Eq. (16)) or a requested power, exactly for the held input, a SoC limit reached inside a step included"
  author="hsspfc-fmu developers"
  version="0.1.0"
  license="MIT OR Apache-2.0"
  generationTool="hsspfc-fmu (Rust)"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="Storage"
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
    <Unit name="W"><BaseUnit kg="1" m="2" s="-3"/><DisplayUnit name="kW" factor="0.001"/><DisplayUnit name="MW" factor="1e-06"/></Unit>
    <Unit name="J"><BaseUnit kg="1" m="2" s="-2"/><DisplayUnit name="MJ" factor="1e-06"/><DisplayUnit name="MWh" factor="2.7777777777777777e-10"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="StorageDispatch" description="What the storage dispatches">
      <Enumeration>
        <Item name="feedforward" value="0" description="P_mref - P_wind, the paper's Eq. (16)"/>
        <Item name="request" value="1" description="the requested power P_request"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Errors: refused calls and arguments, invalid parameters and inputs"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logEvents" description="Events of the run: the storage becomes empty or full, the power limit begins or ends to bind"/>
    <Category name="logCalls" description="Every FMI call with its arguments"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="3600" stepSize="10"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="P_wind" valueReference="0" causality="input" variability="continuous" description="Active power of the wind plant at the storage's bus (mode 0: the feedforward's measurement)"><Real unit="W" start="400000" displayUnit="MW"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="P_mref" valueReference="1" causality="input" variability="continuous" description="Set point of the feedforward: wind and storage together give P_mref (mode 0)"><Real unit="W" start="1000000" displayUnit="MW"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="P_request" valueReference="2" causality="input" variability="continuous" description="Power asked of the storage directly, + = discharge into the grid (mode 1)"><Real unit="W" start="0" displayUnit="MW"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="enabled" valueReference="3" causality="input" variability="discrete" description="False: the storage is off (no power, nothing counted, P_demand 0), for example while the plant warms up"><Boolean start="true"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="mode" valueReference="4" causality="parameter" variability="fixed" description="What the storage is asked for: 0 = P_mref - P_wind (the paper's feedforward, Eq. (16)); 1 = the input P_request"><Enumeration declaredType="StorageDispatch" start="0"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="E_max" valueReference="5" causality="parameter" variability="fixed" description="Energy capacity (SoC = 1); must be positive and finite"><Real unit="J" start="3600000000" min="0" displayUnit="MWh"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 7 --><ScalarVariable name="P_max" valueReference="6" causality="parameter" variability="fixed" description="Power limit, charging and discharging; must be positive and finite"><Real unit="W" start="1000000" min="0" displayUnit="MW"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 8 --><ScalarVariable name="soc_start" valueReference="7" causality="parameter" variability="fixed" description="State of charge at the start; within [soc_min, soc_max]"><Real unit="1" start="0.5" min="0" max="1"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="soc_min" valueReference="8" causality="parameter" variability="fixed" description="Lowest state of charge: below it the storage does not discharge"><Real unit="1" start="0.1" min="0" max="1"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="soc_max" valueReference="9" causality="parameter" variability="fixed" description="Highest state of charge: above it the storage does not charge; greater than soc_min"><Real unit="1" start="0.9" min="0" max="1"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="eta" valueReference="10" causality="parameter" variability="fixed" description="One-way efficiency, the same both ways: discharging P takes P/eta from the store, charging |P| keeps eta |P|; in (0, 1]"><Real unit="1" start="0.95" min="0" max="1"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 12 --><ScalarVariable name="P_storage" valueReference="11" causality="output" variability="continuous" initial="calculated" description="Power of the storage into the grid now, + = discharging, - = charging"><Real unit="W" displayUnit="MW"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="P_bus" valueReference="12" causality="output" variability="continuous" initial="calculated" description="Wind and storage together into the grid, P_wind + P_storage"><Real unit="W" displayUnit="MW"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="P_mean" valueReference="13" causality="output" variability="continuous" initial="calculated" description="Mean power into the grid over the last step (its energy over its length, exact when a SoC limit is reached inside it)"><Real unit="W" displayUnit="MW"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="P_demand" valueReference="14" causality="output" variability="continuous" initial="calculated" description="Power asked of the storage now: P_mref - P_wind (mode 0) or P_request (mode 1); 0 while enabled is false"><Real unit="W" displayUnit="MW"/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="P_unserved" valueReference="15" causality="output" variability="continuous" initial="calculated" description="Power asked and not given now, P_demand - P_storage (power limit, empty or full)"><Real unit="W" displayUnit="MW"/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="SoC" valueReference="16" causality="output" variability="continuous" initial="calculated" description="State of charge, E_stored / E_max"><Real unit="1"/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="E_stored" valueReference="17" causality="output" variability="continuous" initial="calculated" description="Energy stored"><Real unit="J" displayUnit="MWh"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="E_delivered" valueReference="18" causality="output" variability="continuous" initial="calculated" description="Net energy into the grid since the start, the integral of P_storage"><Real unit="J" displayUnit="MWh"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="E_discharged" valueReference="19" causality="output" variability="continuous" initial="calculated" description="Energy into the grid while discharging since the start"><Real unit="J" displayUnit="MWh"/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="E_charged" valueReference="20" causality="output" variability="continuous" initial="calculated" description="Energy taken from the grid while charging since the start"><Real unit="J" displayUnit="MWh"/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="E_loss" valueReference="21" causality="output" variability="continuous" initial="calculated" description="Energy lost to the efficiency, both ways, since the start"><Real unit="J" displayUnit="MWh"/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="E_unserved" valueReference="22" causality="output" variability="continuous" initial="calculated" description="Energy asked and not given since the start, the integral of abs(P_unserved)"><Real unit="J" displayUnit="MWh"/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="power_limited" valueReference="23" causality="output" variability="discrete" initial="calculated" description="True while abs(P_demand) exceeds P_max"><Boolean/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="empty" valueReference="24" causality="output" variability="discrete" initial="calculated" description="True while the state of charge is at soc_min (no discharging)"><Boolean/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="full" valueReference="25" causality="output" variability="discrete" initial="calculated" description="True while the state of charge is at soc_max (no charging)"><Boolean/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="12" dependencies="1 2 3 4"/>
      <Unknown index="13" dependencies="1 2 3 4"/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies="1 2 3 4"/>
      <Unknown index="16" dependencies="1 2 3 4"/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies="1 2 3 4"/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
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
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
