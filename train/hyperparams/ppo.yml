# PPO hyperparameters in RL Baselines3 Zoo's own format: one block per env id, `default:` for
# any other id (zoo's convention; `airship-gym train` falls back to it too). Every key is one
# zoo knows, so zoo trains with this file unmodified:
#   python -m rl_zoo3.train --algo ppo --env airship_gym/PVTOLTrack-v0 \
#       --gym-packages airship_gym -conf train/hyperparams/ppo.yml
# Run settings zoo has no key for live where zoo ignores them: the evaluation cadence, seeds,
# eval env and window are the keyword arguments of the `callback` (zoo passes them on); the
# checkpoint cadence and the residual options of `--residual-on` are in run.yml.
# Budgets are for the 2-core benchmark machine: ~10 min wall per PPO run, 1 torch thread.
# Tuned in short runs (docs/benchmarks.md, "How the recipes were found"); the results of
# each block: docs/benchmarks.md, "The answer".

default:
  n_envs: 8
  n_timesteps: !!float 1.0e6
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0}"
  callback:
    - train.run.callbacks.SharedMetricsZooCallback:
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
  n_timesteps: !!float 1.5e6            # ~13 min at ~1.9k steps/s, two runs side by side
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0}"
  # The task as a learner sees it (the env manual, docs/benchmarks.md "Ablation"):
  # * control_period 0.05 over the suites' plant dt 0.01: the policy acts at 20 Hz in
  #   training and in every evaluation (policy_interface: the comparison keeps it);
  # * action_scale: a = +-1 is u1 = 1 +- 0.5, u2 = +-2 (the paper's controller needs
  #   |u2| <= 0.56), saturated at the suites' actuator bounds;
  # * the maneuver reference from random start times over its 120 s: 20 s episodes from
  #   both circles and across the switch, starting at the paper's x(0) error (+ noise);
  # * clock-free observation with a 10-point, 2 s preview (the env's default);
  # * a new plant each episode, eps ~ U(0.3, 0.9): on one plant (eps 0.5) both seeds lost
  #   training episodes late and seed 0 collapsed after 650k; with U(0.3, 0.8) and target_kl
  #   neither collapsed but eps-0.8 (the range's edge) was lost by seed 0 (docs/benchmarks.md).
  env_kwargs:
    control_period: 0.05
    action_scale: [0.5, 2.0]
    reference: maneuver
    start_time_range: [0.0, 100.0]
    episode_duration: 20.0
    initial_state_noise: [0.5, 0.2, 0.5, 0.2, 0.2, 0.1]
    epsilon_range: [0.3, 0.9]     # a new plant each episode; the suite's eps-0.8 inside the range
  callback:
    - train.run.callbacks.SharedMetricsZooCallback:
        # learning curve = the suite's `nominal` condition (the policy's own control period)
        eval_env_kwargs: {reference: circle, start_time_range: null, episode_duration: 120.0,
                          initial_state_noise: null, epsilon_range: null, gust_intensity: 0.0,
                          bounds_scale_range: null}
        eval_window: [20.0, 120.0]  # as the suites: tracking after the initial transient
        eval_freq: 50000
        eval_episodes: 1            # nominal is deterministic: one episode is the whole story
  n_steps: 512                  # x 8 envs = 4096 samples per update
  batch_size: 256
  n_epochs: 10
  learning_rate: lin_5e-4
  gamma: 0.98                   # control period 0.05: horizon ~2.5 s, beyond the zero dynamics' 0.7 s
  gae_lambda: 0.95
  clip_range: 0.2
  target_kl: 0.015              # stops an update's epochs early (approx. KL); with the eps range
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=[128, 128], activation_fn=nn.Tanh, log_std_init=-1.0)"

airship_gym/AirshipGlide-v0:
  n_envs: 8
  n_timesteps: !!float 3.0e5            # measured (seed 0): 256 s wall beside other runs;
  # every segment end within 0.28 deg / 0.027 m/s on the suite's nominal and wind (target
  # 1 deg / 0.05 m/s), already met in wind at 100k
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0}"
  # The task as a learner sees it (the env manual):
  # * each episode in a mean wind of 0 to 0.5 m/s (the suite's `nominal` and `wind`): a
  #   policy trained in one wind sees ground-relative velocities it never saw in the other;
  # * action_scale: a = +-1 is U_y1 = +-0.2 m/s^2, U_b = +-2 kg/s^2 (the baselines need
  #   0.12-2.9 m/s^2, 1-25 kg/s^2 of the default +-5, +-50: the policy's resolution), still
  #   saturated at the suites' bounds (policy_interface: scored with it);
  # * exponential reward kernels at the target's own tolerances (1 deg, 0.05 m/s): the
  #   reward keeps pulling below them where the linear terms are flat;
  # * the dense trim cost (the masses' distance to the segment's equilibrium): the glide
  #   angle and airspeed follow the masses slowly (~37 s) and the linear glide-angle cost is
  #   flat beyond 10 deg, so without it a 40-60 deg transition starts with no signal;
  # * episodes of one segment (150 s, 600 steps) starting at a random switch (segment 0:
  #   holding the first equilibrium), from the previous segment's equilibrium: every
  #   episode is a transition, 4x as many per sample as the whole 600 s schedule.
  # * a control period of 1 s over the suites' plant step 0.25 s (dt 1, 4 RK4 substeps of
  #   0.25 s: the same plant; policy_interface: scored with it): each action moves the
  #   masses 4x as far, 150 decisions per episode instead of 600.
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
        # learning curve = the suite's `wind` condition: the whole schedule from t = 0
        eval_env_kwargs: {start_segment_range: null, episode_duration: null,
                          wind_speed_range: null}
        eval_freq: 100000
        eval_episodes: 1            # wind is deterministic: one episode is the whole story
  n_steps: 256                  # x 8 envs = 2048 samples per update (~14 episodes)
  batch_size: 256
  n_epochs: 10
  learning_rate: lin_1e-3
  gamma: 0.96                   # control period 1 s: horizon ~25 s; the trim cost is immediate
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  # exploration std e^-1.5 = 0.22 of the scale held 1 s: wider noise random-walks the
  # masses out of the envelope (measured at log_std_init -1 and dt 0.25: most early
  # episodes lost)
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-1.5)"

airship_gym/Airship6DOF-v0:
  n_envs: 8
  n_timesteps: !!float 2.0e6
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0}"
  # The glide block's task on the 6-DOF env (the env manual's learning arguments), trained
  # and scored in the suite's `wind` condition:
  # * action_scale: a = +-1 is U_y1 = +-0.2 m/s^2, U_y2 = +-0.05 m/s^2, U_b = +-2 kg/s^2,
  #   elevator +-5 deg, rudder +-20 deg (of the bounds +-5, +-5, +-50, +-20, +-20; pd-heading
  #   needs |U_y1| <= 0.12, |U_y2| <= 0.04, |U_b| <= 1, no elevator and the whole rudder in
  #   the turns): at the bounds uniform random actions leave the ballast travel in ~7
  #   steps (policy_interface: scored with the scales);
  # * the glide's reward kernels (1 deg, 0.05 m/s) and the trim cost (weight 1) with the
  #   heading: the step reward's heading term is flat beyond 20 deg, the turns are 30 deg;
  # * a control period of 1 s over the plant step 0.25 s (dt 1, 4 RK4 substeps: the same
  #   plant; policy_interface: scored with it).
  # * each episode in a mean wind of 0-0.5 m/s from any heading (at the suite's 155 deg
  #   below the forward horizontal): trained in the suite's `wind` alone, seed 0 flew it
  #   at 11 m and nominal at 94 m; with the wind's angle drawn too (0-90 deg), at 150-190 m
  #   after 2M steps (seeds 0, 1).
  env_kwargs:
    wind_speed: 0.5
    wind_speed_range: [0.0, 0.5]
    wind_heading_range_deg: [-180.0, 180.0]
    dt: 1.0
    substeps: 4
    action_scale: [0.2, 0.05, 2.0, 0.0873, 0.349]
    reward_angle_tolerance_deg: 1.0
    reward_speed_tolerance: 0.05
    reward_trim_weight: 1.0
  callback:
    - train.run.callbacks.SharedMetricsZooCallback:
        # learning curve = the suite's `wind` condition
        eval_env_kwargs: {wind_speed_range: null, wind_heading_range_deg: null}
        eval_freq: 100000
        eval_episodes: 1            # wind is deterministic: one episode is the whole story
  n_steps: 256                  # x 8 envs = 2048 samples per update
  batch_size: 256
  n_epochs: 10
  learning_rate: lin_1e-3
  gamma: 0.96                   # control period 1 s: horizon ~25 s, as the glide block
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-1.5)"
