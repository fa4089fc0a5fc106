"""Grade a folder of completed student notebooks against the exercise catalog.

::

    python -m lynxlab.exercises.grading <folder> [--out grades.csv] [--assignment a.toml]
                                        [--roster roster.csv]
    python3 tasks.py grade <folder> [the same options]

**Nothing is executed.** Each notebook is read as bounded data
(:mod:`lynxlab.exercises.nbsafe`: size, nesting depth, number length and cell types are
checked before anything is used); the grader takes the *answers* from the outputs the
student saved (every ``check(...)`` publishes a machine-readable record,
:data:`lynxlab.exercises.checks.MARKER`, however the cell shows its result) and judges
each answer again itself. The verdict the notebook showed is never trusted.

**The instructor's side decides what is graded:** the exercises of a notebook come from the
assignment (:mod:`lynxlab.exercises.assignment`; default: every catalog exercise of that
notebook), never from the student's markdown. A missing exercise is a ``fail`` row; a
duplicated one counts once; answers to exercises outside the assignment are ignored and
reported in one ``ignored`` row. A file that cannot be read (a symlink, not a notebook, too
large, too deep, numbers too long, wrong types) gets one ``error`` row naming it and the
reason; the rest of the class is graded.

Rows (:data:`FIELDS`): ``student_id, student_file, exercise_id, result, points,
max_points, message`` with ``result`` one of ``pass``, ``fail``, ``rubric`` (graded by
hand), ``error``, ``ignored``. The student id is the roster's entry for the file (it wins
over the notebook's metadata: a conflict is an ``error`` row), else the one the release
wrote into the notebook's metadata, else the file's name. Answers to
exercises with per-student data (:mod:`lynxlab.exercises.variants`) are judged with the
data of the student the release named (a notebook the release did not name a student in
was worked with the page's data).
:mod:`lynxlab.exercises.gradebook` writes the CSVs.
"""

from __future__ import annotations

import argparse
import html
import os
import re
import sys
from pathlib import Path
from typing import NamedTuple

from . import CATALOG
from .assignment import Assignment, from_catalog, load_assignment
from .checks import MARKER
from .nbsafe import SubmissionError, loads_bounded, read_cells

__all__ = ["Row", "FIELDS", "grade_notebook", "grade_folder", "write_csv", "saved_answers",
           "read_roster", "main"]

_LABEL = re.compile(r"^:label:\s*(ex-\d+-\d+-\d+)\s*$", re.MULTILINE)
_HTML_RECORD = re.compile(r"<!-- (" + re.escape(html.escape(MARKER)) + r"[^\n]*?) -->")
#: Deepest nesting of a saved answer (an array of arrays of arrays is 3).
_ANSWER_DEPTH = 8


class Row(NamedTuple):
    """One row of the grades.

    Parameters
    ----------
    student_id : str
        From the release's notebook metadata, the roster, or the file name.
    student_file : str
        The handed-in file, relative to the graded folder.
    exercise_id : str
        The exercise ("" for a row about the whole file).
    result : str
        ``pass``, ``fail``, ``rubric``, ``error`` or ``ignored``.
    points : float or str
        Points earned ("" for a rubric answer: graded by hand).
    max_points : float or str
        What the exercise is worth in the assignment.
    message : str
        What is right or what is off.
    """

    student_id: str
    student_file: str
    exercise_id: str
    result: str
    points: float | str
    max_points: float | str
    message: str


FIELDS = Row._fields


def _records(text: str):
    for line in text.splitlines():
        if line.startswith(MARKER):
            yield line[len(MARKER):]
    for m in _HTML_RECORD.finditer(text):
        yield html.unescape(m.group(1))[len(MARKER):]


def saved_answers(cells) -> tuple:
    """``({id: answer}, {id: problem})`` from the saved check records of a notebook.

    The last record of an exercise wins; a record that cannot be read (too deep, a number
    too long, not JSON) is a problem of that exercise.

    Parameters
    ----------
    cells : iterable of lynxlab.exercises.nbsafe.Cell
        The notebook's cells.
    """
    found, problems = {}, {}
    for cell in cells:
        for text in cell.outputs:
            for rec_text in _records(text):
                try:
                    rec = loads_bounded(rec_text, max_depth=_ANSWER_DEPTH)
                except SubmissionError as exc:
                    ex_id = re.search(r'"id":\s*"(ex-\d+-\d+-\d+)"', rec_text[:200])
                    if ex_id:
                        problems[ex_id.group(1)] = str(exc)
                    continue
                if isinstance(rec, dict) and isinstance(rec.get("id"), str):
                    found[rec["id"]] = rec.get("answer")
                    problems.pop(rec["id"], None)
    return found, problems


def _student_id(file_name: str, metadata: dict, roster: dict) -> tuple:
    """``(student id, the id the notebook's variants were drawn for or None, conflict)``.

    The roster (the instructor's) wins over the notebook's metadata (the student's file):
    when they disagree, the roster's id is used and the conflict reported.
    """
    meta = metadata.get("lynxlab")
    sid = meta.get("student") if isinstance(meta, dict) else None
    sid = sid.strip()[:100] if isinstance(sid, str) and sid.strip() else None
    listed = roster.get(file_name)
    if listed is not None and sid is not None and listed != sid:
        return listed, listed, f"the notebook names student {sid!r}, the roster {listed!r}"
    if sid is not None:
        return sid, sid, ""
    return (listed or Path(file_name).stem), None, ""


def _judged(ex, answer, student):
    """Judge one answer; ``student``: whose variant data (None: the page's)."""
    # imported here: these modules read the package's CATALOG (an import cycle at the top)
    from .variants import judge_for

    res = judge_for(ex.id, answer, student)
    return ("pass" if res.ok else "fail"), res.message


def grade_notebook(path, assignment: Assignment | None = None, roster=None,
                   name: str | None = None) -> list:
    """Grade one handed-in notebook: a list of :class:`Row`.

    Parameters
    ----------
    path : str or Path
        The notebook (``.ipynb``) the student saved after running it.
    assignment : Assignment, optional
        What is graded (default: every catalog exercise of the notebook the file is).
    roster : dict, optional
        ``{file name: student id}`` for files whose metadata carries no id.
    name : str, optional
        The file's name in the rows (default: its base name).
    """
    path = Path(path)
    name = name or path.name
    roster = dict(roster or {})
    assignment = assignment or from_catalog()
    try:
        meta, cells = read_cells(path)
    except (SubmissionError, OSError, RecursionError, OverflowError, MemoryError) as exc:
        return [Row(roster.get(name, Path(name).stem), name, "", "error", 0.0, "",
                    f"{name}: cannot be graded: {exc}")]
    sid, variant_of, conflict = _student_id(name, meta, roster)
    answers, problems = saved_answers(cells)
    labels = [i for c in cells if c.cell_type == "markdown" for i in _LABEL.findall(c.source)]
    notebook = assignment.notebook_for(path.name, meta, labels + list(answers) + list(problems))
    if notebook is None:
        return [Row(sid, name, "", "error", 0.0, "", f"{name}: no exercise of the assignment "
                    f"{assignment.name} in this notebook")]
    rows = [Row(sid, name, "", "error", 0.0, "", f"{name}: {conflict} (graded as the "
                "roster's student)")] if conflict else []
    for ex_id, pts in assignment.notebooks[notebook].items():
        ex = CATALOG[ex_id]
        if not ex.checkable:
            rows.append(Row(sid, name, ex_id, "rubric", "", pts, "prose answer: grade by hand "
                            "with the rubric (see the review file)"))
            continue
        if ex_id in problems:
            result, msg = "error", f"{name}: the saved answer cannot be read: {problems[ex_id]}"
        elif ex_id not in answers:
            result, msg = "fail", "no saved check output (not run or not saved)"
        else:
            try:
                result, msg = _judged(ex, answers[ex_id], variant_of)
            except (TypeError, ValueError, ArithmeticError, RecursionError) as exc:
                result, msg = "error", f"{name}: the answer cannot be judged: {exc}"
        rows.append(Row(sid, name, ex_id, result, pts if result == "pass" else 0.0, pts, msg))
    foreign = sorted(set(answers) - set(assignment.notebooks[notebook]))
    if foreign:
        rows.append(Row(sid, name, "", "ignored", 0.0, 0.0, "answers to exercises outside "
                        f"this notebook's assignment were ignored: {', '.join(foreign)}"[:500]))
    return rows


def _handed_in(folder: Path):
    """Every file under ``folder`` (symlinks listed, not followed; checkpoints skipped)."""
    for top, dirs, files in os.walk(folder, followlinks=False):
        dirs[:] = sorted(d for d in dirs if d != ".ipynb_checkpoints")
        for d in list(dirs):
            if os.path.islink(os.path.join(top, d)):
                dirs.remove(d)
                yield Path(top, d)
        for f in sorted(files):
            yield Path(top, f)


def grade_folder(folder, assignment: Assignment | None = None, roster=None) -> list:
    """Grade every file under ``folder``, each in isolation, sorted by path.

    Parameters
    ----------
    folder : str or Path
        The folder of student notebooks.
    assignment : Assignment, optional
        What is graded (see :func:`grade_notebook`).
    roster : dict, optional
        ``{file name: student id}`` (see :func:`read_roster`).
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise ValueError(f"folder must be an existing directory, got {str(folder)!r}")
    rows = []
    for path in sorted(_handed_in(folder)):
        rows += grade_notebook(path, assignment, roster, name=path.relative_to(folder).as_posix())
    return rows


def read_roster(path, id_only: bool = False) -> dict:
    """``{file name: student id}`` from a roster CSV with columns ``file,student_id``.

    Parameters
    ----------
    path : str or Path
        The roster file.
    id_only : bool
        Only the ``student_id`` column is needed (the release): the keys are the row
        numbers then if there is no ``file`` column.
    """
    import csv

    with Path(path).open(newline="", encoding="utf-8") as fh:
        reader = csv.DictReader(fh)
        need = {"student_id"} if id_only else {"file", "student_id"}
        if not need <= set(reader.fieldnames or ()):
            raise ValueError(f"roster {str(path)!r} needs the columns {','.join(sorted(need))}")
        return {r.get("file") or str(k): r["student_id"].strip() for k, r in enumerate(reader)}


def write_csv(rows, out) -> Path:
    """Write grading rows (the long format, header :data:`FIELDS`); return the path.

    Parameters
    ----------
    rows : iterable of Row
        The rows of :func:`grade_folder`.
    out : str or Path
        The CSV file to write.
    """
    # imported here: these modules read the package's CATALOG (an import cycle at the top)
    from .gradebook import write_long

    return write_long(rows, out)


def main(argv=None) -> int:
    """Command line: grade a folder and write the CSVs (see the module docstring).

    Parameters
    ----------
    argv : list of str, optional
        Arguments (default ``sys.argv[1:]``).
    """
    # imported here: these modules read the package's CATALOG (an import cycle at the top)
    from .gradebook import write_gradebook

    p = argparse.ArgumentParser(prog="python -m lynxlab.exercises.grading",
                                description="Grade saved student notebooks (nothing is run).")
    p.add_argument("folder", help="folder of completed .ipynb files")
    p.add_argument("--out", default="grades.csv", help="long CSV to write (default grades.csv)"
                   "; the wide CSV and the review files are written beside it")
    p.add_argument("--assignment", help="assignment file (TOML); default: the whole catalog")
    p.add_argument("--roster", help="CSV with columns file,student_id")
    args = p.parse_args(argv)
    try:
        assignment = load_assignment(args.assignment) if args.assignment else None
        roster = read_roster(args.roster) if args.roster else None
        rows = grade_folder(args.folder, assignment, roster)
        paths = write_gradebook(rows, args.out, args.folder)
    except (ValueError, OSError) as exc:
        print(f"grade: {exc}", file=sys.stderr)
        return 2
    passed = sum(r.result == "pass" for r in rows)
    checked = sum(r.result in ("pass", "fail") for r in rows)
    errors = sum(r.result == "error" for r in rows)
    students = len({r.student_id for r in rows})
    print(f"{students} student(s), {passed}/{checked} checked answers pass, {errors} error "
          f"row(s) -> " + ", ".join(str(p) for p in paths))
    return 0


if __name__ == "__main__":
    sys.exit(main())
