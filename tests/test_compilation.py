"""The compiled task steps: cached once per install, never stale, the same source uncompiled.

Each case runs a fresh Python process (numba's cache and ``NUMBA_DISABLE_JIT`` are per
process); the package is copied where a test edits it.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import airship_gym

ROLLOUT = """
import json, sys
import gymnasium as gym, numpy as np
import airship_gym
env_id, n_envs = sys.argv[1], int(sys.argv[2])
rng = np.random.default_rng(0)
if n_envs:
    env = gym.make_vec(env_id, num_envs=n_envs, vectorization_mode="vector_entry_point",
                       episode_duration=0.5)
else:
    env = gym.make(env_id)
obs, _ = env.reset(seed=1)
out = {"file": airship_gym.__file__, "obs": [obs.tolist()], "reward": []}
for _ in range(80):
    obs, reward, *_ = env.step(rng.uniform(-0.5, 0.5, env.action_space.shape))
    out["obs"].append(obs.tolist())
    out["reward"].append(np.asarray(reward).tolist())
print(json.dumps(out))
"""


def _rollout(env_id: str, n_envs: int = 0, *, path: Path | None = None,
             **env_vars: str) -> tuple[dict, str]:
    """The rollout of a fresh process: its JSON (the last line) and what it printed before
    (numba's ``NUMBA_DEBUG_CACHE`` lines go to stdout)."""
    env = {**os.environ, **env_vars}
    if path is not None:
        env["PYTHONPATH"] = str(path)
    done = subprocess.run([sys.executable, "-c", ROLLOUT, env_id, str(n_envs)], env=env,
                          capture_output=True, text=True, timeout=600, check=True,
                          cwd=path or Path.cwd())
    *log, result = done.stdout.strip().splitlines()
    return json.loads(result), "\n".join(log)


def test_cache_is_invalidated_by_an_edit_of_a_callee_in_another_file(tmp_path: Path) -> None:
    """The PVTOL step (tasks/pvtol.py) inlines the reward of metrics.py: editing the reward
    alone must recompile the step, not load the stale cached one."""
    package = tmp_path / "src"
    shutil.copytree(Path(airship_gym.__file__).parent, package / "airship_gym",
                    ignore=shutil.ignore_patterns("__pycache__"))
    cache = {"NUMBA_CACHE_DIR": str(tmp_path / "cache"), "NUMBA_DEBUG_CACHE": "1"}
    first, _ = _rollout("airship_gym/PVTOLTrack-v0", path=package, **cache)
    assert first["file"].startswith(str(package))
    again, log = _rollout("airship_gym/PVTOLTrack-v0", path=package, **cache)
    assert "data loaded" in log and "data saved" not in log  # warm: loaded, not compiled
    assert again == first

    metrics = package / "airship_gym" / "metrics.py"
    source = metrics.read_text()
    edited = source.replace(
        "return dt * (np.exp(-distance / tolerance) - cost)",
        "return 2.0 * dt * (np.exp(-distance / tolerance) - cost)").replace(
        "return -dt * cost", "return -2.0 * dt * cost")
    assert edited != source
    metrics.write_text(edited)
    changed, log = _rollout("airship_gym/PVTOLTrack-v0", path=package, **cache)
    assert "data saved" in log  # recompiled
    np.testing.assert_allclose(changed["reward"], 2.0 * np.array(first["reward"]), rtol=1e-15)
    assert changed["obs"] == first["obs"]


@pytest.mark.parametrize("n_envs", [0, 3], ids=["single", "vector"])
def test_uncompiled_source_runs_the_same_steps(n_envs: int) -> None:
    """``NUMBA_DISABLE_JIT=1`` runs the same functions as Python: the same observations
    (float32) and rewards to an ulp (numba takes ``** 0.5`` as ``sqrt``)."""
    compiled, _ = _rollout("airship_gym/PVTOLTrack-v0", n_envs)
    python, _ = _rollout("airship_gym/PVTOLTrack-v0", n_envs, NUMBA_DISABLE_JIT="1")
    assert python["obs"] == compiled["obs"]
    np.testing.assert_allclose(python["reward"], compiled["reward"], rtol=1e-15, atol=0)


def test_package_import_leaves_the_first_step_to_load_cached_code() -> None:
    """After ``import airship_gym`` numba's CPU target is set up (``jit.initialize``): a
    cached step only has to be loaded. ``import numba`` alone leaves it for later (numba
    builds it lazily, a cached property), so the check can fail."""
    probe = ("import {0}; from numba.core.registry import cpu_target; "
             "print('_toplevel_target_context' in vars(cpu_target))")

    def set_up_after_import(module: str) -> bool:
        done = subprocess.run([sys.executable, "-c", probe.format(module)], check=True,
                              capture_output=True, text=True, timeout=300)
        return done.stdout.strip().splitlines()[-1] == "True"

    assert not set_up_after_import("numba")
    assert set_up_after_import("airship_gym")
    env = gym.make("airship_gym/PVTOLTrack-v0")
    env.reset(seed=0)
    env.step(np.zeros(2, dtype=np.float32))


def test_a_function_without_a_cache_directory_compiles_with_a_warning() -> None:
    """No writable cache location (here: source defined in a string): numba compiles it in
    every process, and the user is told how to give it a cache directory."""
    from airship_gym.jit import jit

    namespace: dict = {}
    exec("def add_one(x):\n    return x + 1.0\n", namespace)
    with pytest.warns(UserWarning, match="NUMBA_CACHE_DIR"):
        add_one = jit(namespace["add_one"])
    assert add_one(1.0) == 2.0


def test_a_function_of_another_package_is_keyed_by_that_package_too(tmp_path: Path) -> None:
    """The baselines' compiled steps inline equations of other files of ``baselines/``: an
    edit of any file of the defining function's own package changes its cache stamp."""
    from airship_gym import jit as jit_module

    package = tmp_path / "other"
    (package / "sub").mkdir(parents=True)
    for folder in (package, package / "sub"):
        (folder / "__init__.py").write_text("")
    defining = package / "sub" / "steps.py"
    defining.write_text("def step(x):\n    return x\n")
    callee = package / "equations.py"
    callee.write_text("A = 1.0\n")
    assert jit_module.top_package(defining) == package.resolve()
    assert jit_module.top_package(tmp_path / "loose.py") is None
    assert jit_module.top_package(airship_gym.__file__) == jit_module.PACKAGE_ROOT

    def stamp() -> tuple:
        jit_module.source_stamp.cache_clear()
        return jit_module._InTreeLocator(lambda: None, str(defining)).get_source_stamp()

    before = stamp()
    assert len(before) == 3 and before[1] == jit_module.package_source_stamp()
    callee.write_text("A = 2.0\n")
    assert stamp() != before
    inside = jit_module._InTreeLocator(lambda: None, str(Path(jit_module.__file__)))
    assert len(inside.get_source_stamp()) == 2  # the package's own functions: as before
