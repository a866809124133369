"""The resource budget (polevault.runtime.budget): what a run is refused for before it starts (memory it would need,
a duration it cannot finish in), and estimates that count what the run really does."""

from __future__ import annotations

import math
import re
import subprocess
import sys
import warnings

import numpy as np
import pytest

import polevault as pv
from polevault.model import march, takeoff
from polevault.model.trajectory import simulate, spring_outputs
from polevault.runtime import budget

EPS, TH0, V0 = 0.1, math.pi / 6, 0.432


# --- memory: the estimate counts the peak, and a run may have only a share of what is available ----------


def _spy_on_requests(monkeypatch) -> list:
    asked: list = []
    real = budget.require_memory

    def spy(nbytes, what, hint=""):
        asked.append(nbytes)
        return real(nbytes, what, hint)

    monkeypatch.setattr(budget, "require_memory", spy)
    return asked


@pytest.mark.parametrize("mode", ["release", "spring"])
def test_the_trajectory_budget_covers_what_simulate_allocates_at_its_peak(monkeypatch, peak_memory, mode):
    simulate(EPS, TH0, V0, mode=mode, t_end=10.0)  # kernels compiled and loaded outside the measurement
    asked = _spy_on_requests(monkeypatch)
    traj, peak = peak_memory(lambda: simulate(EPS, TH0, V0, mode=mode, t_end=2000.0))  # 2e6 points
    assert len(traj.t) == 2_000_001 + (mode == "release")
    need = max(asked)
    assert need >= peak, f"budget {need / len(traj.t):.0f} B per point, peak {peak / len(traj.t):.0f} B per point"
    assert need <= 1.5 * peak  # and not so pessimistic that it refuses what fits


def test_a_run_may_have_only_a_share_of_the_available_memory(monkeypatch):
    # 1e6 points: ~214 MiB at the peak, refused with 300 MiB available (the system keeps the rest)
    monkeypatch.setattr(budget, "available_bytes", lambda: 300 * 2**20)
    monkeypatch.delenv(budget.MEMORY_LIMIT_ENV, raising=False)
    with pytest.raises(
        ValueError, match=r"would need 2\d\d MiB of memory, more than the 150 MiB one run .*shorten `t_end`"
    ):
        simulate(EPS, TH0, V0, t_end=1000.0)
    monkeypatch.setattr(budget, "available_bytes", lambda: 600 * 2**20)
    assert len(simulate(EPS, TH0, V0, t_end=1000.0).t) == 1_000_002


def test_the_memory_limit_can_be_set_in_the_environment(monkeypatch):
    monkeypatch.setenv(budget.MEMORY_LIMIT_ENV, "20MiB")
    with pytest.raises(ValueError, match=r"more than the 20 MiB allowed by POLEVAULT_MEMORY_LIMIT; shorten `t_end`"):
        simulate(EPS, TH0, V0, t_end=100.0)  # 1e5 points, ~21 MiB
    monkeypatch.setenv(budget.MEMORY_LIMIT_ENV, "1e9")
    assert len(simulate(EPS, TH0, V0, t_end=100.0).t) == 100_002


@pytest.mark.parametrize("text", ["lots", "-5GiB", "4 parsecs", "0", "nan"])
def test_a_memory_limit_that_is_not_a_size_is_named(monkeypatch, text):
    monkeypatch.setenv(budget.MEMORY_LIMIT_ENV, text)
    with pytest.raises(ValueError, match=f"`POLEVAULT_MEMORY_LIMIT` must be a positive size .*got {text!r}"):
        simulate(EPS, TH0, V0, t_end=1.0)


def test_spring_outputs_refuses_a_step_grid_it_cannot_hold():
    # numpy's MemoryError for 7.28 TiB before
    with pytest.raises(ValueError, match=r"the steps to t = 1e\+06 at `dt` = 1e-06 .* would need [0-9.]+ TiB"):
        spring_outputs([0.0, 1e6], vartheta0=V0, dt=1e-6)


# --- duration: the Monte Carlo estimate counts the nominal takeoff solve at the run's dt -----------------


def _estimate_seconds(call) -> float:
    """The duration a run warns of, in seconds (the warning raised as an error: nothing runs)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        with pytest.raises(RuntimeWarning, match="estimated to take") as info:
            call()
    value, unit = re.search(r"estimated to take about ([0-9.e+]+) (days|h|min|s)\b", str(info.value)).groups()
    return float(value) * {"days": 86400.0, "h": 3600.0, "min": 60.0, "s": 1.0}[unit]


def _solve_steps(dt: float) -> int:
    """First-order steps the ideal takeoff solve integrates at ``dt``, counted (not estimated)."""
    steps = [0]
    real = march.march

    def counting(*args, **kwargs):
        out = real(*args, **kwargs)
        steps[0] += out[1]
        return out

    takeoff.march.march = counting
    try:
        takeoff.ideal_release(EPS, TH0, dt=dt)
    finally:
        takeoff.march.march = real
    return steps[0]


@pytest.mark.parametrize(
    "run",
    [lambda: pv.monte_carlo(0.05, 64, dt=1e-5), lambda: pv.collocation(0.05, q=5, dt=1e-5)],
    ids=["mc", "collocation"],
)
def test_the_ensemble_estimate_counts_the_takeoff_solve_and_warns_before_it(monkeypatch, run):
    # mc --dt 1e-6 --n 1000 took 110 s where its estimate said 5 s: the takeoff solve that finds
    # vartheta0 (~63 integrations of the first-order system at dt) was not counted, and ran before the warning
    monkeypatch.setattr(budget, "WARN_SECONDS", 1.0)
    real = takeoff._solve

    def fine_solve_comes_after_the_warning(eps, theta0, vartheta0, *, dt, **rest):
        assert dt >= 1e-3, f"the takeoff was solved at dt = {dt:g} before any warning"
        return real(eps, theta0, vartheta0, dt=dt, **rest)

    monkeypatch.setattr(takeoff, "_solve", fine_solve_comes_after_the_warning)
    seconds = _estimate_seconds(run)
    solve = _solve_steps(1e-3) * 100 * budget.NS_PER_STEP[1] * 1e-9  # the same steps at dt = 1e-5
    assert 0.8 * solve <= seconds <= 2.0 * solve  # 64 samples or 25 nodes cost little beside the solve


def test_the_mc_estimate_scales_with_the_step(monkeypatch):
    monkeypatch.setattr(budget, "WARN_SECONDS", 0.0)
    coarse = _estimate_seconds(lambda: pv.monte_carlo(0.05, 1000, dt=1e-4))
    fine = _estimate_seconds(lambda: pv.monte_carlo(0.05, 1000, dt=1e-6))
    assert 95 <= fine / coarse <= 105


def test_the_mc_estimate_counts_the_threads_asked_for(monkeypatch):
    monkeypatch.setattr(budget, "WARN_SECONDS", 0.0)
    one = _estimate_seconds(lambda: pv.monte_carlo(0.05, 64000, vartheta0=V0, threads=1))
    assert _estimate_seconds(lambda: pv.monte_carlo(0.05, 64000, vartheta0=V0, threads=2)) == pytest.approx(
        one / 2, rel=0.01
    )


# --- what cannot finish is refused, naming what to lower; what merely takes long warns --------------------


@pytest.mark.parametrize(
    "call, named",
    [
        (lambda: pv.monte_carlo(0.05, 10**20, vartheta0=V0), "`n`"),
        (lambda: pv.monte_carlo(0.05, 10**15, dt=1e-5), "`n` (`--n` on the command line) or raise `dt`"),
        (lambda: pv.sobol(0.05, method="mc", n=10**18, vartheta0=V0), "`n`"),
        (lambda: pv.clearance_probability(1.6, method="collocation", n=10**15), "`n`"),
        (lambda: pv.optimize_takeoff(bounds={"theta0": (0.35, 0.87)}, check_n=10**18), "`check_n`"),
    ],
    ids=["mc", "mc-fine-dt", "sobol", "clearance-draws", "optimize-check"],
)
def test_a_run_that_cannot_finish_is_refused_naming_what_to_lower(call, named):
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # before: the warning (the run then started anyway)
        with pytest.raises(ValueError, match=r"estimated to take about [0-9.e+]+ days .*cannot finish; lower ") as info:
            call()
    assert named in str(info.value)


def test_a_long_run_that_can_finish_still_only_warns():
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        with pytest.raises(RuntimeWarning, match=r"estimated to take about [0-9.]+ days"):
            pv.monte_carlo(0.05, 10**12, vartheta0=V0)  # days, not years


def test_the_cli_refuses_a_sample_count_that_cannot_finish_with_exit_2_and_one_line():
    # before: "5.9e+09 days" warned, and the run started (the subprocess is bounded by its timeout)
    run = subprocess.run(
        [sys.executable, "-m", "polevault", "mc", "--n", "99999999999999999999", "--quiet"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 2, run.stderr
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("polevault mc: error: "), run.stderr
    assert "`--n`" in lines[0] and "cannot finish" in lines[0]


def test_an_estimate_that_is_not_a_number_is_refused():
    with pytest.raises(ValueError, match="cannot finish; lower `n`"):
        budget.warn_duration(math.inf, "a run", lower="`n`")
    with pytest.raises(ValueError, match="cannot finish"):
        budget.warn_duration(np.nan, "a run")
