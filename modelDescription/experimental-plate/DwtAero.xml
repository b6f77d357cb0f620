<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="DwtAero" guid="{20b8fe1b-c972-1805-e1ee-783e14dd3c1c}" description="DWT aero 'experimental-plate': point motions at [44, 48] and flow velocity in, force references out (estimator eq 27, minimum-state aero in 2 modes, force mapping eq 28)" generationTool="dwt-flutter 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="DwtAero" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Errors: a call failed; the message says which value and why"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusDiscard" description="Discarded calls: a status this FMU cannot report (steps run synchronously)"/>
    <Category name="logStatusFatal" description="Fatal: an internal error; the instance accepts only fmi2FreeInstance afterwards"/>
    <Category name="logCalls" description="Each FMI call (debug logging)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.0001"/>
  <ModelVariables>
    <ScalarVariable name="flow_velocity" valueReference="1" description="flow velocity V of the simulated airstream, &gt; 0 (a master may ramp it)" causality="input" variability="continuous">
      <Real unit="m/s" start="183.40205681233908" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="density" valueReference="2" description="air density of the simulated airstream, &gt;= 0 (tunable: may change between steps)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg/m3" start="0.611" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="point_displacement[1]" valueReference="3" description="measured displacement at point 1 (node 44, z)" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="point_displacement[2]" valueReference="4" description="measured displacement at point 2 (node 48, z)" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="point_velocity[1]" valueReference="5" description="measured velocity at point 1 (node 44, z)" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="point_velocity[2]" valueReference="6" description="measured velocity at point 2 (node 48, z)" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="point_acceleration[1]" valueReference="7" description="measured acceleration at point 1 (node 44, z)" causality="input" variability="continuous">
      <Real unit="m/s2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="point_acceleration[2]" valueReference="8" description="measured acceleration at point 2 (node 48, z)" causality="input" variability="continuous">
      <Real unit="m/s2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="force_reference[1]" valueReference="9" description="aerodynamic force reference at point 1 (node 44, eq 28)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="force_reference[2]" valueReference="10" description="aerodynamic force reference at point 2 (node 48, eq 28)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="modal_estimate[1]" valueReference="11" description="estimated generalised coordinate of aero mode 1 (truth mode 1, eq 27)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_estimate[2]" valueReference="12" description="estimated generalised coordinate of aero mode 2 (truth mode 2, eq 27)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
