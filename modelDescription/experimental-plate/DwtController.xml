<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="DwtController" guid="{97ecc523-02a7-52c6-0d8a-549722b8dac5}" description="DWT force controller: discrete H-infinity controller (34 states, 2 channels) at 0.0001 s; force references and measured forces in, amplifier voltages out" generationTool="dwt-flutter 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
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
    <ScalarVariable name="exciter_force[1]" valueReference="3" description="measured force of exciter 1 (force transducer)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="exciter_force[2]" valueReference="4" description="measured force of exciter 2 (force transducer)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="amplifier_voltage[1]" valueReference="5" description="voltage command to power amplifier 1" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="amplifier_voltage[2]" valueReference="6" description="voltage command to power amplifier 2" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="5"/>
      <Unknown index="6"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
