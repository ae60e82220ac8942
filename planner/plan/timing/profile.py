"""The velocity profile of every knot interval: minimum jerk, at rest at both knots.

On an interval of duration T every moving body follows its straight line (`planner.plan.motion`) at the path
parameter ``s(t) = sigma(t / T)`` with the quintic ``sigma(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5``: the
rest-to-rest motion of least integrated squared jerk (Flash & Hogan 1985). Its velocity and
acceleration vanish at both ends, so consecutive intervals join with zero velocity and zero
acceleration whatever their durations, and the robot stops at every knot (the paths turn there).

    sigma'(tau)  = 30 tau^2 (1 - tau)^2                 peak 15/8 at tau = 1/2
    sigma''(tau) = 60 tau (1 - tau) (1 - 2 tau)         peaks +-10/sqrt(3) at tau = (3 -+ sqrt(3)) / 6
"""

import math

import numpy as np

PROFILE = "minimum-jerk quintic per knot interval, at rest at every knot"
PEAK_SPEED = 15.0 / 8.0                   # max sigma'
PEAK_ACCELERATION = 10.0 / math.sqrt(3)   # max |sigma''|


def position(tau):
    """sigma(tau), the path parameter in [0, 1] at the normalised time tau in [0, 1]."""
    tau = np.asarray(tau, dtype=float)
    return tau ** 3 * (10.0 - 15.0 * tau + 6.0 * tau ** 2)


def speed(tau):
    """sigma'(tau): the path speed per 1 / T."""
    tau = np.asarray(tau, dtype=float)
    return 30.0 * tau ** 2 * (1.0 - tau) ** 2


def acceleration(tau):
    """sigma''(tau): the path acceleration per 1 / T^2."""
    tau = np.asarray(tau, dtype=float)
    return 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau)
