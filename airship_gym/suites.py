"""Fixed-seed evaluation suites: the conditions every policy is compared on.

A suite is an ordered list of named :class:`Condition` s for one env id. A condition fixes
the env kwargs, the seeds (one episode each, ``reset(seed=s)``), the time window of the error
metrics, and ``baseline_kwargs`` -- options given to every analytic baseline *and* to a
residual model's baseline (e.g. ``model_epsilon=0.5``: the controller designed for the
nominal plant while the plant's ε differs). Learned models get no options: they act on what
they observe. Deterministic conditions have one seed (policies are deterministic, so more
seeds would repeat the same episode); randomized ones (gusts, random starts) have ten.

Suites per env: ``full`` (the benchmark), ``demo`` (short episodes, the README's main job),
``smoke`` (seconds, for tests) and ``realistic`` (:func:`realistic_conditions`: the env's
realistic plant of its registry record, split into sensing, timing and model error, and all
of it with gusts; ten seeds each, full episodes). Under ``AIRSHIP_GYM_BUDGET_SCALE`` < 1
(:mod:`airship_gym.budget`) every suite keeps its conditions at the ``smoke`` episode length
with at most two seeds each.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from airship_gym.budget import is_short_run
from airship_gym.registry import ENVS, env_record, load

PVTOL_ID = "airship_gym/PVTOLTrack-v0"
GLIDE_ID = "airship_gym/AirshipGlide-v0"
SIXDOF_ID = "airship_gym/Airship6DOF-v0"


@dataclass(frozen=True)
class Headline:
    """The metric a table ranks by: ``metric`` (per-episode key), ``failure`` (bool key)."""

    metric: str
    failure: str = "failed"
    lower_is_better: bool = True


def headline(env_id: str) -> Headline:
    """The headline metric of ``env_id`` (its registry record; episode return, higher
    better, for ids without one)."""
    record = ENVS.get(env_id)
    metric, lower = record.headline if record else ("episode_return", False)
    return Headline(metric, lower_is_better=lower)


@dataclass(frozen=True)
class Condition:
    """One column of the comparison table."""

    name: str
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    seeds: tuple[int, ...] = (0,)
    baseline_kwargs: dict[str, Any] = field(default_factory=dict)
    window: tuple[float, float] | None = None
    description: str = ""

    def __post_init__(self) -> None:
        if not self.name or any(c.isspace() for c in self.name):
            raise ValueError(f"condition name must be a non-empty word, got {self.name!r}")
        if not self.seeds:
            raise ValueError(f"condition {self.name!r} needs at least one seed")
        if len(set(self.seeds)) != len(self.seeds):
            raise ValueError(f"condition {self.name!r} repeats a seed: {self.seeds}")


RANDOM_SEEDS = tuple(range(10))

PVTOL_RANDOM_START = (0.5, 0.2, 0.5, 0.2, 0.2, 0.1)
"""Half-widths of the uniform initial-state offsets of ``random-start`` (y, y', z, z', φ, φ')."""

PVTOL_ACTUATOR_LIMITS = {"u1_bounds": (0.8, 1.2), "u2_bounds": (-0.4, 0.4)}
"""Tight bounds: the paper's controller needs u1 ∈ [0.95, 1.42], |u2| ≤ 0.56 on the nominal
circle from x(0) (measured); with these both channels saturate in the initial transient and
both iid-lqr and min-norm lose the aircraft (t ≈ 9 s and 5 s, measured)."""

GLIDE_ACTUATOR_LIMITS = {"max_ballast_acceleration": 0.05, "max_balloonet_acceleration": 0.5}
"""Tight bounds (defaults 5 m/s², 50 kg/s²): planned-transition commands up to 0.12 m/s² and
1 kg/s² on the paper's path (measured); with these both baselines saturate and leave the
envelope in the last segment (measured)."""

PVTOL_TRANSIENT = 20.0
"""Error metrics of the PVTOL suites start here [s]: tracking, not the initial transient
from the paper's x(0) (error 0.71 at t = 0); the maneuver's switch (t = 60 s) stays inside."""


def pvtol_suite(duration: float | None, seeds: tuple[int, ...], names: set[str] | None):
    kw = {} if duration is None else {"episode_duration": duration}
    window = (PVTOL_TRANSIENT, duration or 120.0) if (duration or 120.0) > PVTOL_TRANSIENT else None
    conditions = [
        Condition("nominal", {**kw}, window=window,
                  description="paper circle R=1, ω=0.1, ε=0.5, x(0) of the paper"),
        Condition("maneuver", {**kw, "reference": "maneuver"}, window=window,
                  description="Sim 2: switch to R=1.2, ω=0.2 at t=60 s"),
        *[
            Condition(f"eps-{eps}", {**kw, "epsilon": eps}, baseline_kwargs={"model_epsilon": 0.5},
                      window=window,
                      description=f"plant ε={eps}, controllers designed at ε=0.5")
            for eps in (0.3, 0.7, 0.8)
        ],
        Condition("gusts", {**kw, "gust_intensity": 0.1}, seeds=seeds, window=window,
                  description="OU force gusts, std 0.1 g, τ=1 s"),
        Condition("actuator-limits", {**kw, **PVTOL_ACTUATOR_LIMITS}, window=window,
                  description="u1 ∈ [0.8, 1.2], u2 ∈ [-0.4, 0.4]"),
        Condition("random-start", {**kw, "initial_state_noise": PVTOL_RANDOM_START},
                  seeds=seeds, window=window,
                  description="x(0) ± uniform (0.5, 0.2, 0.5, 0.2, 0.2, 0.1)"),
    ]
    return [c for c in conditions if names is None or c.name in names]


def glide_suite(duration: float | None, seeds: tuple[int, ...], names: set[str] | None):
    kw: dict[str, Any] = {} if duration is None else {"segment_duration": duration}
    if duration is not None and duration <= 10.0:  # default transition_time is 10 s
        kw["transition_time"] = duration / 2
    conditions = [
        Condition("nominal", {**kw}, description="paper path 20°, -20°, 30°, -30° at 2 m/s"),
        Condition("wind", {**kw, "wind_speed": 0.5},
                  description="constant 0.5 m/s wind (the paper's Sec 4.1 case)"),
        Condition("gusts", {**kw, "wind_speed": 0.5, "gust_intensity": 0.2}, seeds=seeds,
                  description="0.5 m/s wind with Dryden gusts, σ = 0.2 m/s"),
        Condition("random-path", {**kw, "path": (15.0, -25.0, 25.0, -15.0), "airspeed": 2.5},
                  description="other feasible glide angles and speed"),
        Condition("actuator-limits", {**kw, **GLIDE_ACTUATOR_LIMITS},
                  description="U_y1 ≤ 0.05 m/s², U_b ≤ 0.5 kg/s²"),
    ]
    return [c for c in conditions if names is None or c.name in names]


def sixdof_suite(duration: float | None, seeds: tuple[int, ...], names: set[str] | None):
    """The glide conditions (same kwargs) plus a crosswind across the first segment."""
    conditions = glide_suite(duration, seeds, None)
    kw = dict(conditions[0].env_kwargs)
    conditions.insert(2, Condition(
        "crosswind", {**kw, "wind_speed": 0.5, "wind_angle_deg": 0.0, "wind_heading_deg": 90.0},
        description="horizontal 0.5 m/s wind from port (azimuth 90°)"))
    return [c for c in conditions if names is None or c.name in names]


SENSING_KEYS = ("sensor_noise", "sensor_bias")
TIMING_KEYS = ("sensor_delay", "sensor_period", "actuator_time_constant", "actuator_rate_limit",
               "actuator_delay")
MODEL_KEYS = ("model_error",)


def realistic_conditions(conditions: list[Condition], preset: dict[str, Any],
                         seeds: tuple[int, ...]) -> list[Condition]:
    """The ``realistic`` suite from an env's suite ``conditions`` (its ``nominal`` and
    ``gusts``: episode kwargs, window) and its realistic ``preset``: ``sensor-noise`` (noise
    and bias), ``delay-lag`` (sensor delay and rate, actuator lag, rate limit and delay),
    ``model-error`` and ``combined`` (all of them, with the ``gusts`` condition's gusts),
    each on ``seeds``."""
    by_name = {c.name: c for c in conditions}
    nominal, gusts = by_name["nominal"], by_name["gusts"]

    def part(keys: tuple[str, ...]) -> dict[str, Any]:
        return {k: v for k, v in preset.items() if k in keys}

    def text(kwargs: dict[str, Any]) -> str:
        return ", ".join(f"{k}={v}" for k, v in kwargs.items())

    made = []
    for name, kwargs in (("sensor-noise", part(SENSING_KEYS)), ("delay-lag", part(TIMING_KEYS)),
                         ("model-error", part(MODEL_KEYS)),
                         ("combined", {**preset, **{k: v for k, v in gusts.env_kwargs.items()
                                                   if k not in nominal.env_kwargs}})):
        made.append(Condition(name, {**nominal.env_kwargs, **kwargs}, seeds=seeds,
                              window=nominal.window, description=text(kwargs)))
    return made


def suite(env_id: str, name: str = "full") -> list[Condition]:
    """The conditions of suite ``name`` (``full``, ``demo``, ``smoke``, ``realistic``) for
    ``env_id`` (its registry record's builder, durations and realistic preset)."""
    ids = suite_env_ids()
    if env_id not in ids:
        raise ValueError(f"no evaluation suite for {env_id!r}; suites exist for {sorted(ids)}")
    record = env_record(env_id)
    build = load(record.suite)
    demo_duration, smoke_duration = record.suite_durations
    short = is_short_run()
    if name == "full":
        return build(smoke_duration if short else None, RANDOM_SEEDS[:2] if short else RANDOM_SEEDS,
                     None)
    if name == "demo":
        return build(smoke_duration if short else demo_duration, (0, 1) if short else (0, 1, 2),
                     {"nominal", "eps-0.8", "actuator-limits", "random-start"})
    if name == "smoke":
        return build(smoke_duration, (0, 1), {"nominal", "gusts"})
    if name == "realistic":
        if record.realistic_preset is None:
            raise ValueError(f"{env_id} declares no realistic plant (registry "
                             "realistic_preset) yet")
        seeds = RANDOM_SEEDS[:2] if short else RANDOM_SEEDS
        return realistic_conditions(build(smoke_duration if short else None, seeds,
                                          {"nominal", "gusts"}),
                                    dict(load(record.realistic_preset)), seeds)
    raise ValueError(f"suite must be one of {list(SUITE_NAMES)}, got {name!r}")


TRAINING_SPREAD = 1.5
"""The realistic training distribution reaches this factor beyond the preset's values."""


def realistic_training_kwargs(env_id: str) -> dict[str, Any]:
    """The env kwargs of training for the ``realistic`` suite: the env's realistic preset
    with every part drawn per episode from zero to :data:`TRAINING_SPREAD` times its value
    (``sensor_noise_range``, ``sensor_delay_range``, ``actuator_time_constant_range``,
    ``actuator_delay_range``, ``model_error_range``), so each condition of the suite (one
    part on, the others off, or all of them) lies inside it; the biases and rate limits as
    the preset (a bias std draws its bias per episode)."""
    record = env_record(env_id)
    if record.realistic_preset is None:
        raise ValueError(f"{env_id} declares no realistic plant (registry realistic_preset)")
    preset = dict(load(record.realistic_preset))
    out = {k: v for k, v in preset.items() if k not in ("sensor_delay", "actuator_delay",
                                                       "model_error")}
    if "sensor_noise" in preset:
        out["sensor_noise_range"] = (0.0, TRAINING_SPREAD)
    if "actuator_time_constant" in preset:
        out["actuator_time_constant_range"] = (0.0, TRAINING_SPREAD)
    for key in ("sensor_delay", "actuator_delay", "model_error"):
        if preset.get(key):
            out[f"{key}_range"] = (0.0, TRAINING_SPREAD * preset[key])
    return out


SUITE_NAMES = ("full", "demo", "smoke", "realistic")


def suite_env_ids() -> tuple[str, ...]:
    """Registered env ids with an evaluation suite."""
    return tuple(env_id for env_id, record in ENVS.items() if record.suite)


def select(conditions: list[Condition], names: list[str] | None) -> list[Condition]:
    """The conditions named in ``names`` (all when None), in suite order; unknown -> error."""
    if not names:
        return conditions
    known = {c.name for c in conditions}
    unknown = [n for n in names if n not in known]
    if unknown:
        raise ValueError(f"unknown condition(s) {unknown}; the suite has {sorted(known)}")
    return [c for c in conditions if c.name in names]
