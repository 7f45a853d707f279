"""The package's layering, read from every import statement at any depth (module level and
inside functions): the layers are the rows of the README's Layout table, lowest first, and
no module imports one of a later row (a higher layer); no import cycle; no env importing
another env's module; the physics and task layers free of gymnasium."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("airship_gym", "baselines", "train")


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _files() -> list[Path]:
    return sorted(p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py"))


def _imports(path: Path) -> list[tuple[str, int]]:
    """``(imported name, line)`` of every import statement of ``path`` at any depth;
    ``from a import b`` gives ``a.b`` (a submodule, or a name of ``a``: the caller keeps the
    longest known module), relative imports resolved."""
    module = _module_name(path)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found += [(alias.name, node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parent = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*parent, *([base] if base else [])])
            found += [(f"{base}.{alias.name}", node.lineno) for alias in node.names]
    return found


def _known(name: str, known: set[str]) -> str | None:
    """The longest prefix of ``name`` that is a module of the packages."""
    parts = name.split(".")
    for n in range(len(parts), 0, -1):
        if ".".join(parts[:n]) in known:
            return ".".join(parts[:n])
    return None


def _graph() -> dict[str, dict[str, int]]:
    """Module -> {imported package module: first line}."""
    files = _files()
    known = {_module_name(p) for p in files}
    graph: dict[str, dict[str, int]] = {}
    for p in files:
        edges: dict[str, int] = {}
        for name, line in _imports(p):
            dep = _known(name, known)
            if dep and dep != _module_name(p):
                edges.setdefault(dep, line)
        graph[_module_name(p)] = edges
    return graph


def readme_layers(readme: str) -> list[tuple[str, list[str]]]:
    """The Layout table's rows, lowest layer first: each its name and repository paths (a
    directory ends with ``/``; a path outside the packages is a sibling of the row's previous
    path, as in ``airship_gym/evaluation.py``, ``suites.py``)."""
    section = readme.split("\n## Layout", 1)[1].split("\n## ", 1)[0]
    rows = [line for line in section.splitlines() if line.startswith("|")][2:]
    assert rows, "README's Layout section has no table"
    layers = []
    for row in rows:
        cells = [c.strip() for c in row.strip("|").split("|")]
        paths, folder = [], ""
        for token in re.findall(r"`([^`]+)`", cells[1]):
            if not token.endswith((".py", "/")):
                continue
            if token.split("/")[0] not in PACKAGES:
                token = folder + token
            parent = token.rstrip("/").rpartition("/")[0]
            folder = parent + "/" if parent else ""
            paths.append(token)
        layers.append((cells[0], paths))
    return layers


def _layer_of() -> dict[str, int]:
    """Module -> index of its layer (the most specific path of the table that holds it)."""
    layers = readme_layers((ROOT / "README.md").read_text(encoding="utf-8"))
    entries = [(path, i) for i, (_, paths) in enumerate(layers) for path in paths]
    for path, _ in entries:
        assert (ROOT / path).exists(), f"README's Layout table names {path!r}, which is absent"
    of = {}
    for p in _files():
        rel = p.relative_to(ROOT).as_posix()
        hits = [(len(path), i) for path, i in entries
                if rel == path or (path.endswith("/") and rel.startswith(path))]
        assert hits, f"{rel} is in no layer of README's Layout table"
        of[_module_name(p)] = max(hits)[1]
    return of


def test_readme_layout_table_is_parsed_with_relative_paths() -> None:
    text = ("\n## Layout\n\n| layer | modules |\n| --- | --- |\n"
            "| a | `airship_gym/jit.py` (numba), `elementwise.py` |\n"
            "| b | `airship_gym/airship/glide_path.py`, `path_3d.py`, `airship_gym/envs/`, "
            "`step_info.py` |\n| c | `airship_gym/evaluation.py`, `reproduction/` |\n\n## Next\n")
    assert readme_layers(text) == [
        ("a", ["airship_gym/jit.py", "airship_gym/elementwise.py"]),
        ("b", ["airship_gym/airship/glide_path.py", "airship_gym/airship/path_3d.py",
               "airship_gym/envs/", "airship_gym/step_info.py"]),
        ("c", ["airship_gym/evaluation.py", "airship_gym/reproduction/"])]


def test_imports_at_any_depth_are_read(tmp_path: Path) -> None:
    src = ROOT / "airship_gym" / "_probe_for_test.py"
    assert not src.exists()
    src.write_text("import os\n\ndef f():\n    from airship_gym.wind import WindModel\n"
                   "    from . import jit\n    import train.studies.tune\n", encoding="utf-8")
    try:
        names = [n for n, _ in _imports(src)]
    finally:
        src.unlink()
    assert names == ["os", "airship_gym.wind.WindModel", "airship_gym.jit", "train.studies.tune"]


def test_every_import_respects_the_readme_layers() -> None:
    of = _layer_of()
    layers = readme_layers((ROOT / "README.md").read_text(encoding="utf-8"))
    upward = [f"{m} ({layers[of[m]][0]}) imports {d} ({layers[of[d]][0]}) at line {line}"
              for m, deps in sorted(_graph().items()) for d, line in sorted(deps.items())
              if of[d] > of[m]]
    assert not upward, "imports from a higher layer:\n" + "\n".join(upward)


def test_no_import_cycle() -> None:
    graph = _graph()
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> None:
        state[node] = 1
        stack.append(node)
        for dep in sorted(graph.get(node, ())):
            if node.startswith(dep + ".") or dep.startswith(node + "."):
                continue  # a package <-> its own submodule is not a cycle of modules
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
                                   "airship_gym.elementwise", "airship_gym.metrics",
                                   "airship_gym.output", "airship_gym.validation"])
def test_physics_and_task_layers_do_not_import_gymnasium(layer: str) -> None:
    for path in [p for p in _files() if _module_name(p).startswith(layer)]:
        names = [n for n, _ in _imports(path)]
        assert not any(n.split(".")[0] == "gymnasium" for n in names), path
