"""Exercises of Chapter 7, sections 7.1-7.5 (beyond the thesis): catalog entries and answers.

Reference answers come from :mod:`lynxlab.trajectory`, :mod:`lynxlab.ijc`,
:mod:`lynxlab.fuzzy.takagi_sugeno` and :mod:`lynxlab.sliding_mode`.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from .. import thesis, trajectory
from ..fuzzy import flc
from ..fuzzy.takagi_sugeno import SugenoSystem
from ..motor import LYNX6_MOTORS, THESIS_MOTOR
from ..sliding_mode import SlidingModeController
from .checks import rubric, section
from .runs import pid_run

__all__ = ["EXERCISES"]

_DIR = "book/07_beyond_the_thesis/"
_Q0, _QF, _T = np.radians(thesis.HOME_DEG), np.radians(thesis.DESIRED_DEG), 1.0

# --- 7.1 smooth trajectories ---------------------------------------------------------------
_s = section(_DIR + "01_smooth_trajectories.ipynb")


def _quintic_peak_acceleration() -> float:
    """Joint 1's quintic acceleration at its extremum t = T (1/2 - sqrt(3)/6)."""
    t_star = _T * (0.5 - math.sqrt(3.0) / 6.0)
    return float(trajectory.quintic(_Q0, _QF, _T).acceleration(t_star)[0])


_S71 = (
    _s("ex-7-1-1", "Peak speed of the cubic", "derivation", "value",
       lambda: float(trajectory.cubic(_Q0, _QF, _T).velocity(_T / 2)[0]), unit="rad/s",
       rtol=1e-3),
    _s("ex-7-1-2", "Peak acceleration of the quintic", "derivation", "value",
       _quintic_peak_acceleration, unit="rad/s²", rtol=1e-3),
    _s("ex-7-1-3", "Choosing the move time", "design", "rubric",
       rubric("States a requirement in numbers (e.g. peak voltage under 12 V, tracking error "
              "under 1°) before choosing T.",
              "Uses the move-time table: effort falls roughly as 1/T² for a polynomial move, "
              "tracking error with T as well.",
              "Picks a T and a polynomial, and justifies the quintic (or cubic) by its "
              "acceleration at the start and the end (a jump in current or not).")),
)

# --- 7.2 voltage limits and sampling -------------------------------------------------------
_s = section(_DIR + "02_voltage_limits_and_sampling.ipynb")


def _peak_voltage_joint1() -> float:
    return float(np.abs(pid_run().u[:, 0]).max())


_S72 = (
    _s("ex-7-2-1", "The voltage the step asks for", "computation", "value",
       _peak_voltage_joint1, unit="V", rtol=1e-3),
    _s("ex-7-2-2", "Limits and slow sampling", "interpretation", "rubric",
       rubric("Explains why a voltage limit lengthens the rise time and why the overshoot can "
              "grow (the integrator winds up while the voltage is capped).",
              "Explains why a slower sampling rate adds delay (about half a sample from the "
              "zero-order hold) and so erodes the phase margin: overshoot grows, then the loop "
              "goes unstable.",
              "Quotes the sample time at which the base joint's loop is lost in the table.")),
)

# --- 7.3 parameter uncertainty -------------------------------------------------------------
_s = section(_DIR + "03_parameter_uncertainty.ipynb")


def _speed_gain(motor) -> float:
    return motor.Kt / (motor.Ra * motor.Bm + motor.Kt * motor.Kb)


def _speed_gain_band() -> list:
    m = THESIS_MOTOR
    return [_speed_gain(replace(m, Kt=f * m.Kt, Kb=f * m.Kb)) for f in (0.8, 1.2)]


_S73 = (
    _s("ex-7-3-1", "How the torque constant moves the speed gain", "derivation", "value",
       _speed_gain_band, unit="rad/(V s)", rtol=1e-3),
    _s("ex-7-3-2", "Which controller is robust?", "interpretation", "rubric",
       rubric("Defines robustness by a measurable figure (the 5-95 % spread of overshoot and "
              "rise time over the trials) before comparing.",
              "Reads the spreads from the table and names the narrowest per figure.",
              "Says how many trials were run and whether the difference is larger than what "
              "a different seed might give.")),
)

# --- 7.4 Takagi-Sugeno ---------------------------------------------------------------------
_s = section(_DIR + "04_takagi_sugeno.ipynb")

_S74 = (
    _s("ex-7-4-1", "A Sugeno output by hand", "computation", "value",
       lambda: float(SugenoSystem(flc.thesis_flc_system()).evaluate(30.0, -10.0)[0]),
       unit="(fuzzy units)", rtol=1e-3, atol=1e-3),
    _s("ex-7-4-2", "Mamdani or Sugeno for the arm", "interpretation", "rubric",
       rubric("Compares the two surfaces: where they differ most and by how much of the span.",
              "Compares the step figures on the arm (overshoot, rise time, SSE).",
              "Weighs cost and transparency: a weighted average of constants against a "
              "centroid of a clipped set.")),
)

# --- 7.5 sliding mode ----------------------------------------------------------------------
_s = section(_DIR + "05_sliding_mode.ipynb")
_LAM = 60.0


def _settle_on_surface() -> float:
    """Time for e(t) = (1 + lam t) exp(-lam t) to fall to 2 % (r = 3: double pole at -lam)."""
    from scipy.optimize import brentq  # here: every notebook imports the checker, few this

    return float(brentq(lambda t: (1 + _LAM * t) * math.exp(-_LAM * t) - 0.02, 1e-9, 1.0))


_S75 = (
    _s("ex-7-5-1", "Relative degrees of the joint models", "computation", "integer",
       lambda: [m.order for m in SlidingModeController(LYNX6_MOTORS, lam=_LAM, K=20000.0,
                                                       phi=500.0).models]),
    _s("ex-7-5-2", "How fast the error dies on the surface", "derivation", "value",
       _settle_on_surface, unit="s", rtol=2e-3),
)

EXERCISES = _S71 + _S72 + _S73 + _S74 + _S75
