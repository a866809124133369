"""Print kernel specifications as Numba source text (pure: no file is touched here).

A :class:`Kernel` names its arguments and the symbol held in every slot of each array argument,
optional staged local definitions (a stage may use the locals of earlier stages), and the output
expressions written to ``out``.  :func:`emit_kernel` applies common-subexpression elimination per
stage and prints a ``@numba.njit(cache=True)`` function obeying the kernel contract of docs/kernels.md:
scalars and 1-D float64 arrays in, results into the caller-owned ``out``, ``None`` returned, no
allocation, no exceptions.  :func:`emit_module` joins kernels under the provenance header.
"""

from __future__ import annotations

import hashlib
import re
from collections.abc import Sequence
from dataclasses import dataclass, field

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

GENERATOR = "derive (polevault symbolic stage)"


@dataclass(frozen=True)
class Arg:
    """A kernel argument: an array whose slots hold ``symbols``, or a scalar (one symbol)."""

    name: str
    symbols: tuple[sp.Symbol, ...]
    scalar: bool = False
    doc: str = ""


@dataclass(frozen=True)
class Kernel:
    name: str
    args: tuple[Arg, ...]
    outputs: tuple[sp.Expr, ...]
    out_names: tuple[str, ...]
    summary: str
    stages: tuple[tuple[tuple[sp.Symbol, sp.Expr], ...], ...] = field(default_factory=tuple)

    def fingerprint(self) -> str:
        """Canonical text of everything the emitted code depends on (for the input hash)."""
        parts = [self.name, self.summary]
        for a in self.args:
            parts.append(f"{a.name}:{a.scalar}:{[sp.srepr(s) for s in a.symbols]}")
        for stage in self.stages:
            parts.extend(f"{sp.srepr(s)}={sp.srepr(e)}" for s, e in stage)
        parts.extend(sp.srepr(e) for e in self.outputs)
        parts.extend(self.out_names)
        return "\n".join(parts)


class KernelPrinter(PythonCodePrinter):
    """Python printer tuned for Numba: small integer powers as products, floats for rationals."""

    def __init__(self, names: dict[sp.Symbol, str]):
        super().__init__({"fully_qualified_modules": True, "strict": True})
        self._names = names

    def _print_Symbol(self, expr):
        try:
            return self._names[expr]
        except KeyError as err:
            raise KeyError(f"symbol {expr} has no variable in this kernel") from err

    def _print_Rational(self, expr):
        return repr(float(expr.p) / float(expr.q))

    def _print_Half(self, expr):
        return "0.5"

    def _print_Integer(self, expr):
        return f"{int(expr)}.0"

    def _print_Pow(self, expr, rational=False):
        base, exp = expr.base, expr.exp
        b = self.parenthesize(base, 60)
        if exp.is_Integer and exp == 1:
            return b
        if exp.is_Integer and 2 <= exp <= 4:
            # parenthesised: the Mul printer may put this power in a denominator ("a/(x*x)")
            return "(" + "*".join([b] * int(exp)) + ")"
        if exp.is_Integer and -4 <= exp <= -1:
            return "1.0/(" + "*".join([b] * int(-exp)) + ")"
        if exp == sp.Rational(1, 2):
            return f"math.sqrt({self._print(base)})"
        if exp == -sp.Rational(1, 2):
            return f"1.0/math.sqrt({self._print(base)})"
        if exp.is_Rational and exp.q == 2:
            return f"math.sqrt({self._print(base)})**{int(exp.p)}"
        return f"{b}**{self.parenthesize(exp, 60)}"


def _cse_stage(exprs: Sequence[sp.Expr], counter) -> tuple[list, list]:
    return sp.cse(list(exprs), symbols=counter, optimizations="basic", order="canonical")


def _argument_lines(kernel: Kernel, names: dict) -> list[str]:
    """Unpack every array slot into a local named after its symbol; scalars keep their name."""
    lines = []
    for a in kernel.args:
        if a.scalar:
            names[a.symbols[0]] = a.name
            continue
        for slot, sym in enumerate(a.symbols):
            names[sym] = _var(sym)
            lines.append(f"{_var(sym)} = {a.name}[{slot}]")
    return lines


def _var(sym: sp.Symbol) -> str:
    text = str(sym)
    return "".join(c if c.isalnum() else "_" for c in text)


def emit_kernel(kernel: Kernel) -> str:
    """Source text of one kernel (deterministic for a given SymPy version)."""
    names: dict[sp.Symbol, str] = {}
    arg_lines = _argument_lines(kernel, names)
    body: list[str] = []
    counter = sp.numbered_symbols("c")
    stage_exprs = [list(stage) for stage in kernel.stages]
    for stage in stage_exprs:
        reps, reduced = _cse_stage([e for _, e in stage], counter)
        for s, e in reps:
            names[s] = str(s)
        printer = KernelPrinter(names)  # shares ``names``: later entries are seen by this printer too
        body += [f"{s} = {printer.doprint(e)}" for s, e in reps]
        for (sym, _), e in zip(stage, reduced):
            names[sym] = _var(sym)
            body.append(f"{_var(sym)} = {printer.doprint(e)}")
    reps, reduced = _cse_stage(kernel.outputs, counter)
    for s, _ in reps:
        names[s] = str(s)
    printer = KernelPrinter(names)
    body += [f"{s} = {printer.doprint(e)}" for s, e in reps]
    body += [f"out[{i}] = {printer.doprint(e)}" for i, e in enumerate(reduced)]
    # unpack only the slots the kernel reads (keeps the text small and honest)
    unpack = [line for line in arg_lines if any(_uses(other, line.split(" = ")[0]) for other in body)]
    signature = ", ".join([*(a.name for a in kernel.args), "out"])
    lines = ["@numba.njit(cache=True, nogil=True)", f"def {kernel.name}({signature}):", _docstring(kernel)]
    lines += [f"    {line}" for line in unpack + body]
    return "\n".join(lines) + "\n"


def _uses(line: str, var: str) -> bool:
    rhs = line.split(" = ", 1)[1] if " = " in line else line
    return re.search(rf"(?<![\w.]){re.escape(var)}(?!\w)", rhs) is not None


def _docstring(kernel: Kernel) -> str:
    lines = ['    """' + kernel.summary, ""]
    lines.append("    Parameters")
    lines.append("    ----------")
    for a in kernel.args:
        if a.scalar:
            lines.append(f"    {a.name} : float")
            lines.append(f"        {a.doc or a.symbols[0]}")
        else:
            lines.append(f"    {a.name} : float64 array, shape ({len(a.symbols)},)")
            slots = ", ".join(f"{i}: {s}" for i, s in enumerate(a.symbols))
            lines.append(f"        slots {slots}")
    lines.append(f"    out : float64 array, shape ({len(kernel.outputs)},), written")
    slots = ", ".join(f"{i}: {n}" for i, n in enumerate(kernel.out_names))
    lines.append(f"        slots {slots}")
    lines.append('    """')
    return "\n".join(lines)


def input_hash(kernels: Sequence[Kernel], extra: str = "") -> str:
    """SHA-256 over the kernels' canonical text, the SymPy version and ``extra`` metadata."""
    h = hashlib.sha256()
    h.update(f"sympy {sp.__version__}\n".encode())
    h.update(extra.encode())
    for k in kernels:
        h.update(k.fingerprint().encode())
        h.update(b"\0")
    return h.hexdigest()


def header(module_doc: str, digest: str) -> str:
    return (
        "# GENERATED FILE - DO NOT EDIT.\n"
        f"# Generator: {GENERATOR}; regenerate with `make regenerate-equations` (python -m derive).\n"
        f"# SymPy version: {sp.__version__}\n"
        f"# Input hash: {digest}\n"
        f'"""{module_doc}"""\n'
    )


def emit_module(module_doc: str, kernels: Sequence[Kernel], metadata: dict[str, object]) -> str:
    """Whole module text: header, imports, metadata constants, kernels."""
    meta_text = "".join(f"{name} = {value!r}\n" for name, value in metadata.items())
    digest = input_hash(kernels, meta_text)
    parts = [header(module_doc, digest), "import math\n\nimport numba\n\n", f"INPUT_HASH = {digest!r}\n", meta_text]
    parts.append("KERNELS = " + repr(tuple(k.name for k in kernels)) + "\n")
    for k in kernels:
        parts.append("\n\n" + (emit_kernel(k) if isinstance(k, Kernel) else emit_step(k)))
    return "".join(parts)


@dataclass(frozen=True)
class Step:
    """A fused explicit Runge-Kutta step of ``rhs`` printed as one kernel.

    Scalar form ``name(h, z, p, out)``: ``out`` may alias ``z`` (every read precedes every write).
    Block form (``block=True``) ``name(h, eps, *state_arrays)``: one sample per index ``i`` of the
    1-D arrays (structure of arrays), updated in place; ``eps`` is per sample and the RHS may depend
    on no other parameter.  Stage values live in locals, so nothing is allocated or stored between
    stages and the block loop has no calls (the compiler can vectorise it across samples).
    ``fma=True`` lets the compiler fuse a product and a sum into one fused multiply-add (numba's
    fastmath flag 'contract', and no other): each fused operation rounds once instead of twice.
    In the scalar form, sin and cos of an angle state come from the math library once per step (at
    stage 0) and at the later stages from the addition theorem with the stage increment d (short
    Taylor series of sin d and cos d - 1 while |d| < SHIFT_MAX, the library beyond).
    """

    name: str
    state: tuple[sp.Symbol, ...]
    params: tuple[sp.Symbol, ...]
    rhs: tuple[sp.Expr, ...]
    a: tuple[tuple, ...]
    b: tuple
    summary: str
    block: bool = False
    state_names: tuple[str, ...] = ()
    fma: bool = False

    def fingerprint(self) -> str:
        parts = [self.name, str(self.block), str(self.fma), self.summary, repr(self.state_names)]
        parts += [sp.srepr(s) for s in (*self.state, *self.params)]
        parts += [sp.srepr(e) for e in self.rhs]
        parts += [repr(self.a), repr(self.b)]
        return "\n".join(parts)


def _float(c) -> str:
    return repr(float(c))


#: below this stage increment |d| of an angle, sin and cos of (angle + d) come from the addition
#: theorem with the truncated Taylor series of sin d, cos d - 1 (first omitted terms d^9/9! and
#: d^10/10!: below 1e-19 at |d| = 1/32); above it, from the math library
SHIFT_MAX = 0.03125


def _angle_slots(step: Step) -> list[int]:
    """State slots whose symbol enters sin and cos only as their whole argument (sin(theta), never
    sin(2 theta)) in the step's RHS: their stage values can be shifted by the addition theorem."""
    slots = []
    for i, sym in enumerate(step.state):
        calls = {f for e in step.rhs for f in e.atoms(sp.sin, sp.cos) if sym in f.free_symbols}
        if calls and all(f.args[0] == sym for f in calls):
            slots.append(i)
    return slots


def _shifted_trig(d: str, z: str, sin0: str, cos0: str, sin_out: str, cos_out: str) -> list[str]:
    """Lines setting sin_out, cos_out = sin, cos of (angle0 + d), given sin0, cos0 of angle0."""
    c3, c5, c7 = (_float(sp.Rational(sign, sp.factorial(k))) for sign, k in ((-1, 3), (1, 5), (-1, 7)))
    c2, c4, c6, c8 = (_float(sp.Rational(sign, sp.factorial(k))) for sign, k in ((-1, 2), (1, 4), (-1, 6), (1, 8)))
    return [
        f"if abs({d}) < {_float(SHIFT_MAX)}:",
        f"    dd = {d}*{d}",
        f"    sd = {d} + {d}*dd*({c3} + dd*({c5} + dd*({c7})))",
        f"    cm = dd*({c2} + dd*({c4} + dd*({c6} + dd*({c8}))))",
        f"    {sin_out} = {sin0} + ({sin0}*cm + {cos0}*sd)",
        f"    {cos_out} = {cos0} + ({cos0}*cm - {sin0}*sd)",
        "else:",
        f"    {sin_out} = math.sin({z})",
        f"    {cos_out} = math.cos({z})",
    ]


def emit_step(step: Step) -> str:
    """Source text of a fused RK4 (or any explicit tableau) step kernel."""
    n = len(step.state)
    names: dict[sp.Symbol, str] = {}
    lines: list[str] = []
    counter = sp.numbered_symbols("c")
    stage0 = [f"z0_{i}" for i in range(n)]
    ind = "        " if step.block else "    "
    if step.block:
        if set().union(*(e.free_symbols for e in step.rhs)) & (set(step.params) - {step.params[0]}):
            raise ValueError(f"block step {step.name}: the RHS may depend on the first parameter only")
        names[step.params[0]] = "eps_i"
        lines.append("eps_i = eps[i]")
        for i in range(n):
            lines.append(f"z0_{i} = {step.state_names[i]}[i]")
    else:
        for sym in step.params:
            names[sym] = _var(sym)
        for i in range(n):
            lines.append(f"z0_{i} = z[{i}]")
    # trigonometric functions of a state (an angle): sin and cos become per-stage variables, from the
    # math library at stage 0 and by the addition theorem from stage 0's values at the later stages
    rhs = list(step.rhs)
    angles = [] if step.block else _angle_slots(step)
    trig = {}
    for i in angles:
        sin_i, cos_i = sp.Symbol(f"_sin_of_slot_{i}"), sp.Symbol(f"_cos_of_slot_{i}")
        if {sin_i, cos_i} & set().union(*(e.free_symbols for e in rhs)):
            raise ValueError(f"step {step.name}: a symbol is named like the emitter's trig placeholders")
        rhs = [e.subs({sp.sin(step.state[i]): sin_i, sp.cos(step.state[i]): cos_i}) for e in rhs]
        trig[i] = (sin_i, cos_i)
    # one CSE of the RHS, printed once per stage with that stage's variable names
    reps, reduced = sp.cse(rhs, symbols=counter, optimizations="basic", order="canonical")
    # the tableau scaled by h, once per call: each stage term is then one multiply-add
    scaled: dict[float, str] = {}

    def h_times(c) -> str:
        c = float(c)
        if c == 1.0:
            return "h"
        if c not in scaled:
            scaled[c] = f"h{len(scaled)}"
        return scaled[c]

    for s in range(len(step.b)):
        if s == 0:
            zs = stage0
            for i in angles:
                lines += [f"sin0_{i} = math.sin(z0_{i})", f"cos0_{i} = math.cos(z0_{i})"]
        else:
            zs = [f"z{s}_{i}" for i in range(n)]
            for i in range(n):
                terms = " + ".join(f"{h_times(a)}*k{t}_{i}" for t, a in enumerate(step.a[s]) if a != 0)
                if i in angles:
                    lines.append(f"d{s}_{i} = {terms}")
                    lines.append(f"z{s}_{i} = z0_{i} + d{s}_{i}")
                    lines += _shifted_trig(
                        f"d{s}_{i}", f"z{s}_{i}", f"sin0_{i}", f"cos0_{i}", f"sin{s}_{i}", f"cos{s}_{i}"
                    )
                else:
                    lines.append(f"z{s}_{i} = z0_{i} + {terms}")
        local = dict(names)
        for i, sym in enumerate(step.state):
            local[sym] = zs[i]
        for i, (sin_i, cos_i) in trig.items():
            local[sin_i], local[cos_i] = f"sin{s}_{i}", f"cos{s}_{i}"
        for sym, _ in reps:
            local[sym] = f"{sym}_{s}"
        printer = KernelPrinter(local)
        lines += [f"{sym}_{s} = {printer.doprint(e)}" for sym, e in reps]
        lines += [f"k{s}_{i} = {printer.doprint(e)}" for i, e in enumerate(reduced)]
    for i in range(n):
        combo = "".join(f" + {h_times(bw)}*k{s}_{i}" for s, bw in enumerate(step.b) if bw != 0)
        target = f"{step.state_names[i]}[i]" if step.block else f"out[{i}]"
        lines.append(f"{target} = z0_{i}{combo}")
    prologue = [f"{name} = {_float(c)}*h" for c, name in scaled.items()]
    used_params = []
    if not step.block:
        body = "\n".join(lines)
        for j, sym in enumerate(step.params):
            if _uses(body, _var(sym)):
                used_params.append(f"{_var(sym)} = p[{j}]")
    slots = ", ".join(f"{i}: {sym}" for i, sym in enumerate(step.state))
    if step.block:
        sig = ", ".join(["h", "eps", *step.state_names])
        doc = (
            f'    """{step.summary}\n\n    Parameters\n    ----------\n    h : float\n        the step\n'
            f"    eps : float64 array, shape (n,)\n        eps of each sample\n"
            f"    {', '.join(step.state_names)} : float64 arrays, shape (n,)\n"
            f'        the state of each sample ({slots}), updated in place\n    """'
        )
        flags = ", fastmath={'contract'}" if step.fma else ""
        head = [
            f"@numba.njit(cache=True, nogil=True, error_model='numpy'{flags})",
            f"def {step.name}({sig}):",
            doc,
            *(f"    {line}" for line in prologue),
            f"    for i in range({step.state_names[0]}.shape[0]):",
        ]
    else:
        doc = (
            f'    """{step.summary}\n\n    Parameters\n    ----------\n    h : float\n        the step\n'
            f"    z : float64 array, shape ({n},)\n        slots {slots}\n"
            f"    p : float64 array, shape ({len(step.params)},)\n"
            f"        slots {', '.join(f'{j}: {sym}' for j, sym in enumerate(step.params))}\n"
            f'    out : float64 array, shape ({n},), written (may be z itself)\n        slots {slots}\n    """'
        )
        flags = ", fastmath={'contract'}" if step.fma else ""
        head = [f"@numba.njit(cache=True, nogil=True{flags})", f"def {step.name}(h, z, p, out):", doc]
    if not step.block:
        used_params += prologue
    return "\n".join(head + [ind + line for line in used_params + lines]) + "\n"
