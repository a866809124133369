"""Output paths: checks before computing (nothing created), staged files renamed together or removed."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest

from polevault import outputs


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
