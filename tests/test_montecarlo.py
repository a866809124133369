"""Monte Carlo: correctness against the SciPy reference on the same draws, determinism under chunking
and threading, failures excluded and counted, validation, per-sample release outcomes, O(grid) memory.

The draws are reproduced from the standard normals of the counter-based stream (beta0 (1 + sigma aleph),
aleph from ``streams.standard_normals(seed, 0, n, n_random)``, tested on its own in test_streams), so
the reference moments are numpy moments of SciPy trajectories at exactly the parameters Monte Carlo
sampled.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import numba
import numpy as np
import pytest

from polevault.model import kernels
from polevault.uncertainty.montecarlo import CHUNK, monte_carlo, release_samples
from polevault.uncertainty.streams import standard_normals

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference as ref  # noqa: E402

EPS, THETA0 = 0.1, math.pi / 6
V0 = 0.431793802181272  # an input: the ideal takeoff speed of the SciPy reference, reference.reference_takeoff(0.1, pi/6)
INVALID = "non-positive or out-of-range parameter"


def _draws(seed: int, n: int, sigma: dict, random=("eps", "vartheta0")) -> np.ndarray:
    p0 = {"eps": EPS, "vartheta0": V0, "theta0": THETA0}
    z = standard_normals(seed, 0, n, len(random))
    out = np.tile([EPS, V0, THETA0], (n, 1))
    for col, name in enumerate(random):
        j = kernels.PARAM_NAMES.index(name)
        out[:, j] = p0[name] * (1 + sigma[name] * z[:, col])
    return out


# --- correctness against SciPy on the same samples ------------------------------------------------
def test_spring_moments_match_scipy_on_the_same_draws():
    n, seed, sigma = 40, 9, {"eps": 0.05, "vartheta0": 0.1}
    mc = monte_carlo(sigma, n, eps=EPS, theta0=THETA0, vartheta0=V0, seed=seed)
    params = _draws(seed, n, sigma)
    xy = np.array([ref.cartesian(ref.reference_state(e, v, th, mc.t))[:, :2] for e, v, th in params])  # (n, G, 2)
    assert mc.n == n and mc.n_failed == 0 and mc.failures == {}
    np.testing.assert_allclose(mc.mean_x, xy[:, :, 0].mean(axis=0), rtol=0, atol=1e-9)
    np.testing.assert_allclose(mc.mean_y, xy[:, :, 1].mean(axis=0), rtol=0, atol=1e-9)
    np.testing.assert_allclose(mc.std_x, xy[:, :, 0].std(axis=0, ddof=1), rtol=0, atol=1e-9)
    np.testing.assert_allclose(mc.std_y, xy[:, :, 1].std(axis=0, ddof=1), rtol=0, atol=1e-9)
    # standard errors: std / sqrt(n) for the mean, std / sqrt(2 (n - 1)) for the std
    np.testing.assert_allclose(mc.se["mean_y"], mc.std_y / math.sqrt(n), rtol=1e-14)
    np.testing.assert_allclose(mc.se["std_x"], mc.std_x / math.sqrt(2 * (n - 1)), rtol=1e-14)
    assert mc.release is None and mc.method == "mc" and mc.mode == "spring"


def test_release_moments_match_scipy_on_the_same_draws():
    n, seed, sigma = 40, 10, {"eps": 0.05, "vartheta0": 0.05, "theta0": 0.02}
    random = kernels.PARAM_NAMES
    mc = monte_carlo(sigma, n, eps=EPS, theta0=THETA0, vartheta0=V0, random=random, mode="release", seed=seed)
    params = _draws(seed, n, sigma, random)
    outs, xy = [], []
    for e, v, th in params:
        out = ref.release_outcomes(e, v, th)
        outs.append([out[k] for k in kernels.RELEASE_NAMES])
        tau = out["tau_f"]
        on = mc.t < tau
        pts = np.empty((len(mc.t), 2))
        if on.any():
            pts[on] = ref.cartesian(ref.reference_state(e, v, th, mc.t[on]))[:, :2]
        s = mc.t[~on] - tau  # ballistic flight after each sample's own release
        pts[~on, 0] = out["x_f"] + out["xdot_f"] * s
        pts[~on, 1] = out["y_f"] + out["ydot_f"] * s - 0.5 * e * s**2
        xy.append(pts)
    outs, xy = np.array(outs), np.array(xy)
    assert mc.n == n and mc.n_failed == 0
    got = np.array([mc.release[k] for k in kernels.RELEASE_NAMES])
    np.testing.assert_allclose(got[:, 0], outs.mean(axis=0), rtol=0, atol=1e-9)
    np.testing.assert_allclose(got[:, 1], outs.std(axis=0, ddof=1), rtol=0, atol=1e-9)
    np.testing.assert_allclose(mc.mean_x, xy[:, :, 0].mean(axis=0), rtol=0, atol=1e-9)
    np.testing.assert_allclose(mc.std_y, xy[:, :, 1].std(axis=0, ddof=1), rtol=0, atol=1e-9)
    se_mean, se_std = mc.se["release"]["apex"]
    assert se_mean == pytest.approx(got[5, 1] / math.sqrt(n), rel=1e-14)
    assert se_std == pytest.approx(got[5, 1] / math.sqrt(2 * (n - 1)), rel=1e-14)


# --- determinism ------------------------------------------------------------------------------------
def _arrays(m):
    out = [m.mean_x, m.std_x, m.mean_y, m.std_y, m.se["mean_x"], m.se["std_y"]]
    if m.release is not None:
        out.append(np.array([m.release[k] for k in kernels.RELEASE_NAMES]))
    return out


@pytest.fixture(scope="module", params=["spring", "release"])
def determinism_base(request):
    kw = dict(eps=EPS, theta0=THETA0, vartheta0=V0, mode=request.param, dt=2e-3, seed=123)
    n = 1000  # 15 full blocks of 64 and a partial one
    return kw, n, monte_carlo(0.05, n, **kw)


@pytest.mark.parametrize(
    "variant",
    [
        {"chunk": 64},
        {"chunk": 192},
        {"chunk": 100},
        {"chunk": 640},
        {"chunk": 10_000},
        {"threads": 1},
        {"threads": 2},
        {"chunk": 64, "threads": 1},
        {"chunk": 192, "threads": 2},
        {"threads": 3},
        {"chunk": 100, "threads": 3},
        {"chunk": 640, "threads": 3},
    ],
    ids=lambda v: ",".join(f"{k}={x}" for k, x in v.items()),
)
def test_same_seed_gives_bitwise_identical_moments(determinism_base, variant):
    kw, n, base = determinism_base
    threads = variant.get("threads", 1)
    if threads > numba.config.NUMBA_NUM_THREADS:
        # Numba's pool is sized at start-up from the cores: a smaller machine runs this in a child
        # process with the pool it needs, instead of failing or skipping
        counts, arrays = _moments_in_child(n, {**kw, **variant}, threads)
    else:
        other = monte_carlo(0.05, n, **kw, **variant)
        counts, arrays = (other.n, other.n_failed), _arrays(other)
    assert counts == (base.n, base.n_failed)
    for a, b in zip(arrays, _arrays(base), strict=True):
        assert np.array_equal(a, b)


_MOMENTS_CHILD = textwrap.dedent("""
    import json, sys
    import numba
    from polevault.model import kernels
    from polevault.uncertainty.montecarlo import monte_carlo
    n, kw = int(sys.argv[1]), json.loads(sys.argv[2])
    assert numba.config.NUMBA_NUM_THREADS >= kw["threads"], numba.config.NUMBA_NUM_THREADS
    m = monte_carlo(0.05, n, **kw)
    arrays = [m.mean_x, m.std_x, m.mean_y, m.std_y, m.se["mean_x"], m.se["std_y"]]
    out = [a.tolist() for a in arrays]
    if m.release is not None:
        out.append([list(m.release[k]) for k in kernels.RELEASE_NAMES])
    print(json.dumps({"counts": [m.n, m.n_failed], "arrays": out}))  # floats round-trip exactly through repr
""")


def _moments_in_child(n: int, kw: dict, threads: int) -> tuple[tuple[int, int], list[np.ndarray]]:
    """Monte Carlo moments computed in a fresh process whose Numba pool has ``threads`` threads."""
    env = {**os.environ, "NUMBA_NUM_THREADS": str(threads)}
    proc = subprocess.run(
        [sys.executable, "-c", _MOMENTS_CHILD, str(n), json.dumps(kw)],
        capture_output=True,
        text=True,
        timeout=600,
        env=env,
    )
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout.strip().splitlines()[-1])
    return tuple(data["counts"]), [np.array(a) for a in data["arrays"]]


def test_another_process_gives_bitwise_identical_moments(determinism_base):
    """Sample i is a pure function of (seed, i) (counter-based streams): a fresh process, with its own
    chunking, draws the same samples and merges the same moments."""
    kw, n, base = determinism_base
    counts, arrays = _moments_in_child(n, {**kw, "chunk": 128, "threads": 1}, 1)
    assert counts == (base.n, base.n_failed)
    for a, b in zip(arrays, _arrays(base), strict=True):
        assert np.array_equal(a, b)


def test_monte_carlo_draws_the_counter_based_stream():
    """The samples are those of ``stochastic.draw_range`` (so a distributed run can draw any range)."""
    from polevault.uncertainty import study as stochastic

    prob = stochastic.study_of(
        0.05, eps=EPS, theta0=THETA0, vartheta0=V0, random=("eps", "vartheta0"), t=[0.0], mode="release", dt=1e-2
    )
    values, _ = release_samples(0.05, 130, eps=EPS, theta0=THETA0, vartheta0=V0, dt=1e-2, seed=4)
    params = stochastic.draw_range(prob, 4, 0, 130)
    # tau_f of each sample is the release of its drawn parameters: compare the first one with a direct solve
    from polevault.model.takeoff import release_state

    assert values[0, 0] == pytest.approx(release_state(params[0], dt=1e-2)[0], abs=1e-6)
    assert values[-1, 0] == pytest.approx(release_state(params[-1], dt=1e-2)[0], abs=1e-6)


def test_a_different_seed_gives_different_moments(determinism_base):
    kw, n, base = determinism_base
    other = monte_carlo(0.05, n, **{**kw, "seed": 124})
    assert not np.array_equal(other.std_y, base.std_y)


def test_single_chunk_equals_default_chunking():
    kw = dict(eps=EPS, theta0=THETA0, vartheta0=V0, dt=1e-2, seed=5)
    n = CHUNK + 300  # two chunks by default
    split = monte_carlo(0.05, n, **kw)
    whole = monte_carlo(0.05, n, chunk=2 * CHUNK, **kw)
    for a, b in zip(_arrays(split), _arrays(whole)):
        assert np.array_equal(a, b)


@pytest.mark.parametrize("threads", [1, 2, 3, 5])
@pytest.mark.parametrize("n_blocks", [0, 1, 2, 7, 64, 301])
def test_share_blocks_runs_every_block_once(threads, n_blocks):
    """The worker threads take ranges from a shared counter: together they cover every block exactly
    once, in ranges of consecutive blocks, whatever the thread count."""
    import threading

    from polevault.uncertainty.ensemble import share_blocks

    seen = np.zeros(n_blocks, dtype=np.int64)
    lock = threading.Lock()

    def work(b0, b1):
        assert 0 <= b0 < b1 <= n_blocks or n_blocks == 0
        with lock:
            seen[b0:b1] += 1

    share_blocks(n_blocks, threads, work)
    assert np.array_equal(seen, np.ones(n_blocks, dtype=np.int64))


def test_share_blocks_passes_on_a_worker_error():
    from polevault.uncertainty.ensemble import share_blocks

    def work(b0, b1):
        if b0 <= 5 < b1:
            raise RuntimeError("block 5")

    with pytest.raises(RuntimeError, match="block 5"):
        share_blocks(40, 2, work)


@pytest.mark.parametrize("threads", [2, 3])
def test_run_samples_gives_every_sample_the_same_values_on_any_thread_count(threads):
    """release_samples and collocation keep every sample: each block is written by one thread only."""
    from polevault.model import integrate
    from polevault.uncertainty import ensemble as samples
    from polevault.uncertainty import study as stoch

    prob = stoch.Study(
        0.05,
        eps=EPS,
        theta0=THETA0,
        vartheta0=V0,
        random=("eps", "vartheta0"),
        t=np.linspace(0.0, 2.0, 5),
        mode="release",
        dt=5e-3,
    )
    params = stoch.draw_range(prob, 7, 0, 1000)
    times, index = samples.step_grid(prob)
    out = []
    for th in (1, threads):
        values = np.zeros((len(params), 2 * 5 + kernels.N_RELEASE))
        status = np.empty(len(params), dtype=np.int64)
        samples.run_samples(params, stoch.valid_mask(params), times, index, True, values, status, threads=th)
        out.append((values, status))
    assert np.all(out[0][1] == integrate.RELEASED)
    assert np.array_equal(out[0][0], out[1][0]) and np.array_equal(out[0][1], out[1][1])


def test_threads_setting_is_restored():
    before = numba.get_num_threads()
    monte_carlo(0.05, 64, vartheta0=V0, dt=1e-2, threads=1)
    assert numba.get_num_threads() == before


# --- failures ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("mode", ["spring", "release"])
def test_non_positive_draws_are_excluded_counted_and_warned(mode):
    n, seed, sigma = 3000, 3, 0.45
    z = standard_normals(seed, 0, n, 1)
    expected = int(np.sum(1 + sigma * z[:, 0] <= 0))  # eps <= 0
    assert expected > 0
    with pytest.warns(RuntimeWarning, match=rf"mc: {expected} of {n} samples excluded .*{INVALID}"):
        mc = monte_carlo(sigma, n, eps=EPS, theta0=THETA0, vartheta0=V0, random=("eps",), mode=mode, dt=1e-2, seed=seed)
    assert mc.failures == {INVALID: expected}
    assert mc.n_failed == expected and mc.n == n - expected
    for arr in (mc.mean_x, mc.std_x, mc.mean_y, mc.std_y):
        assert np.all(np.isfinite(arr))
    if mode == "release":
        assert all(np.isfinite(v).all() for v in mc.release.values())
    # the moments are those of the valid samples alone: x(0) = cos(theta0) for all of them
    assert mc.mean_x[0] == pytest.approx(math.cos(THETA0), abs=1e-15) and mc.std_x[0] < 1e-12


def test_no_valid_sample_raises():
    # seed 317: the first two normals of its stream are both below -1/0.49, so both eps draws are negative
    assert (1 + 0.49 * standard_normals(317, 0, 2, 1)).max() <= 0
    with pytest.warns(RuntimeWarning, match="2 of 2 samples excluded"):
        with pytest.raises(ValueError, match=r"only 0 of 2 samples succeeded"):
            monte_carlo(0.49, 2, vartheta0=V0, random=("eps",), dt=1e-2, seed=317)


def test_no_warning_without_failures():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mc = monte_carlo(0.05, 200, vartheta0=V0, dt=1e-2)
    assert mc.n_failed == 0 and mc.failures == {}


# --- validation -----------------------------------------------------------------------------------
@pytest.mark.parametrize("n", [1, 0, -5, 2.5, True, "100"])
def test_n_must_be_an_integer_of_at_least_two(n):
    with pytest.raises(ValueError, match=rf"`n` must be an integer >= 2, got {n!r}"):
        monte_carlo(0.05, n, vartheta0=V0)
    with pytest.raises(ValueError, match=rf"`n` must be an integer >= 2, got {n!r}"):
        release_samples(0.05, n, vartheta0=V0)


@pytest.mark.parametrize("sigma", [-0.05, 0.5, 1.0])
def test_sigma_must_be_in_range(sigma):
    with pytest.raises(ValueError, match=rf"`sigma` must be in \[0, 0.5\), got {sigma!r}"):
        monte_carlo(sigma, 10, vartheta0=V0)


def test_other_arguments_are_validated():
    names = ", ".join(map(repr, kernels.PARAM_NAMES))
    with pytest.raises(ValueError, match=rf"`random` must be one of {names}, got 'mass'"):
        monte_carlo(0.05, 10, vartheta0=V0, random=("mass",))
    with pytest.raises(ValueError, match=r"`t` must be strictly increasing, got t\[0\] = 1.0 >= t\[1\] = 1.0"):
        monte_carlo(0.05, 10, vartheta0=V0, t=[1.0, 1.0])
    with pytest.raises(ValueError, match=r"`t` must be non-negative, got t\[0\] = -0.1"):
        monte_carlo(0.05, 10, vartheta0=V0, t=[-0.1, 1.0])
    with pytest.raises(ValueError, match=r"`sigma` names parameters that are not random: \['theta0'\]"):
        monte_carlo({"eps": 0.1, "vartheta0": 0.1, "theta0": 0.1}, 10, vartheta0=V0)
    with pytest.raises(ValueError, match=r"`chunk` must be an integer >= 1, got 0"):
        monte_carlo(0.05, 10, vartheta0=V0, chunk=0)
    with pytest.raises(ValueError, match=r"`threads` must be an integer in \[1, \d+\], got 0"):
        monte_carlo(0.05, 10, vartheta0=V0, threads=0)
    with pytest.raises(ValueError, match=r"`mode` must be one of 'release', 'spring', got 'flight'"):
        monte_carlo(0.05, 10, vartheta0=V0, mode="flight")


def test_per_parameter_sigma_zero_fixes_that_parameter():
    """sigma = 0 for vartheta0 keeps every sample's run-up speed at V0 while eps varies as documented.

    Checked on the library's own per-sample release states, by energy conservation (a closed form,
    independent of the draws): eps = y'_f^2 / (2 (h - y_f)) from the flight, and the energy at the
    release (r = 1), (x'_f^2 + y'_f^2)/2 + eps y_f, equals the start's V0^2/2 + eps sin(theta0).
    """
    sigma, n, seed = {"eps": 0.05, "vartheta0": 0.0}, 2000, 8
    kw = dict(eps=EPS, theta0=THETA0, vartheta0=V0, seed=seed)
    values, failures = release_samples(sigma, n, **kw)
    assert values.shape == (n, kernels.N_RELEASE) and failures == {}
    col = {name: values[:, i] for i, name in enumerate(kernels.RELEASE_NAMES)}
    eps = col["ydot_f"] ** 2 / (2 * (col["apex"] - col["y_f"]))
    speed = np.sqrt(col["xdot_f"] ** 2 + col["ydot_f"] ** 2 + 2 * eps * (col["y_f"] - math.sin(THETA0)))
    np.testing.assert_allclose(speed, V0, rtol=1e-9)  # vartheta0 fixed: one speed for every sample
    np.testing.assert_allclose(eps, _draws(seed, n, sigma)[:, 0], rtol=1e-9)  # eps drawn as documented
    assert eps.std() > 0.04 * EPS
    mixed = monte_carlo(sigma, n, mode="release", **kw)
    for name in ("apex", "xdot_f"):
        assert mixed.release[name] == pytest.approx((col[name].mean(), col[name].std(ddof=1)), rel=1e-12), name


# --- per-sample release outcomes ----------------------------------------------------------------------
@pytest.mark.parametrize("random", [("eps", "vartheta0"), kernels.PARAM_NAMES])
def test_release_samples_match_monte_carlo_release_statistics(random):
    n, seed = 1500, 17
    values, failures = release_samples(0.05, n, eps=EPS, theta0=THETA0, vartheta0=V0, random=random, seed=seed)
    mc = monte_carlo(0.05, n, eps=EPS, theta0=THETA0, vartheta0=V0, random=random, mode="release", seed=seed)
    assert values.shape == (n, kernels.N_RELEASE) and failures == {}
    for i, name in enumerate(kernels.RELEASE_NAMES):
        mean, std = mc.release[name]
        assert values[:, i].mean() == pytest.approx(mean, rel=1e-12, abs=1e-12), name
        assert values[:, i].std(ddof=1) == pytest.approx(std, rel=1e-12, abs=1e-12), name


def test_release_samples_are_per_sample_scipy_outcomes():
    n, seed = 12, 21
    values, _ = release_samples(0.05, n, eps=EPS, theta0=THETA0, vartheta0=V0, seed=seed)
    params = _draws(seed, n, {"eps": 0.05, "vartheta0": 0.05})
    expect = np.array([[ref.release_outcomes(*p)[k] for k in kernels.RELEASE_NAMES] for p in params])
    np.testing.assert_allclose(values, expect, rtol=0, atol=1e-9)


def test_release_samples_count_failures():
    n, seed = 3000, 3
    z = standard_normals(seed, 0, n, 1)
    expected = int(np.sum(1 + 0.45 * z[:, 0] <= 0))
    values, failures = release_samples(0.45, n, eps=EPS, theta0=THETA0, vartheta0=V0, random=("eps",), seed=seed)
    assert failures == {INVALID: expected}
    assert values.shape == (n - expected, kernels.N_RELEASE)
    assert np.all(np.isfinite(values))


# --- memory -------------------------------------------------------------------------------------------
_CHILD = textwrap.dedent("""
    import resource, sys
    import numpy as np
    from polevault import monte_carlo
    n = int(sys.argv[1])
    res = monte_carlo(0.05, n, vartheta0={v0!r}, t=np.linspace(0.0, 1.0, 11), dt=1e-2, seed=0)
    assert res.n + res.n_failed == n, (res.n, res.n_failed)
    assert np.all(np.isfinite(res.std_y))
    print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)  # KiB on Linux
""").format(v0=V0)


def _peak_rss_kib(n: int) -> int:
    proc = subprocess.run([sys.executable, "-c", _CHILD, str(n)], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    return int(proc.stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_memory_is_independent_of_the_number_of_samples():
    """Peak RSS of n = 1e6 exceeds n = 1e4 by < 50 MB: moments stream, samples are never stored.

    The default workload (sigma 5 %, eps and vartheta0 random, spring mode, default chunk) with the
    horizon shortened to t = linspace(0, 1, 11) and dt = 1e-2 so the million samples take seconds;
    memory does not depend on either (the step grid is ~100 floats).  Storing every sample's outputs
    (22 floats) would take 176 MB at n = 1e6, so the bound catches an O(n * grid) implementation.
    Each n runs in its own child process (ru_maxrss is a process-lifetime peak).
    """
    small = _peak_rss_kib(10_000)
    large = _peak_rss_kib(1_000_000)
    assert large - small < 50 * 1024, f"peak RSS grew by {(large - small) / 1024:.1f} MB (n=1e4: {small / 1024:.1f} MB)"


@pytest.mark.parametrize("mode", ["spring", "release"])
def test_block_kernel_equals_the_scalar_sample_kernel(mode):
    """integrate_block (structure of arrays, vectorised step) gives every sample what the scalar
    driver integrate.run on the same lifted system gives (grid values before the release, the
    generated flight after it, the release outcomes), statuses included, with an invalid sample in
    the block."""
    from polevault.uncertainty import ensemble as samples
    from polevault.uncertainty import study as stoch

    prob = stoch.Study(
        0.08,
        eps=0.1,
        theta0=math.pi / 6,
        vartheta0=0.4317938021807528,
        random=("eps", "vartheta0"),
        t=None,
        mode=mode,
        dt=1e-3,
    )
    times, index = samples.step_grid(prob)
    params = stoch.draw_range(prob, 5, 0, 70)
    params[3, 0] = -0.1  # eps <= 0: excluded
    valid = stoch.valid_mask(params)
    q = 2 * len(prob.t) + (6 if mode == "release" else 0)
    got = np.zeros((70, q))
    status = np.empty(70, dtype=np.int64)
    samples.integrate_block(params, valid, times, index, mode == "release", got, status, samples.halt_flag())
    assert status[3] == samples.INVALID
    from polevault.model import integrate, kernels, rk4

    g = len(prob.t)
    for i in range(70):
        if not valid[i]:
            continue
        u0 = np.empty(5)
        kernels.initial_state_lifted(params[i], u0)
        states = np.empty((len(times), 5))
        event = np.empty(5)
        st, count, tau = integrate.run(rk4.LIFT, u0, params[i], times, mode == "release", True, states, event)
        assert st == status[i]
        want = np.zeros(q)
        for j, k in enumerate(index):
            if k < count:
                want[j], want[g + j] = states[k, 0], states[k, 1]
            else:
                f = np.empty(4)
                kernels.flight_cartesian(times[k], tau, event[:4], params[i], f)
                want[j], want[g + j] = f[0], f[1]
        if mode == "release":
            kernels.release_cartesian(tau, event[:4], params[i], want[2 * g :])
        np.testing.assert_allclose(got[i], want, rtol=1e-13, atol=1e-14)


@pytest.mark.parametrize("seed", [-1, 1.5, True])
def test_seed_is_validated(seed):
    with pytest.raises(ValueError, match=rf"`seed` must be an integer >= 0, got {seed!r}"):
        monte_carlo(0.05, 64, vartheta0=V0, seed=seed)


def test_parked_samples_stay_where_the_scan_never_flags_them():
    """The parking state (a static equilibrium) stays inside the scan's range r^2 in [R_MIN^2, 1) for
    the whole release horizon, at the default step and at the largest one."""
    from polevault.uncertainty import ensemble as samples

    for h, steps in ((1e-3, int(samples.T_MAX / 1e-3)), (0.1, int(samples.T_MAX / 0.1))):
        v = [np.array([c]) for c in samples.PARK]
        eps = np.array([samples.PARK_EPS])
        lo = hi = v[0][0] ** 2 + v[1][0] ** 2
        for _ in range(steps):
            kernels.step_block_lifted(h, eps, *v)
            r2 = v[0][0] ** 2 + v[1][0] ** 2
            lo, hi = min(lo, r2), max(hi, r2)
        assert samples._R2_MIN <= lo and hi < 1.0, (h, lo, hi)


@pytest.mark.parametrize("mode", ["spring", "release"])
def test_a_sample_failing_mid_run_leaves_the_others_untouched(mode):
    """A sample whose spring collapses part-way (a heavy mass on a vertical pole) is reported as a
    collapse, and every other sample of its block gets exactly what it gets without that sample."""
    from polevault.model import integrate
    from polevault.uncertainty import ensemble as samples
    from polevault.uncertainty import study as stoch

    prob = stoch.Study(
        0.08, eps=EPS, theta0=THETA0, vartheta0=V0, random=("eps", "vartheta0"), t=None, mode=mode, dt=1e-3
    )
    times, index = samples.step_grid(prob)
    params = stoch.draw_range(prob, 11, 0, 64)
    q = 2 * len(prob.t) + (6 if mode == "release" else 0)
    results = []
    for bad in (False, True):
        p = params.copy()
        if bad:
            p[17] = (0.9, 1e-4, math.pi / 2 - 1e-6)  # r swings towards 1 - 2 eps < 0
        values = np.zeros((64, q))
        status = np.empty(64, dtype=np.int64)
        samples.integrate_block(
            p, stoch.valid_mask(p), times, index, mode == "release", values, status, samples.halt_flag()
        )
        results.append((values, status))
    (v0, s0), (v1, s1) = results
    assert s1[17] == integrate.COLLAPSE
    others = np.arange(64) != 17
    np.testing.assert_array_equal(s1[others], s0[others])
    np.testing.assert_array_equal(v1[others], v0[others])


# --- zero spread, resources, hostile input ----------------------------------------------------------
@pytest.mark.parametrize("mode", ["spring", "release"])
def test_zero_sigma_gives_exactly_the_nominal_trajectory_and_zero_std(mode):
    from polevault.uncertainty import collocation as quadrature
    from polevault.uncertainty import study as stochastic

    mc = monte_carlo(0.0, 200, vartheta0=V0, mode=mode, dt=1e-2)
    prob = stochastic.Study(
        0.0, eps=EPS, theta0=THETA0, vartheta0=V0, random=stochastic.RANDOM_DEFAULT, t=None, mode=mode, dt=1e-2
    )
    nominal = quadrature.node_values(prob, prob.p0[None, :])[0]  # the same kernel at the nominal point
    g = len(prob.t)
    assert np.array_equal(mc.mean_x, nominal[:g]) and np.array_equal(mc.mean_y, nominal[g : 2 * g])
    assert np.all(mc.std_x == 0.0) and np.all(mc.std_y == 0.0)
    if mode == "release":
        for i, name in enumerate(kernels.RELEASE_NAMES):
            assert mc.release[name] == (nominal[2 * g + i], 0.0)


def test_zero_sigma_parameter_is_drawn_exactly_at_its_nominal_value():
    from polevault.uncertainty import study as stochastic

    prob = stochastic.Study(
        {"eps": 0.05, "vartheta0": 0.0},
        eps=EPS,
        theta0=THETA0,
        vartheta0=V0,
        random=stochastic.RANDOM_DEFAULT,
        t=None,
        mode="spring",
        dt=1e-2,
    )
    draws = stochastic.draw_range(prob, 1, 0, 500)
    assert np.all(draws[:, 1] == V0) and np.all(draws[:, 2] == THETA0)


def test_result_arrays_are_read_only():
    mc = monte_carlo(0.05, 64, vartheta0=V0, dt=1e-2)
    for arr in (mc.t, mc.mean_x, mc.std_y, mc.se["std_x"]):
        with pytest.raises(ValueError, match="read-only"):
            arr[0] = 0.0


def test_a_horizon_whose_step_grid_cannot_fit_memory_is_refused_before_starting():
    with pytest.raises(ValueError, match=r"the step grid .* would need [0-9.]+ TiB of memory"):
        monte_carlo(0.05, 64, vartheta0=V0, t=[0.0, 1e9])


@pytest.mark.parametrize("cores", [2, 128])
def test_a_run_of_days_warns_with_its_estimated_duration_before_starting(monkeypatch, cores):
    # the estimate is shared by the worker threads: n grows with them, so the run is days on any machine
    # (10**12 samples were 22 h on 128 threads, and the test asked for days)
    from polevault.uncertainty import ensemble as samples

    monkeypatch.setattr(samples, "default_threads", lambda: cores)
    n = 10**12 * cores
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the warning aborts the run before any sample is integrated
        with pytest.raises(
            RuntimeWarning,
            match=rf"mc with {n} samples .* on {cores} thread\(s\) is estimated to take about [0-9.]+ days",
        ):
            monte_carlo(0.05, n, vartheta0=V0)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(random=None), r"`random` must"),
        (dict(random=5), r"`random` must"),
        (dict(t=[0.0, 1j]), r"`t` must be real times"),
        (dict(t=["a"]), r"`t` must be .*real times, got 'a'"),
        (dict(seed=np.True_), r"`seed` must be an integer >= 0, got True"),
        (dict(n=np.int64(1)), r"`n` must be an integer >= 2, got 1$"),
    ],
)
def test_hostile_input_is_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        monte_carlo(**(dict(sigma=0.05, n=64, vartheta0=V0, dt=1e-2) | kwargs))


def test_much_of_theta0_outside_its_domain_raises_as_in_every_method():
    with pytest.raises(ValueError, match=r"`sigma` puts .* of `theta0` outside its domain"):
        monte_carlo({"theta0": 0.1}, 64, theta0=1.4, vartheta0=V0, random=("theta0",), dt=1e-2)


def test_samples_kept_in_memory_that_cannot_fit_are_refused_before_drawing():
    with pytest.raises(ValueError, match=r"the release outcomes of 100000000000000 samples would need [0-9.]+ PiB"):
        release_samples(0.05, 10**14, vartheta0=V0)
    with pytest.raises(ValueError, match=r"a chunk of 100000000000000 samples would need [0-9.]+ PiB"):
        monte_carlo(0.05, 10**14, vartheta0=V0, chunk=10**14)


def test_a_small_part_of_a_distribution_outside_the_domain_warns_as_in_every_method():
    with pytest.warns(RuntimeWarning, match=r"`sigma` puts 3.2e-05 of `eps` outside its domain \(0, 1\)"):
        monte_carlo({"eps": 0.25}, 64, vartheta0=V0, random=("eps",), dt=1e-2)


def test_worker_threads_are_started_once_per_process():
    """Starting a thread pool for every call cost about 1 ms (7 % of a run of 3000 samples): the workers
    persist between calls, and later calls start none."""
    import threading
    import time

    from polevault.uncertainty import ensemble as samples

    def workers() -> set:
        return {t.ident for t in threading.enumerate() if t.name.startswith("polevault-mc")}

    done = []

    def work(b0: int, b1: int) -> None:  # long enough that both workers start in the first call
        time.sleep(0.002)
        done.append((b0, b1))

    samples.share_blocks(64, 2, work)
    first = workers()
    assert len(first) >= 2  # still there after the call (with any left by a larger pool, exiting)
    for _ in range(3):
        samples.share_blocks(64, 2, work)
        assert workers() <= first  # no new thread
    assert sorted(b for r in done for b in range(*r)) == sorted(list(range(64)) * 4)
