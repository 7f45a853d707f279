# PPO hyperparameters, RL Baselines3 Zoo style: one block per env id.
# Run keys (not SB3 arguments): n_envs, n_timesteps, policy, normalize, normalize_kwargs,
# env_kwargs, eval_freq, eval_episodes, eval_seed, eval_env_kwargs, eval_window,
# checkpoint_freq, residual_scale, residual_options (see train/config.py).
# Budgets are for the 2-core benchmark machine: ~10 min wall per PPO run, 1 torch thread.
# Status: tuned in short runs (docs/benchmarks.md, "Tuning notes"): PVTOL block measured,
# AirshipGlide block partly (residual on pd only).

airship_gym/PVTOLTrack-v0:
  n_envs: 8
  n_timesteps: 1.2e6            # measured: plain 2.4k steps/s (~8.5 min), residual 1.85k (~11 min)
  policy: MlpPolicy
  normalize: true
  normalize_kwargs: {norm_obs: true, norm_reward: true, clip_obs: 10.0}
  # Training env (tuning notes in docs/benchmarks.md):
  # * dt 0.05 (5x the suite's 0.01): 2400 steps per 120 s episode, 5x more flight time per
  #   sample; iid-lqr at dt 0.05 still tracks (rms 2.0e-5, measured) and the eval/suite run the
  #   policy at dt 0.01. episode_duration stays 120 s: obs[13] = t / episode_duration and the
  #   reference phase (obs 9-10) must cover the same range as in evaluation.
  # * epsilon 0.8, the hardest plant of the suite: a residual on iid-lqr designed at 0.5
  #   (residual_options) trained there survives eps-0.8 (iid-lqr is lost at t = 8 s) and is
  #   insensitive to the plant in 0.3..0.8 (rms within 1e-5 across the four, measured). The
  #   learned policy never observes epsilon. (Plain PPO on this plant is untested; for a
  #   nominal-plant run pass -p env_kwargs.epsilon=0.5.)
  # * random starts around the paper's x(0) widen the visited states.
  env_kwargs: {dt: 0.05, epsilon: 0.8, initial_state_noise: [0.5, 0.2, 0.5, 0.2, 0.2, 0.1]}
  # learning curve = the suite's `nominal` condition (paper plant and x(0), dt 0.01)
  eval_env_kwargs: {dt: 0.01, epsilon: 0.5, initial_state_noise: null}
  eval_window: [20.0, 120.0]    # as the suites: tracking after the initial transient
  eval_freq: 100000
  eval_episodes: 1              # nominal is deterministic: one episode is the whole story
  checkpoint_freq: 100000
  n_steps: 1024                 # x 8 envs = 8192 samples (3.4 episodes) per update
  batch_size: 512
  n_epochs: 10
  learning_rate: lin_1e-3       # 3e-4 gave approx_kl ~0.005: 1e-3 survives in 300k, not 400k+
  gamma: 0.99                   # dt 0.05: horizon ~5 s, beyond the zero dynamics' 0.7 s
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  # the paper's controller uses |u2| <= 0.56 of the +-10 range (a ~ 0.06): std exp(-2) =
  # 0.14 (plain) / 0.2 x 0.14 (residual) of each range; -1 lost the aircraft in every eval.
  policy_kwargs: {net_arch: [64, 64], activation_fn: tanh, log_std_init: -2.0}
  residual_scale: 0.2           # --residual-on: correction of at most 20 % of each range
  residual_options: {model_epsilon: 0.5}   # iid-lqr designed for the nominal plant

airship_gym/AirshipGlide-v0:
  n_envs: 8
  n_timesteps: 1.2e6            # measured: residual on pd 2.5k steps/s (8 envs) -> ~8 min
  policy: MlpPolicy
  normalize: true
  normalize_kwargs: {norm_obs: true, norm_reward: true, clip_obs: 10.0}
  # train in the suite's `wind` condition (0.5 m/s), where the target is defined; the
  # learning curve is scored there too (eval env = env_kwargs + eval_env_kwargs)
  env_kwargs: {wind_speed: 0.5}
  eval_freq: 100000
  eval_episodes: 1
  checkpoint_freq: 100000
  n_steps: 1024                 # x 8 envs = 8192 samples (3.4 episodes of 2400 steps)
  batch_size: 512
  n_epochs: 10
  learning_rate: lin_1e-3
  gamma: 0.995                  # dt 0.25: horizon ~50 s, the slowest mode's ~37 s
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs: {net_arch: [64, 64], activation_fn: tanh, log_std_init: -1.5}
  # residual on pd, 300k steps (measured): return -432 -> -268 in wind, but segment-end
  # errors grew from 0.04 deg to 1.8 deg: the reward's path-distance term trades glide angle
  # for path in wind. A smaller scale (0.05) bounds that trade -- untested next step.
  residual_scale: 0.2
