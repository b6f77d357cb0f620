<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="DwtRig" guid="{9c0d9664-291a-5e7f-1384-9e5807666b0d}" description="DWT rig 'DWT loop at [44, 48]': 8 modes of 'experimental-plate' coupled with 2 electromagnetic exciters (amplifier voltages in, point motions and exciter forces out)" generationTool="dwt-flutter 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="DwtRig" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="V">
      <BaseUnit kg="1" m="2" s="-3" A="-1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="A">
      <BaseUnit A="1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="N/A">
      <BaseUnit kg="1" m="1" s="-2" A="-1"/>
    </Unit>
    <Unit name="Ohm">
      <BaseUnit kg="1" m="2" s="-3" A="-2"/>
    </Unit>
    <Unit name="H">
      <BaseUnit kg="1" m="2" s="-2" A="-2"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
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
    <ScalarVariable name="internal_step_s" valueReference="1" description="fixed internal step of the exact zero-order-hold discretisation, &gt; 0; communication steps must be whole multiples of it" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0001" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="pluck_displacement_m" valueReference="2" description="start released from the static deflection under equal amplifier voltages, scaled to this largest point displacement (0: at rest; the DWT loop's disturbance)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.001" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="amplifier_voltage[1]" valueReference="3" description="input voltage of power amplifier 1 (held over a communication step)" causality="input" variability="continuous">
      <Real unit="V" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="amplifier_voltage[2]" valueReference="4" description="input voltage of power amplifier 2 (held over a communication step)" causality="input" variability="continuous">
      <Real unit="V" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="point_displacement[1]" valueReference="5" description="displacement of the structure at exciter point 1 (node 44, tz)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="point_displacement[2]" valueReference="6" description="displacement of the structure at exciter point 2 (node 48, tz)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="point_velocity[1]" valueReference="7" description="velocity of the structure at exciter point 1 (node 44, tz)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="point_velocity[2]" valueReference="8" description="velocity of the structure at exciter point 2 (node 48, tz)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="point_acceleration[1]" valueReference="9" description="acceleration of the structure at exciter point 1 (node 44, tz)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="point_acceleration[2]" valueReference="10" description="acceleration of the structure at exciter point 2 (node 48, tz)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="exciter_force[1]" valueReference="11" description="force exciter applies to the structure (force transducer) at point 1 (node 44, tz)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="exciter_force[2]" valueReference="12" description="force exciter applies to the structure (force transducer) at point 2 (node 48, tz)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="coil_current[1]" valueReference="13" description="coil current of exciter 1 (node 44, tz)" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="coil_current[2]" valueReference="14" description="coil current of exciter 2 (node 48, tz)" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[1].mass_kg" valueReference="15" description="exciter 1: moving coil and rod mass m, &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="0.66" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[1].damping_n_s_m" valueReference="16" description="exciter 1: suspension damping c, &gt;= 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" start="20.3" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[1].stiffness_n_m" valueReference="17" description="exciter 1: suspension stiffness k, &gt;= 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" start="6077.6" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[1].force_constant_n_a" valueReference="18" description="exciter 1: force constant K_f (= back-EMF constant), &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/A" start="7.3" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[1].resistance_ohm" valueReference="19" description="exciter 1: coil resistance R, &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Ohm" start="0.52" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[1].inductance_h" valueReference="20" description="exciter 1: coil inductance L, &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="H" start="0.000586" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[1].amplifier_gain" valueReference="21" description="exciter 1: power amplifier voltage gain G_V, &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[2].mass_kg" valueReference="22" description="exciter 2: moving coil and rod mass m, &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="0.66" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[2].damping_n_s_m" valueReference="23" description="exciter 2: suspension damping c, &gt;= 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" start="20.3" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[2].stiffness_n_m" valueReference="24" description="exciter 2: suspension stiffness k, &gt;= 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" start="6077.6" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[2].force_constant_n_a" valueReference="25" description="exciter 2: force constant K_f (= back-EMF constant), &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/A" start="7.3" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[2].resistance_ohm" valueReference="26" description="exciter 2: coil resistance R, &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Ohm" start="0.52" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[2].inductance_h" valueReference="27" description="exciter 2: coil inductance L, &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="H" start="0.000586" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[2].amplifier_gain" valueReference="28" description="exciter 2: power amplifier voltage gain G_V, &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1" min="2.2250738585072014e-308"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
