# bartop: `make run` starts the console, `make test` runs the whole suite. Both set everything up.
SHELL := /bin/bash
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
HOST ?= 127.0.0.1
PORT ?= 8000
SCENE ?= bench
export MUJOCO_GL ?= egl

.PHONY: run test lint typecheck pytest bench system clean

# The stamp files make re-runs cheap: pip runs again only when pyproject.toml changes.
$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --upgrade --quiet pip

$(VENV)/.installed: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e .
	touch $@

$(VENV)/.installed-test: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $@ $(VENV)/.installed

system:
	@scripts/setup-system.sh

run: system $(VENV)/.installed
	$(BIN)/bartop serve --host $(HOST) --port $(PORT) --scene $(SCENE)

test: system $(VENV)/.installed-test
	$(MAKE) --no-print-directory lint typecheck pytest

lint: $(VENV)/.installed-test
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

typecheck: $(VENV)/.installed-test
	$(BIN)/mypy

pytest: $(VENV)/.installed-test
	$(BIN)/python -m pytest

bench: system $(VENV)/.installed-test
	$(BIN)/python bench/sim_rate.py
	$(BIN)/python bench/bt_tick.py

clean:
	rm -rf $(VENV) build *.egg-info .mypy_cache .ruff_cache
