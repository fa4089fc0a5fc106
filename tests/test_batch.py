"""Batched runs (issue 15): many columns in one engine call give the numbers of one run each.

The reference is an independent per-joint loop written here from design.md section 3
(exact ZOH from scipy's expm, one joint at a time, plain floats for the controller), so the
engine's dense and blockwise paths, the PID's fused update, the FLC's vector kernel and the
supervisor table's vector path are each held to a computation that shares none of their
code.
"""

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.linalg import expm

from lynxlab import ijc, robustness
from lynxlab.engine import LinearPIDLoop, LoadStep, simulate
from lynxlab.engine import loop as engine_loop
from lynxlab.fuzzy import thesis_flc
from lynxlab.metrics import step_figures, step_metrics
from lynxlab.motor import LYNX6_MOTORS
from lynxlab.pid import PID
from lynxlab.results import fsc_controller


def reference_pid_run(motor, Kp, Ki, Kd, Tf, r, t_end, dt, theta0=0.0, load=None):
    """One joint, PID, the engine's conventions, in plain Python floats."""
    A, B, Bd, _ = motor.matrices()
    M = np.zeros((5, 5))
    M[:3, :3], M[:3, 3], M[:3, 4] = A, B, Bd
    E = expm(M * dt)
    Ad, Bv, Bw = E[:3, :3], E[:3, 3], E[:3, 4]
    T = int(round(t_end / dt)) + 1
    x = np.array([0.0, theta0, 0.0])
    I = f = ep = 0.0
    th = np.empty(T)
    for k in range(T):
        th[k] = x[1]
        e = r - x[1]
        f = (Tf * f + (e - ep)) / (Tf + dt)
        I = I + Ki * dt * e
        u = Kp * e + I + Kd * f
        ep = e
        d = load[1] if load is not None and k * dt >= load[0] - 1e-12 else 0.0
        x = Ad @ x + Bv * u + Bw * d
    return th


@pytest.mark.parametrize("n", [3, 30])  # dense product (n <= 24) and per-joint blocks
def test_engine_columns_match_the_reference_loop(n):
    rng = np.random.default_rng(n)
    motors = [LYNX6_MOTORS[j % 5] for j in range(n)]
    Kp = rng.uniform(2.0, 20.0, n)
    Kd = rng.uniform(0.05, 0.2, n)
    r = rng.uniform(-1.0, 1.0, n)
    res = simulate(motors, PID(Kp, 1.0, Kd, Tf=2e-3), r, t_end=0.3,
                   loads=[LoadStep(0.1, -0.05, joint=n - 1)])
    assert (n <= engine_loop.DENSE_MAX_JOINTS) == (n == 3)
    for j in (0, n // 2, n - 1):
        ref = reference_pid_run(motors[j], Kp[j], 1.0, Kd[j], 2e-3, r[j], 0.3, 1e-3,
                                load=(0.1, -0.05) if j == n - 1 else None)
        np.testing.assert_allclose(res.theta[:, j], ref, rtol=1e-9, atol=1e-12)


def test_blockwise_and_dense_paths_agree(monkeypatch):
    motors = list(LYNX6_MOTORS) * 2
    ctrl = ijc.course_pid(LYNX6_MOTORS).tiled(2)
    a = simulate(motors, ctrl, 0.5, t_end=0.2)
    monkeypatch.setattr(engine_loop, "DENSE_MAX_JOINTS", 0)
    b = simulate(motors, ctrl, 0.5, t_end=0.2)
    np.testing.assert_allclose(a.theta, b.theta, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(a.u, b.u, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("make", [ijc.course_pid, thesis_flc,
                                  lambda: fsc_controller(LYNX6_MOTORS)],
                         ids=["PID", "FLC", "FSC"])
def test_a_tiled_batch_equals_one_run_per_copy(make):
    sets = robustness.perturbed_motors(spread=0.2, n_samples=4, seed=5)
    batch = make().tiled(4)
    motors = [m for s in sets for m in s]
    res = ijc.run_ijc(batch, motors=motors, target_deg=np.tile(ijc.thesis.DESIRED_DEG, 4),
                      t_end=0.4)
    for c, s in enumerate(sets):
        one = ijc.run_ijc(make(), motors=s, t_end=0.4)
        np.testing.assert_allclose(res.theta[:, 5 * c:5 * c + 5], one.theta, rtol=1e-9,
                                   atol=1e-11)
        for key in one.extra:  # dE is a difference quotient: rounding x k_de / dt
            scale = max(1.0, float(np.abs(one.extra[key]).max()))
            np.testing.assert_allclose(res.extra[key][:, 5 * c:5 * c + 5], one.extra[key],
                                       rtol=0, atol=1e-7 * scale)


def test_monte_carlo_batched_equals_one_run_per_trial():
    sets = robustness.perturbed_motors(spread=0.3, n_samples=5, seed=11)
    a = robustness.monte_carlo(ijc.course_pid, sets, t_end=0.8, batch=2)
    b = robustness.monte_carlo(ijc.course_pid, sets, t_end=0.8, batch=None)
    for name in ("overshoot_pct", "rise_time", "sse"):
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=1e-9, atol=1e-12)
    np.testing.assert_array_equal(a.stable, b.stable)


def test_monte_carlo_judges_each_trial_of_a_mixed_batch_as_alone():
    # one verdict over the batch's columns names the failing trials (robustness._trial_
    # verdicts): a batch with stable and unstable FLC trials gives each trial's own verdict
    sets = robustness.perturbed_motors(spread=0.5, n_samples=6, seed=11)
    a = robustness.monte_carlo(thesis_flc, sets, t_end=1.0, batch=3)
    b = robustness.monte_carlo(thesis_flc, sets, t_end=1.0, batch=None)
    assert b.stable.any() and not b.stable.all()  # the case is mixed
    np.testing.assert_array_equal(a.stable, b.stable)
    for name in ("overshoot_pct", "rise_time", "sse"):  # FLC columns: rounding of dE
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=1e-6, atol=1e-6)


def test_a_diverging_trial_does_not_stop_the_others():
    sets = robustness.perturbed_motors(spread=0.0, n_samples=3)
    weak = dataclasses.replace(LYNX6_MOTORS[0], Jm=LYNX6_MOTORS[0].Jm * 0.02,
                               Bm=0.0)  # far too light: the nominal PID goes unstable
    sets[1] = (weak, *sets[1][1:])
    mc = robustness.monte_carlo(lambda: PID(200.0, 0.0, 0.0), sets, t_end=0.5, batch=3)
    alone = [ijc.run_ijc(PID(200.0, 0.0, 0.0), motors=s, t_end=0.5) for s in sets]
    np.testing.assert_array_equal(mc.stable, [r.stable for r in alone])
    for i, r in enumerate(alone):
        if r.stable:
            got = [m.overshoot_pct for m in ijc.ijc_metrics(r)]
            np.testing.assert_allclose(mc.overshoot_pct[i], got, rtol=1e-9)


@settings(max_examples=20, deadline=None, derandomize=True)
@given(st.lists(st.tuples(st.floats(-250, 250), st.floats(-150, 150)), min_size=9,
                max_size=40))
def test_flc_vector_kernel_equals_the_scalar_one(points):
    flc = thesis_flc()
    e, de = np.array(points).T
    U, fired = flc._engine.eval2_columns(e, de)
    ref = [flc._engine.eval2_fired(a, b) for a, b in points]
    np.testing.assert_allclose(U, [r[0] for r in ref], rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(fired, [r[1] for r in ref])


@settings(max_examples=20, deadline=None, derandomize=True)
@given(st.lists(st.tuples(st.floats(-1.5, 1.5), st.floats(-1.5, 1.5)), min_size=17,
                max_size=60))
def test_supervisor_table_vector_path_equals_the_small_one(points):
    from lynxlab.supervisory import default_supervisor

    tb = default_supervisor().lookup(16)
    e, de = np.array(points).T
    np.testing.assert_allclose(tb.evaluate(e, de), tb._evaluate_small(e.tolist(), de.tolist()),
                               rtol=0, atol=1e-15)


def test_step_figures_equal_step_metrics():
    rng = np.random.default_rng(2)
    t = np.linspace(0.0, 2.0, 801)
    cols = [0.3 + 1.2 * (1 - np.exp(-a * t) * np.cos(w * t)) for a, w in
            rng.uniform(0.3, 9.0, (40, 2))]
    cols += [0.3 + 0.5 * (1 - np.exp(-t)), 0.3 + 1.2 * (1 - np.exp(-0.05 * t))]  # never 90 %
    Y = np.stack(cols, axis=1)
    f = step_figures(t, Y, 1.5, 0.3)
    for j in range(Y.shape[1]):
        m = step_metrics(t, Y[:, j], 1.5, 0.3)
        for name in ("overshoot_pct", "rise_time", "settling_time", "sse"):
            np.testing.assert_equal(getattr(f, name)[j], getattr(m, name))


def test_linear_pid_loop_blocks_match_the_engine_for_many_joints():
    n = 40
    motors = [LYNX6_MOTORS[j % 5] for j in range(n)]
    Kp = np.linspace(3.0, 15.0, n)
    loop = LinearPIDLoop(motors, Kp, 1.0, 0.1, Tf=1e-3)
    t, th, u = loop.simulate(0.7, t_end=0.3)
    res = simulate(motors, PID(Kp, 1.0, 0.1, Tf=1e-3), 0.7, t_end=0.3)
    np.testing.assert_allclose(th, res.theta, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(u, res.u, rtol=1e-8, atol=1e-10)


def test_tiled_rejects_a_bad_count():
    with pytest.raises((TypeError, ValueError), match="copies"):
        PID(1.0).tiled(0)
    with pytest.raises((TypeError, ValueError), match="copies"):
        thesis_flc().tiled(1.5)


def test_spread_ci_covers_the_true_spread_and_is_seeded():
    x = np.random.default_rng(3).normal(size=(500, 2))
    a = robustness.spread_ci(x, n_boot=300, seed=4)
    b = robustness.spread_ci(x, n_boot=300, seed=4)
    np.testing.assert_array_equal(a.low, b.low)
    true = 2 * 1.6448536269514722  # P95 - P5 of N(0, 1)
    assert np.all(a.low < true) and np.all(true < a.high)
    d = robustness.spread_ci(x, x, n_boot=300)
    np.testing.assert_array_equal(d.estimate, 0.0)
    with pytest.raises(ValueError, match="level"):
        robustness.spread_ci(x, level=1.5)
    with pytest.raises(ValueError, match="shape"):
        robustness.spread_ci(x, x[:10])


def test_closed_form_pid_run_equals_the_sample_loop():
    class SteppedPID(PID):  # not exactly PID: the engine steps it sample by sample
        pass

    g = ijc.course_pid_gains()
    loads = [LoadStep(0.2, -0.02, joint=1), LoadStep(0.35, 0.01)]
    th0 = np.deg2rad(ijc.thesis.HOME_DEG[:5])
    a_pid, b_pid = PID(g.Kp, g.Ki, g.Kd), SteppedPID(g.Kp, g.Ki, g.Kd)
    a = simulate(list(LYNX6_MOTORS), a_pid, 0.8, t_end=0.5, loads=loads, theta0=th0)
    b = simulate(list(LYNX6_MOTORS), b_pid, 0.8, t_end=0.5, loads=loads, theta0=th0)
    for name in ("theta", "omega", "i_a", "u", "e", "d"):
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=1e-9, atol=1e-10)
    np.testing.assert_allclose(a_pid._v, b_pid._v, rtol=1e-9, atol=1e-12)  # state left
    assert a.completed and b.completed and a.stable == b.stable and not a.extra
