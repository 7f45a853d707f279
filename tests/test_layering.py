"""The package's layering: no import cycle among its modules, no env importing another env's
module, and the physics and task layers free of gymnasium."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("airship_gym", "baselines", "train")


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _top_level_imports(path: Path, known: set[str]) -> set[str]:
    """Package modules imported at module level (imports inside functions are lazy)."""
    tree = ast.parse(path.read_text())
    names: set[str] = set()
    for node in tree.body:
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
            names.update(f"{node.module}.{alias.name}" for alias in node.names)
    return {n for n in names if n in known}


def _graph() -> dict[str, set[str]]:
    files = [p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py")]
    known = {_module_name(p) for p in files}
    return {_module_name(p): _top_level_imports(p, known) - {_module_name(p)} for p in files}


def test_no_import_cycle() -> None:
    graph = _graph()
    # a package __init__ importing its own submodules is not a cycle of modules
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> None:
        state[node] = 1
        stack.append(node)
        for dep in sorted(graph.get(node, ())):
            if node.startswith(dep + ".") or dep.startswith(node + "."):
                continue  # package <-> its own submodule
            if state.get(dep) == 1:
                cycle = [*stack[stack.index(dep):], dep]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if dep not in state:
                visit(dep)
        stack.pop()
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node)


def test_no_env_imports_another_envs_module() -> None:
    graph = _graph()
    families = {"pvtol_track": "pvtol", "airship_glide": "glide", "airship_6dof": "sixdof"}

    def family(module: str) -> str | None:
        leaf = module.rsplit(".", 1)[-1]
        return next((f for prefix, f in families.items() if leaf.startswith(prefix)), None)

    for module, deps in graph.items():
        if not module.startswith("airship_gym.envs.") or family(module) is None:
            continue
        for dep in deps:
            if dep.startswith("airship_gym.envs.") and family(dep) not in (None, family(module)):
                pytest.fail(f"{module} imports {dep}, another env's module")


@pytest.mark.parametrize("layer", ["airship_gym.airship", "airship_gym.pvtol",
                                   "airship_gym.tasks", "airship_gym.jit",
                                   "airship_gym.elementwise", "airship_gym.metrics"])
def test_physics_and_task_layers_do_not_import_gymnasium(layer: str) -> None:
    for path in [p for p in ROOT.joinpath(*layer.split(".")).parent.rglob("*.py")
                 if _module_name(p).startswith(layer)]:
        tree = ast.parse(path.read_text())
        for node in tree.body:
            names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                     [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            assert not any(n.split(".")[0] == "gymnasium" for n in names), path
