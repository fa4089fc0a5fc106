"""Exercises of Chapter 5 (fuzzy supervisory control): catalog entries and reference answers.

Reference answers come from :mod:`lynxlab.supervisory`, the course's ``fsc_ranges``
and the simulation engine (motor 5, eq. 6.1).
"""

from __future__ import annotations

import functools

import numpy as np

from ..checks import frozen_mapping, real_array
from ..engine import simulate
from ..ijc import course_pid_gains
from ..metrics import step_metrics
from ..motor import LYNX6_MOTORS, MOTOR5
from ..results import fsc_ranges
from ..supervisory import FuzzySupervisor, FuzzySupervisoryPID, SupervisorError
from .checks import band_message, rubric, section

__all__ = ["EXERCISES", "FSC_SPEC", "fsc_step", "kp_joint1", "supervisor_outputs",
           "s_centroid", "ranges_around"]

_DIR = "book/05_fuzzy_supervisory_control/"

# --- 5.1 structure and rules ---------------------------------------------------------------
_s = section(_DIR + "01_structure_and_rules.ipynb")


def supervisor_outputs(e: float = 1.0, de: float = 0.0) -> np.ndarray:
    """[K'p, K'i, K'd] of the supervisor (rescaled) at the normalised error ``e`` and
    change of error ``de`` (ex-5-1-1 at (0, 0); ex-5-1-2, the page's (1, 0)).

    Parameters
    ----------
    e, de : float
        In [-1, 1].
    """
    return np.array([float(v) for v in FuzzySupervisor().evaluate(e, de)])


def s_centroid(slope: float = 15.0) -> float:
    """The centroid of K'p when only S fires, without rescaling, for the sigmoid
    1/(1 + exp(slope (x - 0.5))) on [0, 1] (ex-5-2-1; the page's slope 15).

    Parameters
    ----------
    slope : float
        The sigmoid's slope, > 0.
    """
    return float(FuzzySupervisor(rescale=False, slope=slope).raw_bounds["Kp"][0])


_S51 = (
    _s("ex-5-1-1", "The supervisor at rest", "derivation", "value",
       lambda: supervisor_outputs(0.0, 0.0), unit="", atol=2e-3, rtol=0.0,
       fixed=("'at rest' is the one state e = de = 0 (the answer is read off the rule tables, "
              "as the page's rule check does); 5.1-2 varies the state per student")),
    _s("ex-5-1-2", "The supervisor far from the target", "computation", "value",
       supervisor_outputs, unit="", atol=2e-3, rtol=0.0),
    _s("ex-5-1-3", "Reading the rule tables", "interpretation", "rubric",
       rubric("Describes the pattern of the K'p table: big far from the target (large |e|), "
              "small near it, and why (fast approach, then no overshoot).",
              "Does the same for K'd (small far away, big near the target: damping where "
              "overshoot is born) and K'i (small while |e| is large: no wind-up).",
              "Relates one cell to the step response: the state (e, Δe) just before the "
              "overshoot and the gains the table gives there.")),
)

# --- 5.2 MIMO, MISO and gain ranges --------------------------------------------------------
_s = section(_DIR + "02_mimo_miso_and_gains.ipynb")


def kp_joint1(k_prime: float = 0.25) -> float:
    """Joint 1's Kp for the supervisor output ``k_prime`` (eq. 5.3), in V/rad (ex-5-2-2).

    Parameters
    ----------
    k_prime : float
        K'p in [0, 1] (default the page's 0.25).
    """
    rg = fsc_ranges(LYNX6_MOTORS)["Kp"]
    return float(rg.Kmin[0] + k_prime * (rg.Kmax[0] - rg.Kmin[0]))


_S52 = (
    _s("ex-5-2-1", "The centroid of S alone", "derivation", "value",
       s_centroid, unit="",
       atol=2e-3, rtol=0.0),
    _s("ex-5-2-2", "From K'p to Kp (eq. 5.3)", "computation", "value",
       kp_joint1, unit="V/rad", rtol=1e-3),
    _s("ex-5-2-3", "Why MIMO and MISO agree", "interpretation", "rubric",
       rubric("Notes that the rules of the three outputs share their antecedents and that "
              "Mamdani inference treats each consequent separately.",
              "Concludes that one MIMO system and three MISO systems compute the same numbers "
              "(the page's max differences are at round-off level).",
              "Names what would break the equality: an output-coupled rule, or a different "
              "t-norm per system.")),
)

# --- 5.3 the live supervisor tuner ---------------------------------------------------------
_s = section(_DIR + "03_live_tuner.ipynb")

#: The page's design specification of ex-5-3-1 (motor 5, 1 rad step, no load), overshoot
#: in [0, 5] % and rise time in [0, 0.45] s (a student's copy gets a band of its own).
FSC_SPEC = frozen_mapping({"overshoot_pct": (0.0, 5.0), "rise_time": (0.0, 0.45)})


def fsc_step(ranges) -> object:
    """Motor 5's 1 rad step under the supervisor with ``ranges`` (no load, 2 s).

    Parameters
    ----------
    ranges : array_like, shape (3, 2)
        ``[[Kp_min, Kp_max], [Ki_min, Ki_max], [Kd_min, Kd_max]]`` in V/rad, V/(rad s),
        V s/rad.

    Returns
    -------
    lynxlab.metrics.StepMetrics
    """
    r = real_array("ranges", ranges)
    if r.shape != (3, 2):
        raise ValueError(f"ranges must have shape (3, 2): [[Kp_min, Kp_max], [Ki_min, Ki_max], "
                         f"[Kd_min, Kd_max]], got shape {r.shape}")
    return _fsc_step(tuple(map(tuple, r.tolist())))


@functools.lru_cache(maxsize=32)
def _fsc_step(r: tuple):
    res = simulate(MOTOR5, FuzzySupervisoryPID(*r), [1.0], t_end=2.0)
    return step_metrics(res.t, res.theta[:, 0], 1.0, stable=res.stable, reason=res.reason)


def _accept_ranges(answer, overshoot_pct=FSC_SPEC["overshoot_pct"],
                   rise_time=FSC_SPEC["rise_time"], design=None) -> tuple:
    try:
        m = fsc_step(answer)
    except SupervisorError as exc:
        return False, f"these ranges are not allowed: {exc}"
    return band_message(m, {"overshoot_pct": overshoot_pct, "rise_time": rise_time})


@functools.cache
def _course_gains() -> tuple:
    g = course_pid_gains((MOTOR5,))
    return float(g.Kp[0]), float(g.Ki[0]), float(g.Kd[0])


def ranges_around(kp_scale: float, kd_shift: float) -> np.ndarray:
    """Ranges around the course's motor-5 gains: Kp in [0.8, 1.2] ``kp_scale`` Kp, Ki in
    [0, Ki], Kd in [c, c + 1] Kd with ``c = kd_shift``.

    Parameters
    ----------
    kp_scale : float
        Scale of the Kp range, > 0.
    kd_shift : float
        Lower end of the Kd range in units of the course's Kd, >= 0.
    """
    Kp, Ki, Kd = _course_gains()
    c = float(kd_shift)
    return np.array([[0.8 * kp_scale * Kp, 1.2 * kp_scale * Kp], [0.0, Ki],
                     [c * Kd, (c + 1.0) * Kd]])


def _ranges_design(overshoot_pct=None, rise_time=None, design=None) -> np.ndarray:
    """Ranges around the course's gains, Ki range from 0, Kd range moved up step by step
    (the page's spec); a student's band comes with the design it was drawn around."""
    if design is not None:
        return np.asarray(design, dtype=float)
    Kp, Ki, Kd = _course_gains()
    for c in (1.5, 2.0, 3.0):
        design = np.array([[0.8 * Kp, 1.2 * Kp], [0.0, Ki], [c * Kd, (c + 1.0) * Kd]])
        if _accept_ranges(design)[0]:
            return design
    raise RuntimeError("no design found for ex-5-3-1")  # pragma: no cover


_S53 = (
    _s("ex-5-3-1", "Tune the supervisor's ranges to a band", "design", "design",
       _ranges_design, unit="(V/rad, V/(rad s), V s/rad)", accept=_accept_ranges),
    _s("ex-5-3-2", "What the tuner's knobs do", "interpretation", "rubric",
       rubric("Describes what a wider spread does: the supervisor can move each gain further "
              "from its Ziegler-Nichols value, so the response changes more between the start "
              "and the end of the step.",
              "Describes the slope: a steeper sigmoid makes the outputs switch between S and B "
              "sooner (closer to a gain schedule with two values).",
              "Explains why no spread brings the ZN-centred overshoot down to a few percent: "
              "the centre (the ZN gains) is itself far from a 5 % design.")),
)

EXERCISES = _S51 + _S52 + _S53
