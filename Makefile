# The two commands of the README. Both create .venv and install on first use.
PY := .venv/bin/python

.PHONY: demo test lint venv clean

venv:
	bash scripts/setup_venv.sh

demo: venv
	$(PY) -m airship_gym.cli demo

test: venv
	$(PY) -m ruff check .
	$(PY) -m pytest

lint: venv
	$(PY) -m ruff check . && $(PY) -m ruff format --check .

clean:
	rm -rf .venv .pytest_cache .ruff_cache
