"""How to install an optional extra (``units``, ``distributed``, ``tables``), as a command that works as
written where the message naming it is read.

The project is installed from its checkout (its distribution, ``polevault-uq``, is not on a package
index; an unrelated project holds the name ``polevault`` there), so the command depends on how this
``polevault`` was installed:

* from a checkout, into the environment ``make`` built there: ``make -C CHECKOUT extras EXTRAS=NAME``;
* from a checkout, into another environment: ``PYTHON -m pip install -e 'CHECKOUT[NAME]'``;
* from a built wheel: ``PYTHON -m pip install`` with the extra's own requirements.
"""

from __future__ import annotations

import re
import shlex
import sys
from pathlib import Path

#: the distribution's name (``pip install``, ``importlib.metadata``); the import name is ``polevault``
DISTRIBUTION = "polevault-uq"


def checkout() -> Path | None:
    """The source checkout this ``polevault`` is imported from (an editable install), or None."""
    root = Path(__file__).resolve().parents[2]  # polevault/runtime/extras.py -> the checkout
    try:
        pyproject = (root / "pyproject.toml").read_text(encoding="utf-8")
    except OSError:
        return None
    return root if re.search(rf'^name = "{DISTRIBUTION}"$', pyproject, re.M) else None


def requirements(extra: str) -> list[str]:
    """The requirements of ``extra`` as the installed distribution's metadata lists them."""
    from importlib.metadata import PackageNotFoundError, requires

    try:
        listed = requires(DISTRIBUTION) or []
    except PackageNotFoundError:
        return []
    marker = re.compile(rf"""^(.*?)\s*;\s*extra\s*==\s*["']{re.escape(extra)}["']\s*$""")
    return [found[1] for found in map(marker.match, listed) if found]


def install_line(extra: str) -> str:
    """A shell command that installs ``extra`` into the environment running this ``polevault``."""
    root, python = checkout(), shlex.quote(sys.executable)
    if root is not None:
        if Path(sys.prefix).resolve() == (root / ".venv").resolve():
            return f"make -C {shlex.quote(str(root))} extras EXTRAS={extra}"
        return f"{python} -m pip install -e {shlex.quote(f'{root}[{extra}]')}"
    wanted = requirements(extra) or [f"{DISTRIBUTION}[{extra}]"]
    return f"{python} -m pip install {' '.join(map(shlex.quote, wanted))}"
