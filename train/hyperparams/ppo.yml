# PPO hyperparameters in RL Baselines3 Zoo's own format: one block per env id, `default:` for
# any other id (zoo's convention; `airship-gym train` falls back to it too). Every key is one
# zoo knows, so zoo trains with this file unmodified:
#   python -m rl_zoo3.train --algo ppo --env airship_gym/PVTOLTrack-v0 \
#       --gym-packages airship_gym -conf train/hyperparams/ppo.yml
# Run settings zoo has no key for live where zoo ignores them: the evaluation cadence, seeds,
# eval env and window are the keyword arguments of the `callback` (zoo passes them on); the
# checkpoint cadence and the residual options of `--residual-on` are in run.yml.
# Budgets are for the 2-core benchmark machine: ~10 min wall per PPO run, 1 torch thread.
# Status: tuned in short runs (docs/benchmarks.md, "Tuning notes"): PVTOL block measured,
# AirshipGlide block partly (residual on pd only).

default:
  n_envs: 8
  n_timesteps: !!float 1.0e6
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0}"
  callback:
    - train.callbacks.SharedMetricsZooCallback:
        eval_freq: 100000
        eval_episodes: 1
  n_steps: 1024
  batch_size: 512
  n_epochs: 10
  learning_rate: lin_1e-3
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-1.5)"

airship_gym/PVTOLTrack-v0:
  n_envs: 8
  n_timesteps: !!float 1.2e6            # measured: plain 2.4k steps/s (~8.5 min), residual 1.85k (~11 min)
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0}"
  # Training env (tuning notes in docs/benchmarks.md):
  # * dt 0.05 (5x the suite's 0.01): 2400 steps per 120 s episode, 5x more flight time per
  #   sample; iid-lqr at dt 0.05 still tracks (rms 2.0e-5, measured) and the eval/suite run the
  #   policy at dt 0.01. episode_duration stays 120 s: obs[13] = t / episode_duration and the
  #   reference phase (obs 9-10) must cover the same range as in evaluation.
  # * epsilon 0.8, the hardest plant of the suite: a residual on iid-lqr designed at 0.5
  #   (run.yml residual_options) trained there survives eps-0.8 (iid-lqr is lost at t = 8 s) and
  #   is insensitive to the plant in 0.3..0.8 (rms within 1e-5 across the four, measured). The
  #   learned policy never observes epsilon. (Plain PPO on this plant is untested; for a
  #   nominal-plant run pass -p env_kwargs.epsilon=0.5.)
  # * random starts around the paper's x(0) widen the visited states.
  env_kwargs: {dt: 0.05, epsilon: 0.8, initial_state_noise: [0.5, 0.2, 0.5, 0.2, 0.2, 0.1]}
  callback:
    - train.callbacks.SharedMetricsZooCallback:
        # learning curve = the suite's `nominal` condition (paper plant and x(0), dt 0.01)
        eval_env_kwargs: {dt: 0.01, epsilon: 0.5, initial_state_noise: null}
        eval_window: [20.0, 120.0]  # as the suites: tracking after the initial transient
        eval_freq: 100000
        eval_episodes: 1            # nominal is deterministic: one episode is the whole story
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
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-2.0)"

airship_gym/AirshipGlide-v0:
  n_envs: 8
  n_timesteps: !!float 1.2e6            # measured: residual on pd 2.5k steps/s (8 envs) -> ~8 min
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0}"
  # train in the suite's `wind` condition (0.5 m/s), where the target is defined; the
  # learning curve is scored there too (eval env = env_kwargs + eval_env_kwargs)
  env_kwargs: {wind_speed: 0.5}
  callback:
    - train.callbacks.SharedMetricsZooCallback:
        eval_freq: 100000
        eval_episodes: 1
  n_steps: 1024                 # x 8 envs = 8192 samples (3.4 episodes of 2400 steps)
  batch_size: 512
  n_epochs: 10
  learning_rate: lin_1e-3
  gamma: 0.995                  # dt 0.25: horizon ~50 s, the slowest mode's ~37 s
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-1.5)"
