"""Every driver's results byte for byte as recorded before the restructuring (see tests/pinned.py)."""

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pinned  # noqa: E402

RECORDED = json.loads(pinned.PINS.read_text())


@pytest.mark.parametrize("name", sorted(RECORDED))
def test_results_are_bit_identical_to_the_pins(name):
    now = pinned.compute([name])[name]
    changed = {path: (digest, now.get(path)) for path, digest in RECORDED[name].items() if now.get(path) != digest}
    assert not changed, f"{name}: {len(changed)} of {len(RECORDED[name])} pinned fields changed: {sorted(changed)[:8]}"
