# uavpath — common tasks.  `make run` does the main job, `make test` checks everything.
VENV   ?= .venv
PYTHON ?= python3
TORCH  ?= torch==2.13.0
PY     := $(VENV)/bin/python
PIP    := $(PY) -m pip
# pytest processes of `make test` (pytest-xdist); `make test PYTEST_N=auto` takes every core,
# `PYTEST_N=0` runs in this process, as plain `pytest` does.
PYTEST_N ?= 2
STAMP  := $(VENV)/.installed

.DEFAULT_GOAL := help
.PHONY: help venv test test-slow lint format type run bench clean distclean

help:
	@echo "make venv       create $(VENV) and install the project (torch CPU build first)"
	@echo "make run        the main job"
	@echo "make test       lint and type check, then pytest (without the slow tests)"
	@echo "make test-slow  only the slow end-to-end tests: training, ablation, paper designs (pytest -m slow)"
	@echo "make lint       ruff check, ruff format --check and lint-imports (the layers)"
	@echo "make format     ruff format (rewrites files)"
	@echo "make type       mypy (configured in pyproject.toml)"
	@echo "make bench      run the benchmark scripts in benchmarks/"
	@echo "make clean      remove caches and build outputs (distclean also removes $(VENV))"

venv: $(STAMP)

# Re-runs whenever pyproject.toml changes; does nothing otherwise.
$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PIP) install '$(TORCH)'
	$(PIP) install -e '.[dev]'
	touch $(STAMP)

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(VENV)/bin/lint-imports

format: $(STAMP)
	$(VENV)/bin/ruff format .

type: $(STAMP)
	$(VENV)/bin/mypy

test: lint type
	$(VENV)/bin/pytest -n $(PYTEST_N) --dist loadgroup

test-slow: $(STAMP)
	$(VENV)/bin/pytest -m slow

run: $(STAMP)
	$(PY) -m experiments.runs.mainjob

bench: $(STAMP)
	@set -e; found=0; \
	for f in benchmarks/bench_*.py; do \
	  [ -e "$$f" ] || continue; found=1; \
	  echo "== $$f"; $(PY) "$$f"; \
	done; \
	[ $$found -eq 1 ] || { echo "no benchmarks/bench_*.py found" >&2; exit 1; }

clean:
	rm -rf build dist .eggs *.egg-info .pytest_cache .ruff_cache .mypy_cache .hypothesis .import_linter_cache
	find . -path ./$(VENV) -prune -o -type d -name __pycache__ -prune -exec rm -rf {} +

distclean: clean
	rm -rf $(VENV)
