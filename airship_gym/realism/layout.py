"""Where the compiled rules find a realistic plant's numbers: one float row of episode
parameters and one float row of episode state per env (the vector envs keep a row per
sub-env), with the offsets below. :mod:`~airship_gym.realism.plant` writes them,
:mod:`~airship_gym.realism.kernels` reads them."""

from __future__ import annotations

from airship_gym.jit import jit

SENSING = 0
"""Parameter row: 1.0 when the sensor chain runs (noise, bias, delay or sample period)."""
ACTUATION = 1
"""1.0 when the actuator chain runs (lag, rate limit, delay or an effectiveness error)."""
SENSOR_DELAY = 2
"""Plant steps."""
SENSOR_PERIOD = 3
"""Plant steps between two samples."""
ACTUATOR_DELAY = 4
"""Plant steps."""
CHANNELS = 5
INPUTS = 6
SENSOR_RING = 7
"""Rows of the true-state ring (the longest delay plus a period)."""
ACTUATOR_RING = 8
"""Rows of the command ring (the longest delay plus one)."""
HEADER = 9


@jit(inline=True)
def parameter_offsets(n: int, m: int) -> tuple[int, int, int, int, int, int, int]:
    """Offsets of the per-channel and per-input blocks of the parameter row: noise std and
    bias (``n`` each), then the lag's step factor ``1 - exp(-dt/tau)``, its mean factor, the
    rate limit per plant step and the effectiveness gain (``m`` each); then the row's size."""
    std = HEADER
    return (std, std + n, std + 2 * n, std + 2 * n + m, std + 2 * n + 2 * m,
            std + 2 * n + 3 * m, std + 2 * n + 4 * m)


@jit(inline=True)
def state_offsets(n: int, m: int, sensor_ring: int, actuator_ring: int
                  ) -> tuple[int, int, int, int, int]:
    """Offsets of the state row after its first entry (the plant step of the sample last
    measured): the actuator outputs (``m``), the measurement (``n``), the command ring
    (``actuator_ring`` x ``m``), the true-state ring (``sensor_ring`` x ``n``); then the
    row's size."""
    output = 1
    measurement = output + m
    commands = measurement + n
    states = commands + actuator_ring * m
    return output, measurement, commands, states, states + sensor_ring * n
