# SAC hyperparameters, RL Baselines3 Zoo style: one block per env id (run keys: ppo.yml).
# Budget: ~20 min wall per SAC run on the 2-core machine (SB3 SAC ~70 steps/s there).
# Status: starting values, not yet tuned -- docs/benchmarks.md records what they give.

airship_gym/PVTOLTrack-v0:
  n_envs: 1
  n_timesteps: 8.0e4
  policy: MlpPolicy
  normalize: true
  normalize_kwargs: {norm_obs: true, norm_reward: false, clip_obs: 10.0}
  env_kwargs: {initial_state_noise: [0.5, 0.2, 0.5, 0.2, 0.2, 0.1]}
  eval_env_kwargs: {initial_state_noise: null}
  eval_window: [20.0, 120.0]
  eval_freq: 10000
  eval_episodes: 1
  checkpoint_freq: 10000
  buffer_size: 200000           # the whole budget fits: nothing is forgotten
  learning_starts: 5000
  batch_size: 256
  learning_rate: 3.0e-4
  gamma: 0.995
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs: {net_arch: [256, 256]}
  residual_scale: 0.2

airship_gym/AirshipGlide-v0:
  n_envs: 1
  n_timesteps: 8.0e4
  policy: MlpPolicy
  normalize: true
  normalize_kwargs: {norm_obs: true, norm_reward: false, clip_obs: 10.0}
  eval_freq: 10000
  eval_episodes: 1
  checkpoint_freq: 10000
  buffer_size: 200000
  learning_starts: 5000
  batch_size: 256
  learning_rate: 3.0e-4
  gamma: 0.995
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs: {net_arch: [256, 256]}
  residual_scale: 0.2
