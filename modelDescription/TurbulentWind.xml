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
    <!-- 1 --><ScalarVariable name="V_hub" valueReference="0" causality="parameter" variability="fixed" description="Mean wind speed at hub height V_hub of the IEC 61400-1 Ed. 3 Normal Turbulence Model (NTM); must be > 0"><Real unit="m/s" start="7" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 2 --><ScalarVariable name="z_hub" valueReference="1" causality="parameter" variability="fixed" description="Hub height z; sets the IEC 61400-1 turbulence scale Lambda_1 = 0.7 z (z &lt; 60 m, else 42 m) and the Kaimal length L_1 = 8.1 Lambda_1; must be > 0"><Real unit="m" start="36.6" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 3 --><ScalarVariable name="I_ref" valueReference="2" causality="parameter" variability="fixed" description="Reference turbulence intensity of the IEC 61400-1 Ed. 3 NTM: 0.16 class A, 0.14 class B, 0.12 class C (0 gives a constant V_hub)"><Real unit="1" start="0.16" min="0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="seed" valueReference="3" causality="parameter" variability="fixed" description="Seed of the random phases (ChaCha8, as an unsigned 64-bit number): the same seed gives the same wind series on every machine; must be >= 0"><Integer start="1" min="0"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="T_record" valueReference="4" causality="parameter" variability="fixed" description="Length and period of the synthesised NTM record (frequency step 1/T_record); beyond it the record repeats periodically, smoothly; must be > 0, with T_record/dt_synthesis at most 2^22 = 4194304 grid points (58.25 h at 0.05 s)"><Real unit="s" start="600" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 6 --><ScalarVariable name="dt_synthesis" valueReference="5" causality="parameter" variability="fixed" description="Time step of the synthesis grid (Nyquist frequency 1/(2 dt_synthesis)); adjusted to T_record/round(T_record/dt_synthesis) so the record holds exactly one period; between grid points v is a C1 cubic Hermite interpolant; must be > 0"><Real unit="s" start="0.05" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 7 --><ScalarVariable name="wind_file" valueReference="6" causality="parameter" variability="fixed" description="Empty: synthesise the IEC 61400-1 NTM record. Otherwise a hub-height wind file played back instead: .csv = time,speed columns, any other extension = OpenFAST InflowWind uniform wind file; a relative path is resolved against the FMU's resources folder; a regular file of at most 64 MiB (lines at most 64 KiB, at most 2^22 samples), FIFOs, devices and folders are refused unread; monotone (PCHIP) playback, first/last speed held outside the file's time span"><String start=""/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="v" valueReference="7" causality="output" variability="continuous" initial="calculated" description="Hub-height longitudinal wind speed (IEC 61400-1 NTM or wind file), C1 in time"><Real unit="m/s"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="dv_dt" valueReference="8" causality="output" variability="continuous" initial="calculated" description="Time derivative of v, the exact derivative of the played-back wind speed (consistent with v at any communication step)"><Real unit="m/s2"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="sigma_1" valueReference="9" causality="calculatedParameter" variability="fixed" description="IEC 61400-1 Ed. 3 NTM standard deviation of the longitudinal wind, I_ref (0.75 V_hub + 5.6); the synthesised record's standard deviation equals it exactly (not used for wind-file playback)"><Real unit="m/s"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="L_1" valueReference="10" causality="calculatedParameter" variability="fixed" description="Kaimal integral length of the longitudinal component, L_1 = 8.1 Lambda_1 (IEC 61400-1 Ed. 3, Annex B; not used for wind-file playback)"><Real unit="m"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="rotor_diameter" valueReference="11" causality="parameter" variability="fixed" description="Synthesis only: 0 = the wind at the hub point; D &gt; 0 = the rotor-effective wind, the NTM spectrum times the rotor admittance (the IEC 61400-1 Annex B coherence averaged over a disk of diameter D; the CART: 43.3 m)"><Real unit="m" start="0" min="0"/></ScalarVariable>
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
