"""Tests of lynxlab.kinematics: DH FK, frames, Jacobian, Euler angles, input checks."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from lynxlab import thesis
from lynxlab.kinematics import (
    LYNX6,
    DHLink,
    DHRobot,
    check_rotation,
    rot_zyz,
    zyz_euler,
)

RNG_SEED = 20240611
angles = st.floats(-math.pi, math.pi, allow_nan=False, allow_infinity=False)


def random_q(rng, robot, size=()):
    lo, hi = robot.qlim
    return rng.uniform(lo, hi, size=size + (robot.n,))


def reference_fk(robot, q):
    """Independent FK: Rot(z) Trans(z) Trans(x) Rot(x) as four separate matrices (Eq. 2.6)."""
    T = np.eye(4)
    for lk, qi in zip(robot.links, q, strict=True):
        th = qi + lk.offset
        Rz = np.eye(4)
        Rz[:3, :3] = Rotation.from_euler("z", th).as_matrix()
        Tz = np.eye(4)
        Tz[2, 3] = lk.d
        Tx = np.eye(4)
        Tx[0, 3] = lk.a
        Rx = np.eye(4)
        Rx[:3, :3] = Rotation.from_euler("x", lk.alpha).as_matrix()
        T = T @ Rz @ Tz @ Tx @ Rx
    return T


def test_table_6_2_in_metres():
    for lk, row in zip(LYNX6.links, thesis.TABLE_6_2, strict=True):
        assert lk.a == pytest.approx(row["a_cm"] / 100)
        assert lk.d == pytest.approx(row["d_cm"] / 100)
        assert lk.alpha == pytest.approx(math.radians(row["alpha_deg"]))


def test_limits_admit_thesis_poses():
    assert LYNX6.within_limits(np.radians(thesis.HOME_DEG))
    assert LYNX6.within_limits(np.radians(thesis.DESIRED_DEG))


def test_fk_matches_independent_product():
    rng = np.random.default_rng(RNG_SEED)
    for q in random_q(rng, LYNX6, (50,)):
        np.testing.assert_allclose(LYNX6.fk(q), reference_fk(LYNX6, q), atol=1e-14)


def test_home_pose_geometry():
    # at home the arm is stretched along x0 and the tool axis z5 points up (Table 6.2)
    T = LYNX6.fk(np.zeros(5))
    np.testing.assert_allclose(
        T[:3, 3], [LYNX6.a2 + LYNX6.a3 + LYNX6.a4, 0.0, LYNX6.d1 + LYNX6.d5], atol=1e-15
    )
    np.testing.assert_allclose(T[:3, 2], [0, 0, 1], atol=1e-15)


def test_batched_fk_equals_loop():
    rng = np.random.default_rng(RNG_SEED)
    Q = random_q(rng, LYNX6, (3, 7))
    T = LYNX6.fk(Q)
    F = LYNX6.fk_all(Q)
    J = LYNX6.jacobian(Q)
    assert T.shape == (3, 7, 4, 4) and F.shape == (3, 7, 6, 4, 4) and J.shape == (3, 7, 6, 5)
    for i in range(3):
        for j in range(7):
            np.testing.assert_allclose(T[i, j], LYNX6.fk(Q[i, j]), atol=1e-15)
            np.testing.assert_allclose(F[i, j], LYNX6.fk_all(Q[i, j]), atol=1e-15)
            np.testing.assert_allclose(J[i, j], LYNX6.jacobian(Q[i, j]), atol=1e-15)


def test_fk_all_frames():
    rng = np.random.default_rng(RNG_SEED)
    q = random_q(rng, LYNX6)
    F = LYNX6.fk_all(q)
    np.testing.assert_array_equal(F[0], np.eye(4))
    np.testing.assert_allclose(F[-1], LYNX6.fk(q), atol=1e-15)
    for i, lk in enumerate(LYNX6.links):
        np.testing.assert_allclose(F[i + 1], F[i] @ lk.A(q[i]), atol=1e-15)


def _fd_jacobian(robot, q, h=1e-6):
    J = np.zeros((6, robot.n))
    for i in range(robot.n):
        dq = np.zeros(robot.n)
        dq[i] = h
        Tp, Tm = robot.fk(q + dq), robot.fk(q - dq)
        J[:3, i] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        dR = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h)
        W = dR @ robot.fk(q)[:3, :3].T  # skew(omega)
        J[3:, i] = [W[2, 1], W[0, 2], W[1, 0]]
    return J


@pytest.mark.parametrize(
    "robot",
    [
        LYNX6,
        DHRobot(
            (DHLink(0.1, 0.3, 0.2, offset=0.4), DHLink(0.3, -1.1, 0.0),
             DHLink(0.0, 1.5708, 0.15), DHLink(0.2, 0.0, -0.05)),
            name="skew4",
        ),
    ],
)
def test_jacobian_against_finite_differences(robot):
    rng = np.random.default_rng(RNG_SEED)
    for q in random_q(rng, robot, (20,)):
        np.testing.assert_allclose(robot.jacobian(q), _fd_jacobian(robot, q), atol=1e-8)


def test_jacobian_rank_drops_when_stretched():
    # q3 = 0 (arm stretched) is a singularity: rank 4 instead of 5
    q = np.array([0.3, 0.4, 0.0, 0.2, 0.1])
    assert np.linalg.matrix_rank(LYNX6.jacobian(q), tol=1e-10) == 4
    q[2] = 0.7
    assert np.linalg.matrix_rank(LYNX6.jacobian(q), tol=1e-10) == 5


# -- Euler angles -------------------------------------------------------------------------
@settings(max_examples=300, derandomize=True, deadline=None)
@given(angles, st.floats(0.0, math.pi), angles)
def test_rot_zyz_matches_scipy_intrinsic_zyz(a, b, g):
    np.testing.assert_allclose(
        rot_zyz(a, b, g), Rotation.from_euler("ZYZ", [a, b, g]).as_matrix(), atol=1e-14
    )


@settings(max_examples=500, derandomize=True, deadline=None)
@given(angles, st.one_of(st.floats(0.0, math.pi), st.sampled_from([0.0, math.pi])), angles,
       st.sampled_from([1, -1]))
def test_zyz_round_trip(a, b, g, branch):
    R = rot_zyz(a, b, g)
    al, be, ga = zyz_euler(R, branch=branch)
    np.testing.assert_allclose(rot_zyz(al, be, ga), R, atol=1e-12)
    assert branch * be >= 0
    if 1e-6 < b < math.pi - 1e-6 and branch == 1:
        for x, y in ((al, a), (be, b), (ga, g)):
            assert abs((x - y + math.pi) % (2 * math.pi) - math.pi) < 1e-9


def test_zyz_batched():
    R = Rotation.random(10, random_state=1).as_matrix()
    al, be, ga = zyz_euler(R)
    assert al.shape == (10,)
    np.testing.assert_allclose(rot_zyz(al, be, ga), R, atol=1e-12)


def test_rotation_checks():
    with pytest.raises(ValueError, match="orthonormal"):
        zyz_euler(np.diag([1.0, 2.0, 1.0]))
    with pytest.raises(ValueError, match="reflection"):
        check_rotation(np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(ValueError, match="shape"):
        check_rotation(np.eye(4))
    with pytest.raises(ValueError, match="finite"):
        rot_zyz(float("nan"), 0, 0)
    with pytest.raises(ValueError, match="branch"):
        zyz_euler(np.eye(3), branch=0)


# -- input validation ---------------------------------------------------------------------
def test_check_q_errors():
    with pytest.raises(ValueError, match="finite"):
        LYNX6.fk([0, 0, float("nan"), 0, 0])
    with pytest.raises(ValueError, match="finite"):
        LYNX6.jacobian([0, 0, 0, float("inf"), 0])
    with pytest.raises(ValueError, match=r"shape \(5,\)"):
        LYNX6.fk([0, 0, 0])
    with pytest.raises(ValueError, match="shape"):
        LYNX6.fk(0.0)
    with pytest.raises(TypeError, match="joint angles"):
        LYNX6.fk(["a", "b", "c", "d", "e"])
    out = LYNX6.check_q([1, 2, 3, 4, 5])
    assert out.dtype == float and out.shape == (5,)


def test_within_limits_and_violations():
    q = np.radians([0, -40, 0, 0, 0])
    assert not LYNX6.within_limits(q)
    (msg,) = LYNX6.limit_violations(q)
    assert "q2 (shoulder)" in msg
    Q = np.stack([np.zeros(5), q])
    np.testing.assert_array_equal(LYNX6.within_limits(Q), [True, False])


def test_dhlink_validation():
    with pytest.raises(ValueError, match="qmin <= qmax"):
        DHLink(0, 0, 0, qmin=1.0, qmax=0.0)
    with pytest.raises(ValueError, match="finite"):
        DHLink(float("nan"), 0, 0)
    with pytest.raises(TypeError, match="real number"):
        DHLink("x", 0, 0)
    with pytest.raises(TypeError, match="DHLink"):
        DHRobot((1, 2))
    with pytest.raises(ValueError, match="at least one"):
        DHRobot(())


def test_robot_is_frozen():
    with pytest.raises(AttributeError):
        LYNX6.name = "x"
    with pytest.raises(AttributeError):
        LYNX6.links[0].a = 1.0
