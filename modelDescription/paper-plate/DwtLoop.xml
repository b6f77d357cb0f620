<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="DwtLoop" guid="{2bce06f7-e72c-c03b-fc9b-783bc99e8be4}" description="DWT loop 'paper-plate': 10 truth modes, 4 points [50, 51, 91, 100], aero model in 4 modes, H-infinity controlled exciter actuation at 0.0001 s; flow velocity in, point motions, forces and damping estimate out" generationTool="dwt-flutter 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="DwtLoop" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="V">
      <BaseUnit kg="1" m="2" s="-3" A="-1"/>
    </Unit>
    <Unit name="A">
      <BaseUnit A="1"/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Errors: a call failed; the message says which value and why"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusDiscard" description="Discarded calls: a status this FMU cannot report (steps run synchronously)"/>
    <Category name="logStatusFatal" description="Fatal: an internal error; the instance accepts only fmi2FreeInstance afterwards"/>
    <Category name="logCalls" description="Each FMI call (debug logging)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="flow_velocity" valueReference="1" description="flow velocity V of the simulated airstream, &gt; 0 (start 0.9 x the reference flutter speed 258.89 m/s)" causality="input" variability="continuous">
      <Real unit="m/s" start="233.00382668944584" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="density" valueReference="2" description="air density, &gt;= 0 (tunable)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg/m3" start="3.9" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="delay_s" valueReference="3" description="pure delay between measurement and applied force, a whole number of loop steps of 0.0001 s, at most 1 s" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="noise_level" valueReference="4" description="noise level epsilon: sensor noise sd = epsilon x the sensor's noise-free RMS over noise_reference (a clean run of 1 s at the start velocity); shape error Phi_hat = Phi (1 + epsilon N)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="noise_model" valueReference="5" description="which noise noise_level sets: 1 sensor, 2 mode shape, 3 both" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1" min="1" max="3"/>
    </ScalarVariable>
    <ScalarVariable name="seed" valueReference="6" description="seed of the noise draws" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1" min="0" max="2147483647"/>
    </ScalarVariable>
    <ScalarVariable name="disturbance_m" valueReference="7" description="the pluck: largest point displacement of the static deflection under equal forces the loop is released from at t = 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.001" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="delay_compensation" valueReference="8" description="extrapolate the measured motion by delay_s (Taylor, from U, U', U'') to compensate the delay" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="band_limit_hz" valueReference="9" description="second-order Butterworth low-pass on the force references (0: off), below the loop's Nyquist frequency 5000 Hz" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" start="0" min="0" max="4999.999999999999"/>
    </ScalarVariable>
    <ScalarVariable name="damping_window_s" valueReference="10" description="window of the running growth-rate and damping estimate, from one loop step (0.0001 s) to 3600 s (default: 4 periods of the loop's slowest mode)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.7626000000000001" min="0.0001" max="3600"/>
    </ScalarVariable>
    <ScalarVariable name="computational_latency" valueReference="11" description="true: the loop's computer publishes one loop step (0.0001 s) after it samples (the aero force references and the controller's voltages), as DwtAero and DwtController do, so that any FMI 2.0 master reproduces this loop; false: zero latency (outputs at t depend on flow_velocity at t), which the split family can only reproduce with a master that reads outputs after setting inputs without a doStep, which FMI 2.0 does not allow" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="exciter_scale.mass" valueReference="12" description="scale on every exciter's moving coil and rod mass m (the rig changes, the controller stays designed for the nominal rig), &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter_scale.damping" valueReference="13" description="scale on every exciter's suspension damping c (the rig changes, the controller stays designed for the nominal rig), &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter_scale.stiffness" valueReference="14" description="scale on every exciter's suspension stiffness k (the rig changes, the controller stays designed for the nominal rig), &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter_scale.force_constant" valueReference="15" description="scale on every exciter's force constant K_f (= back-EMF constant) (the rig changes, the controller stays designed for the nominal rig), &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter_scale.resistance" valueReference="16" description="scale on every exciter's coil resistance R (the rig changes, the controller stays designed for the nominal rig), &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter_scale.inductance" valueReference="17" description="scale on every exciter's coil inductance L (the rig changes, the controller stays designed for the nominal rig), &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="exciter_scale.amplifier_gain" valueReference="18" description="scale on every exciter's power amplifier voltage gain G_V (the rig changes, the controller stays designed for the nominal rig), &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="point_displacement[1]" valueReference="19" description="true displacement at point 1 (node 50, z)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="point_displacement[2]" valueReference="20" description="true displacement at point 2 (node 51, z)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="point_displacement[3]" valueReference="21" description="true displacement at point 3 (node 91, z)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="point_displacement[4]" valueReference="22" description="true displacement at point 4 (node 100, z)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="point_velocity[1]" valueReference="23" description="true velocity at point 1 (node 50, z)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="point_velocity[2]" valueReference="24" description="true velocity at point 2 (node 51, z)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="point_velocity[3]" valueReference="25" description="true velocity at point 3 (node 91, z)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="point_velocity[4]" valueReference="26" description="true velocity at point 4 (node 100, z)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="point_acceleration[1]" valueReference="27" description="true acceleration at point 1 (node 50, z)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="point_acceleration[2]" valueReference="28" description="true acceleration at point 2 (node 51, z)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="point_acceleration[3]" valueReference="29" description="true acceleration at point 3 (node 91, z)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="point_acceleration[4]" valueReference="30" description="true acceleration at point 4 (node 100, z)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="force_reference[1]" valueReference="31" description="force reference at point 1 (node 50; eq 28, after the band limit, before the delay)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="force_reference[2]" valueReference="32" description="force reference at point 2 (node 51; eq 28, after the band limit, before the delay)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="force_reference[3]" valueReference="33" description="force reference at point 3 (node 91; eq 28, after the band limit, before the delay)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="force_reference[4]" valueReference="34" description="force reference at point 4 (node 100; eq 28, after the band limit, before the delay)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="exciter_force[1]" valueReference="35" description="force applied to the structure at point 1 (node 50)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="exciter_force[2]" valueReference="36" description="force applied to the structure at point 2 (node 51)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="exciter_force[3]" valueReference="37" description="force applied to the structure at point 3 (node 91)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="exciter_force[4]" valueReference="38" description="force applied to the structure at point 4 (node 100)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="amplifier_voltage[1]" valueReference="39" description="controller voltage to power amplifier 1" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="amplifier_voltage[2]" valueReference="40" description="controller voltage to power amplifier 2" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="amplifier_voltage[3]" valueReference="41" description="controller voltage to power amplifier 3" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="amplifier_voltage[4]" valueReference="42" description="controller voltage to power amplifier 4" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="coil_current[1]" valueReference="43" description="coil current of exciter 1" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="coil_current[2]" valueReference="44" description="coil current of exciter 2" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="coil_current[3]" valueReference="45" description="coil current of exciter 3" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="coil_current[4]" valueReference="46" description="coil current of exciter 4" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="modal_coordinate[1]" valueReference="47" description="generalised coordinate of truth mode 1 (mass-normalised shapes)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_coordinate[2]" valueReference="48" description="generalised coordinate of truth mode 2 (mass-normalised shapes)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_coordinate[3]" valueReference="49" description="generalised coordinate of truth mode 3 (mass-normalised shapes)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_coordinate[4]" valueReference="50" description="generalised coordinate of truth mode 4 (mass-normalised shapes)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_coordinate[5]" valueReference="51" description="generalised coordinate of truth mode 5 (mass-normalised shapes)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_coordinate[6]" valueReference="52" description="generalised coordinate of truth mode 6 (mass-normalised shapes)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_coordinate[7]" valueReference="53" description="generalised coordinate of truth mode 7 (mass-normalised shapes)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_coordinate[8]" valueReference="54" description="generalised coordinate of truth mode 8 (mass-normalised shapes)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_coordinate[9]" valueReference="55" description="generalised coordinate of truth mode 9 (mass-normalised shapes)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_coordinate[10]" valueReference="56" description="generalised coordinate of truth mode 10 (mass-normalised shapes)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_estimate[1]" valueReference="57" description="estimated generalised coordinate of aero mode 1 (truth mode 1, eq 27)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_estimate[2]" valueReference="58" description="estimated generalised coordinate of aero mode 2 (truth mode 2, eq 27)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_estimate[3]" valueReference="59" description="estimated generalised coordinate of aero mode 3 (truth mode 3, eq 27)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_estimate[4]" valueReference="60" description="estimated generalised coordinate of aero mode 4 (truth mode 4, eq 27)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="growth_rate" valueReference="61" description="running growth rate of the point displacements: log-RMS slope over the last two damping windows (0 until two windows have passed)" causality="output" variability="continuous">
      <Real unit="1/s"/>
    </ScalarVariable>
    <ScalarVariable name="damping_ratio_estimate" valueReference="62" description="running damping ratio -growth_rate / (2 pi f), f from the zero crossings of the point that moved most in the last window (0 until known)" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies=""/>
      <Unknown index="29" dependencies=""/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="34" dependencies=""/>
      <Unknown index="35" dependencies=""/>
      <Unknown index="36" dependencies=""/>
      <Unknown index="37" dependencies=""/>
      <Unknown index="38" dependencies=""/>
      <Unknown index="39" dependencies=""/>
      <Unknown index="40" dependencies=""/>
      <Unknown index="41" dependencies=""/>
      <Unknown index="42" dependencies=""/>
      <Unknown index="43" dependencies=""/>
      <Unknown index="44" dependencies=""/>
      <Unknown index="45" dependencies=""/>
      <Unknown index="46" dependencies=""/>
      <Unknown index="47" dependencies=""/>
      <Unknown index="48" dependencies=""/>
      <Unknown index="49" dependencies=""/>
      <Unknown index="50" dependencies=""/>
      <Unknown index="51" dependencies=""/>
      <Unknown index="52" dependencies=""/>
      <Unknown index="53" dependencies=""/>
      <Unknown index="54" dependencies=""/>
      <Unknown index="55" dependencies=""/>
      <Unknown index="56" dependencies=""/>
      <Unknown index="57" dependencies=""/>
      <Unknown index="58" dependencies=""/>
      <Unknown index="59" dependencies=""/>
      <Unknown index="60" dependencies=""/>
      <Unknown index="61" dependencies=""/>
      <Unknown index="62" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
      <Unknown index="46"/>
      <Unknown index="47"/>
      <Unknown index="48"/>
      <Unknown index="49"/>
      <Unknown index="50"/>
      <Unknown index="51"/>
      <Unknown index="52"/>
      <Unknown index="53"/>
      <Unknown index="54"/>
      <Unknown index="55"/>
      <Unknown index="56"/>
      <Unknown index="57"/>
      <Unknown index="58"/>
      <Unknown index="59"/>
      <Unknown index="60"/>
      <Unknown index="61"/>
      <Unknown index="62"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
