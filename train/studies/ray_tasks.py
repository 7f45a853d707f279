"""Functions as Ray tasks, one CPU (and one torch thread) each, on a local instance or a cluster.

``address`` ``None`` starts a local Ray instance (``num_cpus`` of this machine, default all)
for the session; ``"auto"`` or ``"ray://host:port"`` joins a running cluster (``ray start
--head`` / ``ray start --address=...``, docs/ray.md). A Ray session the caller already opened
(``ray.init``) is used as it is. The workers import this package, so every node needs it
installed (same version). Files travel as :func:`pack` archives (bytes), so no node needs the
driver's file system.
"""

from __future__ import annotations

import contextlib
import io
import shutil
import tarfile
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

RUNTIME_ENV = {"env_vars": {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}}
"""One BLAS/torch thread per task: a task is one CPU."""


@contextlib.contextmanager
def ray_session(address: str | None = None, num_cpus: int | None = None) -> Iterator[Any]:
    """The ``ray`` module with a session open: the caller's, a cluster's or a local one."""
    try:
        import ray
    except ImportError:
        raise ValueError("--ray needs the 'cluster' extra: pip install -e '.[cluster]'") from None

    opened = not ray.is_initialized()
    if opened:
        # local: always a new instance (never a cluster already running here), no dashboard
        kwargs: dict[str, Any] = ({"address": address} if address else
                                  {"address": "local", "num_cpus": num_cpus,
                                   "include_dashboard": False})
        ray.init(runtime_env=RUNTIME_ENV, log_to_driver=False, **kwargs)
    try:
        yield ray
    finally:
        if opened:
            ray.shutdown()


def ray_map(fn: Callable[..., Any], calls: Sequence[tuple[Any, ...]],
            address: str | None = None, num_cpus: float = 1) -> list[Any]:
    """``[fn(*args) for args in calls]``, each call a Ray task; results in order."""
    with ray_session(address) as ray:
        task = ray.remote(num_cpus=num_cpus)(fn)
        return ray.get([task.remote(*args) for args in calls])


def pack(folder: str | Path, names: Sequence[str] | None = None) -> bytes:
    """``folder`` (or only its files ``names``) as a gzipped tar archive."""
    folder = Path(folder)
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w:gz") as tar:
        for name in names if names is not None else sorted(p.name for p in folder.iterdir()):
            tar.add(folder / name, arcname=name)
    return buf.getvalue()


def unpack(archive: bytes, folder: str | Path) -> Path:
    """Extract a :func:`pack` archive into ``folder`` (created)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    with tarfile.open(fileobj=io.BytesIO(archive), mode="r:gz") as tar:
        tar.extractall(folder, filter="data")
    return folder


def replace_folder(archive: bytes, folder: str | Path) -> None:
    """Make ``folder`` the archive's content (extracted beside it, then swapped in)."""
    folder = Path(folder)
    incoming = unpack(archive, folder.with_name(f".{folder.name}.incoming"))
    if folder.exists():
        old = folder.with_name(f".{folder.name}.old")
        shutil.rmtree(old, ignore_errors=True)
        folder.rename(old)
        incoming.rename(folder)
        shutil.rmtree(old)
    else:
        incoming.rename(folder)
