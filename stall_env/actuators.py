"""Control-surface actuators: first-order lag with a rate limit, solved exactly in time.

The actuator obeys ``ds/dt = clip((c - s) / tau, -R, R)`` for a command ``c`` held over the
agent step, time constant ``tau`` [s] and rate limit ``R`` [rad/s]. Its closed-form solution
(a ramp at the rate limit while ``|c - s| > R tau``, then an exponential approach) is
evaluated at any time, so the surface path seen by the integrator does not depend on the
physics step; sampling it at the RK4 stage times keeps the integration fourth order.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


def actuator_position_rad(start_rad: np.ndarray, command_rad: np.ndarray, elapsed_s: float,
                          time_constant_s: float, rate_limit_rad_s: float) -> np.ndarray:
    """Surface position [rad] ``elapsed_s`` after ``start_rad`` under a held command.

    ``time_constant_s`` = 0 gives a pure rate limiter; the arrays broadcast together."""
    error = np.asarray(command_rad, dtype=float) - np.asarray(start_rad, dtype=float)
    size = np.abs(error)
    sign = np.sign(error)
    if time_constant_s <= 0.0:
        return command_rad - sign * np.maximum(size - rate_limit_rad_s * elapsed_s, 0.0)
    knee = rate_limit_rad_s * time_constant_s  # error below which the lag is not rate-limited
    ramp_s = np.maximum(size - knee, 0.0) / rate_limit_rad_s
    ramping = elapsed_s < ramp_s
    ramp_error = size - rate_limit_rad_s * elapsed_s
    lag_error = np.minimum(size, knee) * np.exp(-(elapsed_s - ramp_s) / time_constant_s)
    return command_rad - sign * np.where(ramping, ramp_error, lag_error)


def actuator_path_rad(start_rad: np.ndarray, command_rad: np.ndarray, step_s: float,
                      time_constant_s: float, rate_limit_rad_s: float) -> np.ndarray:
    """Positions at the start, middle and end of a step: shape (..., 3, C) for (..., C);
    the start is ``start_rad`` itself."""
    later = [actuator_position_rad(start_rad, command_rad, t, time_constant_s,
                                   rate_limit_rad_s) for t in (0.5 * step_s, step_s)]
    start = np.broadcast_to(np.asarray(start_rad, dtype=float), later[0].shape)
    return np.stack([start] + later, axis=-2)


@njit(cache=True, error_model="numpy")
def _position_kernel(start, command, elapsed_s, tau, rate):
    error = command - start
    size = abs(error)
    sign = 1.0 if error > 0.0 else (-1.0 if error < 0.0 else 0.0)
    if tau <= 0.0:
        return command - sign * max(size - rate * elapsed_s, 0.0)
    knee = rate * tau
    ramp_s = max(size - knee, 0.0) / rate
    if elapsed_s < ramp_s:
        return command - sign * (size - rate * elapsed_s)
    return command - sign * min(size, knee) * math.exp(-(elapsed_s - ramp_s) / tau)


@njit(cache=True, error_model="numpy")
def actuator_path_kernel(start_rad, command_rad, step_s, time_constant_s, rate_limit_rad_s,
                         out_path):
    """Compiled :func:`actuator_path_rad` for one aircraft: ``start_rad``, ``command_rad``,
    ``time_constant_s``, ``rate_limit_rad_s`` (C,) per control; ``out_path`` (3, C) receives
    the positions at the start, middle and end of the step. The start is ``start_rad``
    itself (the closed form there, command minus the error, can differ from it in the last
    bit), so consecutive steps join exactly."""
    for c in range(start_rad.shape[0]):
        out_path[0, c] = start_rad[c]
        for row in range(1, 3):
            out_path[row, c] = _position_kernel(start_rad[c], command_rad[c], 0.5 * row * step_s,
                                                time_constant_s[c], rate_limit_rad_s[c])
