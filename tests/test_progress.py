"""Progress bars of long runs (polevault.runtime.progress) and interrupts (Ctrl-C) of local and distributed runs."""

from __future__ import annotations

import io
import os
import signal
import subprocess
import sys
import time

import pytest

import polevault as pv
from polevault import cli
from polevault.runtime import progress
from polevault.uncertainty import ensemble as samples


def test_a_single_thread_returns_to_python_between_small_ranges():
    # the main thread runs a single-thread share itself: one call over every block of a chunk (32768
    # samples, seconds at a small dt) would hold off Ctrl-C until the chunk ends
    ranges = []
    samples.share_blocks(100, 1, lambda b0, b1: ranges.append((b0, b1)))
    assert ranges[0][0] == 0 and ranges[-1][1] == 100
    assert all(a[1] == b[0] for a, b in zip(ranges, ranges[1:]))
    assert max(b1 - b0 for b0, b1 in ranges) <= samples.SHARE_BLOCKS


# --- the bar --------------------------------------------------------------------------------------------


class _Terminal(io.StringIO):
    """A captured stderr that says it is a terminal."""

    def isatty(self) -> bool:
        return True


@pytest.mark.parametrize("mode", ["spring", "release"])
def test_progress_true_shows_a_bar_on_stderr(capsys, mode):
    pv.monte_carlo(0.05, 640, mode=mode, progress=True)
    err = capsys.readouterr().err
    assert "mc:" in err and "/640" in err and "sample" in err


@pytest.mark.parametrize("value", [False, None])
def test_no_bar_when_off_or_when_stderr_is_not_a_terminal(capsys, value):
    pv.monte_carlo(0.05, 640, progress=value)
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("value", [1, "yes", 0.5])
def test_a_progress_that_is_not_true_false_or_none_is_refused_naming_it(value):
    with pytest.raises(ValueError, match=f"`progress` must be True, False or None \\(auto\\), got {value!r}"):
        pv.monte_carlo(0.05, 640, progress=value)


@pytest.mark.parametrize("quiet", [False, True])
def test_on_a_terminal_the_cli_shows_the_bar_unless_quiet(monkeypatch, capsys, quiet):
    monkeypatch.setattr(progress, "DELAY", 0.0)  # as if the run had lasted long enough
    terminal = _Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    assert cli.main(["mc", "--n", "640"] + (["--quiet"] if quiet else [])) == 0
    assert ("mc:" in terminal.getvalue()) is not quiet
    assert "mc: release mode, n = 640" in capsys.readouterr().out


def test_auto_waits_for_the_delay_before_showing_anything(monkeypatch):
    terminal = _Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    with progress.bar(10, desc="mc") as advance:  # DELAY = 2 s: a run of milliseconds shows nothing
        advance(10)
    assert terminal.getvalue() == ""


# --- interrupts: SIGINT to a CLI subprocess in a long run ------------------------------------------------


def _cpu_seconds(proc) -> float:
    times = proc.cpu_times()
    return times.user + times.system


@pytest.mark.exclusive  # a timing of signals: run alone, after the parallel part of the suite
@pytest.mark.parametrize(
    "extra, env",
    [([], {"NUMBA_NUM_THREADS": "1"}), (["--scheduler", "local:1"], {})],
    ids=["one-thread", "local-cluster"],
)
def test_sigint_in_a_long_run_exits_130_promptly_and_writes_nothing(tmp_path, extra, env):
    psutil = pytest.importorskip("psutil")  # a dependency of dask.distributed
    out = tmp_path / "out"
    out.mkdir()
    log = tmp_path / "stderr.txt"
    args = [sys.executable, "-m", "polevault", "mc", "--n", "10000000", "--out", str(out), *extra]
    with open(log, "w") as err:  # a file, not a pipe: the cluster's helper processes may hold a pipe open
        proc = subprocess.Popen(
            args, stdout=subprocess.DEVNULL, stderr=err, env={**os.environ, "POLEVAULT_DEBUG": "", **env}
        )
    try:
        me = psutil.Process(proc.pid)
        deadline = time.monotonic() + 120
        # computing: past the imports (~1 s of CPU in a process), in the CLI itself or in its worker process
        while max([_cpu_seconds(me)] + [_cpu_seconds(c) for c in me.children(recursive=True)]) < 2.5:
            assert proc.poll() is None and time.monotonic() < deadline, log.read_text()
            time.sleep(0.1)
        children = me.children(recursive=True)
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=60)  # a run of minutes: only an interrupt ends it in time
        assert proc.returncode == 130, log.read_text()
        assert log.read_text().strip().splitlines()[-1] == "polevault mc: interrupted"
        assert list(out.iterdir()) == []
        _, alive = psutil.wait_procs(children, timeout=30)
        assert alive == [], "worker processes outlived the interrupted run"
    finally:
        if proc.poll() is None:
            proc.kill()


@pytest.mark.exclusive  # a timing of signals: run alone, after the parallel part of the suite
@pytest.mark.parametrize("threads", ["1", "2"])
def test_sigint_at_a_small_dt_stops_within_seconds_without_a_traceback(tmp_path, threads):
    # one block of 64 samples at dt = 1e-6 is seconds of work (3.3e6 steps each): the kernels check a halt
    # flag every step, so the run stops within a step of Ctrl-C, not after its range of blocks (13 s and more)
    psutil = pytest.importorskip("psutil")
    out = tmp_path / "out"
    out.mkdir()
    log = tmp_path / "stderr.txt"
    args = [sys.executable, "-m", "polevault", "mc", "--n", "1000000", "--dt", "1e-6", "--vartheta0", "0.432"]
    env = {**os.environ, "POLEVAULT_DEBUG": "", "NUMBA_NUM_THREADS": threads}
    with open(log, "w") as err:
        proc = subprocess.Popen([*args, "--out", str(out)], stdout=subprocess.DEVNULL, stderr=err, env=env)
    try:
        me = psutil.Process(proc.pid)
        deadline = time.monotonic() + 180
        # the duration warning comes just before the nominal release (3.3e6 steps: well under 1 s of CPU)
        # and the samples; 3 s of CPU after it, the samples are being integrated
        while "estimated to take" not in log.read_text():
            assert proc.poll() is None and time.monotonic() < deadline, log.read_text()
            time.sleep(0.05)
        started = _cpu_seconds(me)
        while _cpu_seconds(me) < started + 3.0:
            assert proc.poll() is None and time.monotonic() < deadline, log.read_text()
            time.sleep(0.05)
        children = me.children(recursive=True)
        sent = time.monotonic()
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=120)
        stopped = time.monotonic() - sent
        text = log.read_text()
        assert proc.returncode == 130, text
        assert stopped < 5.0, f"{stopped:.1f} s from SIGINT to exit"
        assert text.strip().splitlines()[-1] == "polevault mc: interrupted" and "Traceback" not in text, text
        assert list(out.iterdir()) == []
        _, alive = psutil.wait_procs(children, timeout=10)
        assert alive == [], "processes outlived the interrupted run"
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(30)
