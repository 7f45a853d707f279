# The two commands of the README. Both create .venv and install on first use.
PY := .venv/bin/python

.PHONY: demo test lint duplicates venv clean

venv:
	bash scripts/setup_venv.sh

demo: venv
	$(PY) -m airship_gym.cli demo

test: venv duplicates
	$(PY) -m ruff check .
	$(PY) -m pytest

lint: venv duplicates
	$(PY) -m ruff check .

# copy-paste twins: pylint's duplicate-code check, 6 lines or more, over the package code
# (signatures, imports, docstrings and comments apart)
duplicates: venv
	$(PY) -m pylint --disable=all --enable=duplicate-code --min-similarity-lines=6 \
		--ignore-imports=yes --ignore-signatures=yes --ignore-docstrings=yes \
		--ignore-comments=yes --score=no airship_gym baselines train

clean:
	rm -rf .venv .pytest_cache .ruff_cache
