"""Tests of lynxlab.pid: forms (eqs. 3.4-3.6), the discrete PID, the linear fast path."""

import math

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lynxlab.engine import LinearPIDLoop, LoadStep, simulate
from lynxlab.motor import LYNX6_MOTORS, THESIS_MOTOR
from lynxlab.pid import (
    PID,
    IdealPID,
    ParallelPID,
    SeriesPID,
    parallel_to_series,
    pid_tf,
)

gain = st.floats(0.01, 100.0)
FAST = settings(derandomize=True, max_examples=60, deadline=None)


@FAST
@given(gain, gain, gain)
def test_parallel_ideal_round_trip(kp, ki, kd):
    p = ParallelPID(kp, ki, kd)
    q = p.to_ideal()
    assert math.isclose(q.Ti, kp / ki) and math.isclose(q.Td, kd / kp)
    back = q.to_parallel()
    assert np.allclose([back.Kp, back.Ki, back.Kd], [kp, ki, kd], rtol=1e-12)


@FAST
@given(gain, gain, st.floats(0.001, 10.0))
def test_series_parallel_round_trip(kp, ki, kd):
    s = SeriesPID(kp, ki, kd)
    p = s.to_parallel()
    # expansion checked against python-control's own product of the two factors
    ctl = control.tf([1, 0], [1])
    prod = (kp + ki / ctl) * (kd * ctl + 1)
    w = 1j * np.array([0.3, 3.0, 30.0])
    assert np.allclose(pid_tf(p.Kp, p.Ki, p.Kd)(w), prod(w), rtol=1e-9)
    back = parallel_to_series(p)
    # the larger root of the quadratic is the one we return; the product must match
    assert np.allclose(back.to_parallel().Kp, p.Kp) and np.allclose(back.Kp * back.Kd, p.Kd)


def test_series_rejects_complex_zeros():
    with pytest.raises(ValueError, match="complex zeros"):
        parallel_to_series(ParallelPID(1.0, 10.0, 10.0))


def test_filtered_tf_is_proper_and_ideal_is_not():
    C = pid_tf(10, 2, 0.1, Tf=0.01)
    control.ss(C)  # proper: fine
    with pytest.raises(ValueError):
        control.ss(pid_tf(10, 2, 0.1))


def _continuous_loop(motor, kp, ki, kd, tf, r, T):
    cl = control.feedback(pid_tf(kp, ki, kd, Tf=tf) * motor.tf(), 1)
    return r * np.asarray(control.step_response(cl, T).outputs).ravel()


def test_discrete_pid_converges_to_continuous_loop():
    kp, ki, kd, tf, r = 13.0, 1.3, 0.15, 5e-3, 1.0
    errs = []
    for dt in (1e-3, 2e-4):
        res = simulate(THESIS_MOTOR, PID(kp, ki, kd, Tf=tf), [r], t_end=0.6, dt=dt)
        y = _continuous_loop(THESIS_MOTOR, kp, ki, kd, tf, r, res.t)
        errs.append(np.max(np.abs(res.theta[:, 0] - y)))
    assert errs[1] < errs[0] / 3  # first-order convergence in dt
    assert errs[1] < 5e-3


def test_linear_loop_equals_engine():
    kp = np.array([13.0, 10.0, 8.0, 5.0, 0.02])
    loads = [LoadStep(0.4, -0.05, 0), LoadStep(0.7, 0.02)]
    for ff in (False, True):
        from lynxlab.feedforward import LoadFeedforward

        loop = LinearPIDLoop(LYNX6_MOTORS, kp, 1.0, 0.1, Tf=2e-3, feedforward=ff)
        t, th, u = loop.simulate(np.ones(5), t_end=1.0, loads=loads)
        res = simulate(list(LYNX6_MOTORS), PID(kp, 1.0, 0.1, Tf=2e-3), np.ones(5), t_end=1.0,
                       loads=loads, feedforward=LoadFeedforward(LYNX6_MOTORS) if ff else None)
        assert np.allclose(th, res.theta, atol=1e-9, rtol=0)
        assert np.allclose(u, res.u, atol=1e-7, rtol=1e-9)


def test_linear_loop_poles_match_control():
    loop = LinearPIDLoop(THESIS_MOTOR, 13.0, 1.3, 0.15, Tf=1e-3, dt=1e-3)
    # independent: discretise the plant with control.c2d and the PID as a z-domain TF
    dt, tf = 1e-3, 1e-3
    Gz = control.c2d(THESIS_MOTOR.tf(), dt, "zoh")
    z = control.tf([1, 0], [1], dt)
    Cz = 13.0 + 1.3 * dt * z / (z - 1) + 0.15 * (z - 1) / ((tf + dt) * z - tf)
    cl = control.feedback(Cz * Gz, 1)
    ours = np.sort_complex(loop.poles()[np.abs(loop.poles()) > 1e-9])
    ref = np.sort_complex(np.asarray(control.poles(cl)))
    ref = ref[np.abs(ref) > 1e-9]
    assert np.allclose(np.sort(np.abs(ours)), np.sort(np.abs(ref)), atol=1e-6)


def test_step_gains_is_step():
    a, b = PID(5.0, 2.0, 0.1), PID(5.0, 2.0, 0.1)
    a.reset(3), b.reset(3)
    rng = np.random.default_rng(0)
    for _ in range(50):
        r, y = rng.normal(size=3), rng.normal(size=3)
        assert np.allclose(a.step(r, y, 1e-3), b.step_gains(r, y, 1e-3, 5.0, 2.0, 0.1))


def test_integrator_is_bumpless_when_ki_changes():
    p = PID(0.0, 1.0, 0.0)
    p.reset(1)
    for _ in range(100):
        u1 = p.step_gains([1.0], [0.0], 0.01, 0.0, 1.0, 0.0)
    u2 = p.step_gains([0.0], [0.0], 0.01, 0.0, 50.0, 0.0)  # zero error, Ki jumps
    assert np.allclose(u1, u2)


def test_antiwindup_clamp_limits_and_helps():
    os = {}
    for aw in ("clamp", "none"):
        res = simulate(THESIS_MOTOR, PID(13.0, 30.0, 0.15, u_limit=5.0, antiwindup=aw), [2.0],
                       t_end=3.0, u_limit=5.0)
        assert np.all(np.abs(res.u) <= 5.0 + 1e-12)
        os[aw] = res.theta[:, 0].max() - 2.0
    assert os["clamp"] < os["none"]
    res = simulate(THESIS_MOTOR, PID(13.0, 30.0, 0.15, u_limit=5.0, antiwindup="backcalc"),
                   [2.0], t_end=3.0, u_limit=5.0)
    assert res.theta[:, 0].max() - 2.0 < os["none"]


def test_vector_gains_per_joint():
    p = PID([1.0, 2.0], 0.0, 0.0, Tf=0.0)
    p.reset(2)
    assert np.allclose(p.step([1.0, 1.0], [0.0, 0.0], 1e-3), [1.0, 2.0])
    with pytest.raises(ValueError, match="n=3"):
        p.reset(3)


@pytest.mark.parametrize("kw, name", [
    (dict(Kp=math.nan), "Kp"), (dict(Ki=math.inf), "Ki"), (dict(Kd=[1.0, math.nan]), "Kd"),
    (dict(Tf=-1e-3), "Tf"), (dict(u_limit=-1.0), "u_limit"), (dict(antiwindup="x"), "antiwindup"),
])
def test_bad_input(kw, name):
    args = dict(Kp=1.0, Ki=0.0, Kd=0.0) | kw
    with pytest.raises(ValueError, match=name):
        PID(args.pop("Kp"), args.pop("Ki"), args.pop("Kd"), **args)


def test_bad_dt_and_forms():
    p = PID(1.0)
    with pytest.raises(ValueError, match="dt"):
        p.step([0.0], [0.0], 0.0)
    with pytest.raises(ValueError, match="Ti"):
        IdealPID(1.0, -1.0)
    with pytest.raises(ValueError, match="Kp"):
        ParallelPID(math.nan)


def test_unstable_gains_return_and_say_so():
    res = simulate(THESIS_MOTOR, PID(500.0, 0.0, 0.0), [1.0], t_end=3.0)
    assert not res.stable and "diverged" in res.reason
    assert not LinearPIDLoop(THESIS_MOTOR, 500.0).is_stable()


@pytest.mark.parametrize("aw", ["clamp", "none", "backcalc"])
def test_fast_step_equals_general_step_gains(aw):
    class General(PID):
        def step(self, r, y, dt):
            return self.step_gains(r, y, dt, self._Kp, self._Ki, self._Kd)

    kp = np.array([13.0, 6.0, 20.0])
    kw = dict(Tf=2e-3, u_limit=np.array([5.0, 3.0, 50.0]), antiwindup=aw)
    a = simulate(THESIS_MOTOR, PID(kp, 30.0, 0.15, **kw), [2.0, 1.0, 0.5], t_end=1.0,
                 loads=[LoadStep(0.5, -0.05)])
    b = simulate(THESIS_MOTOR, General(kp, 30.0, 0.15, **kw), [2.0, 1.0, 0.5], t_end=1.0,
                 loads=[LoadStep(0.5, -0.05)])
    assert np.allclose(a.theta, b.theta, atol=1e-10, rtol=0)
    assert np.allclose(a.u, b.u, atol=1e-8, rtol=0)


@pytest.mark.parametrize("aw", ["clamp", "none"])
def test_few_joint_step_is_step_gains_bit_for_bit(aw):
    # up to PID.SMALL joints, step runs in plain Python floats (_advance_few): the equations
    # of step_gains' array path in the same order, so the very same numbers, saturation and
    # anti-windup included; beyond SMALL joints the fused array step agrees to rounding
    class General(PID):
        def step(self, r, y, dt):
            return self.step_gains(r, y, dt, self._Kp, self._Ki, self._Kd)

    kp = np.array([13.0, 6.0, 20.0])
    kw = dict(Tf=2e-3, u_limit=np.array([5.0, 3.0, 50.0]), antiwindup=aw)
    run = dict(t_end=1.0, loads=[LoadStep(0.5, -0.05)])
    a = simulate(THESIS_MOTOR, PID(kp, 30.0, 0.15, **kw), [2.0, 1.0, 0.5], **run)
    b = simulate(THESIS_MOTOR, General(kp, 30.0, 0.15, **kw), [2.0, 1.0, 0.5], **run)
    assert np.any(np.abs(a.u) >= 3.0)  # the limits are reached
    np.testing.assert_array_equal(a.u, b.u)
    np.testing.assert_array_equal(a.theta, b.theta)
    copies = PID.SMALL // 3 + 1  # more columns than SMALL: the array path
    wide = simulate(THESIS_MOTOR, PID(kp, 30.0, 0.15, **kw).tiled(copies),
                    np.tile([2.0, 1.0, 0.5], copies), **run)
    assert np.allclose(wide.u[:, :3], a.u, atol=1e-8, rtol=0)


# --- hardening issue -------------------------------------------------------------------
@pytest.mark.parametrize("r, y, name", [
    (np.array([np.nan]), np.array([0.0]), "r"),
    (np.array([0.0]), np.array([np.nan]), "y"),
    (np.array([0.0]), np.array([np.inf]), "y"),
    (float("nan"), 0.0, "r"),
])
def test_pid_step_rejects_nan_and_inf_and_keeps_its_state(r, y, name):
    p = PID(2.0, 1.0, 0.1)
    p.step(np.array([1.0]), np.array([0.0]), 1e-3)
    with pytest.raises(ValueError, match=name):
        p.step(r, y, 1e-3)
    # a good sample afterwards gives a finite answer (no NaN stuck in the state)
    u = p.step(np.array([1.0]), np.array([0.0]), 1e-3)
    assert np.all(np.isfinite(u))
    q = PID(2.0, 1.0, 0.1)
    q.step(np.array([1.0]), np.array([0.0]), 1e-3)
    assert u == pytest.approx(q.step(np.array([1.0]), np.array([0.0]), 1e-3))


def test_pid_copies_its_gains():
    kp = np.array([1.0, 2.0])
    p = PID(kp)
    kp[0] = np.nan  # would bypass the finiteness check if the array were kept
    assert p.Kp[0] == 1.0
    with pytest.raises(ValueError):
        p.Kp[0] = 5.0


def test_pid_step_rejects_a_misshaped_signal():
    p = PID(1.0)
    with pytest.raises(ValueError, match="shape"):
        p.step(np.zeros(3), np.zeros(3), 1e-3)
    with pytest.raises(TypeError, match="r"):
        p.step("a", 0.0, 1e-3)
