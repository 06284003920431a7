# The study's steps as file targets; phony names on top. `make help` lists them.
SHELL := bash
.SHELLFLAGS := -eu -o pipefail -c
.DELETE_ON_ERROR:
MAKEFLAGS += --warn-undefined-variables --no-builtin-rules

PYTHON_SYS ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed-stamp
export MPLBACKEND := Agg

CORE := $(wildcard study/*.py)
DATA := data/designs.toml data/paper_reported.toml

.PHONY: help all venv test test-fast lint format reproduce clean

help: ## list the targets
	@grep -E '^[a-zA-Z_-]+:.*## ' $(MAKEFILE_LIST) | awk -F':.*## ' '{printf "  %-14s %s\n", $$1, $$2}'

all: reproduce ## the main job end to end

$(STAMP): pyproject.toml
	$(PYTHON_SYS) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip 2>&1 | grep -v '^WARNING: Location' || true
	$(PY) -m pip install --quiet -e ".[dev]" 2>&1 | grep -v '^WARNING: Location' || true
	$(PY) -c "import study, numpy, pandas, pymoo, numba, dask.distributed, pytest, hypothesis"
	touch $@

venv: $(STAMP) ## create the virtual environment and install the package

test: $(STAMP) ## run the whole test suite
	$(PY) -m pytest

test-fast: $(STAMP) ## run the tests not marked slow
	$(PY) -m pytest -m "not slow"

lint: $(STAMP) ## ruff lint and format check
	$(VENV)/bin/ruff check study tests
	$(VENV)/bin/ruff format --check study tests

format: $(STAMP) ## ruff format
	$(VENV)/bin/ruff format study tests

reports/reproduction.md: $(STAMP) $(CORE) $(DATA)
	$(PY) -m study reproduce --out $@

reproduce: reports/reproduction.md ## the paper's figures beside this model's

clean: ## remove generated results (keeps the virtual environment)
	rm -rf reports/*.md reports/figures data/pareto data/history data/archive data/sensitivity data/bench
