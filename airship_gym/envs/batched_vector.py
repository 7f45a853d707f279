"""Gymnasium scaffolding shared by the native batched vector envs.

:class:`BatchedVectorEnv` holds what :class:`~airship_gym.envs.pvtol_track_vector.
PVTOLTrackVectorEnv` and :class:`~airship_gym.envs.airship_glide_vector.AirshipGlideVectorEnv`
do alike: the per-env options (explicit per-env values, domain randomization), reset with
per-env seeds and ``reset_mask``, the autoreset bookkeeping of ``step`` for the three
:class:`~gymnasium.vector.AutoresetMode` modes (``final_obs`` / ``final_info``, ``_key``
masks), info scattering and the render of the first or of all sub-envs. A subclass supplies
the task through hooks: :meth:`~BatchedVectorEnv._reset_states` (the reset option of a start
state), :meth:`~BatchedVectorEnv._start` ((re)start sub-envs), :meth:`~BatchedVectorEnv.
_advance` (the batched physics step, reward, termination and truncation),
:meth:`~BatchedVectorEnv._trace_point` and :meth:`~BatchedVectorEnv._sync_renderer`.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv

from airship_gym.validation import (
    MAX_NUM_ENVS,
    check_actions,
    check_bool,
    check_int,
    check_mapping,
    check_options,
    check_seed,
    check_sequence,
    check_vector,
)

MAX_THREADS = 256
"""Threads of a vector env's step (``num_threads``; more than the cores only slows it)."""


def parse_autoreset_mode(autoreset_mode: AutoresetMode | str) -> AutoresetMode:
    """An ``AutoresetMode`` from itself, its value or its name (case-insensitive)."""
    modes = {m.value.lower(): m for m in AutoresetMode}
    modes.update({m.name.lower(): m for m in AutoresetMode})
    key = autoreset_mode.value if isinstance(autoreset_mode, AutoresetMode) else autoreset_mode
    if str(key).lower() not in modes:
        raise ValueError(
            f"autoreset_mode must be one of {sorted(m.name.lower() for m in AutoresetMode)}"
            f", got {autoreset_mode!r}"
        )
    return modes[str(key).lower()]


def sub_env_seeds(seed: int | Sequence[int | None] | None, n: int) -> list[int | None]:
    """Per-sub-env seeds of ``reset(seed=...)``: ``seed + i`` for an int, or the list."""
    if seed is None:
        return [None] * n
    if not isinstance(seed, (list, tuple, np.ndarray)):
        first = check_seed("seed", seed)
        return [first + i for i in range(n)]
    seeds = check_sequence("seed", seed)
    seeds = [None if s is None else check_seed(f"seed[{i}]", s) for i, s in enumerate(seeds)]
    if len(seeds) != n:
        raise ValueError(f"seed holds {len(seeds)} values for {n} envs")
    return seeds


def read_only_view(array: np.ndarray) -> np.ndarray:
    """A view of ``array`` that cannot be written through: what the vector envs return for an
    array they keep (the env still writes ``array``; no copy is made)."""
    view = array.view()
    view.flags.writeable = False
    return view


def _references(arrays: tuple[np.ndarray, ...]) -> int:
    """The largest ``sys.getrefcount`` of the arrays, as seen from here."""
    return max(map(sys.getrefcount, arrays))


class OutputBuffers:
    """The output arrays of a vector env's step, reused once nothing else refers to them.

    :meth:`take` returns a set of arrays (``specs``: one ``(shape, dtype)`` each) that only
    this object refers to (no array the env returned, no view of one, not the env's state)
    or a new set: a later step never overwrites an array already returned, and a caller that
    drops the outputs (a rollout that copies them, a benchmark) gets the same memory back
    instead of new blocks, which numpy's allocator hands back to the operating system and
    faults in again page by page. The step must write every element of the set.
    """

    def __init__(self, specs: Sequence[tuple[tuple[int, ...], Any]], keep: int = 3) -> None:
        self._specs = list(specs)
        self._keep = keep
        self._sets: list[tuple[np.ndarray, ...]] = []
        self._free_count: int | None = None  # the references of an array of a free set

    def take(self) -> list[np.ndarray]:
        """A free set of output arrays (contents undefined; a new list: holding it holds
        them)."""
        for arrays in self._sets:
            if _references(arrays) <= self._free_count:  # type: ignore[operator]
                return list(arrays)
        arrays = tuple(np.empty(shape, dtype=dtype) for shape, dtype in self._specs)
        if self._free_count is None:
            self._free_count = _references(arrays)
        if len(self._sets) >= self._keep:
            self._sets.pop(0)  # all held outside: the oldest is left to its holders
        self._sets.append(arrays)
        return list(arrays)


def with_masks(info: dict[str, Any], keys: Sequence[str], m: int) -> dict[str, Any]:
    """``info`` with the ``_key`` mask of every key (all ``m`` rows set), gymnasium's
    convention for a batched info."""
    mask = np.ones(m, dtype=bool)
    for key in keys:
        info["_" + key] = mask
    return info


def reset_indices(options: dict[str, Any], n: int, started: bool) -> np.ndarray | None:
    """Indices of ``options.pop("reset_mask")`` (None: all envs), validated."""
    mask = options.pop("reset_mask", None)
    if mask is None:
        return None
    mask = np.asarray(mask)
    if mask.shape != (n,) or mask.dtype != np.bool_ or not mask.any():
        raise ValueError(f"reset_mask must be a bool array of shape ({n},), not all False")
    if not started:
        raise RuntimeError("call reset() without reset_mask first")
    return np.flatnonzero(mask)


def per_env_values(
    name: str, value: Any, num_envs: int, options: Mapping[str, int]
) -> list[Any] | None:
    """``value`` split per env when it holds one entry per env, else None (shared).

    ``options[name]`` is the length of one value: 0 a scalar, -1 a sequence of any length.
    """
    if value is None or isinstance(value, (str, bytes)) or not np.iterable(value):
        return None  # a shared value (the single env validates it)
    rows = list(value)
    width = options[name]
    if not rows or (width and np.ndim(rows[0]) == 0):
        return None  # one sequence shared by all envs
    if len(rows) != num_envs:
        raise ValueError(f"{name} holds {len(rows)} per-env values for {num_envs} envs")
    if not width:
        return rows  # each validated by its sub-env's single env
    return [tuple(r) if isinstance(r, (list, tuple, np.ndarray)) else r for r in rows]


def draw_randomization(
    config: Mapping[str, Any], num_envs: int, seed: int | None, options: Mapping[str, int]
) -> dict[str, list[Any]]:
    """Per-env values drawn uniformly from ``{option: (low, high)}`` (vectors element-wise)."""
    check_mapping("domain_randomization", config)
    if seed is not None:
        check_int("domain_randomization_seed", seed, 0, 2**63 - 1)
    rng = np.random.default_rng(seed)
    drawn: dict[str, list[Any]] = {}
    for name in sorted(config):
        if name not in options:
            raise ValueError(
                f"domain_randomization: {name!r} cannot vary per env; allowed: "
                f"{sorted(options)}"
            )
        low, high = randomization_bounds(name, config[name])
        width = options[name]
        if width < 0:  # a sequence of any length: the bounds' length
            width = max(1, int(np.prod(np.broadcast_shapes(low.shape, high.shape))))
        shape = (num_envs, width) if width else (num_envs,)
        if np.any(high < low) or np.broadcast_shapes(low.shape, high.shape) not in {(), shape[1:]}:
            raise ValueError(f"domain_randomization[{name!r}] must be (low, high), low <= high")
        values = rng.uniform(low, high, size=shape).tolist()
        drawn[name] = [tuple(v) for v in values] if width else values
    return drawn


def randomization_bounds(name: str, value: Any) -> tuple[np.ndarray, np.ndarray]:
    """``domain_randomization[name]`` as ``(low, high)`` arrays: each a finite number or a
    sequence of finite numbers (``ValueError``/``TypeError`` naming the entry)."""
    field = f"domain_randomization[{name!r}]"
    pair = check_sequence(field, value)
    if len(pair) != 2:
        raise ValueError(f"{field} must be (low, high), got {value!r}")
    bounds = []
    for label, b in zip(("low", "high"), pair, strict=True):
        if np.ndim(b) == 0:
            bounds.append(np.array(check_vector(f"{field} {label}", [b], 1)[0]))
        else:
            bounds.append(np.array(check_vector(f"{field} {label}", b, len(b))))
    return bounds[0], bounds[1]


class BatchedVectorEnv(VectorEnv):
    """A ``VectorEnv`` of ``num_envs`` copies of :attr:`single_env_class` stepped as arrays.

    A subclass builds its conditions, spaces and state arrays in :meth:`_build` (from
    ``_shared_kwargs`` and ``_per_env_kwargs``; ``_x``, ``_k`` and ``_obs`` at least:
    ``reset`` with ``reset_mask`` returns ``_obs``) and implements the other hooks. Info keys
    are :attr:`_info_keys`; every info array is batched along the first axis with its
    ``_key`` mask.
    """

    single_env_class: ClassVar[type[gym.Env]]
    """The single env of a sub-env (``single_env_class(**vec.env_kwargs(i))``)."""
    per_env_options: ClassVar[Mapping[str, int]]
    """Single-env options that may differ between sub-envs: name to length of one value."""
    _info_keys: ClassVar[tuple[str, ...]]
    _trace_attr: ClassVar[str]
    """The renderer's attribute holding its flown trace (a list of points)."""
    _info_rows_writable: ClassVar[bool] = True
    _reset_options: ClassVar[tuple[str, ...]] = ()
    """The ``reset`` option keys besides ``reset_mask`` (others are refused)."""
    """Whether the info arrays of :meth:`_advance` may be written (else copied first)."""

    def __init__(
        self,
        num_envs: int = 1,
        *,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        domain_randomization: Mapping[str, Sequence[Any]] | None = None,
        domain_randomization_seed: int | None = 0,
        render_mode: str | None = None,
        render_all: bool = False,
        num_threads: int | None = 1,
        **env_kwargs: Any,
    ) -> None:
        """Validate the vector arguments, split ``env_kwargs`` into shared and per-env, then
        :meth:`_build` the task."""
        self.num_envs = n = check_int("num_envs", num_envs, 1, MAX_NUM_ENVS)
        self.num_threads = (os.cpu_count() or 1) if num_threads is None else check_int(
            "num_threads", num_threads, 1, MAX_THREADS)
        self._pool: ThreadPoolExecutor | None = None
        self.autoreset_mode = parse_autoreset_mode(autoreset_mode)
        self.metadata = {**self.metadata, "autoreset_mode": self.autoreset_mode}
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be one of {self.metadata['render_modes']}, got {render_mode!r}"
            )
        self.render_mode = render_mode
        if "render_mode" in env_kwargs:
            raise ValueError("pass render_mode to the vector env only")

        # per-env options: explicit per-env values, then randomized ones
        options = self.per_env_options
        per_env: dict[str, list[Any]] = {}
        shared = dict(env_kwargs)
        for name in options:
            values = per_env_values(name, shared.get(name), n, options)
            if values is not None:
                per_env[name] = values
                shared.pop(name)
        for name, values in draw_randomization(
            domain_randomization or {}, n, domain_randomization_seed, options
        ).items():
            if name in per_env:
                raise ValueError(f"{name} is given per env and in domain_randomization")
            shared.pop(name, None)
            per_env[name] = values
        self._shared_kwargs = shared
        self._per_env_kwargs = per_env
        self._rngs: list[np.random.Generator | None] = [None] * n
        self._autoreset = np.zeros(n, dtype=bool)
        self._started = False
        self.render_all = check_bool("render_all", render_all)
        self._renderers: dict[int, Any] = {}
        self._build()
        if render_mode is not None:  # the frame timing of the sub-envs' (the first's)
            timing = ("render_fps", "render_every", "render_speedup")
            first = self._renderer(0)
            self.metadata.update({k: first.metadata[k] for k in timing if k in first.metadata})

    # ------------------------------------------------------------------ conditions
    def env_kwargs(self, i: int) -> dict[str, Any]:
        """Single-env kwargs of sub-env ``i`` (``single_env_class(**vec.env_kwargs(i))``)."""
        if not 0 <= i < self.num_envs:
            raise IndexError(f"sub-env index {i} out of range for {self.num_envs} envs")
        return {**self._shared_kwargs, **{k: v[i] for k, v in self._per_env_kwargs.items()}}

    def sub_env(self, i: int) -> Any:
        """A single env with sub-env ``i``'s conditions (e.g. to build a baseline from)."""
        return self.single_env_class(**self.env_kwargs(i))

    def _condition_envs(self, template: gym.Env) -> list[gym.Env]:
        """A validated single env per sub-env, the single source of its parameters:
        ``template`` (built from the shared kwargs) for all when no option differs, else one
        per distinct kwargs (sub-envs of equal kwargs share one object: one condition of the
        task tables)."""
        if not self._per_env_kwargs:
            return [template] * self.num_envs
        distinct: dict[str, gym.Env] = {}
        configs = []
        for i in range(self.num_envs):
            kw = self.env_kwargs(i)
            key = repr(sorted(kw.items()))
            if key not in distinct:
                distinct[key] = self.single_env_class(**kw)
            configs.append(distinct[key])
        return configs

    # ------------------------------------------------------------------ hooks
    def _build(self) -> None:
        """The sub-envs' conditions, spaces and state arrays (called by ``__init__``)."""
        raise NotImplementedError

    def _reset_states(self, options: dict[str, Any], idx: np.ndarray) -> np.ndarray | None:
        """The (num_envs, dim) start states an option of ``reset`` asks for (None: none)."""
        raise NotImplementedError

    def _start(
        self, idx: np.ndarray, states: np.ndarray | None, copy: bool = True
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """(Re)start sub-envs ``idx`` (from ``states[idx]`` if given); their obs and info.

        ``copy=False`` (from ``step``) allows writing into the current state arrays.
        """
        raise NotImplementedError

    def _advance(
        self, a: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Step every sub-env with validated float64 actions ``a`` (not yet clipped); update
        the state arrays and return obs, reward, terminated, truncated and info."""
        raise NotImplementedError

    def _trace_point(self, i: int) -> tuple[Any, Any]:
        """The point of sub-env ``i``'s current state its renderer traces."""
        raise NotImplementedError

    def _sync_renderer(self, r: Any, i: int) -> None:
        """Set renderer ``r`` to sub-env ``i``'s current state."""
        raise NotImplementedError

    # ------------------------------------------------------------------ core
    def _restarted(
        self, idx: np.ndarray, states: np.ndarray | None, copy: bool = True
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """:meth:`_start` and the renderers' traces of ``idx`` begun anew."""
        obs, info = self._start(idx, states, copy)
        self._restart_traces(idx)
        return obs, info

    def _restart_traces(self, idx: np.ndarray) -> None:
        """Begin the renderers' traces of sub-envs ``idx`` anew (they were just reset)."""
        for i in idx.tolist():
            if i in self._renderers:
                setattr(self._renderers[i], self._trace_attr, [self._trace_point(i)])

    def _run_rows(self, kernel: Callable[..., None], args: tuple[Any, ...]) -> None:
        """``kernel(lo, hi, *args)`` (a compiled pass over rows ``lo <= i < hi`` that
        releases the GIL) over all rows: on the calling thread, or split into
        :attr:`num_threads` consecutive ranges run at once, the first on the calling thread."""
        n, threads = self.num_envs, self.num_threads
        if threads == 1:
            kernel(0, n, *args)
            return
        if self._pool is None:
            self._pool = ThreadPoolExecutor(threads - 1, thread_name_prefix="airship_gym-rows")
        bounds = [c * n // threads for c in range(threads + 1)]
        futures = [self._pool.submit(kernel, bounds[c], bounds[c + 1], *args)
                   for c in range(1, threads)]
        try:
            kernel(0, bounds[1], *args)
        finally:  # the other ranges write into the same arrays: wait for them in any case
            for f in futures:
                f.result()

    def _restarts_in_advance(self) -> bool:
        """True when :meth:`_advance` itself restarts the sub-envs flagged for a next-step
        autoreset (their outputs are then the reset ones: obs, reward 0, not done, info):
        the compiled passes do, in next-step mode."""
        return self.autoreset_mode == AutoresetMode.NEXT_STEP

    def reset(
        self, *, seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset all sub-envs (or ``options["reset_mask"]``); sub-env ``i`` gets ``seed + i``."""
        n = self.num_envs
        seeds = sub_env_seeds(seed, n)
        super().reset(seed=seeds[0] if isinstance(seed, (int, np.integer)) else None)
        options = check_options(options, ("reset_mask", *self._reset_options))
        masked = reset_indices(options, n, self._started)
        idx = np.arange(n) if masked is None else masked
        states = self._reset_states(options, idx)
        for i in idx.tolist():
            if seeds[i] is not None or self._rngs[i] is None:
                self._rngs[i] = seeding.np_random(seeds[i])[0]
        self._autoreset[idx] = False
        obs, info = self._restarted(idx, states)
        self._started = True
        if masked is None:
            return obs, info
        return self._obs.copy(), self._scatter_info(idx, info)

    def _scatter_info(self, idx: np.ndarray, part: dict[str, Any]) -> dict[str, Any]:
        """Batched info with ``part``'s rows at ``idx`` (other envs masked out)."""
        n = self.num_envs
        info: dict[str, Any] = {}
        mask = np.zeros(n, dtype=bool)
        mask[idx] = True
        for key in self._info_keys:
            v = np.asarray(part[key])
            full = np.zeros((n, *v.shape[1:]), dtype=v.dtype)
            full[idx] = v
            info[key] = full
            info["_" + key] = mask
        return info

    def _restart_in_step(self, idx: np.ndarray, info: dict[str, Any]) -> None:
        """Restart sub-envs ``idx`` inside ``step``; their info rows become the reset ones."""
        _, r_info = self._restarted(idx, None, copy=False)
        for key in self._info_keys:
            if not self._info_rows_writable or not info[key].flags.writeable:
                info[key] = np.array(info[key])
            info[key][idx] = r_info[key]

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if not self._started:
            raise RuntimeError("call reset() before step()")
        n = self.num_envs
        shape = (n, *self.single_action_space.shape)  # type: ignore[misc]
        a = check_actions("actions", actions, shape)
        if self.autoreset_mode == AutoresetMode.DISABLED and self._autoreset.any():
            raise RuntimeError("autoreset_mode is disabled: reset the finished envs first")
        obs, reward, terminated, truncated, info = self._advance(a)
        for i, r in self._renderers.items():
            getattr(r, self._trace_attr).append(self._trace_point(i))

        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            if self._restarts_in_advance():  # restarted there: their traces begin anew
                if self._renderers:
                    self._restart_traces(np.flatnonzero(self._autoreset))
            elif (idx := np.flatnonzero(self._autoreset)).size:
                self._autoreset[idx] = False
                self._restart_in_step(idx, info)
                obs = self._obs
                reward[idx] = 0.0
                terminated[idx] = False
                truncated[idx] = False
            self._autoreset = terminated | truncated
        elif self.autoreset_mode == AutoresetMode.SAME_STEP:
            idx = np.flatnonzero(terminated | truncated)
            if idx.size:
                final_obs = np.full(n, None, dtype=object)
                for i in idx.tolist():
                    final_obs[i] = obs[i].copy()
                info["final_info"] = self._scatter_info(
                    idx, {key: np.asarray(info[key])[idx] for key in self._info_keys}
                )
                info["final_obs"] = final_obs
                info["_final_info"] = info["_final_obs"] = np.isin(np.arange(n), idx)
                self._restart_in_step(idx, info)
                obs = self._obs
        else:
            self._autoreset = terminated | truncated
        return obs, reward, terminated, truncated, info

    # ------------------------------------------------------------------ rendering
    def render(self) -> tuple[np.ndarray, ...] | None:
        """Frames (``rgb_array``) of the first sub-env, or of all with ``render_all``."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode=...")
            return None
        if not self._started:
            return None
        frames = []
        for i in range(self.num_envs if self.render_all else 1):
            r = self._renderer(i)
            if not getattr(r, self._trace_attr):
                setattr(r, self._trace_attr, [self._trace_point(i)])
            self._sync_renderer(r, i)
            frames.append(r.render())
        return tuple(frames)

    def _renderer(self, i: int) -> Any:
        """The single env that draws sub-env ``i``'s frames (built on first use; its trace
        begins at the next reset of ``i``)."""
        r = self._renderers.get(i)
        if r is None:
            r = self._renderers[i] = self.single_env_class(**self.env_kwargs(i),
                                                           render_mode="rgb_array")
        return r

    def close_extras(self, **kwargs: Any) -> None:
        for r in self._renderers.values():
            r.close()
        self._renderers = {}
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None
