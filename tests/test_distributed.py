"""Monte Carlo on a Dask cluster (polevault.uncertainty.distributed): bit-identical to the local threaded run.

The merge of tree nodes is checked without Dask; the rest runs on one local cluster of two worker
processes shared by the module, on a one-worker cluster with two threads, and on a real ``dask
scheduler`` and ``dask worker`` started as subprocesses.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import polevault as pv
from polevault import cli
from polevault.uncertainty import distributed, moments

N = 40000
SIGMA = 0.05


def assert_identical(a: pv.Moments, b: pv.Moments) -> None:
    """Every array bit for bit (np.array_equal), every other field equal; only the timing may differ."""
    for name in ("t", "mean_x", "std_x", "mean_y", "std_y"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    da, db = a.to_dict(), b.to_dict()
    da.pop("elapsed_s"), db.pop("elapsed_s")
    assert da == db


# --- the merge of tree nodes (no Dask) ---------------------------------------------------------------


def _random_blocks(rng, b: int, q: int = 3):
    counts = rng.integers(0, moments.BLOCK + 1, size=b)  # empty blocks too (every sample failed)
    means = rng.normal(size=(b, q)) * 10.0 ** rng.integers(-3, 4, size=(b, 1))
    m2s = rng.random(size=(b, q)) * counts[:, None]
    return counts, means, m2s


@pytest.mark.parametrize("seed", range(6))
def test_pushing_tree_nodes_of_any_ranges_is_pushing_the_blocks(seed):
    rng = np.random.default_rng(seed)
    b = int(rng.integers(1, 300))
    counts, means, m2s = _random_blocks(rng, b)
    whole = moments.Merger(3)
    whole.push_blocks(counts, means, m2s)
    cuts = np.unique(np.concatenate(([0, b], rng.integers(0, b, size=int(rng.integers(0, 12))))))
    pieces = moments.Merger(3)
    for b0, b1 in zip(cuts[:-1], cuts[1:]):  # each range reduced on its own, as a task does
        for node in moments.tree_nodes(counts[b0:b1], means[b0:b1], m2s[b0:b1], int(b0)):
            pieces.push_node(*node)
    assert pieces.blocks == whole.blocks == b
    (c1, mu1, s1), (c2, mu2, s2) = whole.result(), pieces.result()
    assert c1 == c2 and np.array_equal(mu1, mu2) and np.array_equal(s1, s2)
    for (l1, n1, a1, m1), (l2, n2, a2, m2) in zip(whole.nodes(), pieces.nodes(), strict=True):
        assert (l1, n1) == (l2, n2) and np.array_equal(a1, a2) and np.array_equal(m1, m2)


def test_a_node_that_does_not_start_at_its_alignment_is_refused():
    merger = moments.Merger(1)
    merger.push_blocks(np.array([3]), np.zeros((1, 1)), np.zeros((1, 1)))
    with pytest.raises(ValueError, match="node of 2\\^1 blocks cannot follow 1 blocks"):
        merger.push_node(1, 6, np.zeros(1), np.zeros(1))


@pytest.mark.parametrize("b0, b1", [(0, 1), (0, 13), (5, 6), (6, 70), (64, 128), (3, 1000)])
def test_aligned_pieces_cover_the_range_each_at_a_multiple_of_its_size(b0, b1):
    pieces = moments.aligned_pieces(b0, b1)
    starts = [s for s, _ in pieces]
    ends = [s + (1 << level) for s, level in pieces]
    assert starts[0] == b0 and ends[-1] == b1 and starts[1:] == ends[:-1]
    assert all(s % (1 << level) == 0 for s, level in pieces)


# --- validation ----------------------------------------------------------------------------------------


def test_a_client_that_is_not_a_dask_client_is_refused_naming_it():
    with pytest.raises(ValueError, match="`client` must be a dask.distributed.Client, got 'tcp://x:1'"):
        pv.monte_carlo(SIGMA, 64, client="tcp://x:1")


def test_without_dask_a_client_says_how_to_install_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    with pytest.raises(ImportError, match=re.escape(distributed.INSTALL)):
        pv.monte_carlo(SIGMA, 64, client=object())


def test_without_dask_the_scheduler_option_says_how_to_install_it(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "distributed", None)
    assert cli.main(["mc", "--scheduler", "local:1"]) == 1
    assert capsys.readouterr().err.strip() == (
        f"polevault mc: failed: running on a Dask cluster needs dask.distributed: {distributed.INSTALL}"
    )


@pytest.mark.parametrize("text", ["local:0", "local:x", "lokal", "host:8786", "local:2:3", "udp://h:1"])
def test_a_bad_scheduler_is_a_usage_error_naming_the_option(capsys, text):
    assert cli.main(["mc", "--scheduler", text]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (
        f"polevault mc: error: `--scheduler` must be local, local:N (1 <= N <= {os.cpu_count()} worker processes, "
        f"the cores of this machine) or a scheduler address tcp://HOST:PORT or tls://HOST:PORT, got {text!r}"
    )


def test_an_empty_scheduler_is_a_usage_error_naming_the_option(capsys):
    # an empty value is not the default: the rule of every option (a script's unset variable)
    assert cli.main(["mc", "--scheduler", ""]) == 2
    err = capsys.readouterr().err.strip()
    assert err == "polevault mc: error: `--scheduler` must not be empty, got '' (leave the option out for its default)"


@pytest.mark.parametrize(
    "text, parsed",
    [
        ("local:1", ("local", 1)),
        (f"local:{os.cpu_count()}", ("local", os.cpu_count())),  # the bound: one worker process per core
        ("tcp://10.0.0.1:8786", ("tcp://10.0.0.1:8786", None)),
        ("tls://[::1]:8786", ("tls://[::1]:8786", None)),
    ],
)
def test_scheduler_forms(text, parsed):
    assert distributed.parse_scheduler(text) == parsed
    assert distributed.parse_scheduler("local") == ("local", os.cpu_count())


# --- on a local cluster -----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def client():
    """Two worker processes of one thread each (the CLI's ``--scheduler local:2``)."""
    with distributed.connect("local:2") as c:
        yield c


@pytest.fixture(scope="module")
def local():
    """The local threaded runs, by mode."""
    return {mode: pv.monte_carlo(SIGMA, N, mode=mode, threads=2) for mode in ("spring", "release")}


@pytest.mark.parametrize("mode", ["spring", "release"])
def test_two_worker_processes_give_the_local_moments_bit_for_bit(client, local, mode):
    res = pv.monte_carlo(SIGMA, N, mode=mode, client=client, chunk=4096)
    assert_identical(res, local[mode])
    assert res.n == N and (res.release is None) == (mode == "spring")


def _within(seconds: float, fn):
    """``fn()`` in a thread, failing (instead of hanging) when it has not returned after ``seconds``."""
    out: dict = {}
    thread = threading.Thread(target=lambda: out.update(value=fn()), daemon=True)
    thread.start()
    thread.join(seconds)
    assert not thread.is_alive(), f"no result after {seconds} s"
    return out["value"]


def test_one_worker_with_two_threads_and_any_task_size(local):
    import distributed as dd

    with (
        dd.LocalCluster(
            n_workers=1, threads_per_worker=2, dashboard_address=None, scheduler_kwargs={"dashboard_address": ":0"}
        ) as cluster,
        dd.Client(cluster) as one,
    ):
        for chunk in (256, 3000, 1 << 15):  # 157 tasks, 46-block tasks (not a power of two), 2 tasks
            assert_identical(pv.monte_carlo(SIGMA, N, mode="release", client=one, chunk=chunk), local["release"])


def test_a_client_that_is_not_the_default_one_follows_its_own_tasks(client, local):
    with distributed.connect("local:1"):  # now Dask's default client, on an event loop of its own
        res = _within(120, lambda: pv.monte_carlo(SIGMA, N, mode="release", client=client, chunk=4096))
    assert_identical(res, local["release"])


def test_a_worker_killed_while_tasks_are_pending_changes_nothing(client, local, monkeypatch):
    # the client's loop is held at the first finished task until the kill: it submits the next task only
    # as one finishes (at most a window of them in flight), so tasks are pending at the kill on any
    # machine, however fast (the run could end before the kill, and the test asserted it had not)
    from contextlib import contextmanager

    from polevault.uncertainty import montecarlo

    first, killed, finished = threading.Event(), threading.Event(), []

    @contextmanager
    def held_bar(total, **_):
        def advance(count):
            finished.append(count)
            first.set()
            assert killed.wait(60), "the worker was not killed"

        yield advance

    monkeypatch.setattr(montecarlo._progress, "bar", held_bar)
    before = client.run(os.getpid)
    out: dict = {}
    run = threading.Thread(
        target=lambda: out.update(res=pv.monte_carlo(SIGMA, N, mode="release", client=client, chunk=1280))
    )
    run.start()
    try:
        assert first.wait(120), "no task finished"
        busy = {addr for held in (client.has_what(), client.processing()) for addr, keys in held.items() if keys}
        victim = next((pid for addr, pid in before.items() if addr in busy), next(iter(before.values())))
        os.kill(victim, signal.SIGKILL)  # its running task and its results are lost; its nanny starts another
        assert len(finished) == 1 and run.is_alive()  # held: 31 of the 32 tasks not merged at the kill
    finally:
        killed.set()
    run.join(120)
    assert not run.is_alive()
    assert_identical(out["res"], local["release"])  # 32 tasks: the lost ones recomputed, none merged twice
    assert sum(finished) == N
    client.wait_for_workers(2, timeout=60)  # the module's cluster is whole again
    assert victim not in client.run(os.getpid).values()


def test_progress_follows_the_finished_tasks(client, capsys):
    pv.monte_carlo(SIGMA, 6400, client=client, chunk=640, progress=True)
    err = capsys.readouterr().err
    assert "mc:" in err and "/6.40k" in err


# --- a real scheduler and worker -------------------------------------------------------------------


def _start(args: list[str], log: Path) -> subprocess.Popen:
    env = {**os.environ, "NUMBA_NUM_THREADS": "1"}
    with open(log, "w") as fh:
        return subprocess.Popen(args, stdout=fh, stderr=subprocess.STDOUT, env=env)


def test_the_cli_on_a_dask_scheduler_and_worker_writes_the_local_result(tmp_path):
    dask = str(Path(sys.executable).with_name("dask"))
    address_file = tmp_path / "scheduler.json"
    procs = [
        _start(
            [dask, "scheduler", "--port", "0", "--dashboard-address", ":0", "--scheduler-file", str(address_file)],
            tmp_path / "scheduler.log",
        )
    ]
    try:
        deadline = time.monotonic() + 60
        while not address_file.exists() or not address_file.read_text().strip():
            assert procs[0].poll() is None and time.monotonic() < deadline, (tmp_path / "scheduler.log").read_text()
            time.sleep(0.1)
        address = json.loads(address_file.read_text())["address"]
        assert address.startswith("tcp://")
        procs.append(_start([dask, "worker", address, "--nthreads", "2", "--no-dashboard"], tmp_path / "worker.log"))
        out = tmp_path / "out"
        run = subprocess.run(
            [sys.executable, "-m", "polevault", "mc", "--n", str(N), "--mode", "release", "--scheduler", address]
            + ["--out", str(out), "--quiet"],
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert run.returncode == 0, run.stderr + (tmp_path / "worker.log").read_text()
    finally:
        for proc in reversed(procs):
            proc.terminate()
        for proc in procs:
            try:
                proc.wait(30)
            except subprocess.TimeoutExpired:
                proc.kill()
    written = json.loads((out / "mc.json").read_text())
    expected = json.loads(json.dumps(pv.monte_carlo(SIGMA, N, mode="release").to_dict()))
    written.pop("elapsed_s"), expected.pop("elapsed_s")
    assert written == expected
    assert sorted(p.name for p in out.iterdir()) == ["mc.csv", "mc.json"]
