"""The assessment build: student notebooks of an assignment, without solutions.

    python3 tasks.py release <assignment.toml> <out> [--students a,b] [--roster roster.csv]

For each notebook of the assignment (and each student, if given) :func:`release` writes a
copy with

* no solution: the folded solution cells are left out, and every ``Reference:`` line and
  ``{solution}`` directive elsewhere too;
* only the assignment's exercises (the others of the page are left out), a markdown answer
  cell under each prose exercise, outputs cleared;
* ``check()`` in recording mode: each exercise's code cell (its data and the answer) starts
  the assessment session (:func:`lynxlab.exercises.mode.start_session`), so the data are
  the named student's (:mod:`lynxlab.exercises.variants`) and ``check`` validates the form
  and records the answer without judging it;
* the notebook metadata ``lynxlab = {mode, assignment, notebook, student}``, which the
  grader reads for the student's id and the notebook's exercises.

What the release cannot do: the students' Python has lynxlab, and so
``CATALOG[id].solution()``; variants (:mod:`lynxlab.exercises.variants`) make copying a
neighbour's number useless, and the grader, not the notebook, decides.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path, PurePosixPath

import nbformat

from .assignment import Assignment, load_assignment
from .mode import set_student
from .working_copy import lab_markdown

__all__ = ["release", "released_notebook", "main"]

# The repository root (the notebooks' paths in the catalog are relative to it).
_ROOT = Path(__file__).resolve().parents[2]
_REFERENCE = re.compile(r"^.*\bReference:.*$\n?", re.MULTILINE)

_HEADING = """## Exercises

This is a graded copy ({assignment}). Under each exercise that can be checked, the code cell
is **yours**: replace `None` with your answer (SI units unless the exercise says otherwise) and
run it. `check` records the answer and checks its form (a number, the shape, rad for angles);
it does not say whether the answer is right: your instructor grades the saved notebook.
Write prose answers in the cell under the exercise. **Save the notebook** before you hand it
in."""


def _session_line(assignment: Assignment, student: str | None) -> str:
    who = f", student={student!r}" if student else ""
    return (f'start_session("assessment"{who}, assignment={assignment.name!r})'
            "  # set by the release")


def _session_source(source: str, assignment: Assignment, student: str | None) -> str:
    """An exercise's code cell that first starts the assessment session."""
    return ("from lynxlab.exercises import start_session\n"
            + _session_line(assignment, student) + "\n" + source)


def released_notebook(assignment: Assignment, notebook: str, student: str | None = None,
                      root=_ROOT):
    """The assessment copy of one notebook of ``assignment`` (an nbformat notebook).

    Parameters
    ----------
    assignment : Assignment
        The assignment.
    notebook : str
        One of its notebooks (path relative to ``root``).
    student : str, optional
        The student the copy is for (written into the metadata and the session line).
    root : str or Path
        The repository root.
    """
    if notebook not in assignment.notebooks:
        raise ValueError(f"notebook must be one of the assignment's {list(assignment.notebooks)}"
                         f", got {notebook!r}")
    set_student(student)  # validates the id
    set_student(None)
    wanted = assignment.notebooks[notebook]
    nb = nbformat.read(Path(root) / notebook, as_version=4)
    cells = []
    for c in nb.cells:
        meta = c.metadata.get("lynxlab_exercise", {})
        part, ex_id = meta.get("part"), meta.get("id")
        if part == "solution" or "{solution}" in c.source:
            continue
        if part in ("prompt", "answer", "data") and ex_id not in wanted:
            continue
        if part == "heading":
            c.source = _HEADING.format(assignment=assignment.title)
        if c.cell_type == "code":
            c.outputs, c.execution_count = [], None
            if part in ("answer", "data"):
                c.source = _session_source(c.source, assignment, student)
        else:  # as plain Markdown/HTML: JupyterLab shows MyST directives as raw text
            c.source = lab_markdown(_REFERENCE.sub("", c.source))
        cells.append(c)
        if part == "prompt" and not _checkable(ex_id):
            cells.append(nbformat.v4.new_markdown_cell(
                f"✎ **Your answer to {ex_id}** (replace this text):\n\n",
                metadata={"lynxlab_exercise": {"id": ex_id, "part": "answer"}}))
    nb.cells = cells
    nb.metadata["lynxlab"] = {"mode": "assessment", "assignment": assignment.name,
                              "notebook": notebook, "student": student}
    return nb


def _checkable(ex_id: str) -> bool:
    # imported here: these modules read the package's CATALOG (an import cycle at the top)
    from . import CATALOG

    return CATALOG[ex_id].checkable


def release(assignment: Assignment, out, students=None, root=_ROOT) -> list:
    """Write the assessment copies of ``assignment`` under ``out``; return their paths.

    Parameters
    ----------
    assignment : Assignment
        What to release.
    out : str or Path
        The folder to write (``out/<student>/<notebook>.ipynb``, or ``out/<notebook>.ipynb``
        without students).
    students : iterable of str, optional
        The students' ids (one copy each, with the id in the metadata).
    root : str or Path
        The repository root.
    """
    out = Path(out)
    paths = []
    for student in (list(students) if students else [None]):
        folder = out / student if student else out
        folder.mkdir(parents=True, exist_ok=True)
        for notebook in assignment.notebooks:
            nb = released_notebook(assignment, notebook, student, root)
            path = folder / PurePosixPath(notebook).name
            nbformat.write(nb, path)
            paths.append(path)
    return paths


def main(argv=None) -> int:
    """Command line: release an assignment (see the module docstring).

    Parameters
    ----------
    argv : list of str, optional
        Arguments (default ``sys.argv[1:]``).
    """
    # imported here: these modules read the package's CATALOG (an import cycle at the top)
    from .grading import read_roster

    p = argparse.ArgumentParser(prog="python -m lynxlab.exercises.release",
                                description="Write the assessment build of an assignment.")
    p.add_argument("assignment", help="assignment file (TOML)")
    p.add_argument("out", help="folder to write the student notebooks into")
    p.add_argument("--students", help="comma-separated student ids (one copy each)")
    p.add_argument("--roster", help="CSV with a student_id column (one copy each)")
    args = p.parse_args(argv)
    try:
        students = [s.strip() for s in args.students.split(",") if s.strip()] \
            if args.students else []
        if args.roster:
            students += sorted(set(read_roster(args.roster, id_only=True).values()))
        paths = release(load_assignment(args.assignment), args.out, students or None)
    except (ValueError, OSError) as exc:
        print(f"release: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {len(paths)} notebook(s) for {len(students) or 'no named'} student(s) "
          f"under {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
