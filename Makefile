# The two quick-start commands: `make report` and `make test`. Both create .venv on first
# use and install the project into it; nothing else is needed but python3 and make.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
export MPLBACKEND := Agg

.PHONY: report test lint benchmark clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

report: $(STAMP)
	$(BIN)/aselin report designs/baseline.toml --out reports/baseline

test: $(STAMP)
	$(BIN)/python -m pytest

lint: $(STAMP)
	$(BIN)/ruff check aselin tests benchmarks
	$(BIN)/ruff format --check aselin tests benchmarks

benchmark: $(STAMP)
	$(BIN)/python benchmarks/sweep_benchmark.py

clean:
	rm -rf $(VENV) build *.egg-info
