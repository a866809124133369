"""The parameter space, the status table, the value layout and the public Study.

References: the generated metadata (names and order), the existing keyword forms of the drivers (a
Study must give bit-identical moments), and plain slicing of synthetic value rows.
"""

from __future__ import annotations

import ast
import dataclasses
import inspect
import json
import math
import os
import pickle
import re
import subprocess
import sys
import typing
import warnings
from pathlib import Path

import numpy as np
import pytest

import polevault as pv
from polevault.model import integrate, kernels
from polevault.model.parameters import SPACE
from polevault.runtime.status import MESSAGES, Status
from polevault.uncertainty import collocation as quadrature
from polevault.uncertainty import ensemble as samples
from polevault.uncertainty import moments, study_keywords
from polevault.uncertainty import study as stochastic

V0 = 0.4317938
PACKAGE = Path(pv.__file__).resolve().parent


# --- the parameter space ---------------------------------------------------------------------------
def test_space_follows_the_generated_metadata():
    assert SPACE.names == tuple(kernels.PARAM_NAMES) and len(SPACE) == kernels.N_PARAM
    for i, name in enumerate(kernels.PARAM_NAMES):
        par = SPACE[name]
        assert SPACE.index(name) == par.index == kernels.PARAM_INDEX[name] == i
        assert par.description
        lo, hi = par.sample
        assert lo <= par.nominal[0] and par.nominal[1] <= hi  # a nominal value can always be sampled
        if par.default is not None:
            assert SPACE.check(name, par.default) == par.default


@pytest.mark.parametrize("name", SPACE.names)
def test_check_names_the_parameter_and_its_domain(name):
    par = SPACE[name]
    lo, hi, lo_closed, hi_closed = par.nominal
    outside = [v for v in (lo if not lo_closed else lo - 1e-9, hi if not hi_closed else hi + 1e-9) if v > 0]
    for value in outside:
        with pytest.raises(ValueError, match=rf"^`{name}` must be in {re.escape(par.nominal_shown)}, got "):
            SPACE.check(name, value)
    with pytest.raises(ValueError, match=rf"`{name}` must be a real number, got 'x'"):
        SPACE.check(name, "x")


def test_check_keeps_the_messages_of_every_driver():
    with pytest.raises(ValueError, match=r"^`eps` must be > 0, got 0$"):
        SPACE.check("eps", 0)
    with pytest.raises(ValueError, match=r"^`eps` must be in \[0.001, 1\), got 1.5$"):
        SPACE.check("eps", np.float64(1.5))
    with pytest.raises(ValueError, match=r"^`theta0` must be in \(0, pi/2\) rad, got -0.1$"):
        SPACE.check("theta0", -0.1)
    with pytest.raises(ValueError, match=r"^`vartheta0` must be in \(0, 10\], got 11$"):
        pv.simulate(vartheta0=11)


@pytest.mark.parametrize("name", SPACE.names)
def test_valid_mask_is_each_parameters_open_sampling_domain(name):
    lo, hi = SPACE[name].sample
    inside = lo + 1e-6 if math.isfinite(lo) else -1e6
    rows = np.tile(SPACE.vector(eps=0.1, vartheta0=V0, theta0=math.pi / 6), (4, 1))
    rows[:, SPACE.index(name)] = [lo, inside, hi, np.nan]
    np.testing.assert_array_equal(SPACE.valid_mask(rows), [False, True, False, False])
    np.testing.assert_array_equal(stochastic.valid_mask(rows), SPACE.valid_mask(rows))


def test_vector_values_and_where_go_by_name():
    named = {name: 0.1 * (i + 1) for i, name in enumerate(reversed(SPACE.names))}
    p = SPACE.vector(named)
    assert SPACE.by_name(p) == named
    for name in SPACE:
        assert SPACE.column(p[None, :], name)[0] == named[name]
        assert f"{name}={named[name]:.6g}" in SPACE.where(p)
    with pytest.raises(ValueError, match=rf"missing \['{SPACE.names[0]}'\]"):
        SPACE.vector({n: 1.0 for n in SPACE.names[1:]})


# --- the status table ----------------------------------------------------------------------------
def test_status_codes_are_one_intenum_with_one_message_table():
    assert {s.name for s in Status} == {"OK", "RELEASED", "NO_RELEASE", "COLLAPSE", "NONFINITE", "INVALID", "NO_PEAK"}
    assert len({int(s) for s in Status}) == len(Status)
    assert set(MESSAGES) == set(Status)
    for s in Status:
        assert s.message == MESSAGES[s]
    for name in ("OK", "RELEASED", "NO_RELEASE", "COLLAPSE", "NONFINITE", "NO_PEAK"):
        alias = getattr(integrate, name)
        assert type(alias) is int and alias == Status[name]  # plain ints for jitted code
        assert integrate.STATUS_NAMES[alias] == MESSAGES[Status[name]]
    assert type(samples.INVALID) is int and samples.INVALID == Status.INVALID
    assert {k: v for k, v in samples.FAILURE_NAMES.items()} == {
        int(s): MESSAGES[s] for s in (Status.INVALID, Status.NO_RELEASE, Status.COLLAPSE, Status.NONFINITE)
    }


def test_status_views_are_read_only():
    for view in (integrate.STATUS_NAMES, samples.FAILURE_NAMES, MESSAGES):
        with pytest.raises(TypeError):
            view[0] = "changed"


# --- the value layout ----------------------------------------------------------------------------
@pytest.mark.parametrize("release", [False, True])
def test_value_layout_splits_rows_and_forms_moments(release):
    g = 4
    layout = moments.ValueLayout(g, release)
    width = 2 * g + (kernels.N_RELEASE if release else 0)
    assert layout.width == width
    rows = np.arange(3.0 * width).reshape(3, width)
    parts = layout.split(rows)
    assert np.array_equal(parts["x"], rows[:, :g]) and np.array_equal(parts["y"], rows[:, g : 2 * g])
    assert set(parts) == {"x", "y", *(kernels.RELEASE_NAMES if release else ())}
    for i, name in enumerate(kernels.RELEASE_NAMES if release else ()):
        assert np.array_equal(parts[name], rows[:, 2 * g + i])
    mean, std = rows[0], rows[1]
    m = layout.moments(
        mean,
        std,
        se_mean=rows[2],
        se_std=-rows[2],
        method="mc",
        mode="release" if release else "spring",
        t=np.arange(g),
        n=3,
        n_failed=0,
        elapsed_s=0.0,
    )
    assert np.array_equal(m.mean_x, mean[:g]) and np.array_equal(m.std_y, std[g : 2 * g])
    assert np.array_equal(m.se["std_x"], -rows[2, :g])
    if release:
        name = kernels.RELEASE_NAMES[-1]
        assert m.release[name] == (mean[width - 1], std[width - 1])
        assert m.se["release"][name] == (rows[2, width - 1], -rows[2, width - 1])
    else:
        assert m.release is None and "release" not in m.se


# --- the Study ------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def study():
    return pv.Study({"eps": 0.05, "vartheta0": 0.04}, vartheta0=V0, mode="release", dt=1e-2)


KEYWORDS = dict(vartheta0=V0, mode="release", dt=1e-2)


def test_a_study_is_frozen_and_its_arrays_read_only(study):
    with pytest.raises(dataclasses.FrozenInstanceError):
        study.mode = "spring"
    for a in (study.p0, study.t, study.std):
        assert not a.flags.writeable
    assert stochastic.Study is pv.Study  # one concept: the drivers' problem is the Study


def test_a_study_survives_pickling_frozen(study):
    copy = pickle.loads(pickle.dumps(study))  # as sent to another process
    assert copy.to_dict() == study.to_dict()
    assert np.array_equal(copy.p0, study.p0) and np.array_equal(copy.t, study.t)
    assert not copy.t.flags.writeable and not copy.p0.flags.writeable and not copy.std.flags.writeable


def test_a_study_holds_its_marginals_as_normals(study):
    assert set(study.marginals) == set(study.random) == {"eps", "vartheta0"}
    for name, marginal in study.marginals.items():
        j = SPACE.index(name)
        assert marginal.mean == study.p0[j] and marginal.cv == study.sigma[name] and marginal.kind == "normal"
        assert marginal.std == pytest.approx(study.std[j], rel=1e-15)
        assert marginal.central_moments() == pytest.approx((study.std[j] ** 2, 0, 3 * study.std[j] ** 4))
    assert study.correlation is None
    d = json.loads(json.dumps(study.to_dict()))
    assert d["marginals"]["eps"]["kind"] == "normal" and d["t"] == study.t.tolist() and d["mode"] == "release"


@pytest.mark.parametrize(
    "driver, extra",
    [(pv.perturbation, {"order": 2}), (pv.collocation, {"q": 3}), (pv.monte_carlo, {"n": 130, "seed": 4})],
)
def test_a_study_gives_the_moments_of_its_keywords(study, driver, extra):
    by_keywords = driver({"eps": 0.05, "vartheta0": 0.04}, **extra, **KEYWORDS)
    by_study = driver(study, **extra)
    assert by_study.problem == by_keywords.problem == study.describe()
    for field in ("mean_x", "std_x", "mean_y", "std_y"):
        assert np.array_equal(getattr(by_study, field), getattr(by_keywords, field)), field
    assert by_study.release == by_keywords.release


@pytest.mark.parametrize("driver", [pv.monte_carlo, pv.perturbation, pv.collocation])
@pytest.mark.parametrize(
    "keyword, value",
    [
        ("eps", 0.1),
        ("theta0", 0.5),
        ("vartheta0", None),
        ("random", ("eps",)),
        ("t", [0.0, 1.0]),
        ("mode", "spring"),
        ("dt", 1e-3),
    ],
)
def test_a_study_with_a_study_keyword_raises_naming_it(study, driver, keyword, value):
    with pytest.raises(ValueError, match=rf"^`{keyword}` cannot be given together with a Study"):
        driver(study, **{keyword: value})


def test_a_study_is_validated_once_with_the_drivers_messages():
    with pytest.raises(ValueError, match=r"`sigma` must be in \[0, 0.5\), got 0.7"):
        pv.Study(0.7, vartheta0=V0)
    with pytest.raises(ValueError, match=r"`eps` must be in \[0.001, 1\), got 1.5"):
        pv.Study(eps=1.5, vartheta0=V0)
    with pytest.raises(ValueError, match=r"`mode` must be one of 'release', 'spring', got 'x'"):
        pv.Study(mode="x")
    with pytest.raises(ValueError, match=r"`random` must be one of"):
        pv.Study(random=("mass",), vartheta0=V0)


def test_the_domain_warning_points_at_the_callers_line():
    for make in (
        lambda: pv.Study(0.3, theta0=1.2, vartheta0=V0, dt=1e-2),
        lambda: pv.perturbation(0.3, theta0=1.2, vartheta0=V0, dt=1e-2),
    ):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            make()
        hits = [w for w in caught if "outside its domain" in str(w.message)]
        assert hits and all(Path(w.filename).resolve() == Path(__file__).resolve() for w in hits)


# --- no hard-coded parameter layout outside parameters.py and kernels.py --------------------------
#: the layout written out by hand: a parameter count, positional slots of a parameter vector
_LAYOUT = [
    re.compile(r"\bN_PARAM\s*=\s*\d"),
    re.compile(r"\b(p|p0|params|param|nominal|prob\.p0|rel\.p)\[(\s*[:\w]+\s*,)?\s*\d\s*\]"),
]
#: per-parameter choices that are not the layout (README "Adding a parameter", step 4)
_ALLOWED = {("takeoff.py", "UNKNOWNS"), ("takeoff.py", "SEARCH_RANGE")}


def _jitted_lines(tree: ast.AST) -> set[int]:
    """Lines of functions compiled by Numba (decorated with numba.njit), where positional slots belong."""
    lines = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef) and any("njit" in ast.unparse(d) for d in node.decorator_list):
            lines.update(range(node.lineno, node.end_lineno + 1))
    return lines


def layout_leaks(source: str, filename: str, names=tuple(SPACE.names)) -> list[str]:
    """Python-side lines of ``source`` that hard-code the parameter count, slots or the name list."""
    tree = ast.parse(source)
    jitted = _jitted_lines(tree)
    found = []
    for no, line in enumerate(source.splitlines(), 1):
        code = line.split("#")[0]
        if no not in jitted and any(p.search(code) for p in _LAYOUT):
            found.append(f"{filename}:{no}: {line.strip()}")
    for node in ast.walk(tree):  # a literal holding every parameter name
        if isinstance(node, (ast.Tuple, ast.List, ast.Set, ast.Dict)):
            items = node.keys if isinstance(node, ast.Dict) else node.elts
            strings = {k.value for k in items if isinstance(k, ast.Constant) and isinstance(k.value, str)}
            if not isinstance(getattr(node, "ctx", None), ast.Store):  # p = np.array([eps, vartheta0, theta0])
                strings |= {k.id for k in items if isinstance(k, ast.Name)}
            if set(names) <= strings and node.lineno not in jitted:
                owner = _assigned_name(tree, node)
                if (filename, owner) not in _ALLOWED:
                    found.append(f"{filename}:{node.lineno}: the parameter names listed by hand ({owner})")
    return found


def _assigned_name(tree: ast.AST, target: ast.AST) -> str | None:
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign) and node.value is target and isinstance(node.targets[0], ast.Name):
            return node.targets[0].id
    return None


def test_no_python_module_hard_codes_the_parameter_layout():
    leaks = []
    for path in sorted(PACKAGE.rglob("*.py")):  # every layer's subpackage
        if path.name not in ("parameters.py", "kernels.py"):
            leaks += layout_leaks(path.read_text(), path.name)
    assert not leaks, "ask polevault.model.parameters.SPACE by name instead:\n" + "\n".join(leaks)


def test_the_layout_check_finds_the_patterns_it_forbids():
    bad = (
        "N_PARAM = 3\n"
        "def f(params, p):\n"
        "    a = params[:, 0] > 0\n"
        "    b = p[2]\n"
        "    c = params[i, 1]\n"
        "    d = ('eps', 'vartheta0', 'theta0')\n"
        "    e = [eps, vartheta0, theta0]\n"
    )
    assert len(layout_leaks(bad, "x.py", names=("eps", "vartheta0", "theta0"))) == 6
    jitted = "import numba\n@numba.njit(cache=True)\ndef f(params):\n    return params[0, 0]\n"
    assert layout_leaks(jitted, "x.py") == []


def test_a_studys_read_only_arrays_compile_no_second_specialisation(study):
    """The drivers hand jitted code writable copies: a read-only array argument would compile (and cache)
    a second specialisation of every kernel it reaches."""
    import numba

    from polevault.model import rk4
    from polevault.uncertainty import perturbation as perturb

    dispatchers = [
        getattr(kernels, n) for n in dir(kernels) if isinstance(getattr(kernels, n), numba.core.registry.CPUDispatcher)
    ]
    dispatchers += [*integrate.RUNS, *rk4.LOCATES, *perturb._GRID_OUTPUTS.values(), samples.integrate_blocks]
    before = {(d, sig) for d in dispatchers for sig in d.signatures}  # other tests may have compiled some
    pv.perturbation(study, order=1)
    pv.collocation(study, q=2)
    quadrature.node_values(study, study.p0[None, :])
    read_only = [
        f"{d.__name__}{sig}"
        for d in dispatchers
        for sig in d.signatures
        if (d, sig) not in before and any(isinstance(a, numba.types.Array) and not a.mutable for a in sig)
    ]
    assert not read_only


# --- the study keywords, defined once -------------------------------------------------------------
ALL_KEYWORDS = tuple(study_keywords.KEYWORDS)
#: the study keywords each driver takes (the others it does not take, or has its own of that name)
TAKEN = {
    "Study": ALL_KEYWORDS,
    "monte_carlo": ALL_KEYWORDS,
    "perturbation": ALL_KEYWORDS,
    "collocation": ALL_KEYWORDS,
    "sobol": ALL_KEYWORDS,
    "release_samples": tuple(k for k in ALL_KEYWORDS if k not in ("vaulter", "t", "mode")),
    "clearance_probability": tuple(k for k in ALL_KEYWORDS if k not in ("t", "mode")),
    "optimize_takeoff": tuple(k for k in ALL_KEYWORDS if k not in ("t", "mode", "vaulter")),
    "sweep": tuple(k for k in ALL_KEYWORDS if k not in ("mode", "vaulter")),
}


def _driver(name: str):
    return getattr(pv, name)


@pytest.mark.parametrize("name", TAKEN)
def test_every_driver_shows_each_study_keyword_with_its_type_default_and_entry(name):
    driver = _driver(name)
    params = inspect.signature(driver).parameters
    doc = inspect.getdoc(driver)
    section = re.split(r"\n\n\w[\w ]*\n---+\n", doc.split("\nParameters\n----------\n", 1)[1])[0]
    for key in TAKEN[name]:
        spec = study_keywords.KEYWORDS[key]
        shown = "release" if (name, key) == ("sobol", "mode") else study_keywords.plain(spec.default)
        assert params[key].annotation == spec.annotation, (name, key)
        assert repr(params[key].default) == repr(shown), (name, key)
        assert study_keywords.is_default(params[key].default), (name, key)  # told apart from the value given
        entry = study_keywords.KEYWORDS[key].entry(shown)
        assert len(re.findall(rf"^{key} : ", section, re.M)) == 1 and entry in section, (name, key)


@pytest.mark.parametrize("name", TAKEN)
def test_a_keyword_a_driver_does_not_take_is_pythons_type_error(name):
    driver = _driver(name)
    qualname = "Study.__init__" if name == "Study" else name
    first = {"clearance_probability": (1.0,), "sweep": ({"eps": [0.1]},)}.get(name, ())
    for bad in (
        "sed",
        *(k for k in ALL_KEYWORDS if k not in TAKEN[name] and k not in inspect.signature(driver).parameters),
    ):
        with pytest.raises(TypeError, match=rf"^{re.escape(qualname)}\(\) got an unexpected keyword argument '{bad}'$"):
            driver(*first, **{bad: 1})


def test_the_study_keywords_are_written_out_only_where_they_are_defined():
    """No driver of the uncertainty or design layers spells out the study keywords again: in a signature or
    in a call (the old 11-line ``study_of(...)``), beyond three of them (a Study's own nominal keywords)."""
    names = set(ALL_KEYWORDS)
    found = []
    for folder in ("uncertainty", "design"):
        for path in sorted((PACKAGE / folder).glob("*.py")):
            if path.name in ("study.py", "study_keywords.py"):
                continue
            source = path.read_text()
            assert "as stochastic" not in source, f"{path.name}: the study module goes by one name"
            for node in ast.walk(ast.parse(source)):
                if isinstance(node, ast.Call):
                    spelled = {k.arg for k in node.keywords} & names
                elif isinstance(node, ast.FunctionDef):
                    spelled = {a.arg for a in (*node.args.args, *node.args.kwonlyargs)} & names
                else:
                    continue
                if len(spelled) > 3:
                    found.append(f"{path.name}:{node.lineno}: {sorted(spelled)}")
    assert not found, "take them through study_keywords.takes_study / received:\n" + "\n".join(found)


def test_takes_study_refuses_a_driver_that_would_drift():
    with pytest.raises(TypeError, match=r"must end in \*\*study"):
        study_keywords.takes_study()(lambda sigma=study_keywords.SIGMA: None)
    with pytest.raises(TypeError, match=r"`sigma` must default to the study keyword's 0.05"):
        study_keywords.takes_study()(lambda sigma=0.05, **study: None)  # a plain 0.05: a given value
    with pytest.raises(TypeError, match=r"not study keywords: \['sgima'\]"):
        study_keywords.takes_study(without=("sgima",))


def test_received_fills_the_marked_defaults_and_keeps_what_was_given():
    @study_keywords.takes_study(mode="release")
    def driver(sigma=study_keywords.SIGMA, *, n: int = 1, **study):
        """A driver.

        Parameters
        ----------
        n : int
            Its own.

        Returns
        -------
        None
        """
        return study_keywords.received(driver, study)

    got = driver(eps=0.2, uncertain=None)
    assert list(got) == [k for k in ALL_KEYWORDS if k != "sigma"]
    assert got["eps"] == 0.2 and not study_keywords.is_default(got["eps"])
    assert got["uncertain"] is None and not study_keywords.is_default(got["uncertain"])  # None given
    assert got["mode"] == "release" and study_keywords.is_default(got["mode"])
    assert study_keywords.is_default(got["dt"]) and got["dt"] == 1e-3
    doc = driver.__doc__
    assert doc.index("n : int") < doc.index("sigma : ") < doc.index("dt : ") < doc.index("Returns\n-------")
    assert "mode : str, default 'release'" in doc


# --- the study keywords for type checkers ------------------------------------------------------------
def _typed(annotation: object) -> str:
    """An annotation as written (the modules postpone theirs: strings, or ForwardRefs inside a TypedDict)."""
    return annotation.__forward_arg__ if isinstance(annotation, typing.ForwardRef) else str(annotation)


def test_the_typed_study_keywords_are_the_specs_names_and_annotations():
    typed = stochastic.StudyKeywords
    assert set(typed.__annotations__) == set(ALL_KEYWORDS)
    assert not typed.__required_keys__  # every keyword may be left out
    for name, spec in study_keywords.KEYWORDS.items():
        assert _typed(typed.__annotations__[name]) == spec.annotation, name


@pytest.mark.parametrize("name", TAKEN)
def test_each_drivers_typed_study_is_the_keywords_its_study_receives(name):
    """``**study: Unpack[...]`` names the TypedDict of exactly the study keywords the driver takes in its
    ``**study`` (those its ``def`` lists itself, ``sigma`` first, are not in it)."""
    driver = _driver(name)
    func = driver.__init__ if name == "Study" else driver
    match = re.fullmatch(r"Unpack\[(\w+)\]", func.__annotations__["study"])
    assert match, func.__annotations__["study"]
    typed = vars(sys.modules[func.__module__])[match[1]]
    assert set(typed.__annotations__) == set(func.study_keywords), name
    for key, annotation in typed.__annotations__.items():
        assert _typed(annotation) == study_keywords.KEYWORDS[key].annotation, (name, key)


@pytest.mark.parametrize("name", TAKEN)
def test_every_drivers_own_signature_is_annotated(name):
    """Every parameter of a driver's ``def`` (its ``**study`` included) and its return have an annotation: what
    a type checker and the next reader see of it."""
    driver = _driver(name)
    func = driver.__init__ if name == "Study" else driver
    code = func.__code__
    names = code.co_varnames[: code.co_argcount + code.co_kwonlyargcount + bool(code.co_flags & inspect.CO_VARKEYWORDS)]
    missing = [n for n in (*names, "return") if n != "self" and n not in func.__annotations__]
    assert not missing, (name, missing)


def test_the_packages_exports_are_what_type_checkers_see():
    """The lazy exports (``_EXPORTS``, loaded on first use) are imported under ``TYPE_CHECKING`` from the same
    modules, so that a type checker sees each public name as it is."""
    tree = ast.parse((PACKAGE / "__init__.py").read_text())
    block = next(n for n in tree.body if isinstance(n, ast.If) and ast.unparse(n.test) == "TYPE_CHECKING")
    seen = {(a.name, node.module) for node in block.body if isinstance(node, ast.ImportFrom) for a in node.names}
    public = {
        (name, where.rpartition(".")[0] or None) if name in pv._MODULES else (name, where)
        for name, where in [*pv._EXPORTS.items(), *pv._MODULES.items()]
    }
    assert seen == public


@pytest.mark.slow
def test_mypy_flags_a_misspelled_study_keyword(tmp_path):
    """A study keyword misspelled in a call is a type error (``**study: Unpack[...]``), one spelled right is
    not."""
    (tmp_path / "right.py").write_text("import polevault as pv\n\npv.monte_carlo(0.05, eps=0.1, mode='release')\n")
    (tmp_path / "wrong.py").write_text("import polevault as pv\n\npv.monte_carlo(0.05, sigmaa=1)\n")
    root = PACKAGE.parent
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"} | {"MYPYPATH": str(root)}
    for name, fails in (("right.py", False), ("wrong.py", True)):
        done = subprocess.run(
            # the package's modules are followed for their types, their own errors are the typecheck's
            [sys.executable, "-m", "mypy", "--follow-imports=silent", "--no-error-summary", str(tmp_path / name)],
            cwd=root,
            env=env,
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert (done.returncode != 0) == fails, done.stdout + done.stderr
        if fails:
            assert re.search(r'wrong\.py:3: error: Unexpected keyword argument "sigmaa"', done.stdout), done.stdout
