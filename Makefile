# Two entry points do all set-up on a fresh machine: `make demo` and `make test`.
#
# Every tool that tests, lints and builds the docs is pinned in requirements/constraints.txt
# (the runtime dependencies keep their ranges in pyproject.toml; the constraints pin the
# versions they are tested with). `make lock` refreshes the pins from the newest releases;
# `make test-lowest` runs the suite on the lowest runtime versions pyproject.toml admits.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
COMPILED := $(VENV)/.compiled
CONSTRAINTS := requirements/constraints.txt
# PIP_CONSTRAINT (not -c) so that the isolated build of the package is pinned too
PIP := PIP_CONSTRAINT=$(abspath $(CONSTRAINTS)) $(BIN)/pip --disable-pip-version-check
PYTEST_WORKERS ?= auto

.PHONY: demo test check lint docs venv clean bench fuzz lock test-lowest

$(STAMP): pyproject.toml $(CONSTRAINTS)
	$(PYTHON) -m venv $(VENV)
	$(PIP) install --quiet pip setuptools wheel
	$(PIP) install --quiet -e '.[test,docs]'
	touch $(STAMP)

# every kernel compiled into numba's cache once, so that no command waits for it
$(COMPILED): $(STAMP) $(shell find src/iapf -name '*.py')
	$(BIN)/iapf compile
	touch $(COMPILED)

venv: $(COMPILED)

demo: $(COMPILED)
	$(BIN)/iapf demo --out out/demo
	$(BIN)/iapf drive --scenario lab-crowd --animate out/demo/drive_lab-crowd.gif --plot out/demo/drive_lab-crowd.png

lint: $(STAMP)
	$(BIN)/ruff check src tests bench tools
	$(BIN)/ruff format --check src tests bench tools
	$(BIN)/mypy

# the whole of make test, timed: set-up, lint, the docs, then the suite on every core
test:
	@start=$$(date +%s); \
	$(MAKE) --no-print-directory check && \
	echo "make test: everything passed in $$(( $$(date +%s) - start )) s"

# the kernels compile (one core) while lint and the docs run beside them; then the suite,
# its tests shared out to every core as they go (worksteal), the slowest named at the end;
# the docs step built the site strictly, so the suite's own strict build is skipped there
check: $(STAMP)
	$(MAKE) --no-print-directory -j3 lint docs $(COMPILED)
	IAPF_SITE_BUILT=1 $(BIN)/pytest -n $(PYTEST_WORKERS) --dist worksteal --durations=10

# the pins: a fresh venv with the newest releases that pyproject.toml admits, frozen
lock:
	rm -rf .venv-lock
	$(PYTHON) -m venv .venv-lock
	.venv-lock/bin/pip install --quiet --upgrade pip setuptools wheel
	.venv-lock/bin/pip install --quiet -e '.[test,docs,plot,ros,dask]'
	{ echo "# Pins of every package the tests, lint and docs run with (make lock writes this)."; \
	  echo "# Runtime ranges live in pyproject.toml; refresh: make lock, then make test."; \
	  .venv-lock/bin/pip freeze --all --exclude-editable; } > $(CONSTRAINTS)
	rm -rf .venv-lock

# the runtime dependencies at the lowest versions pyproject.toml admits (a venv of its own;
# the pins of what they depend on are left to pip)
LOWEST_NAMES := numpy|scipy|numba|llvmlite|pyyaml|pillow|tqdm|pyarrow|matplotlib|contourpy|distributed|dask|rosbags|cloudpickle|fsspec|partd|toolz|zict|tornado|msgpack|click|locket|importlib.metadata|zipp|packaging|jinja2|psutil|tblib|sortedcontainers|pyyaml|urllib3|lz4|ruamel.yaml|ruamel.yaml.clib
test-lowest:
	rm -rf .venv-lowest
	$(PYTHON) -m venv .venv-lowest
	grep -viE '^($(LOWEST_NAMES))==' $(CONSTRAINTS) > .venv-lowest/constraints.txt
	cat requirements/lowest.txt >> .venv-lowest/constraints.txt
	PIP_CONSTRAINT=$(abspath .venv-lowest/constraints.txt) .venv-lowest/bin/pip install --quiet -e '.[test]'
	.venv-lowest/bin/iapf compile
	.venv-lowest/bin/pytest -n $(PYTEST_WORKERS) -p no:cacheprovider

# the documentation site (out/site): the generated pages checked against the code, then
# mkdocs build --strict (every link, anchor and API reference must resolve)
docs: $(STAMP)
	$(BIN)/python tools/gen_reference.py --check
	$(BIN)/python bench/report.py --check
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --quiet

# benchmarks: grid search against the peers, the potential field and cold start,
# experiment throughput (episodes/s, local workers and Dask), online driving, and BARN and
# crowded floors with four controllers (navigation.py; BARN from ../shared/data/barn);
# tables on stdout, JSON and plots in bench/results (figures in BENCHMARKS.md)
bench: $(STAMP)
	$(PIP) install --quiet -e '.[bench]'
	$(BIN)/python bench/grid_search.py
	$(BIN)/python bench/fields.py
	$(BIN)/python bench/experiments.py
	$(BIN)/python bench/online.py
	$(BIN)/python bench/navigation.py

# fuzzing the file readers (2000 cases per test) and the whole command line (10,000 cases of
# the offline commands, 10,000 of iapf drive and bench run --drive); make test runs 25-50 of each
fuzz: $(STAMP)
	IAPF_FUZZ_EXAMPLES=2000 $(BIN)/pytest tests/io/test_fuzz.py -q
	IAPF_FUZZ_EXAMPLES=10000 IAPF_FUZZ_REPORT=out/fuzz-cli.json $(BIN)/pytest tests/cli/test_fuzz_cli.py -q
	cat out/fuzz-cli.json

clean:
	rm -rf $(VENV) out .pytest_cache .mypy_cache .ruff_cache
