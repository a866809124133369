"""Packaging tests: the runtime never loads SymPy, ``generated/`` cannot drift silently, and an
installed (non-editable) polevault carries its kernels as ``polevault.generated`` with no top-level
``generated`` or ``derive`` package.

Every check runs in a subprocess, so the test process's own imports cannot hide a problem.
"""

from __future__ import annotations

import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

#: files and folders of the working tree that are not part of the source distribution
IGNORED = (
    ".venv",
    ".git",
    "build",
    "dist",
    "*.egg-info",
    "__pycache__",
    ".pytest_cache",
    ".hypothesis",
    ".mypy_cache",
    "out",
    "_work",
    "*.nbi",
    "*.nbc",
)


def clean_env(**extra: str) -> dict[str, str]:
    """os.environ without PYTHONPATH (and with ``extra``)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env.update(extra)
    return env


def run_python(code: str, cwd: Path, **env: str) -> dict:
    """Run ``code`` with this interpreter; it must print one JSON object as its last line."""
    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=cwd, env=clean_env(**env), capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, f"subprocess failed:\n{proc.stdout}\n{proc.stderr}"
    return json.loads(proc.stdout.strip().splitlines()[-1])


# --- (a) the runtime does not load the symbolic stage ---------------------------------------------
def test_import_polevault_does_not_load_sympy(tmp_path, root):
    """`import polevault` (editable install, outside the project directory) loads neither sympy nor
    derive, and maps polevault.generated onto the project's generated/ folder."""
    info = run_python(
        "import json, sys, importlib.util\n"
        "import polevault, polevault.model.kernels, polevault.generated.polar as polar\n"
        "print(json.dumps({'sympy': sorted(m for m in sys.modules if m == 'sympy' or m.startswith('sympy.')),\n"
        "                  'derive': 'derive' in sys.modules,\n"
        "                  'polar': polar.__file__,\n"
        "                  'find_generated': importlib.util.find_spec('generated') is not None,\n"
        "                  'find_derive': importlib.util.find_spec('derive') is not None}))\n",
        cwd=tmp_path,
    )
    assert info["sympy"] == [], f"import polevault loaded {info['sympy'][:5]}"
    assert info["derive"] is False
    assert Path(info["polar"]).resolve() == (root / "generated" / "polar.py").resolve()
    assert info["find_generated"] is False, "a top-level `generated` package is importable"
    assert info["find_derive"] is False, "a top-level `derive` package is importable"


# --- (b) drift check -----------------------------------------------------------------------------
def test_drift_check_passes_and_detects_a_hand_edit(tmp_path, root):
    """`python -m derive --check` passes on the committed tree, and in a copy of derive/ + generated/
    (derive finds generated/ next to itself) with one generated file edited by hand it exits
    non-zero and names exactly the edited file."""
    copy = tmp_path / "project"
    for folder in ("derive", "generated"):
        shutil.copytree(root / folder, copy / folder, ignore=shutil.ignore_patterns(*IGNORED))
    edited = copy / "generated" / "polar.py"
    edited.write_text(edited.read_text().replace("out[0] = rdot", "out[0] = 1.0*rdot", 1) + "# hand edit\n")

    cmd = [sys.executable, "-m", "derive", "--check"]
    procs = {
        where: subprocess.Popen(
            cmd, cwd=cwd, env=clean_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
        )
        for where, cwd in (("committed", root), ("edited", copy))
    }
    results = {where: (proc.wait(timeout=300), *proc.communicate()) for where, proc in procs.items()}

    code, out, err = results["committed"]
    assert code == 0, f"committed generated/ has drifted:\n{out}\n{err}"
    assert "up to date" in out

    code, out, err = results["edited"]
    assert code != 0
    drift = [line for line in err.splitlines() if line.startswith("drift:")]
    assert len(drift) == 1, err
    assert str(edited) in drift[0], f"the message must name {edited}: {drift}"
    assert "cartesian.py" not in err and "__init__.py" not in err


# --- (c) non-editable install --------------------------------------------------------------------
def _pip_install_target(src: Path, target: Path) -> subprocess.CompletedProcess:
    """pip install --no-deps --target without build isolation, so that nothing is fetched from the network.

    Skips (with pip's reason) when this environment cannot build the project itself: the ``test`` extra
    installs the setuptools that pyproject.toml's build-system asks for.
    """
    cmd = [
        sys.executable,
        "-m",
        "pip",
        "install",
        "--no-deps",
        "--no-input",
        "--disable-pip-version-check",
        "--quiet",
        "--no-build-isolation",
        "--target",
        str(target),
        str(src),
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, env=clean_env())
    if proc.returncode != 0 and not _can_build_here():
        pytest.skip(
            "this environment cannot build polevault without build isolation (install the `test` extra: "
            f"it brings setuptools>=77); pip said: {proc.stderr.strip().splitlines()[-1:]}"
        )
    return proc


def _can_build_here() -> bool:
    """True when this interpreter has the setuptools that pyproject.toml's build-system requires."""
    import re
    from importlib.metadata import PackageNotFoundError, version

    pyproject = (Path(__file__).resolve().parents[1] / "pyproject.toml").read_text()
    floor = re.search(r'requires = \["setuptools>=(\d+)', pyproject)
    try:
        have = int(version("setuptools").split(".")[0])
    except PackageNotFoundError:
        return False
    return floor is not None and have >= int(floor.group(1))


@pytest.mark.slow
def test_non_editable_install_layout(tmp_path, root):
    """`pip install --target` of the project installs polevault and polevault.generated only: the
    kernels import (and run) from the target, and no top-level `generated` or `derive` is installed.

    The project is copied first so that the in-tree build leaves the working tree untouched.
    """
    src, target = tmp_path / "src", tmp_path / "site"
    shutil.copytree(root, src, ignore=shutil.ignore_patterns(*IGNORED))
    proc = _pip_install_target(src, target)
    assert proc.returncode == 0, f"pip install failed:\n{proc.stdout}\n{proc.stderr}"

    top = sorted(p.name for p in target.iterdir())
    assert "polevault" in top
    assert "generated" not in top and "derive" not in top, top
    assert (target / "polevault" / "generated" / "polar.py").is_file()
    assert (target / "polevault" / "generated" / "cartesian.py").is_file()
    records = [
        line.split(",")[0]
        for d in target.glob("polevault_uq-*.dist-info")
        for line in (d / "RECORD").read_text().splitlines()
    ]
    assert records and not any(r.startswith(("generated/", "derive/")) for r in records)
    # the licence is an SPDX expression (no deprecated table) and its text ships with the wheel
    dist_info = next(target.glob("polevault_uq-*.dist-info"))
    assert "License-Expression: MIT" in (dist_info / "METADATA").read_text().splitlines()
    assert "MIT License" in (dist_info / "licenses" / "LICENSE").read_text()

    info = run_python(
        "import json, sys, importlib.util\n"
        "import numpy as np\n"
        "import polevault, polevault.generated.polar as polar\n"
        "out = np.empty(4)\n"
        "polar.rhs(np.array([0.9, 0.1, 0.5, 0.2]), np.array([0.1, 0.432, 0.5]), out)\n"
        "print(json.dumps({'polevault': polevault.__file__, 'polar': polar.__file__, 'rhs': out.tolist(),\n"
        "                  'sympy': 'sympy' in sys.modules,\n"
        "                  'generated': importlib.util.find_spec('generated') is not None,\n"
        "                  'derive': importlib.util.find_spec('derive') is not None}))\n",
        cwd=target,
        PYTHONPATH=str(target),
        NUMBA_CACHE_DIR=str(tmp_path / "numba-cache"),
    )
    for key in ("polevault", "polar"):
        assert Path(info[key]).resolve().is_relative_to(target.resolve()), f"{key} imported from {info[key]}"
    assert info["sympy"] is False
    assert info["generated"] is False and info["derive"] is False
    import math

    r, rd, th, thd, eps = 0.9, 0.1, 0.5, 0.2, 0.1
    want = [rd, r * thd**2 + 1 - r - eps * math.sin(th), thd, -2 * rd * thd / r - eps * math.cos(th) / r]
    assert info["rhs"] == pytest.approx(want, rel=1e-14, abs=1e-15)


def test_init_hash_follows_the_generated_modules(monkeypatch):
    """generated/__init__.py's INPUT_HASH (the one the runtime's cache guard checks) changes when a
    module's emitted text changes with its kernel specifications unchanged (an emitter-only change),
    while that module's own specification hash stays the same."""
    import re

    from derive import write
    from polevault import generated
    from polevault.model import kernels

    def hashes(files):
        return {
            name: re.search(r"^INPUT_HASH = '([0-9a-f]{64})'$", text, re.M).group(1) for name, text in files.items()
        }

    before = hashes(write.render())
    real = write.emit_module
    monkeypatch.setattr(write, "emit_module", lambda doc, ks, meta: real(doc, ks, meta) + "# an emitter change\n")
    after = hashes(write.render())
    assert after["__init__.py"] != before["__init__.py"]
    assert after["polar.py"] == before["polar.py"] and after["cartesian.py"] == before["cartesian.py"]
    assert before["__init__.py"] == generated.INPUT_HASH == kernels.GENERATED_HASH


# --- (d) the repository stands on its own -------------------------------------------------------------
#: text that points at files or trackers outside the repository (built up so this file does not match)
OUTSIDE = re.compile("DESIGN" + r"\.md|\bissue\s+#?\d+", re.IGNORECASE)
TEXT_SUFFIXES = {".py", ".md", ".toml", ".cff", ".txt", ".cfg", ""}


def test_no_text_points_outside_the_repository(root):
    """Code, tests, benchmarks and docs never refer to a design file or an issue number that a reader of
    the repository cannot open (the model and its errata are in docs/model.md)."""
    folders = ("polevault", "derive", "generated", "tests", "benchmarks", "docs", ".ci")
    files = [
        p
        for folder in folders
        for p in (root / folder).rglob("*")
        if p.is_file() and p.suffix in TEXT_SUFFIXES and "__pycache__" not in p.parts
    ]
    files += [root / name for name in ("README.md", "pyproject.toml", "Makefile", "CITATION.cff")]
    hits = [
        f"{p.relative_to(root)}:{n}: {line.strip()}"
        for p in files
        if p.is_file()
        for n, line in enumerate(p.read_text(errors="replace").splitlines(), 1)
        if OUTSIDE.search(line)
    ]
    assert not hits, "references to files outside the repository:\n" + "\n".join(hits)
    assert (root / "docs" / "model.md").is_file()


def test_licence_and_citation_files_agree_with_the_package(root):
    """LICENSE is the MIT text pyproject.toml declares; CITATION.cff cites this version and the paper."""
    import polevault

    assert (root / "LICENSE").read_text().startswith("MIT License")
    assert re.search(r'^license = "MIT"$', (root / "pyproject.toml").read_text(), re.M)
    cff = (root / "CITATION.cff").read_text()
    assert re.search(r"^cff-version: 1\.2\.0$", cff, re.M)
    assert re.search(rf"^version: {re.escape(polevault.__version__)}$", cff, re.M)
    assert re.search(r"^license: MIT$", cff, re.M)
    assert 'title: "The Perturbation Method for Dynamic Analysis of Pole Vaulting"' in cff


# --- (e) the environment Numba reads at import ------------------------------------------------------------
@pytest.mark.parametrize("threads", ["abc", "", "1.5", "0", "-1"])
def test_numba_num_threads_numba_cannot_use_is_one_line(threads, tmp_path):
    """A NUMBA_NUM_THREADS that Numba cannot read (it warns in 8 lines with a traceback) or refuses
    (below 1) is one line naming the variable, the rule and the value: the command's error (status 2,
    nothing on stdout) and the ValueError of ``import polevault``, with no Numba warning."""
    env = clean_env(NUMBA_NUM_THREADS=threads)
    want = f"the environment variable NUMBA_NUM_THREADS must be an integer >= 1, got {threads!r}"
    cmd = [sys.executable, "-m", "polevault", "takeoff"]
    done = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=tmp_path, timeout=120)
    assert (done.returncode, done.stdout, done.stderr) == (2, "", f"polevault: error: {want}\n")
    lib = subprocess.run(
        [sys.executable, "-c", "import polevault"], capture_output=True, text=True, env=env, cwd=tmp_path, timeout=120
    )
    assert lib.returncode == 1 and lib.stderr.strip().splitlines()[-1] == f"ValueError: {want}"
    assert "could not be parsed" not in lib.stderr and "Warning" not in lib.stderr


def test_numba_num_threads_numba_reads_is_accepted(tmp_path):
    """A value int() reads with surrounding blanks is Numba's too: no error, the threads it names."""
    info = run_python(
        "import json, numba, polevault\nprint(json.dumps({'n': numba.config.NUMBA_NUM_THREADS}))",
        cwd=tmp_path,
        NUMBA_NUM_THREADS=" 1 ",
    )
    assert info == {"n": 1}


@pytest.mark.parametrize(
    ("name", "value", "rule"), [("NUMBA_OPT", "abc", "supported values"), ("NUMBA_DISABLE_JIT", "x", "int()")]
)
def test_other_numba_settings_numba_cannot_read_are_one_line(name, value, rule, tmp_path):
    """The same for any NUMBA_* setting Numba cannot parse: one line naming it, Numba's rule and the value."""
    env = clean_env(**{name: value})
    done = subprocess.run(
        [sys.executable, "-m", "polevault", "takeoff"],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        timeout=120,
    )
    assert done.returncode == 2 and done.stdout == "" and len(done.stderr.splitlines()) == 1, done.stderr
    assert done.stderr.startswith(f"polevault: error: the environment variable {name} must be ")
    assert rule in done.stderr and done.stderr.rstrip().endswith(f"got {value!r}")


# --- (f) `make test` and CI run the same, derandomized Hypothesis profile ------------------------------------
def test_make_test_and_ci_run_derandomize_hypothesis(root):
    """`.ci/run` runs `make test`, and the pytest command `make test` runs loads the derandomized profile
    registered in tests/conftest.py also where CI is not set (collection only, of one Hypothesis module)."""
    assert re.search(r"^make test$", (root / ".ci" / "run").read_text(), re.M)
    env = {k: v for k, v in clean_env().items() if k not in ("CI", "MAKEFLAGS", "MAKELEVEL")}
    dry = subprocess.run(["make", "-n", "test"], cwd=root, env=env, capture_output=True, text=True, timeout=60)
    assert dry.returncode == 0, dry.stderr
    lines = [line for line in dry.stdout.splitlines() if " -m pytest" in line]
    assert len(lines) == 2, lines  # the parallel part, then the tests that run alone
    for line in lines:
        done = subprocess.run(
            f"{line} --collect-only -p no:cacheprovider tests/test_generated.py",
            shell=True,
            cwd=root,
            env=env,
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert done.returncode in (0, 5), done.stdout + done.stderr  # 5: the `exclusive` part selects none here
        assert "hypothesis profile: ci (derandomize=True)" in done.stdout, done.stdout[-2000:]


# --- (g) every install line the README shows works as written ----------------------------------------------
#: an install command quoted in the docs
INSTALL_LINE = re.compile(r"`((?:make extras|python -m pip install|pip install|uv pip install)\b[^`]*)`")


def _doc_install_lines(root: Path) -> list[str]:
    texts = [root / "README.md", *sorted((root / "docs").glob("*.md"))]
    return sorted({m[1] for path in texts for m in INSTALL_LINE.finditer(path.read_text(encoding="utf-8"))})


def _make_env() -> dict[str, str]:
    """This environment without what would point make, pip or uv at the test's own environment."""
    drop = ("MAKEFLAGS", "MAKELEVEL", "MFLAGS", "VIRTUAL_ENV", "PYTHONPATH", "CI")
    return {k: v for k, v in os.environ.items() if k not in drop}


def test_no_text_installs_polevault_from_an_index(root):
    """The distribution is polevault-uq, installed from the checkout: no doc, message or benchmark tells
    anyone to install ``polevault`` from a package index, where the name belongs to another project."""
    assert re.search(r'^name = "polevault-uq"$', (root / "pyproject.toml").read_text(), re.M)
    files = [root / "README.md", *(root / "docs").rglob("*.md"), *(root / "polevault").rglob("*.py")]
    files += [*(root / "benchmarks").glob("*.py"), root / "Makefile"]
    wrong = re.compile(r"pip install\s+['\"]?polevault(?:-uq)?\b")
    hits = [f"{p.relative_to(root)}: {m[0]}" for p in files for m in wrong.finditer(p.read_text(encoding="utf-8"))]
    assert not hits, hits
    lines = _doc_install_lines(root)
    assert "make extras EXTRAS=distributed" in lines and "make extras EXTRAS=units" in lines, lines


@pytest.mark.slow
def test_readme_install_lines_install_this_checkout_s_extras(tmp_path, root):
    """Each ``make extras EXTRAS=...`` line of the README, run as written in a fresh copy of the checkout
    (no environment yet), installs polevault-uq from that copy with the extra's packages; the line the
    library's messages name there (:func:`polevault.runtime.extras.install_line`) runs as well; and the README's
    pip line for an environment of one's own resolves to the copy (a pip dry run)."""
    src = tmp_path / "src"
    shutil.copytree(root, src, ignore=shutil.ignore_patterns(*IGNORED))
    env = _make_env()
    lines = _doc_install_lines(root)
    for line in [line for line in lines if line.startswith("make extras")]:
        done = subprocess.run(line, shell=True, cwd=src, env=env, capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, f"{line}:\n{done.stdout[-2000:]}\n{done.stderr[-2000:]}"
    python = src / ".venv" / "bin" / "python"
    code = (
        "import json, importlib.metadata as m, pint, distributed, pandas, polevault\n"
        "from polevault.runtime import extras\n"
        "print(json.dumps({'file': polevault.__file__, 'version': m.version('polevault-uq'),\n"
        "                  'line': extras.install_line('derive')}))\n"
    )
    done = subprocess.run([python, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    info = json.loads(done.stdout.strip().splitlines()[-1])
    assert Path(info["file"]).is_relative_to(src) and info["version"] == polevault_version(root)
    assert info["line"] == f"make -C {src} extras EXTRAS=derive"
    done = subprocess.run(info["line"], shell=True, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert subprocess.run([python, "-c", "import sympy"], capture_output=True, timeout=120).returncode == 0

    (pip_line,) = [line for line in lines if "pip install" in line]
    assert pip_line.startswith("python -m pip install -e '.["), pip_line
    report = tmp_path / "report.json"
    cmd = pip_line.replace("python", shlex.quote(sys.executable), 1) + f" --dry-run --quiet --report {report}"
    done = subprocess.run(cmd, shell=True, cwd=src, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    (ours,) = [item for item in json.loads(report.read_text())["install"] if item["requested"]]
    assert ours["metadata"]["name"] == "polevault-uq" and ours["download_info"]["url"] == src.as_uri()


def polevault_version(root: Path) -> str:
    return re.search(r'^version = "([^"]+)"$', (root / "pyproject.toml").read_text(), re.M)[1]


@pytest.mark.parametrize("stamp", [".stamp-warm", ".stamp-warm-reproduce"])
def test_an_edit_in_any_package_folder_warms_the_cache_again(root, stamp):
    """`make warm` (and so `make test`, `make reproduce`) compiles again after an edit to a module in any
    folder of the package, not only the top one: every module is a prerequisite of the warm-up's stamp
    (read from make's database, touching nothing)."""
    env = {k: v for k, v in clean_env().items() if k not in ("MAKEFLAGS", "MAKELEVEL")}
    db = subprocess.run(["make", "-pn", "warm"], cwd=root, env=env, capture_output=True, text=True).stdout
    (rule,) = [line for line in db.splitlines() if line.startswith(f".venv/{stamp}:")]
    prerequisites = set(rule.split(":", 1)[1].split())
    modules = {str(p.relative_to(root)) for p in (root / "polevault").rglob("*.py")}
    assert modules <= prerequisites, sorted(modules - prerequisites)[:5]
