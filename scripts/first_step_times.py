"""First-step time of every registered env (and its native vector env) in fresh processes.

For each case a new Python process measures ``import airship_gym`` and then, from after the
import, ``make + reset + step`` (the first step of a process). ``cold``: an empty numba cache
directory (the compile of a new install); ``warm``: the same directory again (every later
process). Prints a markdown table (and ``--json``).

    python scripts/first_step_times.py [--repeats 3] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

CASES = [
    ("airship_gym/PVTOLTrack-v0", 0), ("airship_gym/AirshipGlide-v0", 0),
    ("airship_gym/Airship6DOF-v0", 0), ("airship_gym/PVTOLTrack-v0", 16),
    ("airship_gym/AirshipGlide-v0", 16), ("airship_gym/Airship6DOF-v0", 16),
]
PROBE = """
import sys, time
t0 = time.perf_counter()
import airship_gym
import gymnasium as gym
t1 = time.perf_counter()
env_id, n = sys.argv[1], int(sys.argv[2])
env = (gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point") if n
       else gym.make(env_id))
env.reset(seed=0)
env.step(env.action_space.sample())
print(t1 - t0, time.perf_counter() - t1)
"""


def run(env_id: str, n: int, cache: str) -> tuple[float, float]:
    out = subprocess.run([sys.executable, "-c", PROBE, env_id, str(n)], check=True,
                         capture_output=True, text=True,
                         env={**os.environ, "NUMBA_CACHE_DIR": cache}).stdout.split()
    return float(out[-2]), float(out[-1])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=3, help="warm runs per case (median)")
    p.add_argument("--json", action="store_true")
    args = p.parse_args()
    rows = []
    for env_id, n in CASES:
        with tempfile.TemporaryDirectory() as cache:
            _, cold = run(env_id, n, cache)
            warm = [run(env_id, n, cache) for _ in range(args.repeats)]
        rows.append({"env": env_id, "num_envs": n, "cold_first_step_s": cold,
                     "warm_import_s": statistics.median(w[0] for w in warm),
                     "warm_first_step_s": statistics.median(w[1] for w in warm)})
    if args.json:
        print(json.dumps(rows))
        return
    print("| env | vector N | cold first step [s] | warm import [s] | warm first step [s] |")
    print("| --- | --- | --- | --- | --- |")
    for r in rows:
        print(f"| {r['env']} | {r['num_envs'] or '-'} | {r['cold_first_step_s']:.2f} | "
              f"{r['warm_import_s']:.2f} | {r['warm_first_step_s']:.3f} |")


if __name__ == "__main__":
    main()
