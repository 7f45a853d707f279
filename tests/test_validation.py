"""One set of argument rules for every env and vector env (airship_gym.validation)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import airship_gym  # noqa: F401  (registers the envs)
from airship_gym.envs.airship_6dof import Airship6DOFEnv
from airship_gym.envs.airship_glide import AirshipGlideEnv
from airship_gym.envs.airship_glide_vector import AirshipGlideVectorEnv
from airship_gym.envs.pvtol_track import PVTOLTrackEnv
from airship_gym.envs.pvtol_track_vector import PVTOLTrackVectorEnv
from airship_gym.validation import (
    MAX_EPISODE_STEPS,
    MAX_SUBSTEPS,
    ArgumentTypeError,
    check_choice,
    check_int,
    check_vector,
)

SHORT = {PVTOLTrackEnv: {"episode_duration": 0.5},
         AirshipGlideEnv: {"segment_duration": 20.0},
         Airship6DOFEnv: {"segment_duration": 20.0}}
ENVS = list(SHORT)
VECTORS = [(PVTOLTrackVectorEnv, PVTOLTrackEnv), (AirshipGlideVectorEnv, AirshipGlideEnv)]
RESET_KEYS = {PVTOLTrackEnv: "initial_state", AirshipGlideEnv: "state", Airship6DOFEnv: "state"}


def test_type_rules_refuse_bools_strings_and_float_ints():
    with pytest.raises(ArgumentTypeError, match="substeps"):
        check_int("substeps", 2.0, 1, 10)
    with pytest.raises(ArgumentTypeError, match="u1_bounds"):
        check_vector("u1_bounds", "04", 2)
    with pytest.raises(ValueError, match=r"\[2, 3\]"):
        check_choice("ballast_axes", 2.0, (2, 3))
    assert check_choice("ballast_axes", np.int64(3), (2, 3)) == 3
    assert issubclass(ArgumentTypeError, TypeError) and issubclass(ArgumentTypeError, ValueError)


@pytest.mark.parametrize("env_cls", ENVS)
@pytest.mark.parametrize(("field", "value"), [
    ("substeps", 2.0), ("substeps", True), ("substeps", MAX_SUBSTEPS + 1), ("substeps", 10**7),
    ("dt", True), ("dt", "0.25"), ("dt", float("nan")), ("dt", 1e-300),
])
def test_every_env_applies_the_same_rule(env_cls, field, value):
    with pytest.raises(ValueError, match=field):
        env_cls(**SHORT[env_cls], **{field: value})


@pytest.mark.parametrize(("env_cls", "kwargs", "field"), [
    (PVTOLTrackEnv, {"epsilon": "0.5"}, "epsilon"),
    (PVTOLTrackEnv, {"u1_bounds": "04"}, "u1_bounds"),
    (PVTOLTrackEnv, {"omega": 1e20}, "omega"),
    (PVTOLTrackEnv, {"initial_state": (1.5, 1e40, -0.5, 0.2, 0.28, 0.0)}, "initial_state"),
    (PVTOLTrackEnv, {"initial_state": (1.5, 1.0, -0.5, 0.2, 0.28, 0.0),
                     "initial_state_noise": (0, 1e6 - 0.5, 0, 0, 0, 0)}, "initial_state_noise"),
    (PVTOLTrackEnv, {"gust_intensity": 0.1, "dt": 1e-6}, str(MAX_EPISODE_STEPS)),
    (AirshipGlideEnv, {"airspeed": 1e-300}, "airspeed"),
    (AirshipGlideEnv, {"gust_length_scale": 1e-300}, "gust_length_scale"),
    (AirshipGlideEnv, {"path": "20"}, "path"),
    (AirshipGlideEnv, {"dt": 1e-4}, str(MAX_EPISODE_STEPS)),
    (AirshipGlideEnv, {"max_abs_theta_deg": 5.0}, "max_abs_theta_deg"),  # start outside
    (Airship6DOFEnv, {"ballast_axes": 2.0}, "ballast_axes"),
    (Airship6DOFEnv, {"thrust": 1}, "thrust"),
    (Airship6DOFEnv, {"headings_deg": "0123"}, "headings_deg"),
])
def test_bad_argument_is_named_at_construction(env_cls, kwargs, field):
    with pytest.raises(ValueError, match=field):
        env_cls(**kwargs)


@pytest.mark.parametrize("env_cls", ENVS)
def test_action_shape_is_exactly_the_space_shape(env_cls):
    env = env_cls(**SHORT[env_cls])
    env.reset(seed=0)
    k = env.action_space.shape[0]
    with pytest.raises(ValueError, match=rf"\({k},\)"):
        env.step(np.zeros((1, k), dtype=np.float32))
    env.step([0.0] * k)  # a list of k numbers is the shape (k,)


@pytest.mark.parametrize(("vec_cls", "single_cls"), VECTORS)
def test_vector_action_shape_is_exactly_the_space_shape(vec_cls, single_cls):
    envs = vec_cls(num_envs=2, **SHORT[single_cls])
    envs.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        envs.step(np.zeros((1, 2, envs.single_action_space.shape[0])))


@pytest.mark.parametrize("env_cls", ENVS)
def test_unknown_reset_option_lists_the_known_ones(env_cls):
    env = env_cls(**SHORT[env_cls])
    with pytest.raises(ValueError, match=RESET_KEYS[env_cls]):
        env.reset(seed=0, options={"initial_sate": 1})


@pytest.mark.parametrize(("vec_cls", "single_cls"), VECTORS)
def test_vector_unknown_reset_option_lists_the_known_ones(vec_cls, single_cls):
    envs = vec_cls(num_envs=2, **SHORT[single_cls])
    with pytest.raises(ValueError, match="reset_mask"):
        envs.reset(seed=0, options={"bogus": 1})


@pytest.mark.parametrize("env_cls", ENVS)
def test_reset_state_beyond_the_bound_is_refused(env_cls):
    env = env_cls(**SHORT[env_cls])
    dim = len(env.reset(seed=0)[1]["state"])
    with pytest.raises(ValueError, match="options"):
        env.reset(seed=0, options={RESET_KEYS[env_cls]: [1e40] * dim})


@pytest.mark.parametrize(("vec_cls", "single_cls"), VECTORS)
def test_domain_randomization_bounds_are_checked(vec_cls, single_cls):
    name = "gust_intensity"
    with pytest.raises(TypeError, match=name):
        vec_cls(num_envs=2, domain_randomization={name: ("0", "1")}, **SHORT[single_cls])
    with pytest.raises(ValueError, match=name):
        vec_cls(num_envs=2, domain_randomization={name: (0.0, float("inf"))},
                **SHORT[single_cls])


@pytest.mark.parametrize("kwargs", [{"gust_intensity": 1.0},
                                    {"gust_intensity": 0.5, "wind_speed": 1.0},
                                    {"gust_intensity": 3.0, "gust_kind": "one-minus-cosine"}])
def test_glide_gusts_never_make_reset_raise(kwargs):
    """Seed 26 at gust_intensity 1 once raised (an infeasible trim in the gust at t = 0): the
    start falls back to the mean-wind trim; single and vector env alike."""
    env = gym.make("airship_gym/AirshipGlide-v0", **kwargs)
    space = env.observation_space
    for seed in range(100):
        obs, _ = env.reset(seed=seed)
        assert space.contains(obs)
    envs = gym.make_vec("airship_gym/AirshipGlide-v0", num_envs=30,
                        vectorization_mode="vector_entry_point", **kwargs)
    for seed in (0, 30, 60):
        obs, _ = envs.reset(seed=seed)
        assert envs.observation_space.contains(obs)
        obs, *_ = envs.step(np.zeros(envs.action_space.shape, dtype=np.float32))
        assert np.isfinite(obs).all()


def test_sixdof_gusts_never_make_reset_raise():
    env = Airship6DOFEnv(gust_intensity=3.0, wind_speed=1.0)
    for seed in range(60):
        obs, _ = env.reset(seed=seed)
        assert env.observation_space.contains(obs)


def test_glide_gust_fallback_start_is_the_mean_wind_trim():
    env = AirshipGlideEnv(gust_intensity=1.0)
    env.reset(seed=26)
    assert env.state.tolist() == list(env.starts.mean_wind(0))


@pytest.mark.parametrize(("vec_cls", "kwargs", "field"), [
    (PVTOLTrackVectorEnv, {"num_envs": 2000, "gust_intensity": 0.1, "episode_duration": 1e4},
     "gust paths"),
    (AirshipGlideVectorEnv, {"num_envs": 20_000, "substeps": 1000}, "stage winds"),
])
def test_vector_buffers_are_bounded(vec_cls, kwargs, field):
    with pytest.raises(ValueError, match=field):
        vec_cls(**kwargs)


def test_readme_bad_input_paragraph_states_the_code_limits():
    from pathlib import Path

    from airship_gym.validation import MAX_NUM_ENVS, MAX_PATH_SEGMENTS

    readme = Path(__file__).resolve().parents[1] / "README.md"
    text = readme.read_text().split("### Bad input", 1)[1].split("\n## ", 1)[0]
    text = " ".join(text.split())
    assert f"`substeps` <= {MAX_SUBSTEPS}" in text
    assert f"at most {MAX_EPISODE_STEPS:.0e}".replace("+0", "") in text
    assert f"{MAX_PATH_SEGMENTS} path segments" in text
    assert f"{MAX_NUM_ENVS:.0e}".replace("+0", "") + " sub-envs" in text
    for env_cls in ENVS:  # "substeps=2.0 raises in every env"
        with pytest.raises(TypeError):
            env_cls(substeps=2.0)


@pytest.mark.parametrize(("params", "field"), [({"m_y": "5"}, "m_y"), ({"M_f": "123"}, "M_f"),
                                               ({"bogus": 1.0}, "bogus"),
                                               ({"wind_munk_moment": 1}, "wind_munk_moment")])
def test_params_overrides_are_checked_by_kind(params, field):
    for env_cls in (AirshipGlideEnv, Airship6DOFEnv):
        with pytest.raises(ValueError, match=field):
            env_cls(params=params)


NON_NUMBERS = [np.array([True, False]), np.array([1 + 1j, 0j]), np.array(["1", "0"]),
               np.array([1.0, 0.0], dtype=object)]


@pytest.mark.parametrize("env_cls", ENVS)
@pytest.mark.parametrize("bad", NON_NUMBERS, ids=lambda a: a.dtype.name)
def test_action_of_a_non_number_dtype_raises_type_error_naming_it(env_cls, bad):
    env = env_cls(**SHORT[env_cls])
    env.reset(seed=0)
    k = env.action_space.shape[0]
    with pytest.raises(TypeError, match=f"dtype {bad.dtype}"):
        env.step(np.resize(bad, k))
    if bad.dtype != object:  # a list of them too (an object array's list is of floats)
        with pytest.raises(TypeError, match=f"dtype {np.asarray(bad.tolist()).dtype}"):
            env.step(np.resize(bad, k).tolist())


@pytest.mark.parametrize(("vec_cls", "single_cls"), VECTORS)
@pytest.mark.parametrize("bad", NON_NUMBERS, ids=lambda a: a.dtype.name)
def test_vector_action_of_a_non_number_dtype_raises_type_error_naming_it(vec_cls, single_cls,
                                                                         bad):
    envs = vec_cls(num_envs=2, **SHORT[single_cls])
    envs.reset(seed=0)
    with pytest.raises(TypeError, match=f"dtype {bad.dtype}"):
        envs.step(np.resize(bad, envs.action_space.shape))


@pytest.mark.parametrize("env_cls", ENVS)
def test_integer_actions_are_the_same_numbers_as_floats(env_cls):
    def first_step(action):
        env = env_cls(**SHORT[env_cls])
        env.reset(seed=0)
        obs, reward, *_ = env.step(action)
        return obs.tolist(), reward

    k = env_cls(**SHORT[env_cls]).action_space.shape[0]
    ones = [1] + [0] * (k - 1)
    want = first_step(np.array(ones, dtype=np.float32))
    for action in (np.array(ones, dtype=np.int64), np.array(ones, dtype=np.uint8), ones):
        assert first_step(action) == want


@pytest.mark.parametrize(("vec_cls", "single_cls"), VECTORS)
def test_vector_integer_actions_are_the_same_numbers_as_floats(vec_cls, single_cls):
    outs = []
    for dtype in (np.float64, np.int32, np.uint16):
        envs = vec_cls(num_envs=2, **SHORT[single_cls])
        envs.reset(seed=0)
        obs, reward, *_ = envs.step(np.ones(envs.action_space.shape, dtype=dtype))
        outs.append((obs.tolist(), reward.tolist()))
    assert outs[1] == outs[0] and outs[2] == outs[0]


@pytest.mark.parametrize("env_cls", ENVS)
def test_bad_seed_raises_value_error_naming_it(env_cls):
    env = env_cls(**SHORT[env_cls])
    for bad in (-1, 1.5, True, "1"):
        with pytest.raises(ValueError, match="seed"):
            env.reset(seed=bad)
    a, b = env_cls(**SHORT[env_cls]), env_cls(**SHORT[env_cls])
    assert a.reset(seed=np.int64(7))[0].tolist() == b.reset(seed=7)[0].tolist()


@pytest.mark.parametrize(("vec_cls", "single_cls"), VECTORS)
def test_vector_bad_seed_raises_the_single_envs_value_error(vec_cls, single_cls):
    envs = vec_cls(num_envs=2, **SHORT[single_cls])
    for bad in (-1, 1.5, True, [0, -1], [0, 1.5]):
        with pytest.raises(ValueError, match="seed"):
            envs.reset(seed=bad)
    obs, _ = envs.reset(seed=np.int64(3))
    assert obs.tolist() == vec_cls(num_envs=2, **SHORT[single_cls]).reset(seed=3)[0].tolist()


def test_start_segment_range_takes_ints_only():
    with pytest.raises(TypeError, match="start_segment_range"):
        AirshipGlideEnv(start_segment_range=(1.0, 2.0))
    env = AirshipGlideEnv(start_segment_range=(np.int64(1), 2))
    assert env.start_segment_range == (1, 2) and type(env.start_segment_range[0]) is int


def test_wind_speed_range_without_a_trim_names_wind_speed_range():
    with pytest.raises(ValueError, match=r"wind_speed_range=\(4.0, 5.0\)") as info:
        AirshipGlideEnv(wind_speed_range=(4.0, 5.0))
    assert "wind_speed=" not in str(info.value)
    with pytest.raises(ValueError, match=r"wind_speed=4\.0"):  # the field the user passed
        AirshipGlideEnv(wind_speed=4.0)
