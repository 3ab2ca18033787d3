within ;
package HillMuscleChecks "The cases of scripts/test.d/80-modelica.sh: HillMuscle.Muscle (modelica/HillMuscle/package.mo, unchanged) driven by the FMU's test schedules"
  // The pure-Python toolchain evaluates initial equations from parameters and states only
  // (an input that is an algebraic variable is not yet known there), and Muscle's initial
  // equation reads totalLength and the activation at t = 0. So each signal the initial
  // equation reads is written here as a parameter or as a state: the sine as an
  // oscillator (der(L) = Ldot, der(Ldot) = -w^2 (L - L0)), the pulses as states held
  // constant (der = 0) and switched by reinit at time events.

  model Twitch "tests/python reference.twitch: L = LMopt + LTs, LTs = 0.5 LMopt, a = 1 for 0.1 <= t < 0.13"
    parameter Integer tendon = 1 "1 = elastic, 2 = rigid";
    parameter Real tOn = 0.1;
    parameter Real tOff = 0.13;
    HillMuscle.Muscle muscle(tendonSlackLength = 0.0615,
      tendonModel = if tendon == 1 then HillMuscle.Types.TendonModel.elastic else HillMuscle.Types.TendonModel.rigid);
    Real pulse "activation, held between the switching events";
  initial equation
    pulse = 0;
  equation
    der(pulse) = 0;
    when time >= tOn then
      reinit(pulse, 1);
    end when;
    when time >= tOff then
      reinit(pulse, 0);
    end when;
    muscle.totalLength = 0.123 + 0.0615;
    muscle.totalLengthRate = 0;
    muscle.activation = pulse;
    muscle.excitation = 0;
  end Twitch;

  model Sine "tests/python reference.sine_foh: L = LMopt + LTs + 0.05 LMopt sin(2 pi t), activation a"
    parameter Real a = 0.5;
    parameter Real L0 = 0.123 + 0.01845;
    parameter Real amplitude = 0.05 * 0.123;
    parameter Real w = 2 * 3.14159265358979323846;
    HillMuscle.Muscle muscle;
    Real L "L0 + amplitude sin(w t), as an oscillator";
    Real Ldot;
  initial equation
    L = L0;
    Ldot = amplitude * w;
  equation
    der(L) = Ldot;
    der(Ldot) = -w * w * (L - L0);
    muscle.totalLength = L;
    muscle.totalLengthRate = Ldot;
    muscle.activation = a;
    muscle.excitation = 0;
  end Sine;

  model ExcitationTwitch "tests/python reference.excitation_twitch: the twitch through activationDynamics = firstOrder"
    parameter Integer tendon = 1 "1 = elastic, 2 = rigid";
    parameter Real tOn = 0.1;
    parameter Real tOff = 0.13;
    HillMuscle.Muscle muscle(tendonSlackLength = 0.0615,
      activationDynamics = HillMuscle.Types.ActivationDynamics.firstOrder,
      tendonModel = if tendon == 1 then HillMuscle.Types.TendonModel.elastic else HillMuscle.Types.TendonModel.rigid);
    Real pulse "excitation, held between the switching events";
  initial equation
    pulse = 0;
  equation
    der(pulse) = 0;
    when time >= tOn then
      reinit(pulse, 1);
    end when;
    when time >= tOff then
      reinit(pulse, 0);
    end when;
    muscle.totalLength = 0.123 + 0.0615;
    muscle.totalLengthRate = 0;
    muscle.activation = 0;
    muscle.excitation = pulse;
  end ExcitationTwitch;
  model TwitchRigid "Twitch with the rigid tendon"
    extends Twitch(tendon = 2);
  end TwitchRigid;

  model SineFull "Sine with a = 1"
    extends Sine(a = 1);
  end SineFull;

  model ExcitationTwitchRigid "ExcitationTwitch with the rigid tendon"
    extends ExcitationTwitch(tendon = 2);
  end ExcitationTwitchRigid;
  model TwitchFromTendonForce "The twitch started from a given tendon force (initialization = tendonForce, 100 N): not at rest"
    parameter Real tOn = 0.1;
    parameter Real tOff = 0.13;
    HillMuscle.Muscle muscle(tendonSlackLength = 0.0615,
      initialization = HillMuscle.Types.Initialization.tendonForce, initialTendonForce = 100);
    Real pulse "activation, held between the switching events";
  initial equation
    pulse = 0;
  equation
    der(pulse) = 0;
    when time >= tOn then
      reinit(pulse, 1);
    end when;
    when time >= tOff then
      reinit(pulse, 0);
    end when;
    muscle.totalLength = 0.123 + 0.0615;
    muscle.totalLengthRate = 0;
    muscle.activation = pulse;
    muscle.excitation = 0;
  end TwitchFromTendonForce;

  model Equilibrium "The initial state alone: L and a constant parameters, swept by twin_run.py"
    parameter Real L0 = 0.123 + 0.01845;
    parameter Real a0 = 0;
    HillMuscle.Muscle muscle;
  equation
    muscle.totalLength = L0;
    muscle.totalLengthRate = 0;
    muscle.activation = a0;
    muscle.excitation = 0;
  end Equilibrium;
end HillMuscleChecks;
