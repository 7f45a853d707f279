"""Loading saved stable-baselines3 models as :class:`airship_gym.policy.Policy` objects."""

from __future__ import annotations

from pathlib import Path
from typing import Any

ALGORITHMS = ("ppo", "sac")


def load_model_policy(path: str, env: Any = None, algo: str | None = None, **_: Any) -> Any:
    """Load an SB3 model zip (PPO or SAC, from ``algo`` or the file name) as a policy.

    Raises ``ValueError`` for a missing, unreadable or unknown model file.
    """
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"policy {path!r} is neither a baseline name nor a model file")
    try:
        import stable_baselines3 as sb3
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise ValueError("loading a model needs the 'train' extra (stable-baselines3)") from exc
    names = [algo.lower()] if algo else [a for a in ALGORITHMS if a in p.name.lower()] or list(
        ALGORITHMS
    )
    errors = []
    for name in names:
        if name not in ALGORITHMS:
            raise ValueError(f"algo must be one of {list(ALGORITHMS)}, got {algo!r}")
        try:
            return getattr(sb3, name.upper()).load(str(p), device="cpu")
        except Exception as exc:
            errors.append(f"{name}: {exc}")
    raise ValueError(f"could not load model {path!r}: " + "; ".join(errors))
