# SAC hyperparameters in RL Baselines3 Zoo's own format (see ppo.yml: zoo keys only,
# `default:` for any other env id, evaluation settings as the callback's arguments).
# Budget: ~20 min wall per SAC run on the 2-core machine: measured 69 steps/s (PVTOL, 1 env,
# 1 torch thread, [256, 256], one gradient step per env step; network-bound, so the glide env
# runs at about the same rate) -> 80k steps ~ 19-20 min plus evals.
# Its results: docs/benchmarks.md, "The answer" and "How the recipes were found".

default:
  n_envs: 1
  n_timesteps: !!float 8.0e4
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': False, 'clip_obs': 10.0}"
  callback:
    - train.run.callbacks.SharedMetricsZooCallback:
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
  n_envs: 2
  n_timesteps: !!float 1.5e5
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': False, 'clip_obs': 10.0}"
  # The task of ppo.yml's block (control period 0.05, action_scale, maneuver from random
  # start times, 20 s episodes); 2 envs with one gradient step per 2 samples and a 128x128
  # network: ~4x the samples per second of the earlier block (1 env, one step per sample,
  # 256x256; 69 samples/s measured).
  env_kwargs:
    control_period: 0.05
    action_scale: [0.5, 2.0]
    reference: maneuver
    start_time_range: [0.0, 100.0]
    episode_duration: 20.0
    initial_state_noise: [0.5, 0.2, 0.5, 0.2, 0.2, 0.1]
    epsilon_range: [0.3, 0.9]     # as ppo.yml: a new plant each episode
  callback:
    - train.run.callbacks.SharedMetricsZooCallback:
        eval_env_kwargs: {reference: circle, start_time_range: null, episode_duration: 120.0,
                          initial_state_noise: null, epsilon_range: null, gust_intensity: 0.0,
                          bounds_scale_range: null}
        eval_window: [20.0, 120.0]
        eval_freq: 20000
        eval_episodes: 1
  buffer_size: 300000           # the whole budget fits: nothing is forgotten
  learning_starts: 5000
  batch_size: 256
  learning_rate: 7.0e-4
  gamma: 0.98                   # control period 0.05: horizon ~2.5 s (as ppo.yml)
  tau: 0.01
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs: "dict(net_arch=[128, 128])"

airship_gym/AirshipGlide-v0:
  # 2 envs, one gradient step per 2 samples (PVTOL's layout): ~2x the samples per second of
  # 1 env (37 samples/s, 35-36 min for 80k, over the 30 min per run)
  n_envs: 2
  n_timesteps: !!float 8.0e4     # 80k decisions of 1 s: ~530 one-segment episodes
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0}"
  # The task of ppo.yml's glide block (see its comments): control period 1 s over the plant
  # step 0.25 s, action_scale, reward kernels and trim cost, one-segment episodes from random
  # switches, random mean wind 0-0.5 m/s (training on the whole 600 s schedule at dt 0.25
  # takes 4x the samples per transition).
  env_kwargs:
    wind_speed: 0.5
    dt: 1.0
    substeps: 4
    action_scale: [0.2, 2.0]
    reward_angle_tolerance_deg: 1.0
    reward_speed_tolerance: 0.05
    reward_trim_weight: 1.0
    start_segment_range: [0, 3]
    episode_duration: 150.0
    wind_speed_range: [0.0, 0.5]
  callback:
    - train.run.callbacks.SharedMetricsZooCallback:
        eval_env_kwargs: {start_segment_range: null, episode_duration: null,
                          wind_speed_range: null}
        eval_freq: 10000
        eval_episodes: 1
  buffer_size: 200000
  learning_starts: 5000
  batch_size: 256
  learning_rate: 3.0e-4
  gamma: 0.96                    # as ppo.yml: control period 1 s, horizon ~25 s
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs: "dict(net_arch=[256, 256])"

airship_gym/Airship6DOF-v0:
  n_envs: 2
  n_timesteps: !!float 1.0e5
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': False, 'clip_obs': 10.0}"
  env_kwargs: {wind_speed: 0.5}
  callback:
    - train.run.callbacks.SharedMetricsZooCallback:
        eval_freq: 20000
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
  policy_kwargs: "dict(net_arch=[128, 128])"
