"""The coupled plant (lynxlab.dynamics.coupled): decoupled limit, order, controllers."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lynxlab import thesis
from lynxlab.dynamics import (
    LYNX6_ARM,
    LinkInertia,
    RigidArm,
    coupled_rhs,
    geared_motor,
    simulate_coupled,
)
from lynxlab.engine import LoadStep, OpenLoop
from lynxlab.fuzzy import thesis_flc
from lynxlab.ijc import course_pid, run_ijc
from lynxlab.motor import LYNX6_MOTORS, THESIS_MOTOR
from lynxlab.results import fsc_controller
from lynxlab.sliding_mode import SlidingModeController

MOTORS = list(LYNX6_MOTORS)
TARGET = np.deg2rad(thesis.DESIRED_DEG)
ZERO_ARM = RigidArm(LYNX6_ARM.robot, [LinkInertia(0.0, np.zeros(3), np.zeros((3, 3)))] * 5,
                    g0=0.0)


@pytest.mark.parametrize("make", [course_pid, thesis_flc])
def test_a_massless_arm_without_gravity_is_the_independent_joint_engine(make):
    loads = [LoadStep(1.0, -0.5, joint=1), LoadStep(1.5, 0.2, joint=2)]
    ref = run_ijc(make(), t_end=2.0, loads=loads)
    res = simulate_coupled(ZERO_ARM, MOTORS, make(), TARGET, t_end=2.0, loads=loads)
    # The two engines order their floating-point operations differently (the independent
    # engine advances per-joint blocks); a PID keeps the difference at round-off, the FLC's
    # piecewise surface can amplify it to ~1e-8 rad near a kink. A coupling term left in
    # would show as mrad-to-degrees, far above either bound.
    atol = 1e-12 if make is course_pid else 1e-6
    for name in ("theta", "omega", "i_a", "u", "e", "d"):
        scale = 1.0 if name in ("theta", "e", "d") else 1e3
        np.testing.assert_allclose(getattr(res, name), getattr(ref, name), rtol=0,
                                   atol=atol * scale, err_msg=name)
    assert res.completed and ref.completed and res.stable == ref.stable
    assert res.t.shape == ref.t.shape


def _rk4_reference(motors, u, t_end, h=1e-4):
    # RK4 at 10 kHz: h times the fastest pole (2300 1/s) is 0.23, error ~1e-9 rad
    f = coupled_rhs(LYNX6_ARM, motors)
    x, d = np.zeros(15), np.zeros(5)
    for _ in range(int(round(t_end / h))):
        k1 = f(x, u, d)
        k2 = f(x + h / 2 * k1, u, d)
        k3 = f(x + h / 2 * k2, u, d)
        k4 = f(x + h * k3, u, d)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x[5:10]


def test_the_scheme_is_second_order_against_a_fine_rk4():
    u = np.array([0.5, 1.0, -0.5, 0.3, 0.2])
    qref = _rk4_reference(MOTORS, u, 0.2)
    err = [np.abs(simulate_coupled(LYNX6_ARM, MOTORS, OpenLoop(u), np.zeros(5), t_end=0.2,
                                   dt=dt).theta[-1] - qref).max() for dt in (2e-3, 1e-3)]
    assert err[1] < 2e-4  # rad, at 1 kHz
    assert err[0] / err[1] > 3.0  # ~4 for second order, ~2 for first


def test_substeps_converge_to_the_same_answer():
    u = np.array([0.5, 1.0, -0.5, 0.3, 0.2])
    qref = _rk4_reference(MOTORS, u, 0.1)
    err = [np.abs(simulate_coupled(LYNX6_ARM, MOTORS, OpenLoop(u), np.zeros(5), t_end=0.1,
                                   substeps=s).theta[-1] - qref).max() for s in (1, 8)]
    assert err[1] < err[0] / 30  # 64 for second order


def test_numeric_and_compiled_paths_agree():
    kw = dict(t_end=0.3, theta0=[0.1, 0.2, -0.3, 0.4, 0.5])
    a = simulate_coupled(LYNX6_ARM, MOTORS, course_pid(), TARGET, **kw)
    b = simulate_coupled(LYNX6_ARM, MOTORS, course_pid(), TARGET, dynamics="numeric", **kw)
    np.testing.assert_allclose(a.theta, b.theta, atol=1e-10)


@pytest.mark.parametrize("make", [
    course_pid, thesis_flc, lambda: fsc_controller(LYNX6_MOTORS),
    lambda: SlidingModeController(LYNX6_MOTORS)], ids=["PID", "FLC", "FSC", "SMC"])
def test_every_course_controller_runs_unchanged(make):
    # the thesis's motors let the base pass its stop at 0.19 s: no limit check here
    res = simulate_coupled(LYNX6_ARM, MOTORS, make(), TARGET, t_end=0.2, joint_limits=False)
    assert res.theta.shape == (201, 5) and np.all(np.isfinite(res.theta))
    assert np.all(np.isfinite(res.extra["tau_arm"][:-1]))


def test_the_arm_torque_at_rest_is_minus_gravity():
    # a geared arm held by a PID at home: after 2 s at rest the drive holds g(q)
    motors = [geared_motor(THESIS_MOTOR, 200.0)] * 4 + [MOTORS[4]]
    res = simulate_coupled(LYNX6_ARM, motors, course_pid(motors), np.zeros(5), t_end=2.0)
    q = res.theta[-2]
    np.testing.assert_allclose(res.extra["tau_arm"][-2], -LYNX6_ARM.gravity(q), atol=1e-6)
    np.testing.assert_allclose(res.extra["tau_gravity"][-2], -LYNX6_ARM.gravity(q),
                               atol=1e-12)


def test_geared_motor_keeps_the_poles_and_divides_the_gain():
    m = geared_motor(THESIS_MOTOR, 40.0)
    np.testing.assert_allclose(np.sort(m.poles().real), np.sort(THESIS_MOTOR.poles().real),
                               rtol=1e-9, atol=1e-9)
    n0, _ = THESIS_MOTOR.position_coeffs()
    n1, d1 = m.position_coeffs()
    assert (n1[0] / d1[0]) == pytest.approx(n0[0] / THESIS_MOTOR.char_poly()[0] / 40.0)


@pytest.mark.parametrize("kw, exc", [
    (dict(arm="arm"), TypeError), (dict(plants=MOTORS[:4]), ValueError),
    (dict(dt=0.0), ValueError), (dict(substeps=0), ValueError),
    (dict(dynamics="fast"), ValueError), (dict(theta0=[np.nan] * 5), ValueError),
    (dict(reference=np.zeros(4)), ValueError), (dict(controller=object()), TypeError),
])
def test_bad_arguments_are_refused(kw, exc):
    args = dict(arm=LYNX6_ARM, plants=MOTORS, controller=course_pid(), reference=TARGET)
    args.update(kw)
    with pytest.raises(exc):
        simulate_coupled(args.pop("arm"), args.pop("plants"), args.pop("controller"),
                         args.pop("reference"), t_end=0.01, **args)


def test_a_wrong_shaped_controller_output_is_refused():
    with pytest.raises(ValueError, match="shape"):
        simulate_coupled(LYNX6_ARM, MOTORS, _Bad(),
                         TARGET, t_end=0.01)


class _Bad:
    def reset(self, n):
        pass

    def step(self, r, y, dt):
        return np.zeros(3)


@settings(max_examples=60, deadline=None)  # the first example derives the model
@given(st.lists(st.floats(-7.0, 7.0), min_size=5, max_size=5),
       st.lists(st.floats(-50.0, 50.0), min_size=5, max_size=5))
def test_the_one_state_evaluator_is_the_models_mass_bias_bit_for_bit(q, qd):
    # the simulation's per-state path (one buffer, the factors multiplied in np.prod's
    # order) must give the compiled model's numbers exactly, not merely close
    from lynxlab.dynamics.coupled import _OneState
    from lynxlab.symbolic.lagrange import lagrange_model

    model = lagrange_model(LYNX6_ARM)
    fast = _OneState(model)
    q, qd = np.array(q), np.array(qd)
    for got, want in zip(fast(q, qd), model.mass_bias(q, qd), strict=True):
        np.testing.assert_array_equal(got, want)
    M, h, g = fast(q, qd)
    fast(q + 1.0, -qd)  # a later call must not change what an earlier one returned
    for got, want in zip((M, h, g), model.mass_bias(q, qd), strict=True):
        np.testing.assert_array_equal(got, want)
    batch = np.stack([q, q + 0.5])  # a batch falls back to the model itself
    for got, want in zip(fast(batch, np.stack([qd, qd])),
                         model.mass_bias(batch, np.stack([qd, qd])), strict=True):
        np.testing.assert_array_equal(got, want)


@settings(max_examples=50, deadline=None)
@given(st.integers(0, 2 ** 32 - 1), st.floats(1e-6, 1e6))
def test_the_one_system_solver_is_numpys_solve_bit_for_bit(seed, scale):
    # the simulation calls LAPACK's gesv gufunc directly (no per-call argument checks)
    from lynxlab.dynamics.coupled import _solve

    rng = np.random.default_rng(seed)
    a = np.eye(5) + scale * rng.normal(size=(5, 5))
    b = rng.normal(size=5)
    np.testing.assert_array_equal(_solve(a, b), np.linalg.solve(a, b))


def test_the_one_system_solver_refuses_a_singular_matrix_as_numpy_does():
    from lynxlab.dynamics.coupled import _solve

    with pytest.raises(np.linalg.LinAlgError, match="Singular"):
        _solve(np.ones((5, 5)), np.ones(5))
