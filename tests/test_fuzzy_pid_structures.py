"""Fuzzy PD / PI / PD + I structures and the Fig. 4.16 run."""

import numpy as np
import pytest

from lynxlab.fuzzy.flc import thesis_flc
from lynxlab.fuzzy.pid_structures import (
    FuzzyPDPlusI,
    FuzzyPI,
    fig_4_16,
    fuzzy_i_system,
    rule_counts,
)


def test_rule_counts():
    rc = rule_counts(7, 7, 7)
    vals = {k: v[0] for k, v in rc.items()}
    assert max(vals.values()) == 7**3 and min(vals.values()) == 14
    assert rule_counts(5, 3, 4)["fuzzy PD + fuzzy I (Fig. 4.17a)"][0] == 5 * 3 + 5
    with pytest.raises(ValueError, match="N2"):
        rule_counts(7, 0, 7)


def test_fuzzy_pi_integrates_the_fuzzy_pd_output():
    fpd = thesis_flc()
    fpi = FuzzyPI(fpd.system, k_e=fpd.k_e, k_de=fpd.k_de, k_u=2.0)
    fpd.reset(1)
    fpi.reset(1)
    dt, acc = 1e-3, 0.0
    for k in range(5):
        r, y = np.array([0.3]), np.array([0.01 * k])
        U = fpd.step(r, y, dt) / fpd.k_u
        acc += 2.0 * U * dt
        np.testing.assert_allclose(fpi.step(r, y, dt), acc)


def test_pd_plus_i_adds_the_integral():
    c = FuzzyPDPlusI(thesis_flc(), Ki=3.0)
    ref = thesis_flc()
    c.reset(1)
    ref.reset(1)
    u1 = c.step(np.array([0.2]), np.zeros(1), 0.01)
    np.testing.assert_allclose(u1, ref.step(np.array([0.2]), np.zeros(1), 0.01) + 3.0 * 0.2 * 0.01)
    cf = FuzzyPDPlusI(thesis_flc(), fuzzy_i=fuzzy_i_system(), k_ui=0.1)
    cf.reset(2)
    assert np.isfinite(cf.step(np.array([0.2, -0.1]), np.zeros(2), 0.01)).all()


def test_fig_4_16_shapes_and_pd_vs_pi():
    out = fig_4_16(t_end=1.5)
    assert out["fpd"].stable and out["fpi"].stable
    m_pd, m_pi = out["fpd_metrics"], out["fpi_metrics"]
    assert np.isfinite(m_pd.rise_time) and np.isfinite(m_pi.rise_time)
    # the integrating fuzzy PI overshoots far more than the fuzzy PD (Table C.2 is P-like in e)
    assert m_pi.overshoot_pct > m_pd.overshoot_pct


# --- hardening issue -------------------------------------------------------------------
@pytest.mark.parametrize("Ki", [float("nan"), float("inf"), "1"])
def test_fuzzy_pd_plus_i_refuses_a_bad_ki(Ki):
    with pytest.raises((ValueError, TypeError), match="Ki"):
        FuzzyPDPlusI(thesis_flc(), Ki=Ki)
