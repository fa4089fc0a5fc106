"""Monte Carlo motor-parameter perturbation."""

import dataclasses
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from lynxlab import ijc, robustness
from lynxlab.motor import LYNX6_MOTORS


def test_zero_spread_gives_the_nominal_motors():
    (sample,) = robustness.perturbed_motors(spread=0.0, n_samples=1)
    assert sample == LYNX6_MOTORS


def test_factors_stay_in_the_band_are_seeded_and_keep_kt_equal_kb_ratio():
    a = robustness.perturbed_motors(spread=0.3, n_samples=10, seed=7)
    b = robustness.perturbed_motors(spread=0.3, n_samples=10, seed=7)
    c = robustness.perturbed_motors(spread=0.3, n_samples=10, seed=8)
    assert a == b and a != c
    for sample in a:
        for nominal, m in zip(LYNX6_MOTORS, sample, strict=True):
            for p in robustness.PARAMETERS:
                f = getattr(m, p) / getattr(nominal, p)
                assert 0.7 - 1e-12 <= f <= 1.3 + 1e-12, p
            assert m.Kt / nominal.Kt == pytest.approx(m.Kb / nominal.Kb)
            assert m.gr == nominal.gr


@pytest.mark.parametrize("kwargs, match", [
    (dict(spread=-0.1), "spread"), (dict(spread=np.nan), "spread"), (dict(spread=1.5), "spread"),
    (dict(n_samples=0), "n_samples"), (dict(n_samples=2.5), "n_samples"),
])
def test_bad_arguments_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        robustness.perturbed_motors(**kwargs)


def test_monte_carlo_on_nominal_motors_reproduces_the_nominal_run():
    sets = robustness.perturbed_motors(spread=0.0, n_samples=2)
    mc = robustness.monte_carlo(ijc.course_pid, sets, t_end=1.0)
    nominal = ijc.ijc_metrics(ijc.run_ijc(ijc.course_pid(), t_end=1.0))
    for row in range(2):
        np.testing.assert_allclose(mc.overshoot_pct[row], [m.overshoot_pct for m in nominal])
        np.testing.assert_allclose(mc.rise_time[row], [m.rise_time for m in nominal])
    assert mc.stable.all()
    s = mc.summary()
    assert s["unstable_runs"] == 0
    med, p95, worst = s["overshoot_pct"]
    assert med <= p95 <= worst


def test_a_wider_spread_widens_the_overshoot_range():
    narrow = robustness.monte_carlo(ijc.course_pid, robustness.perturbed_motors(
        spread=0.02, n_samples=6, seed=1), t_end=1.0)
    wide = robustness.monte_carlo(ijc.course_pid, robustness.perturbed_motors(
        spread=0.4, n_samples=6, seed=1), t_end=1.0)
    rng = lambda a: np.nanmax(a[:, 0]) - np.nanmin(a[:, 0])  # noqa: E731
    assert rng(wide.overshoot_pct) > rng(narrow.overshoot_pct)
    assert dataclasses.is_dataclass(wide)


@given(st.integers(0, 2 ** 32 - 1), st.integers(1, 30), st.integers(1, 3),
       st.floats(0.0, 1.0), st.sampled_from([(5.0, 95.0), (0.0, 100.0), (2.5, 97.5),
                                             (50.0, 50.5)]))
def test_nan_spread_is_numpys_nanpercentile_bit_for_bit(seed, trials, n, nan_share, q):
    # the bootstrap's NaN-aware spread is vectorised: it must stay np.nanpercentile's
    # numbers exactly (ties, single measured values and all-NaN slices included)
    rng = np.random.default_rng(seed)
    a = np.round(rng.normal(size=(4, trials, n)), int(rng.integers(0, 4)))
    a[rng.random(a.shape) < nan_share] = np.nan
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "All-NaN slice", RuntimeWarning)
        lo, hi = np.nanpercentile(a, list(q), axis=1)
    np.testing.assert_array_equal(robustness._nan_spread(a, *q, axis=1), hi - lo)


def test_spread_ci_with_unmeasured_trials_is_the_nanpercentile_bootstrap():
    # the interval of figures with NaN (unstable trials) against numpy's own route
    rng = np.random.default_rng(3)
    a = rng.normal(size=(60, 2))
    a[rng.random(a.shape) < 0.2] = np.nan
    ci = robustness.spread_ci(a, n_boot=200, seed=5)
    idx = np.random.default_rng(5).integers(0, 60, size=(200, 60))
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "All-NaN slice", RuntimeWarning)
        lo, hi = np.nanpercentile(a[idx], [5.0, 95.0], axis=1)
    alpha = 100.0 * (1.0 - 0.95) / 2.0  # spread_ci's own level arithmetic
    blo, bhi = np.nanpercentile(hi - lo, [alpha, 100.0 - alpha], axis=0)
    np.testing.assert_array_equal(ci.low, blo)
    np.testing.assert_array_equal(ci.high, bhi)
