"""Control laws written in Python, for scole.run_controller.

UdcController is uniform damping control (Sec. VI, Eq. 60-64), the law of controllers/laws.cpp
(UdcController) and controllers/control_laws.cpp (udc_uniform_gains, udc_decentralized,
udc_centralized) with the same floating-point operations in the same order, so that the
decentralized law (Eq. 64) gives the C++ law's commands bit for bit. The centralized law
(Eq. 60) multiplies by the mass block with numpy's matrix product, whose summation order need
not be Eigen's: it is tested for closeness only (on fig6_roll30_udc10's 10 x 10 block the
difference measured was 0, which nothing guarantees).

Settings (the scenario's controller table): alpha_per_s (< 0), or R through Eq. 63 (default
0.01); decentralized = 1 (default) for Eq. 64, 0 for Eq. 60.
"""
import math

import numpy as np


def _collocated_channels(design):
    """For each actuator, its {displacement, velocity, acceleration} sensor channels (the last
    of each kind at the actuator's DOF, as collocated_channels in controllers/laws.cpp)."""
    out = []
    for a in design["actuators"]:
        ch = [-1, -1, -1]
        for i, s in enumerate(design["sensors"]):
            if s["dof"] == a["dof"] and 0 <= s["kind"] < 3:
                ch[s["kind"]] = i
        if min(ch) < 0:
            raise ValueError("uniform damping control needs displacement, velocity and "
                             "acceleration sensors collocated with actuator '%s' "
                             "(sensors.set = \"collocated\")" % a["name"])
        out.append(ch)
    return np.array(out, dtype=np.intp).reshape(-1, 3)


def udc_alpha(design, numbers, key="controller"):
    """The decay rate alpha < 0: alpha_per_s, or Eq. 63 inverted from R (udc_alpha, laws.cpp)."""
    if "alpha_per_s" in numbers:
        alpha = float(numbers["alpha_per_s"])
        if not alpha < 0:
            raise ValueError("'%s.alpha_per_s' must be negative (decay)" % key)
        return alpha
    R = float(numbers.get("R", 0.01))
    if not R > 0:
        raise ValueError("'%s.R' must be positive" % key)
    a, b = design["act_a_per_s"], design["act_b"]
    return -abs(b) / (abs(a) * math.sqrt(2 * R))


def udc_gains(alpha, a, b):
    """Eq. 62 with gamma = a (udc_uniform_gains, control_laws.cpp): g1, g2, g3."""
    if not alpha < 0 or not a < 0 or b == 0:
        raise ValueError("udc gains: alpha and a must be negative, b nonzero")
    g1 = -a * alpha * alpha / b
    g2 = (2.0 * a * alpha + alpha * alpha) / b
    g3 = -2.0 * alpha / b
    return g1, g2, g3


class UdcController:
    """Uniform damping control, F = -m (g1 x + g2 x' + g3 x'') per collocated actuator (Eq. 64;
    centralized: -M (...), Eq. 60)."""

    def __init__(self, design, settings):
        numbers = dict(settings.get("numbers", {}))
        key = settings.get("key", "controller")
        for k in numbers:
            if k not in ("alpha_per_s", "R", "decentralized"):
                raise ValueError("unknown key '%s.%s' for the Python UDC controller" % (key, k))
        self.decentralized = float(numbers.pop("decentralized", 1)) != 0
        self.alpha = udc_alpha(design, numbers, key)
        self.g1, self.g2, self.g3 = udc_gains(self.alpha, design["act_a_per_s"], design["act_b"])
        self.ch = _collocated_channels(design)
        if self.decentralized:
            self.m = np.array(design["m_actuator"], dtype=float)
            if not np.all(self.m > 0):
                raise ValueError("udc_decentralized: every actuator's mass entry must be positive")
        else:
            self.M = np.array(design["M_actuator"], dtype=float)
        self.name = "python udc%s(alpha=%g)" % ("_decentralized" if self.decentralized else "",
                                               self.alpha)
        self.steps = 0

    def compute(self, k, y):
        x, xd, xdd = y[self.ch[:, 0]], y[self.ch[:, 1]], y[self.ch[:, 2]]
        self.steps += 1
        s = x * self.g1 + xd * self.g2 + xdd * self.g3  # left to right, as the C++ expression
        if self.decentralized:
            return -self.m * s  # Eq. 64: (-m_il) * (...)
        return -(self.M @ s)    # Eq. 60
