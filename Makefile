# errbudget: the two commands of the README.
#   make paper  -- create .venv if missing, install, run the main job
#   make test   -- same environment, run the whole test suite
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: paper test install bench clean

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --upgrade pip

$(STAMP): $(PY) pyproject.toml
	$(PY) -m pip install -e '.[test]'
	touch $(STAMP)

install: $(STAMP)

paper: $(STAMP)
	$(VENV)/bin/errbudget paper all

test: $(STAMP)
	$(PY) -m pytest -q

bench: $(STAMP)
	$(PY) benchmarks/bench_estimator.py
	$(PY) benchmarks/bench_simulate.py
	$(PY) benchmarks/bench_stability.py
	$(PY) benchmarks/bench_budget.py

clean:
	rm -rf $(VENV) build *.egg-info
