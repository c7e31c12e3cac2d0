# The two commands a user needs: `make reproduce` and `make test`.
# Everything runs inside .venv, created from environment.lock (every package pinned
# with its hashes and installed with --require-hashes: by uv, itself pinned in the lock and
# installed by pip, in about 25 s where pip alone takes about 75 s; by pip where uv fails).
# --compile-bytecode: uv writes no .pyc by default, and where PYTHONDONTWRITEBYTECODE is set
# every process would compile its imports from source; pip compiles them at install time.

SHELL := /bin/bash
comma := ,
space := $() $()
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.lsq-installed
CORES ?= 2
SCALE ?= paper

# environment.lock is one universal resolution: CPython 3.11-3.13 on Linux (x86_64,
# aarch64) and macOS (arm64); `make lock-check` proves each of those pairs installs.
SUPPORTED_PYTHONS := 3.11 3.12 3.13
UV_VERSION := 0.13.15
LOCK_TOOLS := .venv-lock
# The minor version of $(PYTHON), asked only when .venv is to be created.
PY_VERSION = $(shell $(PYTHON) -c 'import sys; print("%d.%d" % sys.version_info[:2])' 2>/dev/null)

.PHONY: reproduce test lint unit env lock lock-check bench clean test-slurm

export PATH := $(CURDIR)/$(BIN):$(PATH)

reproduce: $(STAMP)  ## rebuild every result, figure and paper/build/report.html
	$(BIN)/snakemake --cores $(CORES) --rerun-incomplete --config scale=$(SCALE)
	@echo "Report: $(CURDIR)/paper/build/report.html"

test: lint lock-check unit  ## linters, the lock's platforms, the test suite (incl. a smoke DAG)

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/snakefmt --check Snakefile workflow/rules
	for scale in smoke quick paper; do \
	  $(BIN)/snakemake --lint --config scale=$$scale || exit 1; \
	done

lock-check: $(STAMP)  ## pip resolves and downloads every pinned file for each (Python, platform)
	$(BIN)/python tests/check_lock.py --lock environment.lock

unit: $(STAMP)
	$(BIN)/pytest -n 2 --dist loadfile

env: $(STAMP)

$(STAMP): environment.lock pyproject.toml
	$(if $(filter $(PY_VERSION),$(SUPPORTED_PYTHONS)),,$(error $(PYTHON) is \
	  $(if $(PY_VERSION),Python $(PY_VERSION),not found); lsq supports Python \
	  $(subst $(space),$(comma) ,$(SUPPORTED_PYTHONS)): run make with PYTHON=python3.12$(comma) say))
	$(PYTHON) -m venv $(VENV)
	awk '/^uv==/ {keep = 1; print; next} keep && /^ +--hash/ {print; next} {keep = 0}' \
	  environment.lock > $(VENV)/installer.txt
	$(BIN)/pip install --quiet --disable-pip-version-check --no-deps --require-hashes \
	  -r $(VENV)/installer.txt
	$(BIN)/uv pip install --quiet --python $(BIN)/python --no-deps --require-hashes \
	  --compile-bytecode -r environment.lock || { \
	  echo "uv failed on environment.lock: installing with pip" >&2; \
	  $(BIN)/pip install --quiet --disable-pip-version-check --no-deps --require-hashes \
	  -r environment.lock; }
	$(BIN)/pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	touch $@

lock:  ## re-resolve requirements.in into environment.lock (universal; uv in $(LOCK_TOOLS))
	$(PYTHON) -m venv $(LOCK_TOOLS)
	$(LOCK_TOOLS)/bin/pip install --quiet --disable-pip-version-check uv==$(UV_VERSION)
	$(LOCK_TOOLS)/bin/uv pip compile requirements.in --universal --generate-hashes \
	  --python-version 3.11 --override requirements-overrides.txt -o environment.lock

bench: $(STAMP)  ## speed benchmarks, side by side, written to results/bench/
	mkdir -p results/bench
	$(BIN)/python -m lsq.bench bandit --json results/bench/bandit.json
	$(BIN)/python -m lsq.bench swing --json results/bench/swing.json
	$(BIN)/python -m lsq.bench acrobot --json results/bench/acrobot.json
	$(BIN)/python -m lsq.bench cartpole --json results/bench/cartpole.json
	$(BIN)/python -m lsq.bench acrobot_v1 --json results/bench/acrobot_v1.json
	$(BIN)/python -m lsq.bench gymnasium --json results/bench/gymnasium.json
	$(BIN)/python -m lsq.bench dm_suite --json results/bench/dm_suite.json
	$(BIN)/python -m lsq.bench stacking --task giant_swing --json results/bench/stacking_giant_swing.json
	$(BIN)/python -m lsq.bench stacking --task cartpole --json results/bench/stacking_cartpole.json

clean:  ## remove generated results and the report (keeps .venv and results/README.md)
	find results -mindepth 1 -maxdepth 1 ! -name README.md -exec rm -rf {} +
	rm -rf paper/build .snakemake

test-slurm: $(STAMP)  ## the smoke DAG on a real single-node SLURM cluster (installs slurm-wlm; root)
	bash workflow/profiles/slurm/test-slurm.sh
