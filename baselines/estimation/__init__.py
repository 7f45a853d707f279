"""State estimation in front of the baselines: extended Kalman filters on the envs' own models.

The coming realistic plants measure their state through sensors (white noise, a bias, a
delay, a rate below the control rate); the model-based baselines keep the nominal model and
read a state. An estimator rebuilds that state from the measurements and the controls:

* :mod:`~baselines.estimation.kalman` -- the filter: the model protocol (a ``NamedTuple``
  naming its compiled step and channels), finite-difference Jacobians, predict / update
  (Joseph's form), measurement and input delays, :class:`~baselines.estimation.kalman.
  ExtendedKalmanFilter` and the linear Kalman filter as its special case;
* :mod:`~baselines.estimation.design` -- a filter's configuration: measured channels and
  their stds (:class:`~baselines.estimation.design.Sensors`), process noise, prior, delays
  (:class:`~baselines.estimation.design.EstimatorDesign`);
* :mod:`~baselines.estimation.pvtol`, :mod:`~baselines.estimation.glide`,
  :mod:`~baselines.estimation.sixdof` -- each env's model record, channel catalogue, default
  sensors and noise (``*_design``, ``design_for(policy, env)``) and the env's observation of
  an estimate (``Observation``);
* :mod:`~baselines.estimation.policy` -- :class:`~baselines.estimation.policy.EstimatedPolicy`,
  a baseline acting on measurements;
* :mod:`~baselines.estimation.simulation` -- simulated sensors and an estimator-in-the-loop
  episode, until the envs measure themselves.
"""
