"""Exercises of section 3.6 (step-response metrics): catalog entries and reference answers.

Both exercises read the section's one response: the Table 2.2 motor under the Appendix B
PID gains (:func:`lynxlab.ijc.course_pid_gains`) stepping to the first joint's Chapter 6
target, simulated once per session by :func:`response` exactly as the notebook does, and
measured with :func:`lynxlab.metrics.step_metrics` (thesis §3.2.2, eqs. 3.10-3.11).
"""

from __future__ import annotations

import functools

import numpy as np

from .. import thesis
from ..engine import simulate
from ..ijc import course_pid_gains
from ..metrics import step_metrics
from ..motor import THESIS_MOTOR
from ..pid import PID, pid_tf
from .checks import section

__all__ = ["EXERCISES", "response", "dominant_pair"]

_m = THESIS_MOTOR
_s = section("book/03_pid_control/06_step_response_metrics.ipynb")


def _gains() -> tuple:
    g = course_pid_gains((_m,))
    return float(g.Kp[0]), float(g.Ki[0]), float(g.Kd[0])


@functools.cache
def response() -> tuple:
    """The section's step response, computed once per session (arrays read-only).

    Table 2.2 motor, Appendix B PID, 0 -> 120 deg (joint 1's Chapter 6 move), 1 s at 1 kHz:
    the run of the notebook's first code cell.

    Returns
    -------
    t : ndarray
        Time, s.
    y : ndarray
        Joint angle, rad.
    r : float
        The reference, rad.
    """
    r = float(np.deg2rad(thesis.DESIRED_DEG[0]))
    res = simulate(_m, PID(*_gains()), [r], t_end=1.0)
    t, y = np.array(res.t), np.array(res.theta[:, 0])
    t.flags.writeable = y.flags.writeable = False
    return t, y, r


def dominant_pair() -> complex:
    """The closed loop's dominant complex pole (upper half plane), rad/s.

    The loop is ``feedback(PID(s) G(s), 1)`` with the section's gains (continuous time);
    ``zeta = -Re p / |p|`` and ``omega_n = |p|`` feed eqs. 3.10 and 3.11.

    Returns
    -------
    complex
        The pole of the complex pair nearest the imaginary axis.
    """
    import control  # here, not at import: python-control (with scipy.signal) costs ~2 s of
    # CPU, paid by every notebook that imports lynxlab.exercises for check()

    T = control.feedback(pid_tf(*_gains()) * _m.tf(), 1)
    return complex(min((p for p in T.poles() if p.imag > 0), key=lambda p: abs(p.real)))


def _interpolated_rise_time_ms() -> float:
    """10-90 % rise time with the crossings interpolated linearly between samples, ms."""
    t, y, r = response()
    k = int(np.argmax(y))  # the response rises monotonically up to its peak
    t10, t90 = np.interp([0.1 * r, 0.9 * r], y[:k], t[:k])
    return float((t90 - t10) * 1e3)


def _settling_times() -> list:
    """[5 % settling time, 2 % settling time, 3/(zeta omega_n)], s."""
    t, y, r = response()
    zeta_wn = -dominant_pair().real
    return [float(step_metrics(t, y, r, settling_threshold=0.05).settling_time),
            float(step_metrics(t, y, r).settling_time), 3.0 / zeta_wn]


EXERCISES = (
    _s("ex-3-6-1", "The rise time between samples", "computation", "value",
       _interpolated_rise_time_ms, unit="ms", atol=0.02, rtol=0.0,
       fixed="measures the one response the section draws and discusses"),
    _s("ex-3-6-2", "A 5 % settling band", "computation", "value",
       _settling_times, unit="s", atol=1e-3, rtol=0.0,
       fixed="measures the one response the section draws and discusses"),
)
