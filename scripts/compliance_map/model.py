"""The few HillMuscle laws the sweep needs outside the FMU (docs/model.md section 1), to
place each movement so that the elastic muscle starts at a chosen fibre length."""
import math

# The brachialis defaults (docs/model.md section 2); the sweep varies LTs and eps0 only.
F0 = 289.0
LMOPT = 0.123
JT = 3.0
VMAX = 1.23
K = 0.25
SIGMA = 0.025125
C1 = 2.01937
C2 = 0.531673
BETA = K * VMAX


def f_length(lm):
    return math.exp(-((lm - LMOPT) ** 2) / (2 * SIGMA**2))


def f_passive(lm):
    lam = lm / LMOPT
    if lam < 1:
        return 0.0
    return 2 * C1 * lam / LMOPT * (lam**2 - 1) * math.exp(C2 * (lam**2 - 1) ** 2)


def tendon_length(ft, lts, eps0):
    """LT carrying ft (4.6 inverted): LTs + (LT0 - LTs) ln(1 + ft/F0 (e^JT - 1)) / JT."""
    return lts + lts * eps0 * math.log1p(ft / F0 * math.expm1(JT)) / JT


def start_length(lm, a, lts, eps0):
    """Total length at which the muscle is in static equilibrium (dLM/dt = 0) at fibre
    length lm and activation a: FT = F0 fL(lm) a + FPE(lm), L = lm + LT(FT)."""
    ft = F0 * f_length(lm) * a + f_passive(lm)
    return lm + tendon_length(ft, lts, eps0)


def min_jerk(t, T):
    """Minimum-jerk profile s(t) in [0, 1] and its rate, over duration T."""
    x = min(max(t / T, 0.0), 1.0)
    s = 10 * x**3 - 15 * x**4 + 6 * x**5
    ds = (30 * x**2 - 60 * x**3 + 30 * x**4) / T
    return s, ds
