"""Tests of lynxlab.symbolic.dh: the sympy derivation against the numeric kinematics."""

import functools
import math
import subprocess
import sys

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from lynxlab.kinematics import LYNX6, DHLink, DHRobot
from lynxlab.symbolic import dh as sdh
from lynxlab.symbolic.dh import a2, a3

angle = st.floats(-math.pi, math.pi, allow_nan=False)


@functools.cache
def fk_sym():
    return sdh.fk_function()


@settings(max_examples=200, derandomize=True, deadline=None)
@given(st.tuples(*[angle] * 5))
def test_symbolic_fk_equals_numeric(q):
    np.testing.assert_allclose(fk_sym()(*q), LYNX6.fk(np.array(q)), atol=1e-14)


def test_dh_matrix_matches_numeric_link():
    th, d, a, al = sp.symbols("theta d a alpha", real=True)
    A = sp.lambdify((th, d, a, al), sdh.dh_matrix(th, d, a, al), "numpy")
    rng = np.random.default_rng(3)
    for _ in range(20):
        x = rng.uniform(-2, 2, 4)
        np.testing.assert_allclose(
            np.array(A(*x), dtype=float), DHLink(x[2], x[3], x[1]).A(x[0]), atol=1e-15
        )


def _random_lengths_robot(rng):
    vals = rng.uniform(0.05, 0.3, 5)
    d1, a2, a3, a4, d5 = vals
    links = (DHLink(0, math.pi / 2, d1), DHLink(a2, 0, 0), DHLink(a3, 0, 0),
             DHLink(a4, -math.pi / 2, 0), DHLink(0, 0, d5))
    return DHRobot(links), dict(zip(sdh.LENGTHS, vals, strict=True))


def test_every_H_i_equals_numeric_frames():
    rng = np.random.default_rng(5)
    robot, lengths = _random_lengths_robot(rng)
    Hs = [sp.lambdify(sdh.q, H.subs(lengths), "numpy") for H in sdh.lynx6_H()]
    for qv in rng.uniform(-math.pi, math.pi, (10, 5)):
        F = robot.fk_all(qv)
        for i, f in enumerate(Hs):
            np.testing.assert_allclose(np.array(f(*qv), dtype=float), F[i + 1], atol=1e-14)


def test_H5_in_c234_form():
    # A.10 in the thesis's shorthand: r33 = c234, r13 = -c1 s234, z keeps d1
    H = sdh.shorthand(sdh.lynx6_H()[-1])
    c234, s234, c1 = sp.symbols("c234 s234 c1", real=True)
    assert sp.simplify(H[2, 2] - c234) == 0
    assert sp.simplify(H[0, 2] + c1 * s234) == 0
    assert sdh.d1 in H[2, 3].free_symbols
    assert "c_{234}" in sdh.to_latex(sdh.lynx6_H()[-1])


def test_inverse_transforms():
    for A, Ai in zip(sdh.link_matrices(), sdh.lynx6_inverses(), strict=True):
        assert sp.simplify(A * Ai - sp.eye(4)) == sp.zeros(4)


def test_A1inv_H_is_A2_to_A5():
    As = sdh.link_matrices()
    rhs = As[1] * As[2] * As[3] * As[4]
    f = sp.lambdify((*sdh.q, *sdh.LENGTHS), sdh.lynx6_A1inv_H() - rhs, "numpy")
    rng = np.random.default_rng(9)
    for _ in range(10):
        v = np.concatenate([rng.uniform(-3, 3, 5), rng.uniform(0.1, 1, 5)])
        assert np.abs(np.array(f(*v), dtype=float)).max() < 1e-13


# The Lynx6 matrices are built with the exact shortcut collapse instead of trigsimp (about
# 50 times faster); the book prints them, so they must be the very expressions (==, not
# merely equal in value) that the general trigsimp route gives.
def test_lynx6_matrices_are_the_trigsimp_route_exactly():
    As = sdh.link_matrices()
    assert sdh.lynx6_H() == tuple(sp.ImmutableMatrix(H) for H in sdh.forward_chain(As))
    assert sdh.lynx6_inverses() == tuple(sp.ImmutableMatrix(sdh.inverse_transform(A))
                                         for A in As)
    slow = sdh.simplify_matrix(sdh.lynx6_inverses()[0] * sdh.lynx6_H()[-1])
    assert sdh.lynx6_A1inv_H() == sp.ImmutableMatrix(slow)


def test_collapse_catches_what_trigsimp_does():
    # the three identities it relies on, each a case where a weaker shortcut would differ
    q1, q2, q3 = sdh.q[:3]
    c, s = sp.cos, sp.sin
    for e in (c(q2) * c(q3) - s(q2) * s(q3),              # sum of angles
              -s(q1) * c(q3) - s(q3) * c(q1) * c(q2),     # no -1 pulled out of the sum
              a2 * s(q1) ** 2 + a2 * c(q1) ** 2,          # Pythagoras
              c(q1) * (a2 * c(q2) + a3 * c(q2 + q3))):    # common factor kept
        assert sdh.collapse(sp.expand(e)) == sp.trigsimp(sp.expand(e)), e


def test_memoised_trigsimp_is_trigsimp_on_the_book_expressions():
    # what compare_printed and check_printed_equation display: H_5's entries and both
    # sides of every printed scalar equation
    exprs = [sdh.lynx6_H()[-1][0, 1], sdh.lynx6_H()[-1][1, 0]]  # two of A.10's differing
    for lhs, rhs in sdh.PRINTED_EQUATIONS.values():
        exprs += [sdh.parse_shorthand(lhs), sdh.parse_shorthand(rhs)]
    for e in exprs:
        assert sdh._trigsimp(e) == sp.trigsimp(e), e
    assert sdh._trigsimp(exprs[0]) is sdh._trigsimp(exprs[0])  # memoised, immutable


# The comparisons with the print: each verdict of compare_printed is checked against an
# independent numerical evaluation of the printed matrix against the numeric kinematics.
NUMERIC_OF = {
    "A.1": lambda r, q: r.links[0].A(q[0]),
    "A.2": lambda r, q: r.links[1].A(q[1]),
    "A2 (Fig. A.2)": lambda r, q: r.links[1].A(q[1]),
    "A.3": lambda r, q: r.links[2].A(q[2]),
    "A.4": lambda r, q: r.links[3].A(q[3]),
    "A.5": lambda r, q: r.links[4].A(q[4]),
    "A.6": lambda r, q: r.fk_all(q)[2],
    "A.7": lambda r, q: r.fk_all(q)[3],
    "A.10 expanded": lambda r, q: r.fk(q),
    "A.10 simplified": lambda r, q: r.fk(q),
    "A.11": lambda r, q: np.linalg.inv(r.links[0].A(q[0])),
    "A.12": lambda r, q: np.linalg.inv(r.links[1].A(q[1])),
    "A.13": lambda r, q: np.linalg.inv(r.links[2].A(q[2])),
    "A.14": lambda r, q: np.linalg.inv(r.links[3].A(q[3])),
    "A.15": lambda r, q: np.linalg.inv(r.links[4].A(q[4])),
    "A.17 right": lambda r, q: np.linalg.inv(r.links[0].A(q[0])) @ r.fk(q),
}
DERIVED_OF = {
    "A.1": lambda: sdh.link_matrices()[0],
    "A.2": lambda: sdh.link_matrices()[1],
    "A2 (Fig. A.2)": lambda: sdh.link_matrices()[1],
    "A.3": lambda: sdh.link_matrices()[2],
    "A.4": lambda: sdh.link_matrices()[3],
    "A.5": lambda: sdh.link_matrices()[4],
    "A.6": lambda: sdh.lynx6_H()[1],
    "A.7": lambda: sdh.lynx6_H()[2],
    "A.10 expanded": lambda: sdh.lynx6_H()[4],
    "A.10 simplified": lambda: sdh.lynx6_H()[4],
    "A.11": lambda: sdh.lynx6_inverses()[0],
    "A.12": lambda: sdh.lynx6_inverses()[1],
    "A.13": lambda: sdh.lynx6_inverses()[2],
    "A.14": lambda: sdh.lynx6_inverses()[3],
    "A.15": lambda: sdh.lynx6_inverses()[4],
    "A.17 right": lambda: sdh.lynx6_A1inv_H(),
}


@pytest.mark.parametrize("key", sorted(NUMERIC_OF))
def test_printed_verdicts_agree_with_numbers(key):
    rng = np.random.default_rng(11)
    robot, lengths = _random_lengths_robot(rng)
    P = sp.lambdify(sdh.q, sdh.printed(key).subs(lengths), "numpy")
    bad = set()
    for qv in rng.uniform(-math.pi, math.pi, (6, 5)):
        diff = np.abs(np.array(P(*qv), dtype=float) - NUMERIC_OF[key](robot, qv))
        bad |= {(int(i) + 1, int(j) + 1) for i, j in np.argwhere(diff > 1e-9)}
    reported = {(d.row, d.col) for d in sdh.compare_printed(key, DERIVED_OF[key]())}
    assert reported == bad


def test_printed_equations_verdicts_agree_with_numbers():
    # A.26 (c4) is checked by hand: with the true r32 = -s5 s234 the printed
    # (r32 + s5 s4 c23) / (s5 s23) equals -c4, not c4.
    q = np.array([0.3, 0.7, 0.4, -0.2, 0.9])
    H = LYNX6.fk(q)
    s5, c4, s4 = math.sin(q[4]), math.cos(q[3]), math.sin(q[3])
    s23, c23 = math.sin(q[1] + q[2]), math.cos(q[1] + q[2])
    printed_c4 = (H[2, 1] + s5 * s4 * c23) / (s5 * s23)
    assert printed_c4 == pytest.approx(-c4)
    holds, _, _ = sdh.check_printed_equation("A.26 (c4)", simplify=False)
    assert not holds
    c1, s1 = math.cos(q[0]), math.sin(q[0])
    printed_24 = (-c1 * H[0, 1] + s1 * H[1, 1], -s5 * c4 * c23 - s5 * s4 * s23)
    assert abs(printed_24[0] - printed_24[1]) > 1e-3  # A.24 fails in numbers too
    assert c1 * H[0, 1] + s1 * H[1, 1] == pytest.approx(-s5 * math.cos(q[1] + q[2] + q[3]))
    assert not sdh.check_printed_equation("A.24", simplify=False)[0]
    for key in ("A.18", "A.19", "A.20", "A.21", "A.25", "A.26 (s4)"):
        assert sdh.check_printed_equation(key, simplify=False)[0], key


def test_import_lynxlab_does_not_import_sympy():
    code = "import sys, lynxlab; lynxlab.LYNX6.fk([0]*5); print('sympy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "False"
