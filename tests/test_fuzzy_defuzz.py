"""Vectorised defuzzification against skfuzzy.defuzz, row by row."""

import numpy as np
import pytest
import skfuzzy

from lynxlab.fuzzy import defuzz as dz
from lynxlab.fuzzy.membership import trapmf, trimf

X = np.linspace(0, 1, 501)


def random_sets(n=40, seed=3):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        a, b = np.sort(rng.uniform(0, 1, 2))
        c, d = np.sort(rng.uniform(0, 1, 2))
        s1, s2 = rng.uniform(0.05, 1, 2)
        mf = np.maximum(np.minimum(s1, trimf(X, a, (a + b) / 2, b)),
                        np.minimum(s2, trapmf(X, c, c + (d - c) / 3, d - (d - c) / 3, d)))
        if mf.sum() == 0 or np.any(mf[1:-1] == 0) and method_gap(mf):
            continue
        out.append(mf)
    return np.array(out)


def method_gap(mf):
    # skfuzzy.bisector mis-accumulates area across an interior zero gap; keep sets without one
    nz = np.flatnonzero(mf > 0)
    return np.any(mf[nz[0]:nz[-1] + 1] == 0)


@pytest.mark.parametrize("method", sorted(dz.METHODS))
def test_matches_skfuzzy(method):
    sets = random_sets()
    ours = dz.defuzz(X, sets, method)
    ref = np.array([skfuzzy.defuzz(X, s, method) for s in sets])
    np.testing.assert_allclose(ours, ref, rtol=0, atol=1e-9)


def test_centroid_of_triangle_is_exact():
    # the centroid of a triangle (a, b, c) is (a + b + c) / 3, on any grid holding its vertices
    x = np.array([0.0, 0.2, 0.9, 1.0])
    assert dz.centroid(x, np.array([0, 1.0, 0, 0])) == pytest.approx((0 + 0.2 + 0.9) / 3)


def test_appendix_c2_style_set():
    # a clipped trapezoid plateau from 0.4 to 0.7: MOM/SOM/LOM as eq. (C.2)
    y = np.minimum(0.6, trapmf(X, 0.1, 0.4, 0.7, 1.0) * 1.5)
    assert dz.som(X, y) == pytest.approx(X[np.flatnonzero(y == y.max())[0]])
    assert dz.mom(X, y) == pytest.approx(0.5 * (dz.som(X, y) + dz.lom(X, y)))


def test_empty_set():
    z = np.zeros((2, X.size))
    with pytest.raises(ValueError, match="empty"):
        dz.centroid(X, z)
    np.testing.assert_array_equal(dz.defuzz(X, z, "bisector", empty=7.0), [7.0, 7.0])
    with pytest.raises(ValueError, match="method"):
        dz.defuzz(X, z[0], "median")
    with pytest.raises(ValueError, match="NaN"):
        dz.centroid(X, np.full(X.size, np.nan))


# --- hardening issue -------------------------------------------------------------------
@pytest.mark.parametrize("method", sorted(dz.METHODS))
def test_defuzz_refuses_negative_or_infinite_memberships(method):
    x = np.linspace(0, 1, 11)
    for bad in (-0.1, np.inf):
        mfx = trimf(x, 0, 0.5, 1)
        mfx[3] = bad
        with pytest.raises(ValueError, match="mfx"):
            dz.defuzz(x, mfx, method)
