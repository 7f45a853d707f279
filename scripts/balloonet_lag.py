"""How much balloonet lag the glide's paper controllers survive: each of ``pd`` and
``planned-transition`` flies the nominal glide (seed 0) with a first-order lag of time
constant tau on the balloonet input alone (``actuator_time_constant=(0, 0, tau)``) and
nothing else of the realistic plant; prints, per tau, the time each flew and whether it was
lost (docs/benchmarks.md, "Realistic plants", Glide).

    python scripts/balloonet_lag.py
"""

from __future__ import annotations

import gymnasium as gym

import airship_gym  # noqa: F401  (registers the envs)
from airship_gym.evaluation import episode_metrics, run_episode
from baselines import make_baseline

TAUS = (0.6, 0.7, 0.8, 0.9, 1.0)
BASELINES = ("pd", "planned-transition")


def main() -> None:
    print("| tau [s] | " + " | ".join(BASELINES) + " |")
    print("| --- |" + " --- |" * len(BASELINES))
    for tau in TAUS:
        env = gym.make("airship_gym/AirshipGlide-v0", actuator_time_constant=(0.0, 0.0, tau))
        cells = []
        for name in BASELINES:
            record = run_episode(env, make_baseline(name, env), 0)
            lost = episode_metrics(env, record)["failed"]
            flown = record.infos[-1]["time"]
            cells.append(f"lost at {flown:.0f} s" if lost else f"flies {flown:.0f} s")
        print(f"| {tau:g} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
