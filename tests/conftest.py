"""Shared fixtures and helpers of the polevault test suite.

Everything here is generic (sampling valid points, calling a kernel into a fresh ``out``, central
finite differences, slot-wise comparisons) so that tests of the runtime modules can reuse it.

Helpers are handed to tests as session-scoped fixtures (``call``, ``fd``, ``assert_slots_close``,
``sample``, ``strategies``) instead of being imported from this file, so the suite does not depend on
``conftest`` being importable as a module.  Hypothesis tests draw from the ``strategies`` fixture with
``@given(data=st.data())``.

Layouts (see ``derive/catalog.py`` and the metadata of ``polevault.generated.polar``, read here through
``polevault.model.kernels``): state s = (r, r', theta, theta'), parameters p in the order of
``kernels.PARAM_NAMES`` (today eps, vartheta0, theta0); augmented vectors z1 (16 slots) and z2 (40 slots
with three parameters) are parameter-major: z[4 + 4 j + i] = d s_i / d p_j and
z[16 + 4 m + i] = d^2 s_i / d p_j d p_k with (j, k) = PAIRS[m].
"""

from __future__ import annotations

import os
import re
import sys
from collections.abc import Callable, Iterable
from itertools import combinations_with_replacement
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

#: the project root (the directory holding pyproject.toml, derive/ and generated/)
ROOT = Path(__file__).resolve().parents[1]
# derive/ is a build-time package that is deliberately not installed: make it importable for tests
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

# --- valid domain -------------------------------------------------------------------------------
#: bounds of the state slots (r, r', theta, theta')
STATE_BOUNDS = ((0.5, 1.5), (-1.0, 1.0), (0.1, 1.4), (-1.0, 1.0))
from polevault.model import kernels  # noqa: E402  (after the path set-up; prepares the Numba cache first)

#: the parameters, in the order of the generated metadata (a new parameter needs bounds and a nominal below)
PARAM_NAMES = tuple(kernels.PARAM_NAMES)
#: bounds of each parameter where the tests sample it
_PARAM_BOUNDS = {"eps": (0.05, 0.2), "vartheta0": (0.2, 0.8), "theta0": (0.3, 1.2)}
PARAM_BOUNDS = tuple(_PARAM_BOUNDS[name] for name in PARAM_NAMES)
#: bounds of every sensitivity slot (first and second order)
SENS_BOUNDS = (-1.0, 1.0)
#: bounds of the Cartesian state (x, y, x', y'): |(x, y)| stays in about [0.5, 1.5]
CART_BOUNDS = ((-1.0, 1.0), (0.5, 1.4), (-1.0, 1.0), (-1.0, 1.0))

N_STATE = len(kernels.STATE_NAMES)
N_PARAM = len(PARAM_NAMES)
PAIRS = tuple(combinations_with_replacement(range(N_PARAM), 2))
N_AUG = {0: N_STATE, 1: N_STATE * (1 + N_PARAM), 2: N_STATE * (1 + N_PARAM + len(PAIRS))}

#: the paper's nominal point (Table 1): eps0 = 0.1, takeoff vartheta0 ~ 0.432, theta0 = pi / 6
_NOMINAL = {"eps": 0.1, "vartheta0": 0.432, "theta0": float(np.pi / 6)}
NOMINAL_P = tuple(_NOMINAL[name] for name in PARAM_NAMES)


def pair_index(j: int, k: int) -> int:
    """Slot m of the unordered parameter pair (j, k) in the second-order layout."""
    return PAIRS.index((min(j, k), max(j, k)))


def sens1_slot(i: int, j: int, n: int = N_STATE) -> int:
    """Slot of d q_i / d p_j in an order-1 layout of a base vector with ``n`` entries."""
    return n + n * j + i


def sens2_slot(i: int, j: int, k: int, n: int = N_STATE) -> int:
    """Slot of d^2 q_i / d p_j d p_k in an order-2 layout of a base vector with ``n`` entries."""
    return n * (1 + N_PARAM) + n * pair_index(j, k) + i


def z1_direction(z: np.ndarray, k: int) -> np.ndarray:
    """d z1 / d p_k for z1 = z[:16] along a trajectory: s moves along S_k, S_j along S_(jk).

    ``z`` is an order-2 augmented vector (40 slots); the result has 16 slots.
    """
    d = np.zeros(N_AUG[1])
    d[:N_STATE] = z[sens1_slot(0, k) : sens1_slot(0, k) + N_STATE]
    for j in range(N_PARAM):
        for i in range(N_STATE):
            d[sens1_slot(i, j)] = z[sens2_slot(i, j, k)]
    return d


# --- calling kernels ----------------------------------------------------------------------------
_OUT_SHAPE = re.compile(r"out : float64 array, shape \((\d+),\)")


def out_size(kernel) -> int:
    """Length of a generated kernel's ``out`` array, read from its docstring."""
    match = _OUT_SHAPE.search(kernel.__doc__ or "")
    if match is None:
        raise ValueError(f"kernel {getattr(kernel, '__name__', kernel)} documents no out shape")
    return int(match.group(1))


def call(kernel, *args, size: int | None = None) -> np.ndarray:
    """Call ``kernel(*args, out)`` on a fresh NaN-filled ``out`` and return ``out``.

    Array arguments are passed as contiguous float64 copies.  Asserts the kernel contract: it returns
    None and writes every slot (no NaN left behind from the fill).
    """
    n = out_size(kernel) if size is None else size
    out = np.full(n, np.nan)
    conv = [np.ascontiguousarray(a, dtype=np.float64).copy() if np.ndim(a) else float(a) for a in args]
    result = kernel(*conv, out)
    assert result is None, f"{kernel.__name__} returned {result!r}, kernels must return None"
    assert not np.isnan(out).any(), f"{kernel.__name__} left slots {np.flatnonzero(np.isnan(out))} unwritten"
    return out


def fd(fun: Callable[[float], np.ndarray], h: float) -> np.ndarray:
    """Central difference (fun(h) - fun(-h)) / (2 h) of a function of a scalar offset."""
    return (np.asarray(fun(h)) - np.asarray(fun(-h))) / (2.0 * h)


def assert_slots_close(
    actual, expected, tol: float, names: Iterable[str] | None = None, skip: Iterable[int] = (), label: str = ""
) -> None:
    """Assert |a - b| <= tol * max(1, |b|) slot-wise (mixed absolute/relative criterion).

    ``b`` is the reference.  Slots in ``skip`` are not compared.  The message names every failing
    slot (by ``names`` when given) with both values.
    """
    a = np.asarray(actual, dtype=float).ravel()
    b = np.asarray(expected, dtype=float).ravel()
    assert a.shape == b.shape, f"{label}: shape {a.shape} != reference shape {b.shape}"
    names = list(names) if names is not None else [str(i) for i in range(a.size)]
    err = np.abs(a - b)
    bound = tol * np.maximum(1.0, np.abs(b))
    bad = [i for i in range(a.size) if i not in set(skip) and not (err[i] <= bound[i])]
    if bad:
        lines = [f"  slot {i} ({names[i]}): got {a[i]!r}, reference {b[i]!r}, |diff| {err[i]:.3e}" for i in bad[:12]]
        raise AssertionError(f"{label}: {len(bad)} slot(s) exceed tol {tol:g} * max(1, |ref|):\n" + "\n".join(lines))


# --- sampling -----------------------------------------------------------------------------------
def _uniform(rng: np.random.Generator, bounds, n: int) -> np.ndarray:
    lo = np.array([b[0] for b in bounds])
    hi = np.array([b[1] for b in bounds])
    return lo + (hi - lo) * rng.random((n, len(bounds)))


class Sampler:
    """Random valid points (numpy), rows are points."""

    def __init__(self, rng: np.random.Generator):
        self.rng = rng

    def states(self, n: int) -> np.ndarray:
        """(n, 4) states within STATE_BOUNDS."""
        return _uniform(self.rng, STATE_BOUNDS, n)

    def params(self, n: int) -> np.ndarray:
        """(n, N_PARAM) parameters within PARAM_BOUNDS."""
        return _uniform(self.rng, PARAM_BOUNDS, n)

    def augmented(self, n: int, order: int) -> np.ndarray:
        """(n, N_AUG[order]) augmented states: valid state, sensitivity slots in SENS_BOUNDS."""
        sens = [SENS_BOUNDS] * (N_AUG[order] - N_STATE)
        return np.hstack([self.states(n), _uniform(self.rng, sens, n)]) if sens else self.states(n)

    def cartesian(self, n: int) -> np.ndarray:
        """(n, 4) Cartesian states within CART_BOUNDS."""
        return _uniform(self.rng, CART_BOUNDS, n)


def _strategies() -> SimpleNamespace:
    from hypothesis import strategies as st

    def vec(bounds):
        return st.tuples(*(st.floats(lo, hi, allow_nan=False, allow_infinity=False) for lo, hi in bounds)).map(
            lambda t: np.array(t, dtype=np.float64)
        )

    def augmented(order: int):
        return vec(STATE_BOUNDS + (SENS_BOUNDS,) * (N_AUG[order] - N_STATE))

    return SimpleNamespace(
        state=lambda: vec(STATE_BOUNDS),
        params=lambda: vec(PARAM_BOUNDS),
        augmented=augmented,
        cartesian=lambda: vec(CART_BOUNDS),
        floats=lambda lo, hi: st.floats(lo, hi, allow_nan=False, allow_infinity=False),
    )


# --- Hypothesis profiles ------------------------------------------------------------------------
#: the derandomized profile (the same examples in every run, so a run cannot flake): `make test` and CI
#: (`.ci/run` calls `make test`) choose it with `--hypothesis-profile=ci`; so does a set CI variable
CI_PROFILE = "ci"


def _register_hypothesis_profiles() -> str:
    """Register "ci" and "dev" (Hypothesis's random search) and load "dev", or "ci" where the CI variable
    is set.  At import, before the test modules build their ``settings`` objects, and before Hypothesis's
    pytest plugin loads the profile ``--hypothesis-profile`` names."""
    from hypothesis import settings

    # recent Hypothesis versions load a similar built-in "ci" profile on their own; older ones do not
    settings.register_profile(CI_PROFILE, derandomize=True, database=None, deadline=None, print_blob=True)
    settings.register_profile("dev", parent=settings.get_profile("default"))
    in_ci = os.environ.get("CI", "").strip().lower() not in ("", "0", "false", "no")
    name = CI_PROFILE if in_ci else "dev"
    settings.load_profile(name)
    return name


#: the profile loaded at import (``--hypothesis-profile`` may load another before collection)
HYPOTHESIS_PROFILE = _register_hypothesis_profiles()


def _hypothesis_profile() -> str:
    from hypothesis import settings

    return f"hypothesis profile: {settings.get_current_profile_name()} (derandomize={settings.default.derandomize})"


def pytest_report_header(config):
    return _hypothesis_profile()


def pytest_terminal_summary(terminalreporter):
    terminalreporter.write_line(f"{_hypothesis_profile()}; `make test` and CI run --hypothesis-profile={CI_PROFILE}")


# --- fixtures -----------------------------------------------------------------------------------
def pytest_configure(config):
    config.addinivalue_line("markers", "slow: takes several seconds (subprocesses, builds, installs)")
    config.addinivalue_line(
        "markers",
        "exclusive: times signals against a running command; `make test` runs these alone, after the parallel part",
    )


@pytest.fixture(scope="session")
def root() -> Path:
    """Project root directory."""
    return ROOT


@pytest.fixture
def rng() -> np.random.Generator:
    """A freshly seeded generator (same points in every run)."""
    return np.random.default_rng(20240607)


@pytest.fixture
def sample(rng) -> Sampler:
    """Random valid points drawn from ``rng``."""
    return Sampler(rng)


@pytest.fixture(scope="session")
def strategies() -> SimpleNamespace:
    """Hypothesis strategies of valid points: ``state()``, ``params()``, ``augmented(order)``, ``cartesian()``."""
    return _strategies()


@pytest.fixture(scope="session")
def helpers() -> SimpleNamespace:
    """Module-level helpers of this file as one namespace (bounds, layouts, slot arithmetic)."""
    return SimpleNamespace(
        ROOT=ROOT,
        STATE_BOUNDS=STATE_BOUNDS,
        PARAM_BOUNDS=PARAM_BOUNDS,
        PAIRS=PAIRS,
        N_AUG=N_AUG,
        NOMINAL_P=NOMINAL_P,
        pair_index=pair_index,
        sens1_slot=sens1_slot,
        sens2_slot=sens2_slot,
        z1_direction=z1_direction,
        out_size=out_size,
    )


@pytest.fixture(scope="session", name="call")
def call_fixture():
    """``call(kernel, *args, size=None) -> out`` (see :func:`call`)."""
    return call


@pytest.fixture(scope="session", name="fd")
def fd_fixture():
    """``fd(fun, h)``: central difference of a function of a scalar offset."""
    return fd


@pytest.fixture(scope="session", name="assert_slots_close")
def assert_slots_close_fixture():
    """``assert_slots_close(actual, expected, tol, names=None, skip=(), label="")``."""
    return assert_slots_close


def _peak_memory(fn: Callable):
    """(fn(), peak bytes traced by tracemalloc while it ran)."""
    import tracemalloc

    tracemalloc.start()
    try:
        out = fn()
        return out, tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


@pytest.fixture(scope="session", name="peak_memory")
def peak_memory_fixture():
    """``peak_memory(fn) -> (fn(), peak bytes)``: what a call allocates at most (tracemalloc)."""
    return _peak_memory


@pytest.fixture(scope="session")
def warmed_cache(tmp_path_factory) -> Path:
    """A NUMBA_CACHE_DIR as after `make warm`: ``python -m polevault.warm --jobs 2`` run once per session into
    an empty folder (it must succeed).  Tests copy it (``shutil.copytree``) before running anything on it."""
    import subprocess

    cache = tmp_path_factory.mktemp("warmed-cache")
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    warm = subprocess.run(
        [sys.executable, "-m", "polevault.warm", "--jobs", "2"], capture_output=True, text=True, env=env, timeout=900
    )
    assert warm.returncode == 0, warm.stderr
    return cache
