# PPO hyperparameters, RL Baselines3 Zoo style: one block per env id.
# Run keys (not SB3 arguments): n_envs, n_timesteps, policy, normalize, normalize_kwargs,
# env_kwargs, eval_freq, eval_episodes, eval_seed, eval_env_kwargs, eval_window,
# checkpoint_freq, residual_scale, residual_options (see train/config.py).
# Budgets are for the 2-core benchmark machine: ~10 min wall per PPO run, 1 torch thread.
# Status: starting values, not yet tuned -- docs/benchmarks.md records what they give.

airship_gym/PVTOLTrack-v0:
  n_envs: 8
  n_timesteps: 1.2e6
  policy: MlpPolicy
  normalize: true
  normalize_kwargs: {norm_obs: true, norm_reward: true, clip_obs: 10.0}
  # random starts around the paper's x(0) widen the visited states; eval is on x(0) itself
  env_kwargs: {initial_state_noise: [0.5, 0.2, 0.5, 0.2, 0.2, 0.1]}
  eval_env_kwargs: {initial_state_noise: null}
  eval_window: [20.0, 120.0]    # as the suites: tracking after the initial transient
  eval_freq: 100000
  eval_episodes: 1              # nominal is deterministic: one episode is the whole story
  checkpoint_freq: 100000
  n_steps: 512                  # x 8 envs = 4096 samples per update
  batch_size: 256
  n_epochs: 10
  learning_rate: lin_3e-4
  gamma: 0.995                  # dt = 0.01 s: horizon ~2 s, beyond the zero dynamics' 0.7 s
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  # the paper's controller uses |u2| <= 0.56 of the +-10 range (a ~ 0.06). With
  # log_std_init -1 (std 0.37) a 200k-step run lost the aircraft before t = 20 s in every
  # eval; -2 (std 0.14) is the untested next guess -- tune here first.
  policy_kwargs: {net_arch: [64, 64], activation_fn: tanh, log_std_init: -2.0}
  residual_scale: 0.1           # --residual-on: correction of at most 10 % of each range

airship_gym/AirshipGlide-v0:
  n_envs: 8
  n_timesteps: 1.2e6
  policy: MlpPolicy
  normalize: true
  normalize_kwargs: {norm_obs: true, norm_reward: true, clip_obs: 10.0}
  eval_freq: 100000
  eval_episodes: 1
  checkpoint_freq: 100000
  n_steps: 512
  batch_size: 256
  n_epochs: 10
  learning_rate: lin_3e-4
  gamma: 0.995
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs: {net_arch: [64, 64], activation_fn: tanh, log_std_init: -1.0}
  residual_scale: 0.2
