"""Exercises of Chapter 4 (fuzzy logic control): catalog entries and reference answers.

Reference answers come from :mod:`lynxlab.fuzzy` (the §4.3.3 worked example, the
Table C.2 controller) and the FLC tuner's :func:`lynxlab.viz.flc_tuner.evaluate`.
"""

from __future__ import annotations

import functools
from dataclasses import replace

import numpy as np

from .. import thesis
from ..checks import frozen_mapping, real_scalar
from ..fuzzy import Term, Variable, sets
from ..fuzzy.examples import example_system
from ..fuzzy.fast import FastMamdani
from ..fuzzy.flc import no_fire_cells, thesis_flc_system
from ..fuzzy.pid_structures import rule_counts
from ..viz.flc_tuner import FLCSettings
from ..viz.flc_tuner import evaluate as evaluate_flc_tuner
from .checks import band_message, rubric, section

__all__ = ["EXERCISES", "FLC_SPEC", "no_fire_share", "fuzzify_temperature", "flc_step_metrics",
           "cold_and_warm_peak", "rule_count", "table_c2_count", "worked_memberships",
           "worked_weights", "worked_centroid"]

_DIR = "book/04_fuzzy_logic_control/"

# --- 4.1 sets and operations ---------------------------------------------------------------
_s = section(_DIR + "01_sets_and_operations.ipynb")


def _temperature(cold_shoulder: float = 10.0) -> Variable:
    """The page's linguistic variable (°C), rebuilt here from the same definition (the cold
    set's shoulder at ``cold_shoulder`` °C; the page's is 10)."""
    return Variable("temperature", 0.0, 50.0, (
        Term("cold", "trapmf", (0, 0, float(cold_shoulder), 25)),
        Term("warm", "trimf", (10, 25, 40)),
        Term("hot", "trapmf", (25, 40, 50, 50)),
    ))


def fuzzify_temperature(T: float = 18.0) -> np.ndarray:
    """Memberships of ``T`` °C in the page's [cold, warm, hot] (ex-4-1-1).

    Parameters
    ----------
    T : float
        The temperature in °C (default the page's 18 °C).
    """
    return _temperature().fuzzify(T)


def cold_and_warm_peak(b: float = 10.0) -> list:
    """[height, temperature in °C] of the largest "cold AND warm" (min), with the cold set's
    shoulder at ``b`` °C (ex-4-1-2; the page's 10 °C).

    Parameters
    ----------
    b : float
        The temperature in °C up to which "cold" is fully true, in (0, 25).
    """
    x = np.linspace(0, 50, 5001)
    t = _temperature(real_scalar("b", b))
    both = sets.intersection(t["cold"](x), t["warm"](x))
    return [float(sets.height(both)), float(x[np.argmax(both)])]


_S41 = (
    _s("ex-4-1-1", "Fuzzify a temperature by hand", "computation", "value",
       fuzzify_temperature, unit="", atol=2e-3, rtol=0.0, digits=2),
    _s("ex-4-1-2", "Where 'cold and warm' is strongest", "derivation", "value",
       cold_and_warm_peak, unit="(membership, °C)", atol=0.02, rtol=0.0),
    _s("ex-4-1-3", "Product below min, and De Morgan", "derivation", "rubric",
       rubric("For a, b in [0, 1]: ab <= min(a, b) because ab <= a·1 and ab <= 1·b.",
              "Hence R_prod <= R_min pointwise: the product relation is a subset of the min "
              "relation (what the page checks numerically).",
              "De Morgan: 1 - max(a, b) = min(1 - a, 1 - b), shown by taking the two cases "
              "a >= b and a < b.")),
)

# --- 4.2 inference and the worked example --------------------------------------------------
_s = section(_DIR + "02_inference_and_worked_example.ipynb")


_X1, _X2 = float(thesis.SECTION_4_3_3["x1"]), float(thesis.SECTION_4_3_3["x2"])


def worked_memberships(x1: float = _X1, x2: float = _X2) -> np.ndarray:
    """[A2, A3, B2, B3] of the §4.3.3 system's inputs at ``x1``, ``x2`` (ex-4-2-1; the
    page's are the thesis's 0.1 and 0.2).

    Parameters
    ----------
    x1, x2 : float
        The inputs, in [-1, 1].
    """
    sysm = example_system("min")
    mu1, mu2 = (v.fuzzify(real_scalar(n, x)) for v, n, x in
                zip(sysm.inputs, ("x1", "x2"), (x1, x2), strict=True))
    return np.array([mu1[1], mu1[2], mu2[1], mu2[2]], dtype=float)


def worked_weights(x1: float = _X1, x2: float = _X2) -> np.ndarray:
    """The min weights [w5, w6, w8, w9] of the rules A2 and B2, A2 and B3, A3 and B2, A3 and
    B3 at ``x1``, ``x2`` (ex-4-2-2).

    Parameters
    ----------
    x1, x2 : float
        The inputs, in [-1, 1].
    """
    a2, a3, b2, b3 = worked_memberships(x1, x2)
    return np.array([min(a2, b2), min(a2, b3), min(a3, b2), min(a3, b3)])


@functools.lru_cache(maxsize=256)
def worked_centroid(x1: float = _X1, x2: float = _X2) -> float:
    """The exact centroid of the aggregated (min-clipped, max) Mamdani output set of the
    §4.3.3 system at ``x1``, ``x2`` (ex-4-2-3).

    Parameters
    ----------
    x1, x2 : float
        The inputs, in [-1, 1].
    """
    s = example_system("min")
    return float(FastMamdani(s).evaluate(real_scalar("x1", x1), real_scalar("x2", x2))[0])


_S42 = (
    _s("ex-4-2-1", "The §4.3.3 memberships by hand", "computation", "value",
       worked_memberships,
       unit="", atol=1e-3, rtol=0.0),
    _s("ex-4-2-2", "The four rule weights (min)", "computation", "value",
       worked_weights,
       unit="", atol=1e-3, rtol=0.0),
    _s("ex-4-2-3", "The centroid of the aggregated set", "computation", "value",
       worked_centroid, unit="", atol=1e-3, rtol=0.0),
)

# --- 4.3 the thesis's FLC ------------------------------------------------------------------
_s = section(_DIR + "03_thesis_flc.ipynb")
_GRID = (np.linspace(-160, 160, 321), np.linspace(-100, 100, 201))


def table_c2_count(term: str | None = None) -> int:
    """How many of the 49 cells of Table C.2 hold the consequent ``term`` (None: hold no
    rule, the page's question) (ex-4-3-1).

    Parameters
    ----------
    term : str, optional
        One of NB, NM, NS, ZE, PS, PM, PB.
    """
    if term is None:
        return len(no_fire_cells())
    terms = ("NB", "NM", "NS", "ZE", "PS", "PM", "PB")
    if term not in terms:
        raise ValueError(f"term must be one of {terms} or None, got {term!r}")
    return sum(v == term for v in thesis.TABLE_C_2.values())


def no_fire_share(overlap: float = 1.0) -> float:
    """Share of the page's (E, ΔE) grid where no Table C.2 rule fires, for ``overlap``.

    Parameters
    ----------
    overlap : float
        Half-width of each triangle in peak spacings (1: the thesis's Fig. 4.8).
    """
    E, D = np.meshgrid(*_GRID, indexing="ij")
    system = thesis_flc_system(overlap=real_scalar("overlap", overlap, positive=True),
                               resolution=201)
    return float(np.mean(~system.fires(E, D)[..., 0]))


@functools.cache
def _smallest_overlap() -> float:
    """Bisection for the smallest overlap that leaves no rule-free grid point."""
    lo, hi = 1.0, 2.0
    if no_fire_share(hi) != 0.0:  # pragma: no cover - the bracket holds for Table C.2
        raise RuntimeError("overlap 2 still leaves rule-free points")
    while hi - lo > 1e-2:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if no_fire_share(mid) == 0.0 else (mid, hi)
    return hi


_S43 = (
    _s("ex-4-3-1", "Counting cells of Table C.2", "computation", "integer",
       table_c2_count),
    _s("ex-4-3-2", "How much of the plane is rule-free", "computation", "value",
       no_fire_share, unit="(fraction)", atol=2e-3, rtol=0.0),
    _s("ex-4-3-3", "Shrink the no-fire region to nothing", "design", "value",
       _smallest_overlap, unit="(peak spacings)", rtol=0.02,
       fixed=("a bisection of seven grid evaluations per answer, about the thesis's own table; "
              "4.3-2 varies the overlap per student")),
)

# --- 4.4 fuzzy PID structures --------------------------------------------------------------
_s = section(_DIR + "04_fuzzy_pid_structures.ipynb")


def _rules(key_start: str, n: int) -> int:
    counts = rule_counts(n, n, n)
    return int(next(v[0] for k, v in counts.items() if k.startswith(key_start)))


def rule_count(n: int = 7) -> np.ndarray:
    """[coupled, decoupled] rule counts of a three-input fuzzy PID with ``n`` terms per input
    (ex-4-4-1; the page's 7).

    Parameters
    ----------
    n : int
        Terms per input.
    """
    return np.array([_rules("three inputs, coupled", n), _rules("three inputs, decoupled", n)])


_S44 = (
    _s("ex-4-4-1", "Rules of the coupled and decoupled structures", "computation", "integer",
       rule_count),
    _s("ex-4-4-2", "Which structure rejects a load", "interpretation", "rubric",
       rubric("Explains that a fuzzy PD maps (e, de) to a voltage with u = 0 at e = de = 0, "
              "so holding a load needs a non-zero steady error.",
              "Explains that the fuzzy PI integrates its output, so it can hold a voltage with "
              "e = 0 and removes the error, at the price of a slower, more oscillatory step.",
              "Says that PD + I keeps the PD's step response and adds a slow integral that "
              "removes the load error, quoting the errors at t = 4 s.")),
)

# --- 4.5 the live FLC tuner ----------------------------------------------------------------
_s = section(_DIR + "05_live_tuner.ipynb")

#: The page's design specification of ex-4-5-1 (joint 1, home to 120°), overshoot in
#: [0, 5] % and rise time in [0, 0.05] s (a student's copy gets a band of its own).
FLC_SPEC = frozen_mapping({"overshoot_pct": (0.0, 5.0), "rise_time": (0.0, 0.05)})


@functools.lru_cache(maxsize=256)
def flc_step_metrics(k_u: float):
    """The FLC tuner's step metrics (its defaults: joint 1, seven terms, overlap 1) with the
    output scale ``k_u`` (V).

    Parameters
    ----------
    k_u : float
        The output scale in V, > 0.
    """
    return evaluate_flc_tuner(replace(FLCSettings(), k_u=real_scalar("k_u", k_u,
                                                                      positive=True))).metrics


def _accept_ku(answer, overshoot_pct=FLC_SPEC["overshoot_pct"],
               rise_time=FLC_SPEC["rise_time"], design=None) -> tuple:
    m = flc_step_metrics(real_scalar("answer (k_u)", answer, positive=True))
    return band_message(m, {"overshoot_pct": overshoot_pct, "rise_time": rise_time})


def _ku_design(overshoot_pct=None, rise_time=None, design=None) -> float:
    """Scale the default k_u down in 10 % steps until the page's spec is met; a student's
    band comes with the design it was drawn around (``design``)."""
    if design is not None:
        return float(design)
    k_u = FLCSettings().k_u
    for _ in range(20):
        if _accept_ku(k_u)[0]:
            return float(k_u)
        k_u *= 0.9
    raise RuntimeError("no design found for ex-4-5-1")  # pragma: no cover


_S45 = (
    _s("ex-4-5-1", "An output scale for an overshoot band", "design", "design", _ku_design,
       unit="V", accept=_accept_ku),
    _s("ex-4-5-2", "Five terms or seven", "interpretation", "rubric",
       rubric("Compares the 5- and 7-term surfaces: fewer terms give a coarser, more "
              "piecewise-flat surface and fewer rules (25 against 49 cells).",
              "Relates the overlap to the no-fire region: wider triangles close the gaps of "
              "the rule table but blur neighbouring rules.",
              "Quotes a step response figure (overshoot or rise time) for both settings.")),
)

EXERCISES = _S41 + _S42 + _S43 + _S44 + _S45
