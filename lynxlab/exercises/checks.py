"""The machinery of the course's exercises: what an exercise is, and how an answer is judged.

* :class:`Exercise` -- one exercise of the book (id, title, where it is, kind, the reference
  solution computed by lynxlab, the tolerances that fit the quantity);
* :class:`Result` -- the frozen verdict of one :func:`judge` call; it shows itself at once
  in a notebook (``_repr_html_``, ``_repr_markdown_``) and as text (``__str__``), and carries
  a machine-readable marker (:data:`MARKER`) in its plain-text form for the grader;
* :func:`judge` -- compare an answer with an exercise's reference and say what is off:
  not a real number, a wrong sign, a factor the exercise lists (its unit's slips,
  :func:`unit_factors`: 180/pi "degrees instead of radians?", 1000 "mm instead of m?", 100
  "percent instead of a fraction?" ...; and its own ``factors``, e.g. the gear ratio),
  missing digits ("right to 2 digits; the page asks for 3"), the wrong shape, or a plain
  miss (too large / too small by how much). Every verdict on a value states the tolerance.

Kinds of exercise (``Exercise.kind``):

``"value"``
    a number or an array; right when it is within ``rtol`` (relative, for magnitudes) or
    ``atol`` (absolute, for angles and values near zero) of the reference;
``"integer"``
    a count; right only when equal;
``"design"``
    many answers are right: ``accept(answer, **spec)`` runs lynxlab on the answer and returns
    ``(ok, message)``; ``solution()`` returns one design that passes;
``"rubric"``
    a prose answer: the solution is a self-assessment rubric, :func:`judge` explains that.
"""

from __future__ import annotations

import html
import json
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from .answers import as_real_array, encode_answer

__all__ = ["Exercise", "Result", "judge", "MARKER", "KINDS", "CATEGORIES", "encode_answer",
           "publish", "preliminary", "formula_answer", "tolerance", "tolerance_words",
           "unit_factors"]

#: The prefix of the machine-readable line in a result's plain-text form.
MARKER = "[lynxlab-check]"
KINDS = ("value", "integer", "design", "rubric")
#: Default points of an exercise by kind (a design and a prose answer ask for more work).
POINTS = MappingProxyType({"value": 1.0, "integer": 1.0, "design": 2.0, "rubric": 2.0})
CATEGORIES = ("derivation", "computation", "design", "interpretation")

_DEG = (180 / math.pi, "off by 180/pi: degrees instead of radians?")
_TWO_PI = (2 * math.pi, "off by a factor of 2 pi (Hz instead of rad/s, or a period?)")


def unit_factors(unit: str, angle: bool = False) -> tuple:
    """The unit slips an answer in ``unit`` can make, as ``(factor, message)`` pairs.

    Parameters
    ----------
    unit : str
        The answer's unit as the catalog writes it.
    angle : bool
        The answer is an angle in rad.

    Examples
    --------
    >>> [f for f, _ in unit_factors("m")]
    [1000.0, 100.0]
    """
    u = unit.strip()
    out = []
    if angle or u == "rad" or u.startswith("rad/") or u.startswith("rad "):
        out.append(_DEG)
    if u in ("m",):
        out += [(1000.0, "off by 1000: mm instead of m?"), (100.0, "off by 100: cm instead "
                                                                     "of m?")]
    if u == "s":
        out += [(1000.0, "off by 1000: ms instead of s?"), _TWO_PI]
    if u in ("rad/s", "1/s", "Hz"):
        out.append(_TWO_PI)
    if u in ("(fraction)", ""):
        out.append((100.0, "off by 100: percent instead of a fraction?"))
    if u == "%":
        out.append((0.01, "off by 100: a fraction instead of percent?"))
    return tuple(out)


@dataclass(frozen=True)
class Exercise:
    """One exercise of the book and how its answer is checked.

    Parameters
    ----------
    id : str
        The label of the exercise directive, ``ex-<chapter>-<section>-<n>``.
    title : str
        A short title.
    notebook : str
        The section notebook that holds it, relative to the repository root.
    category : str
        One of :data:`CATEGORIES` (what the learner does).
    kind : str
        One of :data:`KINDS` (how the answer is checked).
    solution : callable
        ``solution()`` returns the reference answer, computed by lynxlab (for a rubric
        exercise: the rubric, a tuple of strings).
    unit : str
        Unit of the answer (SI), shown in the messages.
    rtol, atol : float
        Relative and absolute tolerance (``|a - ref| <= atol + rtol |ref|``).
    angle : bool
        The answer is an angle in rad: differences are wrapped to (-pi, pi].
    factors : tuple of (float, str)
        Extra factors this exercise's answers are likely off by (e.g. the gear ratio).
    accept : callable, optional
        For ``kind="design"``: ``accept(answer, **data) -> (ok, message)`` (``data``: the
        student's specification, :mod:`lynxlab.exercises.variants`; none: the page's).
    points : float
        What the exercise is worth in a graded assignment (an assignment may override it).
    digits : int
        Significant digits the page asks for: an answer right to these digits is accepted
        whatever ``rtol``/``atol`` say (see :func:`tolerance`).
    fixed : str
        Why the exercise has the same data for every student (no variant,
        :mod:`lynxlab.exercises.variants`); empty when it has a variant or is prose.
    """

    id: str
    title: str
    notebook: str
    category: str
    kind: str
    solution: Callable = field(repr=False)
    unit: str = ""
    rtol: float = 1e-3
    atol: float = 0.0
    angle: bool = False
    factors: tuple = ()
    accept: Callable | None = field(default=None, repr=False)
    points: float = 1.0
    digits: int = 3
    fixed: str = ""

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"Exercise {self.id}: kind must be one of {KINDS}, got {self.kind!r}")
        if self.category not in CATEGORIES:
            raise ValueError(f"Exercise {self.id}: category must be one of {CATEGORIES}, "
                             f"got {self.category!r}")
        if self.kind == "design" and self.accept is None:
            raise ValueError(f"Exercise {self.id}: a design exercise needs accept()")
        if self.rtol < 0 or self.atol < 0 or self.rtol == self.atol == 0:
            raise ValueError(f"Exercise {self.id}: rtol, atol must be >= 0, not both 0")
        if isinstance(self.digits, bool) or not isinstance(self.digits, int) \
                or not 1 <= self.digits <= 15:
            raise ValueError(f"Exercise {self.id}: digits must be an int in 1..15, "
                             f"got {self.digits!r}")
        if isinstance(self.points, bool) or not isinstance(self.points, (int, float)) \
                or not self.points >= 0:
            raise ValueError(f"Exercise {self.id}: points must be a number >= 0, "
                             f"got {self.points!r}")

    @property
    def label(self) -> str:
        """The label of the exercise directive in the notebook (the id)."""
        return self.id

    @property
    def where(self) -> str:
        """``notebook#label``: where the exercise is in the book."""
        return f"{self.notebook}#{self.id}"

    @property
    def all_factors(self) -> tuple:
        """The factors this exercise's wrong answers are diagnosed by: the unit slips its
        unit allows (:func:`unit_factors`) and its own ``factors``."""
        return unit_factors(self.unit, self.angle) + tuple(self.factors)

    @property
    def checkable(self) -> bool:
        """Whether :func:`judge` can check an answer (every kind but ``"rubric"``)."""
        return self.kind != "rubric"


@dataclass(frozen=True)
class Result:
    """The verdict on one answer (see :func:`judge`).

    Parameters
    ----------
    id : str
        The exercise id.
    status : str
        ``"right"``, ``"not yet"`` (also for no answer: None), ``"rubric"``,
        ``"recorded"`` (assessment mode: saved for the grader, not judged) or
        ``"unknown id"``.
    message : str
        What is right or what is off.
    answer : object
        The answer as JSON-ready data (lists for arrays), for the grader.
    """

    id: str
    status: str
    message: str
    answer: object = None

    @property
    def ok(self) -> bool:
        """True only for a right answer."""
        return self.status == "right"

    def _symbol(self) -> str:
        if self.status == "not yet" and self.answer is None:
            return "○"
        return {"right": "✔", "not yet": "✘", "recorded": "✎"}.get(self.status, "ℹ")

    def __str__(self) -> str:
        return f"{self._symbol()} {self.id}: {self.status} — {self.message}"

    def marker(self) -> str:
        """The machine-readable line the grader reads from a saved notebook."""
        return MARKER + " " + json.dumps({"id": self.id, "status": self.status,
                                          "answer": self.answer})

    def display_output(self) -> dict:
        """The display output :func:`lynxlab.exercises.check` publishes in a kernel.

        It carries the machine-readable record (:meth:`marker`) and shows nothing in a
        notebook (an HTML comment), so the grader finds the answer however the cell shows
        the result: as its last expression, with ``print``, ``display`` or ``.ok``.
        """
        comment = "<!-- " + html.escape(self.marker(), quote=False) + " -->"
        return {"output_type": "display_data", "metadata": {},
                "data": {"text/plain": self.marker(), "text/html": comment}}

    def __repr__(self) -> str:
        return f"{self}\n{self.marker()}"

    def _repr_markdown_(self) -> str:
        return f"**{self._symbol()} `{self.id}`: {self.status}** — {self.message}"

    def _repr_html_(self) -> str:
        colour = ("#777" if self.answer is None else
                  {"right": "#1e7b34", "not yet": "#b03a2e"}.get(self.status, "#555"))
        return (f'<div class="lynxlab-check" style="border-left: 4px solid {colour}; '
                f'padding: 0.3em 0.8em; margin: 0.3em 0;">'
                f'<b style="color: {colour}">{self._symbol()} {html.escape(self.id)}: '
                f'{html.escape(self.status)}</b> — {html.escape(self.message)}</div>'
                f"<!-- {html.escape(self.marker(), quote=False)} -->")


def _publish(bundle: dict) -> None:
    """Show a raw MIME bundle in the running IPython kernel (nothing outside a kernel)."""
    try:
        from IPython import get_ipython
    except ImportError:  # pragma: no cover - IPython comes with the course
        return
    shell = get_ipython()
    if shell is None or not hasattr(shell, "kernel"):
        return
    from IPython.display import display

    display(bundle, raw=True)


def publish(result: Result) -> None:
    """Publish ``result``'s machine-readable record in the running kernel (see
    :meth:`Result.display_output`); nothing happens outside a kernel.

    Parameters
    ----------
    result : Result
        The verdict to record.
    """
    _publish(result.display_output()["data"])


def _fmt(x) -> str:
    arr = np.asarray(x, dtype=float)
    if arr.ndim == 0:
        return f"{float(arr):.4g}"
    return np.array2string(arr, precision=4, separator=", ")


def _half_unit(ref: np.ndarray, digits: int) -> float:
    """Half a unit in the last of ``digits`` significant digits of the largest |ref|."""
    scale = float(np.max(np.abs(ref))) if ref.size else 0.0
    if scale == 0.0 or not math.isfinite(scale):
        return 0.0
    return 0.5 * 10.0 ** (math.floor(math.log10(scale)) - digits + 1)


def tolerance(ex: Exercise, ref) -> np.ndarray:
    """The accepted ``|answer - reference|`` per entry of ``ref``: the exercise's ``atol + rtol
    |ref|``, never less than half a unit in the last digit the page asks for (``digits``).

    Parameters
    ----------
    ex : Exercise
        The exercise.
    ref : array_like
        The reference answer.
    """
    ref = np.asarray(ref, dtype=float)
    return np.maximum(ex.atol + ex.rtol * np.abs(ref), _half_unit(ref, ex.digits))


def tolerance_words(ex: Exercise, ref) -> str:
    """The tolerance of ``ex`` in words that do not give the reference's size away: "to 3
    significant digits" (always enough: see :func:`tolerance`), "to 3 significant digits or
    within 0.2 %" or "to ±0.001 rad".

    Parameters
    ----------
    ex : Exercise
        A value exercise.
    ref : array_like
        Its reference answer.
    """
    ref = np.asarray(ref, dtype=float)
    scale = float(np.max(np.abs(ref))) if ref.size else 0.0
    half = _half_unit(ref, ex.digits)
    digits = f"to {ex.digits} significant digits"
    if half >= ex.atol + ex.rtol * scale:
        return digits
    if ex.rtol * scale >= ex.atol:
        return f"{digits} or within {100 * ex.rtol:g} %"
    return f"to ±{ex.atol:g} {ex.unit}".rstrip()


def _tolerance_text(ex: Exercise, ref: np.ndarray) -> str:
    tol = float(np.max(tolerance(ex, ref)))
    by_digits = tol == _half_unit(ref, ex.digits) > 0
    return (f"accepted within ±{tol:.2g} {ex.unit}".rstrip()
            + (f", i.e. to {ex.digits} significant digits" if by_digits else ""))


def _diff(ex: Exercise, a: np.ndarray, ref: np.ndarray) -> np.ndarray:
    with np.errstate(over="ignore", invalid="ignore"):
        diff = a - ref
        if ex.angle:
            diff = (diff + math.pi) % (2 * math.pi) - math.pi
        return np.abs(diff)


def _close(ex: Exercise, a: np.ndarray, ref: np.ndarray, tol=None) -> bool:
    tol = tolerance(ex, ref) if tol is None else tol
    return bool(np.all(_diff(ex, a, ref) <= tol))


def _precision_only(ex: Exercise, a: np.ndarray, ref: np.ndarray) -> str | None:
    """``"right to k digits; ..."`` when the answer only lacks digits, else None."""
    for k in range(ex.digits - 1, max(0, ex.digits - 2), -1):
        half = _half_unit(ref, k)
        if half > 0 and _close(ex, a, ref, np.maximum(tolerance(ex, ref), half)):
            return (f"right to {k} digit{'s' if k > 1 else ''}; the page asks for "
                    f"{ex.digits}")
    return None


def _diagnose(ex: Exercise, a: np.ndarray, ref: np.ndarray) -> str:
    """Why a numeric answer of the right shape is off (factors: only ``ex.all_factors``)."""
    precision = _precision_only(ex, a, ref)
    if precision:
        return precision
    if _close(ex, -a, ref) and not ex.angle:
        return "the sign is wrong"
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        for f, what in ex.all_factors:
            for k, sign in ((f, ""), (1 / f, " (the other way round)")):
                if _close(ex, a / k, ref):
                    return what + sign
                if not ex.angle and _close(ex, -a / k, ref):
                    return what + sign + ", and the sign is wrong"
    if ex.angle:
        return "not the reference angle (compared modulo 2 pi)"
    ref_scale = float(np.max(np.abs(ref)))
    if a.ndim == 0 and ref_scale > 0:
        same_sign = float(a) * float(ref) > 0
        log_ratio = math.log10(abs(float(a))) - math.log10(abs(float(ref))) if same_sign else 0
        ratio = 10.0 ** min(log_ratio, 300.0) if same_sign else None
        if ratio is not None and log_ratio > 2:
            return f"far too large: about 10^{log_ratio:.0f} times the reference"
        if ratio is not None and ratio < 0.01:
            return "far too small: less than a hundredth of the reference"
        if ratio is None:
            return "not the reference (and the sign differs)"
        rel = ratio - 1.0
        return f"{'too large' if rel > 0 else 'too small'} by {abs(rel):.1%}"
    tol = tolerance(ex, ref)
    d = _diff(ex, a, ref)
    bad = np.flatnonzero(~(d <= tol))
    return (f"{bad.size} of {a.size} entries are off (first at flat index {bad[0]}); "
            f"largest difference {float(np.nanmax(d)):.3g} {ex.unit}".rstrip())


def preliminary(ex: Exercise, answer, enc, rubric: tuple) -> Result | None:
    """The verdict every mode gives before looking at the answer's value: a rubric
    exercise's ``Result(id, *rubric)``, or "not yet" for no answer (None); else None.

    Parameters
    ----------
    ex : Exercise
        The exercise.
    answer : object
        The student's answer.
    enc : object
        ``encode_answer(answer)``.
    rubric : tuple of str
        ``(status, message)`` for a rubric exercise.
    """
    if ex.kind == "rubric":
        return Result(ex.id, *rubric, enc)
    if answer is None:
        return Result(ex.id, "not yet", "no answer yet: replace None with your answer"
                      + (f" (in {ex.unit})" if ex.unit else ""), enc)
    return None


def formula_answer(ex: Exercise, answer) -> bool:
    """Whether ``answer`` is a formula for an exercise that takes one
    (:data:`lynxlab.exercises.formulas.FORMULAS`).

    Parameters
    ----------
    ex : Exercise
        The exercise.
    answer : object
        The student's answer.
    """
    if not (isinstance(answer, str) or type(answer).__module__.startswith("sympy")):
        return False
    # imported here: sympy is loaded only when a text or sympy answer is handed in
    from .formulas import FORMULAS, is_formula_answer

    return ex.id in FORMULAS and is_formula_answer(answer)


def judge(ex: Exercise, answer, reference=None, data=None) -> Result:
    """Check ``answer`` against ``ex`` and say what is off.

    Parameters
    ----------
    ex : Exercise
        The exercise.
    answer : object
        The student's answer (a number, an array, a count, or a design; None: not yet).
    reference : object, optional
        The reference answer (default ``ex.solution()``); the caller may pass a cached one.
    data : mapping, optional
        A design exercise's per-student data (its specification), passed to ``accept``.

    Examples
    --------
    >>> ex = Exercise("ex-0-0-1", "demo", "book/x.ipynb", "computation", "value",
    ...               solution=lambda: 0.5, unit="rad", atol=1e-3, rtol=0.0, angle=True)
    >>> judge(ex, 0.5 * 180 / math.pi).message
    'off by 180/pi: degrees instead of radians?; accepted within ±0.001 rad'
    """
    enc = encode_answer(answer)
    first = preliminary(ex, answer, enc, ("rubric", "this answer is prose: compare it with "
                                          "the rubric in the solution (no automatic check)"))
    if first is not None:
        return first
    if formula_answer(ex, answer):
        # imported here: sympy is loaded only when a formula is handed in
        from .formulas import judge_formula

        return Result(ex.id, *judge_formula(ex.id, answer), enc)
    if ex.kind == "design":
        if isinstance(enc, dict) and set(enc) in ({"complex"}, {"too_large"}):
            return Result(ex.id, "not yet", as_real_array(enc, ex.unit)[1], enc)
        try:
            ok, msg = ex.accept(answer, **dict(data or {}))
        except (TypeError, ValueError) as exc:
            ok, msg = False, f"this design cannot be run: {exc}"
        return Result(ex.id, "right" if ok else "not yet", msg, enc)
    a, problem = as_real_array(answer, ex.unit)
    if problem:
        return Result(ex.id, "not yet", problem, enc)
    ref = np.asarray(ex.solution() if reference is None else reference, dtype=float)
    if a.shape != ref.shape:
        hint = " (transposed?)" if a.T.shape == ref.shape and a.ndim == 2 else ""
        return Result(ex.id, "not yet", f"wrong shape: expected {ref.shape or 'a single number'},"
                      f" got {a.shape or 'a single number'}{hint}", enc)
    if ex.kind == "integer":
        if np.array_equal(a, ref):
            return Result(ex.id, "right", f"{_fmt(ref)}", enc)
        if a.ndim == 0 and float(a) != round(float(a)):
            return Result(ex.id, "not yet", "a count is a whole number", enc)
        if a.ndim == 0:
            return Result(ex.id, "not yet", "too high" if a > ref else "too low", enc)
        return Result(ex.id, "not yet", "some of the counts are off", enc)
    told = _tolerance_text(ex, ref)
    if _close(ex, a, ref):
        return Result(ex.id, "right", f"{_fmt(a)} {ex.unit}".rstrip() + f"; {told}", enc)
    return Result(ex.id, "not yet", f"{_diagnose(ex, a, ref)}; {told}", enc)


def section(notebook: str) -> Callable:
    """A maker of the exercises of one section notebook (fills in ``Exercise.notebook``, and
    the points by kind, :data:`POINTS`, unless given).

    Parameters
    ----------
    notebook : str
        The notebook path relative to the repository root.
    """
    def make(id: str, title: str, category: str, kind: str, solution: Callable, **kw) -> Exercise:
        kw.setdefault("points", POINTS.get(kind, 1.0))
        return Exercise(id, title, notebook, category, kind, solution, **kw)

    return make


def rubric(*points: str) -> Callable:
    """The ``solution`` of a prose exercise: the points a good answer makes.

    Parameters
    ----------
    *points : str
        The rubric, one point per string.
    """
    def solution() -> tuple:
        return points

    return solution


def spec_message(ok: bool, measured: str, spec: str) -> tuple:
    """``(ok, message)`` of a design check: what was measured against what was asked.

    Parameters
    ----------
    ok : bool
        Whether the design meets the specification.
    measured : str
        The figures the design gives.
    spec : str
        The specification.
    """
    return ok, (f"meets the spec ({spec}): {measured}" if ok
                else f"misses the spec ({spec}): {measured}")


def band_message(metrics, band) -> tuple:
    """``(ok, message)`` of a design check against a band: each measured figure within
    ``[lo, hi]``.

    Parameters
    ----------
    metrics : object
        The measured figures as attributes (``overshoot_pct`` in %, ``rise_time`` in s).
    band : mapping
        Figure name -> ``(lo, hi)``.
    """
    units = {"overshoot_pct": ("overshoot", "%", ".2f"), "rise_time": ("rise time", "s", ".4f")}
    got, want, ok = [], [], True
    for key, (lo, hi) in dict(band).items():
        name, unit, fmt = units[key]
        v = float(getattr(metrics, key))
        ok = ok and bool(math.isfinite(v)) and lo <= v <= hi
        got.append(f"{name} {v:{fmt}} {unit}")
        want.append(f"{name} in [{lo:g}, {hi:g}] {unit}")
    return spec_message(ok, ", ".join(got), ", ".join(want))


def gear_factor(motor) -> tuple:
    """``factors`` entry for answers off by the motor's gear ratio (none when g_r = 1).

    Parameters
    ----------
    motor : lynxlab.motor.DCMotor
        The motor of the exercise.
    """
    gr = float(motor.gr)
    return ((gr, "off by the gear ratio g_r"),) if gr != 1.0 else ()
