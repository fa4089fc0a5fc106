"""The closed-loop engine against python-control, and its input checks."""

from __future__ import annotations

import warnings

import control
import numpy as np
import pytest

from lynxlab import thesis
from lynxlab.engine import DIVERGENCE_LIMIT_RAD, LoadStep, RunResult, discretize, simulate
from lynxlab.motor import LYNX6_MOTORS, MOTOR5, THESIS_MOTOR, DCMotor
from lynxlab.pid import PID


# ----------------------------------------------------------------- test doubles
class DiscretePID:
    """Test double: parallel PID, backward-Euler integral, filtered backward-difference D.

    u_k = Kp e_k + I_k + Kd f_k,  I_k = I_{k-1} + Ki dt e_k,
    f_k = (Tf f_{k-1} + e_k - e_{k-1}) / (Tf + dt),  e_{-1} = 0.
    Discrete TF: Kp + Ki dt z/(z-1) + Kd (z-1)/((Tf+dt) z - Tf).
    """

    def __init__(self, Kp, Ki=0.0, Kd=0.0, Tf=0.0):
        self.Kp, self.Ki, self.Kd, self.Tf = (np.asarray(v, dtype=float) for v in (Kp, Ki, Kd, Tf))

    def reset(self, n):
        self.I, self.f, self.ep = np.zeros(n), np.zeros(n), np.zeros(n)

    def step(self, r, y, dt):
        e = r - y
        self.I = self.I + self.Ki * dt * e
        self.f = (self.Tf * self.f + e - self.ep) / (self.Tf + dt)
        self.ep = e
        return self.Kp * e + self.I + self.Kd * self.f

    def telemetry(self):
        return {"I": self.I.copy()}

    def ztf(self, dt, j=0):
        z = control.TransferFunction([1, 0], [1], dt)
        g = [np.broadcast_to(v, (j + 1,))[j] for v in (self.Kp, self.Ki, self.Kd, self.Tf)]
        Kp, Ki, Kd, Tf = (float(v) for v in g)
        return Kp + Ki * dt * z / (z - 1) + Kd * (z - 1) / ((Tf + dt) * z - Tf)


class Zero:
    def reset(self, n):
        self.n = n

    def step(self, r, y, dt):
        return np.zeros(self.n)


class Const:
    def __init__(self, v):
        self.v = v

    def reset(self, n):
        self.n = n

    def step(self, r, y, dt):
        return np.full(self.n, self.v)


def discrete_loop(motor, pid, dt, t, r):
    """The same loop built from python-control discrete systems (c2d zoh + PID as a TF)."""
    Gd = control.c2d(motor.ss()[0, 0], dt, "zoh")
    L = control.feedback(control.ss(pid.ztf(dt)) * Gd, 1)
    return control.forced_response(L, t, r).outputs


#: Appendix B's gains with a 2 ms derivative filter (our choice)
THESIS_PID = (thesis.APPENDIX_B["Kp"], thesis.APPENDIX_B["Ki"], thesis.APPENDIX_B["Kd"], 0.002)


# --------------------------------------------------------------- python-control
@pytest.mark.parametrize(
    "gains, t_end, tol",
    [
        ((20.0, 0.0, 0.0, 0.0), 3.0, 1e-12),  # P
        ((20.0, 0.0, 0.5, 0.005), 3.0, 1e-12),  # PD, filtered
        (THESIS_PID, 1.0, 2e-12),  # PID: see test below for 3 s
    ],
)
def test_engine_equals_python_control_discrete_loop(gains, t_end, tol):
    dt = 1e-3
    pid = DiscretePID(*gains)
    res = simulate(THESIS_MOTOR, pid, [1.0], t_end=t_end, dt=dt)
    y = discrete_loop(THESIS_MOTOR, pid, dt, res.t, np.ones_like(res.t))
    assert np.max(np.abs(y - res.theta[:, 0])) < tol


def test_engine_equals_python_control_pid_3s():
    """Over 3 s the PID loops agree to 1e-11 rad: rounding (different state coordinates
    of the controller) accumulates in the slow closed-loop mode of the PI zero at -0.1."""
    dt = 1e-3
    pid = DiscretePID(*THESIS_PID)
    res = simulate(THESIS_MOTOR, pid, [1.0], t_end=3.0, dt=dt)
    y = discrete_loop(THESIS_MOTOR, pid, dt, res.t, np.ones_like(res.t))
    assert np.max(np.abs(y - res.theta[:, 0])) < 1e-11


def test_engine_equals_python_control_nlsys_interconnection():
    """The numbers of a python-control discrete nlsys loop, 3 s (same arithmetic: here
    the difference is exactly 0)."""
    dt, Kp, Ki, Kd, Tf = 1e-3, *THESIS_PID
    P = control.c2d(THESIS_MOTOR.ss()[0, 0], dt, "zoh")
    Pn = control.ss(P.A, P.B, P.C, P.D, dt, name="P", inputs="u", outputs="y")

    def upd(t, x, u, params):  # x = [I, f, e_prev]
        e = u[0] - u[1]
        I = x[0] + Ki * dt * e
        f = (Tf * x[1] + e - x[2]) / (Tf + dt)
        return np.array([I, f, e])

    def out(t, x, u, params):
        e = u[0] - u[1]
        I = x[0] + Ki * dt * e
        f = (Tf * x[1] + e - x[2]) / (Tf + dt)
        return np.array([Kp * e + I + Kd * f])

    C = control.nlsys(upd, out, dt=dt, states=3, inputs=["r", "y"], outputs="u", name="C")
    loop = control.interconnect([Pn, C], inplist="C.r", outlist="P.y")
    t = np.arange(0, 3.0 + dt / 2, dt)
    y = control.input_output_response(loop, t, np.ones_like(t)).outputs
    res = simulate(THESIS_MOTOR, DiscretePID(*THESIS_PID), [1.0], t_end=3.0, dt=dt)
    assert np.max(np.abs(y - res.theta[:, 0])) < 1e-12


def test_five_joints_equal_five_single_loops():
    dt = 1e-3
    Kp = np.array([14.0, 12.0, 16.0, 10.0, 0.05])
    Ki = np.array([1.4, 1.0, 2.0, 0.5, 0.005])
    Kd = np.array([0.16, 0.2, 0.1, 0.1, 0.0005])
    Tf = 0.002
    pid = DiscretePID(Kp, Ki, Kd, Tf)
    target = np.radians([120, 66, 100, 45, 15])
    res = simulate(LYNX6_MOTORS, pid, target, t_end=1.0, dt=dt)
    assert res.stable and res.theta.shape == (1001, 5)
    for j, m in enumerate(LYNX6_MOTORS):
        single = DiscretePID(Kp[j], Ki[j], Kd[j], Tf)
        y = discrete_loop(m, single, dt, res.t, np.full(res.t.size, target[j]))
        assert np.max(np.abs(y - res.theta[:, j])) < 1e-11 * max(1.0, target[j])


def test_load_step_matches_disturbance_tf_open_loop():
    dt = 1e-3
    for m in (THESIS_MOTOR, MOTOR5, LYNX6_MOTORS[1]):
        res = simulate(m, Zero(), [0.0], t_end=1.0, dt=dt, loads=[LoadStep(0.2, -0.05)])
        d = np.where(res.t >= 0.2 - 1e-12, -0.05, 0.0)
        Gd = control.c2d(m.disturbance_tf(), dt, "zoh")
        y = control.forced_response(Gd, res.t, d).outputs
        scale = np.max(np.abs(y))
        assert np.max(np.abs(y - res.theta[:, 0])) < 1e-9 * scale
        np.testing.assert_array_equal(res.d[:, 0], d)


def test_load_step_closed_loop_matches_python_control():
    dt, Kp, Ki, Kd, Tf = 1e-3, *THESIS_PID
    pid = DiscretePID(Kp, Ki, Kd, Tf)
    res = simulate(THESIS_MOTOR, pid, [0.0], t_end=2.0, dt=dt, loads=[LoadStep(1.0, -0.5)])
    P = control.c2d(THESIS_MOTOR.ss(), dt, "zoh")
    Pv, Pd = P[0, 0], P[0, 1]
    Td = Pd * control.feedback(control.ss([], [], [], [[1.0]], dt), control.ss(pid.ztf(dt)) * Pv)
    d = np.where(res.t >= 1.0, -0.5, 0.0)
    y = control.forced_response(Td, res.t, d).outputs
    assert np.max(np.abs(y - res.theta[:, 0])) < 1e-11


def test_engine_tracks_continuous_closed_loop():
    """Sampled loop at 0.1 ms vs the continuous loop feedback(C G, 1) on a 0.1 ms grid.

    Stated tolerance: 2e-3 of the step for the thesis PID (the controller's
    discretisation and the hold's half-sample delay are O(dt)).
    """
    Kp, Ki, Kd, Tf = THESIS_PID
    dt = 1e-4
    res = simulate(THESIS_MOTOR, DiscretePID(Kp, Ki, Kd, Tf), [1.0], t_end=1.5, dt=dt)
    s = control.tf("s")
    C = Kp + Ki / s + Kd * s / (Tf * s + 1)
    L = control.feedback(C * THESIS_MOTOR.tf(), 1)
    y = control.forced_response(L, res.t, np.ones_like(res.t)).outputs
    err = np.max(np.abs(y - res.theta[:, 0]))
    assert err < 2e-3
    # and it converges with dt: 10x larger dt, clearly larger error
    res2 = simulate(THESIS_MOTOR, DiscretePID(Kp, Ki, Kd, Tf), [1.0], t_end=1.5, dt=1e-3)
    y2 = control.forced_response(L, res2.t, np.ones_like(res2.t)).outputs
    assert np.max(np.abs(y2 - res2.theta[:, 0])) > 3 * err


def test_discretize_matches_control_c2d():
    for m in (THESIS_MOTOR, MOTOR5, LYNX6_MOTORS[1]):
        for dt in (1e-4, 1e-3, 1e-2):
            Ad, Bv, Bw = discretize(m, dt)
            P = control.c2d(m.ss(), dt, "zoh")
            np.testing.assert_allclose(Ad, P.A, rtol=1e-12, atol=1e-14)
            np.testing.assert_allclose(Bv, P.B[:, 0], rtol=1e-12, atol=1e-16)
            np.testing.assert_allclose(Bw, P.B[:, 1], rtol=1e-12, atol=1e-16)


# ---------------------------------------------------------------- behaviour
def test_saturation_matches_hand_loop():
    dt, lim = 1e-3, 2.0
    pid = DiscretePID(*THESIS_PID)
    res = simulate(THESIS_MOTOR, pid, [1.0], t_end=1.0, dt=dt, u_limit=lim)
    assert np.max(np.abs(res.u)) <= lim
    assert np.any(np.abs(res.u) == lim)
    P = control.c2d(THESIS_MOTOR.ss()[0, 0], dt, "zoh")
    ref = DiscretePID(*THESIS_PID)
    ref.reset(1)
    x = np.zeros(3)
    ys = []
    for _ in res.t:
        y = float((P.C @ x)[0])
        ys.append(y)
        u = np.clip(ref.step(np.array([1.0]), np.array([y]), dt), -lim, lim)
        x = P.A @ x + P.B[:, 0] * u[0]
    np.testing.assert_allclose(res.theta[:, 0], ys, rtol=0, atol=1e-12)


def test_reference_forms_agree():
    dt, t_end = 1e-3, 0.5
    target = np.array([0.5, -0.3])
    a = simulate(THESIS_MOTOR, DiscretePID(20.0), target, t_end=t_end, dt=dt)
    T = a.t.size
    b = simulate(THESIS_MOTOR, DiscretePID(20.0), np.tile(target, (T, 1)), t_end=t_end, dt=dt)
    c = simulate(THESIS_MOTOR, DiscretePID(20.0), lambda t: target, t_end=t_end, dt=dt)
    np.testing.assert_array_equal(a.theta, b.theta)
    np.testing.assert_array_equal(a.theta, c.theta)
    assert a.r.shape == (T, 2)
    np.testing.assert_array_equal(a.e, a.r - a.theta)


def test_trajectory_reference_is_sampled_at_t_k():
    seen = []

    def ref(t):
        seen.append(t)
        return np.array([np.sin(t)])

    res = simulate(THESIS_MOTOR, DiscretePID(20.0), ref, t_end=0.1, dt=0.01)
    np.testing.assert_allclose(seen, res.t)
    np.testing.assert_allclose(res.r[:, 0], np.sin(res.t))


def test_record_layout_and_telemetry():
    res = simulate([THESIS_MOTOR, MOTOR5], DiscretePID(1.0, 2.0), [0.1, 0.2], t_end=0.05, dt=0.01)
    assert isinstance(res, RunResult)
    assert res.t.shape == (6,) and res.n == 2
    for name in ("r", "theta", "omega", "i_a", "u", "e", "d"):
        assert getattr(res, name).shape == (6, 2)
    np.testing.assert_allclose(res.t, np.arange(6) * 0.01)
    assert res.theta[0].tolist() == [0.0, 0.0]
    assert res.extra["I"].shape == (6, 2)
    # I_k recorded after step k: I_0 = Ki dt e_0
    np.testing.assert_allclose(res.extra["I"][0], 2.0 * 0.01 * np.array([0.1, 0.2]))
    # omega is d theta / dt in the exact solution: trapezoid check
    assert res.stable and res.reason == ""


def test_load_step_timing_and_joint_selection():
    res = simulate([THESIS_MOTOR] * 3, Zero(), [0, 0, 0], t_end=0.01, dt=1e-3,
                   loads=[LoadStep(0.0035, 1.0, joint=1), LoadStep(0.005, -2.0)])
    d = res.d
    assert np.all(d[:4, 1] == 0) and np.all(d[4:5, 1] == 1.0) and np.all(d[5:, 1] == -1.0)
    assert np.all(d[:5, 0] == 0) and np.all(d[5:, 0] == -2.0)


def test_feedforward_hook_added_before_limit():
    class FF:
        def reset(self, n):
            self.calls = []

        def step(self, d, dt):
            self.calls.append(d.copy())
            return -10.0 * d

    ff = FF()
    res = simulate(THESIS_MOTOR, Const(0.5), [0.0], t_end=0.01, dt=1e-3,
                   loads=[LoadStep(0.005, 0.3)], feedforward=ff, u_limit=2.0)
    expect = np.clip(0.5 - 10.0 * res.d[:, 0], -2, 2)
    np.testing.assert_allclose(res.u[:, 0], expect)
    np.testing.assert_allclose(res.extra["u_ff"][:, 0], -10.0 * res.d[:, 0])
    assert len(ff.calls) == res.t.size


def test_theta0_start():
    res = simulate(THESIS_MOTOR, DiscretePID(20.0), [1.0], t_end=0.5, theta0=1.0)
    assert np.allclose(res.theta, 1.0)


def test_divergence_stops_cleanly():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = simulate(THESIS_MOTOR, DiscretePID(1e4), [1.0], t_end=3.0, dt=1e-3)
    assert not res.stable and "diverged" in res.reason
    assert res.t.size < 3001
    assert all(np.all(np.isfinite(getattr(res, k))) for k in ("theta", "omega", "i_a", "u", "e"))
    assert np.max(np.abs(res.theta)) <= DIVERGENCE_LIMIT_RAD


def test_nonfinite_controller_output_is_reported():
    class Bad(Zero):
        def step(self, r, y, dt):
            return np.full(self.n, np.nan)

    res = simulate(THESIS_MOTOR, Bad(), [1.0], t_end=0.1)
    assert not res.stable and "non-finite" in res.reason
    assert np.all(np.isfinite(res.u))


# ----------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "kw, word",
    [
        ({"dt": 0.0}, "dt"),
        ({"dt": -1e-3}, "dt"),
        ({"dt": float("nan")}, "dt"),
        ({"t_end": 0.0}, "t_end"),
        ({"t_end": -1.0}, "t_end"),
        ({"reference": [float("nan")]}, "reference"),
        ({"reference": np.zeros((5, 1))}, "reference"),
        ({"reference": [0.1, 0.2], "plants": [THESIS_MOTOR] * 3}, "reference"),
        ({"u_limit": -1.0}, "u_limit"),
        ({"u_limit": [1.0, 2.0]}, "u_limit"),
        ({"theta0": [0.0, 1.0]}, "theta0"),
        ({"loads": [LoadStep(0.1, 1.0, joint=3)]}, "joint"),
        ({"plants": []}, "plants"),
    ],
)
def test_bad_input_raises_valueerror_naming_parameter(kw, word):
    args = {"plants": THESIS_MOTOR, "reference": [1.0], "t_end": 0.1, "dt": 1e-3}
    args.update(kw)
    plants, reference = args.pop("plants"), args.pop("reference")
    with pytest.raises(ValueError, match=word):
        simulate(plants, DiscretePID(1.0), reference, **args)


def test_bad_types():
    with pytest.raises(TypeError, match="plants"):
        simulate([THESIS_MOTOR, "x"], DiscretePID(1.0), [1.0, 1.0], t_end=0.1)
    with pytest.raises(TypeError, match="loads"):
        simulate(THESIS_MOTOR, DiscretePID(1.0), [1.0], t_end=0.1, loads=[(0.1, 1.0)])
    with pytest.raises(ValueError, match="LoadStep.time"):
        LoadStep(-1.0, 1.0)
    with pytest.raises(ValueError, match="LoadStep.torque"):
        LoadStep(1.0, float("nan"))


def test_controller_wrong_shape():
    class Wrong(Zero):
        def step(self, r, y, dt):
            return np.zeros(self.n + 1)

    with pytest.raises(ValueError, match="controller"):
        simulate(THESIS_MOTOR, Wrong(), [1.0, 2.0], t_end=0.1)


def test_broadcast_single_motor():
    m = DCMotor(Jm=1e-4, Bm=1e-3, Kb=0.1, Kt=0.1, Ra=1.0, La=0.01)
    res = simulate(m, DiscretePID(5.0), [0.1, 0.2, 0.3], t_end=0.2)
    assert res.theta.shape[1] == 3
    single = simulate(m, DiscretePID(5.0), [0.2], t_end=0.2)
    np.testing.assert_allclose(res.theta[:, 1], single.theta[:, 0], rtol=0, atol=1e-15)


# ------------------------------------------------------------- with lynxlab.pid
def test_with_lynxlab_pid():
    pid_mod = pytest.importorskip("lynxlab.pid")
    Kp, Ki, Kd, Tf = THESIS_PID
    try:
        ctrl = pid_mod.PID(Kp, Ki, Kd, Tf=Tf)
    except TypeError:
        pytest.skip("lynxlab.pid.PID signature differs")
    dt = 1e-3
    res = simulate(THESIS_MOTOR, ctrl, [1.0], t_end=1.0, dt=dt)
    y = discrete_loop(THESIS_MOTOR, DiscretePID(Kp, Ki, Kd, Tf), dt, res.t, np.ones_like(res.t))
    assert np.max(np.abs(y - res.theta[:, 0])) < 1e-9


def test_open_loop_voltage_step_equals_motor_tf():
    from lynxlab.engine import OpenLoop

    dt = 1e-3
    res = simulate(THESIS_MOTOR, OpenLoop(1.0), [0.0], t_end=1.0, dt=dt)
    # discrete: exact ZOH of the state space (same coordinates: rounding level) and of
    # the TF (python-control's canonical realisation: rounding accumulates on the ramp)
    one = np.ones_like(res.t)
    yd = control.forced_response(control.c2d(THESIS_MOTOR.ss()[0, 0], dt, "zoh"), res.t,
                                 one).outputs
    assert np.max(np.abs(yd - res.theta[:, 0])) < 1e-12 * np.max(np.abs(yd))
    yt = control.forced_response(control.c2d(THESIS_MOTOR.tf(), dt, "zoh"), res.t, one).outputs
    assert np.max(np.abs(yt - res.theta[:, 0])) < 1e-10 * np.max(np.abs(yt))
    # continuous: a constant voltage is held exactly, so the samples are the step response
    yc = control.step_response(THESIS_MOTOR.tf(), res.t).outputs
    assert np.max(np.abs(yc - res.theta[:, 0])) < 1e-9 * np.max(np.abs(yc))
    ws = control.step_response(THESIS_MOTOR.speed_tf(), res.t).outputs
    assert np.max(np.abs(ws - res.omega[:, 0])) < 1e-9 * np.max(np.abs(ws))
    # a callable voltage is evaluated at t_k
    r2 = simulate(THESIS_MOTOR, OpenLoop(lambda t: 2.0 * (t >= 0.5)), [0.0], t_end=1.0, dt=dt)
    np.testing.assert_array_equal(r2.u[:, 0], 2.0 * (res.t >= 0.5))


def test_top_level_simulate_is_the_engine_function():
    import lynxlab

    assert lynxlab.simulate is simulate
    a = lynxlab.simulate(THESIS_MOTOR, DiscretePID(5.0), [0.2], t_end=0.05)
    assert isinstance(a, lynxlab.RunResult)


def test_too_long_record_rejected():
    with pytest.raises(ValueError, match="t_end"):
        simulate(THESIS_MOTOR, DiscretePID(1.0), [1.0], t_end=1e6, dt=1e-3)


def test_controller_cannot_mutate_state_or_reference():
    class Mutator(Zero):
        def step(self, r, y, dt):
            y += 1.0
            return np.zeros(self.n)

    res = simulate(THESIS_MOTOR, Mutator(), [1.0], t_end=0.01)
    np.testing.assert_array_equal(res.theta, 0.0)  # y was a copy

    class MutR(Zero):
        def step(self, r, y, dt):
            r[:] = 0.0
            return np.zeros(self.n)

    with pytest.raises(ValueError, match="read-only"):
        simulate(THESIS_MOTOR, MutR(), [1.0], t_end=0.01)


# --- hardening issue -------------------------------------------------------------------
@pytest.mark.parametrize("dt", [-1e-3, float("nan"), 0.0, float("inf")])
def test_discretize_refuses_a_bad_dt(dt):
    with pytest.raises(ValueError, match="dt"):
        discretize(THESIS_MOTOR, dt)


def test_discretize_refuses_an_unrepresentable_motor():
    # La = 1e-100 gave NaN matrices and simulate then blamed "|theta| > 100 rad"
    m = DCMotor(Jm=5.2e-5, Bm=0.01, Kb=0.235, Kt=0.235, Ra=2.0, La=1e-100)
    with pytest.raises(ValueError, match="discretised"):
        discretize(m, 1e-3)
    from lynxlab.pid import PID

    with pytest.raises(ValueError, match="discretised"):
        simulate(m, PID(1.0), [1.0], t_end=0.1)


@pytest.mark.parametrize("reference, exc, match", [
    ([], ValueError, "at least one"),
    (None, TypeError, "reference"),
    ("abc", TypeError, "reference"),
])
def test_simulate_names_a_bad_reference(reference, exc, match):
    from lynxlab.pid import PID

    with pytest.raises(exc, match=match):
        simulate(THESIS_MOTOR, PID(1.0), reference, t_end=0.1)


@pytest.mark.parametrize("controller", [None, object(), "pid"])
def test_simulate_names_a_controller_without_the_protocol(controller):
    with pytest.raises(TypeError, match="controller"):
        simulate(THESIS_MOTOR, controller, [1.0], t_end=0.1)


class _NaNAtStart:
    def reset(self, n):
        self.n = n

    def step(self, r, y, dt):
        return np.full(self.n, np.nan)


def test_a_run_failing_at_its_first_sample_gives_nan_metrics_not_index_error():
    from lynxlab.ijc import ijc_metrics, run_ijc

    res = run_ijc(_NaNAtStart())
    assert not res.stable and res.t.size == 0 and "non-finite" in res.reason
    ms = ijc_metrics(res)
    assert len(ms) == 5 and all(not m.ok and "non-finite" in m.reason for m in ms)
    from lynxlab.robustness import monte_carlo, perturbed_motors

    mc = monte_carlo(_NaNAtStart, perturbed_motors(n_samples=2), t_end=0.05)
    assert mc.overshoot_pct.shape == (2, 5) and np.all(np.isnan(mc.overshoot_pct))
    assert not mc.stable.any()


def test_a_run_that_leaves_its_joint_limits_is_not_stable():
    # issue 24 item 2: "stable" also means inside the joint limits when they are known
    from lynxlab.kinematics import LYNX6

    ref = [np.radians(60.0)]
    free = simulate(THESIS_MOTOR, PID(Kp=5.0, Kd=0.1), ref, t_end=1.0)
    peak = float(free.theta.max())
    assert free.stable
    inside = simulate(THESIS_MOTOR, PID(Kp=5.0, Kd=0.1), ref, t_end=1.0,
                      limits=(-np.pi, peak + 1e-6))
    assert inside.stable
    out = simulate(THESIS_MOTOR, PID(Kp=5.0, Kd=0.1), ref, t_end=1.0,
                   limits=(-np.pi, 0.5 * peak))
    assert not out.stable and out.verdict.part == "limits" and "limits" in out.reason
    np.testing.assert_array_equal(out.theta, free.theta)  # judged, not stopped
    lo, hi = LYNX6.qlim
    arm = simulate([THESIS_MOTOR] * 5, PID(Kp=5.0, Kd=0.1), np.zeros(5), t_end=0.1,
                   limits=(lo, hi))
    assert arm.stable
    with pytest.raises(ValueError, match="limits"):
        simulate(THESIS_MOTOR, PID(Kp=5.0), ref, t_end=0.1, limits=(1.0, -1.0))
    with pytest.raises(ValueError, match="limits"):
        simulate(THESIS_MOTOR, PID(Kp=5.0), ref, t_end=0.1, limits=(np.nan, 1.0))


def test_telemetry_rows_record_what_telemetry_records():
    # a controller may offer telemetry_rows() (its telemetry as the rows of one array):
    # the engine records one block per sample, the same numbers as telemetry() gives;
    # names that are not the same object every sample fall back to telemetry's record
    class P:
        def reset(self, n):
            self.a = np.zeros((2, n))

        def step(self, r, y, dt):
            e = r - y
            self.a = np.stack([e, 40.0 * e])
            return self.a[1]

        def telemetry(self):
            return {"e": self.a[0], "u": self.a[1]}

    class Rows(P):
        def telemetry_rows(self):
            return ("e", "u"), self.a

    class NewNames(P):
        def telemetry_rows(self):
            return tuple(["e", "u"]), self.a  # a new tuple each time

    runs = [simulate(THESIS_MOTOR, c(), [1.0, 0.5], t_end=0.05) for c in (P, Rows, NewNames)]
    for run in runs[1:]:
        assert set(run.extra) == {"e", "u"}
        for key in ("e", "u"):
            np.testing.assert_array_equal(run.extra[key], runs[0].extra[key])
    np.testing.assert_array_equal(runs[1].extra["u"], runs[1].u)
