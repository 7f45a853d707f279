"""Run test code in a fresh process with numba's ``NUMBA_DISABLE_JIT=1``: the compiled task
functions' source as Python, to compare with the compiled steps of the test process."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any


def uncompiled(module: str, function: str, *args: Any) -> Any:
    """``module.function(*args)`` (JSON-able arguments and result) run uncompiled."""
    code = (f"import json, sys; from {module} import {function}; "
            f"print(json.dumps({function}(*json.loads(sys.argv[1]))))")
    done = subprocess.run(
        [sys.executable, "-c", code, json.dumps(args)], capture_output=True, text=True,
        env={**os.environ, "NUMBA_DISABLE_JIT": "1", "PYTHONPATH": str(Path(__file__).parent)})
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def as_json(value: Any) -> Any:
    """``value`` as it comes back from :func:`uncompiled` (tuples as lists)."""
    return json.loads(json.dumps(value))
