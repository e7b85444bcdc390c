# Two entry points: `make demo` (set up + run the main job) and `make test` (set up + run the tests).
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-dev
RUN    := $(VENV)/.installed

.PHONY: demo test lint bench docs clean

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

$(RUN): $(PY) pyproject.toml
	$(PY) -m pip install --quiet -e .
	touch $(RUN)

$(STAMP): $(PY) pyproject.toml
	$(PY) -m pip install --quiet -e ".[dev]"
	touch $(RUN) $(STAMP)

demo: $(RUN)
	MPLBACKEND=Agg $(PY) -m pymoo_hmobbpso demo --out demo-out

test: $(STAMP)
	$(PY) -m ruff check pymoo_hmobbpso tests benchmarks examples
	MPLBACKEND=Agg $(PY) -m pytest -q

lint: $(STAMP)
	$(PY) -m ruff check pymoo_hmobbpso tests benchmarks examples

bench: $(STAMP)
	$(PY) benchmarks/evaluate.py

docs: $(STAMP)
	$(PY) -m mkdocs build --strict

clean:
	rm -rf $(VENV) demo-out site build dist .pytest_cache
