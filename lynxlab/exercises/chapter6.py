"""Exercises of Chapter 6 (results on the Lynx6): catalog entries and reference answers.

Reference answers come from the course's studies (the cached runs of :mod:`lynxlab.exercises.runs`,
the course's ``check_claims``, the feedforward study); each is computed once.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from .. import thesis
from ..checks import real_scalar
from ..feedforward import LoadFeedforward
from ..fuzzy import thesis_flc
from ..ijc import course_pid, course_pid_gains, ijc_metrics, run_ijc
from ..motor import LYNX6_MOTORS
from ..pid import PID
from ..results import check_claims
from ..results.case_study import scaled_load_deviation
from .checks import rubric, section
from .runs import case_study, flc_metrics, motor5_study, pid_metrics

__all__ = ["EXERCISES", "wrist_deviation", "thesis_torque", "os_reduction_motor1",
           "crossing_time", "flc_rise_time", "flc_average_overshoot"]

_DIR = "book/06_results/"
_TORQUE = -0.01  # N m, the page's load step

# --- 6.1 PID and independent joint control -------------------------------------------------
_s = section(_DIR + "01_pid_independent_joint_control.ipynb")


@functools.cache
def _deviations() -> tuple:
    g = course_pid_gains(LYNX6_MOTORS)

    def make():
        return PID(g.Kp, g.Ki, g.Kd)

    # by linearity (joint 5 would leave the engine's 100 rad bound under the full load)
    dev = scaled_load_deviation(make, _TORQUE).deg
    dev_ff = scaled_load_deviation(make, _TORQUE, feedforward=LoadFeedforward(LYNX6_MOTORS)).deg
    return tuple(float(d) for d in dev), tuple(float(d) for d in dev_ff)


def wrist_deviation(d: float = _TORQUE) -> float:
    """The wrist roll's largest deviation without feedforward under the load step ``d``, in
    rad, by linearity from the page's -0.01 N m run (ex-6-1-1).

    Parameters
    ----------
    d : float
        The load torque in N m.
    """
    return math.radians(_deviations()[0][4]) * abs(d) / abs(_TORQUE)


def thesis_torque(dev_deg: float = thesis.CH6_DISTURBANCE["theta1_without_ff_deg"]) -> float:
    """The load torque (magnitude, N m) that gives a theta1 deviation of ``dev_deg`` degrees
    without feedforward in our loop, by linearity (ex-6-1-2; the page's: the thesis's).

    Parameters
    ----------
    dev_deg : float
        The deviation in degrees.
    """
    return abs(_TORQUE) * float(dev_deg) / _deviations()[0][0]


_S61 = (
    _s("ex-6-1-1", "The wrist-roll deviation, in SI units", "computation", "value",
       wrist_deviation, unit="rad", rtol=2e-2),
    _s("ex-6-1-2", "The torque behind the thesis's deviation", "computation", "value",
       thesis_torque, unit="N m", rtol=1e-2),
    _s("ex-6-1-3", "Reading Table 6.3 without units", "interpretation", "rubric",
       rubric("Compares the printed overshoot with ours both as a fraction and as a percent "
              "and says which reading makes the numbers plausible.",
              "Does the same for the SSE (rad or deg), using the size of the step.",
              "States what can and cannot be concluded when a table gives no units, gains or "
              "read-out time.")),
)

# --- 6.2 the FLC on the arm ----------------------------------------------------------------
_s = section(_DIR + "02_flc_on_the_arm.ipynb")


def _flc_pid_metrics() -> tuple:
    return flc_metrics(), pid_metrics()


def os_reduction_motor1(target_deg: float = thesis.DESIRED_DEG[0]) -> float:
    """100 (1 - OS_FLC / OS_PID) on motor 1 (%) for a move from home to ``target_deg``
    (ex-6-2-2; default the chapter's 120°). The joints do not interact, so joint 1 is run
    alone for another target (the FLC is not linear: its overshoot depends on the step).

    Parameters
    ----------
    target_deg : float
        Joint 1's target in degrees.
    """
    t = real_scalar("target_deg", target_deg)
    if t == float(thesis.DESIRED_DEG[0]):
        flc, pid = (m[0].overshoot_pct for m in _flc_pid_metrics())
    else:
        flc, pid = _joint1_overshoots(t)
    return 100.0 * (1.0 - flc / pid)


@functools.lru_cache(maxsize=256)
def _joint1_overshoots(target_deg: float) -> tuple:
    """(FLC, PID) overshoots (%) of joint 1 run alone to ``target_deg``."""
    motors = LYNX6_MOTORS[:1]
    return tuple(float(ijc_metrics(run_ijc(c, motors=motors, target_deg=(target_deg,)))[0]
                       .overshoot_pct) for c in (thesis_flc(), course_pid(motors)))


def crossing_time(t, y, level: float) -> float:
    """The first time ``y`` reaches ``level``, interpolated linearly between the two samples
    around the crossing (NaN if it never does).

    Parameters
    ----------
    t, y : array_like
        Time (s) and the signal, same length.
    level : float
        The level to cross (``y[0]`` below it).
    """
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    above = np.flatnonzero(y >= level)
    if above.size == 0:
        return math.nan
    i = int(above[0])
    if i == 0:
        return float(t[0])
    return float(t[i - 1] + (level - y[i - 1]) * (t[i] - t[i - 1]) / (y[i] - y[i - 1]))


@functools.lru_cache(maxsize=256)
def flc_rise_time(target_deg: float = float(thesis.DESIRED_DEG[0])) -> float:
    """The FLC's 10-90 % rise time (s) on the base joint for a move from home to
    ``target_deg``, the crossings interpolated between samples (ex-6-2-1; the page prints
    the sampled figure for 120°). Joint 1 is run alone (the joints do not interact).

    Parameters
    ----------
    target_deg : float
        Joint 1's target in degrees.
    """
    target = real_scalar("target_deg", target_deg)
    run = run_ijc(thesis_flc(), motors=LYNX6_MOTORS[:1], target_deg=(target,))
    y, r = np.asarray(run.theta[:, 0]), math.radians(target)
    return crossing_time(run.t, y, 0.9 * r) - crossing_time(run.t, y, 0.1 * r)


def flc_average_overshoot(joints=(1, 2, 3, 4, 5)) -> float:
    """The FLC's overshoot averaged over ``joints`` (1-5) of the chapter's comparison, as a
    fraction (ex-6-4-1; the page's: all five).

    Parameters
    ----------
    joints : sequence of int
        Joint numbers 1-5, each at most once.
    """
    idx = [int(j) - 1 for j in joints]
    if not idx or len(set(idx)) != len(idx) or not all(0 <= i < 5 for i in idx):
        raise ValueError(f"joints must be distinct joint numbers 1-5, got {joints!r}")
    return float(np.mean(case_study().array("FLC")[idx, 0]) / 100.0)


_S62 = (
    _s("ex-6-2-1", "The FLC's rise time on the base joint, between samples", "computation",
       "value", flc_rise_time, unit="s", rtol=1e-3),
    _s("ex-6-2-2", "Overshoot reduction, motor 1", "computation", "value",
       os_reduction_motor1, unit="%", rtol=2e-2, atol=0.1),
    _s("ex-6-2-3", "Is 'the FLC is better' supported?", "interpretation", "rubric",
       rubric("Names the figures in which the FLC beats the PID and those in which it does "
              "not, per joint, from Tables 6.3 and 6.4 as recomputed.",
              "Distinguishes a claim about these particular gains from a claim about fuzzy "
              "control in general (both controllers could be re-tuned).",
              "States a rule for 'supported' (e.g. same sign and within a stated factor of the "
              "printed reduction) and applies it.")),
)

# --- 6.3 motor 5: classical against the supervisor -----------------------------------------
_s = section(_DIR + "03_motor5_fsc.ipynb")


def _m5() -> dict:
    s = motor5_study()
    return {"classical": dict(s.metrics["classical"]), "fsc": dict(s.metrics["fsc"])}


def _reduction(key: str) -> float:
    a, b = _m5()["classical"][key], _m5()["fsc"][key]
    return 100.0 * (1.0 - b / a)


_S63 = (
    _s("ex-6-3-1", "Overshoot and settling-time reductions", "computation", "value",
       lambda: [_reduction("overshoot_pct"), _reduction("settling_time")], unit="%",
       rtol=2e-2, atol=0.1,
       fixed=("the chapter's motor-5 study (both controllers, 8 s of runs) prints these "
              "reductions; no cheap per-student change of it keeps the question's sense")),
    _s("ex-6-3-2", "Which baseline is fair?", "interpretation", "rubric",
       rubric("Explains that a reduction is relative to a baseline, and that the thesis's "
              "baseline (Ziegler-Nichols) overshoots a lot.",
              "Compares with the course's root-locus baseline and what happens to the "
              "supervisor's advantage there.",
              "Concludes what a fair comparison needs: both controllers tuned to the same "
              "specification.")),
)

# --- 6.4 the complete comparison -----------------------------------------------------------
_s = section(_DIR + "04_complete_comparison.ipynb")


def _averages(name: str) -> tuple:
    return tuple(float(v) for v in case_study().averages(name))


_S64 = (
    _s("ex-6-4-1", "Average overshoot of the FLC", "computation", "value",
       flc_average_overshoot, unit="(fraction)", rtol=2e-2),
    _s("ex-6-4-2", "Centring the supervisor's ranges", "interpretation", "rubric",
       rubric("Reads the table of FSC(ZN), FSC(course) and PID overshoots and rise times.",
              "Explains that the supervisor moves the gains inside a range, so its response is "
              "bounded by the gains at the range's ends: the centre decides most of it.",
              "Concludes that 'FSC beats PID' depends on where the ranges are centred.")),
)

# --- 6.5 the claims ------------------------------------------------------------------------
_s = section(_DIR + "05_claims.ipynb")


@functools.cache
def _verdicts() -> tuple:
    v = check_claims(case_study(), motor5_study())
    return tuple(x.verdict for x in v)


_S65 = (
    _s("ex-6-5-1", "Count the confirmed claims", "computation", "integer",
       lambda: sum(v == "confirmed" for v in _verdicts()),
       fixed="a count of the claims the chapter's study confirms"),
    _s("ex-6-5-2", "Argue one verdict", "interpretation", "rubric",
       rubric("Picks one claim and quotes the thesis's number and ours.",
              "States the rule the page uses for the verdict and shows the arithmetic.",
              "Says what new information (a unit, the gains, a read-out time) would change "
              "the verdict, and in which direction.")),
)

EXERCISES = _S61 + _S62 + _S63 + _S64 + _S65
