<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="HillMuscle" guid="{8c4e2b1a-5f3d-4e6a-9b7c-1d2e3f4a5b6c}" description="Hill-type musculotendon unit with an elastic tendon governed by an evolution law for the muscle length (Linkoping 2019 thesis); defaults: brachialis" author="HillMuscle developers" version="0.1.0" generationTool="HillMuscle fmu-build" variableNamingConvention="flat" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="HillMuscle" completedIntegratorStepNotNeeded="true" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="HillMuscle" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="1" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="s">
      <Real unit="s"/>
    </SimpleType>
    <SimpleType name="m, nominal 0.1">
      <Real unit="m" nominal="0.1"/>
    </SimpleType>
    <SimpleType name="m/s, nominal 0.1">
      <Real unit="m/s" nominal="0.1"/>
    </SimpleType>
    <SimpleType name="1">
      <Real unit="1"/>
    </SimpleType>
    <SimpleType name="N, nominal 100">
      <Real unit="N" nominal="100"/>
    </SimpleType>
    <SimpleType name="m, nominal 0.01">
      <Real unit="m" nominal="0.01"/>
    </SimpleType>
    <SimpleType name="m/s">
      <Real unit="m/s"/>
    </SimpleType>
    <SimpleType name="N">
      <Real unit="N"/>
    </SimpleType>
    <SimpleType name="1/s">
      <Real unit="1/s"/>
    </SimpleType>
    <SimpleType name="m">
      <Real unit="m"/>
    </SimpleType>
    <SimpleType name="J">
      <Real unit="J"/>
    </SimpleType>
    <SimpleType name="rad">
      <Real unit="rad"/>
    </SimpleType>
    <SimpleType name="TendonModel" description="How the tendon length is obtained">
      <Enumeration>
        <Item name="elastic" value="1" description="Elastic tendon: LM follows the evolution law (3.38)"/>
        <Item name="rigid" value="2" description="Rigid tendon: LT = LTs, dLT/dt = 0 (the classical assumption)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Initialization" description="How the initial muscle length is found">
      <Enumeration>
        <Item name="staticEquilibrium" value="1" description="LM from the static equilibrium of the inputs (dLM/dt = 0)"/>
        <Item name="tendonForce" value="2" description="LM = L - LT(FT) for the given initialTendonForce (the thesis&apos; curl runs)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="RigidTendonLength" description="The length of the rigid tendon (tendonModel = rigid)">
      <Enumeration>
        <Item name="slack" value="1" description="LT = LTs (the classical assumption)"/>
        <Item name="initialLoaded" value="2" description="LT = the tendon length at initialisation, held from then on"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="ClutchLaw" description="The force law of the friction clutch (the evolution law is the same for both)">
      <Enumeration>
        <Item name="linear" value="1" description="FM = kappa (dLM/dt + vmax), thesis (3.26)"/>
        <Item name="cubic" value="2" description="FM = kappa (dLM/dt + vmax)^3, thesis (3.27), kappa_hat = F0/vmax^3"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="ForceVelocityLaw" description="The force-velocity law of the contractile element (docs/force-velocity.md)">
      <Enumeration>
        <Item name="thesis" value="1" description="The thesis&apos; evolution law (3.38): alpha = k F0, beta = k vmax"/>
        <Item name="eccentricSaturating" value="2" description="alpha = k tau0, lengthening force saturating at eccentricForceMax tau0 (Thelen 2003 Eqs. 6-7), parallel fibreDamping"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="ActivationDynamics" description="Where the activation comes from">
      <Enumeration>
        <Item name="none" value="1" description="The activation input is the activation"/>
        <Item name="firstOrder" value="2" description="First-order activation dynamics from the excitation input (Thelen 2003, Winters 1995)"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Errors: refused calls, illegal values, illegal call sequences"/>
    <Category name="logStatusWarning" description="Warnings: regularised regions entered (slack tendon, compressive net force, rigid-mode pole)"/>
    <Category name="logSolver" description="Verbose: integrator statistics per communication step (steps, rejections, RHS and Jacobian evaluations)"/>
    <Category name="logCalls" description="Verbose: every FMI call with its arguments"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="0.3" tolerance="1e-6" stepSize="0.001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous">
      <Real declaredType="s"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="totalLength" valueReference="1" description="Musculotendon length L = LM + LT at the start of the communication step" causality="input" variability="continuous">
      <Real declaredType="m, nominal 0.1" min="0" max="1e30" start="0.14145"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="totalLengthRate" valueReference="2" description="dL/dt; within a step L(t) = totalLength + totalLengthRate (t - t_k)" causality="input" variability="continuous">
      <Real declaredType="m/s, nominal 0.1" min="-1e30" max="1e30" start="0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="activation" valueReference="3" description="Muscle activation a in [0, 1]" causality="input" variability="continuous">
      <Real declaredType="1" min="0" max="1" start="0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="excitation" valueReference="4" description="Neural excitation u in [0, 1]: drives the activation when activationDynamics = firstOrder (held constant within a step); ignored otherwise" causality="input" variability="continuous">
      <Real declaredType="1" min="0" max="1" start="0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="tendonForce" valueReference="10" description="Tendon force FT (4.6); in rigid mode FT = max(0, FPE + tau)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="N, nominal 100"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="muscleLength" valueReference="11" description="Muscle (fibre) length LM; the first continuous state in Model Exchange" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="m, nominal 0.1"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="tendonLength" valueReference="12" description="Tendon length LT = L - LM" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="m, nominal 0.01"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="muscleActivation" valueReference="13" description="The activation in force: the activation input (activationDynamics = none) or the activation state a (firstOrder), da/dt = (u - a)/tau(a, u)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="1"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="muscleVelocity" valueReference="20" description="dLM/dt (3.38); der(muscleLength) in Model Exchange (rigid tendon: dL/dt)" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="m/s" derivative="7"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="tendonVelocity" valueReference="21" description="dLT/dt = dL/dt - dLM/dt" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="m/s"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="activeForce" valueReference="22" description="Clutch force FM (3.26)" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="N"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="passiveForce" valueReference="23" description="Parallel elastic force FPE (4.9)" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="N"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="dampingForce" valueReference="24" description="Damper force FD = FT/cos(alpha) - FPE - FM along the fibre (with forceVelocityLaw = eccentricSaturating it includes the parallel fibre damper)" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="N"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="activationState" valueReference="25" description="The activation state a of the activation dynamics (firstOrder); the second continuous state in Model Exchange (unused with activationDynamics = none: its derivative is 0)" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="1"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="activationRate" valueReference="26" description="da/dt = (u - a)/tau(a, u) (Thelen 2003); der(activationState) in Model Exchange; 0 with activationDynamics = none" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="1/s" derivative="15"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="tendonModel" valueReference="100" description="1 = elastic tendon (evolution law), 2 = rigid tendon" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="TendonModel" min="1" max="2" start="1"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="activationDynamics" valueReference="102" description="1 = none (the activation input is used), 2 = firstOrder (activation dynamics from the excitation)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="ActivationDynamics" min="1" max="2" start="1"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="initialization" valueReference="103" description="1 = static equilibrium (dLM/dt = 0), 2 = from initialTendonForce: LM = L - LT(FT)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Initialization" min="1" max="2" start="1"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="rigidTendonLength" valueReference="104" description="Rigid mode: 1 = LT = LTs, 2 = LT = its length at initialisation (loaded)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="RigidTendonLength" min="1" max="2" start="1"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="clutchLaw" valueReference="105" description="1 = linear clutch (3.26), 2 = cubic clutch (3.27); changes activeForce and dampingForce only (docs/clutch-law.md)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="ClutchLaw" min="1" max="2" start="1"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="maxIsometricForce" valueReference="110" description="F0: maximum isometric force (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="N" min="0.001" max="10000000" start="289"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="optimalMuscleLength" valueReference="111" description="LMopt: optimal muscle fibre length (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="m" min="0.0001" max="10" start="0.123"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="tendonSlackLength" valueReference="112" description="LTs: tendon slack length (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="m" min="0.0001" max="10" start="0.01845"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="tendonStrainAtMaxForce" valueReference="113" description="eps0: tendon strain at F0, LT0 = LTs (1 + eps0) (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="1" min="0.0001" max="10" start="0.053"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="tendonShapeFactor" valueReference="114" description="JT: tendon shape factor (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="1" min="0.001" max="10000" start="3"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="maxContractionVelocity" valueReference="115" description="vmax: maximum contraction velocity (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="m/s" min="0.0001" max="1000" start="1.23"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="hillCurvature" valueReference="116" description="k: Hill curvature, alpha = k F0, beta = k vmax (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="1" min="0.001" max="100" start="0.25"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="forceLengthCenter" valueReference="117" description="mu: centre of the Gaussian force-length curve (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="m" min="0.0001" max="10" start="0.123"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="forceLengthWidth" valueReference="118" description="sigma: width of the Gaussian force-length curve (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="m" min="1e-5" max="10" start="0.025125"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="passiveC1" valueReference="119" description="C1: Holzapfel parallel-element energy scale (&gt;= 0), FPE = 2 C1 lambda/LMopt (lambda^2-1) exp(C2 (lambda^2-1)^2)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="J" min="0" max="10000" start="2.01937"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="passiveC2" valueReference="120" description="C2: Holzapfel parallel-element exponent (&gt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="1" min="0" max="10000" start="0.531673"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="activationTimeConstant" valueReference="121" description="tau_act: activation time constant, tau = tau_act (0.5 + 1.5 a) while u &gt; a (Thelen 2003; OpenSim&apos;s default)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="s" min="0.0001" max="10" start="0.01"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="deactivationTimeConstant" valueReference="122" description="tau_deact: deactivation time constant, tau = tau_deact / (0.5 + 1.5 a) while u &lt;= a (Thelen 2003; OpenSim&apos;s default)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="s" min="0.0001" max="10" start="0.04"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="initialTendonForce" valueReference="123" description="FT at initialisation when initialization = tendonForce (&gt;= 0; refused at ExitInitializationMode if the tendon would be longer than totalLength)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="N" min="0" max="10000000" start="0"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="eccentricForceMax" valueReference="124" description="Fecc (forceVelocityLaw = 2): the lengthening force saturates at Fecc tau0 (&gt; 1; Thelen 2003 Flen, Katz 1939)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="1" min="1" max="10" start="1.8"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="eccentricShapeFactor" valueReference="125" description="Se (forceVelocityLaw = 2): ratio of the lengthening to the shortening force slope at dLM/dt = 0 (Thelen 2003: 2)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="1" min="0.01" max="100" start="2"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="fiberDamping" valueReference="126" description="d (forceVelocityLaw = 2): parallel fibre damper d F0/vmax dLM/dt (&gt;= 0; below 0.001 the law uses 0.001 to stay well posed at a = 0; OpenSim Millard2012 fiber_damping)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="1" min="0" max="10" start="0.1"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="pennationAngleAtOptimal" valueReference="127" description="alpha0: pennation angle at LM = LMopt, constant fibre thickness, in [0, pi/2); 0 = the thesis (no pennation)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="rad" min="0" max="1.5707963267948963" start="0"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="forceVelocityLaw" valueReference="106" description="1 = the thesis&apos; law (3.38), 2 = eccentricSaturating: bounded lengthening force, activation-scaled Hill constant, parallel damper (docs/force-velocity.md)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="ForceVelocityLaw" min="1" max="2" start="1"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="pennationAngle" valueReference="14" description="Pennation angle alpha of the fibre, LM sin(alpha) = LMopt sin(pennationAngleAtOptimal) (constant thickness); 0 without pennation" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="rad"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="minimumFiberLength" valueReference="27" description="The shortest fibre length (docs/force-velocity.md, Geometry): max(mu - sigma sqrt(2 ln 20), LMopt sin(alpha0)/sin(acos 0.1), 0.01 LMopt), as OpenSim&apos;s Millard2012 derives it; a shortening fibre comes to rest there" causality="local" variability="fixed" initial="calculated">
      <Real declaredType="m"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="relativeTolerance" valueReference="101" description="Integrator tolerance: local error of LM &lt;= relativeTolerance * (LT0 - LTs) / s, s = JT / (1 - exp(-JT)) the tendon&apos;s slope at F0, i.e. at most relativeTolerance * F0 of tendon force; if not set, the master&apos;s experiment tolerance is used when given" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="1" min="1e-14" max="0.1" start="1e-6"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="6" dependencies="2 3 4 7 15"/>
      <Unknown index="7" dependencies="2 7" dependenciesKind="fixed constant"/>
      <Unknown index="8" dependencies="2 7" dependenciesKind="fixed fixed"/>
      <Unknown index="9" dependencies="4 15" dependenciesKind="fixed fixed"/>
      <Unknown index="41" dependencies="2 7" dependenciesKind="fixed fixed"/>
    </Outputs>
    <Derivatives>
      <Unknown index="10" dependencies="2 3 4 7 15"/>
      <Unknown index="16" dependencies="5 15"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="41"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
