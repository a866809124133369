"""Clusters that go wrong (polevault.uncertainty.distributed): bounded, stopped on every way out, and named in one line.

Everything here is real: local clusters of worker processes, and ``dask scheduler`` / ``dask worker``
subprocesses that the tests kill by PID (a worker, to lose it; the scheduler, to lose it).  Every process
a test starts is stopped by PID when it ends, on failure too.
"""

from __future__ import annotations

import inspect
import json
import math
import multiprocessing
import os
import signal
import subprocess
import sys
import sysconfig
import threading
import time
import warnings
from pathlib import Path

import psutil
import pytest

import polevault as pv
from polevault import cli
from polevault.uncertainty import distributed

SIGMA = 0.05
CORES = os.cpu_count() or 1
BIG = 4_000_000  # samples: minutes of work, so that a run is still going when the test acts on it
DASK = str(Path(sys.executable).with_name("dask"))


# --- processes the tests start, stopped by PID -------------------------------------------------------------


class Procs:
    """The subprocesses of a test, each stopped (SIGTERM, then SIGKILL) with its children at the end."""

    def __init__(self, tmp_path: Path):
        self.tmp_path, self.procs = tmp_path, []

    def start(self, args: list[str], log: str, **kw) -> subprocess.Popen:
        env = {**os.environ, "NUMBA_NUM_THREADS": "1", **kw.pop("env", {})}
        with open(self.tmp_path / log, "w") as fh:
            proc = subprocess.Popen(args, stdout=fh, stderr=subprocess.STDOUT, env=env, **kw)
        self.procs.append(proc)
        return proc

    def log(self, name: str) -> str:
        return (self.tmp_path / name).read_text()

    def scheduler(self) -> tuple[subprocess.Popen, str]:
        """A ``dask scheduler`` on a free port, and its address."""
        address_file = self.tmp_path / "scheduler.json"
        proc = self.start(
            [DASK, "scheduler", "--port", "0", "--dashboard-address", ":0", "--scheduler-file", str(address_file)],
            "scheduler.log",
        )
        deadline = time.monotonic() + 60
        while not address_file.exists() or not address_file.read_text().strip():
            assert proc.poll() is None and time.monotonic() < deadline, self.log("scheduler.log")
            time.sleep(0.1)
        return proc, json.loads(address_file.read_text())["address"]

    def worker(self, address: str, log: str = "worker.log", **kw) -> subprocess.Popen:
        args = kw.pop("args", [DASK, "worker"])
        return self.start([*args, address, "--nthreads", "1", "--no-dashboard"], log, **kw)

    def stop(self) -> None:
        for proc in reversed(self.procs):
            try:
                family = [proc.pid] + [c.pid for c in psutil.Process(proc.pid).children(recursive=True)]
            except psutil.NoSuchProcess:
                family = [proc.pid]
            _stop(family)
            proc.wait()


def _stop(pids: list[int], grace: float = 10) -> None:
    """SIGTERM each of ``pids``, SIGKILL those left after ``grace`` seconds."""
    procs = []
    for pid in pids:
        try:
            procs.append(psutil.Process(pid))
            procs[-1].terminate()
        except psutil.NoSuchProcess:
            pass
    _, alive = psutil.wait_procs(procs, timeout=grace)
    for p in alive:
        p.kill()


@pytest.fixture
def procs(tmp_path):
    out = Procs(tmp_path)
    try:
        yield out
    finally:
        out.stop()


def _wait_for(what: str, condition, seconds: float = 120, poll: float = 0.05):
    deadline = time.monotonic() + seconds
    while not (value := condition()):
        assert time.monotonic() < deadline, f"no {what} after {seconds} s"
        time.sleep(poll)
    return value


def _in_thread(fn) -> tuple[threading.Thread, dict]:
    out: dict = {}

    def run():
        try:
            out["value"] = fn()
        except BaseException as err:  # noqa: BLE001 - handed to the test
            out["error"] = err

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    return thread, out


def _cli(args: list[str], timeout: float = 240) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "polevault", *args], capture_output=True, text=True, timeout=timeout, cwd="/"
    )


# --- the bound and the addresses, before anything starts ------------------------------------------------------


@pytest.mark.parametrize("workers", [CORES + 1, 1000])
def test_more_local_workers_than_cores_is_one_usage_line_before_anything_starts(capsys, workers):
    before = multiprocessing.active_children()
    assert cli.main(["mc", "--scheduler", f"local:{workers}"]) == 2
    err = capsys.readouterr().err
    assert err == (
        f"polevault mc: error: `--scheduler` local:N starts at most {CORES} worker processes (one per core of this "
        f"machine), got 'local:{workers}': for more workers start `dask worker` processes and give their "
        "scheduler's address\n"
    )
    assert multiprocessing.active_children() == before


def test_the_python_api_has_the_same_bound():
    with pytest.raises(ValueError, match=f"`scheduler` local:N starts at most {CORES} worker processes"):
        with distributed.connect(f"local:{CORES + 1}"):
            pass


@pytest.mark.parametrize(
    "text", ["tcp://127.0.0.1:8786/", "tcp://127.0.0.1", "tcp://127.0.0.1:0", "tcp://h:99999", "tls://h", "tcp://h:1?x"]
)
def test_an_address_with_a_path_or_without_a_port_is_refused_naming_the_option(capsys, text):
    assert cli.main(["mc", "--scheduler", text]) == 2
    scheme = text.split("://")[0]
    assert capsys.readouterr().err == (
        f"polevault mc: error: `--scheduler` must be an address {scheme}://HOST:PORT (a host and a port in 1-65535, "
        f"nothing after them), got {text!r}\n"
    )


def test_a_tls_address_without_certificates_names_the_configuration(capsys):
    assert cli.main(["mc", "--scheduler", "tls://127.0.0.1:8786"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert err.startswith(
        "polevault mc: error: `--scheduler` tls://127.0.0.1:8786 is a TLS address, but Dask's configuration has no "
        "TLS certificates: set distributed.comm.tls.ca-file"
    )


@pytest.mark.parametrize("value", ["0", "-1", "nan"])
def test_a_worker_timeout_that_is_not_positive_is_a_usage_error(capsys, value):
    assert cli.main(["mc", "--scheduler", "local:1", "--worker-timeout", value]) == 2
    assert capsys.readouterr().err.startswith(
        "polevault mc: error: `--worker-timeout` must be a number of seconds > 0, got"
    )


def test_the_worker_timeout_default_is_the_documented_one():
    for driver in (pv.monte_carlo, pv.sweep, pv.sobol):
        assert inspect.signature(driver).parameters["worker_timeout"].default == distributed.WORKER_TIMEOUT == 60
    assert cli.build_parser().parse_args(["mc"]).worker_timeout == distributed.WORKER_TIMEOUT


# --- a scheduler without workers ---------------------------------------------------------------------------


def test_the_cli_on_a_scheduler_without_workers_says_so_and_gives_up(procs):
    _, address = procs.scheduler()
    run = _cli(["mc", "--n", "20000", "--scheduler", address, "--quiet", "--worker-timeout", "4"])
    assert run.returncode == 1
    assert run.stderr.splitlines() == [
        f"polevault mc: warning: the Dask cluster at {address} has no workers: waiting for one, at most 4 s "
        "(`worker_timeout` or `--worker-timeout`)",
        f"polevault mc: failed: the Dask cluster at {address} has had no workers for 4 s: gave up (start workers "
        f"with `dask worker {address}`, or wait longer: `worker_timeout` or `--worker-timeout`, now 4 s)",
    ]


def test_every_driver_on_a_client_without_workers_warns_then_raises(procs):
    import distributed as dd

    _, address = procs.scheduler()
    runs = {
        "monte_carlo": lambda c: pv.monte_carlo(SIGMA, 20000, client=c, worker_timeout=2),
        "sweep": lambda c: pv.sweep({"eps": [0.1, 0.11]}, client=c, worker_timeout=2),
        "sobol": lambda c: pv.sobol(SIGMA, method="mc", n=2048, client=c, worker_timeout=2),
    }
    with dd.Client(address, timeout=30) as client:
        for name, run in runs.items():
            with pytest.warns(distributed.ClusterWarning, match="has no workers: waiting for one, at most 2 s"):
                with pytest.raises(distributed.ClusterError, match="has had no workers for 2 s: gave up"):
                    run(client)


def test_a_cluster_whose_workers_all_died_gives_up_after_the_timeout(procs):
    import distributed as dd

    _, address = procs.scheduler()
    worker = procs.worker(address)
    with dd.Client(address, timeout=30) as client:
        client.wait_for_workers(1, timeout=120)
        thread, out = _in_thread(lambda: pv.monte_carlo(SIGMA, BIG, client=client, chunk=4096, worker_timeout=3))
        _wait_for("task running", lambda: any(client.processing().values()))
        family = [worker.pid] + [c.pid for c in psutil.Process(worker.pid).children(recursive=True)]
        with pytest.warns(distributed.ClusterWarning, match="has no workers: waiting for one, at most 3 s"):
            for pid in family:  # the nanny and its worker: nothing restarts it
                os.kill(pid, signal.SIGKILL)
            thread.join(120)
        assert not thread.is_alive()
    assert isinstance(out.get("error"), distributed.ClusterError), out
    assert "has had no workers for 3 s: gave up" in str(out["error"])


# --- workers that die, a lost scheduler, workers without polevault ----------------------------------------------------


def test_a_task_whose_workers_died_is_named_with_the_deaths():
    import dask
    import distributed as dd  # its configuration loaded before the override, which restores it afterwards

    assert dd.KilledWorker

    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):  # the first death is Dask's last
        with distributed.connect("local:1") as client:
            thread, out = _in_thread(lambda: pv.monte_carlo(SIGMA, BIG, client=client, chunk=4096))
            busy = _wait_for("busy worker", lambda: [w for w, keys in client.processing().items() if keys])
            pid = client.run(os.getpid, workers=busy[:1])[busy[0]]
            os.kill(pid, signal.SIGKILL)
            thread.join(120)
            assert not thread.is_alive()
    err = out.get("error")
    assert isinstance(err, distributed.ClusterError), out
    assert str(err).startswith("the workers running task polevault-mc-")
    assert f"died 1 time (the last: {busy[0]}), so Dask gave up on it" in str(err)


def test_a_worker_without_polevault_is_named_by_every_command(procs):
    _, address = procs.scheduler()
    site = sysconfig.get_paths()["purelib"]  # dask without polevault: -S skips the .pth of polevault's install
    procs.worker(
        address,
        args=[sys.executable, "-S", "-m", "distributed.cli.dask_worker"],
        env={"PYTHONPATH": site},
        cwd=procs.tmp_path,
    )
    for command in (
        ["mc", "--n", "20000"],
        ["sweep", "--grid", "eps=0.08:0.12:3"],
        ["sobol", "--method", "mc", "--n", "2048", "--outputs", "apex"],
    ):
        run = _cli([*command, "--scheduler", address, "--quiet"])
        assert run.returncode == 1, run.stderr
        assert run.stderr == (
            f"polevault {command[0]}: failed: a worker of the Dask cluster at {address} cannot import polevault: "
            f"install polevault {pv.__version__} on every worker (in the Python environment `dask worker` runs in)\n"
        )


def test_a_lost_scheduler_is_one_line(procs):
    import distributed as dd

    scheduler, address = procs.scheduler()
    procs.worker(address)
    with dd.Client(address, timeout=30) as watcher:
        watcher.wait_for_workers(1, timeout=120)
        run = subprocess.Popen(
            [sys.executable, "-m", "polevault", "mc", "--n", str(BIG), "--scheduler", address, "--quiet"],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        try:
            _wait_for("task running", lambda: any(watcher.processing().values()), poll=0.2)
            os.kill(scheduler.pid, signal.SIGKILL)
            out, err = run.communicate(timeout=120)
        finally:
            _stop([run.pid])
    assert run.returncode == 1
    assert err == f"polevault mc: failed: lost the Dask scheduler {address}: it went away during the run\n"


# --- every process of a local cluster stopped on every way out --------------------------------------------------


def _family(proc: subprocess.Popen) -> list[psutil.Process]:
    try:
        return psutil.Process(proc.pid).children(recursive=True)
    except psutil.NoSuchProcess:
        return []


def _workers(children: list[psutil.Process]) -> list[psutil.Process]:
    out = []
    for child in children:
        try:
            if "spawn_main" in " ".join(child.cmdline()):
                out.append(child)
        except psutil.NoSuchProcess:
            pass
    return out


@pytest.mark.exclusive  # a timing of signals: run alone, after the parallel part of the suite
@pytest.mark.parametrize("sig, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
@pytest.mark.parametrize("when", ["running", "starting"])
def test_a_signal_stops_the_command_and_every_process_it_started(tmp_path, sig, status, when):
    """While the workers run tasks, and while they start: a worker whose start hangs (a Dask preload that
    sleeps, as a worker process among dozens on a few cores does) was waited for, for ever."""
    env = dict(os.environ)
    if when == "starting":
        (tmp_path / "slow_start.py").write_text("import time\n\ndef dask_setup(worker):\n    time.sleep(600)\n")
        env["DASK_DISTRIBUTED__WORKER__PRELOAD"] = json.dumps([str(tmp_path / "slow_start.py")])
    run = subprocess.Popen(
        [sys.executable, "-m", "polevault", "mc", "--n", str(BIG), "--scheduler", "local:2", "--quiet"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd="/",
        env=env,
    )
    seen: dict[int, psutil.Process] = {}
    try:

        def up() -> bool:
            seen.update({c.pid: c for c in _family(run)})
            return len(_workers(list(seen.values()))) >= 2

        _wait_for("worker processes", up, seconds=180, poll=0.02)
        time.sleep(3)  # the workers are in tasks now, or in their start
        seen.update({c.pid: c for c in _family(run)})
        run.send_signal(sig)
        out, err = run.communicate(timeout=60)  # promptly: the run would take minutes, a hung start for ever
    finally:
        _stop([run.pid, *seen])
    assert run.returncode == status, err
    assert err.splitlines()[-1] == f"polevault mc: {'interrupted' if sig == signal.SIGINT else 'terminated'}"
    gone, alive = psutil.wait_procs(list(seen.values()), timeout=10)
    assert not alive, [(p.pid, p.cmdline()) for p in alive]


def test_workers_that_do_not_start_in_time_are_stopped():
    before = {c.pid for c in multiprocessing.active_children()}
    with pytest.raises(distributed.ClusterError, match="of the local cluster's 2 worker processes for 0 s: gave up"):
        with distributed.connect("local:2", worker_timeout=0.4):
            pass  # pragma: no cover - the workers take longer than that to start
    assert {c.pid for c in multiprocessing.active_children()} <= before
    assert not [c for c in psutil.Process().children(recursive=True) if "spawn_main" in " ".join(c.cmdline())]


def test_math_inf_waits_for_ever_and_a_connect_gives_a_working_cluster():
    with distributed.connect("local:1", worker_timeout=math.inf) as client:
        assert len(client.nthreads()) == 1
        with warnings.catch_warnings():
            warnings.simplefilter("error", distributed.ClusterWarning)
            assert pv.monte_carlo(SIGMA, 2000, client=client).n == 2000


def test_the_callers_own_processes_outlive_the_local_cluster():
    fork = multiprocessing.get_context("fork")
    with distributed.connect("local:1"):
        mine = fork.Process(target=time.sleep, args=(60,), name="the caller's")
        mine.start()
    try:
        assert mine.is_alive()  # only the cluster's worker processes are stopped
    finally:
        mine.kill()
        mine.join(10)
