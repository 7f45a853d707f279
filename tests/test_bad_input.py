"""Every env and vector env over its documented argument space and beyond it: every
argument of its table (:mod:`airship_gym.arguments`), a new one fuzzed the day it is
declared.

Property: a configuration is either refused at construction with a ``ValueError`` /
``TypeError`` that names one of the given arguments, or, for any seeds, reset options and
actions, ``reset`` and ``step`` never raise and every observation is finite and inside the
observation space. The default suite draws a bounded number of examples; ``-m slow`` many
more.
"""

from __future__ import annotations

import inspect
import math
import os
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
import pytest
from gymnasium import spaces
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from airship_gym.arguments import (
    Argument,
    ArgumentTable,
    Choice,
    Flag,
    Integer,
    Interval,
    Real,
    Vector,
)
from airship_gym.envs.airship_6dof import Airship6DOFEnv
from airship_gym.envs.airship_6dof_vector import Airship6DOFVectorEnv
from airship_gym.envs.airship_glide import AirshipGlideEnv
from airship_gym.envs.airship_glide_vector import AirshipGlideVectorEnv
from airship_gym.envs.pvtol_track import PVTOLTrackEnv
from airship_gym.envs.pvtol_track_vector import PVTOLTrackVectorEnv

EXAMPLES = int(os.environ.get("AIRSHIP_GYM_BAD_INPUT_EXAMPLES", "40"))
SETTINGS = settings(max_examples=EXAMPLES, deadline=None, derandomize=True,
                    suppress_health_check=list(HealthCheck))
SLOW_SETTINGS = settings(max_examples=20 * EXAMPLES, deadline=None,
                         suppress_health_check=list(HealthCheck))

NONSENSE = st.sampled_from([True, "0.5", "abc", None, b"1", [1.0], {"a": 1}, math.nan,
                            math.inf, -math.inf, 1e300, -1e300, 10**400, 0, -1])


class Field(NamedTuple):
    """An argument's documented values and values beyond them."""

    valid: st.SearchStrategy[Any]
    beyond: st.SearchStrategy[Any]


def real(low: float, high: float) -> Field:
    return Field(st.floats(low, high), st.one_of(st.floats(), NONSENSE))


def vector(n: int, low: float, high: float) -> Field:
    return Field(st.lists(st.floats(low, high), min_size=n, max_size=n),
                 st.one_of(st.lists(st.one_of(st.floats(), NONSENSE), max_size=n + 1),
                           st.text(max_size=n), NONSENSE))


def interval(low: float, high: float) -> Field:
    ordered = st.lists(st.floats(low, high), min_size=2, max_size=2, unique=True).map(sorted)
    return Field(ordered, vector(2, -1e300, 1e300).beyond)


def integer(low: int, high: int) -> Field:
    return Field(st.integers(low, high),
                 st.one_of(st.integers(), st.floats(low, high), NONSENSE))


def choice(*values: Any) -> Field:
    return Field(st.sampled_from(values), NONSENSE)


def field_of(argument: Argument) -> Field:
    """The fuzzed values of a table's argument: inside its rule (moderate magnitudes), and
    beyond it (any float, nonsense)."""
    rule = argument.rule
    if isinstance(rule, Real):
        low, high = max(rule.low, -1e3), min(rule.high, 1e3)
        valid = st.floats(low, high, exclude_min=rule.open_low and low == rule.low,
                          exclude_max=rule.open_high and high == rule.high)
        field = Field(valid, st.one_of(st.floats(), NONSENSE))
    elif isinstance(rule, Integer):
        field = integer(rule.low, min(rule.high, rule.low + 4))
    elif isinstance(rule, Flag):
        field = choice(True, False)
    elif isinstance(rule, Choice):
        field = choice(*rule.choices)
    elif isinstance(rule, Vector):
        lo, hi = rule.lengths
        element = field_of(Argument("element", rule.element, 0.0, ""))
        field = Field(st.lists(element.valid, min_size=lo, max_size=min(hi, lo + 3)),
                      vector(lo, -1e300, 1e300).beyond)
    elif isinstance(rule, Interval):
        low, high = max(rule.low, -1e3), min(rule.high, 1e3)
        field = interval(low, high)
    else:
        field = Field(st.just(argument.default), NONSENSE)
    if argument.optional:
        return Field(st.one_of(st.none(), field.valid), field.beyond)
    return field


def table_fields(table: ArgumentTable, focus: dict[str, Field]) -> dict[str, Field]:
    """Every argument of ``table``: its :func:`field_of`, or its ``focus`` values where the
    rule's whole range would mostly build refused configurations (a ``dt`` that does not
    divide the episode, a path without trims)."""
    return {a.name: focus.get(a.name) or field_of(a) for a in table}


def kwargs_of(fields: dict[str, Field], beyond: bool) -> st.SearchStrategy[dict]:
    """A few of ``fields`` at a time (the rest default): documented values, or (``beyond``)
    each given one beyond its documented space half of the time."""
    return st.fixed_dictionaries({}, optional={
        name: st.one_of(f.valid, f.beyond) if beyond else f.valid for name, f in fields.items()
    })


PVTOL_FIELDS = table_fields(PVTOLTrackEnv.ARGUMENTS, {
    "epsilon": real(0.05, 2.0), "reference": choice("circle", "maneuver"),
    "radius": real(0.1, 5.0), "omega": real(0.01, 5.0), "switch_time": real(0.0, 1.0),
    "radius2": real(0.1, 5.0), "omega2": real(0.01, 5.0),
    "continuous_phase": choice(True, False),
    "initial_state": vector(6, -2.0, 2.0), "initial_state_noise": vector(6, 0.0, 1.0),
    "dt": Field(st.sampled_from([0.01, 0.02, 0.05]), real(0, 1).beyond),
    "substeps": integer(1, 4),
    "episode_duration": Field(st.sampled_from([0.1, 0.2, 0.5]), real(0, 1).beyond),
    "u1_bounds": interval(-5.0, 5.0), "u2_bounds": interval(-20.0, 20.0),
    "disturbance_constant": vector(2, -1.0, 1.0), "gust_intensity": real(0.0, 2.0),
    "gust_time_constant": real(0.01, 10.0), "max_position_error": real(0.5, 20.0),
    "max_abs_phi": real(0.1, 3.2), "epsilon_range": interval(0.05, 2.0),
    "bounds_scale_range": interval(0.05, 1.0),
})
AIRSHIP_FIELDS = {
    "path": Field(st.lists(st.sampled_from([-40.0, -20.0, 15.0, 30.0]), min_size=1,
                           max_size=3), vector(2, -90.0, 90.0).beyond),
    "airspeed": real(0.5, 3.0), "segment_duration": real(10.0, 30.0),
    "transition_time": real(0.5, 10.0), "wind_speed": real(0.0, 1.5),
    "wind_angle_deg": real(-180.0, 180.0), "gust_intensity": real(0.0, 3.0),
    "gust_length_scale": real(1.0, 200.0), "gust_kind": choice("dryden", "one-minus-cosine"),
    "dt": real(0.05, 0.5), "substeps": integer(1, 4),
    "max_ballast_acceleration": real(0.1, 50.0), "max_balloonet_acceleration": real(1.0, 500.0),
    "ballast_travel": real(3.0, 6.0), "ballast_vertical_travel": real(0.1, 2.0),
    "balloonet_mass_range": Field(st.tuples(st.floats(0.0, 20.0), st.floats(160.0, 300.0)),
                                  interval(0, 1).beyond), "max_abs_theta_deg": real(5.0, 90.0),
}
GLIDE_FIELDS = table_fields(AirshipGlideEnv.ARGUMENTS, {
    **AIRSHIP_FIELDS, "action_mode": choice("acceleration", "force"),
    "max_ballast_force": real(10.0, 5000.0), "max_balloonet_rate": real(1.0, 200.0),
    "episode_duration": Field(st.one_of(st.none(), st.floats(0.25, 100.0)),
                              real(0, 1).beyond),
})
SIXDOF_FIELDS = table_fields(Airship6DOFEnv.ARGUMENTS, {
    **AIRSHIP_FIELDS,
    "headings_deg": Field(st.just([0.0, 30.0, 60.0, 90.0]), vector(2, -180.0, 180.0).beyond),
    "wind_heading_deg": real(-180.0, 180.0), "ballast_axes": choice(2, 3),
    "thrust": choice(True, False), "max_elevator_deg": real(1.0, 45.0),
    "max_rudder_deg": real(1.0, 45.0), "max_thrust": real(1.0, 200.0),
    "ballast_lateral_travel": real(0.1, 2.0), "max_abs_roll_deg": real(5.0, 90.0),
})
VECTOR_FIELDS = {
    "num_envs": integer(1, 3), "autoreset_mode": choice("next_step", "same_step", "disabled"),
    "domain_randomization_seed": integer(0, 10),
}
ACTIONS = st.lists(st.floats(-3.0, 3.0), min_size=8, max_size=8)
SEEDS = st.integers(0, 2**32 - 1)


def argument_names(factory: Callable[..., Any]) -> set[str]:
    """The keyword arguments of an env (a vector env's and its single env's)."""
    names = set(inspect.signature(factory).parameters)
    single = getattr(factory, "single_env_class", None)
    return names | (argument_names(single) if single else set())


def construct(factory: Callable[..., Any], kwargs: dict[str, Any]) -> Any:
    """The env, or None when refused with an error naming one of its arguments."""
    try:
        return factory(**kwargs)
    except (ValueError, TypeError) as exc:
        message = str(exc)
        assert any(name in message for name in argument_names(factory)), (kwargs, message)
        return None


def assert_in_space(space: spaces.Box, obs: np.ndarray) -> None:
    assert np.all(np.isfinite(obs)), obs
    assert space.contains(obs), (obs, space)


def reset_with(env: Any, seed: int, options: dict | None) -> tuple[np.ndarray, bool]:
    """``reset`` with ``options`` (refused options must name themselves, then a plain
    reset): the observation and whether the options were taken."""
    try:
        return env.reset(seed=seed, options=options)[0], True
    except ValueError as exc:
        assert options and any(k in str(exc) for k in options), (options, exc)
        return env.reset(seed=seed)[0], False


def run_single(env: Any, seed: int, options: dict | None, actions: list[float]) -> bool:
    """Reset, then a few steps, all in space; whether the options were taken."""
    obs, taken = reset_with(env, seed, options)
    assert_in_space(env.observation_space, obs)
    k = env.action_space.shape[0]
    for i in range(4):
        action = np.resize(np.array(actions, dtype=np.float32), k) * (i % 2 * 2 - 1)
        obs, reward, terminated, truncated, _ = env.step(action)
        assert_in_space(env.observation_space, obs)
        assert math.isfinite(reward)
        if terminated or truncated:
            env.reset(seed=seed + 1)
    return taken


def run_vector(envs: Any, seed: int, options: dict | None, actions: list[float]) -> bool:
    obs, taken = reset_with(envs, seed, options)
    assert_in_space(envs.observation_space, obs)
    shape = envs.action_space.shape
    for i in range(4):
        a = np.resize(np.array(actions, dtype=np.float32), shape) * (i % 2 * 2 - 1)
        done = np.zeros(shape[0], bool)
        if envs.autoreset_mode.value == "Disabled" and i:
            envs.reset()
        obs, reward, terminated, truncated, _ = envs.step(a)
        done |= terminated | truncated
        assert_in_space(envs.observation_space, obs)
        assert np.all(np.isfinite(reward))
    return taken


def state_options(key: str, start: list[float]) -> st.SearchStrategy[dict | None]:
    """None, a start state (near the env's own ``start``, or anywhere in or beyond the
    bound), an unknown key, or nonsense."""
    dim = len(start)
    near = st.lists(st.floats(-0.01, 0.01), min_size=dim, max_size=dim).map(
        lambda d: [s + e for s, e in zip(start, d, strict=True)])
    return st.one_of(  # the env's own start first: hypothesis draws its first choice most
        st.fixed_dictionaries({key: near}),
        st.none(),
        st.fixed_dictionaries({key: st.lists(st.floats(-2.0, 2.0), min_size=dim,
                                             max_size=dim)}),
        st.fixed_dictionaries({key: vector(dim, -1e7, 1e7).valid}),
        st.fixed_dictionaries({key: vector(dim, -1e7, 1e7).beyond}),
        st.just({"bogus": 1}),
    )


CASES = {
    "pvtol": (PVTOLTrackEnv, PVTOL_FIELDS, "initial_state"),
    "glide": (AirshipGlideEnv, GLIDE_FIELDS, "state"),
    "sixdof": (Airship6DOFEnv, SIXDOF_FIELDS, "state"),
}
VECTOR_CASES = {
    "pvtol": (PVTOLTrackVectorEnv, PVTOL_FIELDS, "initial_state"),
    "glide": (AirshipGlideVectorEnv, GLIDE_FIELDS, "state"),
    "sixdof": (Airship6DOFVectorEnv, SIXDOF_FIELDS, "state"),
}


def start_state(env: Any, seed: int) -> list[float]:
    """The env's own start state (of its length: the glide's depends on its action mode;
    a vector env's first sub-env's)."""
    state = np.asarray(env.reset(seed=seed)[1]["state"], dtype=float)
    return state.reshape(-1, state.shape[-1])[0].tolist()


def property_of(factory: Callable[..., Any], fields: dict[str, Field], key: str,
                run: Callable[..., bool], beyond: bool,
                settings_: settings) -> Callable[[], None]:
    """The property over ``fields``, with start states of the constructed env's length:
    run, then checked to have taken a start state at least once (else its branch never
    ran)."""
    taken: list[bool] = []

    @settings_
    @given(kwargs=kwargs_of(fields, beyond), seed=SEEDS, data=st.data(), actions=ACTIONS)
    def check(kwargs: dict, seed: int, data: st.DataObject, actions: list[float]) -> None:
        env = construct(factory, kwargs)
        if env is not None:
            options = data.draw(state_options(key, start_state(env, seed)))
            taken.append(run(env, seed, options, actions) and bool(options)
                         and key in options)

    def run_and_count() -> None:
        check()
        assert any(taken), "no start state was accepted: the valid-start branch never ran"

    return run_and_count


def single_property(case: str, beyond: bool, settings_: settings) -> Callable[[], None]:
    factory, fields, key = CASES[case]
    return property_of(factory, fields, key, run_single, beyond, settings_)


def vector_property(case: str, beyond: bool, settings_: settings) -> Callable[[], None]:
    factory, fields, key = VECTOR_CASES[case]
    fields = {k: v for k, v in fields.items()  # single-env options
              if k not in ("epsilon_range", "bounds_scale_range")}
    return property_of(factory, {**fields, **VECTOR_FIELDS}, key, run_vector, beyond,
                       settings_)


@pytest.mark.parametrize("beyond", [False, True], ids=["documented", "beyond"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_single_env_refuses_or_stays_in_space(case: str, beyond: bool) -> None:
    single_property(case, beyond, SETTINGS)()


@pytest.mark.parametrize("beyond", [False, True], ids=["documented", "beyond"])
@pytest.mark.parametrize("case", sorted(VECTOR_CASES))
def test_vector_env_refuses_or_stays_in_space(case: str, beyond: bool) -> None:
    vector_property(case, beyond, SETTINGS)()


@pytest.mark.slow
@pytest.mark.parametrize("beyond", [False, True], ids=["documented", "beyond"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_single_env_refuses_or_stays_in_space_many(case: str, beyond: bool) -> None:
    single_property(case, beyond, SLOW_SETTINGS)()


@pytest.mark.slow
@pytest.mark.parametrize("beyond", [False, True], ids=["documented", "beyond"])
@pytest.mark.parametrize("case", sorted(VECTOR_CASES))
def test_vector_env_refuses_or_stays_in_space_many(case: str, beyond: bool) -> None:
    vector_property(case, beyond, SLOW_SETTINGS)()
