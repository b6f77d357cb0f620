<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="DwtAero" guid="{97577d6c-5755-b6a9-b4ca-299af67988b7}" description="DWT aero 'paper-plate': point motions at [50, 51, 91, 100] and flow velocity in, force references out (estimator eq 27, minimum-state aero in 4 modes, force mapping eq 28)" generationTool="dwt-flutter 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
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
      <Real unit="m/s" start="233.00382668944584" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="density" valueReference="2" description="air density of the simulated airstream, &gt;= 0 (tunable: may change between steps)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg/m3" start="3.9" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="point_displacement[1]" valueReference="3" description="measured displacement at point 1 (node 50, z)" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="point_displacement[2]" valueReference="4" description="measured displacement at point 2 (node 51, z)" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="point_displacement[3]" valueReference="5" description="measured displacement at point 3 (node 91, z)" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="point_displacement[4]" valueReference="6" description="measured displacement at point 4 (node 100, z)" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="point_velocity[1]" valueReference="7" description="measured velocity at point 1 (node 50, z)" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="point_velocity[2]" valueReference="8" description="measured velocity at point 2 (node 51, z)" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="point_velocity[3]" valueReference="9" description="measured velocity at point 3 (node 91, z)" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="point_velocity[4]" valueReference="10" description="measured velocity at point 4 (node 100, z)" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="point_acceleration[1]" valueReference="11" description="measured acceleration at point 1 (node 50, z)" causality="input" variability="continuous">
      <Real unit="m/s2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="point_acceleration[2]" valueReference="12" description="measured acceleration at point 2 (node 51, z)" causality="input" variability="continuous">
      <Real unit="m/s2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="point_acceleration[3]" valueReference="13" description="measured acceleration at point 3 (node 91, z)" causality="input" variability="continuous">
      <Real unit="m/s2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="point_acceleration[4]" valueReference="14" description="measured acceleration at point 4 (node 100, z)" causality="input" variability="continuous">
      <Real unit="m/s2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="force_reference[1]" valueReference="15" description="aerodynamic force reference at point 1 (node 50, eq 28)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="force_reference[2]" valueReference="16" description="aerodynamic force reference at point 2 (node 51, eq 28)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="force_reference[3]" valueReference="17" description="aerodynamic force reference at point 3 (node 91, eq 28)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="force_reference[4]" valueReference="18" description="aerodynamic force reference at point 4 (node 100, eq 28)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="modal_estimate[1]" valueReference="19" description="estimated generalised coordinate of aero mode 1 (truth mode 1, eq 27)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_estimate[2]" valueReference="20" description="estimated generalised coordinate of aero mode 2 (truth mode 2, eq 27)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_estimate[3]" valueReference="21" description="estimated generalised coordinate of aero mode 3 (truth mode 3, eq 27)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_estimate[4]" valueReference="22" description="estimated generalised coordinate of aero mode 4 (truth mode 4, eq 27)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
