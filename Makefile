# errbudget: the two commands of the README.
#   make paper  -- create .venv if missing, install errbudget (runtime dependencies only), run the main job
#   make test   -- same environment plus the test tools, run the whole test suite
#   make docs   -- same environment plus Sphinx: the documentation into docs/_build/html (warnings are errors)
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
RUN    := $(VENV)/.installed-run
TEST   := $(VENV)/.installed-test
DOCS   := $(VENV)/.installed-docs

.PHONY: paper test docs install bench fuzz clean

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --upgrade pip

$(RUN): $(PY) pyproject.toml
	$(PY) -m pip install -e .
	touch $(RUN)

$(TEST): $(RUN)
	$(PY) -m pip install -e '.[test]'
	touch $(TEST)

$(DOCS): $(RUN)
	$(PY) -m pip install -e '.[docs]'
	touch $(DOCS)

install: $(RUN)

paper: $(RUN)
	$(VENV)/bin/errbudget paper all --force

# two test processes, one per core (pytest-xdist); a module's tests stay in one process, so its
# module-scoped fixtures (the benchmark smoke runs, the fuzz records, a cluster) are built once.
# Bytecode is written (PYTHONDONTWRITEBYTECODE cleared, where a machine sets it): the suite starts
# about 240 Python processes (CLI runs, benchmark scripts, Dask workers) that would each compile
# errbudget's sources again, and pytest caches its rewritten test modules only where bytecode is
# written (else both test processes rewrite all of them at every run: about 5 s each). One
# BLAS/OpenMP thread per process: the two test processes already fill both cores, and a BLAS pool
# of two threads in each (and in every child) would only spin against the other.
test: $(TEST)
	PYTHONDONTWRITEBYTECODE= OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 \
	    $(PY) -m pytest -q -n 2 --dist loadscope --no-loadscope-reorder

docs: $(DOCS)
	$(PY) -m sphinx -W --keep-going -b html docs docs/_build/html
	$(PY) docs/check_links.py docs/_build/html

bench: $(TEST)
	$(PY) benchmarks/bench_estimator.py
	$(PY) benchmarks/bench_simulate.py
	$(PY) benchmarks/bench_stability.py
	$(PY) benchmarks/bench_budget.py

fuzz: $(TEST)
	$(PY) benchmarks/fuzz.py --examples 21000 --cli 60

clean:
	rm -rf $(VENV) build *.egg-info docs/_build docs/generated
