"""The compiled rules of a realistic plant (every task step calls them; rows as
:mod:`~airship_gym.realism.layout`).

Actuation (:func:`actuate`, once per plant step ``j``): the command enters a ring, the one
of ``actuator_delay`` steps ago leaves it, and the output ``u`` follows it through the
first-order lag ``tau u' = u_c - u`` with the rate limit ``|u'| <= r``, integrated exactly
over the plant step (``u <- u + clip((1 - exp(-dt/tau)) (u_c - u), -r dt, r dt)``); the
dynamics receive the output's mean over the step (exact for the exponential, the mid-point
of a rate-limited ramp) times the effectiveness gain. Sensing (:func:`record_state` after
each plant step, :func:`measure` at an observation): the sample of plant step
``t_s = period * floor((j - delay) / period)`` (not before the episode start) of the true
state, plus the episode's bias and white noise drawn once per sample.
"""

from __future__ import annotations

import numpy as np

from airship_gym.elementwise import clip
from airship_gym.jit import jit
from airship_gym.realism import layout as L


@jit(inline=True)
def plant_row(rows: np.ndarray, i: int) -> np.ndarray:
    """Row ``i`` of a vector env's realistic-plant rows, or their only row: the ideal plant
    keeps one row that every sub-env shares (one cache line for all of them, where a row
    per sub-env cost a load from memory per row and step)."""
    return rows[i] if rows.shape[0] > 1 else rows[0]


@jit(inline=True)
def actuating(rp: np.ndarray) -> bool:
    return rp[L.ACTUATION] != 0.0


@jit(inline=True)
def sensing(rp: np.ndarray) -> bool:
    return rp[L.SENSING] != 0.0


@jit(inline=True)
def row_offsets(rp: np.ndarray) -> tuple[int, int, int, int, int]:
    """:func:`~airship_gym.realism.layout.state_offsets` of the plant of row ``rp``."""
    return L.state_offsets(int(rp[L.CHANNELS]), int(rp[L.INPUTS]), int(rp[L.SENSOR_RING]),
                           int(rp[L.ACTUATOR_RING]))


@jit(inline=True)
def actuate(rp: np.ndarray, rs: np.ndarray, j: int, i: int, command: float) -> float:
    """Input ``i``'s command at plant step ``j`` through delay, rate limit, lag and gain: the
    value the dynamics receive over the step. Call for every input, in order, once a step."""
    m = int(rp[L.INPUTS])
    ring = int(rp[L.ACTUATOR_RING])
    _, _, alpha, mean, max_step, gain, _ = L.parameter_offsets(int(rp[L.CHANNELS]), m)
    output, _, commands, _, _ = row_offsets(rp)
    rs[commands + (j % ring) * m + i] = command
    target = rs[commands + ((j - int(rp[L.ACTUATOR_DELAY])) % ring) * m + i]
    u = rs[output + i]
    free = rp[alpha + i] * (target - u)
    step = clip(free, -rp[max_step + i], rp[max_step + i])
    if step == free and rp[alpha + i] == 1.0 and rp[mean + i] == 1.0:
        rs[output + i] = target  # no lag, within the rate limit: the command itself, exactly
        return target * rp[gain + i]
    rs[output + i] = u + step
    applied = u + 0.5 * step if step != free else u + rp[mean + i] * free
    return applied * rp[gain + i]


@jit(inline=True)
def record_state(rp: np.ndarray, rs: np.ndarray, j: int, x: tuple[float, ...]) -> None:
    """The true state after plant step ``j`` into the ring."""
    n = int(rp[L.CHANNELS])
    states = row_offsets(rp)[3]
    row = states + (j % int(rp[L.SENSOR_RING])) * n
    for c in range(n):
        rs[row + c] = x[c]


@jit(inline=True)
def measure(rp: np.ndarray, rs: np.ndarray, j: int, base: int, z: np.ndarray) -> int:
    """Refresh the measurement at plant step ``j`` (the episode started at ``base``): a new
    sample takes the ring's true state of its plant step plus bias and noise ``std * z``
    (``z`` standard normals, one per channel; empty: no noise). Returns the measurement's
    offset in ``rs``."""
    n = int(rp[L.CHANNELS])
    q = int(rp[L.SENSOR_PERIOD])
    std, bias, _, _, _, _, _ = L.parameter_offsets(n, int(rp[L.INPUTS]))
    _, meas, _, states, _ = row_offsets(rp)
    t = ((j - int(rp[L.SENSOR_DELAY])) // q) * q
    if t < base:
        t = base
    if rs[0] != t:
        rs[0] = t
        row = states + (t % int(rp[L.SENSOR_RING])) * n
        noisy = z.shape[0] > 0
        for c in range(n):
            v = rs[row + c] + rp[bias + c]
            if noisy:
                v += rp[std + c] * z[c]
            rs[meas + c] = v
    return meas
