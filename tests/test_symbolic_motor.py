"""Symbolic motor derivation (A.31-A.48) = the numeric DCMotor, and the printed errata."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from lynxlab import thesis
from lynxlab.motor import MOTOR5, THESIS_MOTOR, DCMotor
from lynxlab.symbolic import motor as sm

val = st.floats(min_value=1e-3, max_value=10.0)


@st.composite
def motors(draw):
    return DCMotor(Jm=draw(val) * 1e-4, Bm=draw(val) * 1e-2, Kb=draw(val) * 0.1,
                   Kt=draw(val) * 0.1, Ra=draw(val), La=draw(val) * 0.1,
                   gr=draw(st.sampled_from([1.0, 3.0, 150.0])))


def _monic(num, den):
    num, den = np.asarray(num, float), np.asarray(den, float)
    return num / den[0], den / den[0]


@settings(max_examples=25, derandomize=True, deadline=None)
@given(motors())
def test_symbolic_equals_numeric(m):
    for expr, (num, den) in [
        (sm.position_tf(), m.position_coeffs()),
        (sm.speed_tf(), m.speed_coeffs()),
        (sm.disturbance_tf(), m.disturbance_coeffs()),
    ]:
        sn, sd = sm.coefficients(expr, m)
        en, ed = _monic(num, den)
        np.testing.assert_allclose(sn, en, rtol=1e-10)
        np.testing.assert_allclose(sd, ed, rtol=1e-10, atol=1e-12)


def test_symbolic_equals_state_space():
    """C (sI - A)^-1 B of eq. 2.26 with symbols = the derived TFs (an independent route)."""
    A = sp.Matrix([[-sm.Ra / sm.La, 0, -sm.Kb / sm.La], [0, 0, 1],
                   [sm.Kt / sm.Jm, 0, -sm.Bm / sm.Jm]])
    B = sp.Matrix([1 / sm.La, 0, 0])
    Bd = sp.Matrix([0, 0, 1 / (sm.gr * sm.Jm)])
    C = sp.Matrix([[0, 1, 0]])
    R = (sm.s * sp.eye(3) - A).inv()
    assert sp.simplify((C * R * B)[0] - sm.position_tf()) == 0
    assert sp.simplify((C * R * Bd)[0] - sm.disturbance_tf()) == 0


def test_load_sign_convention():
    assert sp.simplify(sm.disturbance_tf(-1) + sm.disturbance_tf(1)) == 0
    with pytest.raises(ValueError, match="load_sign"):
        sm.motor_equations(0)


def test_printed_2_23_misses_exactly_Ra_Bm():
    p = sm.printed_tfs()
    _, den_ok = sp.fraction(sp.cancel(sm.position_tf()))
    _, den_pr = sp.fraction(sp.cancel(p["2.23"]))
    # same numerator Kt; denominators differ by Ra Bm s
    assert sp.expand(den_ok - den_pr) == sm.Ra * sm.Bm * sm.s
    assert sp.simplify(p["A.39"] - p["2.23"]) == 0


def test_printed_2_22_has_Ja_and_misses_Ra_Bm():
    p = sm.printed_tfs()
    Ja = sp.Symbol("J_a", positive=True)
    fixed = p["2.22"].subs(Ja, sm.Jm)
    _, d_ok = sp.fraction(sp.cancel(sm.speed_tf()))
    _, d_pr = sp.fraction(sp.cancel(fixed))
    assert sp.expand(d_ok - d_pr) == sm.Ra * sm.Bm


def test_printed_2_24_wrong_unless_La_is_1():
    p = sm.printed_tfs()
    diff = sp.simplify(p["2.24"] - sm.disturbance_tf())
    assert diff != 0
    assert sp.simplify(diff.subs(sm.La, 1)) == 0  # Bm La -> Bm: the only slip


def test_printed_A48_is_speed_and_lost_its_sign():
    p = sm.printed_tfs()
    speed_from_load = sp.cancel(sm.s * sm.disturbance_tf(-1))  # A.41's convention
    assert sp.simplify(p["A.48"] + speed_from_load) == 0  # A.48 = -(A.47's result)
    assert sp.simplify(p["A.48"] - sm.s * sm.disturbance_tf(1)) == 0  # = omega/D, +sign


def test_numbers_of_thesis_motor():
    num, den = sm.coefficients(sm.position_tf(), THESIS_MOTOR)
    p = thesis.TABLE_2_2  # by hand from the table: eq. 2.28 with the R_a B_m term
    lead = p["Jm"] * p["La"]
    assert num[0] == pytest.approx(p["Kt"] / lead, rel=1e-12)
    expect = [1.0, (p["La"] * p["Bm"] + p["Jm"] * p["Ra"]) / lead,
              (p["Ra"] * p["Bm"] + p["Kt"] * p["Kb"]) / lead, 0.0]
    np.testing.assert_allclose(den, expect, rtol=1e-12)
    np.testing.assert_allclose(den, thesis.EQ_2_28["den"], rtol=1e-3)  # printed, rounded
    sub = sm.substitute(sm.position_tf(), {"Jm": 1, "Bm": 0, "Kb": 1, "Kt": 1, "Ra": 1, "La": 1})
    assert sp.simplify(sub - 1 / (sm.s * (sm.s**2 + sm.s + 1))) == 0


def test_motor5_symbolic_matches_eq_6_1():
    num, den = sm.coefficients(sm.position_tf(), MOTOR5)
    pn, pd = np.array(thesis.EQ_6_1["num"]), np.array(thesis.EQ_6_1["den"])
    np.testing.assert_allclose(num, pn / pd[0], rtol=1e-10)
    np.testing.assert_allclose(den, pd / pd[0], rtol=1e-10)


def test_latex():
    tex = sm.tf_latex(sm.collected(sm.position_tf()), r"\frac{\Theta(s)}{V(s)}")
    assert tex.startswith(r"\frac{\Theta(s)}{V(s)} = ") and "K_{t}" in tex
    assert set(sm.__all__) >= {"derive", "position_tf", "disturbance_tf", "substitute"}
