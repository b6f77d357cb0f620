<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="DwtRig" guid="{caf59cee-0fed-0b62-d9db-aa21c189d557}" description="DWT rig 'DWT loop at [50, 51, 91, 100]': 10 modes of 'paper-plate' coupled with 4 electromagnetic exciters (amplifier voltages in, point motions and exciter forces out)" generationTool="dwt-flutter 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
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
    <ScalarVariable name="amplifier_voltage[3]" valueReference="5" description="input voltage of power amplifier 3 (held over a communication step)" causality="input" variability="continuous">
      <Real unit="V" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="amplifier_voltage[4]" valueReference="6" description="input voltage of power amplifier 4 (held over a communication step)" causality="input" variability="continuous">
      <Real unit="V" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="point_displacement[1]" valueReference="7" description="displacement of the structure at exciter point 1 (node 50, tz)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="point_displacement[2]" valueReference="8" description="displacement of the structure at exciter point 2 (node 51, tz)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="point_displacement[3]" valueReference="9" description="displacement of the structure at exciter point 3 (node 91, tz)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="point_displacement[4]" valueReference="10" description="displacement of the structure at exciter point 4 (node 100, tz)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="point_velocity[1]" valueReference="11" description="velocity of the structure at exciter point 1 (node 50, tz)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="point_velocity[2]" valueReference="12" description="velocity of the structure at exciter point 2 (node 51, tz)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="point_velocity[3]" valueReference="13" description="velocity of the structure at exciter point 3 (node 91, tz)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="point_velocity[4]" valueReference="14" description="velocity of the structure at exciter point 4 (node 100, tz)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="point_acceleration[1]" valueReference="15" description="acceleration of the structure at exciter point 1 (node 50, tz)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="point_acceleration[2]" valueReference="16" description="acceleration of the structure at exciter point 2 (node 51, tz)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="point_acceleration[3]" valueReference="17" description="acceleration of the structure at exciter point 3 (node 91, tz)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="point_acceleration[4]" valueReference="18" description="acceleration of the structure at exciter point 4 (node 100, tz)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="exciter_force[1]" valueReference="19" description="force exciter applies to the structure (force transducer) at point 1 (node 50, tz)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="exciter_force[2]" valueReference="20" description="force exciter applies to the structure (force transducer) at point 2 (node 51, tz)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="exciter_force[3]" valueReference="21" description="force exciter applies to the structure (force transducer) at point 3 (node 91, tz)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="exciter_force[4]" valueReference="22" description="force exciter applies to the structure (force transducer) at point 4 (node 100, tz)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="coil_current[1]" valueReference="23" description="coil current of exciter 1 (node 50, tz)" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="coil_current[2]" valueReference="24" description="coil current of exciter 2 (node 51, tz)" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="coil_current[3]" valueReference="25" description="coil current of exciter 3 (node 91, tz)" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="coil_current[4]" valueReference="26" description="coil current of exciter 4 (node 100, tz)" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[1].mass_kg" valueReference="27" description="exciter 1: moving coil and rod mass m, &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="0.66" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[1].damping_n_s_m" valueReference="28" description="exciter 1: suspension damping c, &gt;= 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" start="20.3" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[1].stiffness_n_m" valueReference="29" description="exciter 1: suspension stiffness k, &gt;= 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" start="6077.6" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[1].force_constant_n_a" valueReference="30" description="exciter 1: force constant K_f (= back-EMF constant), &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/A" start="7.3" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[1].resistance_ohm" valueReference="31" description="exciter 1: coil resistance R, &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Ohm" start="0.52" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[1].inductance_h" valueReference="32" description="exciter 1: coil inductance L, &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="H" start="0.000586" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[1].amplifier_gain" valueReference="33" description="exciter 1: power amplifier voltage gain G_V, &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[2].mass_kg" valueReference="34" description="exciter 2: moving coil and rod mass m, &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="0.66" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[2].damping_n_s_m" valueReference="35" description="exciter 2: suspension damping c, &gt;= 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" start="20.3" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[2].stiffness_n_m" valueReference="36" description="exciter 2: suspension stiffness k, &gt;= 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" start="6077.6" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[2].force_constant_n_a" valueReference="37" description="exciter 2: force constant K_f (= back-EMF constant), &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/A" start="7.3" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[2].resistance_ohm" valueReference="38" description="exciter 2: coil resistance R, &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Ohm" start="0.52" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[2].inductance_h" valueReference="39" description="exciter 2: coil inductance L, &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="H" start="0.000586" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[2].amplifier_gain" valueReference="40" description="exciter 2: power amplifier voltage gain G_V, &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[3].mass_kg" valueReference="41" description="exciter 3: moving coil and rod mass m, &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="0.66" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[3].damping_n_s_m" valueReference="42" description="exciter 3: suspension damping c, &gt;= 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" start="20.3" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[3].stiffness_n_m" valueReference="43" description="exciter 3: suspension stiffness k, &gt;= 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" start="6077.6" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[3].force_constant_n_a" valueReference="44" description="exciter 3: force constant K_f (= back-EMF constant), &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/A" start="7.3" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[3].resistance_ohm" valueReference="45" description="exciter 3: coil resistance R, &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Ohm" start="0.52" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[3].inductance_h" valueReference="46" description="exciter 3: coil inductance L, &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="H" start="0.000586" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[3].amplifier_gain" valueReference="47" description="exciter 3: power amplifier voltage gain G_V, &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[4].mass_kg" valueReference="48" description="exciter 4: moving coil and rod mass m, &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="0.66" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[4].damping_n_s_m" valueReference="49" description="exciter 4: suspension damping c, &gt;= 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" start="20.3" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[4].stiffness_n_m" valueReference="50" description="exciter 4: suspension stiffness k, &gt;= 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" start="6077.6" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[4].force_constant_n_a" valueReference="51" description="exciter 4: force constant K_f (= back-EMF constant), &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/A" start="7.3" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[4].resistance_ohm" valueReference="52" description="exciter 4: coil resistance R, &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Ohm" start="0.52" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[4].inductance_h" valueReference="53" description="exciter 4: coil inductance L, &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="H" start="0.000586" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter[4].amplifier_gain" valueReference="54" description="exciter 4: power amplifier voltage gain G_V, &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1" min="2.2250738585072014e-308"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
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
