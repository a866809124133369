"""Output paths: checks before computing (nothing created), staged files renamed together or removed."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest

from polevault.runtime import outputs


def test_check_dir_accepts_existing_and_creatable_directories_without_creating_them(tmp_path):
    assert outputs.check_dir(tmp_path, "out") == tmp_path
    assert outputs.check_dir(tmp_path / "a" / "b", "out") == tmp_path / "a" / "b"
    assert list(tmp_path.iterdir()) == []  # the probe file is gone and nothing was created


@pytest.mark.parametrize(
    "case, words",
    [
        ("a file", ["`out` must be a directory", "which is a file"]),
        ("under a file", ["`out` must be a directory that can be created", "is a file"]),
        ("/proc/x", ["`out` must be in a writable directory", "'/proc' is not writable"]),
    ],
)
def test_check_dir_refuses_with_the_reason(tmp_path, case, words):
    (tmp_path / "f").write_text("")
    path = {"a file": tmp_path / "f", "under a file": tmp_path / "f" / "x", "/proc/x": Path("/proc/x")}[case]
    with pytest.raises(ValueError) as info:
        outputs.check_dir(path, "out")
    for word in words:
        assert word in str(info.value)
    assert repr(str(path)) in str(info.value)


def test_check_file_and_check_files(tmp_path):
    (tmp_path / "d.png").mkdir()
    assert outputs.check_file(tmp_path / "new" / "x.png", "plot") == tmp_path / "new" / "x.png"
    with pytest.raises(ValueError, match="`plot` must name a file, got .*, which is a directory"):
        outputs.check_file(tmp_path / "d.png", "plot")
    with pytest.raises(ValueError, match=r"`out` must be a directory where d.png can be written"):
        outputs.check_files(tmp_path, ["a.json", "d.png"], "out")
    assert [p.name for p in tmp_path.iterdir()] == ["d.png"]  # "new" is not created by the check


def test_staged_files_appear_together_at_the_end(tmp_path):
    with outputs.staged() as stage:
        stage.write_text(tmp_path / "a.txt", "alpha")
        with stage.open(tmp_path / "b.bin", "wb") as fh:
            fh.write(b"\x00\x01")
        assert not (tmp_path / "a.txt").exists() and not (tmp_path / "b.bin").exists()
    assert (tmp_path / "a.txt").read_text() == "alpha"
    assert (tmp_path / "b.bin").read_bytes() == b"\x00\x01"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "b.bin"]


def test_an_exception_discards_every_staged_file_and_the_directories_made_for_them(tmp_path):
    (tmp_path / "a.txt").write_text("previous")
    with pytest.raises(KeyboardInterrupt):
        with outputs.staged() as stage:
            stage.write_text(tmp_path / "a.txt", "new")
            stage.write_text(tmp_path / "new" / "deeper" / "b.txt", "new")
            raise KeyboardInterrupt
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]
    assert (tmp_path / "a.txt").read_text() == "previous"


def test_written_files_have_the_usual_mode(tmp_path):
    """A temporary file is created 0600 by tempfile.mkstemp; the renamed output must follow the umask."""
    umask = os.umask(0o022)
    try:
        with outputs.atomic(tmp_path / "a.txt") as fh:
            fh.write("x")
    finally:
        os.umask(umask)
    assert stat.S_IMODE((tmp_path / "a.txt").stat().st_mode) == 0o644


# --- only regular files are written: a device node, a FIFO or a socket is refused, never replaced ------------
@pytest.fixture
def fifo(tmp_path):
    path = tmp_path / "pipe.csv"
    os.mkfifo(path)
    yield path
    assert stat.S_ISFIFO(os.stat(path).st_mode), "the FIFO was replaced"


@pytest.fixture
def dev_null(monkeypatch):
    """/dev/null, guarded: a rename onto it fails the test instead of replacing the device (as root)."""
    real = os.replace

    def replace(src, dst, *args, **kwargs):
        assert os.path.realpath(dst) != os.devnull, "an output was renamed onto /dev/null"
        return real(src, dst, *args, **kwargs)

    monkeypatch.setattr(outputs.os, "replace", replace)
    yield Path(os.devnull)
    assert stat.S_ISCHR(os.stat(os.devnull).st_mode), "/dev/null is no longer a character device"


def test_check_file_refuses_a_fifo_and_a_device(fifo, dev_null):
    with pytest.raises(
        ValueError, match=r"`--out` must name a regular file or a new one, got .*pipe.csv'?, which is a FIFO"
    ):
        outputs.check_file(fifo, "--out")
    with pytest.raises(
        ValueError, match=r"`--plot` must name a regular file .*'/dev/null', which is a character device"
    ):
        outputs.check_file(dev_null, "--plot")


def test_check_files_refuses_a_fifo_among_the_names(fifo):
    with pytest.raises(ValueError, match=r"`--out` must be a directory where pipe.csv can be written, .*is a FIFO"):
        outputs.check_files(fifo.parent, ["a.json", "pipe.csv"], "--out")


def test_check_dir_names_the_kind_of_a_non_directory(dev_null):
    with pytest.raises(ValueError, match=r"`out` must be a directory, got '/dev/null', which is a character device"):
        outputs.check_dir(dev_null, "out")


@pytest.mark.parametrize("how", ["atomic", "staged"])
def test_writers_refuse_a_fifo_and_a_device_and_leave_them(fifo, dev_null, how):
    for target in (fifo, dev_null):
        with pytest.raises(ValueError, match=r"`path` must name a regular file or a new one"):
            if how == "atomic":
                with outputs.atomic(target) as fh:
                    fh.write("x")
            else:
                with outputs.staged() as stage:
                    stage.write_text(fifo.parent / "ok.txt", "fine")
                    stage.write_text(target, "x")
    assert sorted(p.name for p in fifo.parent.iterdir()) == ["pipe.csv"]  # no temporary file, no ok.txt


def test_a_failed_write_names_the_path_given_not_the_temporary_file():
    with pytest.raises(OSError) as info:  # /proc refuses new files whatever the permission bits
        with outputs.atomic("/proc/polevault-out.csv") as fh:
            fh.write("x")
    assert "'/proc/polevault-out.csv'" in str(info.value) and ".part" not in str(info.value)
    assert info.value.filename == "/proc/polevault-out.csv"


def test_a_full_disk_names_the_path_given(tmp_path):
    with pytest.raises(OSError) as info:
        with outputs.atomic(tmp_path / "a.txt") as fh:
            fh.write("x")
            raise OSError(28, "No space left on device")  # what a write on a full disk raises: no file named
    assert info.value.errno == 28 and info.value.filename == str(tmp_path / "a.txt")
    assert list(tmp_path.iterdir()) == []


def test_a_failed_rename_names_the_path_given(tmp_path, monkeypatch):
    def refuse(src, dst, *args, **kwargs):
        raise OSError(18, "Invalid cross-device link", str(src), None, str(dst))

    monkeypatch.setattr(outputs.os, "replace", refuse)
    with pytest.raises(OSError) as info:
        with outputs.staged() as stage:
            stage.write_text(tmp_path / "a.txt", "x")
    assert info.value.filename == str(tmp_path / "a.txt") and ".part" not in str(info.value)
    assert list(tmp_path.iterdir()) == []


@pytest.fixture(scope="module")
def small_sweep():
    import polevault as pv

    return pv.sweep({"eps": [0.1, 0.12], "theta0": [0.5, 0.55]}, method="pm1")


def test_api_writers_refuse_a_fifo_and_a_device(small_sweep, fifo, dev_null, monkeypatch):
    """SweepResult.to_csv and .heatmap, plots.save and write_map go through the same check: nothing drawn."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    from polevault.maps import takeoff_map as takeoffmap
    from polevault.plots import figures as plots
    from polevault.plots import sweep as sweep_plots
    from polevault.plots import takeoff_map as map_files

    def drawn(*args, **kwargs):
        raise AssertionError("the heat map was drawn before its path was checked")

    monkeypatch.setattr(sweep_plots, "heatmap_figure", drawn)
    png = fifo.parent / "pipe.png"
    os.mkfifo(png)
    for write, target in [
        (lambda p: small_sweep.to_csv(p), fifo),
        (lambda p: small_sweep.to_csv(p), dev_null),
        (lambda p: small_sweep.heatmap("apex_mean", p), png),
        (lambda p: plots.save(Figure(), p), png),
    ]:
        with pytest.raises(ValueError, match=r"`path` must name a regular file or a new one, got .*, which is a"):
            write(target)
    tmap = takeoffmap.takeoff_map([0.1], [0.5])
    with pytest.raises(ValueError, match=r"`directory` must be a directory where takeoff_map.csv can be written"):
        os.mkfifo(fifo.parent / "takeoff_map.csv")
        map_files.write_map(tmap, fifo.parent)
    assert stat.S_ISFIFO(os.stat(png).st_mode)
    assert sorted(p.name for p in fifo.parent.iterdir()) == ["pipe.csv", "pipe.png", "takeoff_map.csv"]


def test_a_path_ending_in_a_separator_is_a_directory_even_before_it_exists(tmp_path, monkeypatch):
    # Path("out/") is Path("out"): `--out out/` wrote a file named out where no directory out existed yet
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ValueError, match="`--out` must name a file, got 'out/', which names a directory"):
        outputs.check_file("out/", "--out")
    assert not (tmp_path / "out").exists()
