"""Inference against skfuzzy.control (rebuilt from .structure()) and hand computations."""

import numpy as np
import pytest

from lynxlab import thesis
from lynxlab.fuzzy import MamdaniSystem, Rule, Term, Variable, evenly_spaced_terms, rules_from_table
from lynxlab.fuzzy.skfuzzy_bridge import to_skfuzzy

T7 = thesis.TERMS7
pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


def thesis_system(**kw):
    (elo, ehi), (dlo, dhi), (ulo, uhi) = (thesis.FLC_UNIVERSES[k] for k in ("e", "de", "u"))
    e = Variable("e", elo, ehi, evenly_spaced_terms(elo, ehi, T7))
    de = Variable("de", dlo, dhi, evenly_spaced_terms(dlo, dhi, T7))
    u = Variable("u", ulo, uhi, evenly_spaced_terms(ulo, uhi, T7))
    return MamdaniSystem([e, de], [u], rules_from_table(thesis.TABLE_C_2), **kw)


def mimo_system(**kw):
    """Two inputs, two outputs (sigmoid pair and three triangles), like the supervisor."""
    e = Variable("e", -1, 1, evenly_spaced_terms(-1, 1, ("N", "Z", "P")))
    de = Variable("de", -1, 1, evenly_spaced_terms(-1, 1, ("N", "Z", "P")))
    kp = Variable("kp", 0, 1, (Term("S", "sigmf", (-15, 0.5)), Term("B", "sigmf", (15, 0.5))))
    ki = Variable("ki", 0, 1, evenly_spaced_terms(0, 1, ("S", "M", "B")))
    table = {("N", "N"): ("B", "S"), ("N", "Z"): ("B", "M"), ("N", "P"): ("S", "B"),
             ("Z", "N"): ("S", "M"), ("Z", "Z"): ("S", "B"), ("Z", "P"): ("S", "M"),
             ("P", "N"): ("S", "B"), ("P", "Z"): ("B", "M"), ("P", "P"): ("B", "S")}
    return MamdaniSystem([e, de], [kp, ki], rules_from_table(table), **kw)


def test_rule_count_and_structure_roundtrip():
    s = thesis_system()
    assert s.n_rules == len(thesis.TABLE_C_2)
    s2 = MamdaniSystem.from_structure(s.structure())
    x = np.linspace(-170, 170, 41)
    np.testing.assert_array_equal(s.evaluate(x, 0.3 * x)[0], s2.evaluate(x, 0.3 * x)[0])


def test_firing_by_hand():
    s = thesis_system()
    e, de = 10.0, -5.0
    mu_e = s.inputs[0].fuzzify(e)
    mu_d = s.inputs[1].fuzzify(de)
    w = s.firing(e, de)
    for r, rule in enumerate(s.rules):
        i, j = T7.index(rule.antecedent[0]), T7.index(rule.antecedent[1])
        assert w[r] == pytest.approx(min(mu_e[i], mu_d[j]))


@pytest.mark.parametrize("and_op", ["min", "prod"])
def test_siso_against_skfuzzy_random(and_op):
    s = thesis_system(and_op=and_op, resolution=4001)
    sk = to_skfuzzy(s.structure())
    rng = np.random.default_rng(1)
    E, D = rng.uniform(-200, 200, 60), rng.uniform(-130, 130, 60)
    ours = s.evaluate(E, D)[0]
    ref = sk.evaluate(E, D)[0]
    # the dense universe (dx = 0.08) without clip-crossing points costs < 0.02
    np.testing.assert_allclose(ours, ref, atol=0.02)


@pytest.mark.parametrize("method", ["centroid", "bisector", "mom", "som", "lom"])
def test_mimo_against_skfuzzy(method):
    s = mimo_system(defuzz=method, resolution=2001)
    sk = to_skfuzzy(s.structure())
    rng = np.random.default_rng(2)
    E, D = rng.uniform(-1.1, 1.1, 30), rng.uniform(-1.1, 1.1, 30)
    ours = s.evaluate(E, D)
    ref = sk.evaluate(E, D)
    tol = 2e-3 if method in ("centroid", "bisector") else 2e-3
    for o, r in zip(ours, ref, strict=True):
        np.testing.assert_allclose(o, r, atol=tol)


def test_vectorised_leading_dims():
    s = mimo_system()
    E = np.linspace(-1, 1, 15).reshape(3, 5)
    kp, ki = s.evaluate(E, -E)
    assert kp.shape == ki.shape == (3, 5)
    for idx in np.ndindex(3, 5):
        a, b = s.evaluate(E[idx], -E[idx])
        assert kp[idx] == pytest.approx(a) and ki[idx] == pytest.approx(b)


def test_no_fire_policy_and_clipping():
    s = thesis_system()
    # e = PB only, de = PS only: Table C.2 has no (PB, PS) rule
    ps = s.inputs[1]["PS"].params[1]
    assert not s.fires(160.0, ps)[0]
    assert s.evaluate(160.0, ps)[0] == 0.0  # middle of [-160, 160]
    s2 = thesis_system(no_fire=12.5)
    assert s2.evaluate(160.0, ps)[0] == 12.5
    # outside the universe = at its edge
    assert s.evaluate(1e6, -1e6)[0] == s.evaluate(160.0, -100.0)[0]
    assert np.isfinite(s.evaluate(np.inf, 0.0)[0])


def test_bad_input_messages():
    s = thesis_system()
    e, de, u = s.inputs + s.outputs
    with pytest.raises(ValueError, match="empty"):
        MamdaniSystem([e, de], [u], [])
    with pytest.raises(ValueError, match="no term 'XL'"):
        MamdaniSystem([e, de], [u], [Rule(("XL", "ZE"), ("ZE",))])
    with pytest.raises(ValueError, match="antecedent has 1"):
        MamdaniSystem([e, de], [u], [Rule(("ZE",), ("ZE",))])
    with pytest.raises(ValueError, match="input 'de' contains NaN"):
        s.evaluate(0.0, np.nan)
    with pytest.raises(TypeError, match="expected 2 inputs"):
        s.evaluate(0.0)
    with pytest.raises(ValueError, match="defuzz"):
        MamdaniSystem([e, de], [u], s.rules, defuzz="median")
