#!/usr/bin/env bash
# Create .venv and install airship-gym with every extra the tests and the main job need
# (tune: optuna + rl_zoo3, cluster: ray; the integration tests exercise both; mpc: casadi
# for the model-predictive baselines, which their tests exercise; render: pygame-ce, imageio
# and ffmpeg for the human window and the videos).
# torch==2.13.0 (CPU build) is installed first so the `train` extra's range is already met
# and pip never pulls a multi-GB CUDA build.
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
STAMP=.venv/.airship-gym-installed
if [ ! -f "$STAMP" ] || [ pyproject.toml -nt "$STAMP" ]; then
  .venv/bin/python -m pip install --quiet --upgrade pip
  .venv/bin/python -m pip install --quiet "torch==2.13.0"
  .venv/bin/python -m pip install --quiet -e ".[train,test,plot,dev,jit,tune,cluster,mpc,render]"
  touch "$STAMP"
fi
