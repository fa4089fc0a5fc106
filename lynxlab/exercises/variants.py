"""Per-student data of the exercises: each student computes with their own numbers.

A *variant* exercise's reference is a function of a few data (a pose, a motor parameter, a
load torque, a temperature, a supervisor output); the page uses the book's data. For a
student (:func:`lynxlab.exercises.set_student`, the id a released notebook names, or
``LYNXLAB_STUDENT``) the data are drawn from a seed derived from the student's id and the
exercise's id (:func:`student_data`), so two students get different numbers and a
neighbour's answer fails. The prompt's data cell shows them (:func:`variant`); ``check`` and
the grader compare with the reference the package computes for those data
(:func:`reference_for`).

Exercises with variants: :data:`VARIANTS` (poses, link lengths, a motor's Ra and Kt, load
torques, PID gains, a temperature, a membership breakpoint, an overlap, a number of terms,
a supervisor state, slope and output). A *design* exercise's variant is a band: the
figures its design must land in (overshoot within [a, b] %, rise time within [c, d] s),
drawn around a design the package draws and runs for that student (kept hidden), so the
band is attainable and a neighbour's design lands outside it. The checkable exercises of
Chapters 2-6 without a variant say why in :data:`NO_VARIANT`.
"""

from __future__ import annotations

import functools
import hashlib
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from .. import thesis
from ..checks import frozen_mapping, readonly
from ..kinematics import LYNX6
from ..motor import THESIS_MOTOR
from ..viz.flc_tuner import FLCSettings
from . import CATALOG
from .chapter3 import PID_SPEC, _gains, pid_step_metrics
from .chapter4 import FLC_SPEC, flc_step_metrics
from .chapter5 import FSC_SPEC, fsc_step, ranges_around
from .checks import judge

__all__ = ["Variant", "VARIANTS", "NO_VARIANT", "student_data", "reference_for",
           "expected_shape", "variant", "VariantData", "judge_for"]


@dataclass(frozen=True, eq=False)
class _LazyPage(Mapping):
    """A read-only mapping computed on first use (data that cost a design to compute).

    ex-3-1-2's page data are the course's PID gains, a root-locus design with
    python-control (~1 s to import); built at import, they made every page that shows an
    exercise pay for it.

    Parameters
    ----------
    compute : callable
        ``compute() -> mapping or iterable of (key, value)``, called once.
    """

    compute: Callable

    @functools.cached_property
    def _data(self):
        return frozen_mapping(dict(self.compute()))

    def __getitem__(self, key):
        return self._data[key]

    def __iter__(self):
        return iter(self._data)

    def __len__(self):
        return len(self._data)

    def __repr__(self):
        return repr(dict(self._data))


@dataclass(frozen=True)
class Variant:
    """How one exercise's data vary between students.

    Parameters
    ----------
    page : mapping
        The book's data (``solution(**page)`` is the page's reference).
    draw : callable
        ``draw(rng) -> dict`` of the same keys: one student's data.
    units : mapping
        The unit of each datum, for the prompt's data cell.
    hidden : tuple of str
        Keys of the data the prompt does not show (a design band's own design).
    shares : str
        Another exercise whose seed draws these data (exercises that build on each other's
        numbers get the same ones); empty: this exercise's own.
    """

    page: object
    draw: Callable
    units: object
    hidden: tuple = ()
    shares: str = ""

    def __post_init__(self):
        if not isinstance(self.page, _LazyPage):
            object.__setattr__(self, "page", frozen_mapping(dict(self.page)))
        object.__setattr__(self, "units", frozen_mapping(dict(self.units)))
        object.__setattr__(self, "hidden", tuple(self.hidden))


def _motor(rng) -> dict:
    return {"Ra": round(float(rng.uniform(1.2, 3.2)), 2),
            "Kt": round(float(rng.uniform(0.15, 0.35)), 3)}


def _pose(rng) -> dict:
    q = np.asarray(thesis.DESIRED_DEG, dtype=float) + rng.integers(-20, 21, size=5)
    return {"q_deg": tuple(float(v) for v in q)}


def _pose_beyond_limits(rng) -> dict:
    """Integer joint angles beyond a joint limit whose pose another branch reaches inside
    the limits (so the angles themselves are not an answer of ex-2-2-1)."""
    lo, hi = np.degrees(LYNX6.qlim)
    for _ in range(500):
        q = rng.integers(np.ceil(lo) - 40, np.floor(hi) + 41).astype(float)
        if LYNX6.within_limits(np.radians(q)):
            continue
        B = LYNX6.ik_branches(LYNX6.fk(np.radians(q)))
        if np.any(LYNX6.within_limits(B)):
            return {"q_deg": tuple(float(v) for v in q)}
    raise RuntimeError("no pose found for ex-2-2-1")  # pragma: no cover


def _temperature(rng) -> dict:
    choices = [t for t in range(11, 40) if t not in (18, 25)]
    return {"T": float(choices[int(rng.integers(len(choices)))])}


def _links(rng) -> dict:
    return {"a2": round(float(rng.uniform(0.08, 0.16)), 3),
            "a3": round(float(rng.uniform(0.08, 0.16)), 3)}


def _joints(rng) -> dict:
    """Two to four of the five joints, in order."""
    k = int(rng.integers(2, 5))
    return {"joints": tuple(int(j) + 1 for j in sorted(rng.choice(5, size=k, replace=False)))}


def _worked_inputs(rng) -> dict:
    """Inputs of §4.3.3's system between the peaks of A2/A3 and of B2/B3 (the same four
    rules fire as at the thesis's 0.1, 0.2)."""
    return {"x1": _pick(rng, [v / 100 for v in range(5, 50, 5) if v != 10]),
            "x2": _pick(rng, [v / 100 for v in range(3, 30, 3) if v != 21])}


_WORKED = {"x1": float(thesis.SECTION_4_3_3["x1"]), "x2": float(thesis.SECTION_4_3_3["x2"])}
_WORKED_UNITS = {"x1": "", "x2": ""}


def _pick(rng, values) -> float:
    return float(values[int(rng.integers(len(values)))])


def _band(design, metrics, os_half: float, rise_rel: float) -> dict:
    """The band drawn around a design's figures (rounded outward: the design stays in it)."""
    os_, rt = float(metrics.overshoot_pct), float(metrics.rise_time)
    return {"overshoot_pct": (max(0.0, math.floor(10 * (os_ - os_half)) / 10),
                              math.ceil(10 * (os_ + os_half)) / 10),
            "rise_time": (math.floor(1e4 * rt * (1 - rise_rel)) / 1e4,
                          math.ceil(1e4 * rt * (1 + rise_rel)) / 1e4),
            "design": design}


def _draw_band(rng, make, measure, os_half=0.5, rise_rel=0.03) -> dict:
    """A design drawn by ``make(rng)``, kept when it is stable and overshoots by >= 1 %
    (below that many designs share an overshoot), and the band around its figures."""
    for _ in range(50):
        design = make(rng)
        m = measure(design)
        if m is not None and math.isfinite(m.overshoot_pct) and m.overshoot_pct >= 1.0:
            return _band(design, m, os_half, rise_rel)
    raise RuntimeError("no design found for the band")  # pragma: no cover


def _pid_band(rng) -> dict:
    Kp, Ki, Kd = _gains()
    return _draw_band(rng, lambda r: (round(float(r.uniform(0.7, 1.5)) * Kp, 3), round(Ki, 4),
                                      round(float(r.uniform(1.0, 3.0)) * Kd, 4)),
                      pid_step_metrics)


def _flc_band(rng) -> dict:
    k_u = FLCSettings().k_u
    # one knob: overshoot and rise time move together, so the band's overshoot is narrower
    return _draw_band(rng, lambda r: round(float(r.uniform(0.65, 1.8)) * k_u, 4),
                      flc_step_metrics, os_half=0.3)


def _fsc_band(rng) -> dict:
    def make(r):
        g = ranges_around(float(r.uniform(0.8, 1.3)), float(r.uniform(1.5, 3.0)))
        return tuple(tuple(round(float(v), 6) for v in row) for row in g)

    return _draw_band(rng, make, fsc_step)


def _page_band(spec) -> dict:
    return dict(spec) | {"design": None}


_BAND_UNITS = {"overshoot_pct": "%", "rise_time": "s"}
_M = THESIS_MOTOR
_MOTOR_UNITS = {"Ra": "ohm", "Kt": "N m/A"}
_PAGE_MOTOR = {"Ra": _M.Ra, "Kt": _M.Kt}
_DESIRED = tuple(float(v) for v in thesis.DESIRED_DEG)


def _variants() -> dict:
    band = ("design",)
    return {
        "ex-2-1-1": Variant({"q1_deg": 0.0}, lambda rng: {"q1_deg": _pick(
            rng, [v for v in range(-85, 86, 5) if abs(v) >= 15])}, {"q1_deg": "deg"}),
        "ex-2-1-2": Variant({"q_deg": _DESIRED}, _pose, {"q_deg": "deg"}),
        "ex-2-2-1": Variant({"q_deg": _DESIRED}, _pose_beyond_limits, {"q_deg": "deg"}),
        "ex-2-2-2": Variant({"q_deg": _DESIRED}, _pose, {"q_deg": "deg"}),
        "ex-2-3-1": Variant({"a2": LYNX6.a2, "a3": LYNX6.a3}, _links, {"a2": "m", "a3": "m"}),
        "ex-2-3-2": Variant({"q3_deg": 10.0}, lambda rng: {"q3_deg": _pick(
            rng, [v for v in range(5, 41) if v != 10])}, {"q3_deg": "deg"}),
        "ex-2-4-1": Variant({"a2": LYNX6.a2, "a3": LYNX6.a3}, _links, {"a2": "m", "a3": "m"}),
        "ex-2-5-1": Variant(_PAGE_MOTOR, _motor, _MOTOR_UNITS),
        "ex-2-5-2": Variant(_PAGE_MOTOR, _motor, _MOTOR_UNITS),
        "ex-2-5-3": Variant(_PAGE_MOTOR, _motor, _MOTOR_UNITS),
        "ex-2-5-4": Variant({"d": -0.05}, lambda rng: {"d": round(float(
            rng.uniform(-0.09, -0.02)), 3)}, {"d": "N m"}),
        "ex-3-1-1": Variant({"d": -0.01}, lambda rng: {"d": round(float(
            rng.uniform(-0.03, -0.004)), 4)}, {"d": "N m"}),
        "ex-3-1-2": Variant(_LazyPage(lambda: zip(("Kp", "Ki", "Kd"), _gains(), strict=True)),
                            lambda rng: {
            "Kp": round(float(rng.uniform(5.0, 30.0)), 2),
            "Ki": round(float(rng.uniform(0.5, 5.0)), 2),
            "Kd": round(float(rng.uniform(0.05, 0.5)), 3)},
            {"Kp": "V/rad", "Ki": "V/(rad s)", "Kd": "V s/rad"}),
        "ex-3-2-1": Variant(_PAGE_MOTOR, _motor, _MOTOR_UNITS),
        "ex-3-2-2": Variant(_PAGE_MOTOR, _motor, _MOTOR_UNITS),
        "ex-3-2-3": Variant(_PAGE_MOTOR, _motor, _MOTOR_UNITS),
        "ex-3-3-1": Variant(_PAGE_MOTOR, _motor, _MOTOR_UNITS),
        "ex-3-3-2": Variant({"dt": 1e-3}, lambda rng: {"dt": _pick(
            rng, (2e-3, 1.5e-3, 8e-4, 6e-4, 5e-4, 4e-4, 3e-4, 2.5e-3, 2e-4))}, {"dt": "s"}),
        "ex-3-4-1": Variant({"kp_scale": 1.0}, lambda rng: {"kp_scale": _pick(
            rng, [v / 100 for v in range(60, 161, 5) if abs(v - 100) >= 10])}, {"kp_scale": ""}),
        "ex-3-5-1": Variant(_page_band(PID_SPEC), _pid_band, _BAND_UNITS, band),
        # bounds between the row's grid overshoots above 20 %: each gives another grid Kp
        "ex-3-7-1": Variant({"threshold": 20.0}, lambda rng: {"threshold": _pick(
            rng, (24.5, 29.0, 33.0, 37.0, 41.0, 44.0, 48.0, 51.0, 54.0, 57.0))},
            {"threshold": "%"}),
        "ex-3-7-3": Variant({"Kd": 0.0}, lambda rng: {"Kd": _pick(
            rng, [v / 100 for v in range(5, 46, 5) if v != 25])}, {"Kd": "V s/rad"}),
        "ex-4-1-1": Variant({"T": 18.0}, _temperature, {"T": "°C"}),
        "ex-4-1-2": Variant({"b": 10.0}, lambda rng: {"b": _pick(
            rng, [v for v in range(3, 21) if v != 10])}, {"b": "°C"}),
        "ex-4-2-1": Variant(_WORKED, _worked_inputs, _WORKED_UNITS),
        "ex-4-2-2": Variant(_WORKED, _worked_inputs, _WORKED_UNITS, shares="ex-4-2-1"),
        "ex-4-2-3": Variant(_WORKED, _worked_inputs, _WORKED_UNITS, shares="ex-4-2-1"),
        "ex-4-3-1": Variant({"term": None}, lambda rng: {"term": ("NB", "NM", "NS", "ZE", "PS",
                                                                 "PM", "PB")[int(rng.integers(7))]},
                            {"term": ""}),
        "ex-4-3-2": Variant({"overlap": 1.0}, lambda rng: {"overlap": round(float(
            rng.uniform(0.6, 0.95)), 2)}, {"overlap": "peak spacings"}),
        "ex-4-4-1": Variant({"n": 7}, lambda rng: {"n": int(_pick(rng, (3, 5, 9, 11)))},
                            {"n": "terms per input"}),
        "ex-4-5-1": Variant(_page_band(FLC_SPEC), _flc_band, _BAND_UNITS, band),
        "ex-5-1-2": Variant({"e": 1.0, "de": 0.0}, lambda rng: {
            "e": round(float(rng.uniform(0.3, 0.95)), 2),
            "de": round(float(rng.uniform(-0.4, 0.4)), 2)}, {"e": "", "de": ""}),
        "ex-5-2-1": Variant({"slope": 15.0}, lambda rng: {"slope": _pick(
            rng, [v for v in range(6, 31) if v != 15])}, {"slope": ""}),
        "ex-5-2-2": Variant({"k_prime": 0.25}, lambda rng: {"k_prime": round(float(
            rng.uniform(0.1, 0.9)), 2)}, {"k_prime": ""}),
        "ex-5-3-1": Variant(_page_band(FSC_SPEC), _fsc_band, _BAND_UNITS, band),
        "ex-6-1-1": Variant({"d": -0.01}, lambda rng: {"d": round(float(
            rng.uniform(-0.03, -0.003)), 4)}, {"d": "N m"}),
        "ex-6-2-1": Variant({"target_deg": float(thesis.DESIRED_DEG[0])}, lambda rng: {
            "target_deg": _pick(rng, [v for v in range(80, 171, 5) if abs(v - 120) >= 10])},
            {"target_deg": "deg"}),
        "ex-6-4-1": Variant({"joints": (1, 2, 3, 4, 5)}, _joints, {"joints": ""}),
        "ex-6-2-2": Variant({"target_deg": float(thesis.DESIRED_DEG[0])}, lambda rng: {
            "target_deg": _pick(rng, [v for v in range(70, 171, 5) if abs(v - 120) >= 10])},
            {"target_deg": "deg"}),
        "ex-6-1-2": Variant({"dev_deg": thesis.CH6_DISTURBANCE["theta1_without_ff_deg"]},
                            lambda rng: {"dev_deg": round(float(rng.uniform(0.2, 2.0)), 2)},
                            {"dev_deg": "deg"}),
    }


#: The exercises with per-student data (read-only).
VARIANTS = frozen_mapping(_variants())

#: Why the other checkable exercises of Chapters 2-6 have no variant, from their catalog
#: entries (``Exercise.fixed``; read-only).
NO_VARIANT = frozen_mapping({k: ex.fixed for k, ex in CATALOG.items() if ex.fixed})


def _seed(student: str, exercise_id: str) -> int:
    digest = hashlib.sha256(f"lynxlab:{student}:{exercise_id}".encode()).digest()
    return int.from_bytes(digest[:8], "little")


def student_data(exercise_id: str, student: str | None = None) -> dict:
    """The data of ``exercise_id`` for ``student`` (the page's data for None or an
    exercise without variants: ``{}``).

    Parameters
    ----------
    exercise_id : str
        A catalog id.
    student : str, optional
        The student's id.
    """
    v = VARIANTS.get(exercise_id)
    if v is None:
        return {}
    return dict(v.page) if student is None else dict(_drawn(exercise_id, student))


@functools.lru_cache(maxsize=4096)
def _drawn(exercise_id: str, student: str):
    """One student's data (a design band costs a few runs: drawn once per session)."""
    v = VARIANTS[exercise_id]
    data = v.draw(np.random.default_rng(_seed(student, v.shares or exercise_id)))
    return frozen_mapping(data)


def _solution_kwargs(exercise_id: str, student: str | None) -> dict:
    """The data as ``solution`` takes them (the page's None entries: the defaults)."""
    return {k: v for k, v in student_data(exercise_id, student).items() if v is not None}


def judge_for(exercise_id: str, answer, student: str | None = None):
    """The verdict on ``answer`` with ``student``'s data: a value against the variant's
    reference, a design against the student's band (:func:`lynxlab.exercises.checks.judge`).

    Parameters
    ----------
    exercise_id : str
        A catalog id.
    answer : object
        The answer.
    student : str, optional
        The student's id (None: the page's data).
    """
    ex = CATALOG[exercise_id]
    if ex.kind == "design":
        return judge(ex, answer, data=_solution_kwargs(exercise_id, student))
    return judge(ex, answer, None if answer is None else reference_for(exercise_id, student))


@functools.lru_cache(maxsize=4096)
def _reference(exercise_id: str, student: str | None):
    ex = CATALOG[exercise_id]
    data = _solution_kwargs(exercise_id, student) if student is not None else {}
    return readonly(ex.solution(**data))


def reference_for(exercise_id: str, student: str | None = None):
    """The reference answer of ``exercise_id`` for ``student`` (None for design and rubric
    exercises), computed once per session.

    Parameters
    ----------
    exercise_id : str
        A catalog id.
    student : str, optional
        The student's id (it matters only for the exercises of :data:`VARIANTS`).
    """
    if CATALOG[exercise_id].kind not in ("value", "integer"):
        return None
    return _reference(exercise_id, student if exercise_id in VARIANTS else None)


@functools.cache
def _solution_shape(exercise_id: str) -> tuple | None:
    try:
        return np.shape(np.asarray(CATALOG[exercise_id].solution(), dtype=float))
    except (TypeError, ValueError):
        return None


def expected_shape(exercise_id: str, student: str | None = None) -> tuple | None:
    """The shape an answer must have (None for a rubric exercise).

    Parameters
    ----------
    exercise_id : str
        A catalog id.
    student : str, optional
        The student's id.
    """
    ex = CATALOG[exercise_id]
    if not ex.checkable:
        return None
    ref = reference_for(exercise_id, student)
    return np.shape(ref) if ref is not None else _solution_shape(exercise_id)


@dataclass(frozen=True)
class VariantData:
    """The data one student uses in one exercise (what the prompt's data cell shows).

    Parameters
    ----------
    exercise_id : str
        The exercise.
    student : str or None
        The student (None: the page's data).
    data : mapping
        The data by name.
    units : mapping
        The unit of each datum.
    """

    exercise_id: str
    student: str | None
    data: object
    units: object

    def __str__(self) -> str:
        who = f"for student {self.student}" if self.student else "the page's data"
        items = []
        for k, v in dict(self.data).items():
            if v is None or isinstance(v, str):
                val = "none" if v is None else v
            else:
                val = ", ".join(f"{x:g}" for x in v) if isinstance(v, tuple) else f"{v:g}"
                val = f"[{val}]" if isinstance(v, tuple) else val
            items.append(f"{k} = {val} {self.units.get(k, '')}".rstrip())
        return f"Data of {self.exercise_id} ({who}): " + "; ".join(items)

    def _repr_markdown_(self) -> str:
        return f"**{self}**"

    def __repr__(self) -> str:
        return str(self)


def variant(exercise_id: str) -> VariantData:
    """The data of ``exercise_id`` for the current student (what its prompt asks about).

    Parameters
    ----------
    exercise_id : str
        An exercise of :data:`VARIANTS`.
    """
    # imported here: these modules read the package's CATALOG (an import cycle at the top)
    from .mode import current_student

    if exercise_id not in VARIANTS:
        raise ValueError(f"exercise_id must be one with variants {sorted(VARIANTS)}, "
                         f"got {exercise_id!r}")
    student = current_student()
    v = VARIANTS[exercise_id]
    data = {k: x for k, x in student_data(exercise_id, student).items() if k not in v.hidden}
    return VariantData(exercise_id, student, frozen_mapping(data), v.units)
