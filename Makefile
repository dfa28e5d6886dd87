# spillbench: every target depends on `setup`, so a fresh clone needs no manual step.
SHELL := /bin/bash
VENV ?= .venv
PY := $(VENV)/bin/python
SPILLBENCH := $(VENV)/bin/spillbench
RESULTS ?= results
JOBS ?= 2

.PHONY: setup system-deps test test-fast ci ci-alone bench bench-jump-cases bench-jump-cases-openfoam bench-jump-tank-resolution bench-jump-tank-flow bench-jump-toe bench-jump-sst bench-jump-sph-study bench-jump-long bench-sph-perf stability report clean

setup: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml scripts/install_system_deps.sh scripts/install_openfoam.sh
	bash scripts/install_system_deps.sh
	bash scripts/install_openfoam.sh
	python3 -m venv $(VENV)
	$(VENV)/bin/pip install --quiet --upgrade pip
	$(VENV)/bin/pip install --quiet -e '.[dev]'
	touch $@

# The test command of the README and of .ci/run: the ci matrix and its report first
# (issue 5; two runs at once, one core each, see CI_JOBS), then pytest, whose validation
# tests judge those same runs (tests/ci_runs.py redoes only a missing or stale one).
# pytest runs also when a ci run failed, and its exit code 5 (no test collected) is a
# failure; the target fails if either did.
test: setup
	$(MAKE) --no-print-directory ci; rc=$$?; \
	$(PY) -m pytest -q -rs --durations=15 tests; prc=$$?; \
	if [ $$prc -eq 5 ]; then echo "pytest collected no tests: failing"; prc=1; fi; \
	if [ $$rc -ne 0 ]; then echo "make ci failed (exit $$rc)"; exit 1; fi; exit $$prc

# Unit tests only (seconds): skips the scene validation runs.
test-fast: setup
	$(PY) -m pytest -q -m "not slow" tests; rc=$$?; [ $$rc -eq 5 ] && exit 1; exit $$rc

# Matrices through make: benchmarks.matrix_make writes $(RESULTS)/NAME/.make/runs.mk, one
# file target per run (its summary.json, stale when the resolved run or the sources that
# compute its numbers changed), then make runs only what is missing or stale: serially
# by default (honest wall times on 2 cores), two at once with `make -j2 ci`/`make -j2
# bench` or MATRIX_JOBS=2. A failed run does not stop the others (-k); the table, the
# report and the exit status (1: a run has no result, 3: a run is unstable) follow.
MATRIX_JOBS ?= 1
# The ci matrix runs two at once, each on one core: an SPH run with one numba thread
# (NUMBA_NUM_THREADS=1), interFoam as one process (the runs' n_procs is 1). That keeps
# both cores busy -- one at a time, an interFoam run leaves one idle and a second SPH
# thread gives about 1.5x at ci size, not 2x -- and every run's wall time is that of its
# own core: 14 runs, 1708 s of runs in 15.5 min on 2026-12-15. CI_JOBS=1: one at a time,
# SPH with all threads.
CI_JOBS ?= 2
jobs_flag = $(if $(findstring jobserver,$(MAKEFLAGS)),,-j$(1))
# one numba thread per run when runs share the cores
run_env = $(if $(filter-out 1,$(1)),NUMBA_NUM_THREADS=1,)
# run_matrix(NAME[, command before the report[, allow-unstable[, jobs[, folder[,
# generator flags]]]]]): with allow-unstable an unstable run (status 3) is an outcome, not
# a failure (the stability suite); jobs (default MATRIX_JOBS) runs at once, each SPH run
# on one thread when > 1; the results go to $(RESULTS)/folder (default NAME).
define run_matrix
	$(PY) -m benchmarks.matrix_make $(1) --out $(RESULTS)/$(or $(5),$(1)) $(6)
	+$(call run_env,$(or $(4),$(MATRIX_JOBS))) $(MAKE) --no-print-directory -k \
	  $(call jobs_flag,$(or $(4),$(MATRIX_JOBS))) -f $(RESULTS)/$(or $(5),$(1))/.make/runs.mk \
	  SPILLBENCH=$(abspath $(SPILLBENCH)) PYTHON=$(abspath $(PY)); rc=$$?; \
	$(PY) -m benchmarks.matrix_make table $(1) --out $(RESULTS)/$(or $(5),$(1)) >/dev/null || rc=1; \
	$(2) \
	$(PY) -m reports $(RESULTS)/$(or $(5),$(1)) || rc=1; \
	$(PY) -m benchmarks.matrix_make status $(1) --out $(RESULTS)/$(or $(5),$(1)) || rc=$$?; \
	if [ $$rc -eq 3 ] && [ "$(3)" = allow-unstable ]; then rc=0; fi; exit $$rc
endef

# The main job: the reduced (ci) matrix, its table results/ci/matrix.md and the report
# results/ci/report.html + report.md; CI_JOBS runs at once.
ci: setup
	$(call run_matrix,ci,,,$(CI_JOBS))

# The ci matrix again, each run alone on the whole machine (one at a time; SPH on every
# numba thread, interFoam decomposed over every core: --foam-procs): the wall time of
# each ci run on 2 cores, the bound of issues 3 and 4. Results in results/ci-alone
# (their own stamps: the process count is part of a run's spec), table matrix.md. The
# OpenMP workers spin between loops (OMP_WAIT_POLICY=ACTIVE, so the SPH step's light
# passes are threaded too: sph/config.py), right for a machine to oneself.
NPROC ?= $(shell nproc)
ci-alone: export OMP_WAIT_POLICY = ACTIVE
ci-alone: setup
	$(call run_matrix,ci,,,1,ci-alone,--foam-procs $(NPROC))

# The full matrix (all presets, all resolutions) and its report.
bench: setup
	$(call run_matrix,full)

# The ten jump cases at ci in both layouts (benchmarks/matrices/jump-cases.toml): the
# tank (the flow each lets under the real gate) and the prescribed inflow, two runs at
# once (about 2 h on 2 cores). Results in results/jump-cases.
bench-jump-cases: setup
	$(call run_matrix,jump-cases,,,2)

# The same ten cases in interFoam on the same geometry (benchmarks/matrices/
# jump-cases-openfoam.toml: the staircase lip, the same held tank level), two at once.
# Results in results/jump-cases-openfoam.
bench-jump-cases-openfoam: setup
	$(call run_matrix,jump-cases-openfoam,,,2)

# The gate's flow against resolution (benchmarks/matrices/jump-tank-resolution.toml: case
# 5 in the tank layout, SPH with Adami walls and interFoam, 4 / 5 / 6 across the
# opening), two at once. Results in results/jump-tank-resolution.
bench-jump-tank-resolution: setup
	$(call run_matrix,jump-tank-resolution,,,2)

# The tank fed with the flow (benchmarks/matrices/jump-tank-flow.toml: the level free,
# rising until the gate passes q; 15 s), both solvers, two at once. Results in
# results/jump-tank-flow.
bench-jump-tank-flow: setup
	$(call run_matrix,jump-tank-flow,,,2)

# The tailwater moved to place the toe at 1.5 m, as in the flume (benchmarks/matrices/
# jump-toe.toml: `tailwater = "toe"`, both layouts, both solvers, 40 s), two at once.
# Results in results/jump-toe.
bench-jump-toe: setup
	$(call run_matrix,jump-toe,,,2)

# interFoam k-omega SST on the flume's toe state, the tailwater placing the toe
# (benchmarks/matrices/jump-sst.toml: the ten cases, 40 s each, 6-14 min of one core),
# two at once. Results in results/jump-sst.
bench-jump-sst: setup
	$(call run_matrix,jump-sst,,,2)

# SPH studies of the jump's wall jet (benchmarks/matrices/jump-sph-study.toml): artificial
# viscosity in place of laminar + SPS, and the flume's toe state at 8 particles across d1
# (cases 1, 2, 3 and 5; 40 s each, 8-60 min of one core), two at once. Results in
# results/jump-sph-study.
bench-jump-sph-study: setup
	$(call run_matrix,jump-sph-study,,,2)

# The jump run longer than the ci window (benchmarks/matrices/jump-long.toml: the ten
# cases with the prescribed inflow to 10 s, cases 1 and 5 in the tank layout to 12 s, the
# last 5 s as the window) and interFoam's case 5 with the inflow to 10 and 15 s, two at
# once: about 90 min. Results in results/jump-long.
bench-jump-long: setup
	$(call run_matrix,jump-long,,,2)

# Performance benchmark of the SPH core (writes JSON, asserts nothing).
bench-sph-perf: setup
	$(PY) -m benchmarks.perf --out $(RESULTS)/perf

# The stability suite (benchmarks/matrices/stability.toml): stiff and extreme settings,
# through make like the other matrices (only missing or stale runs; MATRIX_JOBS=2 for two
# at once). An unstable run is an expected outcome here; the table
# results/stability/stability.md says how every case ended and what it cost.
stability: setup
	$(call run_matrix,stability,$(PY) -m benchmarks.stability $(RESULTS)/stability || rc=1;,allow-unstable)

# The report of each matrix folder that exists (results/ci, results/ci-alone,
# results/full, results/jump-cases, results/stability), from whatever summaries are
# there; REPORT_DIRS=path picks others.
REPORT_DIRS ?= $(wildcard $(RESULTS)/ci $(RESULTS)/ci-alone $(RESULTS)/full $(RESULTS)/jump-cases $(RESULTS)/jump-cases-openfoam $(RESULTS)/jump-tank-resolution $(RESULTS)/jump-tank-flow $(RESULTS)/stability)
report: setup
	@[ -n "$(strip $(REPORT_DIRS))" ] || { echo "report: no results in $(RESULTS)/ci or $(RESULTS)/full (run make ci)" >&2; exit 1; }
	@for d in $(REPORT_DIRS); do $(PY) -m reports $$d || exit $$?; done

clean:
	rm -rf $(RESULTS) .pytest_cache
	find . -name __pycache__ -type d -prune -exec rm -rf {} +
