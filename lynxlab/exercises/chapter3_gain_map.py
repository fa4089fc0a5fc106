"""Exercises of section 3.7 (a gain map over (K_p, K_d)): catalog entries and reference answers.

The two checked exercises read the section's one map: joint 1's motor (``LYNX6_MOTORS[0]``,
Table 2.2) under the Appendix B integral gain (:func:`lynxlab.ijc.course_pid_gains`), a
1 rad step over 2 s at 1 kHz on a 50 x 50 grid of ``K_p`` in [1, 120] V/rad and ``K_d`` in
[0, 0.5] V s/rad, computed once per session by :func:`section_map` exactly as the notebook
does (:func:`lynxlab.tuning.gain_map.gain_map`; thesis §3.2.2 and Table 3.1).
"""

from __future__ import annotations

import functools

import numpy as np

from ..checks import readonly, real_scalar
from ..ijc import course_pid_gains
from ..motor import LYNX6_MOTORS
from ..tuning.gain_map import GainMap, gain_map, stability_limit_kp
from .checks import rubric, section

__all__ = ["EXERCISES", "section_map", "design_gains", "boundaries", "row_limit", "KP_AXIS",
           "KD_AXIS", "LIMIT_ATOL"]

_s = section("book/03_pid_control/07_gain_map.ipynb")

#: The notebook's grid axes, V/rad and V s/rad (read-only).
KP_AXIS = readonly(np.linspace(1.0, 120.0, 50))
KD_AXIS = readonly(np.linspace(0.0, 0.5, 50))


def design_gains() -> tuple:
    """Joint 1's Appendix B gains (:func:`lynxlab.ijc.course_pid_gains`, first joint).

    Returns
    -------
    tuple of float
        ``(Kp, Ki, Kd)`` in V/rad, V/(rad s), V s/rad.
    """
    g = course_pid_gains()
    return tuple(float(v[0]) for v in (g.Kp, g.Ki, g.Kd))


@functools.lru_cache(maxsize=1)
def section_map() -> GainMap:
    """The section's gain map, computed once per session (the notebook's first code cell).

    Joint 1's motor, the design ``Ki``, a 1 rad step, 2 s at 1 kHz, the 50 x 50 grid
    :data:`KP_AXIS` x :data:`KD_AXIS`.

    Returns
    -------
    GainMap
        Frozen, with read-only arrays.
    """
    return gain_map(LYNX6_MOTORS[0], KP_AXIS, KD_AXIS, Ki=design_gains()[1],
                    step_rad=1.0, t_end=2.0)


def row_limit(threshold: float = 20.0) -> list:
    """[largest grid Kp on the design's Kd row with overshoot < ``threshold`` % (V/rad), % above
    Kp0] (ex-3-7-1; the page's 20 %).

    Parameters
    ----------
    threshold : float
        The overshoot bound in %, above the row's smallest overshoot.
    """
    threshold = real_scalar("threshold", threshold, positive=True)
    gm = section_map()
    Kp0, _, Kd0 = design_gains()
    row = gm.overshoot_pct[np.argmin(np.abs(gm.Kd - Kd0))]
    below = np.flatnonzero(row < threshold)  # NaN cells compare False
    if below.size == 0:
        raise ValueError(f"threshold must exceed the row's smallest overshoot, got {threshold!r}")
    kp = float(gm.Kp[below.max()])
    return [kp, 100.0 * (kp / Kp0 - 1.0)]


#: Tolerance of ex-3-7-3 on each entry (V/rad on the limits, percentage points on the
#: shortfall): half a grid step of :data:`KP_AXIS`, so the limit read between the last
#: stable and the first unstable grid point is accepted, and the first unstable grid point
#: itself (a full step beyond the limit at worst) is not.
LIMIT_ATOL = 0.5 * float(KP_AXIS[1] - KP_AXIS[0])


def boundaries(Kd: float = 0.0) -> list:
    """[Kp limit continuous, sampled at 1 kHz (V/rad), % the sampled one falls short] at
    ``Kd`` (ex-3-7-3; the page's Kd = 0).

    The true limits, by bisection on the closed-loop poles
    (:func:`lynxlab.tuning.gain_map.stability_limit_kp`), not the grid's first unstable
    point; the continuous one is eq. 3.7's critical gain with the design's small ``Ki``
    (the sampled one at the map's 1 ms, without computing the map).

    Parameters
    ----------
    Kd : float
        The derivative gain in V s/rad, >= 0.
    """
    Kd = real_scalar("Kd", Kd)
    if Kd < 0:
        raise ValueError(f"Kd must be >= 0 V s/rad, got {Kd!r}")
    Ki = design_gains()[1]
    cont = stability_limit_kp(LYNX6_MOTORS[0], Ki, Kd)
    samp = stability_limit_kp(LYNX6_MOTORS[0], Ki, Kd, dt=1e-3)
    return [cont, samp, 100.0 * (1.0 - samp / cont)]


EXERCISES = (
    _s("ex-3-7-1", "How far Kp can go on the design's row", "computation", "value",
       row_limit, unit="[V/rad, %]", atol=0.1, rtol=0.0),
    _s("ex-3-7-2", "The map without the integral term", "interpretation", "rubric",
       rubric("Computes the PD map with gain_map(motor, Kp_axis, Kd_axis, Ki=0.0) and "
              "compares the overshoot cell by cell (|difference| > 5 points).",
              "Finds that only the first column, Kp = 1 V/rad, changes that much (by up to "
              "about 20 points) and that neither stability boundary moves on this grid.",
              "Explains with the PI zero at -Ki/Kp (about -0.1 1/s at the design) beside the "
              "integrator's pole at 0: at large Kp the pair nearly cancels far below the "
              "crossover, so the fast poles and the first overshoot are unchanged.",
              "Adds that at small Kp the zero moves out and the slow pair shapes the "
              "response.")),
    _s("ex-3-7-3", "The two stability limits on a Kd row", "computation", "value",
       boundaries, unit="[V/rad, V/rad, %]", atol=LIMIT_ATOL, rtol=0.0),
)
