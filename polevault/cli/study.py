"""The study keywords of the options: the nominal vault (``--eps --theta0 --vartheta0`` or a vaulter), the
spread (``--sigma --random``, or ``--dist`` with ``--correlation``), as the drivers take them."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from . import arguments
from .athlete import vaulter_of

if TYPE_CHECKING:
    from ..athlete.vaulter import Vaulter


def random_names(text: str | None) -> tuple[str, ...] | None:
    """``--random eps,vartheta0`` as names of the model's parameters (None when not given)."""
    if text is None:
        return None
    from ..model.parameters import SPACE

    names = tuple(name.strip() for name in text.split(","))
    for name in names:
        if name not in SPACE.names:
            raise ValueError(
                f"`--random` must name model parameters ({', '.join(SPACE.names)}), got {name!r} in {text!r}"
            )
    if len(set(names)) != len(names):
        raise ValueError(f"`--random` must not repeat a parameter, got {text!r}")
    return names


def distributions_of(entries: list[str] | None) -> dict | None:
    """``--dist NAME=FORM`` (repeatable) as ``uncertain``: name -> distribution (None without --dist)."""
    if not entries:
        return None
    from ..model.parameters import SPACE
    from ..uncertainty.distributions import parse

    out = {}
    for text in entries:
        name, eq, form = text.partition("=")
        name = name.strip()
        if not eq or not name or not form.strip():
            raise ValueError(f"`--dist` must be NAME=FORM such as eps=lognormal:0.1, got {text!r}")
        if name in out:
            raise ValueError(f"`--dist` names {name!r} twice, got {text!r}")
        if name not in SPACE.names:
            raise ValueError(
                f"`--dist` NAME must be a model parameter ({', '.join(SPACE.names)}), got {name!r} in {text!r}"
            )
        try:
            out[name] = parse(form)
        except ValueError as err:
            raise ValueError(f"`--dist` {text!r}: {err}") from None
    return out


def correlation_of(entries: list[str] | None, random: tuple[str, ...]):
    """``--correlation A,B=RHO`` (repeatable) as the correlation matrix over ``random`` (their order in the
    parameter space); pairs not given are uncorrelated.  The matrix itself is checked by the library."""
    if not entries:
        return None
    from ..model.parameters import SPACE

    names = sorted(random, key=SPACE.index)
    matrix = np.eye(len(names))
    seen: dict[frozenset, str] = {}
    for text in entries:
        a, b, rho = _pair(text, names)
        key = frozenset((a, b))
        if key in seen:
            raise ValueError(f"`--correlation` gives {a},{b} twice, got {seen[key]!r} and {text!r}")
        seen[key] = text
        i, j = names.index(a), names.index(b)
        matrix[i, j] = matrix[j, i] = rho
    return matrix


def _pair(text: str, names: list[str]) -> tuple[str, str, float]:
    """(A, B, RHO) of one ``--correlation A,B=RHO``, both names random and distinct."""
    rule = f"`--correlation` must be NAME,NAME=RHO such as eps,vartheta0=0.5, got {text!r}"
    pair, eq, value = text.partition("=")
    a, comma, b = (part.strip() for part in pair.partition(","))
    if not (eq and comma and a and b) or "," in b:
        raise ValueError(rule)
    for name in (a, b):
        if name not in names:
            raise ValueError(f"`--correlation` names {name!r}, which is not random (random: {', '.join(names)})")
    if a == b:
        raise ValueError(f"`--correlation` pairs {a!r} with itself (its correlation is 1), got {text!r}")
    try:
        return a, b, float(value)
    except ValueError:
        raise ValueError(rule) from None


def nominal_args(args) -> dict:
    """eps, theta0 and vartheta0 of the nondimensional options (eps and theta0 left out: the driver's
    default; vartheta0 None: the ideal takeoff)."""
    given = {"eps": args.eps, "theta0": None if args.theta0 is None else arguments.theta0_of(args.theta0)}
    return {**{name: value for name, value in given.items() if value is not None}, "vartheta0": args.vartheta0}


def nominal_and_vaulter(args) -> tuple[dict[str, Any], Vaulter | None]:
    """(eps, theta0, vartheta0 of the nominal vault, the Vaulter of the SI options or None): with a vaulter,
    its parameters (the unknown solved for the ideal takeoff), else :func:`nominal_args`."""
    vaulter = vaulter_of(args)
    if vaulter is None:
        return nominal_args(args), None
    from ..athlete.units import athlete_nominal  # the nominal vault of every driver's vaulter=

    return athlete_nominal(vaulter)[1], vaulter


def stochastic_args(args) -> tuple[dict[str, Any], Vaulter | None]:
    """(the study keywords of the shared stochastic options, the Vaulter of the SI options or None): the
    nominal vault (:func:`nominal_and_vaulter`), ``sigma`` (the library's default on ``random``) or
    ``uncertain`` (--dist, whose names are the random parameters), and ``correlation``."""
    nominal, vaulter = nominal_and_vaulter(args)
    return spread_of(args, dict(**nominal, mode=args.mode, dt=args.dt)), vaulter


def spread_of(args, out: dict) -> dict:
    """``out`` with the spread of the shared stochastic options."""
    uncertain = distributions_of(args.dist)
    given_random = random_names(args.random)
    if uncertain is not None:
        random = _uncertain_spread(args, out, uncertain, given_random)
    else:
        from ..uncertainty.study import RANDOM_DEFAULT, SIGMA, plain

        out["sigma"] = plain(SIGMA) if args.sigma is None else arguments.sigma(args.sigma)
        random = out["random"] = given_random or RANDOM_DEFAULT
    if args.correlation:
        from ..model.parameters import SPACE

        for name in random:  # an unknown name is the library's to report, with its message
            if name not in SPACE.names:
                return out
        out["correlation"] = correlation_of(args.correlation, random)
    return out


def _uncertain_spread(args, out: dict, uncertain: dict, given_random) -> tuple[str, ...]:
    """``out`` given the distributions of --dist (and --random, which must name the same parameters);
    returns the random parameters."""
    if args.sigma is not None:
        raise ValueError("give `--sigma` or `--dist`, not both (`--dist NAME=normal:CV` is a Gaussian)")
    out["uncertain"] = uncertain
    random = tuple(uncertain)
    if given_random is not None and set(given_random) != set(random):
        raise ValueError(
            f"`--random` must name the --dist parameters ({', '.join(random)}) or be left out (the names of "
            f"--dist are the random parameters), got {args.random!r}"
        )
    if given_random is not None:
        out["random"] = given_random  # the same names: the library keeps their order
    return random


def spread_args(args) -> dict:
    """The spread and nominal keywords of ``clearance`` and ``optimize`` (release mode is implied)."""
    return dict(
        sigma=arguments.sigma(args.sigma),
        **nominal_args(args),
        random=random_names(args.random),
        dt=args.dt,
    )


def spread_and_vaulter(args) -> tuple[dict[str, Any], Vaulter | None]:
    """(the keywords of :func:`spread_args`, the Vaulter of the SI options or None): with a vaulter, it
    replaces the nominal parameters (its quantities give them; heights and bounds are then in SI)."""
    spread = spread_args(args)
    vaulter = vaulter_of(args)
    if vaulter is not None:
        from ..model.parameters import SPACE

        spread = {k: v for k, v in spread.items() if k not in SPACE.names}
        spread["vaulter"] = vaulter
    return spread, vaulter
