"""Section 7.6's study (lynxlab.results.coupled_dynamics): the printed numbers hold with
half the step, the stable rule means what it says, and bad input is named."""

import math

import numpy as np
import pytest

from lynxlab.dynamics import LYNX6_ARM, LinkInertia, ModelFeedforward
from lynxlab.ijc import course_pid
from lynxlab.motor import LYNX6_MOTORS, THESIS_MOTOR
from lynxlab.results import coupled_dynamics as study


def _holds(a, b, sig=3):
    """``b`` equals ``a`` to the ``sig`` significant digits ``a`` is printed with."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    unit = 10.0 ** (np.floor(np.log10(np.maximum(np.abs(a), 1e-300))) - (sig - 1))
    return np.all(np.abs(a - b) <= 0.5 * unit + 1e-12)


# "auto" picks 2 sub-steps for these runs; 4 is the step halved
HALF = 4


def test_chapter6_runs_stop_at_the_same_time_with_half_the_step():
    a = study.chapter6_runs(t_end=1.5)
    b = study.chapter6_runs(t_end=1.5, substeps=HALF)
    for name in a:
        assert a[name].verdict == b[name].verdict and not a[name].verdict[0]
        assert _holds(a[name].coupled.t[-1], b[name].coupled.t[-1])


def test_real_servo_numbers_hold_with_half_the_step():
    a = study.real_servo_runs(t_end=3.0)
    b = study.real_servo_runs(t_end=3.0, substeps=HALF)
    assert study.verdict(a.coupled) == study.verdict(b.coupled) == (True, "stable")
    assert _holds(a.deviation_deg, b.deviation_deg)
    assert _holds(np.degrees(np.abs(a.coupled.e[-1])), np.degrees(np.abs(b.coupled.e[-1])))


def test_servo_sensitivity_holds_with_half_the_step():
    a = study.real_servo_sensitivity()
    b = study.real_servo_sensitivity(substeps=HALF)
    for ra, rb in zip(a, b, strict=True):
        assert ra[3] == rb[3] and _holds(ra[2], rb[2])


def test_gear_sweep_numbers_hold_with_half_the_step():
    grs = [10, 30, 100]
    a = study.gear_sweep(grs, t_end=0.8)
    b = study.gear_sweep(grs, t_end=0.8, substeps=HALF)
    assert a.stable.all() and b.stable.all()
    assert _holds(a.worst_swept(), b.worst_swept())
    assert round(a.threshold()) == round(b.threshold())
    assert _holds(study.loglog_slopes(a), study.loglog_slopes(b), sig=2)


def test_tracking_table_holds_with_half_the_step():
    a = study.tracking_comparison(10.0)
    b = study.tracking_comparison(10.0, substeps=HALF)
    for k in a:
        assert study.verdict(a[k]) == study.verdict(b[k])
        assert _holds(np.degrees(np.abs(a[k].e).max(0)), np.degrees(np.abs(b[k].e).max(0)))


def test_the_motor_only_baseline_takes_most_of_the_feedforward_gain_at_gr_10():
    c = study.feedforward_credit(study.tracking_comparison(10.0))
    assert c["ct"] < c["motor"] < c["pid"]
    assert c["arm_share"] < 50  # the arm model earns the smaller part


def test_verdict_rejects_an_oscillation_and_accepts_a_settled_run():
    from lynxlab.engine import RunResult

    t = np.arange(0, 1.0, 1e-3)
    wobble = 0.2 * np.sin(2 * np.pi * 5 * t)[:, None]  # +-11 deg limit cycle
    z = np.zeros_like(wobble)
    osc = RunResult(t=t, r=z, theta=wobble, omega=z, i_a=z, u=z, e=-wobble, dt=1e-3)
    ok, why = study.verdict(osc)
    assert not ok and ("oscillation" in why or "not settled" in why), why
    calm = RunResult(t=t, r=z, theta=z + 0.3, omega=z, i_a=z, u=z, e=z - 0.3, dt=1e-3)
    assert study.verdict(calm) == (True, "stable")


def test_min_stable_gr_agrees_with_the_pole_map():
    g = study.min_stable_gr(0)
    g_ok, g_bad = (study.course_pid_gains(study.servo_motors(x)) for x in (1.05 * g, 0.95 * g))
    from lynxlab.dynamics import pid_pole_map

    ok = pid_pole_map(LYNX6_ARM, study.servo_motors(1.05 * g), g_ok.Kp, g_ok.Ki, g_ok.Kd)
    bad = pid_pole_map(LYNX6_ARM, study.servo_motors(0.95 * g), g_bad.Kp, g_bad.Ki, g_bad.Kd)
    assert ok.stable[0] and not bad.stable[0]
    assert math.isfinite(study.critical_ratio()) and study.critical_ratio() > 1


@pytest.mark.parametrize("call, word", [
    (lambda: study.reflected_inertia_ratio(LYNX6_ARM, LYNX6_MOTORS[:3]), "motors"),
    (lambda: study.coupled_trials(("PID",), []), "motor_sets"),
    (lambda: ModelFeedforward(course_pid(), LYNX6_ARM, LYNX6_MOTORS[:3]), "motors"),
    (lambda: ModelFeedforward(course_pid(), LYNX6_ARM, LYNX6_MOTORS, mode="magic"), "mode"),
    (lambda: LinkInertia(0.1, (0, 0, 0), np.diag([1e-4, 1e-4, 3e-4])), "triangle"),
])
def test_bad_input_is_named(call, word):
    with pytest.raises(ValueError, match=word):
        call()


def test_holding_home_fraction():
    h = study.holding_home()
    assert h["fraction"][6.0] < h["fraction"][4.8]
    stall = study.HS422.stall_torque[4.8].value
    assert h["g_home"][1] == pytest.approx(2 * h["fraction"][4.8] * stall)
    assert THESIS_MOTOR.Jm > 0


def test_the_page_types_no_measured_number():
    """Every quantitative statement of 7.6's prose comes from a cell (glue): the only
    decimals typed in its markdown are references (equations, tables, sections) and the
    rules' own parameters."""
    import json
    import re
    from pathlib import Path

    nb = json.loads((Path(__file__).parents[1] / "book/07_beyond_the_thesis/"
                     "06_coupled_dynamics.ipynb").read_text())
    allowed = {"2.2", "2.5", "2.20", "2.24", "2.28", "6.1", "6.2", "7.1", "7.3",  # references
               "0.5", "0.2", "0.8", "0.7", "1.3", "4.8"}  # rules, data-sheet voltage
    typed = []
    for c in nb["cells"]:
        if c["cell_type"] != "markdown" or "lynxlab_exercise" in c["metadata"]:
            continue
        s = re.sub(r"\{glue:text\}`[^`]*`", "", "".join(c["source"]))
        s = re.sub(r"\$[^$]*\$", "", s)
        typed += [x for x in re.findall(r"(?<![\w.-])\d+\.\d+(?![\w])", s) if x not in allowed]
        # angles and shares: the rules' tolerances, the joint stop, the +-30 % scale and the
        # parts table's +-30-40 % uncertainties
        typed += [x for x in re.findall(r"(?<![\w.-])\d+(?:\.\d+)?\s*(?:°|%|&nbsp;%)", s)
                  if x.replace(" ", "") not in {"0.5°", "1°", "180°", "30%", "40%"}]
    assert not typed, f"typed measured numbers in 7.6's prose: {typed}"


def test_course_gains_of_a_repeated_motor_are_its_own_design():
    # the designs are cached per distinct motor (a servo set repeats one motor on four
    # joints): each joint's gains are still that joint's own Appendix B design
    from lynxlab.ijc import course_pid_gains
    from lynxlab.tuning import root_locus_design

    motors = study.servo_motors(7.0)
    g = course_pid_gains(motors)
    for j, m in enumerate(motors):
        d = root_locus_design(m.tf(), overshoot_pct=10.0, speedup=1.5, pi_zero=0.1)
        assert (g.Kp[j], g.Ki[j], g.Kd[j]) == (d.Kp, d.Ki, d.Kd)
    with pytest.raises(ValueError):
        g.Kp[0] = 0.0  # the shared design's gains are read-only copies
