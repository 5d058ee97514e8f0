# Two entry points do all set-up on a fresh machine: `make demo` and `make test`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test lint venv clean bench fuzz

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	$(BIN)/iapf compile
	touch $(STAMP)

venv: $(STAMP)

demo: $(STAMP)
	$(BIN)/iapf demo --out out/demo
	$(BIN)/iapf drive --scenario lab-crowd --animate out/demo/drive_lab-crowd.gif --plot out/demo/drive_lab-crowd.png

lint: $(STAMP)
	$(BIN)/ruff check src tests
	$(BIN)/ruff format --check src tests
	$(BIN)/mypy

test: $(STAMP) lint
	$(BIN)/pytest

# benchmarks: grid search against the peers, the potential field and cold start,
# experiment throughput (episodes/s, local workers and Dask), online driving, and BARN and
# crowded floors with four controllers (navigation.py; BARN from ../shared/data/barn);
# tables on stdout, JSON and plots in bench/results (figures in BENCHMARKS.md)
bench: $(STAMP)
	$(BIN)/pip install --quiet -e '.[bench]'
	$(BIN)/python bench/grid_search.py
	$(BIN)/python bench/fields.py
	$(BIN)/python bench/experiments.py
	$(BIN)/python bench/online.py
	$(BIN)/python bench/navigation.py

# fuzzing the file readers (2000 cases per test) and the whole command line (10,000 cases of
# the offline commands, 10,000 of iapf drive and bench run --drive); make test runs 25-50 of each
fuzz: $(STAMP)
	IAPF_FUZZ_EXAMPLES=2000 $(BIN)/pytest tests/test_fuzz.py -q
	IAPF_FUZZ_EXAMPLES=10000 IAPF_FUZZ_REPORT=out/fuzz-cli.json $(BIN)/pytest tests/test_fuzz_cli.py -q
	cat out/fuzz-cli.json

clean:
	rm -rf $(VENV) out .pytest_cache .mypy_cache .ruff_cache
