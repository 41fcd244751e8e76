# pendctl: set-up and the main jobs. `make reports` and `make test` are all a new machine needs.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.pendctl-installed
EXTRAS := test,montecarlo
LINTED := pendctl tests examples benchmarks scripts
# Byte-code is written when a module is first imported, not for every installed file up
# front: that halves the install (the venv's pip is recent enough for an editable install).
PIP_FLAGS := --no-compile

# The lowest allowed version of every dependency (pins made from pyproject.toml).
LOW_VENV  := build/venv-lowest
LOW_BIN   := $(LOW_VENV)/bin
LOW_STAMP := $(LOW_VENV)/.pendctl-installed

# The suite runs on every core (pytest-xdist), one test module per worker at a time. Each
# worker keeps numba and BLAS to one thread, so that the workers do not compete for cores.
XDIST := -n auto --dist loadfile --no-loadscope-reorder
test test-fast test-lowest: export NUMBA_NUM_THREADS := 1
test test-fast test-lowest: export OPENBLAS_NUM_THREADS := 1
test test-fast test-lowest: export OMP_NUM_THREADS := 1

# pytest exits 5 when it ran no test; say so, and keep the exit code (a failure).
define pytest
$(1) -m pytest $(XDIST) $(2) || { rc=$$?; \
  if [ $$rc -eq 5 ]; then echo "error: pytest ran no test (exit code 5)" >&2; fi; exit $$rc; }
endef

.PHONY: reports test test-fast test-lowest lint bench gapbench clean

$(STAMP): pyproject.toml setup.cfg
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet $(PIP_FLAGS) -e '.[$(EXTRAS)]'
	touch $(STAMP)

## The engineering report, written to $(OUT) (default reports/): on the built-in default
## (the CDT 3-11 / 3-12 stand-ins), or on a flight:
##   make reports FLIGHT=drop.csv HOLDOUT=drop2.csv PARAMS=my.toml OUT=reports/drop
## PARAMS is the start of the identification: database (default), a preset or a TOML.
OUT ?= reports
REPORT_ARGS := $(if $(FLIGHT),"$(FLIGHT)") $(if $(HOLDOUT),--holdout "$(HOLDOUT)") \
  $(if $(PARAMS),--params "$(PARAMS)") --out "$(OUT)"
reports: $(STAMP)
	$(BIN)/python -m pendctl.report $(REPORT_ARGS)

## Style checks, then the whole test suite.
test: $(STAMP) lint
	$(call pytest,$(BIN)/python)

## Style checks, then the tests not marked slow (the edit loop).
test-fast: $(STAMP) lint
	$(call pytest,$(BIN)/python,-q -m "not slow")

## The fast lane on the lowest versions that pyproject.toml allows, in $(LOW_VENV).
test-lowest: $(LOW_STAMP)
	$(LOW_BIN)/ruff check $(LINTED)
	$(LOW_BIN)/ruff format --check $(LINTED)
	$(call pytest,$(LOW_BIN)/python,-q -m "not slow")

$(LOW_STAMP): pyproject.toml setup.cfg .ci/lowest_constraints.py
	rm -rf $(LOW_VENV)
	$(PYTHON) -m venv $(LOW_VENV)
	$(PYTHON) .ci/lowest_constraints.py > $(LOW_VENV)/constraints.txt
	$(LOW_BIN)/python -m pip install --quiet $(PIP_FLAGS) -c $(LOW_VENV)/constraints.txt -e '.[$(EXTRAS)]'
	touch $(LOW_STAMP)

lint: $(STAMP)
	$(BIN)/ruff check $(LINTED)
	$(BIN)/ruff format --check $(LINTED)

## Timings, printed as medians and side-by-side ratios (not part of the test suite).
bench: $(STAMP)
	$(BIN)/python benchmarks/run.py

## Blind benchmark of the gap diagnosis on 60 sealed truth cases (tens of minutes).
gapbench: $(STAMP)
	$(BIN)/pendctl gapbench --cases 60 --out reports/gapbench.md --json reports/gapbench.json

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache
