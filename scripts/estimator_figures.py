"""The estimators' figures: accuracy in closed loop and the cost of a filter step, per env.

For each env (PVTOL ``iid-lqr`` over a whole 120 s episode, glide ``pd`` over its whole
600 s, 6-DOF ``pd-heading`` over 300 s) the baseline acts on the estimate of its default
estimator fed by simulated sensors (:mod:`baselines.estimation.simulation`, seed 1): the rms
error of the estimate and of the raw measurement per measured channel (second half of the
run), the rms error of the estimated unmeasured states, and with a measurement delay the
estimate against the naive use of the delayed measurement (conditions that keep the state
moving: the PVTOL maneuver switching at 10 s, 40 s glide segments). Then the microseconds of one
predict + update (``ExtendedKalmanFilter.advance`` with a measurement; best of ``--repeats``
runs of ``--steps`` calls after a warm-up), of a predict alone and of a predict + update
with a 10-step delay. Prints markdown tables.

    OMP_NUM_THREADS=1 python scripts/estimator_figures.py [--steps 2000] [--repeats 5]
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time

import gymnasium as gym
import numpy as np

import airship_gym  # noqa: F401  (registers the envs)
from baselines.estimation.kalman import model_channels
from baselines.estimation.policy import EstimatedPolicy
from baselines.estimation.simulation import SimulatedSensors, run_episode

CASES = (
    ("PVTOL", "airship_gym/PVTOLTrack-v0", "iid-lqr", 12_000, 50,
     {"reference": "maneuver", "switch_time": 10.0}),
    ("glide", "airship_gym/AirshipGlide-v0", "pd", 2_400, 8, {"segment_duration": 40.0}),
    ("6-DOF", "airship_gym/Airship6DOF-v0", "pd-heading", 1_200, 8, {"segment_duration": 40.0}),
)  # fmt: skip
"""(label, env id, baseline, steps, delay in control steps, switching conditions)."""


def rms(a: np.ndarray) -> np.ndarray:
    return np.sqrt(np.nanmean(np.square(a), axis=0))


def wrapped(a: np.ndarray, angle: np.ndarray) -> np.ndarray:
    a = a.copy()
    a[:, angle] = (a[:, angle] + math.pi) % (2 * math.pi) - math.pi
    return a


def channel_errors(policy, run, start):
    """(raw rms, estimate rms) per measured channel from control step ``start`` on."""
    design = policy.design
    idx, angle = design.sensors.idx, design.sensors.angle

    def channels(states):
        return np.array([model_channels(s, design.model)[idx] for s in states])

    truth = channels(run.states[start:])
    raw = rms(wrapped(run.measurements[start:] - truth, angle))
    return raw, rms(wrapped(channels(run.estimates[start:]) - truth, angle))


def accuracy(label, env_id, name, steps, delay, switching) -> list[str]:
    rows = []
    env = gym.make(env_id)
    policy = EstimatedPolicy.from_env(name, env)
    run = run_episode(env, policy, SimulatedSensors(policy.design, np.random.default_rng(1)),
                      steps)  # fmt: skip
    raw, est = channel_errors(policy, run, len(run.states) // 2)
    for c, r, e in zip(policy.design.sensors.channels, raw, est, strict=True):
        rows.append(f"| {label} | {c} | {r:.3g} | {e:.3g} | {e / r:.2f} |")
    err = rms(run.error(len(run.states) // 2))
    # unmeasured states: their index in the error state
    unmeasured = {
        "PVTOL": {"y'": 1, "z'": 3},
        "glide": {"u": 2, "w": 3, "rdot_y1": 6, "mdot_q": 9},
        "6-DOF": {"u": 6, "v": 7, "w": 8, "rdot_y1": 15, "mdot_q": 19},
    }[label]
    for c in unmeasured:
        rows.append(f"| {label} | {c} (not measured) | - | {err[unmeasured[c]]:.3g} | - |")
    # a measurement delay, with the noise: the estimate of now vs the delayed measurement
    env = gym.make(env_id, **switching)
    hold = getattr(env.unwrapped, "hold", 1)
    policy = EstimatedPolicy.from_env(name, env, estimator={"delay": delay * hold})
    sensors = SimulatedSensors(policy.design, np.random.default_rng(1), delay)
    run = run_episode(env, policy, sensors, min(steps, 3000))
    raw, est = channel_errors(policy, run, len(run.states) // 2)
    for c, r, e in zip(policy.design.sensors.channels, raw, est, strict=True):
        rows.append(f"| {label}, delay {delay * hold} plant steps, switching | {c} | "
                    f"{r:.3g} (delayed) | {e:.3g} | {e / r:.2f} |")  # fmt: skip
    return rows


def cost(label, env_id, name, steps, repeats) -> str:
    env = gym.make(env_id)
    policy = EstimatedPolicy.from_env(name, env)
    design = policy.design
    env.reset(seed=0)
    x = np.array(env.unwrapped.state)
    u = design.model_input(np.asarray(env.unwrapped.action_to_control(np.zeros(
        env.action_space.shape[0])), dtype=float))  # fmt: skip
    z = design.measure(x, np.random.default_rng(0))
    times = []
    for delay, measurement in ((0, z), (0, None), (10, z)):
        delayed = dataclasses.replace(design, delay=delay)
        delayed.make_filter().advance(u, measurement)  # warm-up (compiled code loaded)
        best = math.inf
        for _ in range(repeats):
            f = delayed.make_filter()
            t0 = time.perf_counter()
            for _ in range(steps):
                f.advance(u, measurement)
            best = min(best, (time.perf_counter() - t0) / steps * 1e6)
        times.append(best)
    n = design.process_noise.shape[0]
    return (f"| {label} | {n} | {len(z)} | {times[0]:.1f} | {times[1]:.1f} | "
            f"{times[2]:.1f} |")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    print("| env | channel | raw rms | estimate rms | ratio |\n| --- | --- | --- | --- | --- |")
    for case in CASES:
        print("\n".join(accuracy(*case)))
    print(
        "\n| env | error states | measured | predict+update [us] | predict [us] | "
        "predict+update, 10-step delay [us] |\n| --- | --- | --- | --- | --- | --- |"
    )
    for label, env_id, name, *_ in CASES:
        print(cost(label, env_id, name, args.steps, args.repeats))


if __name__ == "__main__":
    main()
