"""Exercises of the course: ``check(id, answer)`` and the read-only ``CATALOG``.

>>> from lynxlab.exercises import check, CATALOG
>>> print(check("ex-2-5-2", None))
○ ex-2-5-2: not yet — no answer yet: replace None with your answer (in rad/(V s))

* :mod:`lynxlab.exercises.checks` -- :class:`Exercise`, :class:`Result` and how an answer
  is judged;
* :mod:`lynxlab.exercises.chapter2` ... :mod:`lynxlab.exercises.chapter7` -- each
  chapter's exercises and reference answers (:mod:`lynxlab.exercises.chapter7_future`:
  sections 7.7-7.9);
* :mod:`lynxlab.exercises.grading` -- grade a folder of saved student notebooks into a CSV.
"""

from __future__ import annotations

from ..checks import frozen_mapping
from . import (
    chapter2,
    chapter3,
    chapter3_gain_map,
    chapter3_metrics,
    chapter4,
    chapter5,
    chapter6,
    chapter7,
    chapter7_dynamics,
    chapter7_future,
)
from .checks import Exercise, Result, publish
from .mode import current_mode, current_student, remember, set_mode, set_student, start_session
from .recording import record

__all__ = ["check", "CATALOG", "Exercise", "Result", "set_mode", "set_student",
           "start_session", "progress", "Progress"]


def _catalog() -> dict:
    out = {}
    for mod in (chapter2, chapter3, chapter3_metrics, chapter3_gain_map, chapter4, chapter5,
                chapter6, chapter7,
                chapter7_dynamics, chapter7_future):
        for ex in mod.EXERCISES:
            if ex.id in out:
                raise ValueError(f"exercise id {ex.id} is defined twice")
            out[ex.id] = ex
    return out


#: Every exercise of the book by id (read-only).
CATALOG = frozen_mapping(_catalog())

from .progress import Progress, progress  # noqa: E402 - it reads CATALOG


def check(exercise_id: str, answer) -> Result:
    """Check an answer to one of the book's exercises.

    Parameters
    ----------
    exercise_id : str
        The exercise label, e.g. ``"ex-3-1-1"`` (see :data:`CATALOG`).
    answer : object
        Your answer in SI units (None: not answered yet).

    Returns
    -------
    Result
        ``.ok`` is True for a right answer; the result shows itself in a notebook.

    Examples
    --------
    >>> ex = CATALOG["ex-2-5-2"]
    >>> check("ex-2-5-2", ex.solution()).ok
    True
    >>> r = check("ex-2-5-2", -ex.solution())
    >>> r.status, r.message.split("; ")[0]
    ('not yet', 'the sign is wrong')
    >>> r.message.split("; ")[1]
    'accepted within ±0.005 rad/(V s), i.e. to 3 significant digits'
    """
    if not isinstance(exercise_id, str):
        raise TypeError(f"exercise_id must be a str such as 'ex-3-1-1', "
                        f"got {type(exercise_id).__name__}")
    ex = CATALOG.get(exercise_id)
    if ex is None:
        return Result(exercise_id, "unknown id", f"no exercise {exercise_id!r} in the catalog "
                      f"(ids look like 'ex-3-1-1')")
    # imported here: variants reads the package's CATALOG (an import cycle at the top)
    from .variants import expected_shape, judge_for

    student = current_student()
    if current_mode() == "assessment":
        result = record(ex, answer, None if answer is None else
                        expected_shape(exercise_id, student))
    else:
        result = judge_for(exercise_id, answer, student)
    publish(result)
    remember(result)
    return result
