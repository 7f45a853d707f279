# SAC hyperparameters in RL Baselines3 Zoo's own format (see ppo.yml: zoo keys only,
# `default:` for any other env id, evaluation settings as the callback's arguments).
# Budget: ~20 min wall per SAC run on the 2-core machine: measured 69 steps/s (PVTOL, 1 env,
# 1 torch thread, [256, 256], one gradient step per env step; network-bound, so the glide env
# runs at about the same rate) -> 80k steps ~ 19-20 min plus evals.
# Status: speed measured, one 6k-step sanity run (PVTOL); learning not tuned -- SAC gets only
# 80k samples, see docs/benchmarks.md "Tuning notes".

default:
  n_envs: 1
  n_timesteps: !!float 8.0e4
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': False, 'clip_obs': 10.0}"
  callback:
    - train.callbacks.SharedMetricsZooCallback:
        eval_freq: 10000
        eval_episodes: 1
  buffer_size: 200000
  learning_starts: 5000
  batch_size: 256
  learning_rate: 3.0e-4
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs: "dict(net_arch=[256, 256])"

airship_gym/PVTOLTrack-v0:
  n_envs: 1
  n_timesteps: !!float 8.0e4
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': False, 'clip_obs': 10.0}"
  # dt 0.05 as in ppo.yml: 80k samples are 67 min of flight (33 episodes) instead of 6.7
  # episodes at the suite's dt 0.01; eval (learning curve, suite) runs at dt 0.01.
  # Nominal plant (PPO's block trains on epsilon 0.8 for its residual variant; SAC has none).
  env_kwargs: {dt: 0.05, initial_state_noise: [0.5, 0.2, 0.5, 0.2, 0.2, 0.1]}
  callback:
    - train.callbacks.SharedMetricsZooCallback:
        eval_env_kwargs: {dt: 0.01, initial_state_noise: null}
        eval_window: [20.0, 120.0]
        eval_freq: 10000
        eval_episodes: 1
  buffer_size: 200000           # the whole budget fits: nothing is forgotten
  learning_starts: 5000
  batch_size: 256
  learning_rate: 3.0e-4
  gamma: 0.99                   # dt 0.05: horizon ~5 s (as ppo.yml)
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs: "dict(net_arch=[256, 256])"

airship_gym/AirshipGlide-v0:
  n_envs: 1
  n_timesteps: !!float 8.0e4
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': False, 'clip_obs': 10.0}"
  callback:
    - train.callbacks.SharedMetricsZooCallback:
        eval_freq: 10000
        eval_episodes: 1
  buffer_size: 200000
  learning_starts: 5000
  batch_size: 256
  learning_rate: 3.0e-4
  gamma: 0.995
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs: "dict(net_arch=[256, 256])"
