within ;
package HillMuscle "Hill-type musculotendon unit, elastic tendon with an evolution law for the muscle length (Roser, Linkoping 2019): native twin of the HillMuscle FMU"
  annotation (Documentation(info="<html>
<p>The equations, parameters, regularisations and initialisation of the HillMuscle FMU
(the project's docs/model.md and docs/regularisation.md; how to use this package:
docs/modelica.md). Numbers such as (3.38) are the thesis' equation numbers: A. Roser,
<i>An Analysis of Including the Evolution Law for the Serial Element in the Musculoskeletal
Modelling</i>, Master's thesis, Linkoping University, 2019.</p>
<p>Conventions: lengthening positive, SI units (N, m, m/s, J). The package needs no other
library: its two connectors (<code>Interfaces</code>) have the definitions of
<code>Modelica.Blocks.Interfaces.RealInput</code> / <code>RealOutput</code>, so they connect to
Modelica Standard Library blocks.</p>
<p>Functions are written with assignments and if-statements only (no loops): toolchains that
inline functions symbolically accept them, and every other Modelica tool does too.</p>
</html>"));

  package Interfaces "Signal connectors (the Modelica Standard Library's definitions)"
    connector RealInput = input Real "Real input signal (as Modelica.Blocks.Interfaces.RealInput)";
    connector RealOutput = output Real "Real output signal (as Modelica.Blocks.Interfaces.RealOutput)";
  end Interfaces;

  package Types "Enumerations of the FMU's variable table (same items, same order, values 1, 2)"
    type TendonModel = enumeration(
        elastic "Elastic tendon: LM follows the evolution law (3.38)",
        rigid "Rigid tendon: LT = LTs, dLT/dt = 0 (the classical assumption)")
      "How the tendon length is obtained";
    type ActivationDynamics = enumeration(
        none "The activation input is the activation",
        firstOrder "First-order activation dynamics from the excitation input (Thelen 2003, Winters 1995)")
      "Where the activation comes from";
    type Initialization = enumeration(
        staticEquilibrium "LM from the static equilibrium of the inputs (dLM/dt = 0)",
        tendonForce "LM = L - LT(FT) for the given initialTendonForce")
      "How the initial muscle length is found";
    type ClutchLaw = enumeration(
        linear "FM = kappa (dLM/dt + vmax), thesis (3.26)",
        cubic "FM = kappa (dLM/dt + vmax)^3, thesis (3.27), kappa_hat = F0/vmax^3")
      "The force law of the friction clutch (the evolution law is the same for both)";
  end Types;

  package Functions "The constitutive laws, regularised exactly as crates/hill-physics"
    constant Real lengthLimit = 1e30 "Lengths are clamped to |x| <= lengthLimit [m] (LENGTH_LIMIT)";
    constant Real velocityLimit = 1e30 "Speeds are clamped to |v| <= velocityLimit [m/s] (VELOCITY_LIMIT)";
    constant Real tendonExpCap = 10 "TENDON_EXP_CAP: exponent JT x beyond which (4.6) is continued linearly";
    constant Real passiveExpCap = 10 "PASSIVE_EXP_CAP: exponent C2 (lambda^2 - 1)^2 beyond which (4.9) is continued linearly";
    constant Real passiveLambdaMax = 3 "PASSIVE_LAMBDA_MAX: largest stretch evaluated exactly";
    constant Real compressionFraction = 0.1 "COMPRESSION_FRACTION: d_c = 0.1 alpha in the denominator of (3.38)";
    constant Real rigidPoleFraction = 0.9 "RIGID_POLE_FRACTION: rigid tau exact for v <= 0.9 beta";

    function clampLength "Input clamp |x| <= 1e30 m"
      input Real x;
      output Real y;
    algorithm
      y := noEvent(min(max(x, -lengthLimit), lengthLimit));
    end clampLength;

    function clampVelocity "Input clamp |v| <= 1e30 m/s"
      input Real v;
      output Real y;
    algorithm
      y := noEvent(min(max(v, -velocityLimit), velocityLimit));
    end clampVelocity;

    function clampActivation "Activation clamped to [0, 1]"
      input Real a;
      output Real y;
    algorithm
      y := noEvent(min(max(a, 0.0), 1.0));
    end clampActivation;

    function tendonCapStrain "x_c = max(1, 10/JT): normalised strain beyond which (4.6) is linear"
      input Real JT;
      output Real xc;
    algorithm
      xc := max(1.0, tendonExpCap / JT);
    end tendonCapStrain;

    function tendonForce "FT(LT), (4.5), (4.6); 0 when slack, linear beyond the cap strain x_c"
      input Real LT "Tendon length [m]";
      input Real F0;
      input Real LTs;
      input Real eps0;
      input Real JT;
      output Real FT "Tendon force [N]";
    protected
      Real x "normalised strain (LT - LTs)/(LT0 - LTs), LT0 = LTs (1 + eps0) (4.5)";
      Real xc;
      Real emjt;
      Real ec;
    algorithm
      x := (clampLength(LT) - LTs) * (1 / (LTs * (1 + eps0) - LTs));
      xc := tendonCapStrain(JT);
      emjt := exp(-JT);
      ec := exp(JT * (xc - 1));
      if noEvent(x < 0) then
        FT := 0 "slack: the thesis' law (a tendon cannot push)";
      elseif noEvent(x <= xc) then
        // (4.6) in the overflow-free form (exp(JT (x - 1)) - exp(-JT))/(1 - exp(-JT))
        FT := F0 * ((exp(JT * (x - 1)) - emjt) * (1 / (1 - emjt)));
      else
        // linear continuation with the slope at x_c (C1)
        FT := F0 * ((ec - emjt) * (1 / (1 - emjt)) + JT * ec * (1 / (1 - emjt)) * (x - xc));
      end if;
    end tendonForce;

    function tendonLengthAtForce "The inverse of (4.6) with its continuation: LT = LTs + (LT0 - LTs) x(FT); FT <= 0 gives LTs"
      input Real FT "Tendon force [N]";
      input Real F0;
      input Real LTs;
      input Real eps0;
      input Real JT;
      output Real LT "Tendon length [m]";
    protected
      Real g;
      Real xc;
      Real e;
      Real den;
      Real gc;
    algorithm
      g := max(FT / F0, 0.0);
      xc := tendonCapStrain(JT);
      e := exp(JT * (xc - 1));
      den := 1 - exp(-JT);
      gc := e * (1 - exp(-JT * xc)) / den;
      if noEvent(g <= gc) then
        LT := LTs + (LTs * (1 + eps0) - LTs) * (log(1 + g * (exp(JT) - 1)) / JT);
      else
        LT := LTs + (LTs * (1 + eps0) - LTs) * (xc + (g - gc) / (JT * e / den));
      end if;
    end tendonLengthAtForce;

    function passiveCapStretch "lambda_c = min(3, sqrt(1 + sqrt(10/C2))) (3 for C2 = 0): stretch beyond which (4.9) is linear"
      input Real C2;
      output Real lc;
    algorithm
      if C2 > 0 then
        lc := min(sqrt(1 + sqrt(passiveExpCap / C2)), passiveLambdaMax);
      else
        lc := passiveLambdaMax;
      end if;
    end passiveCapStretch;

    function passiveForce "FPE(LM), (4.7)-(4.9); 0 for lambda < 1, linear beyond lambda_c"
      input Real LM "Muscle length [m]";
      input Real LMopt;
      input Real C1;
      input Real C2;
      output Real FPE "[N]";
    protected
      Real l "stretch lambda = LM/LMopt (4.8)";
      Real lc;
      Real sc;
    algorithm
      l := clampLength(LM) / LMopt;
      lc := passiveCapStretch(C2);
      sc := lc * lc - 1;
      if noEvent(l < 1) then
        FPE := 0;
      elseif noEvent(l <= lc) then
        // (4.9): 2 C1 lambda/LMopt (lambda^2 - 1) exp(C2 (lambda^2 - 1)^2)
        FPE := 2 * C1 / LMopt * l * (l * l - 1) * exp(C2 * (l * l - 1) * (l * l - 1));
      else
        FPE := 2 * C1 / LMopt * lc * sc * exp(C2 * sc * sc)
          + 2 * C1 / LMopt * (3 * lc * lc - 1 + 4 * C2 * lc * lc * sc * sc) * exp(C2 * sc * sc) * (l - lc);
      end if;
    end passiveForce;

    function forceLength "fL(LM) = exp(-(LM - mu)^2/(2 sigma^2)), (3.7)"
      input Real LM;
      input Real mu;
      input Real sigma;
      output Real fL;
    protected
      Real d;
    algorithm
      d := (clampLength(LM) - mu) * (1 / sigma);
      fL := exp(-0.5 * d * d);
    end forceLength;

    function regularisedDenominator "D(d) = d for d >= d_c, d_c^2/(2 d_c - d) below (C1, > 0): the pole of (3.38) at tau = -alpha"
      input Real d "tau + alpha [N]";
      input Real alpha;
      output Real D "[N]";
    protected
      Real dc;
    algorithm
      dc := compressionFraction * alpha;
      D := if noEvent(d >= dc) then d else dc * (dc / (2 * dc - d));
    end regularisedDenominator;

    function rigidTau "Rigid mode: tau = (beta tau0 + alpha v)/(beta - v), exact for v <= 0.9 beta, linear (C1) beyond"
      input Real tau0;
      input Real v;
      input Real alpha;
      input Real beta;
      output Real tau;
    protected
      Real vc;
      Real q;
    algorithm
      vc := rigidPoleFraction * beta;
      q := beta - vc;
      if noEvent(v <= vc) then
        tau := (beta * tau0 + alpha * v) / (beta - v);
      else
        tau := (beta * tau0 + alpha * vc) / q + beta * (alpha + tau0) / (q * q) * (v - vc);
      end if;
    end rigidTau;

    function clutchForce "FM = kappa (v + vmax) for v >= -vmax, else 0 (3.26); kappa = F0/vmax fL a (3.28), (3.29); cubic: (3.27)"
      input Real fL;
      input Real a;
      input Real v "dLM/dt";
      input Real F0;
      input Real vmax;
      input Boolean cubic = false;
      output Real FM;
    protected
      Real r;
    algorithm
      r := (v + vmax) / vmax;
      if noEvent(v >= -vmax) then
        if cubic then
          FM := F0 * fL * clampActivation(a) * r * r * r;
        else
          FM := F0 / vmax * fL * clampActivation(a) * (v + vmax);
        end if;
      else
        FM := 0;
      end if;
    end clutchForce;

    function activationRate "da/dt = (u - a)/tau(a, u): tau_act (0.5 + 1.5 a) if u > a, tau_deact/(0.5 + 1.5 a) otherwise (a clamped in tau)"
      input Real a;
      input Real u;
      input Real tauAct;
      input Real tauDeact;
      output Real dadt;
    protected
      Real g;
    algorithm
      g := 0.5 + 1.5 * clampActivation(a);
      dadt := if noEvent(u > a) then (u - a) / (tauAct * g) else (u - a) * g / tauDeact;
    end activationRate;

    function equilibriumMuscleLength "Static equilibrium LM (dLM/dt = 0 in (3.38)): h(LM) = FT(L - LM) - FPE(LM) - F0 a fL(LM) = 0"
      input Real L "Total length [m]";
      input Real a "Activation";
      input Real F0;
      input Real LMopt;
      input Real LTs;
      input Real eps0;
      input Real JT;
      input Real mu;
      input Real sigma;
      input Real C1;
      input Real C2;
      output Real LM "[m]";
    protected
      Real Lc;
      Real ac;
      Real dLT "LT0 - LTs (4.5)";
      Real xc;
      Real emjt;
      Real ec;
      Real gc;
      Real dgc;
      Real lc;
      Real sc;
      Real dfpec;
      Real l0;
      Real lp0;
      Real F1;
      Real dG0;
      Real g0;
      Real Fp;
      Real g1;
      Real LM1;
      Real l1;
      Real lp1;
      Real d1;
      Real F2;
      Real g2;
    algorithm
      // Solved for the tendon force F, with LT(F) the closed-form inverse of (4.6):
      // phi(F) = F - G(LM) = 0, G = FPE(LM) + F0 a fL(LM), LM = L - LT(F).
      // F1 = G(L - LTs): the force of the muscle with the tendon just taut. F1 = 0
      // (inactive, L - LTs <= LMopt) gives LM = L - LTs exactly, the FMU's convention
      // for the non-unique case. Then a linear predictor Fp (G linearised at L - LTs, the
      // tendon's stretch at F1) and one Newton step from Fp, phi' = 1 + G'/kT. phi is
      // nearly linear (G changes little over the tendon's stretch), so the error is
      // quadratic in that of Fp: below 1e-12 m in LM for 0.5 <= lambda <= 1.4 and any a
      // (docs/modelica.md gives the measured figures). Written as one body, without loops
      // or inner calls: the pure-Python toolchain inlines functions symbolically and
      // accepts neither loops nor the expression a second Newton step would grow to.
      // The FMU (crates/hill-physics/src/equilibrium.rs) scans for the largest root and
      // refines it to 2 ulp; the two can also differ where several roots exist (the
      // descending limb with a compliant tendon).
      Lc := noEvent(min(max(L, -lengthLimit), lengthLimit));
      ac := noEvent(min(max(a, 0.0), 1.0));
      dLT := LTs * (1 + eps0) - LTs;
      xc := max(1.0, tendonExpCap / JT);
      emjt := exp(-JT);
      ec := exp(JT * (xc - 1));
      gc := ec * (1 - exp(-JT * xc)) / (1 - emjt) "FT/F0 at x_c";
      dgc := JT * ec / (1 - emjt) "d(FT/F0)/dx at x_c";
      lc := if C2 > 0 then min(sqrt(1 + sqrt(passiveExpCap / C2)), passiveLambdaMax) else passiveLambdaMax;
      sc := lc * lc - 1;
      dfpec := 2 * C1 / LMopt * (3 * lc * lc - 1 + 4 * C2 * lc * lc * sc * sc) * exp(C2 * sc * sc);
      // F1 = FPE(L - LTs) + F0 a fL(L - LTs), (4.9) written with lambda clamped to [1, lambda_c]
      l0 := (Lc - LTs) / LMopt;
      lp0 := noEvent(min(max(l0, 1.0), lc));
      F1 := 2 * C1 / LMopt * lp0 * (lp0 ^ 2 - 1) * exp(C2 * (lp0 ^ 2 - 1) ^ 2) + dfpec * noEvent(max(l0 - lc, 0.0))
        + F0 * ac * exp(-0.5 * ((Lc - LTs - mu) / sigma) ^ 2);
      // predictor: G(LM) = FPE + F0 a fL linearised at L - LTs, the tendon's stretch
      // linearised at F1: Fp = F1 - G' (LT(F1) - LTs)/(1 + G'/kT(F1))
      dG0 := (if noEvent(l0 < 1) then 0 else 2 * C1 / LMopt * (3 * lp0 ^ 2 - 1 + 4 * C2 * lp0 ^ 2 * (lp0 ^ 2 - 1) ^ 2) * exp(C2 * (lp0 ^ 2 - 1) ^ 2) / LMopt)
        - F0 * ac * (Lc - LTs - mu) / sigma ^ 2 * exp(-0.5 * ((Lc - LTs - mu) / sigma) ^ 2);
      g0 := noEvent(max(F1 / F0, 0.0));
      Fp := F1 - dG0 * dLT * (noEvent(min(log(1 + min(g0, gc) * (exp(JT) - 1)) / JT, xc)) + noEvent(max(g0 - gc, 0.0)) / dgc)
        / (1 + dG0 / (JT * (noEvent(min(F1, F0 * (ec - emjt) / (1 - emjt))) + F0 * emjt / (1 - emjt)) / dLT));
      // LM1 = L - LT(Fp)
      g1 := noEvent(max(Fp / F0, 0.0));
      LM1 := Lc - LTs - dLT * (noEvent(min(log(1 + min(g1, gc) * (exp(JT) - 1)) / JT, xc)) + noEvent(max(g1 - gc, 0.0)) / dgc);
      l1 := LM1 / LMopt;
      lp1 := noEvent(min(max(l1, 1.0), lc));
      d1 := (LM1 - mu) / sigma;
      // the Newton step; kT = JT (F + F0 exp(-JT)/(1 - exp(-JT)))/(LT0 - LTs) in the exponential range
      F2 := Fp - (Fp - 2 * C1 / LMopt * lp1 * (lp1 ^ 2 - 1) * exp(C2 * (lp1 ^ 2 - 1) ^ 2) - dfpec * noEvent(max(l1 - lc, 0.0))
                  - F0 * ac * exp(-0.5 * d1 ^ 2))
        / (1 + ((if noEvent(l1 < 1) then 0 else 2 * C1 / LMopt * (3 * lp1 ^ 2 - 1 + 4 * C2 * lp1 ^ 2 * (lp1 ^ 2 - 1) ^ 2) * exp(C2 * (lp1 ^ 2 - 1) ^ 2) / LMopt)
                - F0 * ac * d1 / sigma * exp(-0.5 * d1 ^ 2))
               / (JT * (noEvent(min(Fp, F0 * (ec - emjt) / (1 - emjt))) + F0 * emjt / (1 - emjt)) / dLT));
      // LM = L - LT(F2), the inverse of (4.6) with its linear continuation
      g2 := noEvent(max(F2 / F0, 0.0));
      LM := Lc - LTs - dLT * (if noEvent(g2 <= gc) then log(1 + g2 * (exp(JT) - 1)) / JT else xc + (g2 - gc) / dgc);
    end equilibriumMuscleLength;
  end Functions;

  model Muscle "Musculotendon unit: the HillMuscle FMU as a Modelica model (same variable names)"
    import HillMuscle.Types;
    import HillMuscle.Functions;

    // ---- parameters (docs/model.md section 2, thesis Table 4.1; FMU start values) ----
    parameter Types.TendonModel tendonModel = Types.TendonModel.elastic "elastic: evolution law (3.38); rigid: LT = LTs";
    parameter Types.ActivationDynamics activationDynamics = Types.ActivationDynamics.none "none: the activation input is a; firstOrder: a from the excitation";
    parameter Types.Initialization initialization = Types.Initialization.staticEquilibrium "staticEquilibrium: dLM/dt = 0 at t = 0; tendonForce: LM = L - LT(initialTendonForce)";
    parameter Types.ClutchLaw clutchLaw = Types.ClutchLaw.linear "linear (3.26) or cubic (3.27); changes activeForce and dampingForce only";
    parameter Real maxIsometricForce(unit = "N", min = 1e-3, max = 1e7) = 289.0 "F0";
    parameter Real optimalMuscleLength(unit = "m", min = 1e-4, max = 10) = 0.123 "LMopt";
    parameter Real tendonSlackLength(unit = "m", min = 1e-4, max = 10) = 0.01845 "LTs";
    parameter Real tendonStrainAtMaxForce(unit = "1", min = 1e-4, max = 10) = 0.053 "eps0: LT0 = LTs (1 + eps0) (4.5)";
    parameter Real tendonShapeFactor(unit = "1", min = 1e-3, max = 1e4) = 3.0 "JT (4.6)";
    parameter Real maxContractionVelocity(unit = "m/s", min = 1e-4, max = 1e3) = 1.23 "vmax";
    parameter Real hillCurvature(unit = "1", min = 1e-3, max = 100) = 0.25 "k: alpha = k F0, beta = k vmax (3.39), (3.40)";
    parameter Real forceLengthCenter(unit = "m", min = 1e-4, max = 10) = 0.123 "mu (3.7)";
    parameter Real forceLengthWidth(unit = "m", min = 1e-5, max = 10) = 0.025125 "sigma (3.7)";
    parameter Real passiveC1(unit = "J", min = 0, max = 1e4) = 2.01937 "C1 (4.7), (4.9)";
    parameter Real passiveC2(unit = "1", min = 0, max = 1e4) = 0.531673 "C2 (4.7), (4.9)";
    parameter Real activationTimeConstant(unit = "s", min = 1e-4, max = 10) = 0.010 "tau_act";
    parameter Real deactivationTimeConstant(unit = "s", min = 1e-4, max = 10) = 0.040 "tau_deact";
    parameter Real initialTendonForce(unit = "N", min = 0, max = 1e7) = 0 "FT at t = 0 with initialization = tendonForce";

    // ---- interface (the FMU's inputs and outputs) ----
    Interfaces.RealInput totalLength(unit = "m") "L = LM + LT";
    Interfaces.RealInput totalLengthRate(unit = "m/s") "dL/dt (tendonVelocity; rigid mode's dLM/dt)";
    Interfaces.RealInput activation(unit = "1") "a in [0, 1] (activationDynamics = none; ignored with firstOrder)";
    Interfaces.RealInput excitation(unit = "1") "u in [0, 1] (activationDynamics = firstOrder; ignored with none)";
    Interfaces.RealOutput tendonForce(unit = "N") "FT (4.6); rigid: max(0, FPE + tau)";
    Interfaces.RealOutput muscleLength(unit = "m") "LM";
    Interfaces.RealOutput tendonLength(unit = "m") "LT = L - LM";
    Interfaces.RealOutput muscleActivation(unit = "1") "The activation in force: the activation input (none) or the state a (firstOrder)";

    // ---- the FMU's locals ----
    Real muscleVelocity(unit = "m/s") "dLM/dt (3.38)";
    Real tendonVelocity(unit = "m/s") "dLT/dt = dL/dt - dLM/dt";
    Real activeForce(unit = "N") "FM (3.26)";
    Real passiveForce(unit = "N") "FPE (4.9)";
    Real dampingForce(unit = "N") "FD = FT - FPE - FM (3.13)";

  protected
    final parameter Real alpha(unit = "N") = hillCurvature * maxIsometricForce "(3.39)";
    final parameter Real beta(unit = "m/s") = hillCurvature * maxContractionVelocity "(3.40)";
    Real LM(unit = "m", start = optimalMuscleLength) "Muscle length: the state (elastic tendon)";
    Real act(unit = "1") "Activation state (firstOrder)";
    Real a(unit = "1") "Activation clamped to [0, 1], as in every law";
    Real L(unit = "m") "totalLength clamped to |L| <= 1e30";
    Real fL(unit = "1") "fL(LM) (3.7)";
    Real tau0(unit = "N") "tau0 = F0 fL a (3.35)";
    Real tau(unit = "N") "tau = FT - FPE (3.34) (elastic); the rigid law's tau";

  initial equation
    if activationDynamics == Types.ActivationDynamics.firstOrder then
      act = excitation "steady state a = u";
    end if;
    if tendonModel == Types.TendonModel.elastic then
      if initialization == Types.Initialization.staticEquilibrium then
        LM = Functions.equilibriumMuscleLength(totalLength, muscleActivation, maxIsometricForce,
          optimalMuscleLength, tendonSlackLength, tendonStrainAtMaxForce, tendonShapeFactor,
          forceLengthCenter, forceLengthWidth, passiveC1, passiveC2) "dLM/dt = 0";
      else
        LM = totalLength - Functions.tendonLengthAtForce(initialTendonForce, maxIsometricForce,
          tendonSlackLength, tendonStrainAtMaxForce, tendonShapeFactor) "LM = L - LT(FT given)";
      end if;
    end if;

  equation
    // ---- activation ----
    if activationDynamics == Types.ActivationDynamics.firstOrder then
      der(act) = Functions.activationRate(act, excitation, activationTimeConstant, deactivationTimeConstant);
      muscleActivation = act;
    else
      act = activation;
      muscleActivation = activation;
    end if;
    a = Functions.clampActivation(muscleActivation);
    L = Functions.clampLength(totalLength);

    // ---- muscle and tendon ----
    fL = Functions.forceLength(muscleLength, forceLengthCenter, forceLengthWidth) "(3.7)";
    tau0 = maxIsometricForce * fL * a "(3.35)";
    passiveForce = Functions.passiveForce(muscleLength, optimalMuscleLength, passiveC1, passiveC2) "(4.9)";
    if tendonModel == Types.TendonModel.elastic then
      muscleLength = Functions.clampLength(LM);
      tendonLength = L - muscleLength;
      tendonForce = Functions.tendonForce(tendonLength, maxIsometricForce, tendonSlackLength,
        tendonStrainAtMaxForce, tendonShapeFactor) "(4.5), (4.6)";
      tau = tendonForce - passiveForce "(3.34)";
      muscleVelocity = beta * (tau - tau0) / Functions.regularisedDenominator(tau + alpha, alpha) "(3.38), regularised";
      der(LM) = muscleVelocity;
      tendonVelocity = Functions.clampVelocity(totalLengthRate) - muscleVelocity;
    else
      LM = L - tendonSlackLength;
      tendonLength = tendonSlackLength "rigid: LT = LTs";
      muscleLength = L - tendonLength;
      muscleVelocity = Functions.clampVelocity(totalLengthRate) "dLM/dt = dL/dt";
      tendonVelocity = 0;
      tau = Functions.rigidTau(tau0, muscleVelocity, alpha, beta) "(3.38) solved for tau";
      tendonForce = noEvent(max(0, passiveForce + tau)) "the tendon cannot push";
    end if;
    activeForce = Functions.clutchForce(fL, a, muscleVelocity, maxIsometricForce, maxContractionVelocity,
      clutchLaw == Types.ClutchLaw.cubic) "(3.26) or (3.27)";
    dampingForce = tendonForce - passiveForce - activeForce "(3.13)";
    annotation (Documentation(info="<html>
<p>Inputs <code>totalLength</code>, <code>totalLengthRate</code>, <code>activation</code>,
<code>excitation</code>; outputs <code>tendonForce</code>, <code>muscleLength</code>,
<code>tendonLength</code>, <code>muscleActivation</code>; parameters and locals named as in the
FMU (docs/model.md section 3). All four inputs must be connected (or bound); the one a mode
ignores can be 0. The elastic tendon has the state LM, firstOrder activation dynamics the
state a. LM starts at the static equilibrium of the inputs at the start time (the FMU's
ExitInitializationMode), or at L - LT(initialTendonForce).</p>
</html>"));
  end Muscle;

  package Examples "Runnable experiments (docs/model.md section 4)"
    constant Real pi = 3.14159265358979323846;
    model Twitch "Isometric twitch (thesis 4.3.1, Fig. 5.1): L = LMopt + LTs with LTs = 0.5 LMopt, a = 1 from 0.1 s to 0.13 s"
      parameter Real tOn(unit = "s") = 0.1;
      parameter Real tOff(unit = "s") = 0.13;
      parameter HillMuscle.Types.TendonModel tendonModel = HillMuscle.Types.TendonModel.elastic;
      HillMuscle.Muscle muscle(tendonSlackLength = 0.0615, tendonModel = tendonModel);
    equation
      muscle.totalLength = muscle.optimalMuscleLength + muscle.tendonSlackLength;
      muscle.totalLengthRate = 0;
      muscle.activation = if time >= tOn and time < tOff then 1 else 0;
      muscle.excitation = 0;
      annotation (experiment(StopTime = 0.3, Tolerance = 1e-8));
    end Twitch;

    model SinusoidalStretch "L = LMopt + LTs + 0.05 LMopt sin(2 pi t), activation constant (the sine cases of tests/python)"
      parameter Real amplitude(unit = "m") = 0.05 * muscle.optimalMuscleLength;
      parameter Real frequency(unit = "Hz") = 1;
      parameter Real a(unit = "1") = 0.5 "activation";
      HillMuscle.Muscle muscle;
    equation
      muscle.totalLength = muscle.optimalMuscleLength + muscle.tendonSlackLength + amplitude * sin(2 * pi * frequency * time);
      muscle.totalLengthRate = amplitude * 2 * pi * frequency * cos(2 * pi * frequency * time);
      muscle.activation = a;
      muscle.excitation = 0;
      annotation (experiment(StopTime = 1, Tolerance = 1e-8));
    end SinusoidalStretch;

    model ExcitationTwitch "The twitch driven through first-order activation dynamics: excitation u = 1 from 0.1 s to 0.13 s"
      parameter Real tOn(unit = "s") = 0.1;
      parameter Real tOff(unit = "s") = 0.13;
      HillMuscle.Muscle muscle(tendonSlackLength = 0.0615,
        activationDynamics = HillMuscle.Types.ActivationDynamics.firstOrder);
    equation
      muscle.totalLength = muscle.optimalMuscleLength + muscle.tendonSlackLength;
      muscle.totalLengthRate = 0;
      muscle.activation = 0;
      muscle.excitation = if time >= tOn and time < tOff then 1 else 0;
      annotation (experiment(StopTime = 0.3, Tolerance = 1e-8));
    end ExcitationTwitch;
  end Examples;
end HillMuscle;
