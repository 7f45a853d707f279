"""RL Baselines3 Zoo's hyperparameter format, read into the flat keys of :mod:`train.run.config`.

Zoo writes a few values as Python source that it ``eval``-s: ``normalize`` (``"{'norm_obs':
True}"`` or ``"dict(norm_obs=True)"``, or a plain bool / mapping) and ``policy_kwargs``
(``"dict(net_arch=[64, 64], activation_fn=nn.Tanh)"``). :func:`python_value` reads the same
text without ``eval``: literals, ``dict(...)`` calls and ``nn.<Activation>`` names (kept as
our lower-case names, so a config stays JSON for ``run.json``). ``callback`` and
``env_wrapper`` entries (``module.Class`` or ``{module.Class: {kwargs}}``) are matched to our
evaluation callback and residual wrapper.
"""

from __future__ import annotations

import ast
from typing import Any

from airship_gym.models import ZOO_EARLIER_RESIDUAL_WRAPPER, ZOO_RESIDUAL_WRAPPER, zoo_residual

EVAL_CALLBACK = "train.run.callbacks.SharedMetricsZooCallback"
EARLIER_NAMES = {"train.callbacks.SharedMetricsZooCallback": EVAL_CALLBACK,
                 ZOO_EARLIER_RESIDUAL_WRAPPER: ZOO_RESIDUAL_WRAPPER}
"""Module paths of our callback and wrapper in files of earlier versions (a tune study's
``best.yml``), read as the current ones."""
ACTIVATION_NAMES = {"Tanh": "tanh", "ReLU": "relu", "ELU": "elu", "LeakyReLU": "leaky_relu",
                    "GELU": "gelu"}
"""``torch.nn`` class -> the name :func:`train.run.config.sb3_kwargs` resolves."""


def _node_value(node: ast.AST) -> Any:
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "dict":
        if node.args:
            raise ValueError("dict(...) with positional arguments is not supported")
        return {kw.arg: _node_value(kw.value) for kw in node.keywords}
    if isinstance(node, ast.Dict):
        return {_node_value(k): _node_value(v) for k, v in zip(node.keys, node.values, strict=True)}
    if isinstance(node, (ast.List, ast.Tuple)):
        return [_node_value(e) for e in node.elts]
    if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
            and node.value.id == "nn" and node.attr in ACTIVATION_NAMES):
        return ACTIVATION_NAMES[node.attr]
    return ast.literal_eval(node)


def python_value(value: Any) -> Any:
    """A zoo value written as Python source (a string) as plain data; other values as given."""
    if not isinstance(value, str):
        return value
    try:
        return _node_value(ast.parse(value.strip(), mode="eval").body)
    except (SyntaxError, ValueError) as exc:
        raise ValueError(f"cannot read {value!r} as RL Zoo writes it: {exc}") from None


def entries(value: Any) -> list[tuple[str, dict[str, Any]]]:
    """``callback`` / ``env_wrapper`` value -> ``[(class path, kwargs), ...]``."""
    if value is None:
        return []
    out = []
    for item in value if isinstance(value, list) else [value]:
        if isinstance(item, dict):
            if len(item) != 1:
                raise ValueError(f"a callback/env_wrapper entry names one class, got {item}")
            (name, kwargs), = item.items()
            out.append((EARLIER_NAMES.get(name, name), dict(kwargs or {})))
        else:
            out.append((EARLIER_NAMES.get(str(item), str(item)), {}))
    return out


def _only(key: str, value: Any, known: str) -> dict[str, Any]:
    """The kwargs of class ``known`` in entry list ``value`` (``{}`` if absent)."""
    found: dict[str, Any] = {}
    for name, kwargs in entries(value):
        if name != known:
            raise ValueError(f"{key}: {name!r} is not supported by airship-gym train (only "
                             f"{known}); train with rl_zoo3 for other classes")
        found = kwargs
    return found


def flatten(block: dict[str, Any]) -> dict[str, Any]:
    """A zoo block as the flat run keys and SB3 arguments of
    :func:`train.run.config.build_config`."""
    hp = dict(block)
    out: dict[str, Any] = {}
    if "normalize" in hp:
        norm = python_value(hp.pop("normalize"))
        out["normalize"] = bool(norm)
        if isinstance(norm, dict):
            out["normalize_kwargs"] = norm
    if isinstance(hp.get("policy_kwargs"), str):
        hp["policy_kwargs"] = python_value(hp["policy_kwargs"])
    for k, v in _only("callback", hp.pop("callback", None), EVAL_CALLBACK).items():
        out[k] = v
    wrapper = hp.pop("env_wrapper", None)
    _only("env_wrapper", wrapper, ZOO_RESIDUAL_WRAPPER)
    residual = zoo_residual(wrapper)
    if residual:
        out.update({f"residual_{k}": v for k, v in residual.items()})
    return {**hp, **out}
