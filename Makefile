# pendctl: set-up and the main jobs. `make reports` and `make test` are all a new machine needs.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.pendctl-installed

.PHONY: reports test lint bench gapbench clean

$(STAMP): pyproject.toml setup.cfg
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

## The engineering report on the built-in default (cdt311), written to reports/.
reports: $(STAMP)
	$(BIN)/python -m pendctl.report --out reports

## Style checks, then the test suite.
test: $(STAMP) lint
	$(BIN)/python -m pytest

lint: $(STAMP)
	$(BIN)/ruff check pendctl tests examples benchmarks scripts
	$(BIN)/ruff format --check pendctl tests examples benchmarks scripts

## Timings, printed as medians and side-by-side ratios (not part of the test suite).
bench: $(STAMP)
	$(BIN)/python benchmarks/run.py

## Blind benchmark of the gap diagnosis on 60 sealed truth cases (tens of minutes).
gapbench: $(STAMP)
	$(BIN)/pendctl gapbench --cases 60 --out reports/gapbench.md --json reports/gapbench.json

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache
