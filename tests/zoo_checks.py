"""What RL Zoo's experiment manager makes of a hyperparameter file (shared by test modules)."""

from argparse import Namespace
from pathlib import Path


def zoo_hyperparams(algo: str, env_id: str, config: str | Path):
    """Zoo's manager, the SB3 constructor kwargs, env wrapper and callbacks it builds."""
    from rl_zoo3.exp_manager import ExperimentManager

    manager = ExperimentManager(Namespace(), algo, env_id, "/nonexistent-zoo-logs",
                                config=str(config))
    hyperparams, _ = manager.read_hyperparameters()
    kwargs, wrapper, callbacks, _ = manager._preprocess_hyperparams(hyperparams)
    return manager, kwargs, wrapper, callbacks


def accepted_by(algo: str, kwargs: dict) -> set:
    """Keys of ``kwargs`` the SB3 class of ``algo`` does not take (empty when all are)."""
    import inspect

    import stable_baselines3 as sb3

    return set(kwargs) - set(inspect.signature(getattr(sb3, algo.upper()).__init__).parameters)
