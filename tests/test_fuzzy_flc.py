"""The thesis FLC: rule base, controller protocol, policies, bad input."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lynxlab import thesis
from lynxlab.fuzzy import FuzzyController, thesis_flc
from lynxlab.fuzzy.flc import no_fire_cells, rule_table, thesis_flc_system
from lynxlab.fuzzy.skfuzzy_bridge import to_skfuzzy

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


def test_rule_base_is_table_c2():
    s = thesis_flc_system()
    assert s.n_rules == len(thesis.TABLE_C_2) == 36 != thesis.CH7_FLC_RULE_COUNT
    got = {r.antecedent: r.consequent[0] for r in s.rules}
    assert got == dict(thesis.TABLE_C_2)
    assert len(no_fire_cells(7)) == 49 - 36
    assert len(rule_table(5)) + len(no_fire_cells(5)) == 25


def test_controller_equals_system_times_scaling():
    c = thesis_flc()
    c.reset(3)
    r = np.array([1.0, 0.3, -0.5])
    y = np.zeros(3)
    u0 = c.step(r, y, 1e-3)  # first step: de = 0
    ref = thesis_flc_system(resolution=8001).evaluate(c.k_e * r, 0.0)[0] * c.k_u
    np.testing.assert_allclose(u0, ref, atol=1e-3 * 320 * c.k_u)
    y2 = np.array([0.01, 0.0, -0.02])
    u1 = c.step(r, y2, 1e-3)
    de = ((r - y2) - r) / 1e-3
    ref1 = thesis_flc_system(resolution=8001).evaluate(c.k_e * (r - y2), c.k_de * de)[0] * c.k_u
    np.testing.assert_allclose(u1, ref1, atol=1e-3 * 320 * c.k_u)
    tele = c.telemetry()
    assert set(tele) == {"E", "dE", "U", "fired"} and tele["U"].shape == (3,)


def test_no_fire_and_out_of_range_never_nan():
    c = thesis_flc(no_fire="hold")
    c.reset(2)
    c.step(np.array([0.2, 0.2]), np.zeros(2), 1e-3)
    u_prev = c.step(np.array([0.2, 0.2]), np.array([0.001, 0.001]), 1e-3)
    # E clipped to 160 (PB only), DE = 50 (PS and PM): cells (PB, PS), (PB, PM) are empty
    rate = 50.0 / c.k_de
    e = np.deg2rad(170.0)
    c._e_prev = np.array([e, e]) - rate * 1e-3
    u = c.step(np.array([e, e]), np.zeros(2), 1e-3)
    assert c.telemetry()["fired"].tolist() == [0.0, 0.0]
    np.testing.assert_array_equal(u, u_prev)
    c2 = thesis_flc()
    c2.reset(1)
    for r in (1e3, -1e3, 1e9):
        assert np.isfinite(c2.step(np.array([r]), np.zeros(1), 1e-3)).all()


def test_structure_rebuilds_in_skfuzzy():
    c = thesis_flc()
    sk = to_skfuzzy(c.structure())
    rng = np.random.default_rng(11)
    E, D = rng.uniform(-170, 170, 80), rng.uniform(-110, 110, 80)
    np.testing.assert_allclose(sk.evaluate(E, D)[0], c.surface(E, D), atol=1e-3 * 320)


def test_five_terms_and_larsen_variants():
    for kw in ({"n_terms": 5}, {"implication": "prod"}, {"defuzz": "bisector"}):
        c = thesis_flc(**kw)
        c.reset(1)
        u = c.step(np.array([0.5]), np.zeros(1), 1e-3)
        assert np.isfinite(u).all() and u[0] > 0
    # every Appendix C defuzzifier has the exact fast path (FastMamdani); fast=False keeps
    # the dense-universe system, which agrees to about one universe sample
    fast, dense = thesis_flc(defuzz="mom"), thesis_flc(defuzz="mom", fast=False)
    assert fast.fast is True and dense.fast is False
    E, D = np.linspace(-150, 150, 7), np.linspace(-90, 90, 7)
    np.testing.assert_allclose(fast.surface(E, D), dense.surface(E, D), atol=320 / 2000)


def test_bad_input():
    with pytest.raises(ValueError, match="k_e"):
        thesis_flc(k_e=-1.0)
    with pytest.raises(ValueError, match="n_terms"):
        thesis_flc(n_terms=6)
    c = thesis_flc()
    c.reset(1)
    with pytest.raises(ValueError, match="NaN"):
        c.step(np.array([np.nan]), np.zeros(1), 1e-3)
    with pytest.raises(ValueError, match="dt"):
        c.step(np.zeros(1), np.zeros(1), 0.0)
    with pytest.raises(ValueError, match="one output"):
        FuzzyController(to_two_outputs())


def to_two_outputs():
    from lynxlab.fuzzy import MamdaniSystem, Rule
    s = thesis_flc_system()
    return MamdaniSystem(s.inputs, s.outputs + (s.outputs[0].__class__("u2", -1, 1, (
        s.outputs[0].terms[0].__class__("A", "trimf", (-1, 0, 1)),), check_coverage=False),),
        [Rule(r.antecedent, r.consequent + ("A",)) for r in s.rules])


def test_runs_in_run_ijc_and_matches_the_vectorised_path():
    from lynxlab.ijc import run_ijc

    res = run_ijc(thesis_flc(), t_end=0.3)
    assert res.stable and np.isfinite(res.u).all() and res.extra["U"].shape == res.u.shape
    # the per-sample kernel and the array path give the same run
    slow = thesis_flc()
    slow._engine._k2 = None
    res2 = run_ijc(slow, t_end=0.3)
    np.testing.assert_allclose(res.theta, res2.theta, atol=1e-9)


# --- hardening issue: no silent wrong answers -----------------------------------------
@pytest.mark.parametrize("u_limit", [-5.0, 0.0, float("nan"), float("inf"), "5"])
def test_thesis_flc_refuses_a_bad_u_limit(u_limit):
    # u_limit=-5 used to run "stable" and drive the joint the wrong way; nan gave NaN volts
    with pytest.raises((ValueError, TypeError), match="u_limit"):
        thesis_flc(u_limit=u_limit)


def test_flc_copies_its_scaling_arrays_and_rejects_misshaped_signals():
    k = np.array([50.0, 60.0])
    c = thesis_flc(k_e=k)
    k[0] = -1.0  # editing the caller's array must not change (or bypass) the gains
    assert c.k_e[0] == 50.0
    with pytest.raises(ValueError):
        c.k_e[0] = 1.0  # read-only
    c.reset(2)
    with pytest.raises(ValueError, match="shape"):
        c.step(np.zeros(3), np.zeros(3), 1e-3)
    with pytest.raises(ValueError, match="finite"):
        c.step(np.array([np.inf, 0.0]), np.zeros(2), 1e-3)
    assert np.all(np.isfinite(c.step(np.ones(2), np.zeros(2), 1e-3)))


_SYSTEMS = {}


def _one_joint_pair(defuzz, overlap, implication, **kw):
    key = (defuzz, overlap, implication)
    if key not in _SYSTEMS:
        _SYSTEMS[key] = thesis_flc_system(defuzz=defuzz, overlap=overlap,
                                          implication=implication)
    return [FuzzyController(_SYSTEMS[key], **kw) for _ in range(2)]


@settings(max_examples=40, deadline=None)
@given(defuzz=st.sampled_from(["centroid", "bisector", "mom", "som", "lom"]),
       overlap=st.sampled_from([1.0, 0.8, 1.3]), implication=st.sampled_from(["min", "prod"]),
       no_fire=st.sampled_from(["system", "hold"]),
       u_limit=st.sampled_from([None, 2.0, 40.0]),
       k_u=st.floats(0.05, 2.0), dt=st.sampled_from([1e-3, 2.5e-4, 0.02]),
       samples=st.lists(st.tuples(st.floats(-4.0, 4.0), st.floats(-4.0, 4.0)),
                        min_size=1, max_size=25))
def test_one_joint_float_path_is_the_array_path_bit_for_bit(defuzz, overlap, implication,
                                                            no_fire, u_limit, k_u, dt, samples):
    # one joint with (1,)-arrays runs on Python floats (FuzzyController._step1); a list
    # input takes the array path (_infer): voltages, signs of zero and telemetry identical
    a, b = _one_joint_pair(defuzz, overlap, implication, k_u=k_u, no_fire=no_fire,
                           u_limit=u_limit)
    assert a._one is not None
    for r, y in samples + [(1e9, 0.0), (0.0, 0.0), (0.3, 0.3 + 1e-9)]:
        ua = a.step(np.array([r]), np.array([y]), dt)
        ub = b.step([r], [y], dt)
        assert a._tele1 is not None and b._tele1 is None  # each went its own way
        assert type(ua) is np.ndarray and ua.shape == (1,) and ua.dtype == np.float64
        np.testing.assert_array_equal(ua, ub)
        assert np.signbit(ua) == np.signbit(ub)
        ta, tb = a.telemetry(), b.telemetry()
        assert ta.keys() == tb.keys()
        for k in ta:
            assert ta[k].shape == tb[k].shape == (1,) and ta[k].dtype == tb[k].dtype
            np.testing.assert_array_equal(ta[k], tb[k])


def test_one_joint_float_path_rejects_what_the_array_path_rejects():
    c = thesis_flc(overlap=1.3)
    c.reset(1)
    c.step(np.array([0.1]), np.zeros(1), 1e-3)
    with pytest.raises(ValueError, match="r"):
        c.step(np.array([np.nan]), np.zeros(1), 1e-3)
    with pytest.raises(ValueError, match="y"):
        c.step(np.zeros(1), np.array([np.inf]), 1e-3)
    with pytest.raises(ValueError, match="dt"):
        c.step(np.zeros(1), np.zeros(1), 0.0)
    big = thesis_flc(k_u=1e307)
    big.reset(1)
    with pytest.raises(ValueError, match="k_u"):
        big.step(np.array([1.0]), np.zeros(1), 1e-3)
