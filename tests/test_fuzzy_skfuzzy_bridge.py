"""Rebuilding systems in skfuzzy.control from plain data."""

import json

import numpy as np
import pytest

from lynxlab.fuzzy import MamdaniSystem, Rule, Term, Variable, evenly_spaced_terms
from lynxlab.fuzzy.skfuzzy_bridge import to_skfuzzy

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


def test_structure_is_plain_json_data_and_rebuilds():
    e = Variable("e", -1, 1, evenly_spaced_terms(-1, 1, ("N", "Z", "P")))
    g = Variable("g", -2, 2, (Term("lo", "gaussmf", (-1, 0.6)), Term("hi", "gaussmf", (1, 0.6))))
    y = Variable("y", 0, 1, (Term("S", "trapmf", (0, 0, 0.3, 0.6)),
                             Term("B", "trimf", (0.3, 1, 1))))
    rules = [Rule(("N", None), ("S",)), Rule(("Z", "lo"), ("B",)), Rule(("P", "hi"), ("B",), 0.7)]
    s = MamdaniSystem([e, g], [y], rules, resolution=1501)
    d = json.loads(json.dumps(s.structure()))
    sk = to_skfuzzy(d)
    rng = np.random.default_rng(4)
    a, b = rng.uniform(-1.2, 1.2, 40), rng.uniform(-2.2, 2.2, 40)
    np.testing.assert_allclose(sk.evaluate(a, b)[0], s.evaluate(a, b)[0], atol=2e-3)


def test_larsen_has_no_skfuzzy_form():
    e = Variable("e", -1, 1, evenly_spaced_terms(-1, 1, ("N", "P")))
    s = MamdaniSystem([e], [e.__class__("y", -1, 1, e.terms)], [Rule(("N",), ("N",))],
                      implication="prod")
    with pytest.raises(NotImplementedError, match="min"):
        to_skfuzzy(s.structure())


def test_kept_rule_order_gives_plain_skfuzzy_bit_for_bit():
    # SkfuzzySystem keeps one rule-order generator (speed); a plain ControlSystem with the
    # same rules must give the same order and exactly the same outputs
    from skfuzzy import control as ctrl

    from lynxlab.fuzzy.flc import thesis_flc_system

    sk = to_skfuzzy(thesis_flc_system(resolution=201).structure())
    rules = list(sk.system.rules)
    assert sk.system.rules is sk.system.rules  # kept
    plain = ctrl.ControlSystem(rules)
    assert list(plain.rules) == rules
    sim = ctrl.ControlSystemSimulation(plain, cache=False)
    rng = np.random.default_rng(2)
    for e, de in zip(rng.uniform(-170, 170, 12), rng.uniform(-110, 110, 12), strict=True):
        sim.input["e"], sim.input["de"] = e, de
        sim.compute()
        want = float(sim.output.get(sk.names_out[0], sk.no_fire[0]))  # no-fire as ours
        assert sk.compute_one(e, de)[0] == want
