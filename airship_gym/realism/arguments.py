"""The realistic-plant arguments, declared once for every env (the same names everywhere).

Each env appends :func:`realism_arguments` of its own measured channels, inputs and
uncertain parameters to its argument table. Every argument defaults to zero or None (off).
Delays and periods are in seconds, multiples of the env's plant step ``dt``, so a condition
means the same for a policy acting every plant step and one acting at a longer control
period; none of them is part of a policy's interface (a policy sees only the measured
observation).

The ``*_range`` forms draw a value per episode, from the reset seed, for training:
``sensor_noise_range`` and ``actuator_time_constant_range`` a factor on the declared vector
(``sensor_noise`` and ``sensor_bias`` / ``actuator_time_constant``), the delay ranges a delay
in seconds (rounded down to a plant step), ``model_error_range`` the half-width.
"""

from __future__ import annotations

from airship_gym.arguments import Argument, Interval, Real, Vector

MAX_DELAY = 2.0
"""Upper bound of every delay [s] (and of the sensor period): a delay ring of at most
``2 / dt`` plant steps."""
MAX_MODEL_ERROR = 0.5
"""Upper bound of the relative half-width of the parameter draws."""
MAX_NOISE_FACTOR = 10.0


def realism_arguments(
    channels: tuple[str, ...], inputs: tuple[str, ...], parameters: str,
    channel_unit: str = "channel units", input_unit: str = "input units",
) -> tuple[Argument, ...]:
    """The realistic-plant rows of an env's argument table: ``channels`` the measured
    physical channels (their order is the order of ``sensor_noise``), ``inputs`` the
    actuated inputs (the order of ``actuator_time_constant``), ``parameters`` the text naming
    the parameters ``model_error`` draws."""
    n, m = len(channels), len(inputs)
    ch, inp = ", ".join(channels), ", ".join(inputs)
    return (
        Argument("sensor_noise", Vector(n, Real(0.0, 1e3)), None,
                 f"white-noise std of the measured ({ch})", channel_unit, optional=True),
        Argument("sensor_bias", Vector(n, Real(0.0, 1e3)), None,
                 "std of a constant bias per channel, drawn each reset", channel_unit,
                 optional=True),
        Argument("sensor_noise_range", Interval(0.0, MAX_NOISE_FACTOR), None,
                 "factor on noise and bias drawn U(low, high) each reset", optional=True),
        Argument("sensor_delay", Real(0.0, MAX_DELAY), 0.0,
                 "measurement delay, a multiple of ``dt``", "s"),
        Argument("sensor_delay_range", Interval(0.0, MAX_DELAY), None,
                 "delay drawn U(low, high) each reset", "s", optional=True),
        Argument("sensor_period", Real(0.0, MAX_DELAY, open_low=True), None,
                 "sampling period, a multiple of ``dt`` (None: ``dt``)", "s", optional=True),
        Argument("actuator_time_constant", Vector(m, Real(0.0, 100.0)), None,
                 f"first-order lag of ({inp}) (0: none)", "s", optional=True),
        Argument("actuator_time_constant_range", Interval(0.0, MAX_NOISE_FACTOR), None,
                 "factor on the time constants drawn U(low, high) each reset", optional=True),
        Argument("actuator_rate_limit", Vector(m, Real(0.0, 1e6, open_low=True)), None,
                 "max rate of each input (None: none)", f"{input_unit}/s", optional=True),
        Argument("actuator_delay", Real(0.0, MAX_DELAY), 0.0,
                 "transport delay of the inputs, a multiple of ``dt``", "s"),
        Argument("actuator_delay_range", Interval(0.0, MAX_DELAY), None,
                 "delay drawn U(low, high) each reset", "s", optional=True),
        Argument("model_error", Real(0.0, MAX_MODEL_ERROR), 0.0,
                 f"relative half-width of the draws of {parameters}"),
        Argument("model_error_range", Interval(0.0, MAX_MODEL_ERROR), None,
                 "half-width drawn U(low, high) each reset", optional=True),
    )


REALISM_NAMES = tuple(a.name for a in realism_arguments(("x",), ("u",), "p"))
"""The realistic-plant argument names (the same in every env)."""
