# Two commands for a fresh machine:
#   make run    -> creates .venv if missing, installs stallscope, runs `snakemake -j2` on config/config.yaml
#   make test   -> creates .venv if missing, installs stallscope[test], runs the test suite
# Both install the exact versions of requirements.lock (pip constraints); `make lock` rewrites it from .venv.
PYTHON ?= python3
VENV   ?= .venv
BIN     = $(VENV)/bin
STAMP   = $(VENV)/.stallscope-installed

# The model's matrices are small (~100 states): one BLAS thread per process is fastest, and it keeps
# `snakemake -j2` and parallel tests from oversubscribing the cores.
export OMP_NUM_THREADS ?= 1
export OPENBLAS_NUM_THREADS ?= 1
export MKL_NUM_THREADS ?= 1

.PHONY: run test lint bench clean-reports lock

$(STAMP): pyproject.toml requirements.lock
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -c requirements.lock -e '.[test]'
	touch $(STAMP)

# requirements.lock = `pip freeze` of .venv filtered to the dependency closure of pyproject.toml (tools/lock.py).
# To move to newer versions: `.venv/bin/pip install --upgrade -e '.[test]'`, check `make test` (and `make run`),
# then `make lock` and commit requirements.lock with the results it produced.
lock:
	test -x $(BIN)/python || { echo "no $(BIN)/python: run make test first"; exit 1; }
	$(BIN)/python tools/lock.py requirements.lock

run: $(STAMP)
	PATH="$(CURDIR)/$(BIN):$$PATH" $(BIN)/snakemake -j2

test: $(STAMP)
	PATH="$(CURDIR)/$(BIN):$$PATH" $(BIN)/python -m pytest -q -n 2 --dist loadgroup --durations=15

lint: $(STAMP)
	PATH="$(CURDIR)/$(BIN):$$PATH" $(BIN)/ruff check analysis
	PATH="$(CURDIR)/$(BIN):$$PATH" $(BIN)/ruff format --check analysis tests benchmarks workflow tools
	PATH="$(CURDIR)/$(BIN):$$PATH" $(BIN)/snakemake --lint

bench: $(STAMP)
	PATH="$(CURDIR)/$(BIN):$$PATH" $(BIN)/python -m pytest benchmarks/bench_model.py benchmarks/bench_simulator.py benchmarks/bench_processing.py --benchmark-enable -q -s
	PATH="$(CURDIR)/$(BIN):$$PATH" $(BIN)/python benchmarks/bench_sysid.py

clean-reports:
	rm -rf reports/* .snakemake
