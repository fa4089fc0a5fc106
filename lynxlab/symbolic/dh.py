"""Symbolic DH kinematics with sympy: the derivations of thesis Appendix A.

Holds the link transform of Eq. (2.7) for a symbolic DH row, the Lynx6 table
of Table 6.2 with symbolic lengths, the products ``H_i = A_1 ... A_i``
(A.6-A.10) simplified to the thesis's ``c_234`` shorthand, the inverse link
transforms (A.11-A.15), ``[A_1]^-1 H_5`` (A.16-A.17), LaTeX for the book, a
lambdified numeric FK, and what the thesis *prints* for each of these (as
text in its own ``c1, s23`` shorthand, parsed into sympy) so that the book can
compare the two entry by entry.

sympy is imported here only; ``import lynxlab`` does not import this module.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cache
from types import MappingProxyType

import sympy as sp

from ..kinematics import LYNX6

__all__ = [
    "q", "d1", "a2", "a3", "a4", "d5", "LENGTHS",
    "dh_matrix", "lynx6_table", "link_matrices", "forward_chain", "simplify_matrix",
    "shorthand", "to_latex", "inverse_transform", "lynx6_H", "lynx6_inverses",
    "lynx6_A1inv_H", "collapse", "fk_function", "PRINTED", "PRINTED_EQUATIONS", "printed",
    "check_printed_equation", "compare_printed", "parse_shorthand",
    "Discrepancy",
]

#: Joint variables q1..q5 (the thesis's theta_i).
q = sp.symbols("q1:6", real=True)
#: The non-zero lengths of Table 6.2.
d1, a2, a3, a4, d5 = sp.symbols("d1 a2 a3 a4 d5", positive=True)
LENGTHS = (d1, a2, a3, a4, d5)
_PYTHAGORAS = {sp.sin(x) ** 2: 1 - sp.cos(x) ** 2 for x in q}


def dh_matrix(theta, d, a, alpha) -> sp.Matrix:
    """Symbolic ``A_i = Rot(z, theta) Trans(z, d) Trans(x, a) Rot(x, alpha)``, Eq. (2.7).

    Any argument may be a sympy expression; give ``alpha`` exactly (``sp.pi/2``) to
    get exact 0/1 entries.

    Parameters
    ----------
    theta : sympy.Expr or float
        Joint angle, rad.
    d : sympy.Expr or float
        Link offset (length).
    a : sympy.Expr or float
        Link length.
    alpha : sympy.Expr or float
        Link twist, rad (exact, e.g. ``sp.pi/2``, for exact entries).

    Returns
    -------
    sympy.Matrix, shape (4, 4)

    Examples
    --------
    The first row of Table 6.2 gives eq. (A.1):

    >>> dh_matrix(q[0], d1, 0, sp.pi / 2).tolist()
    [[cos(q1), 0, sin(q1), 0], [sin(q1), 0, -cos(q1), 0], [0, 1, 0, d1], [0, 0, 0, 1]]
    """
    ct, st = sp.cos(theta), sp.sin(theta)
    ca, sa = sp.cos(alpha), sp.sin(alpha)
    return sp.Matrix(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0, sa, ca, d],
            [0, 0, 0, 1],
        ]
    )


def lynx6_table():
    """Table 6.2 with symbolic lengths: rows ``(theta, d, a, alpha)``.

    Returns
    -------
    tuple of tuple
    """
    h = sp.pi / 2
    return (
        (q[0], d1, 0, h),
        (q[1], 0, a2, 0),
        (q[2], 0, a3, 0),
        (q[3], 0, a4, -h),
        (q[4], d5, 0, 0),
    )


def link_matrices(table=None) -> list:
    """``[A_1, ..., A_n]`` for ``(theta, d, a, alpha)`` rows (default Lynx6): (A.1)-(A.5).

    Parameters
    ----------
    table : sequence of tuple, optional
        ``(theta, d, a, alpha)`` rows (default :func:`lynx6_table`).

    Returns
    -------
    list of sympy.Matrix
    """
    table = lynx6_table() if table is None else table
    return [dh_matrix(*row) for row in table]


def simplify_matrix(M) -> sp.Matrix:
    """Entry-wise ``trigsimp`` (sums of angles collapse: ``c2 c3 - s2 s3 -> cos(q2 + q3)``).

    Parameters
    ----------
    M : sympy.Matrix
        The matrix to simplify.

    Returns
    -------
    sympy.Matrix
    """
    return M.applyfunc(lambda e: sp.trigsimp(sp.expand(e)))


def collapse(e):
    """Exact, cheap simplification of a DH product entry: Pythagoras, then sums of angles.

    ``sin(q)**2 -> 1 - cos(q)**2`` and expansion cancel ``sin**2 + cos**2``; fu's ``TR10i``
    folds ``c2 c3 - s2 s3`` into ``cos(q2 + q3)``; ``factor_terms`` (leaving signs alone)
    pulls out the common factors such as ``cos(q1)``. Every step is an identity. On the
    Lynx6 products this gives exactly (``==``) what :func:`simplify_matrix`'s ``trigsimp``
    gives, about 50 times faster (``tests/test_symbolic_dh.py`` compares the two); it is
    not a general replacement for ``trigsimp``.

    Parameters
    ----------
    e : sympy.Expr
        An expression in sines and cosines of ``q1..q5`` (and the lengths).

    Returns
    -------
    sympy.Expr

    Examples
    --------
    >>> c, s = sp.cos, sp.sin
    >>> collapse(c(q[1]) * c(q[2]) - s(q[1]) * s(q[2]))
    cos(q2 + q3)
    """
    from sympy.simplify.fu import TR10i

    e = sp.expand(sp.expand(e).subs(_PYTHAGORAS))
    return sp.factor_terms(TR10i(e), sign=False)


@cache
def _trigsimp(e):
    """``trigsimp(e)``, reached faster through :func:`collapse` first, memoised per expression.

    ``trigsimp`` of the collapsed form is shorter work and gives the same result on the
    book's expressions (tests/test_symbolic_dh.py checks every one); sympy expressions are
    immutable, so sharing a memoised result is safe.
    """
    return sp.trigsimp(collapse(e))


def forward_chain(As, simplify: bool = True) -> list:
    """``[H_1, ..., H_n]`` with ``H_i = A_1 ... A_i`` (Eq. 2.8), optionally simplified.

    Parameters
    ----------
    As : sequence of sympy.Matrix
        Link transforms ``A_1 .. A_n``.
    simplify : bool
        Simplify each product with :func:`simplify_matrix`.

    Returns
    -------
    list of sympy.Matrix
    """
    out, H = [], sp.eye(4)
    for A in As:
        H = simplify_matrix(H * A) if simplify else sp.expand(H * A)
        out.append(H)
    return out


def inverse_transform(A) -> sp.Matrix:
    """Inverse of a rigid transform: ``[[R^T, -R^T p], [0, 1]]`` (A.11-A.15).

    Parameters
    ----------
    A : sympy.Matrix, shape (4, 4)
        A rigid transform.

    Returns
    -------
    sympy.Matrix, shape (4, 4)
    """
    return simplify_matrix(_rigid_inverse(A))


def _rigid_inverse(A) -> sp.Matrix:
    """``[[R^T, -R^T p], [0, 1]]`` of a 4x4 ``A``, not simplified."""
    R, p = A[:3, :3], A[:3, 3]
    out = sp.eye(4)
    out[:3, :3] = R.T
    out[:3, 3] = -R.T * p
    return out


@cache
def lynx6_H() -> tuple:
    """``(H_1, ..., H_5)`` of the Lynx6, simplified: (A.1), (A.6)-(A.10).

    Returns
    -------
    tuple of sympy.ImmutableMatrix
    """
    out, H = [], sp.eye(4)
    for A in link_matrices():  # forward_chain, with the exact shortcut collapse for trigsimp
        H = (H * A).applyfunc(collapse)
        out.append(sp.ImmutableMatrix(H))
    return tuple(out)


@cache
def lynx6_inverses() -> tuple:
    """``([A_1]^-1, ..., [A_5]^-1)``, (A.11)-(A.15).

    Returns
    -------
    tuple of sympy.ImmutableMatrix
    """
    return tuple(sp.ImmutableMatrix(_rigid_inverse(A).applyfunc(collapse))
                 for A in link_matrices())


@cache
def lynx6_A1inv_H() -> sp.Matrix:
    """``[A_1]^-1 H_5`` written out, the right-hand side of (A.16)-(A.17).

    Returns
    -------
    sympy.ImmutableMatrix
    """
    return sp.ImmutableMatrix((lynx6_inverses()[0] * lynx6_H()[-1]).applyfunc(collapse))


# -- the thesis's shorthand: c1 = cos q1, s234 = sin(q2 + q3 + q4), ... ---------------------------
def _index(arg):
    """'234' for q2 + q3 + q4, None if ``arg`` is not a plain sum of joint variables."""
    terms = sp.Add.make_args(sp.expand(arg))
    idx = []
    for t in terms:
        if t not in q:
            return None
        idx.append(q.index(t) + 1)
    return "".join(str(i) for i in sorted(idx))


def shorthand(expr, latex_names: bool = False):
    """Replace ``cos(q2 + q3 + q4)`` by a symbol ``c234`` (``c_{234}`` if ``latex_names``), etc.

    Parameters
    ----------
    expr : sympy.Expr or sympy.Matrix
        An expression in ``q1..q5``.
    latex_names : bool
        Name the symbols ``c_{234}`` (for LaTeX) instead of ``c234``.

    Returns
    -------
    sympy.Expr or sympy.Matrix
    """

    def sub(e):
        k = _index(e.args[0])
        if k is None:
            return e
        letter = "c" if isinstance(e, sp.cos) else "s"
        return sp.Symbol(f"{letter}_{{{k}}}" if latex_names else f"{letter}{k}", real=True)

    return sp.sympify(expr).replace(lambda e: isinstance(e, (sp.sin, sp.cos)), sub)


def to_latex(M, name: str | None = None) -> str:
    """LaTeX of ``M`` in the thesis's shorthand (``c_{1}``, ``s_{234}``); ``name = M`` if named.

    Parameters
    ----------
    M : sympy.Matrix
        The matrix.
    name : str, optional
        LaTeX of its name (gives ``name = ...``).

    Returns
    -------
    str
    """
    body = sp.latex(shorthand(M, latex_names=True), mat_delim="[", mat_str="matrix")
    return f"{name} = {body}" if name else body


def fk_function(table=None, lengths=None):
    """A numeric FK ``f(q1, ..., qn) -> 4x4 ndarray`` lambdified from the symbolic product.

    ``lengths`` maps the length symbols to numbers; by default the Lynx6 of
    Table 6.2 in metres (taken from :data:`lynxlab.kinematics.LYNX6`).

    Parameters
    ----------
    table : sequence of tuple, optional
        ``(theta, d, a, alpha)`` rows (default the Lynx6's symbolic table).
    lengths : dict, optional
        Symbol -> value (m) substituted before lambdifying (default Table 6.2 in metres
        for the Lynx6 table).

    Returns
    -------
    callable
        ``fk(q1, ..., qn) -> numpy.ndarray`` of shape (4, 4) (angles in rad).
    """
    import numpy as np

    if table is None:

        table = lynx6_table()
        H = lynx6_H()[-1]
        if lengths is None:
            lengths = {d1: LYNX6.d1, a2: LYNX6.a2, a3: LYNX6.a3, a4: LYNX6.a4, d5: LYNX6.d5}
    else:
        H = forward_chain(link_matrices(table))[-1]
    H = H.subs(lengths or {})
    thetas = [row[0] for row in table]
    f = sp.lambdify(thetas, H, modules="numpy")

    def fk(*qs):
        return np.array(f(*qs), dtype=float)

    return fk


# -- what the thesis prints ------------------------------------------------------------------------
#: Appendix A as printed, in the thesis's shorthand (``c23`` etc. are written out as
#: the thesis writes them). Only entries that are legible in the print are given;
#: A.8 and A.9 are printed with their rows and columns run together and are not
#: transcribed (A.10 repeats the entries of A.9).
PRINTED = MappingProxyType({
    "A.1": "[[c1, 0, s1, 0], [s1, 0, -c1, 0], [0, 1, 0, d1], [0, 0, 0, 1]]",
    "A.2": "[[c2, -s2, 0, a2*c2], [s2, c2, 0, a2*s2], [0, 0, 1, 0], [0, 0, 0, 1]]",
    "A.3": "[[c3, -s3, 0, a3*c3], [s3, c3, 0, a3*s3], [0, 0, 1, 0], [0, 0, 0, 1]]",
    "A.4": "[[c4, 0, -s4, a4*c4], [s4, 0, c4, a4*s4], [0, -1, 0, 0], [0, 0, 0, 1]]",
    "A.5": "[[c5, -s5, 0, 0], [s5, c5, 0, 0], [0, 0, 1, d5], [0, 0, 0, 1]]",
    # Figure A.2, the Mathematica output for A2 (its input file sets theta2 = q1)
    "A2 (Fig. A.2)": "[[c1, -s1, 0, a2*c1], [s1, c1, 0, a2*s1], [0, 0, 1, 0], [0, 0, 0, 1]]",
    "A.6": "[[c1*c2, -c1*s2, s1, a2*c1*c2], [c2*s1, -s1*s2, -c1, a2*c1*s1],"
           " [s2, c2, 0, d1 + a2*s2], [0, 0, 0, 1]]",
    "A.7": "[[c1*c2*c3 - c1*s2*s3, -c1*c3*s2 - c1*s2*s3, s1,"
           "  a2*c1*c2 + a3*c1*c2*c3 - a3*c1*s2*s3],"
           " [c2*c3*s1 - s1*s2*s3, -c3*s1*s2 - c2*s1*s3, -c1,"
           "  a2*c2*s1 + a3*c3*c2*s1 - a3*s1*s2*s3],"
           " [c3*s2 + c2*s1, c2*c3 + s2*s3, 0, d1 + a2*s2 + a3*c3*s2 + a3*c2*s3],"
           " [0, 0, 0, 1]]",
    # (A.10), expanded forms (left) as printed
    "A.10 expanded": (
        "[[c1*c4*c5*(c2*c3 - s2*s3) - c1*c5*s4*(c3*s2 + c2*s3) - s1*s5,"
        "  -c1*c5 - c1*c4*s5*(c2*c3 - s2*s3) - c1*s4*s5*(c3*s2 + c2*s3),"
        "  -c1*c4*(c3*s2 + c2*s3) - s4*c1*(c2*c3 - s2*s3),"
        "  a2*c1*c2 + a3*c1*(c2*c3 - s2*s3) + a4*c1*c4*(c2*c3 - s2*s3)"
        "  - a4*c1*s4*(c3*s2 + c2*s3) - d5*c1*c4*(c3*s2 + c2*s3) - d5*c1*s4*(c2*c3 - s2*s3)],"
        " [c4*c5*s1*(c2*c3 - s2*s3) - s1*s4*(c3*s2 + c2*s3) + c1*s5,"
        "  c1*c5 - c4*s1*s4*(c2*c3 - s2*s3) - s1*s4*s5*(c3*s2 + c2*s3),"
        "  -c4*s1*(c3*s2 + c2*s3) - s4*s1*(c2*c3 - s2*s3),"
        "  a2*c2*s1 + a3*s1*(c2*c3 - s2*s3) + a4*c4*s1*(c2*c3 - s2*s3)"
        "  - a4*s1*s4*(c3*s2 + c2*s3) - d5*c4*s1*(c3*s2 + c2*s3) - d5*s1*s4*(c2*c3 - s2*s3)],"
        " [c4*c5*(c3*s2 + c2*s3) + c5*s4*(c2*c3 - s2*s3),"
        "  -c4*s5*(c3*s2 + c2*s3) + s4*s5*(c2*c3 - s2*s3),"
        "  c4*(c2*c3 - s2*s3) - s4*(c3*s2 + c2*s3),"
        "  d1 + a2*s2 + a3*(c3*s2 + c2*s3) + a4*c4*(c3*s2 + c2*s3) + a4*s4*(c2*c3 - s2*s3)"
        "  + d5*c4*(c2*c3 - s2*s3) - d5*s4*(c3*s2 + c2*s3)],"
        " [0, 0, 0, 1]]"
    ),
    # (A.10), simplified forms (right) as printed
    "A.10 simplified": (
        "[[c1*c5*c234 - s1*s5, -c5*s1 - c1*c234*s5, -c1*s234,"
        "  a2*c1*c2 + a3*c1*c23 + a4*c1*c234 - d5*c1*s234],"
        " [c1*c234*s1 + c1*c5, c1*c5 - c234*s1*s5, -s1*s234,"
        "  a2*c2*s1 + a3*c23*s1 + a4*c234*s1 - d5*s1*s234],"
        " [c5*s234, -s5*s234, c234, a2*s2 + a3*s23 + a4*s234 + d5*c234],"
        " [0, 0, 0, 1]]"
    ),
    "A.11": "[[c1, s1, 0, 0], [0, 0, 1, d1], [s1, -c1, 0, 0], [0, 0, 0, 1]]",
    "A.12": "[[c2, s2, 0, -a2], [-s1, c1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]",
    "A.13": "[[c3, s3, 0, -a3], [-s3, c3, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]",
    "A.14": "[[c4, s4, 0, -a4], [0, 0, 1, 0], [-s4, c4, 0, 0], [0, 0, 0, 1]]",
    "A.15": "[[c5, s5, 0, 0], [-s5, c5, 0, 0], [0, 0, 1, -d5], [0, 0, 0, 1]]",
    # (A.17) left-hand side: [A_1]^-1 H_5 in the entries r_ij, x, y, z of H_5 (A.10)
    "A.17 left": "[[c1*r11 + s1*r21, c1*r12 + s1*r22, c1*r13 + s1*r23, c1*x + s1*y],"
                 " [r31, r32, r31, z - d1],"
                 " [s1*r11 - c1*r21, s1*r12 - c1*r22, s1*r13 - c1*r23, s1*x - c1*y],"
                 " [0, 0, 0, 1]]",
    # (A.17) right-hand side: A_2 A_3 A_4 A_5
    "A.17 right": "[[c5*c234, -s5*c234, -s234, a2*c2 + a3*c23 + a4*c234 - d5*s234],"
                  " [c5*s234, -s5*s234, c234, a2*s2 + a3*s23 + a4*s234 + d5*c234],"
                  " [-s5, -c5, 0, 0], [0, 0, 0, 1]]",
})

#: Scalar equations of Appendix A as printed: key -> (left side, right side). ``r_ij``,
#: ``x, y, z`` stand for the entries of H_5 (A.10) and are replaced by the derived ones.
PRINTED_EQUATIONS = MappingProxyType({
    "A.18": ("s1*r11 - c1*r21", "-s5"),
    "A.19": ("s1*r12 - c1*r22", "-c5"),
    "A.20": ("s1*r13 - c1*r23", "0"),
    "A.21": ("s1*x - c1*y", "0"),
    "A.24": ("-c1*r12 + s1*r22", "-s5*c4*c23 - s5*s4*s23"),
    "A.25": ("r32", "-s5*c4*s23 - s5*s4*c23"),
    "A.26 (s4)": ("s4", "(c1*r12 + s1*r22 + s5*c4*c23)/(s5*s23)"),
    "A.26 (c4)": ("c4", "(r32 + s5*s4*c23)/(s5*s23)"),
})

_SHORT = re.compile(r"\b([cs])(\d+)\b")


def parse_shorthand(text: str):
    """Thesis shorthand (``c1``, ``s234``, ``r11``, ``x``) -> sympy in ``q1..q5``.

    ``c23`` becomes ``cos(q2 + q3)``; ``r_ij``, ``x, y, z`` are replaced by the entries of
    the derived ``H_5`` (A.10).

    Parameters
    ----------
    text : str
        A printed expression or matrix in the thesis's shorthand.

    Returns
    -------
    sympy.Expr or list
    """
    names = {str(s): s for s in (*q, *LENGTHS)}
    H = lynx6_H()[-1]
    for i in range(3):
        for j in range(3):
            names[f"r{i + 1}{j + 1}"] = H[i, j]
    names.update(x=H[0, 3], y=H[1, 3], z=H[2, 3])

    def repl(m):
        fn = "cos" if m.group(1) == "c" else "sin"
        arg = " + ".join(f"q{ch}" for ch in m.group(2))
        return f"{fn}({arg})"

    return sp.sympify(_SHORT.sub(repl, text), locals={**names, "sin": sp.sin, "cos": sp.cos})


def printed(key: str) -> sp.Matrix:
    """The thesis's printed matrix ``key`` (see :data:`PRINTED`) in terms of ``q1..q5``.

    Parameters
    ----------
    key : str
        A key of :data:`PRINTED` (e.g. ``"A.12"``).

    Returns
    -------
    sympy.Matrix

    Raises
    ------
    KeyError
        For an unknown key.
    """
    if key not in PRINTED:
        raise KeyError(f"no printed form {key!r}; known: {sorted(PRINTED)}")
    return sp.Matrix(parse_shorthand(PRINTED[key]))


def _vanishes(expr, n: int = 12, seed: int = 0) -> bool:
    """True if ``expr`` (in q1..q5 and the lengths) is 0 at ``n`` random points (to 1e-10)."""
    import numpy as np

    expr = sp.sympify(expr)
    if expr == 0:
        return True
    syms = (*q, *LENGTHS)
    f = sp.lambdify(syms, expr, modules="numpy")
    rng = np.random.default_rng(seed)
    for _ in range(n):
        vals = np.concatenate([rng.uniform(-np.pi, np.pi, 5), rng.uniform(0.5, 2.0, 5)])
        with np.errstate(all="ignore"):
            v = complex(f(*vals))
        if not abs(v) < 1e-10:
            return False
    return True


def check_printed_equation(key: str, simplify: bool = True):
    """Does the printed scalar equation ``key`` (see :data:`PRINTED_EQUATIONS`) hold?

    The verdict is numerical (the two sides agree at random points to 1e-10); the two
    sides are returned simplified, in the thesis's shorthand, for display.

    Parameters
    ----------
    key : str
        A key of :data:`PRINTED_EQUATIONS` (e.g. ``"A.20"``).
    simplify : bool
        Simplify the two sides returned for display.

    Raises
    ------
    KeyError
        For an unknown key.

    Returns
    -------
    holds : bool
    left, right : sympy expressions
        Each side in shorthand (``trigsimp``-ed if ``simplify``; skip that for speed).
    """
    if key not in PRINTED_EQUATIONS:
        raise KeyError(f"no printed equation {key!r}; known: {sorted(PRINTED_EQUATIONS)}")
    lhs, rhs = (parse_shorthand(t) for t in PRINTED_EQUATIONS[key])
    holds = _vanishes(lhs - rhs)
    if simplify:
        lhs, rhs = _trigsimp(lhs), _trigsimp(rhs)
    return holds, shorthand(lhs), shorthand(rhs)


@dataclass(frozen=True)
class Discrepancy:
    """One entry where the thesis's printed matrix and the algebra differ.

    Parameters
    ----------
    row, col : int
        1-based position in the matrix.
    printed, derived : str
        The printed and the derived entry, as shorthand sympy expressions.
    """

    row: int
    col: int
    printed: str
    derived: str

    def __iter__(self):
        """``row, col, printed, derived = d``."""
        return iter((self.row, self.col, self.printed, self.derived))


def compare_printed(key: str, derived: sp.Matrix) -> list:
    """Entries where the printed ``key`` differs from ``derived`` (as an identity in q).

    The verdict per entry is numerical: the difference is evaluated at random joint
    angles and lengths and must vanish to 1e-10 (no reliance on ``simplify``).

    Returns a list of :class:`Discrepancy`; empty when the print is right.

    Parameters
    ----------
    key : str
        A key of :data:`PRINTED` (e.g. ``"A.12"``).
    derived : sympy.Matrix
        The derived matrix of the same shape.

    Returns
    -------
    list of Discrepancy

    Raises
    ------
    ValueError
        If the shapes differ.
    """
    P = printed(key)
    if P.shape != derived.shape:
        raise ValueError(f"{key}: printed shape {P.shape} != derived shape {derived.shape}")
    out = []
    for i in range(P.rows):
        for j in range(P.cols):
            if not _vanishes(P[i, j] - derived[i, j]):
                out.append(Discrepancy(i + 1, j + 1, shorthand(P[i, j]),
                                       shorthand(_trigsimp(derived[i, j]))))
    return out
