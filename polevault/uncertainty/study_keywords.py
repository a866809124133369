"""The study keywords, defined once: the name, type, default and meaning of every keyword that describes
an uncertainty study (the spread, the nominal vault, the output grid, the step), and how a driver takes
them.

Every driver of a study (:class:`polevault.Study` itself, Monte Carlo, the perturbation method,
collocation, Sobol, the clearance probability, the optimiser, the sweep) takes these keywords.  Its
``def`` lists only its own parameters and ends in ``**study``; :func:`takes_study` gives it the
``__signature__`` and the docstring "Parameters" entries of the study keywords it takes, with their real
defaults, so that ``help()`` and ``inspect.signature`` list every keyword; in its body :func:`received`
checks the names it was given and fills in the defaults of the others.

A default is *marked* (:func:`default`, :data:`NONE`): equal to its value and shown as it, yet told
apart from the same value given, so that a keyword given beside a Study or a vaulter is refused even
when it equals the default.
"""

from __future__ import annotations

import inspect
import sys
import textwrap
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, TypeVar, overload

from ..model.parameters import SPACE, Parameter

#: the random parameters of the paper's study
RANDOM_DEFAULT = ("eps", "vartheta0")


class _Default:
    """A study keyword not given, told apart from every value (``study.check_fixed`` reads a sweep's fixed
    keywords with it); the drivers' signatures show their real defaults instead (:func:`default`)."""

    def __repr__(self) -> str:
        return "<not given>"


#: a study keyword not given (the "missing" of ``study.check_fixed``)
DEFAULT = _Default()


class _Marked:
    """A keyword's default marked as not given: equal to its value and shown as it (``help()`` and
    ``inspect.signature`` show the real default), yet told apart from the same value given
    (:func:`is_default`), so that a keyword given beside a Study or a vaulter is refused even when it
    equals the default."""

    __slots__ = ()

    def __repr__(self) -> str:
        return repr(self._plain())

    def _plain(self) -> object:
        return self.__class__.__mro__[2](self)  # the plain base: float, str or tuple


class _MarkedFloat(_Marked, float):
    __slots__ = ()


class _MarkedStr(_Marked, str):
    __slots__ = ()


class _MarkedTuple(_Marked, tuple):
    __slots__ = ()


class _MarkedNone:
    """None as a keyword's default (:data:`NONE`): shown as None, told apart from None given."""

    __slots__ = ()

    def __repr__(self) -> str:
        return "None"

    def __bool__(self) -> bool:
        return False

    def __reduce__(self) -> str:
        return "NONE"


#: None as the default of a study keyword (uncertain, correlation, vaulter, vartheta0, t)
NONE = _MarkedNone()


_Value = TypeVar("_Value", float, str, tuple[str, ...])


@overload
def default(value: None) -> _MarkedNone: ...
@overload
def default(value: _Value) -> _Value: ...
@overload
def default(value: float | str | tuple[str, ...] | None) -> object: ...
def default(value: object) -> object:
    """``value`` (a float, str, tuple or None) as the default of a keyword: see :class:`_Marked`."""
    if value is None:
        return NONE
    kind = {float: _MarkedFloat, str: _MarkedStr, tuple: _MarkedTuple}[type(value)]
    return kind(value)


def is_default(value: object) -> bool:
    """True for a keyword left at its default (:func:`default`, :data:`NONE` or :data:`DEFAULT`)."""
    return value is DEFAULT or value is NONE or isinstance(value, _Marked)


def left_out(value: object) -> bool:
    """A keyword not given: its default, or None."""
    return value is None or is_default(value)


def plain(value: Any) -> Any:
    """``value`` without its default mark (the plain float, str or tuple; None for :data:`NONE`)."""
    if value is NONE:
        return None
    return value._plain() if isinstance(value, _Marked) else value


#: the defaults that are not a model parameter's (those come from ``parameters.SPACE``)
SIGMA = default(0.05)
RANDOM = default(RANDOM_DEFAULT)
MODE = default("spring")
DT = default(1e-3)


@dataclass(frozen=True)
class StudyKeyword:
    """One study keyword as every driver's signature and docstring show it."""

    name: str
    annotation: str  # written as the drivers' own annotations are (postponed: a string)
    default: object  # marked (:func:`default`): what a driver uses when the keyword is left out
    doc: str  # what it means: the docstring entry, a sentence or two

    def entry(self, value: object) -> str:
        """The keyword's docstring entry (numpydoc) with the default ``value`` a driver shows."""
        body = textwrap.fill(self.doc, width=100, initial_indent="    ", subsequent_indent="    ")
        return f"{self.name} : {self.annotation}, default {_shown(plain(value))}\n{body}"


def _shown(value: object) -> str:
    return f"{value:.6g}" if isinstance(value, float) else repr(value)


def _nominal(p: Parameter) -> StudyKeyword:
    """The keyword of a model parameter's nominal value, from its entry in ``parameters.SPACE``."""
    solved = "  None: the ideal takeoff's value, solved for the others." if p.default is None else ""
    return StudyKeyword(
        p.name,
        "float" if p.default is not None else "float | None",
        default(p.default),
        f"Nominal {p.description}, in {p.nominal_shown}.{solved}  Left out with ``vaulter``, which gives it.",
    )


#: every study keyword, in the order the signatures list them
KEYWORDS: dict[str, StudyKeyword] = {
    k.name: k
    for k in (
        StudyKeyword(
            "sigma",
            "float | Mapping[str, float] | Study",
            SIGMA,
            "The spread: the relative standard deviation (std / mean) of every random parameter, in "
            "[0, 0.5), one float or name -> float (independent Gaussians).  A driver also takes a "
            ":class:`polevault.Study` here, which fixes every study keyword (giving one beside it raises "
            "``ValueError``).  In every method, a spread that puts more than ``study.P_OUTSIDE_MAX`` (5 %) of "
            "a parameter outside the model's domain (``study.SAMPLE_DOMAIN``) raises ``ValueError``, more "
            "than ``study.P_OUTSIDE_WARN`` (1e-6) warns (``RuntimeWarning``); sigma = 0 gives exactly the "
            "nominal vault with std exactly 0.",
        ),
        StudyKeyword(
            "uncertain",
            "Mapping[str, Distribution | str] | None",
            NONE,
            "Instead of ``sigma``: name -> distribution of each random parameter (``polevault.Normal(cv)``, "
            "``LogNormal(cv)``, ``Uniform(cv)`` or ``Uniform(low=, high=)``, ``TruncatedNormal(cv, low, "
            'high)``, or a text form such as ``"lognormal:0.1"``; mean = the nominal value); its names are '
            "the random parameters (docs/distributions.md).",
        ),
        StudyKeyword(
            "correlation",
            "ArrayLike | None",
            NONE,
            "Correlation matrix of the random parameters (in the order of ``parameters.SPACE`` of those "
            "that are random), a Gaussian copula; symmetric positive definite with a unit diagonal.  None: "
            "independent.",
        ),
        StudyKeyword(
            "vaulter",
            "Vaulter | None",
            NONE,
            "An athlete (:class:`polevault.Vaulter`; an unknown speed, plant angle or stiffness is solved "
            "first: the ideal takeoff) whose nominal parameters are the study's, as the command line's "
            "``--preset``/``--mass ...`` options give it; the nominal parameters must then be left out.  "
            "The result keeps it: its ``to_physical()`` converts for it (its numbers stay in the model's "
            "units, as every result's).",
        ),
        *(_nominal(SPACE[name]) for name in SPACE.names),
        StudyKeyword(
            "random",
            "str | Sequence[str]",
            RANDOM,
            f"The random parameters, of {', '.join(map(repr, SPACE.names))} (default those of the paper).  "
            "With ``uncertain`` its names are the random parameters: leave it out.",
        ),
        StudyKeyword(
            "t",
            "ArrayLike | None",
            NONE,
            "Output times (None: 101 points on [0, T], T the nominal tau_f in spring mode and the nominal "
            "apex time in release mode).",
        ),
        StudyKeyword(
            "mode",
            "str",
            MODE,
            '"spring" (the vault on the pole, to its release) or "release" (the flight after it, and the '
            "release outcomes tau_f, x_f, y_f, xdot_f, ydot_f, apex).",
        ),
        StudyKeyword(
            "dt",
            "float",
            DT,
            "Largest RK4 step; each output interval is split into equal steps.",
        ),
    )
}


_Driver = TypeVar("_Driver", bound=Callable[..., Any])


def takes_study(
    *, without: tuple[str, ...] = (), **defaults: float | str | tuple[str, ...]
) -> Callable[[_Driver], _Driver]:
    """Decorate a driver whose ``def`` ends in ``**study``: it takes every study keyword but those named in
    ``without`` (which may be its own parameters, of another meaning), with the defaults of
    :data:`KEYWORDS` but those given here (name -> its own default, marked: sobol's mode).

    A study keyword the ``def`` lists itself (``sigma``, positional first) keeps its place there and must
    default to the keyword's marked default; the others are added to the ``__signature__`` as
    keyword-only parameters after the driver's own.  Each gets its entry at the end of the docstring's
    "Parameters" section.  A class is decorated through its ``__init__`` (the docstring is the class's).
    """
    unknown = sorted((set(without) | set(defaults)) - set(KEYWORDS))
    if unknown:
        raise TypeError(f"not study keywords: {unknown} (the study keywords: {list(KEYWORDS)})")

    def sign(target: _Driver) -> _Driver:
        func: Any = target
        if isinstance(target, type):
            func = target.__init__  # type: ignore[misc]  # looked up on the class: its own function
        taken = {
            name: default(defaults[name]) if name in defaults else k.default
            for name, k in KEYWORDS.items()
            if name not in without
        }
        listed = set(inspect.signature(func).parameters)  # the def's own
        func.__signature__ = _signature(func, taken)
        #: the study keywords the driver receives in ``**study``, with their defaults (read by :func:`received`)
        func.study_keywords = {name: value for name, value in taken.items() if name not in listed}
        _SIGNED[func.__code__] = func  # found by its body's code: the name a body calls it by may be rebound
        if target.__doc__ is not None:  # None under python -OO
            target.__doc__ = with_parameters(target.__doc__, [KEYWORDS[n].entry(v) for n, v in taken.items()])
        return target

    return sign


def _signature(func: Callable[..., Any], taken: Mapping[str, object]) -> inspect.Signature:
    """``func``'s signature with its ``**study`` replaced by the keyword-only study keywords ``taken``."""
    sig = inspect.signature(func)
    *own, rest = sig.parameters.values()
    if rest.kind is not inspect.Parameter.VAR_KEYWORD:
        raise TypeError(f"{func.__qualname__} must end in **study to take the study keywords")
    params = []
    for p in own:
        if p.name in taken:
            if p.default is not taken[p.name]:
                raise TypeError(
                    f"{func.__qualname__}: `{p.name}` must default to the study keyword's {taken[p.name]!r}"
                )
            p = p.replace(annotation=KEYWORDS[p.name].annotation)
        params.append(p)
    names = {p.name for p in own}
    params += [
        inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=value, annotation=KEYWORDS[name].annotation)
        for name, value in taken.items()
        if name not in names
    ]
    return sig.replace(parameters=params)


#: the drivers signed by :func:`takes_study`, by the code of their bodies
_SIGNED: dict = {}


def received(driver: Callable[..., Any], given: Mapping[str, Any]) -> dict[str, Any]:
    """The study keywords ``driver`` (signed by :func:`takes_study`) received in its ``**study``: those
    ``given``, and every other it takes at its marked default, in the order of :data:`KEYWORDS`.  Called from
    a signed driver's body, the driver is the one that body belongs to, whatever its module's name for
    ``driver`` is bound to now (a wrapper, a test's stand-in)."""
    driver = _SIGNED.get(sys._getframe(1).f_code, driver)
    check_names(driver, given)
    return {name: given.get(name, value) for name, value in _taken(driver).items()}


def check_names(driver: Callable[..., Any], given: Mapping[str, object]) -> None:
    """The ``TypeError`` Python raises for an unexpected keyword, for a name in ``given`` (a driver's
    ``**study``) that is not one of the study keywords ``driver`` takes."""
    driver = _SIGNED.get(sys._getframe(1).f_code, driver)
    for name in given:
        if name not in _taken(driver):
            raise TypeError(f"{driver.__qualname__}() got an unexpected keyword argument {name!r}")


def _taken(driver: Callable[..., Any]) -> dict[str, object]:
    """The study keywords ``driver`` receives in its ``**study`` (set by :func:`takes_study`)."""
    taken: dict[str, object] = driver.study_keywords  # type: ignore[attr-defined]  # set by takes_study
    return taken


def with_parameters(doc: str, entries: list[str]) -> str:
    """``doc`` (cleaned of its indentation) with ``entries`` at the end of its "Parameters" section; one is
    opened before the first other section (or at the end) when it has none."""
    lines = inspect.cleandoc(doc).splitlines()
    headers = [i for i in range(len(lines) - 1) if _is_header(lines, i)]
    start = next((i for i in headers if lines[i] == "Parameters"), None)
    block = "\n".join(entries).splitlines()
    if start is None:
        at = headers[0] if headers else len(lines)
        block = ["", "Parameters", "----------", *block]
    else:
        at = next((i for i in headers if i > start), len(lines))
    before, after = _trimmed(lines[:at]), lines[at:]
    return "\n".join([*before, *block, *([""] + after if after else [])]) + "\n"


def _trimmed(lines: list[str]) -> list[str]:
    while lines and not lines[-1].strip():
        lines = lines[:-1]
    return lines


def _is_header(lines: list[str], i: int) -> bool:
    """A numpydoc section header: an unindented title underlined by dashes."""
    title, rule = lines[i], lines[i + 1]
    return bool(title.strip()) and not title[0].isspace() and len(rule) >= 3 and set(rule) == {"-"}
