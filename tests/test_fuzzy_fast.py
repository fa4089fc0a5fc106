"""The exact fast path against a dense reference on a 201 x 201 grid (the 1e-3 criterion)."""

import numpy as np
import pytest

from lynxlab import thesis
from lynxlab.fuzzy.fast import FastMamdani
from lynxlab.fuzzy.flc import thesis_flc_system
from lynxlab.fuzzy.skfuzzy_bridge import to_skfuzzy

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

(ELO, EHI), (DLO, DHI), (ULO, UHI) = (thesis.FLC_UNIVERSES[k] for k in ("e", "de", "u"))
SPAN = UHI - ULO
# 201 x 201 over 1.25x the universes: out-of-range inputs and the no-fire regions included
EG = np.linspace(1.25 * ELO, 1.25 * EHI, 201)
DG = np.linspace(1.25 * DLO, 1.25 * DHI, 201)
E, D = np.meshgrid(EG, DG, indexing="ij")


def dense(system, E, D, chunk=201):
    out = np.empty(E.shape)
    for i in range(0, E.shape[0]):
        out[i] = system.evaluate(E[i], D[i])[0]
    return out


@pytest.mark.parametrize("implication", ["min", "prod"])
def test_grid_against_dense_reference(implication):
    # reference: the dense-universe system at 8001 samples (dx = 0.04); its own error
    # is below 1e-4 of the span (checked against its 4001-sample version below)
    ref_sys = thesis_flc_system(implication=implication, resolution=8001)
    fast = FastMamdani(thesis_flc_system(implication=implication))
    u_fast = fast.evaluate(E, D)[0]
    u_ref = dense(ref_sys, E, D)
    err = np.abs(u_fast - u_ref).max() / SPAN
    assert err <= 1e-3
    # the grid really holds no-fire points and out-of-range points
    fires = ref_sys.fires(E, D)[..., 0]
    assert (~fires).sum() > 100
    assert (np.abs(E) > EHI).any() and (np.abs(D) > DHI).any()
    assert np.all(np.isfinite(u_fast))


def test_dense_reference_converges_to_fast():
    fast = FastMamdani(thesis_flc_system())
    rng = np.random.default_rng(5)
    e, d = rng.uniform(-200, 200, 400), rng.uniform(-125, 125, 400)
    u = fast.evaluate(e, d)[0]
    errs = [np.abs(thesis_flc_system(resolution=r).evaluate(e, d)[0] - u).max()
            for r in (501, 2001, 8001)]
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] / SPAN < 1e-4


def test_against_skfuzzy_sample():
    system = thesis_flc_system(resolution=2001)
    sk = to_skfuzzy(system.structure())
    rng = np.random.default_rng(7)
    idx = rng.choice(E.size, 100, replace=False)
    e, d = E.ravel()[idx], D.ravel()[idx]
    u_sk = sk.evaluate(e, d)[0]
    u_fast = FastMamdani(system).evaluate(e, d)[0]
    assert np.abs(u_sk - u_fast).max() / SPAN <= 1e-3


@pytest.mark.parametrize("implication", ["min", "prod"])
def test_closed_form_equals_candidate_points(implication):
    s = thesis_flc_system(implication=implication)
    a = FastMamdani(s).evaluate(E, D)[0]
    b = FastMamdani(s, force_generic=True).evaluate(E, D)[0]
    np.testing.assert_allclose(a, b, atol=1e-9)


def test_generic_path_for_overlapping_terms():
    s = thesis_flc_system(overlap=1.4, resolution=8001)
    f = FastMamdani(s)
    assert f._ruspini[0] is None and f._cells is None
    e, d = E[::10, ::10], D[::10, ::10]
    ref = dense(s, e, d)
    assert np.abs(f.evaluate(e, d)[0] - ref).max() / SPAN <= 1e-3


def test_rejects_what_it_cannot_do_exactly():
    with pytest.raises(ValueError, match="centroid"):
        FastMamdani(thesis_flc_system(defuzz="mom"))
    f = FastMamdani(thesis_flc_system())
    with pytest.raises(ValueError, match="NaN"):
        f.evaluate(np.nan, 0.0)


@pytest.mark.parametrize("implication", ["min", "prod"])
def test_scalar_loop_equals_vectorised(implication):
    f = FastMamdani(thesis_flc_system(implication=implication))
    e, d = E.ravel()[::97], D.ravel()[::97]
    one = np.array([f.evaluate(e[i:i + 1], d[i:i + 1])[0][0] for i in range(e.size)])
    np.testing.assert_array_equal(one, f.evaluate(e, d)[0])
    with pytest.raises(ValueError, match="'de' contains NaN"):
        f.evaluate(0.0, np.nan)


@pytest.mark.parametrize("implication", ["min", "prod"])
def test_eval2_kernel_equals_vectorised(implication):
    f = FastMamdani(thesis_flc_system(implication=implication))
    e, d = E.ravel()[::37], D.ravel()[::37]
    S = f.term_strengths(e, d)[0]
    ref = f._centroid(0, S)
    got = [f.eval2_fired(a, b) for a, b in zip(e.tolist(), d.tolist(), strict=True)]
    np.testing.assert_allclose([g[0] for g in got], ref, atol=1e-9)
    assert [g[1] for g in got] == (S.max(-1) > 0).tolist()
    with pytest.raises(ValueError, match="NaN"):
        f.eval2(np.nan, 0.0)
