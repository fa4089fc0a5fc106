"""Derivation exercises that take a formula: the student's sympy expression (or a string)
compared with the package's own symbolic derivation (:mod:`lynxlab.symbolic.motor`).

* :data:`FORMULAS` -- the exercises with a symbolic reference, each a :class:`Formula`
  (the expression derived from the motor's Laplace equations, the names a student may use);
* :func:`parse_formula` -- a string read with ``sympy.parse_expr`` after every name in it is
  checked against those names (no attribute access, no dunder, no other name: never
  ``eval`` of arbitrary text);
* :func:`judge_formula` -- right when ``simplify(answer - reference) == 0``; a formula that
  is equal only at some of the sampled points (e.g. at Table 2.2's data, where
  ``K_b = K_t``) is told "equal at some points only, not identically".
"""

from __future__ import annotations

import functools
import io
import keyword
import tokenize
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import sympy as sp

from ..checks import frozen_mapping
from ..motor import THESIS_MOTOR
from ..symbolic import motor as sm

__all__ = ["Formula", "FORMULAS", "NAMES", "parse_formula", "judge_formula", "is_formula_answer",
           "kcr_formula"]

#: The functions a formula may call (besides the exercise's symbols).
FUNCTIONS = frozen_mapping({"sqrt": sp.sqrt, "Abs": sp.Abs, "abs": sp.Abs, "exp": sp.exp,
                            "log": sp.log, "pi": sp.pi, "Max": sp.Max, "Min": sp.Min})
_MAX_LEN = 400


@dataclass(frozen=True)
class Formula:
    """The symbolic reference of one derivation exercise.

    Parameters
    ----------
    derive : callable
        ``derive() -> sympy.Expr``: the package's derivation, in the motor's symbols
        (:data:`lynxlab.symbolic.motor.MOTOR_SYMBOLS`).
    """

    derive: Callable

    def expression(self) -> sp.Expr:
        """The reference expression (derived once per session)."""
        return _derived(self.derive)

    @staticmethod
    def symbols() -> dict:
        """Name -> symbol a formula may use: every motor symbol, by its sympy name and by
        the name without ``_`` (``R_a`` and ``Ra``); :data:`NAMES` lists them."""
        out = {}
        for sym in sm.MOTOR_SYMBOLS.values():
            out[sym.name] = sym
            out.setdefault(sym.name.replace("_", ""), sym)
        return out


#: The symbols a formula may use, as the prompts list them.
NAMES = "R_a, L_a, J_m, B_m, K_t, K_b, gr"


@functools.lru_cache(maxsize=16)
def _derived(derive: Callable) -> sp.Expr:
    return sp.simplify(derive())


def _motor_values() -> dict:
    """Table 2.2's data by symbol (there ``K_b = K_t``, in SI units)."""
    m = THESIS_MOTOR
    return {sym: float(getattr(m, name)) for name, sym in sm.MOTOR_SYMBOLS.items()}


def _monic_s1() -> sp.Expr:
    """The s^1 coefficient of the monic denominator of Theta/V (eq. 2.28's)."""
    den = sp.Poly(sp.denom(sp.together(sm.position_tf())), sm.s)
    c = den.all_coeffs()
    return c[-2] / c[0]


def _no_load_speed() -> sp.Expr:
    """Omega/V at s = 0 (the final speed per volt, no load)."""
    return sm.speed_tf().subs(sm.s, 0)


def _compensator_gain() -> sp.Expr:
    """The static gain of the ideal load compensator: the voltage per unit load torque that
    cancels the load's effect on Theta (disturbance path / input path, at s = 0)."""
    return sp.cancel(sm.disturbance_tf() / sm.position_tf()).subs(sm.s, 0)


def kcr_formula() -> sp.Expr:
    """The ultimate gain of P control from the Routh-Hurwitz criterion on
    ``den(Theta/V) + Kp num(Theta/V)`` (a cubic: stable while ``a2 a1 > a3 a0``).

    Returns
    -------
    sympy.Expr
        ``Kcr`` in the motor's symbols.
    """
    kp = sp.Symbol("K_p", positive=True)
    num, den = sp.fraction(sp.together(sm.position_tf()))
    a3, a2, a1, a0 = sp.Poly(sp.expand(den + kp * num), sm.s).all_coeffs()
    return sp.solve(sp.Eq(a2 * a1, a3 * a0), kp)[0]


#: The exercises whose answer may be a formula (read-only).
FORMULAS = frozen_mapping({
    "ex-2-5-1": Formula(_monic_s1),
    "ex-2-5-2": Formula(_no_load_speed),
    "ex-3-2-1": Formula(kcr_formula),
    "ex-3-3-1": Formula(_compensator_gain),
})


def is_formula_answer(answer) -> bool:
    """Whether ``answer`` is a formula: a string, or a sympy expression with symbols (a
    sympy number is judged as a number).

    Parameters
    ----------
    answer : object
        The student's answer.
    """
    return isinstance(answer, str) or (isinstance(answer, sp.Basic)
                                       and bool(answer.free_symbols))


def parse_formula(text: str, names) -> sp.Expr:
    """Read ``text`` as a formula in ``names`` (and :data:`FUNCTIONS`), refusing anything
    else before sympy sees it.

    Parameters
    ----------
    text : str
        E.g. ``"K_t/(R_a*B_m + K_t*K_b)"``; ``^`` means a power.
    names : mapping
        Allowed name -> sympy symbol.

    Raises
    ------
    ValueError
        For text that is too long, not a formula, or uses a name, an attribute or a
        keyword that is not allowed.
    """
    if not isinstance(text, str):
        raise TypeError(f"text must be a str, got {type(text).__name__}")
    if len(text) > _MAX_LEN:
        raise ValueError(f"a formula of at most {_MAX_LEN} characters, got {len(text)}")
    allowed = dict(names) | dict(FUNCTIONS)
    try:
        tokens = list(tokenize.generate_tokens(io.StringIO(text).readline))
    except (tokenize.TokenError, IndentationError, SyntaxError) as exc:
        raise ValueError(f"not a formula: {exc}") from None
    for tok in tokens:
        if tok.type == tokenize.NAME:
            if keyword.iskeyword(tok.string) or tok.string not in allowed:
                raise ValueError(f"name {tok.string!r} is not allowed in a formula; use "
                                 f"{', '.join(sorted(names))} and {', '.join(FUNCTIONS)}")
        elif tok.type == tokenize.OP and tok.string not in "+-*/^()**,":
            raise ValueError(f"{tok.string!r} is not allowed in a formula (only + - * / ^ ** "
                             f"and parentheses)")
        elif tok.type in (tokenize.STRING, tokenize.ERRORTOKEN):
            raise ValueError(f"{tok.string!r} is not allowed in a formula")
    from sympy.parsing.sympy_parser import convert_xor, parse_expr, standard_transformations

    glob = {"__builtins__": {}, "Integer": sp.Integer, "Float": sp.Float,
            "Rational": sp.Rational, "Symbol": sp.Symbol}
    try:
        expr = parse_expr(text, local_dict=allowed, global_dict=glob,
                          transformations=standard_transformations + (convert_xor,))
    except (SyntaxError, TypeError, ValueError, NameError, AttributeError,
            tokenize.TokenError) as exc:
        raise ValueError(f"not a formula: {exc}") from None
    if not isinstance(expr, sp.Expr):
        raise ValueError(f"not a formula: {text[:60]!r} is a {type(expr).__name__}")
    return expr


def _as_expression(answer, names: dict) -> sp.Expr:
    if isinstance(answer, str):
        return parse_formula(answer, names)
    if not isinstance(answer, sp.Expr):
        raise ValueError(f"not a formula: a {type(answer).__name__}")
    unknown = sorted(str(x) for x in answer.free_symbols if x.name not in names)
    if unknown:
        raise ValueError(f"unknown symbols {', '.join(unknown)}; use {', '.join(sorted(names))}")
    # the student's Symbol('R_a') (no assumptions) is the package's R_a
    return answer.subs({x: names[x.name] for x in answer.free_symbols})


def _points(symbols, n: int = 12) -> list:
    """Table 2.2's data, then random positive points (fixed seed)."""
    table = _motor_values()
    rng = np.random.default_rng(20)
    first = {x: table.get(x, 1.0) for x in symbols}
    return [first] + [{x: float(table.get(x, 1.0) * rng.uniform(0.3, 3.0)) for x in symbols}
                      for _ in range(n)]


def judge_formula(exercise_id: str, answer) -> tuple:
    """``(status, message)`` for a formula answer to ``exercise_id``.

    Parameters
    ----------
    exercise_id : str
        An exercise of :data:`FORMULAS`.
    answer : str or sympy.Expr
        The student's formula.
    """
    f = FORMULAS[exercise_id]
    ref, names = f.expression(), f.symbols()
    try:
        expr = _as_expression(answer, names)
    except ValueError as exc:
        return "not yet", f"this formula cannot be read: {exc}"
    if sp.simplify(expr - ref) == 0:
        return "right", (f"{sp.sstr(expr)}: identical to the package's derivation "
                         f"(simplify(answer - reference) == 0)")
    syms = sorted(ref.free_symbols | expr.free_symbols, key=str)
    same = []
    for p in _points(syms):
        a, b = complex(expr.evalf(subs=p)), complex(ref.evalf(subs=p))
        same.append(abs(a - b) <= 1e-9 * max(abs(b), 1e-300))
    if any(same):
        where = (" (among them Table 2.2's data, where K_b = K_t: keep K_b and K_t apart)"
                 if same[0] else "")
        return "not yet", (f"equal at some points only, not identically: {sum(same)} of "
                           f"{len(same)} sampled points{where}")
    # the difference itself is not shown: answer minus it would be the reference
    return "not yet", ("not the derived formula: simplify(answer - reference) is not 0, and "
                       "the two differ at every sampled point")
