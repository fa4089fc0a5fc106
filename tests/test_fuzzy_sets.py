"""Set operations (eqs. 4.3-4.13): laws checked with hypothesis."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from lynxlab.fuzzy import sets

mu = arrays(np.float64, 17, elements=st.floats(0, 1))


@settings(derandomize=True, max_examples=80, deadline=None)
@given(mu, mu)
def test_de_morgan_and_bounds(a, b):
    np.testing.assert_allclose(sets.complement(sets.union(a, b)),
                               sets.intersection(sets.complement(a), sets.complement(b)))
    assert sets.is_subset(sets.intersection(a, b), sets.union(a, b))
    assert sets.is_subset(sets.algebraic_product(a, b), sets.intersection(a, b))
    np.testing.assert_allclose(sets.complement(sets.complement(a)), a, atol=1e-12)


def test_cartesian_and_composition():
    a = np.array([0.2, 1.0, 0.5])
    b = np.array([0.3, 0.9])
    R = sets.cartesian_product(a, b)
    assert R.shape == (3, 2) and R[1, 1] == 0.9 and R[0, 1] == 0.2
    P = sets.cartesian_product(a, b, op="prod")
    assert P[2, 0] == pytest.approx(0.15)
    # composing the (normal) A with A x B gives back B (max-min)
    np.testing.assert_allclose(sets.compose(a, R), b)
    assert sets.is_null(np.zeros(4)) and not sets.is_null(a)
    assert sets.height(a) == 1.0 and sets.is_normal(a)
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        sets.union(a, a + 1)
