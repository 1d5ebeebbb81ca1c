<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="TurbulentWind"
  guid="{d8fe4afa-b997-4128-92ff-0e3a44827099}"
  description="Hub-height longitudinal wind speed: IEC 61400-1 Ed. 3 Normal Turbulence Model (Kaimal spectrum), synthesised from a seed as a periodic record, or played back from a hub-height wind file (OpenFAST InflowWind uniform or CSV time,speed); C1 cubic Hermite playback, dv_dt its exact derivative"
  author="hsspfc-fmu developers"
  version="0.1.0"
  license="MIT OR Apache-2.0"
  generationTool="hsspfc-fmu (Rust)"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="TurbulentWind"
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
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Errors: refused calls and arguments, invalid parameters, unreadable or malformed wind files (file:line: reason)"/>
    <Category name="logStatusWarning" description="Warnings: the run is longer than the synthesised record (it repeats periodically) or than the wind file (its end values are held)"/>
    <Category name="logEvents" description="Events of the run: the record built at initialization (source, length, mean, standard deviation)"/>
    <Category name="logCalls" description="Every FMI call with its arguments"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="600" stepSize="0.05"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="V_hub" valueReference="0" causality="parameter" variability="fixed" description="Mean wind speed at hub height of the IEC 61400-1 Ed. 3 Normal Turbulence Model (NTM)"><Real unit="m/s" start="7" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 2 --><ScalarVariable name="z_hub" valueReference="1" causality="parameter" variability="fixed" description="Hub height z; sets the turbulence scale Lambda_1 = min(0.7 z, 42 m) and L_1 = 8.1 Lambda_1"><Real unit="m" start="36.6" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 3 --><ScalarVariable name="I_ref" valueReference="2" causality="parameter" variability="fixed" description="Reference turbulence intensity of the NTM (0.16 class A, 0.14 B, 0.12 C; 0 = constant V_hub)"><Real unit="1" start="0.16" min="0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="seed" valueReference="3" causality="parameter" variability="fixed" description="Seed of the random phases (ChaCha8, an unsigned 64-bit number)"><Integer start="1" min="0"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="T_record" valueReference="4" causality="parameter" variability="fixed" description="Length and period of the synthesised NTM record (frequency step 1/T_record)"><Real unit="s" start="600" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 6 --><ScalarVariable name="dt_synthesis" valueReference="5" causality="parameter" variability="fixed" description="Time step of the synthesis grid (Nyquist frequency 1/(2 dt_synthesis))"><Real unit="s" start="0.05" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 7 --><ScalarVariable name="wind_file" valueReference="6" causality="parameter" variability="fixed" description="Hub-height wind file to play back (.csv or OpenFAST uniform wind); empty = synthesise the NTM record"><String start=""/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="v" valueReference="7" causality="output" variability="continuous" initial="calculated" description="Hub-height longitudinal wind speed (IEC 61400-1 NTM or wind file), C1 in time"><Real unit="m/s"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="dv_dt" valueReference="8" causality="output" variability="continuous" initial="calculated" description="Time derivative of v, exact for the played-back wind (consistent with v at any communication step)"><Real unit="m/s2"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="sigma_1" valueReference="9" causality="calculatedParameter" variability="fixed" description="NTM standard deviation of the longitudinal wind, I_ref (0.75 V_hub + 5.6) (IEC 61400-1 Ed. 3)"><Real unit="m/s"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="L_1" valueReference="10" causality="calculatedParameter" variability="fixed" description="Kaimal integral length of the longitudinal component, L_1 = 8.1 Lambda_1 (IEC 61400-1 Ed. 3, Annex B)"><Real unit="m"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="rotor_diameter" valueReference="11" causality="parameter" variability="fixed" description="Rotor diameter D of the rotor-effective wind (synthesis only); 0 = the wind at the hub point"><Real unit="m" start="0" min="0"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
