<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="HangingLoad" description="A weight W hanging on the tendon of the HillMuscle FMU (isotonic experiment): m x&apos;&apos; = W - FT - c x&apos;, x = musculotendon length; optionally resting on a support until the tendon lifts it" instantiationToken="{db07a001-a52e-47e2-992a-e01b4e97af60}" author="HillMuscle developers" version="0.1.0" generationTool="HillMuscle fmu-build" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="HangingLoad" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" maxOutputDerivativeOrder="1" providesIntermediateUpdate="false" canHandleVariableCommunicationStepSize="true" hasEventMode="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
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
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="s" unit="s"/>
    <Float64Type name="N, nominal 100" unit="N" nominal="100"/>
    <Float64Type name="m, nominal 0.1" unit="m" nominal="0.1"/>
    <Float64Type name="m/s, nominal 0.1" unit="m/s" nominal="0.1"/>
    <Float64Type name="m/s2" unit="m/s2"/>
    <Float64Type name="N" unit="N"/>
    <Float64Type name="kg" unit="kg"/>
    <Float64Type name="1" unit="1"/>
    <Float64Type name="N.s/m" unit="N.s/m"/>
    <Float64Type name="m" unit="m"/>
    <Float64Type name="m/s" unit="m/s"/>
    <EnumerationType name="Support" description="Whether a support under the weight limits the musculotendon length">
      <Item name="none" value="1" description="The weight hangs freely on the tendon"/>
      <Item name="rigid" value="2" description="A rigid support at supportLength: x &lt;= supportLength; the weight rests on it (inelastic contact) until the tendon force exceeds W"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Errors: refused calls, illegal values, illegal call sequences"/>
    <Category name="logStatusWarning" description="Warnings: unusual conditions"/>
    <Category name="logEvents" description="Verbose: lift-off from and landing on the support"/>
    <Category name="logSolver" description="Verbose: integrator statistics per communication step"/>
    <Category name="logCalls" description="Verbose: every FMI call with its arguments"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="4" tolerance="1e-6" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous" declaredType="s"/>
    <Float64 name="tendonForce" valueReference="1" description="Tendon force FT pulling the weight up (from HillMuscle). Held over a step (or ramped by an FMI 2 input derivative)" causality="input" variability="continuous" declaredType="N, nominal 100" start="0"/>
    <Float64 name="totalLength" valueReference="10" description="Musculotendon length L = x, the position of the weight (positive downwards)" causality="output" variability="continuous" initial="calculated" declaredType="m, nominal 0.1"/>
    <Float64 name="totalLengthRate" valueReference="11" description="dL/dt = x&apos; (positive = the weight moves down, lengthening the muscle)" causality="output" variability="continuous" initial="calculated" declaredType="m/s, nominal 0.1"/>
    <Float64 name="acceleration" valueReference="20" description="x&apos;&apos; = (W - FT - c x&apos; - supportForce) / m with the current tendonForce" causality="local" variability="continuous" initial="calculated" declaredType="m/s2"/>
    <Float64 name="supportForce" valueReference="21" description="Force of the support on the weight (upwards), W - FT while resting, else 0" causality="local" variability="continuous" initial="calculated" declaredType="N"/>
    <Boolean name="onSupport" valueReference="22" description="true while the weight rests on the support" causality="local" variability="discrete" initial="calculated"/>
    <Float64 name="mass" valueReference="23" description="m = weight / gravity" causality="local" variability="fixed" initial="calculated" declaredType="kg"/>
    <Enumeration name="support" valueReference="100" description="1 = none (free hanging), 2 = rigid support at supportLength (default: the muscle is not overstretched before activation)" causality="parameter" variability="fixed" initial="exact" declaredType="Support" min="1" max="2" start="2"/>
    <Float64 name="relativeTolerance" valueReference="101" description="Relative tolerance of the internal integrator (absolute: relativeTolerance * 0.1 m and * 0.1 m/s)" causality="parameter" variability="fixed" initial="exact" declaredType="1" min="1e-14" max="0.1" start="1e-6"/>
    <Float64 name="weight" valueReference="110" description="W: weight of the hanging load (&gt; 0); the thesis&apos; isotonic experiment uses 100 N" causality="parameter" variability="fixed" initial="exact" declaredType="N" min="0" start="100"/>
    <Float64 name="gravity" valueReference="111" description="g (&gt; 0); the mass is W / g" causality="parameter" variability="fixed" initial="exact" declaredType="m/s2" min="0" start="9.81"/>
    <Float64 name="damping" valueReference="112" description="Optional viscous damping c of the weight&apos;s motion, force -c x&apos;" causality="parameter" variability="fixed" initial="exact" declaredType="N.s/m" min="0" start="0"/>
    <Float64 name="initialLength" valueReference="113" description="x at the start (default: HillMuscle&apos;s totalLength start LMopt + LTs); must not exceed supportLength with the support on" causality="parameter" variability="fixed" initial="exact" declaredType="m" min="0" start="0.14145"/>
    <Float64 name="initialVelocity" valueReference="114" description="x&apos; at the start (must not be &gt; 0 when starting on the support)" causality="parameter" variability="fixed" initial="exact" declaredType="m/s" start="0"/>
    <Float64 name="supportLength" valueReference="115" description="Position of the support (support = rigid): x cannot exceed it" causality="parameter" variability="fixed" initial="exact" declaredType="m" min="0" start="0.14145"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="10" dependencies=""/>
    <Output valueReference="11" dependencies=""/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="11"/>
  </ModelStructure>
</fmiModelDescription>
