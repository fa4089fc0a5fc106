"""Model-based control on the coupled arm: the stability arguments hold in simulation."""

import numpy as np
import pytest

from lynxlab import thesis
from lynxlab.dynamics import (
    LYNX6_ARM,
    ComputedTorque,
    ModelFeedforward,
    PDGravity,
    geared_motor,
    lynx6_servo_motors,
    simulate_coupled,
)
from lynxlab.ijc import course_pid
from lynxlab.motor import THESIS_MOTOR
from lynxlab.trajectory import quintic

TARGET = np.radians(thesis.DESIRED_DEG)


def _motors(gr):
    m = geared_motor(THESIS_MOTOR, gr)
    return (m, m.parallel(2), m, m, m)


def test_pd_gravity_converges_on_the_real_servo_motors():
    """Lyapunov (module docstring): with a current that follows the voltage (the servo
    motors' La/Ra is tens of microseconds) PD + g reaches the set point from a start
    0.2 rad off on every joint."""
    motors = lynx6_servo_motors()
    kd = np.full(5, 0.2)
    kp = np.minimum(0.5 * PDGravity.kp_bound(motors, kd), 20.0)
    q0 = np.radians([10, 40, 30, 20, 0])
    res = simulate_coupled(LYNX6_ARM, motors, PDGravity(LYNX6_ARM, motors, kp, kd), q0 + 0.2,
                           t_end=2.0, theta0=q0)
    assert res.stable
    assert np.degrees(np.abs(res.e[-1])).max() < 0.05


def test_the_routh_bound_separates_stable_and_unstable_pd_on_a_heavy_joint():
    """Table 2.2's La = 0.23 H lags the mechanics: above the bound the frozen-pose PD
    loop is unstable once the arm's inertia is large, below it it is stable."""
    from lynxlab.dynamics import loaded_motor
    from lynxlab.tuning.gain_map import char_poly_roots

    kd = 0.15
    bound = PDGravity.kp_bound([THESIS_MOTOR], kd)[0]
    heavy = loaded_motor(THESIS_MOTOR, 1e6 * THESIS_MOTOR.Jm)  # the large-inertia limit
    # Ki = 0 (PD); a tiny derivative filter stands in for the measured speed
    re = [char_poly_roots(heavy, k * bound, 0.0, kd, 1e-6)[0].real.max() for k in (0.9, 1.1)]
    assert re[0] < 0 < re[1]


def test_computed_torque_error_follows_its_linear_dynamics():
    m = _motors(3.0)
    traj = quintic(np.zeros(5), TARGET, T=1.0)
    ref = traj.position(np.arange(1201) * 1e-3)
    errs = []
    for wn in (30.0, 60.0):
        ct = ComputedTorque(LYNX6_ARM, m, wn, 1.0, traj)
        assert np.allclose(ct.error_poles(), -wn)
        r = simulate_coupled(LYNX6_ARM, m, ct, ref, t_end=1.2)
        assert r.stable
        errs.append(np.abs(r.e).max())
    # the residual error comes from the one-sample speed estimate: a stiffer error
    # dynamics shrinks it (roughly as 1/wn^2 for a tracking error)
    assert errs[1] < errs[0] / 2.5


def test_motor_only_feedforward_needs_no_arm():
    traj = quintic(np.zeros(5), TARGET, T=1.0)
    m = _motors(10.0)
    ff = ModelFeedforward(course_pid(m), None, m, "motor", traj)
    ff.reset(5)
    u = ff.step(np.zeros(5), np.zeros(5), 1e-3)
    assert u.shape == (5,) and np.all(u == 0)  # at rest at t = 0
    with pytest.raises(TypeError, match="arm"):
        ModelFeedforward(course_pid(m), None, m, "gravity")
    with pytest.raises(ValueError, match="trajectory"):
        ModelFeedforward(course_pid(m), LYNX6_ARM, m, "computed_torque")
    with pytest.raises(ValueError, match="Kp"):
        PDGravity(LYNX6_ARM, m, -1.0, 0.1)


class _Zero:
    """A feedback controller that outputs nothing (only the feedforward acts)."""

    def reset(self, n):
        self.n = n

    def step(self, r, y, dt):
        return np.zeros(self.n)


@pytest.mark.parametrize("mode", ["motor", "computed_torque"])
def test_plan_feedforward_is_the_per_sample_formula_and_cannot_be_changed(mode):
    # the plan's samples are evaluated a block at a time and the model's volts replayed
    # across resets (the step doubling): the same numbers as one evaluation per sample
    m = _motors(10.0)
    traj = quintic(np.zeros(5), TARGET, T=0.3)
    ff = ModelFeedforward(_Zero(), LYNX6_ARM, m, mode, traj)
    dt, y = 1e-3, np.zeros(5)
    from lynxlab.symbolic.lagrange import lagrange_model
    model, inv = lagrange_model(LYNX6_ARM), ff._inv
    for _run in range(2):  # the second run replays the first's cache
        ff.reset(5)
        for k in range(700):  # past the block of 512 samples and the end of the move
            u = ff.step(y, y, dt)
            t = k * dt
            qd, wd, ad = traj.position(t), traj.velocity(t), traj.acceleration(t)
            tau = np.zeros(5)
            if mode == "computed_torque":
                M, h, _ = model.mass_bias(qd, wd)
                tau = M @ ad + h
            np.testing.assert_array_equal(u, inv.volts(tau, wd, ad), err_msg=f"k={k}")
            u[:] = 1e9  # the caller's array is its own
            tel = ff.telemetry()["u_model"]
            with pytest.raises(ValueError):
                tel[0] = 1e9  # the cached volts are read-only
    ff.step(y, y, 2e-3)  # another sample time: evaluated afresh, not a stale row
    t = 700 * 2e-3
    np.testing.assert_array_equal(ff.telemetry()["u_model"],
                                  inv.volts(np.zeros(5) if mode == "motor" else
                                            (lambda M, h: M @ traj.acceleration(t) + h)(
                                                *model.mass_bias(traj.position(t),
                                                                 traj.velocity(t))[:2]),
                                            traj.velocity(t), traj.acceleration(t)))


def test_computed_torque_plan_rows_are_the_trajectorys():
    m = _motors(10.0)
    traj = quintic(np.zeros(5), TARGET, T=0.3)
    ct = ComputedTorque(LYNX6_ARM, m, 30.0, 1.0, traj)
    ct.reset(5)
    for k in (0, 1, 511, 512, 900):
        q, w, a = ct._plan(k, 1e-3)
        t = k * 1e-3
        for got, want in ((q, traj.position(t)), (w, traj.velocity(t)),
                          (a, traj.acceleration(t))):
            np.testing.assert_array_equal(got, want)
            assert not got.flags.writeable
