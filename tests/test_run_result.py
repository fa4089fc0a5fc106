"""The one run result (issue 14): every engine returns RunResult; it is frozen and owns its data."""

from __future__ import annotations

import dataclasses
import json

import matplotlib
import numpy as np
import pytest
from conftest import ROOT

from lynxlab.engine import LinearPIDLoop, LoadStep, RunResult, simulate
from lynxlab.ijc import course_pid, load_deviation_deg, run_ijc
from lynxlab.metrics import StepMetrics
from lynxlab.motor import LYNX6_MOTORS, THESIS_MOTOR
from lynxlab.pid import PID
from lynxlab.results import REDUCTION_RULE, reduction_verdict

matplotlib.use("Agg")


def _run():
    return simulate(THESIS_MOTOR, PID(Kp=5.0, Kd=0.1), 1.0, t_end=0.5)


def test_run_result_is_frozen_and_read_only():
    res = _run()
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.stable = False  # type: ignore[misc]
    with pytest.raises(ValueError, match="read-only"):
        res.theta[0, 0] = 1.0
    with pytest.raises(TypeError):
        res.extra["x"] = np.zeros(3)  # type: ignore[index]


def test_run_result_copies_what_it_is_given():
    theta = np.zeros((3, 1))
    res = RunResult(t=np.arange(3.0), r=theta, theta=theta, omega=theta, i_a=theta, u=theta,
                    e=theta)
    theta[0, 0] = 5.0
    assert res.theta[0, 0] == 0.0 and res.d.shape == (3, 1)


def test_every_engine_and_experiment_returns_it():
    assert isinstance(_run(), RunResult)
    assert isinstance(run_ijc(course_pid(), t_end=0.2), RunResult)
    loop = LinearPIDLoop(THESIS_MOTOR, 5.0, 0.0, 0.1)
    out = loop.simulate(1.0, t_end=0.2)
    t, theta, u = out  # the old (t, theta, u) still unpacks
    assert theta.shape == (t.size, 1) and u.shape == theta.shape
    # -1 mN*m: a load every joint's motor can hold (joint 5's eq. 6.1 motor has no gear)
    dev = load_deviation_deg(course_pid, [LoadStep(0.1, -1e-3)], t_end=0.3)
    loaded, unloaded, deg = dev
    assert isinstance(loaded, RunResult) and isinstance(unloaded, RunResult)
    assert deg.shape == (len(LYNX6_MOTORS),)


def test_metrics_are_step_metrics_towards_the_final_reference():
    res = _run()
    (m,) = res.metrics()
    assert isinstance(m, StepMetrics) and m.ok
    assert m.peak == pytest.approx(res.theta[:, 0].max())


def test_plot_labels_axes_with_units():
    ax = _run().plot("theta")
    assert ax.get_xlabel() == "time (s)" and "deg" in ax.get_ylabel()
    assert "V" in _run().plot("u").get_ylabel()
    with pytest.raises(ValueError, match="quantity"):
        _run().plot("nope")


def test_one_verdict_rule_for_reductions_on_both_pages():
    # 73 % claimed and 58 % found is not a confirmation (issue 10's example)
    assert reduction_verdict(58.0, 73.0) == "smaller than claimed"
    assert reduction_verdict(73.0 * 0.9, 73.0) == "confirmed"
    assert reduction_verdict(0.0, 73.0) == "refuted"
    assert reduction_verdict(float("nan"), 73.0) == "not reproducible"
    for page in ("02_flc_on_the_arm", "05_claims"):
        nb = json.loads((ROOT / "book" / "06_results" / f"{page}.ipynb").read_text())
        code = "".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code")
        assert "REDUCTION_RULE" in code and "def verdict" not in code, page
    assert "0.9 $p$" in REDUCTION_RULE


# -------------------------------------------------- issue 21 item 4: RunResult is data
def _arrays(T=10, n=1, **over):
    z = np.zeros((T, n))
    kw = dict(t=np.arange(T) * 1e-3, r=z, theta=z, omega=z, i_a=z, u=z, e=z)
    kw.update(over)
    return kw


@pytest.mark.parametrize("name, value", [
    ("theta", np.zeros((5, 1))),      # t of 10, theta of 5
    ("theta", np.zeros(10)),          # 1-D theta (gave an IndexError from .n)
    ("r", np.zeros((10, 2))),         # r of another width than theta
    ("u", np.zeros((9, 1))),
    ("t", np.zeros((10, 1))),         # t must be (T,)
])
def test_shapes_are_checked_at_construction_naming_the_array(name, value):
    with pytest.raises(ValueError, match=f"RunResult.{name} must"):
        RunResult(**_arrays(**{name: value}))


def test_telemetry_and_complex_arrays_are_checked():
    with pytest.raises(ValueError, match=r"RunResult.extra\['Kp'\]"):
        RunResult(**_arrays(), extra={"Kp": np.zeros((3, 1))})
    with pytest.raises(TypeError, match="RunResult.theta must hold real numbers"):
        RunResult(**_arrays(theta=np.zeros((10, 1)) + 1j))


def _same(a: RunResult, b: RunResult) -> None:
    for name in ("t", "r", "theta", "omega", "i_a", "u", "e", "d"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
        assert not getattr(b, name).flags.writeable, name
    assert set(a.extra) == set(b.extra)
    for key in a.extra:
        np.testing.assert_array_equal(a.extra[key], b.extra[key])
        assert not b.extra[key].flags.writeable
    with pytest.raises(TypeError):
        b.extra["new"] = np.zeros(3)  # type: ignore[index]
    assert (b.stable, b.reason, b.verdict, b.completed, b.dt) == \
        (a.stable, a.reason, a.verdict, a.completed, a.dt)


def _fsc_run():
    from lynxlab.results import fsc_controller
    return run_ijc(fsc_controller(LYNX6_MOTORS), t_end=0.1)  # has telemetry in extra


def test_pickles_and_deep_copies():
    import copy
    import pickle

    res = _fsc_run()
    assert res.extra  # the mappingproxy that used to break pickle
    _same(res, pickle.loads(pickle.dumps(res)))
    _same(res, copy.deepcopy(res))
    _same(res, copy.copy(res))


def test_round_trips_through_a_process_pool():
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(max_workers=1) as pool:
        back = pool.submit(_fsc_run).result(timeout=120)
    _same(_fsc_run(), back)


def test_plot_joints_must_be_integer_indices():
    res = run_ijc(course_pid(), t_end=0.05)
    with pytest.raises(TypeError, match="joints must hold integer joint indices"):
        res.plot(joints=[0.7])  # used to truncate to joint 0
    with pytest.raises(TypeError, match="joints"):
        res.plot(joints=[True])
    with pytest.raises(ValueError, match=r"joints must be in 0\.\.4"):
        res.plot(joints=[5])
    ax = res.plot(joints=[np.int64(1), 3])
    assert len(ax.get_lines()) >= 2


def test_a_run_stopped_at_its_first_sample_has_unstable_metrics():
    res = RunResult(**_arrays(T=1), stable=False, reason="diverged at t=0")
    assert not res.stable and not res.completed
    assert all(not m.stable and m.reason == "diverged at t=0" for m in res.metrics())


def test_metrics_agree_with_the_verdict():
    for res in (_run(), run_ijc(course_pid(), t_end=0.3)):
        bad = set(res.verdict.joints)
        assert res.stable == (not bad)
        for j, m in enumerate(res.metrics()):
            assert m.stable == (j not in bad)


# ------------------------------------------- issue 24 item 2: what "stable" means
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from lynxlab.engine.stability import BAND_FRACTION, run_verdict  # noqa: E402


def _record(y, t):
    return t, np.ones((t.size, 1)), y[:, None]


@settings(max_examples=40, deadline=None, derandomize=True)
@given(amp=st.floats(0.1, 3.0), w=st.floats(20.0, 80.0), phase=st.floats(0.0, 6.3))
def test_a_sustained_oscillation_is_not_stable(amp, w, phase):
    t = np.linspace(0.0, 3.0, 3001)
    v = run_verdict(*_record(1.0 - np.cos(w * t + phase) * amp, t))
    assert not v.stable and v.part == "oscillation", v


@settings(max_examples=40, deadline=None, derandomize=True)
@given(sigma=st.floats(3.0, 30.0), w=st.floats(5.0, 80.0))
def test_a_decaying_response_is_stable(sigma, w):
    t = np.linspace(0.0, 3.0, 3001)
    y = 1.0 - np.exp(-sigma * t) * np.cos(w * t)
    assert run_verdict(*_record(y, t)).stable


def test_growth_limits_and_divergence_are_not_stable():
    t = np.linspace(0.0, 3.0, 3001)
    falling = 1.0 - np.exp(-5 * t) + 0.01 * (np.exp(2.0 * t) - 1)  # an unstable real pole
    assert run_verdict(*_record(falling, t)).part == "growth"
    ok = 1.0 - np.exp(-5 * t)
    assert run_verdict(*_record(ok, t), limits=(-0.5, 0.9)).part == "limits"
    assert run_verdict(*_record(ok, t), limits=(-0.5, 1.5)).stable
    v = run_verdict(*_record(ok, t), ran=False, why="diverged: |theta| > 100 rad")
    assert not v.stable and v.part == "bounded" and "100 rad" in v.reason
    # a ripple inside the band is tolerated, but said
    ripple = 1.0 - np.exp(-10 * t) + 0.5 * BAND_FRACTION * np.sin(40 * t)
    v = run_verdict(*_record(ripple, t))
    assert v.stable and "ripple" in v.note


def test_the_engine_keeps_its_stable_keyword_for_early_stops():
    res = RunResult(**_arrays(), stable=False, reason="diverged: |theta| > 100 rad at t=1 s")
    assert not res.stable and res.reason.startswith("diverged") and res.verdict.part == "bounded"
    limited = RunResult(**_arrays(theta=np.full((10, 1), 2.0)), limits=(-1.0, 1.0))
    assert not limited.stable and limited.verdict.part == "limits"


def _measured_oscillation(theta, t, t_from):
    """Half peak-to-peak of the last sixth and of the sixth before it (independent of the
    rule's code: plain slicing of the last third after ``t_from``)."""
    k = np.flatnonzero(t >= t_from)[0]
    seg = theta[k:]
    h = (seg.size // 3) // 2
    A, B = seg[-2 * h:-h], seg[-h:]
    return 0.5 * np.ptp(A), 0.5 * np.ptp(B)


def test_fsc_tuner_limit_cycle_is_not_called_stable():
    # issue 24 item 2: Kp spread 1.0, slope 28, e_max/step 2.25, 0.1 N*m load: joint 5 was
    # in a sustained +-100 deg cycle about its reference and the status line said "stable".
    from lynxlab.viz.fsc_tuner import FSCSettings, FSCTuner, evaluate

    s = FSCSettings(kp_spread=1.0, slope=28.0, e_scale=2.25, load_torque=0.1)
    res = evaluate(s)
    sim = res.sim
    a_A, a_B = _measured_oscillation(sim.theta[:, 0], sim.t, s.load_time)
    oscillating = a_B > BAND_FRACTION * abs(s.step_rad) and a_B >= 0.8 * a_A
    assert res.stable == (not oscillating)  # the verdict follows the measured oscillation
    status = FSCTuner.status(None, res)  # type: ignore[arg-type]
    assert ("not stable" in status) == oscillating
    if oscillating:
        assert "oscillation" in res.reason and not sim.metrics()[0].stable


def test_columns_are_judged_on_their_own():
    """A batch with one limit-cycling column and one settled column is not stable, but
    its settled column alone is (dataclasses.replace kept the batch's verdict: the 7.8
    study printed NaN for every combination beside one that oscillated)."""
    from lynxlab.fuzzy.rule_search import result_columns

    t = np.arange(0, 1.0, 1e-3)
    calm = np.full_like(t, 0.3)
    wobble = 0.3 + 0.2 * np.sin(2 * np.pi * 5 * t)
    theta = np.column_stack([calm, wobble])
    r = np.full_like(theta, 0.3)
    z = np.zeros_like(theta)
    both = RunResult(t=t, r=r, theta=theta, omega=z, i_a=z, u=z, e=r - theta, dt=1e-3)
    assert not both.stable
    assert both.columns([0]).stable and result_columns(both, slice(0, 1)).stable
    assert not both.columns([1]).stable
    assert both.columns(slice(1, 2)).theta.shape == (t.size, 1)
    with pytest.raises(TypeError, match="cols"):
        both.columns([0.5])
    with pytest.raises(ValueError, match="cols"):
        both.columns([2])


def test_engine_results_own_their_arrays_read_only():
    """The engines hand their fresh records over without a copy (RunResult._adopt), but a
    result never aliases what the caller gave, every array is read-only, and a strided
    record (a column of the engine's state) is copied to the layout it always had."""
    T = 501
    ref = np.tile(np.deg2rad([10.0, -20.0]), (T, 1))
    runs = [simulate([THESIS_MOTOR] * 2, PID(Kp=5.0, Kd=0.1), ref, t_end=0.5),
            simulate([THESIS_MOTOR] * 2, PID(Kp=5.0, Kd=0.1, u_limit=3.0), ref, t_end=0.5),
            LinearPIDLoop([THESIS_MOTOR] * 2, 5.0, 0.0, 0.1).simulate(ref[0], t_end=0.5)]
    for res in runs:
        before = res.r.copy()
        ref[:] = 1.0
        assert np.array_equal(res.r, before) and not np.shares_memory(res.r, ref)
        for name in ("t", "r", "theta", "omega", "i_a", "u", "e", "d"):
            arr = getattr(res, name)
            assert not arr.flags.writeable, name
            assert arr.flags.c_contiguous or arr.flags.f_contiguous, name  # not strided
        ref[:] = np.deg2rad([10.0, -20.0])
    # the ordinary constructor still copies, contiguous or not
    rec = np.zeros((3, 1))
    res = RunResult(t=np.arange(3.0), r=rec, theta=rec, omega=rec, i_a=rec, u=rec, e=rec)
    assert not any(np.shares_memory(getattr(res, k), rec) for k in ("r", "theta", "e"))
    assert rec.flags.writeable


def _mixed_record(rng, n, T=1201):
    """Columns that settle, ring, grow, leave limits, with steps of reference and load."""
    t = np.arange(T) * 1e-3
    r = np.ones((T, n)) * rng.uniform(-1.0, 1.0, n)
    d = np.zeros((T, n))
    k = int(rng.integers(1, T))
    if rng.random() < 0.5:
        r[k:, int(rng.integers(n))] += 0.3
    if rng.random() < 0.5:
        d[int(rng.integers(1, T)):, int(rng.integers(n))] = 0.05
    sigma = rng.choice([-2.0, 0.0, 4.0, 30.0], n) * rng.uniform(0.5, 1.5, n)
    w = rng.uniform(5.0, 60.0, n)
    amp = rng.uniform(0.001, 0.5, n)
    theta = r - amp * np.exp(-sigma * t[:, None]) * np.cos(w * t[:, None])
    return t, r, theta, d


@settings(max_examples=30, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 40))
def test_the_verdict_does_not_depend_on_the_scan_blocks(seed, n):
    """run_verdict scans a record a block of rows at a time (a batch's (T, n) temporaries
    are not made whole); any block size gives the verdict of one whole-record block."""
    import lynxlab.engine.stability as stab

    t, r, theta, d = _mixed_record(np.random.default_rng(seed), n)
    lim = (np.full(n, -1.2), np.full(n, 1.2))
    verdicts = []
    for block in (1, 7 * n, 10**9):
        saved = stab._BLOCK
        stab._BLOCK = block
        try:
            verdicts.append((run_verdict(t, r, theta, d=d), run_verdict(t, r, theta),
                             run_verdict(t, r, theta, d=d, limits=lim)))
        finally:
            stab._BLOCK = saved
    assert verdicts[0] == verdicts[1] == verdicts[2]
