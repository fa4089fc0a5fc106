"""Laws of the polynomial joint trajectories."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lynxlab.trajectory import JointTrajectory, cubic, quintic

angles = st.lists(st.floats(-3.0, 3.0), min_size=1, max_size=5)
durations = st.floats(0.05, 5.0)


@settings(max_examples=200, derandomize=True, deadline=None)
@given(angles, angles, durations, st.sampled_from([cubic, quintic]))
def test_boundary_conditions_and_hold(q0, qf, T, make):
    n = min(len(q0), len(qf))
    q0, qf = np.array(q0[:n]), np.array(qf[:n])
    tr = make(q0, qf, T)
    np.testing.assert_allclose(tr.position(0.0), q0, atol=1e-12)
    np.testing.assert_allclose(tr.position(T), qf, atol=1e-12)
    np.testing.assert_allclose(tr.position(T + 1.0), qf, atol=1e-12)
    np.testing.assert_allclose(tr.position(-1.0), q0, atol=1e-12)
    np.testing.assert_allclose(tr.velocity(np.array([0.0, T])), 0.0, atol=1e-12)
    # rest-to-rest moves never leave the segment between q0 and qf
    t = np.linspace(0, T, 101)
    q = tr.position(t)
    lo, hi = np.minimum(q0, qf), np.maximum(q0, qf)
    assert np.all(q >= lo - 1e-12) and np.all(q <= hi + 1e-12)


@settings(max_examples=100, derandomize=True, deadline=None)
@given(angles, durations, st.sampled_from([cubic, quintic]))
def test_velocity_and_acceleration_are_derivatives(qf, T, make):
    qf = np.array(qf)
    tr = make(np.zeros_like(qf), qf, T)
    t = np.linspace(0.05 * T, 0.95 * T, 37)
    h = 1e-6 * T
    fd_v = (tr.position(t + h) - tr.position(t - h)) / (2 * h)
    fd_a = (tr.velocity(t + h) - tr.velocity(t - h)) / (2 * h)
    scale = 1.0 + np.abs(qf)
    np.testing.assert_allclose(fd_v / scale, tr.velocity(t) / scale, atol=1e-5 / T)
    np.testing.assert_allclose(fd_a / scale, tr.acceleration(t) / scale, atol=1e-3 / T**2)


def test_peak_velocity_matches_the_sampled_maximum():
    for make in (cubic, quintic):
        tr = make([0.0, 0.0], [1.0, -2.0], 2.0)
        t = np.linspace(0, 2.0, 20001)
        np.testing.assert_allclose(np.abs(tr.velocity(t)).max(axis=0), tr.peak_velocity(),
                                   rtol=1e-6)


def test_quintic_starts_with_zero_acceleration_cubic_does_not():
    q = quintic([0.0], [1.0], 1.0)
    c = cubic([0.0], [1.0], 1.0)
    assert abs(q.acceleration(1e-9)[0]) < 1e-6
    assert c.acceleration(1e-9)[0] == pytest.approx(6.0, rel=1e-6)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(q0=[0.0], qf=[1.0], T=0.0), "T"),
        (dict(q0=[0.0], qf=[1.0], T=np.nan), "T"),
        (dict(q0=[0.0, 1.0], qf=[1.0], T=1.0), "same shape"),
        (dict(q0=[np.nan], qf=[1.0], T=1.0), "q0"),
        (dict(q0=[0.0], qf=[1.0], T=1.0, kind="linear"), "kind"),
    ],
)
def test_bad_input_is_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        JointTrajectory(**kwargs)


# --- hardening issue -------------------------------------------------------------------
def test_trajectory_copies_its_end_points():
    q0, qf = np.zeros(2), np.ones(2)
    tr = cubic(q0, qf, 1.0)
    qf[0] = 100.0
    assert tr.position(1.0)[0] == 1.0
    with pytest.raises(ValueError):
        tr.q0[0] = 5.0
