"""Lines of code and of docstrings per module (the manual is the env class's docstring), at
the working tree or at a git revision:

    python scripts/module_lines.py [--rev REV] [PATH ...]   # default: airship_gym/envs, tasks

Code lines are the non-blank lines outside docstrings and comments.
"""

from __future__ import annotations

import argparse
import ast
import io
import subprocess
import tokenize
from pathlib import Path

DEFAULT = ("airship_gym/envs", "airship_gym/tasks")


def _files(paths: list[str], rev: str | None) -> list[str]:
    if rev is None:
        return sorted(str(f) for p in paths for f in
                      ([Path(p)] if p.endswith(".py") else Path(p).glob("*.py")))
    out = subprocess.run(["git", "ls-tree", "-r", "--name-only", rev, "--", *paths],
                         capture_output=True, text=True, check=True).stdout
    return sorted(f for f in out.split() if f.endswith(".py"))


def _source(path: str, rev: str | None) -> str:
    if rev is None:
        return Path(path).read_text()
    return subprocess.run(["git", "show", f"{rev}:{path}"], capture_output=True, text=True,
                          check=True).stdout


def count(source: str) -> tuple[int, int]:
    """(code lines, docstring lines) of a module's source."""
    doc_lines: set[int] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(
                    getattr(body[0], "value", None), ast.Constant) and isinstance(
                    body[0].value.value, str):
                doc_lines.update(range(body[0].lineno, body[0].end_lineno + 1))
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant) and isinstance(
                node.value.value, str):  # attribute docstrings
            doc_lines.update(range(node.lineno, node.end_lineno + 1))
    code: set[int] = set()
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type in (tokenize.COMMENT, tokenize.NL, tokenize.NEWLINE, tokenize.INDENT,
                        tokenize.DEDENT, tokenize.ENDMARKER):
            continue
        for line in range(tok.start[0], tok.end[0] + 1):
            if line not in doc_lines:
                code.add(line)
    return len(code), len(doc_lines)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rev", help="a git revision (default: the working tree)")
    parser.add_argument("paths", nargs="*", default=list(DEFAULT))
    args = parser.parse_args(argv)
    total = [0, 0]
    print("| module | code lines | docstring lines |\n| --- | ---: | ---: |")
    for f in _files(args.paths, args.rev):
        c, d = count(_source(f, args.rev))
        total[0] += c
        total[1] += d
        print(f"| `{f}` | {c} | {d} |")
    print(f"| total | {total[0]} | {total[1]} |")


if __name__ == "__main__":
    main()
