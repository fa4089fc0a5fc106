"""The assessment build: no solution anywhere in what students get, check() records without
judging, and the instructor's grades of an assessment notebook equal the practice grades of
the same answers."""

from __future__ import annotations

import re
from pathlib import Path

import nbformat
import numpy as np
import pytest

from lynxlab.exercises import CATALOG, check, mode
from lynxlab.exercises.assignment import load_assignment
from lynxlab.exercises.grading import grade_folder
from lynxlab.exercises.release import release

ROOT = Path(__file__).resolve().parents[1]
CH3 = ROOT / "assignments" / "chapter3.toml"


@pytest.fixture(scope="module")
def released(tmp_path_factory):
    out = tmp_path_factory.mktemp("release")
    paths = release(load_assignment(CH3), out, students=["s-001", "s-002"])
    return out, paths


def _solution_texts(nb_path: Path):
    """Every line of every solution cell of a book notebook, and its Reference values."""
    nb = nbformat.read(nb_path, as_version=4)
    for c in nb.cells:
        if c.metadata.get("lynxlab_exercise", {}).get("part") == "solution":
            for line in c.source.splitlines():
                line = line.strip()
                if line.startswith(("%", ":::", ":class:")) or len(line) < 12:
                    continue
                yield line
                yield from re.findall(r"Reference:\s*(\[[^\]]*\]|-?\d[\d.e+-]*\d)", line)


def test_no_solution_text_in_the_assessment_build(released):
    out, paths = released
    assignment = load_assignment(CH3)
    assert len(paths) == 2 * len(assignment.notebooks)
    text = "\n".join(p.read_text() for p in paths)
    assert "{solution}" not in text and "Reference:" not in text
    for nb in assignment.notebooks:
        for line in _solution_texts(ROOT / nb):
            assert line not in text, (nb, line)
    for ex_id in assignment.exercises:
        ex = CATALOG[ex_id]
        if not ex.checkable:
            for point in ex.solution():
                assert point not in text, (ex_id, point)
    for p in paths:
        nb = nbformat.read(p, as_version=4)
        meta = nb.metadata["lynxlab"]
        assert meta["mode"] == "assessment" and meta["student"] in ("s-001", "s-002")
        assert meta["student"] == p.parent.name
        assert all(c.get("outputs", []) == [] for c in nb.cells if c.cell_type == "code")


def test_the_assessment_build_reads_as_plain_markdown_in_jupyterlab(released):
    # JupyterLab shows MyST directives as raw text; a released prompt is plain Markdown/HTML
    # that still names its exercise (the id check() takes)
    out, paths = released
    assignment = load_assignment(CH3)
    raw = re.compile(r"^\s*(:::|```\{|:label:|%|\(\S+\)=\s*$)|\{(ref|doc|numref)\}`",
                     re.MULTILINE)
    for p in paths:
        nb = nbformat.read(p, as_version=4)
        text = "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
        assert not raw.search(text), (p.name, raw.search(text).group(0))
        for ex_id in assignment.notebooks[nb.metadata["lynxlab"]["notebook"]]:
            assert ex_id in text, (p.name, ex_id)


def test_recording_mode_validates_form_but_does_not_judge():
    ex_id = "ex-3-1-1"
    ref = CATALOG[ex_id].solution()
    with mode.session(mode="assessment", student="s-001"):
        right, wrong = check(ex_id, ref), check(ex_id, 2 * ref)
        assert right.status == wrong.status == "recorded"
        assert right.message.replace(str(right.answer), "") == \
            wrong.message.replace(str(wrong.answer), "")
        assert not right.ok and not wrong.ok
        assert "not a real number" in check(ex_id, ref + 1j).message
        assert "shape" in check(ex_id, [ref, ref]).message
        assert "degrees" in check(ex_id, 400.0).message
    assert check(ex_id, ref).ok  # practice again outside the session


def _answers(ids, student):
    """Right answers (for ``student``'s data) for half the exercises, wrong ones for the
    others."""
    from lynxlab.exercises.variants import reference_for

    out = {}
    for k, ex_id in enumerate(sorted(ids)):
        ex = CATALOG[ex_id]
        if ex.checkable:
            ref = reference_for(ex_id, student)
            sol = np.asarray(ex.solution() if ref is None else ref, dtype=float)
            out[ex_id] = sol if k % 2 else 2 * sol + 1
    return out


def _fill(nb_path: Path, dst: Path, answers: dict, student=None):
    """Save a notebook as a student's kernel would after running the check cells."""
    nb = nbformat.read(nb_path, as_version=4)
    if student:
        nb.metadata.setdefault("lynxlab", {})["student"] = student
    for c in nb.cells:
        meta = c.metadata.get("lynxlab_exercise", {})
        if c.cell_type == "code" and meta.get("part") == "answer":
            r = check(meta["id"], answers.get(meta["id"]))
            c.outputs = [nbformat.from_dict(r.display_output())]
    dst.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, dst)


def test_assessment_grades_equal_practice_grades(released, tmp_path):
    out, paths = released
    assignment = load_assignment(CH3)
    answers = _answers(assignment.exercises, "s-001")
    for nb in assignment.notebooks:  # practice copies of the same student
        _fill(ROOT / nb, tmp_path / "practice" / "s-001" / Path(nb).name, answers, "s-001")
    with mode.session(mode="assessment", student="s-001"):
        for p in paths:
            if p.parent.name == "s-001":
                _fill(p, tmp_path / "assessment" / "s-001" / p.name, answers)
    practice = grade_folder(tmp_path / "practice", assignment)
    assessed = grade_folder(tmp_path / "assessment", assignment)
    key = [(r.exercise_id, r.result, r.points) for r in practice]
    assert key == [(r.exercise_id, r.result, r.points) for r in assessed]
    assert {r.result for r in practice} >= {"pass", "fail", "rubric"}
    assert {r.student_id for r in assessed} == {"s-001"}


def test_tasks_release_command(tmp_path, monkeypatch):
    """tasks.py release builds its command line with absolute paths and runs the package's
    release (in-process here: a new Python would import lynxlab again)."""
    import os

    from lynxlab.exercises import release as release_module

    monkeypatch.syspath_prepend(str(ROOT))
    import tasks

    calls = []

    def run_here(*cmd, env=None, check=True):
        cmd = [str(c) for c in cmd]
        calls.append(cmd)
        assert cmd[:3] == ["course-python", "-m", "lynxlab.exercises.release"]
        return release_module.main(cmd[3:])

    monkeypatch.setattr(tasks, "ensure_env", lambda: dict(os.environ))
    monkeypatch.setattr(tasks, "PY", "course-python")
    monkeypatch.setattr(tasks, "_run", run_here)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a.toml").write_text('name = "mini"\n[[notebook]]\npath = '
                                     '"book/03_pid_control/01_pid_structure_and_forms.ipynb"\n'
                                     'exercises = ["ex-3-1-1"]\n')
    assert tasks.main(["release", "a.toml", "out", "--students", "ann,bo"]) == 0
    assert calls[0][3:5] == [str(tmp_path / "a.toml"), str(tmp_path / "out")]
    made = sorted(p.relative_to(tmp_path).as_posix() for p in (tmp_path / "out").rglob("*"))
    assert made == ["out/ann", "out/ann/01_pid_structure_and_forms.ipynb", "out/bo",
                    "out/bo/01_pid_structure_and_forms.ipynb"]
    nb = nbformat.read(tmp_path / "out/ann/01_pid_structure_and_forms.ipynb", as_version=4)
    ids = {c.metadata.get("lynxlab_exercise", {}).get("id") for c in nb.cells} - {None}
    assert ids == {"exercises", "ex-3-1-1"}
    assert tasks.main(["release", "a.toml"]) == 2
