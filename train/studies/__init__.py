"""Studies of many training runs and the documents they write: the training benchmark (local
runner or Ray), the hyperparameter search, the PVTOL task-design ablation and their reports.
Each training is an ``airship-gym train`` subprocess (:mod:`~train.studies.launcher`)."""
