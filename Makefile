# polevault: the two quick-start commands are `make reproduce` and `make test`.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
OUT ?= out

.PHONY: reproduce test lint warm regenerate-equations check-generated bench clean

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip

# one stamp per extra set, so `make reproduce` installs only the runtime
$(VENV)/.stamp-run: pyproject.toml | $(PY)
	$(PY) -m pip install -q -e .
	touch $@

$(VENV)/.stamp-test: pyproject.toml | $(PY)
	$(PY) -m pip install -q -e '.[test]'
	touch $@

$(VENV)/.stamp-bench: pyproject.toml | $(PY)
	$(PY) -m pip install -q -e '.[test,bench]'
	touch $@

# compile every Numba kernel into the cache once, in parallel processes (one per core), before the
# first run; redone when a source changes.  Needs an install (either stamp above).
$(VENV)/.stamp-warm: pyproject.toml $(wildcard polevault/*.py generated/*.py)
	$(PY) -m polevault.warm
	touch $@

# `make reproduce` warms only what the reproduction runs (the takeoff-map kernels compile on first use)
$(VENV)/.stamp-warm-reproduce: pyproject.toml $(wildcard polevault/*.py generated/*.py)
	$(PY) -m polevault.warm --reproduce
	touch $@

warm: $(VENV)/.stamp-warm  ## fill the Numba cache (after an install), in parallel processes

reproduce: $(VENV)/.stamp-run  ## set up, then reproduce the paper into $(OUT)/
	@$(MAKE) --no-print-directory $(VENV)/.stamp-warm-reproduce
	$(PY) -m polevault reproduce --out $(OUT)

lint: $(VENV)/.stamp-test  ## ruff: lint, and check the formatting (`ruff format .` applies it)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

test: $(VENV)/.stamp-test  ## set up with the test extras, lint, then run the test suite
	@$(MAKE) --no-print-directory lint
	@$(MAKE) --no-print-directory warm
	$(PY) -m pytest -q

regenerate-equations: $(VENV)/.stamp-test  ## rerun the symbolic stage into generated/
	$(PY) -m derive

check-generated: $(VENV)/.stamp-test  ## fail when generated/ differs from what derive emits
	$(PY) -m derive --check

bench: $(VENV)/.stamp-bench  ## side-by-side benchmarks into benchmarks/results.json (about 5 minutes)
	$(PY) -m benchmarks

clean:
	rm -rf $(VENV) build *.egg-info $(OUT)
