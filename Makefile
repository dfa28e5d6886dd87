# spillbench: every target depends on `setup`, so a fresh clone needs no manual step.
SHELL := /bin/bash
VENV ?= .venv
PY := $(VENV)/bin/python
SPILLBENCH := $(VENV)/bin/spillbench
RESULTS ?= results
JOBS ?= 2

.PHONY: setup system-deps test test-fast ci bench bench-sph-perf report clean

setup: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml scripts/install_system_deps.sh scripts/install_openfoam.sh
	bash scripts/install_system_deps.sh
	bash scripts/install_openfoam.sh
	python3 -m venv $(VENV)
	$(VENV)/bin/pip install --quiet --upgrade pip
	$(VENV)/bin/pip install --quiet -e '.[dev]'
	touch $@

# The test command of the README and of .ci/run. pytest's exit code 5 (no test
# collected) is turned into a failure.
test: setup
	$(PY) -m pytest -q -rs --durations=15 tests; rc=$$?; \
	if [ $$rc -eq 5 ]; then echo "pytest collected no tests: failing"; exit 1; fi; exit $$rc

# Unit tests only (seconds): skips the scene validation runs.
test-fast: setup
	$(PY) -m pytest -q -m "not slow" tests; rc=$$?; [ $$rc -eq 5 ] && exit 1; exit $$rc

# The main job: the reduced (ci) dam-break runs and their summary table.
ci: setup
	$(SPILLBENCH) matrix ci --out $(RESULTS)/ci
	$(PY) -m reports $(RESULTS)/ci

# The full matrix (all presets, all resolutions).
bench: setup
	$(SPILLBENCH) matrix full --out $(RESULTS)/full

# Performance benchmark of the SPH core (writes JSON, asserts nothing).
bench-sph-perf: setup
	$(PY) -m benchmarks.perf --out $(RESULTS)/perf

report: setup
	$(PY) -m reports $(RESULTS)

clean:
	rm -rf $(RESULTS) .pytest_cache
	find . -name __pycache__ -type d -prune -exec rm -rf {} +
