"""Realistic plants: sensing (noise, bias, delay, sample rate), actuation (lag, rate limit,
transport delay, effectiveness) and model error, the same arguments in every env.

:mod:`~airship_gym.realism.arguments` declares them (one factory, rows of each env's
argument table), :mod:`~airship_gym.realism.plant` turns the checked values into the
per-episode draw and the per-episode state arrays, :mod:`~airship_gym.realism.kernels` holds
the compiled sensor and actuator rules every task step calls. Every argument defaults to
zero (off): the default plant is the ideal one, bitwise.
"""
