<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="FirstOrderLag"
  guid="{8f2b6c1e-4d7a-4e93-b5c0-2a9e61d4f7b8}"
  description="First-order lag T dy/dt = u - y: a sensor or actuator lag to put between two FMUs of the coupled system (for example a rotor-speed sensor between WindTurbine.omega_r and PowerFlowController.omega_r)"
  author="hsspfc-fmu developers"
  version="0.1.0"
  license="MIT OR Apache-2.0"
  generationTool="hsspfc-fmu (Rust)"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="FirstOrderLag"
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
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Errors: refused calls and arguments, invalid parameters and inputs"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logEvents" description="Events of the run"/>
    <Category name="logCalls" description="Every FMI call with its arguments"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="5" stepSize="0.01"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="u" valueReference="0" causality="input" variability="continuous" description="Input, held over each communication step; the unit is the caller's"><Real unit="1" start="1"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="T" valueReference="1" causality="parameter" variability="fixed" description="Time constant"><Real unit="s" start="0.5" min="0"/><Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations></ScalarVariable>
    <!-- 3 --><ScalarVariable name="y_start" valueReference="2" causality="parameter" variability="fixed" description="Output at the start time"><Real unit="1" start="0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="y" valueReference="3" causality="output" variability="continuous" initial="calculated" description="Lagged output: y(t + h) = u + (y(t) - u) exp(-h/T), exact for u held over the step"><Real unit="1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="4" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="4" dependencies="3"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
