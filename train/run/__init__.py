"""One training run: its configuration (:mod:`~train.run.config`, RL Zoo's file format in
:mod:`~train.run.zoo_format`), the run itself (:mod:`~train.run.training`), its callbacks and
the residual wrapper. ``airship-gym train`` is its command line."""
