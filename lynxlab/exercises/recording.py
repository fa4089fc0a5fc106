"""Assessment mode's ``check``: the answer's form is checked and the answer recorded, but
whether it is right is not said (the instructor's grader judges the saved answer).

The form checks tell nothing about the reference: real finite numbers, the shape the
exercise asks for, and for an angle in rad no value beyond 2 pi (degrees typed for rad).
"""

from __future__ import annotations

import math

import numpy as np

from .answers import as_real_array, encode_answer
from .checks import Exercise, Result, formula_answer, preliminary

__all__ = ["record"]


def record(ex: Exercise, answer, shape: tuple | None) -> Result:
    """The assessment-mode verdict on ``answer``: ``"recorded"``, or ``"not yet"`` with a
    form problem.

    Parameters
    ----------
    ex : Exercise
        The exercise.
    answer : object
        The student's answer.
    shape : tuple or None
        The shape the answer must have (None: not checked).
    """
    enc = encode_answer(answer)
    first = preliminary(ex, answer, enc, ("recorded", "a prose answer: write it in the "
                                          "answer cell below the exercise; it is graded by "
                                          "hand"))
    if first is not None:
        return first
    if formula_answer(ex, answer):
        # imported here: sympy is loaded only when a formula is handed in
        from .formulas import FORMULAS, parse_formula

        try:
            if isinstance(answer, str):
                parse_formula(answer, FORMULAS[ex.id].symbols())
        except ValueError as exc:
            return Result(ex.id, "not yet", f"this formula cannot be read: {exc}", enc)
        return Result(ex.id, "recorded", "formula recorded for grading; save the notebook: "
                      "your instructor's grader judges it", enc)
    a, problem = as_real_array(answer, ex.unit)
    if problem:
        return Result(ex.id, "not yet", problem, enc)
    if shape is not None and a.shape != tuple(shape):
        want = tuple(shape) or "a single number"
        return Result(ex.id, "not yet", f"wrong shape: expected {want}, got "
                      f"{a.shape or 'a single number'}", enc)
    if (ex.angle or ex.unit == "rad") and np.any(np.abs(a) > 2 * math.pi):
        return Result(ex.id, "not yet", "a value beyond 2 pi: degrees instead of radians? "
                      "(the answer is in rad)", enc)
    unit = f", in {ex.unit}" if ex.unit else ""
    return Result(ex.id, "recorded", f"recorded for grading (real numbers of the expected "
                  f"shape{unit}); save the notebook: your instructor's grader judges it", enc)
