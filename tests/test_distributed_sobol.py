"""Monte Carlo Sobol indices and sweeps on a Dask cluster: bit-identical to the local run.

One local cluster of two worker processes (one thread each, the CLI's ``--scheduler local:2``) is shared
by the module; the local runs it is compared with are computed once.
"""

from __future__ import annotations

import json
import math
import threading

import numpy as np
import pytest

import polevault as pv
from polevault import cli
from polevault.uncertainty import distributed

N = 2**12
SIGMA = 0.05
EPS = [0.09, 0.11]
THETA = [0.5, 0.55]


def _plain(res) -> dict:
    out = res.to_dict()
    out.pop("elapsed_s")
    return json.loads(json.dumps(out))  # NaN -> NaN; compared with math.isnan below


def _same(a, b) -> bool:
    """Equal plain values, NaN equal to NaN (an index of a zero variance on the grid)."""
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a):
        return math.isnan(b)
    return a == b


def assert_identical(a: pv.SobolResult, b: pv.SobolResult) -> None:
    """Indices, intervals and variances bit for bit (np.array_equal); every other field equal."""
    for kind in ("first", "total", "first_ci", "total_ci"):
        for out in a.outputs:
            for p in a.params:
                x, y = getattr(a, kind)[out][p], getattr(b, kind)[out][p]
                assert np.array_equal(np.asarray(x), np.asarray(y), equal_nan=True), (kind, out, p)
    for out in a.outputs:
        assert np.array_equal(np.asarray(a.variance[out]), np.asarray(b.variance[out])), out
    assert _same(_plain(a), _plain(b))


@pytest.fixture(scope="module")
def client():
    """Two worker processes of one thread each."""
    with distributed.connect("local:2") as c:
        yield c


@pytest.fixture(scope="module")
def local():
    return pv.sobol(SIGMA, method="mc", n=N, mode="release", threads=2)


@pytest.mark.parametrize("chunk", [512, 3000])  # 8 tasks of 8 blocks; 2 tasks of 46 and 18 blocks
def test_two_worker_processes_give_the_local_indices_bit_for_bit(client, local, chunk):
    res = pv.sobol(SIGMA, method="mc", n=N, mode="release", client=client, chunk=chunk)
    assert_identical(res, local)
    assert res.n_base == N and res.n == N * (len(res.params) + 2)


def test_collocation_with_a_client_is_refused_naming_it(client):
    with pytest.raises(ValueError, match="`client` runs method='mc' on a Dask cluster.*got method='collocation'"):
        pv.sobol(SIGMA, client=client)


def test_a_client_that_is_not_a_dask_client_is_refused_naming_it():
    with pytest.raises(ValueError, match="`client` must be a dask.distributed.Client, got 'tcp://x:1'"):
        pv.sobol(SIGMA, method="mc", n=64, client="tcp://x:1")


def test_progress_counts_the_runs_of_the_finished_tasks(client, capsys):
    pv.sobol(SIGMA, method="mc", n=640, chunk=128, outputs=["apex"], client=client, progress=True)
    err = capsys.readouterr().err
    assert "sobol:" in err and "/2.56k" in err  # 640 base samples, (d + 2) = 4 runs each


# --- sweeps -------------------------------------------------------------------------------------------


def _within(seconds: float, fn):
    """``fn()`` in a thread, failing (instead of hanging) when it has not returned after ``seconds``."""
    out: dict = {}
    thread = threading.Thread(target=lambda: out.update(value=fn()), daemon=True)
    thread.start()
    thread.join(seconds)
    assert not thread.is_alive(), f"no result after {seconds} s"
    return out["value"]


@pytest.fixture(scope="module")
def local_sweep():
    return pv.sweep({"eps": EPS, "theta0": THETA}, method="pm1", outputs=("apex", "y"))


def test_a_sweep_on_a_client_that_is_not_the_default_one_gives_the_local_rows(client, local_sweep):
    with distributed.connect("local:1"):  # now Dask's default client, on an event loop of its own
        res = _within(120, lambda: pv.sweep({"eps": EPS, "theta0": THETA}, outputs=("apex", "y"), client=client))
    assert res == local_sweep  # every row, column and the grid (elapsed_s aside)


@pytest.mark.parametrize("on_cluster", [False, True])
def test_a_sweep_shows_a_bar_of_its_points(client, capsys, on_cluster):
    pv.sweep({"eps": EPS, "theta0": THETA}, client=client if on_cluster else None, progress=True)
    err = capsys.readouterr().err
    assert "sweep:" in err and "/4.00" in err  # four points


def test_the_cli_with_a_local_scheduler_writes_the_local_result(tmp_path, local, capsys):
    out = tmp_path / "out"
    args = ["sobol", "--method", "mc", "--n", str(N), "--mode", "release", "--out", str(out)]
    assert cli.main(args + ["--scheduler", "local:1", "--quiet"]) == 0
    capsys.readouterr()
    written = json.loads((out / "sobol.json").read_text())
    written.pop("elapsed_s")
    assert _same(written, _plain(local))


def test_the_cli_refuses_a_scheduler_for_collocation(capsys):
    assert cli.main(["sobol", "--scheduler", "local:1"]) == 2
    assert "`--scheduler` runs --method mc on a Dask cluster, got --method collocation" in capsys.readouterr().err


def test_the_sweep_cli_with_a_local_scheduler_writes_the_local_rows(tmp_path, local_sweep, capsys):
    out = tmp_path / "out"
    args = ["sweep", "--grid", "eps=0.09,0.11", "--grid", "theta0=0.5,0.55", "--outputs", "apex,y", "--out", str(out)]
    assert cli.main(args + ["--scheduler", "local:1", "--quiet"]) == 0
    capsys.readouterr()
    written = json.loads((out / "sweep.json").read_text())
    written.pop("elapsed_s")
    assert _same(written, _plain(local_sweep))
    assert sorted(p.name for p in out.iterdir()) == ["sweep.csv", "sweep.json", "sweep.png"]
