"""What commands print and write: two-column tables, JSON on stdout or into a file, a result with its SI
values beside the model's."""

from __future__ import annotations

import json
import math
import sys

from ..runtime import outputs

#: the unit of an SI name's suffix, as printed
UNIT_TEXT = {"m": "m", "s": "s", "mps": "m/s", "per_s": "rad/s", "rad": "rad", "J": "J"}


def table(rows: list[tuple[str, str]]) -> str:
    """Rows of (label, value) as an indented two-column table."""
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"  {k:<{width}}  {v}" for k, v in rows)


def si_heading(name: str) -> str:
    """An SI column name as a table heading: "mean_x_m" -> "mean x (m)"."""
    base, _, unit = name.rpartition("_")
    return f"{base.replace('_', ' ')} ({UNIT_TEXT[unit]})"


def with_physical(res, physical) -> dict:
    """The JSON of a result: its ``to_dict()``, or with its SI values (``to_physical(vaulter)``, None without a
    vaulter) {"physical": SI, "nondimensional": to_dict()}."""
    from ..uncertainty.moments import plain

    if physical is None:
        return res.to_dict()
    model = getattr(res, "to_model_dict", res.to_dict)  # an optimum's x answers in SI names: not here
    return {"physical": plain(physical), "nondimensional": model()}


def json_number(v):
    """NaN (a failed point's value) as None, as ``SweepResult.to_dict`` writes it."""
    return None if isinstance(v, float) and not math.isfinite(v) else v


def write_json(path: str | None, data: dict) -> None:
    """``data`` as JSON into ``path`` (nothing without a path), written whole or not at all."""
    if path:
        with outputs.atomic(path) as fh:
            fh.write(json.dumps(data, indent=2))
        print(f"wrote {path}", file=sys.stderr)
