<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Limb" description="1-DOF elbow for the HillMuscle FMU: forearm + hand (+ optional hand load) driven by the flexor tendon force against gravity and joint damping, or a prescribed minimum-jerk flexion; gives the musculotendon length and its rate" instantiationToken="{6fc06df0-852d-496f-98c6-9370d9194817}" author="HillMuscle developers" version="0.1.0" generationTool="HillMuscle fmu-build" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="Limb" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" maxOutputDerivativeOrder="1" providesIntermediateUpdate="false" canHandleVariableCommunicationStepSize="true" hasEventMode="false"/>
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
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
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
    <Float64Type name="rad" unit="rad"/>
    <Float64Type name="rad/s" unit="rad/s"/>
    <Float64Type name="rad/s2" unit="rad/s2"/>
    <Float64Type name="N.m" unit="N.m"/>
    <Float64Type name="N" unit="N"/>
    <Float64Type name="kg.m2" unit="kg.m2"/>
    <Float64Type name="1" unit="1"/>
    <Float64Type name="kg" unit="kg"/>
    <Float64Type name="m" unit="m"/>
    <Float64Type name="N.m.s/rad" unit="N.m.s/rad"/>
    <Float64Type name="m/s2" unit="m/s2"/>
    <Float64Type name="N.m/rad" unit="N.m/rad"/>
    <EnumerationType name="MotionMode" description="Where the elbow angle comes from">
      <Item name="dynamic" value="1" description="Elbow angle from the equation of motion driven by tendonForce"/>
      <Item name="prescribed" value="2" description="Elbow angle from a minimum-jerk flexion profile (tendonForce is ignored)"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Errors: refused calls, illegal values, illegal call sequences"/>
    <Category name="logStatusWarning" description="Warnings: joint limit entered, musculotendon length not positive"/>
    <Category name="logSolver" description="Verbose: integrator statistics per communication step (dynamic mode)"/>
    <Category name="logCalls" description="Verbose: every FMI call with its arguments"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" tolerance="1e-6" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous" declaredType="s"/>
    <Float64 name="tendonForce" valueReference="1" description="Flexor tendon force FT (from HillMuscle); flexion torque momentArm * FT. Held over a step (or ramped by an FMI 2 input derivative)" causality="input" variability="continuous" declaredType="N, nominal 100" min="-1000000" max="1000000" start="0"/>
    <Float64 name="totalLength" valueReference="10" description="Musculotendon length L = lengthAtReferenceAngle - momentArm (theta - referenceAngle)" causality="output" variability="continuous" initial="calculated" declaredType="m, nominal 0.1"/>
    <Float64 name="totalLengthRate" valueReference="11" description="dL/dt = -momentArm * elbowAngularVelocity (exact, also in prescribed mode)" causality="output" variability="continuous" initial="calculated" declaredType="m/s, nominal 0.1"/>
    <Float64 name="elbowAngle" valueReference="12" description="Elbow flexion angle theta (0 = full extension, positive = flexion)" causality="output" variability="continuous" initial="calculated" declaredType="rad"/>
    <Float64 name="elbowAngularVelocity" valueReference="13" description="d theta / dt" causality="output" variability="continuous" initial="calculated" declaredType="rad/s"/>
    <Float64 name="elbowAngularAcceleration" valueReference="20" description="d2 theta / dt2 (dynamic: from the equation of motion with the current tendonForce)" causality="local" variability="continuous" initial="calculated" declaredType="rad/s2"/>
    <Float64 name="muscleTorque" valueReference="21" description="Flexion torque of the muscle, momentArm * tendonForce" causality="local" variability="continuous" initial="calculated" declaredType="N.m"/>
    <Float64 name="gravityTorque" valueReference="22" description="Gravity torque about the elbow, -(forearmMass forearmComDistance + handLoadMass handLoadDistance) gravity sin(theta + shoulderAngle)" causality="local" variability="continuous" initial="calculated" declaredType="N.m"/>
    <Float64 name="limitTorque" valueReference="23" description="Joint-limit (penalty) torque, non-zero only outside [minAngle, maxAngle]" causality="local" variability="continuous" initial="calculated" declaredType="N.m"/>
    <Float64 name="requiredTendonForce" valueReference="24" description="Tendon force that would produce the current angular acceleration (inverse dynamics; the load the prescribed motion demands)" causality="local" variability="continuous" initial="calculated" declaredType="N"/>
    <Float64 name="momentOfInertia" valueReference="25" description="I = forearmInertia + forearmMass forearmComDistance^2 + handLoadMass handLoadDistance^2 (about the elbow)" causality="local" variability="fixed" initial="calculated" declaredType="kg.m2"/>
    <Enumeration name="motionMode" valueReference="100" description="1 = dynamic (equation of motion), 2 = prescribed (minimum-jerk flexion)" causality="parameter" variability="fixed" initial="exact" declaredType="MotionMode" min="1" max="2" start="1"/>
    <Float64 name="relativeTolerance" valueReference="101" description="Relative tolerance of the internal integrator (absolute: relativeTolerance rad and relativeTolerance rad/s)" causality="parameter" variability="fixed" initial="exact" declaredType="1" min="1e-14" max="0.1" start="1e-6"/>
    <Float64 name="forearmMass" valueReference="110" description="Forearm + hand mass (&gt; 0): 0.022 x 75 kg body mass (Winter 2009, Table 4.1, Dempster 1955 data)" causality="parameter" variability="fixed" initial="exact" declaredType="kg" min="1e-6" max="1000000" start="1.65"/>
    <Float64 name="forearmComDistance" valueReference="111" description="Elbow to forearm+hand centre of mass: 0.682 x 0.2555 m segment length (0.146 x 1.75 m height) (Winter 2009)" causality="parameter" variability="fixed" initial="exact" declaredType="m" min="0" max="1000000" start="0.174"/>
    <Float64 name="forearmInertia" valueReference="112" description="Forearm + hand moment of inertia about its centre of mass: m (0.468 x 0.2555 m)^2 (Winter 2009 radius of gyration)" causality="parameter" variability="fixed" initial="exact" declaredType="kg.m2" min="0" max="1000000" start="0.0236"/>
    <Float64 name="handLoadMass" valueReference="113" description="Optional point mass held in the hand (e.g. a dumbbell)" causality="parameter" variability="fixed" initial="exact" declaredType="kg" min="0" max="1000000" start="0"/>
    <Float64 name="handLoadDistance" valueReference="114" description="Elbow to the hand load: forearm length 0.2555 m + 0.506 x 0.189 m hand centre of mass (Winter 2009)" causality="parameter" variability="fixed" initial="exact" declaredType="m" min="0" max="1000000" start="0.35"/>
    <Float64 name="jointDamping" valueReference="115" description="Viscous joint damping c, torque -c omega (chosen; order of passive elbow viscosity, see docs/partners.md)" causality="parameter" variability="fixed" initial="exact" declaredType="N.m.s/rad" min="0" max="1000000" start="0.1"/>
    <Float64 name="momentArm" valueReference="116" description="Constant flexor moment arm r_m (&gt; 0): brachialis ~0.016 m at extension to ~0.028 m at 90 deg (Ettema et al. 1998, Murray et al. 2000)" causality="parameter" variability="fixed" initial="exact" declaredType="m" min="1e-6" max="1000000" start="0.025"/>
    <Float64 name="gravity" valueReference="117" description="Gravitational acceleration g" causality="parameter" variability="fixed" initial="exact" declaredType="m/s2" min="0" max="1000000" start="9.81"/>
    <Float64 name="shoulderAngle" valueReference="118" description="Upper-arm angle from the downward vertical, in the flexion plane (0: arm hanging along the trunk)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" min="-3.141592653589793" max="3.141592653589793" start="0"/>
    <Float64 name="referenceAngle" valueReference="119" description="theta0: angle at which the musculotendon length is lengthAtReferenceAngle" causality="parameter" variability="fixed" initial="exact" declaredType="rad" min="-1000000" max="1000000" start="0"/>
    <Float64 name="lengthAtReferenceAngle" valueReference="120" description="L0 = L(theta0) (&gt; 0); default = HillMuscle&apos;s totalLength start LMopt + LTs, so L(initialAngle) = 0.14145 m" causality="parameter" variability="fixed" initial="exact" declaredType="m" min="1e-6" max="1000000" start="0.14145"/>
    <Float64 name="initialAngle" valueReference="121" description="theta at the start (dynamic mode) and start angle of the prescribed flexion" causality="parameter" variability="fixed" initial="exact" declaredType="rad" min="-1000000" max="1000000" start="0"/>
    <Float64 name="initialAngularVelocity" valueReference="122" description="omega at the start (dynamic mode)" causality="parameter" variability="fixed" initial="exact" declaredType="rad/s" min="-1000000" max="1000000" start="0"/>
    <Float64 name="minAngle" valueReference="123" description="Extension limit (full extension, dynamic mode): penalty torque below it" causality="parameter" variability="fixed" initial="exact" declaredType="rad" min="-1000000" max="1000000" start="0"/>
    <Float64 name="maxAngle" valueReference="124" description="Flexion limit (&gt; minAngle, dynamic mode): ~143 deg, the active elbow flexion range of motion (Boone and Azen 1979: ~140-145 deg)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" min="-1000000" max="1000000" start="2.5"/>
    <Float64 name="limitStiffness" valueReference="125" description="Stiffness of the joint-limit penalty torque (0 disables the limits)" causality="parameter" variability="fixed" initial="exact" declaredType="N.m/rad" min="0" max="1000000" start="1000"/>
    <Float64 name="limitDamping" valueReference="126" description="Damping of the joint-limit penalty torque (the limit torque only pushes back, never pulls)" causality="parameter" variability="fixed" initial="exact" declaredType="N.m.s/rad" min="0" max="1000000" start="10"/>
    <Float64 name="finalAngle" valueReference="130" description="Prescribed mode: angle at the end of the flexion (default 90 deg)" causality="parameter" variability="fixed" initial="exact" declaredType="rad" min="-1000000" max="1000000" start="1.5707963267948966"/>
    <Float64 name="motionStartTime" valueReference="131" description="Prescribed mode: time at which the flexion starts (theta = initialAngle before)" causality="parameter" variability="fixed" initial="exact" declaredType="s" min="-1000000" max="1000000" start="0"/>
    <Float64 name="motionDuration" valueReference="132" description="Prescribed mode: duration T of the minimum-jerk flexion (&gt; 0); theta = finalAngle after" causality="parameter" variability="fixed" initial="exact" declaredType="s" min="1e-6" max="1000000" start="1"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="10" dependencies=""/>
    <Output valueReference="11" dependencies=""/>
    <Output valueReference="12" dependencies=""/>
    <Output valueReference="13" dependencies=""/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="11"/>
    <InitialUnknown valueReference="12"/>
    <InitialUnknown valueReference="13"/>
  </ModelStructure>
</fmiModelDescription>
