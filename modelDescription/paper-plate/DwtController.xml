<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="DwtController" guid="{5ebb4d38-c114-3b4d-9512-4894a845572b}" description="DWT force controller: discrete H-infinity controller (56 states, 4 channels) at 0.0001 s; force references and measured forces in, amplifier voltages out" generationTool="dwt-flutter 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="DwtController" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="V">
      <BaseUnit kg="1" m="2" s="-3" A="-1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Errors: a call failed; the message says which value and why"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusDiscard" description="Discarded calls: a status this FMU cannot report (steps run synchronously)"/>
    <Category name="logStatusFatal" description="Fatal: an internal error; the instance accepts only fmi2FreeInstance afterwards"/>
    <Category name="logCalls" description="Each FMI call (debug logging)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="force_reference[1]" valueReference="1" description="force reference of exciter 1 (held over a communication step)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="force_reference[2]" valueReference="2" description="force reference of exciter 2 (held over a communication step)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="force_reference[3]" valueReference="3" description="force reference of exciter 3 (held over a communication step)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="force_reference[4]" valueReference="4" description="force reference of exciter 4 (held over a communication step)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="exciter_force[1]" valueReference="5" description="measured force of exciter 1 (force transducer)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="exciter_force[2]" valueReference="6" description="measured force of exciter 2 (force transducer)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="exciter_force[3]" valueReference="7" description="measured force of exciter 3 (force transducer)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="exciter_force[4]" valueReference="8" description="measured force of exciter 4 (force transducer)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="amplifier_voltage[1]" valueReference="9" description="voltage command to power amplifier 1" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="amplifier_voltage[2]" valueReference="10" description="voltage command to power amplifier 2" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="amplifier_voltage[3]" valueReference="11" description="voltage command to power amplifier 3" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="amplifier_voltage[4]" valueReference="12" description="voltage command to power amplifier 4" causality="output" variability="continuous">
      <Real unit="V"/>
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
