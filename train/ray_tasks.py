"""Functions as Ray tasks, one CPU (and one torch thread) each, on a local instance or a cluster.

``address`` ``None`` starts a local Ray instance for the call (this machine's CPUs); ``"auto"``
or ``"ray://host:port"`` joins a running cluster (``ray start --head`` / ``ray start
--address=...``, docs/ray.md). A Ray session the caller already opened (``ray.init``) is used
as it is. The workers import this package, so every node needs it installed (same version).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

RUNTIME_ENV = {"env_vars": {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}}
"""One BLAS/torch thread per task: a task is one CPU."""


def ray_map(fn: Callable[..., Any], calls: Sequence[tuple[Any, ...]],
            address: str | None = None, num_cpus: float = 1) -> list[Any]:
    """``[fn(*args) for args in calls]``, each call a Ray task; results in order."""
    import ray

    opened = not ray.is_initialized()
    if opened:
        ray.init(address=address, runtime_env=RUNTIME_ENV, log_to_driver=False)
    try:
        task = ray.remote(num_cpus=num_cpus)(fn)
        return ray.get([task.remote(*args) for args in calls])
    finally:
        if opened:
            ray.shutdown()
