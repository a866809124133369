# polevault: the two quick-start commands are `make reproduce` and `make test`.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
OUT ?= out
# the test suite runs in one pytest-xdist process per core, at most 8 (most of its time is single-threaded
# compiling in subprocesses; each file's tests stay in one process, so its module fixtures run once); the
# tests that time signals against a running command (marked `exclusive`) then run alone
TEST_JOBS ?= $(shell $(PYTHON) -c "import os; print(max(1, min(len(os.sched_getaffinity(0)), 8)))" 2>/dev/null || echo 1)
# $(RUN) writes the bytecode of the modules it imports, also where PYTHONDONTWRITEBYTECODE is set: the run
# environment is installed without compiling every module of SciPy and Matplotlib (most of pip's 15 s), and
# each module the warm-up and the reproduction import is compiled once, then loaded
RUN := PYTHONDONTWRITEBYTECODE= $(PY)
# uv (a fast installer, itself from PyPI) installs in about 2 s what pip takes 10-20 s for; where the
# interpreter's pip cannot fetch it, or uv cannot install (it reads no pip configuration: a machine that
# reaches packages only through pip's own indexes), the environment gets pip instead.
# $(call install,SPEC,UV-OPTIONS)
install = if [ -x $(VENV)/bin/uv ] && $(VENV)/bin/uv pip install -q --python $(PY) $(2) $(1); then :; \
	else { [ -x $(VENV)/bin/pip ] || $(PY) -m ensurepip; } && $(PY) -m pip install -q $(1); fi

# the bench install's spec: a comma inside a $(call) argument would split it
BENCH_SPEC := -e '.[test,bench]' pip

# `make extras EXTRAS=distributed` (or EXTRAS=units,tables): optional extras into the environment
# `make reproduce` uses (the distribution, polevault-uq, is installed from this checkout: no index has it)
EXTRAS ?=
EXTRA_NAMES := units distributed tables derive
EXTRAS_SPEC = -e '.[$(EXTRAS)]'
comma := ,

.PHONY: reproduce test lint typecheck warm regenerate-equations check-generated bench clean extras

# a venv without pip (ensurepip alone takes 3 s), uv put in by the interpreter's pip (>= 22.3 for --python);
# without them, pip in the venv
$(PY):
	$(PYTHON) -m venv --without-pip $(VENV)
	$(PYTHON) -m pip --python $(PY) install -q uv || { $(PY) -m ensurepip && $(PY) -m pip install -q --upgrade pip; }

# one stamp per extra set, so `make reproduce` installs only the runtime.  The test and bench environments
# compile all bytecode at install, as pip does (their first timed or tested imports must not compile it), and
# keep pip (the packaging tests run it)
$(VENV)/.stamp-run: pyproject.toml | $(PY)
	$(call install,-e .)
	touch $@

$(VENV)/.stamp-test: pyproject.toml | $(PY)
	$(call install,-e '.[test]' pip,--compile-bytecode)
	touch $@

$(VENV)/.stamp-bench: pyproject.toml | $(PY)
	$(call install,$(BENCH_SPEC),--compile-bytecode)
	touch $@

# compile every Numba kernel into the cache once, in parallel processes (one per core), before the
# first run; redone when a source changes.  Needs an install (either stamp above).
$(VENV)/.stamp-warm: pyproject.toml $(wildcard polevault/*.py polevault/*/*.py generated/*.py)
	$(RUN) -m polevault.warm
	touch $@

# `make reproduce` warms only what the reproduction runs (the takeoff-map kernels compile on first use)
$(VENV)/.stamp-warm-reproduce: pyproject.toml $(wildcard polevault/*.py polevault/*/*.py generated/*.py)
	$(RUN) -m polevault.warm --reproduce
	touch $@

extras: $(VENV)/.stamp-run  ## install optional extras: make extras EXTRAS=units,distributed,tables
	@test -n "$(EXTRAS)" -a -z "$(filter-out $(EXTRA_NAMES),$(subst $(comma), ,$(EXTRAS)))" || { \
	  echo "make extras: EXTRAS must name extras among $(EXTRA_NAMES) (comma-separated), got '$(EXTRAS)'" >&2; exit 2; }
	$(call install,$(EXTRAS_SPEC))

warm: $(VENV)/.stamp-warm  ## fill the Numba cache (after an install), in parallel processes

reproduce: $(VENV)/.stamp-run  ## set up, then reproduce the paper into $(OUT)/
	@$(MAKE) --no-print-directory $(VENV)/.stamp-warm-reproduce
	$(RUN) -m polevault reproduce --out $(OUT)

lint: $(VENV)/.stamp-test  ## ruff: lint, and check the formatting (`ruff format .` applies it)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

typecheck: $(VENV)/.stamp-test  ## mypy: type-check the package (the settings: [tool.mypy] in pyproject.toml)
	$(VENV)/bin/mypy

test: $(VENV)/.stamp-test  ## set up with the test extras, lint and type-check, then run the test suite
	@$(MAKE) --no-print-directory lint
	@$(MAKE) --no-print-directory typecheck
	@$(MAKE) --no-print-directory warm
	$(RUN) -m pytest -q --hypothesis-profile=ci -n $(TEST_JOBS) --dist loadfile -m "not exclusive"
	$(RUN) -m pytest -q --hypothesis-profile=ci -m exclusive

regenerate-equations: $(VENV)/.stamp-test  ## rerun the symbolic stage into generated/
	$(PY) -m derive

check-generated: $(VENV)/.stamp-test  ## fail when generated/ differs from what derive emits
	$(PY) -m derive --check

bench: $(VENV)/.stamp-bench  ## side-by-side benchmarks into benchmarks/results.json (about 5 minutes)
	$(RUN) -m benchmarks

clean:
	rm -rf $(VENV) build *.egg-info $(OUT)
