
"""Tests of lynxlab.ijc: the five-joint move, per-joint gains, metrics."""

import dataclasses
import math

import numpy as np
import pytest

from lynxlab import thesis
from lynxlab.engine import LoadStep
from lynxlab.ijc import course_pid, course_pid_gains, ijc_metrics, run_ijc
from lynxlab.motor import LYNX6_MOTORS, THESIS_MOTOR
from lynxlab.tuning import root_locus_design


def test_gains_are_the_root_locus_design_per_motor():
    g = course_pid_gains()
    for j, m in enumerate(LYNX6_MOTORS):
        d = root_locus_design(m.tf())
        assert np.allclose([g.Kp[j], g.Ki[j], g.Kd[j]], d.gains)
    assert "root-locus" in g.method and len(g.rows()) == 5


def test_run_ijc_reaches_the_targets():
    res = run_ijc(course_pid())
    assert res.stable and res.theta.shape == (3001, 5)
    target = np.deg2rad(thesis.DESIRED_DEG)
    assert np.allclose(res.r[-1], target)
    assert np.all(np.abs(np.rad2deg(res.theta[-1] - target)) < 1.0)
    ms = ijc_metrics(res)
    assert len(ms) == 5
    for j, m in enumerate(ms):
        os_ref = 100 * (res.theta[:, j].max() - target[j]) / target[j]
        assert math.isclose(m.overshoot_pct, os_ref, rel_tol=1e-9)


def test_joints_are_independent():
    base = run_ijc(course_pid(), t_end=1.0)
    hit = run_ijc(course_pid(), t_end=1.0, loads=[LoadStep(0.5, -0.01, joint=2)])
    diff = np.abs(hit.theta - base.theta).max(axis=0)
    assert diff[2] > 0 and np.all(diff[[0, 1, 3, 4]] == 0)


def test_bad_input():
    with pytest.raises(ValueError, match="target_deg"):
        run_ijc(course_pid(), target_deg=(1.0, 2.0))
    with pytest.raises(ValueError, match="target_deg|NaN"):
        run_ijc(course_pid(), target_deg=(np.nan,) * 5)
    with pytest.raises(TypeError, match="DCMotor"):
        course_pid_gains(("x",))
    assert course_pid_gains(THESIS_MOTOR).Kp.shape == (1,)


def test_unstable_gains_give_nan_metrics_with_a_reason():
    from lynxlab.pid import PID

    res = run_ijc(PID(500.0, 0.0, 0.0), t_end=1.0)
    assert not res.stable
    for m in ijc_metrics(res):
        assert math.isnan(m.overshoot_pct) and m.reason


def test_load_deviation_is_linear_in_the_torque():
    from lynxlab.ijc import load_deviation_deg

    kw = dict(motors=LYNX6_MOTORS[:1], target_deg=(120.0,), t_end=1.5)
    g = course_pid_gains(LYNX6_MOTORS[:1])

    def make():
        from lynxlab.pid import PID

        return PID(g.Kp, g.Ki, g.Kd)

    d1 = load_deviation_deg(make, [LoadStep(1.0, -0.01)], **kw).deg
    d2 = load_deviation_deg(make, [LoadStep(1.0, -0.03)], **kw).deg
    assert np.allclose(d2, 3 * d1, rtol=1e-9)
    with pytest.raises(ValueError, match="loads"):
        load_deviation_deg(make, [], **kw)


# --- hardening issue -------------------------------------------------------------------
def test_run_ijc_names_motors_not_plants():
    with pytest.raises(ValueError, match="motors must not be empty"):
        run_ijc(course_pid(), motors=[])


def test_thesis_pid_gains_cannot_be_changed_through_a_result():
    g = course_pid_gains()
    with pytest.raises(ValueError):
        g.Kp[0] = 0.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        g.designs[0].stages[0].step.overshoot_pct = 0.0
    assert course_pid_gains().Kp[0] == g.Kp[0] and g.Kp[0] > 0


def test_a_reused_unloaded_move_gives_the_same_deviation_and_must_match_the_grid():
    from lynxlab.feedforward import LoadFeedforward
    from lynxlab.ijc import load_deviation_deg
    from lynxlab.pid import PID

    motor = THESIS_MOTOR
    kw = dict(motors=(motor,), target_deg=(30.0,), t_end=0.3)
    loads = [LoadStep(0.15, -0.01)]

    def make():
        return PID(20.0, 5.0, 0.5)

    plain = load_deviation_deg(make, loads, **kw)
    fresh = load_deviation_deg(make, loads, feedforward=LoadFeedforward(motor), **kw)
    reused = load_deviation_deg(make, loads, feedforward=LoadFeedforward(motor),
                                unloaded=plain.unloaded, **kw)
    np.testing.assert_array_equal(reused.deg, fresh.deg)
    assert reused.unloaded is plain.unloaded
    with pytest.raises(ValueError, match="time grid"):
        load_deviation_deg(make, loads, unloaded=plain.unloaded, **dict(kw, t_end=0.2))
    with pytest.raises(TypeError, match="unloaded must be a RunResult"):
        load_deviation_deg(make, loads, unloaded=plain.unloaded.theta, **kw)


# load_deviation_deg runs PID + LoadFeedforward in closed form (ijc._linear_feedforward_run);
# it must be the engine's sample-by-sample run to rounding, and only that loop may take it.
def test_closed_form_feedforward_run_is_the_engine_run():
    from lynxlab import ijc
    from lynxlab.feedforward import LoadFeedforward
    from lynxlab.pid import PID

    motors = LYNX6_MOTORS[:2]
    g = course_pid_gains(motors)
    loads = [LoadStep(0.4, -0.01, 0), LoadStep(0.7, 0.02, 1)]
    kw = dict(target_deg=(100.0, 60.0), t_end=1.0, dt=1e-3)
    ff_fast, ff_slow = LoadFeedforward(motors), LoadFeedforward(motors)
    fast = ijc._linear_feedforward_run(PID(g.Kp, g.Ki, g.Kd), motors, loads, ff_fast, **kw)
    slow = run_ijc(PID(g.Kp, g.Ki, g.Kd), motors, loads=loads, feedforward=ff_slow, **kw)
    assert fast is not None and fast.stable == slow.stable
    np.testing.assert_array_equal(fast.t, slow.t)
    for name in ("theta", "omega", "i_a", "u", "d"):
        np.testing.assert_allclose(getattr(fast, name), getattr(slow, name), rtol=0,
                                   atol=1e-11, err_msg=name)
    np.testing.assert_array_equal(fast.extra["u_ff"], slow.extra["u_ff"])  # bit for bit
    np.testing.assert_array_equal(ff_fast._f, ff_slow._f)
    np.testing.assert_array_equal(ff_fast._d_prev, ff_slow._d_prev)


@pytest.mark.parametrize("case", ["thesis_ff", "gain", "Tf", "u_limit", "pid_limit", "motors"])
def test_closed_form_feedforward_run_only_for_its_loop(case):
    from lynxlab import ijc
    from lynxlab.feedforward import LoadFeedforward, ThesisFeedforward
    from lynxlab.pid import PID

    m = (THESIS_MOTOR,)
    g = course_pid_gains(m)
    pid = PID(g.Kp, g.Ki, g.Kd, u_limit=12.0 if case == "pid_limit" else None)
    ff = {"thesis_ff": ThesisFeedforward(THESIS_MOTOR, g.Kp, g.Ki, g.Kd),
          "gain": LoadFeedforward(THESIS_MOTOR, gain=0.5),
          "Tf": LoadFeedforward(THESIS_MOTOR, Tf=1e-3),
          "motors": LoadFeedforward(LYNX6_MOTORS[4])}.get(case, LoadFeedforward(THESIS_MOTOR))
    kw = dict(target_deg=(30.0,), t_end=0.5, u_limit=12.0 if case == "u_limit" else None)
    assert ijc._linear_feedforward_run(pid, m, [LoadStep(0.2, -0.01)], ff, **kw) is None
