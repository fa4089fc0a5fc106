"""The Sec. 4.3.3 worked example: the thesis's arithmetic and the true centroids."""

import numpy as np
import pytest

from lynxlab import thesis
from lynxlab.fuzzy.examples import example_system, worked_example
from lynxlab.fuzzy.skfuzzy_bridge import to_skfuzzy

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")
EX = thesis.SECTION_4_3_3


def test_memberships_from_stated_peaks():
    w = worked_example()
    (_, a2, a3), (_, b2, b3) = EX["peaks"][0], EX["peaks"][1]
    x1, x2 = EX["x1"], EX["x2"]
    mu = w["memberships_ours"]
    assert mu["A2"] == pytest.approx((a3 - x1) / (a3 - a2))
    assert mu["B2"] == pytest.approx((b3 - x2) / (b3 - b2))
    assert mu["B2"] + mu["B3"] == pytest.approx(1.0)
    # x1's memberships agree with the thesis, x2's do not (1/3 and 2/3, not 0.18 and 0.82)
    assert mu["A2"] == pytest.approx(EX["mu"]["A2"]) and mu["A3"] == pytest.approx(EX["mu"]["A3"])
    assert abs(mu["B2"] - EX["mu"]["B2"]) > 0.1


def test_thesis_arithmetic_is_self_consistent():
    w = worked_example()
    for name in ("mamdani", "larsen"):
        d = w[name]
        np.testing.assert_allclose(d["weights_from_thesis_mu"], d["weights_thesis_printed"])
        assert d["peak_average_thesis_mu"] == pytest.approx(d["peak_average_thesis_printed"],
                                                            abs=6e-4)


def test_true_centroids():
    w = worked_example()
    sk = to_skfuzzy(example_system("min").structure())
    assert w["mamdani"]["centroid_exact"] == pytest.approx(sk.compute_one(EX["x1"], EX["x2"])[0],
                                                           abs=1e-6)
    # Larsen, by direct numerical integration of the aggregated set
    s = example_system("prod", resolution=200001)
    (u, agg), = s.aggregate(EX["x1"], EX["x2"])
    ref = np.trapezoid(agg * u, u) / np.trapezoid(agg, u)
    assert w["larsen"]["centroid_exact"] == pytest.approx(ref, abs=1e-6)
    assert w["mamdani"]["centroid_dense"] == pytest.approx(w["mamdani"]["centroid_exact"], abs=1e-4)
