"""The README's Python examples: each ```python block runs as a script on its own and prints the output block
shown below it (each comment's claim is printed, not left in a bare expression that prints nothing)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parent.parent / "README.md"
#: a ```python block, and the plain ``` block right after it (its output), if any
_BLOCK = re.compile(r"```python\n(.*?)```\n(?:```\n(.*?)```\n)?", re.DOTALL)


def _blocks() -> list[tuple[str, str | None]]:
    return [(code, shown) for code, shown in _BLOCK.findall(README.read_text(encoding="utf-8"))]


def test_every_python_block_shows_its_output():
    blocks = _blocks()
    assert len(blocks) >= 7
    for code, shown in blocks:
        assert shown, f"a ```python block has no output block below it:\n{code}"
        assert "print(" in code


@pytest.mark.parametrize("index", range(len(_blocks())))
def test_a_readme_block_runs_as_a_script_and_prints_what_is_shown(tmp_path, index):
    code, shown = _blocks()[index]
    assert shown, "no output block below this block: a script's output must be shown"
    script = tmp_path / f"block{index}.py"
    script.write_text(code, encoding="utf-8")
    env = {**os.environ, "PYTHONDONTWRITEBYTECODE": ""}
    proc = subprocess.run(
        [sys.executable, "-W", "error::DeprecationWarning", str(script)],
        capture_output=True,
        text=True,
        timeout=600,  # bounded: subprocess.run kills the script when it runs over
        cwd=tmp_path,  # on its own: no file of the repository beside it
        env=env,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == shown, f"block {index} printed:\n{proc.stdout}\nthe README shows:\n{shown}"
