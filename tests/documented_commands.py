"""The commands README.md and docs/*.md show, extracted as a reader sees them.

A command is a line of a fenced ``bash``/``sh``/``console`` block (backslash continuations
joined, ``#`` comments dropped), a fenced ``python`` block (one script), or an inline code
span in a table cell that starts like a command (``airship-gym ...``, ``python ...``,
``make ...``). :func:`runnable` turns one into what the test runs: placeholders become local
stand-ins, and the few that cannot run here are listed in :data:`NOT_RUN` with the reason.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = ("README.md", *sorted(str(p.relative_to(ROOT)) for p in (ROOT / "docs").glob("*.md")))
SHELL_LANGS = {"bash", "sh", "shell", "console"}
COMMAND_PREFIXES = ("airship-gym ", "python ", "python3 ", "make ", ".venv/bin/")

NOT_RUN = {
    "make test": "this test runs inside `make test`; CI runs it on a clean clone",
    "source .venv/bin/activate": "a shell built-in acting on the reader's shell; the test "
                                 "puts .venv/bin first on PATH instead",
}
"""Command (as shown) -> why it is not run here."""

NOT_RUN_PREFIXES = {
    "git clone ": "a fresh clone followed by scripts/setup_venv.sh is exactly what CI does on "
                  "every run (.ci/run on a clean clone of main)",
}


@dataclass(frozen=True)
class DocCommand:
    """One command as the docs show it."""

    doc: str
    line: int
    text: str
    kind: str  # "shell", "python" or "synopsis" (a command table's cell)

    @property
    def id(self) -> str:
        return f"{self.doc}:{self.line}"


def _strip_comment(line: str) -> str:
    """``line`` without a trailing ``# comment`` (outside quotes)."""
    quote = ""
    for i, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = ""
        elif ch in "'\"":
            quote = ch
        elif ch == "#" and (i == 0 or line[i - 1].isspace()):
            return line[:i].rstrip()
    return line.rstrip()


def _shell_commands(block: str, doc: str, first_line: int) -> list[DocCommand]:
    commands, pending, start = [], "", first_line
    for offset, raw in enumerate(block.splitlines()):
        line = _strip_comment(raw)
        if not pending:
            start = first_line + offset
        if line.endswith("\\"):
            pending += line[:-1].strip() + " "
            continue
        text = (pending + line.strip()).strip()
        pending = ""
        if text:
            commands.append(DocCommand(doc, start, text, "shell"))
    return commands


FENCE = re.compile(r"^```(\w*)\s*$")
TABLE_CELL_CODE = re.compile(r"`([^`]+)`")


def documented_commands(docs: tuple[str, ...] = DOCS) -> list[DocCommand]:
    """Every command of ``docs``, in document order."""
    found: list[DocCommand] = []
    for doc in docs:
        lines = (ROOT / doc).read_text().splitlines()
        i = 0
        while i < len(lines):
            fence = FENCE.match(lines[i])
            if fence:
                lang, body_start = fence.group(1).lower(), i + 1
                j = body_start
                while j < len(lines) and not lines[j].startswith("```"):
                    j += 1
                body = "\n".join(lines[body_start:j])
                if lang in SHELL_LANGS:
                    found += _shell_commands(body, doc, body_start + 1)
                elif lang == "python":
                    found.append(DocCommand(doc, body_start + 1, body, "python"))
                i = j + 1
                continue
            if lines[i].startswith("|"):
                for cell in lines[i].strip().strip("|").split("|"):
                    for span in TABLE_CELL_CODE.findall(cell.replace("\\|", "|")):
                        if span.startswith(COMMAND_PREFIXES):
                            found.append(DocCommand(doc, i + 1, span.strip(), "synopsis"))
            i += 1
    return found


def not_run_reason(text: str) -> str | None:
    """Why the command is not run here, or None."""
    if text in NOT_RUN:
        return NOT_RUN[text]
    return next((why for prefix, why in NOT_RUN_PREFIXES.items() if text.startswith(prefix)),
                None)
