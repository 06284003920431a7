# The study's steps as file targets; phony names on top. `make help` lists them.
SHELL := bash
.SHELLFLAGS := -eu -o pipefail -c
.DELETE_ON_ERROR:
MAKEFLAGS += --warn-undefined-variables --no-builtin-rules

PYTHON_SYS ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed-stamp
DEV := $(VENV)/.dev-stamp
export MPLBACKEND := Agg

CORE := $(shell find study -name '*.py')
#: the inputs every command reads besides the configuration (named designs, the bounds' default,
#: the paper's reported figures)
INPUTS := data/designs.toml data/paper_reported.toml

# Your own machine (docs/own-machine.md): `make all CONFIG=mine.toml DATA=results` reads the
# configuration CONFIG and writes every result under DATA, the reports under REPORTS: `reports`
# beside the repository's own results (DATA=data), else DATA/reports, so that one folder holds
# everything a configuration made (and `make clean DATA=...` removes it). A configuration file is
# merged over the packaged data/study.toml, so a change to either makes the results stale.
CONFIG ?= data/study.toml
DATA ?= data
OUT := $(patsubst %/,%,$(DATA))
REPORTS ?= $(if $(filter data,$(OUT)),reports,$(OUT)/reports)
CONFIGS := $(sort $(CONFIG) data/study.toml)
#: the two options every command of a study takes
STUDY := --config $(CONFIG) --data $(OUT)

PARETO := $(OUT)/recommended.parquet

.PHONY: FORCE questions help all venv dev chromium screenshots test test-fast lint format reproduce pareto sensitivity spacing report sheet bench compare explore docs clean

help: ## list the targets
	@grep -E '^[a-zA-Z_-]+:.*## ' $(MAKEFILE_LIST) | awk -F':.*## ' '{printf "  %-14s %s\n", $$1, $$2}'

# The campaign first (its progress shown as it runs), then the multi-spacing study (two processes
# of its own), then what follows them two at a time (the machine's two cores; the output of each
# step printed whole when it ends): sensitivity beside reproduce and the sheet, then the report.
# PARETO_FORCE=: the campaign, just run, is not run
# again there; what depends on its file is remade when the campaign touched it.
all: ## the main job end to end: reproduce, pareto, spacing, sensitivity, report, sheet (CONFIG=FILE DATA=DIR: your own machine)
	@$(MAKE) --no-print-directory pareto
	@$(MAKE) --no-print-directory spacing
	@$(MAKE) --no-print-directory -j2 --output-sync=target PARETO_FORCE= report sheet

# Two stamps: the package and what it needs to run (every product of `make all`), and on top of
# it the tools of the tests, the lint and the docs site (`make test` and the targets below that
# use them). pip installs uv (from PyPI) into the venv and uv installs the rest: the releases pip
# would choose, the venv in 30 s instead of 57 s on the study's 2-core machine (uv unpacks and
# compiles on both cores). Compiled to bytecode: where PYTHONDONTWRITEBYTECODE is set (as on that
# machine) Python would otherwise compile every import again in every process, about 8 s instead
# of 3 s for the campaign's imports.
UV_INSTALL := $(VENV)/bin/uv pip install --quiet --python $(PY) --compile-bytecode
$(STAMP): pyproject.toml
	$(PYTHON_SYS) -m venv $(VENV)
	$(PY) -m pip install --quiet uv 2>&1 | grep -v '^WARNING: Location' || true
	$(UV_INSTALL) -e .
	$(PY) -c "import study, numpy, pandas, pymoo, numba, dask.distributed, ezdxf"
	touch $@

$(DEV): $(STAMP)
	$(UV_INSTALL) -e ".[dev]"
	$(PY) -c "import pytest, hypothesis, ruff, selenium, dash, mkdocs, importlinter"
	touch $@

venv: $(STAMP) ## create the virtual environment and install the package

dev: $(DEV) ## the same, with the tools of the tests, the lint and the docs site

# Debian's Chromium and its driver, for the explorer's browser tests and its pictures
# (tools/chromium.sh): installed from apt where missing, as root. Where it cannot be (not root, no
# apt-get) one line says the browser tests will be skipped and how to enable them, and `make test`
# goes on; under CI=true a missing browser is a failure. An order-only prerequisite: it never
# makes a file out of date.
chromium: ## install Debian's chromium and chromium-driver where missing (apt-get, as root; else the browser tests skip)
	@bash tools/chromium.sh

test: $(DEV) | chromium ## run the whole test suite (Chromium installed for the browser tests where it can be)
	$(PY) -m pytest

test-fast: $(DEV) ## run the tests not marked slow
	$(PY) -m pytest -m "not slow"

lint: $(DEV) ## ruff lint and format check; the layer contracts (import-linter)
	$(VENV)/bin/ruff check study tests
	$(VENV)/bin/ruff format --check study tests
	$(VENV)/bin/lint-imports

format: $(DEV) ## ruff format
	$(VENV)/bin/ruff format study tests

# the paper's figures at the paper's operating point: no configuration (it reproduces the paper)
REPRODUCTION := $(REPORTS)/reproduction.md
$(REPRODUCTION): $(STAMP) $(CORE) $(INPUTS)
	$(PY) -m study reproduce --out $@

reproduce: $(REPRODUCTION) ## the paper's figures beside this model's

# The campaign itself knows what is missing (a deleted or damaged run, a new seed): it always runs,
# and touches $(PARETO) only when a run or a derived product changed, so what depends on it is
# rebuilt only then (make re-reads the file's time after the recipe).
PARETO_FORCE ?= FORCE
$(PARETO): $(STAMP) $(PARETO_FORCE)
	$(PY) -m study pareto $(STUDY)

pareto: $(PARETO) ## the NSGA-II/III campaign: DATA/pareto, DATA/history, DATA/archive, baseline

FORCE:

SENS := $(OUT)/sensitivity/rounding.parquet
$(SENS): $(PARETO) $(CORE) $(INPUTS) $(CONFIGS)
	$(PY) -m study sensitivity $(STUDY) --design paper --design recommended-paper --design recommended-engineering

sensitivity: $(SENS) ## sweeps, tolerances and Sobol indices: the paper's design and each study's recommended one

QUESTIONS := $(OUT)/questions/questions.parquet
COMPARE := $(OUT)/compare/runs.parquet
$(QUESTIONS): $(STAMP) $(CORE) $(INPUTS) $(CONFIGS)
	$(PY) -m study questions $(STUDY)

questions: $(QUESTIONS) ## search on purpose for accepted designs meeting all goals (issue 11 item 6; minutes)

# The multi-spacing study (issue 20): one mechanism, one setting of [spacing] adjustable per spacing
# of [spacing] spacings_mm, accepted at every spacing; DE from random starts, 3 seeds, then the
# reach of each of [spacing] adjustment_sets (docs/decisions.md, "Which adjustment buys the range");
# 1 min 35 s together on the 2-core machine. Part of `all` (issue 27 item 6: the report answers
# which adjustment buys the range); `[campaign] studies` may list "spacing", then `make pareto`
# runs it too.
SPACING := $(OUT)/spacing/front/front.parquet
$(SPACING): $(STAMP) $(CORE) $(INPUTS) $(CONFIGS)
	$(PY) -m study spacing $(STUDY)

spacing: $(SPACING) ## the multi-spacing study and the reach of each adjustment set: DATA/spacing

REPORT := $(REPORTS)/report.md
# the experiments it reads when they are there (the spacing study, which `all` runs before it, and
# those outside `all`): a new one makes the report stale
$(REPORT): $(PARETO) $(SENS) $(REPRODUCTION) $(CORE) $(CONFIGS) $(wildcard $(SPACING) $(QUESTIONS) $(COMPARE))
	$(PY) -m study report $(STUDY) --out $(REPORTS)

report: $(REPORT) ## REPORTS/report.md and REPORTS/figures (runs what is missing first)

# The workshop sheet of the recommended design (issue 21): drawing (DXF, SVG), dimensions as made,
# tolerances; replaced whole when the recommendation, the code or the configuration changes
SHEET := $(REPORTS)/sheet/sheet.md
$(SHEET): $(PARETO) $(CORE) $(INPUTS) $(CONFIGS)
	$(PY) -m study sheet $(STUDY) --design recommended --out $(REPORTS)/sheet --overwrite

sheet: $(SHEET) ## the recommended design's workshop sheet: REPORTS/sheet (DXF, SVG, dimensions, tolerances)

# the speed of this machine's kernels; `python -m study bench` has no --config (it measures at
# the data folder's study.toml), so CONFIG does not change what it measures
BENCH := $(OUT)/bench/bench.md
$(BENCH): $(STAMP) $(CORE) data/study.toml
	$(PY) -m study bench --out $(OUT)/bench

bench: $(BENCH) ## designs per second of kernel, reference and loop; generation split (DATA/bench)

# The algorithm comparison (issues 12, 30): not part of `all` (it takes longer than the campaign);
# its peers need the `compare` extra (Optuna, jMetalPy). Resumable: killed, it continues with the
# runs it lacks; it prints its expected time first and shows a progress bar.
$(COMPARE): $(STAMP) $(CORE) $(INPUTS) $(CONFIGS)
	$(PY) -c "import optuna, jmetal" 2>/dev/null || $(UV_INSTALL) -e ".[compare]"
	$(PY) -m study compare $(STUDY)

compare: $(COMPARE) ## every algorithm on an equal budget, 21 seeds (11 engineering): DATA/compare (it prints its expected time first; docs/comparison.md)

EXPLORE_ARGS ?= $(STUDY)
explore: $(STAMP) ## the design explorer on http://127.0.0.1:8050/ of CONFIG and DATA (EXPLORE_ARGS="--port N" replaces both)
	$(PY) -c "import dash, plotly" 2>/dev/null || $(UV_INSTALL) -e ".[explore]"
	$(PY) -m study explore $(EXPLORE_ARGS)

# Pictures of the explorer for the manual, made in headless Chromium (never captured by hand).
# docs/images/explorer.png, the one the README and the docs show, is committed (a fresh clone
# shows it; `make docs` needs no browser): `make screenshots` makes it again, then commit it.
# explorer-front.png (the front view, after the campaign) is shown nowhere and not committed.
# --config given as the relative path, so the picture's header names no folder of this machine.
EXPLORER := $(CORE) $(wildcard study/app/explorer/assets/*) $(INPUTS) $(CONFIGS)
docs/images/explorer.png: $(DEV) $(EXPLORER) | chromium
	$(PY) -m study explore $(STUDY) --screenshot $@

docs/images/explorer-front.png: $(DEV) $(PARETO) $(EXPLORER) | chromium
	$(PY) -m study explore $(STUDY) --view front --screenshot $@

screenshots: docs/images/explorer.png docs/images/explorer-front.png ## docs/images/explorer.png (design view of paper-x, committed) and explorer-front.png (runs pareto first)

# The documentation site: docs/*.md, the API reference from the docstrings, the explorer's
# committed picture. --strict: a broken link or a docstring warning fails the build.
docs: $(DEV) ## the documentation site in site/ (mkdocs build --strict), its generated parts written first
	$(PY) tools/api_pages.py
	$(PY) tools/configuration_tables.py
	NO_MKDOCS_2_WARNING=1 $(VENV)/bin/mkdocs build --strict --site-dir site

# what the commands write under DATA (never DATA itself, nor its inputs: data/ holds study.toml)
RESULTS := pareto history archive snapshots baseline recommended.parquet sensitivity bench front \
	everywhere everywhere_front engineering compare spacing retune questions .lock
clean: ## remove generated results under DATA and REPORTS, and site/ (keeps the virtual environment)
	rm -rf $(REPORTS)/*.md $(REPORTS)/figures $(REPORTS)/sheet $(addprefix $(OUT)/,$(RESULTS)) site
