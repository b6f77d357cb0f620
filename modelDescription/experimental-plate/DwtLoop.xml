<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="DwtLoop" guid="{b1c00963-0339-0fec-f50d-2c474f9007dd}" description="DWT loop 'experimental-plate': 8 truth modes, 2 points [44, 48], aero model in 2 modes, H-infinity controlled exciter actuation at 0.0001 s; flow velocity in, point motions, forces and damping estimate out" generationTool="dwt-flutter 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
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
    <ScalarVariable name="flow_velocity" valueReference="1" description="flow velocity V of the simulated airstream, &gt; 0 (start 0.9 x the reference flutter speed 203.78 m/s)" causality="input" variability="continuous">
      <Real unit="m/s" start="183.40205681233908" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="density" valueReference="2" description="air density, &gt;= 0 (tunable)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg/m3" start="0.611" min="0"/>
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
      <Real unit="s" start="0.4485" min="0.0001" max="3600"/>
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
    <ScalarVariable name="point_displacement[1]" valueReference="19" description="true displacement at point 1 (node 44, z)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="point_displacement[2]" valueReference="20" description="true displacement at point 2 (node 48, z)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="point_velocity[1]" valueReference="21" description="true velocity at point 1 (node 44, z)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="point_velocity[2]" valueReference="22" description="true velocity at point 2 (node 48, z)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="point_acceleration[1]" valueReference="23" description="true acceleration at point 1 (node 44, z)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="point_acceleration[2]" valueReference="24" description="true acceleration at point 2 (node 48, z)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="force_reference[1]" valueReference="25" description="force reference at point 1 (node 44; eq 28, after the band limit, before the delay)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="force_reference[2]" valueReference="26" description="force reference at point 2 (node 48; eq 28, after the band limit, before the delay)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="exciter_force[1]" valueReference="27" description="force applied to the structure at point 1 (node 44)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="exciter_force[2]" valueReference="28" description="force applied to the structure at point 2 (node 48)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="amplifier_voltage[1]" valueReference="29" description="controller voltage to power amplifier 1" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="amplifier_voltage[2]" valueReference="30" description="controller voltage to power amplifier 2" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="coil_current[1]" valueReference="31" description="coil current of exciter 1" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="coil_current[2]" valueReference="32" description="coil current of exciter 2" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="modal_coordinate[1]" valueReference="33" description="generalised coordinate of truth mode 1 (mass-normalised shapes)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_coordinate[2]" valueReference="34" description="generalised coordinate of truth mode 2 (mass-normalised shapes)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_coordinate[3]" valueReference="35" description="generalised coordinate of truth mode 3 (mass-normalised shapes)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_coordinate[4]" valueReference="36" description="generalised coordinate of truth mode 4 (mass-normalised shapes)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_coordinate[5]" valueReference="37" description="generalised coordinate of truth mode 5 (mass-normalised shapes)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_coordinate[6]" valueReference="38" description="generalised coordinate of truth mode 6 (mass-normalised shapes)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_coordinate[7]" valueReference="39" description="generalised coordinate of truth mode 7 (mass-normalised shapes)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_coordinate[8]" valueReference="40" description="generalised coordinate of truth mode 8 (mass-normalised shapes)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_estimate[1]" valueReference="41" description="estimated generalised coordinate of aero mode 1 (truth mode 1, eq 27)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="modal_estimate[2]" valueReference="42" description="estimated generalised coordinate of aero mode 2 (truth mode 2, eq 27)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="growth_rate" valueReference="43" description="running growth rate of the point displacements: log-RMS slope over the last two damping windows (0 until two windows have passed)" causality="output" variability="continuous">
      <Real unit="1/s"/>
    </ScalarVariable>
    <ScalarVariable name="damping_ratio_estimate" valueReference="44" description="running damping ratio -growth_rate / (2 pi f), f from the zero crossings of the point that moved most in the last window (0 until known)" causality="output" variability="continuous">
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
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
