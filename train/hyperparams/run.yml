# Run settings of `airship-gym train` that RL Zoo has no key for (zoo never reads this file):
# checkpoint cadence and the residual options of `--residual-on BASELINE` (zoo users pass the
# residual as `env_wrapper`, see docs/rl-zoo.md). Keyed by algorithm, then env id, with a
# `default:` block as in ppo.yml / sac.yml; keys and defaults: train/run/config.py RUN_KEYS.

ppo:
  default:
    checkpoint_freq: 100000
    residual_scale: 0.2         # --residual-on: correction of at most 20 % of each range
  airship_gym/PVTOLTrack-v0:
    checkpoint_freq: 100000
    # --residual-on iid-lqr: the policy starts as iid-lqr (zeroed action layer) and learns
    # a correction of at most 30 % of each input range (u1 +-0.75, u2 +-3) on randomized
    # plants: eps in [0.3, 0.9] each episode (iid-lqr, designed at 0.5, is unstable at 0.8
    # even from the reference), gusts as the suite's (0.1 g); the baseline keeps the full
    # input range (no action_scale: it would clip the baseline's commands).
    residual_scale: 0.3
    residual_penalty: 0.1
    residual_options: {model_epsilon: 0.5}   # iid-lqr designed for the nominal plant
    residual_env_kwargs: {action_scale: null, epsilon_range: [0.3, 0.9], gust_intensity: 0.1,
                          bounds_scale_range: [0.03, 1.0]}
    # randomized actuators: each input's bounds shrunk toward hover by s ~ logU(0.03, 1) each
    # episode (the suite's actuator-limits is s = 0.04-0.1), and the correction in fixed
    # physical units (+-0.3 x (2.5, 10) = u1 +-0.75, u2 +-3 whatever the bounds: at tight
    # bounds it can override a saturated iid-lqr). Probes that randomized the
    # bounds with the correction a share of each episode's range: R5 (scale 1.0) survived
    # actuator-limits but converged slowly at the default bounds (nominal 0.0069).
    residual_units: [2.5, 10.0]
    # the correction's authority is (e/0.05)^4 / (1 + (e/0.05)^4) of the observed position
    # error e = ||obs[0:2]||: 3e-14 where iid-lqr tracks (e ~ 2e-5), 0.06 at e = 0.025, 0.5
    # at 0.05. With e/(e + 0.01) or (e/0.02)^2 the residual held the error near
    # 0.01-0.1 on every plant (docs/benchmarks.md).
    residual_gate: {entries: [0, 1], error: 0.05, power: 4}
  airship_gym/AirshipGlide-v0:
    checkpoint_freq: 100000
    # residual on pd, 300k steps at scale 0.2: return -432 -> -268 in wind, but
    # segment-end errors grew from 0.04 deg to 1.8 deg: the reward's path-distance term
    # trades glide angle for path in wind. Scale 0.05 bounds that trade (the
    # benchmark's ppo-res-pd runs measure it).
    residual_scale: 0.05
    # the baseline keeps the full input range (the plain recipe's action_scale would clip
    # pd's commands: saturated at 0.2 m/s^2 it leaves the envelope in the last segment) and
    # its design rate (the plain recipe's 1 s control period is untested with pd); the
    # residual with the plain recipe's other task arguments is untested
    residual_env_kwargs: {action_scale: null, dt: 0.25, substeps: 1}
  airship_gym/Airship6DOF-v0:
    checkpoint_freq: 100000
    # --residual-on pd-heading: the baseline keeps the full input range and its design rate
    # (the plain recipe's action_scale clips no pd-heading command but its 1 s control
    # period is untested with pd-heading, as the glide's with pd); the plain recipe's reward
    # shaping and per-episode winds stay
    residual_env_kwargs: {action_scale: null, dt: 0.25, substeps: 1}

sac:
  default:
    checkpoint_freq: 10000
    residual_scale: 0.2
