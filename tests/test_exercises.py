"""The exercises: every reference passes its own check, wrong answers are caught with a reason,
the notebooks and the catalog agree, and the grader turns saved notebooks into the right CSV."""

from __future__ import annotations

import csv
import json
import math
import os
import re
from pathlib import Path

import nbformat
import numpy as np
import pytest

from lynxlab import thesis
from lynxlab.exercises import CATALOG, Result, check, grading
from lynxlab.exercises.checks import MARKER, Exercise, judge
from lynxlab.exercises.grading import grade_folder
from lynxlab.ijc import course_pid_gains
from lynxlab.kinematics import LYNX6
from lynxlab.motor import MOTOR5, THESIS_MOTOR
from lynxlab.viz.flc_tuner import FLCSettings

ROOT = Path(__file__).resolve().parents[1]
LABEL = re.compile(r"^:label:\s*(ex-\d+-\d+-\d+)\s*$", re.MULTILINE)
SOLUTION = re.compile(r"^:::\{solution\}\s*(ex-\d+-\d+-\d+)\s*$", re.MULTILINE)
CHECKABLE = sorted(k for k, ex in CATALOG.items() if ex.checkable)
VALUES = sorted(k for k, ex in CATALOG.items() if ex.kind in ("value", "integer"))


def section_notebooks():
    book = ROOT / "book"
    return sorted(p for ch in range(2, 8) for p in book.glob(f"0{ch}_*/[0-9][0-9]_*.ipynb"))


def notebook_labels():
    out = {}
    for p in section_notebooks():
        nb = nbformat.read(p, as_version=4)
        out[p.relative_to(ROOT).as_posix()] = [
            m for c in nb.cells if c.cell_type == "markdown" for m in LABEL.findall(c.source)]
    return out


@pytest.fixture(scope="module")
def references():
    return {k: CATALOG[k].solution() for k in CHECKABLE}


# --- the catalog and the notebooks ---------------------------------------------------------

def test_notebooks_and_catalog_agree():
    labels = notebook_labels()
    in_books = [(nb, i) for nb, ids in labels.items() for i in ids]
    ids = [i for _, i in in_books]
    assert len(ids) == len(set(ids)), "an exercise label is used twice"
    assert set(ids) == set(CATALOG), (set(ids) ^ set(CATALOG))
    for nb, i in in_books:
        assert CATALOG[i].notebook == nb, (i, nb)
        assert i.startswith("ex-" + re.match(r"book/0(\d)_[^/]*/0?(\d+)_", nb).expand(r"\1-\2-"))
    small = {nb: len(v) for nb, v in labels.items() if len(v) < 2}
    assert not small, f"section notebooks with fewer than 2 exercises: {small}"
    assert len(CATALOG) >= 60
    assert {ex.category for ex in CATALOG.values()} == {"derivation", "computation", "design",
                                                        "interpretation"}


def test_exercise_cells_are_in_place():
    """The exercises close each notebook: prompt, the student's cell, a hidden solution."""
    for p in sorted({ROOT / ex.notebook for ex in CATALOG.values()}):
        nb = nbformat.read(p, as_version=4)
        heading = next(i for i, c in enumerate(nb.cells) if c.source.startswith("## Exercises"))
        tail = nb.cells[heading + 1:]
        assert tail and all("lynxlab_exercise" in c.metadata for c in tail), p
        for k, c in enumerate(tail):
            m = LABEL.search(c.source) if c.cell_type == "markdown" else None
            if not m:
                continue
            ex = CATALOG[m.group(1)]
            nxt = [c for c in tail[k + 1: k + 4]
                   if c.metadata["lynxlab_exercise"].get("part") != "data"][:2]
            data = tail[k + 1]
            if data.metadata["lynxlab_exercise"].get("part") == "data":
                assert data.metadata["lynxlab_exercise"]["id"] == ex.id
                assert f'variant("{ex.id}")' in data.source and data.outputs == []
            if ex.checkable:
                assert nxt[0].cell_type == "code" and f'check("{ex.id}", answer)' in nxt[0].source
                assert "answer = None" in nxt[0].source and "YOUR CELL" in nxt[0].source
                assert nxt[0].outputs == []
                *body, last = nxt[0].source.strip().splitlines()
                ns = {}
                exec("\n".join(body), ns)  # the student's cell as committed: answer = None
                shown = eval(last, ns)
                assert shown.status == "not yet" and "no answer yet" in shown.message
                sol = nxt[1]
            else:
                sol = nxt[0]
            assert SOLUTION.search(sol.source).group(1) == ex.id
            assert ":class: dropdown" in sol.source
            assert sol.metadata["jupyter"]["source_hidden"] is True
            assert sol.source.splitlines()[0].startswith(f"% Solution of {ex.id}")


def test_catalog_is_read_only_and_complete():
    with pytest.raises(TypeError):
        CATALOG["ex-9-9-9"] = None
    for ex in CATALOG.values():
        assert isinstance(ex, Exercise) and ex.title and ex.where == f"{ex.notebook}#{ex.id}"
        assert (ROOT / ex.notebook).exists()
        if not ex.checkable:
            rub = ex.solution()
            assert isinstance(rub, tuple) and len(rub) >= 3 and all(isinstance(s, str) for s in rub)


# --- checks --------------------------------------------------------------------------------

def test_every_reference_passes(references):
    for k in CHECKABLE:
        r = check(k, references[k])
        assert r.ok and r.status == "right", (k, str(r))


def _wrong_answers(ex: Exercise, ref):
    """Wrong answers of the right type, each with words its message must contain."""
    a = np.asarray(ref, dtype=float)
    big = float(np.max(np.abs(a)))
    out = []
    if ex.kind == "integer":
        out.append((a + 1, ("too high", "off")))
        return out
    if ex.angle:
        out.append((np.degrees(a), ("degrees instead of radians",)))
    if big > 10 * ex.atol:
        if not ex.angle:
            out.append((-a, ("sign",)))
        listed = 2.0 in {f for f, _ in ex.all_factors}
        out.append((2 * a, ("factor of 2",) if listed else ("too large", "entries are off",
                                                             "angle")))
    out.append((np.append(a, 0.0) if a.ndim else [float(a), 0.0], ("shape",)))
    return out


def test_wrong_answers_are_caught_with_a_reason(references):
    for k in VALUES:
        ex = CATALOG[k]
        for wrong, words in _wrong_answers(ex, references[k]):
            r = check(k, wrong)
            assert not r.ok and r.status == "not yet", (k, wrong, str(r))
            assert any(w in r.message for w in words), (k, words, r.message)


def test_factor_diagnoses():
    """Each common slip is named (units through their factors)."""
    cases = [("ex-3-1-1", math.degrees, "degrees instead of radians"),
             ("ex-2-1-2", lambda v: 1000 * v, "mm instead of m"),
             ("ex-4-3-2", lambda v: 100 * v, "percent instead of a fraction"),
             ("ex-3-2-2", lambda v: v / (2 * math.pi), "2 pi"),
             ("ex-2-3-2", lambda v: 2 * math.pi * v, "2 pi"),
             ("ex-2-5-1", lambda v: 0.999 * v, "right to 2 digits")]
    for k, wrong, words in cases:
        r = check(k, wrong(CATALOG[k].solution()))
        assert not r.ok and words in r.message, (k, r.message)
    gr = 150.0  # a micro-servo reduction (MOTOR5 is a direct drive since issue 24)
    ex = Exercise("ex-0-0-1", "gear", "x.ipynb", "computation", "value", lambda: 2.0,
                  factors=((gr, "off by the gear ratio g_r"),))
    assert "gear ratio" in judge(ex, 2.0 * gr).message
    r = check("ex-2-5-2", 1.1 * CATALOG["ex-2-5-2"].solution())
    assert "too large by 10.0%" in r.message and "accepted within" in r.message


def test_design_checks_refuse_bad_designs():
    T = LYNX6.fk(np.radians(thesis.DESIRED_DEG))
    B = LYNX6.ik_branches(T)
    outside = B[~LYNX6.within_limits(B)][0]
    assert "limit" in check("ex-2-2-1", outside).message
    assert "degrees instead of radians" in check("ex-2-2-1", np.degrees(B[0])).message
    assert "does not reach" in check("ex-2-2-1", np.zeros(5)).message
    g = course_pid_gains((THESIS_MOTOR,))
    r = check("ex-3-5-1", [float(g.Kp[0]), float(g.Ki[0]), float(g.Kd[0])])
    assert not r.ok and "misses the spec" in r.message
    assert "shape (3,)" in check("ex-3-5-1", [1.0, 2.0]).message
    r = check("ex-4-5-1", FLCSettings().k_u)
    assert not r.ok and "misses the spec" in r.message
    g5 = course_pid_gains((MOTOR5,))
    wide = [[0.5 * float(v[0]), 1.5 * float(v[0])] for v in (g5.Kp, g5.Ki, g5.Kd)]
    r = check("ex-5-3-1", wide)
    assert not r.ok and "misses the spec" in r.message
    assert "not allowed" in check("ex-5-3-1", [[1.0, 0.0], [0, 1], [0, 1]]).message


def test_placeholders_and_bad_input_are_friendly():
    r = check("ex-3-1-1", None)
    assert r.status == "not yet" and not r.ok and "no answer yet" in str(r)
    assert "not as text" in check("ex-3-1-1", "0.006 rad").message
    assert "NaN" in check("ex-3-1-1", float("nan")).message
    assert "number" in check("ex-3-1-1", {"a": 1}).message
    assert "transposed" in check("ex-5-3-1", np.zeros((2, 3))).message or \
        not check("ex-5-3-1", np.zeros((2, 3))).ok
    assert "rubric" in check("ex-2-1-3", "my essay").message
    assert check("ex-9-9-9", 1.0).status == "unknown id"
    with pytest.raises(TypeError, match="exercise_id"):
        check(3, 1.0)


def test_result_displays_and_is_frozen():
    r = check("ex-2-5-2", -CATALOG["ex-2-5-2"].solution())
    assert isinstance(r, Result) and "not yet" in str(r) and "sign" in str(r)
    assert "not yet" in r._repr_html_() and "not yet" in r._repr_markdown_()
    marker = repr(r).splitlines()[-1]
    assert marker.startswith(MARKER)
    rec = json.loads(marker[len(MARKER):])
    assert rec["id"] == "ex-2-5-2" and rec["status"] == "not yet"
    assert rec["answer"] == pytest.approx(-CATALOG["ex-2-5-2"].solution())
    with pytest.raises(AttributeError):
        r.status = "right"


# --- grading -------------------------------------------------------------------------------

def _student_copy(src: Path, dst: Path, answers: dict):
    """A 'completed' notebook: the student's cells filled in and their outputs saved as the
    kernel would save them (the display data of the returned Result)."""
    nb = nbformat.read(src, as_version=4)
    for c in nb.cells:
        if c.cell_type != "code" or "lynxlab_exercise" not in c.metadata:
            continue
        ex_id = c.metadata["lynxlab_exercise"]["id"]
        r = check(ex_id, answers.get(ex_id))
        c.outputs = [nbformat.v4.new_output("execute_result", execution_count=1, data={
            "text/plain": repr(r), "text/html": r._repr_html_()})]
    nbformat.write(nb, dst)


def test_grading_a_folder(tmp_path, references, monkeypatch):
    src = ROOT / "book/02_kinematics_and_modelling/05_dc_motor.ipynb"
    ids = [i for i in notebook_labels()[src.relative_to(ROOT).as_posix()]]
    good = {i: references[i] for i in ids if CATALOG[i].checkable}
    bad = dict(good, **{"ex-2-5-2": -good["ex-2-5-2"]})
    bad.pop("ex-2-5-3")  # left as None
    (tmp_path / "class").mkdir()
    _student_copy(src, tmp_path / "class" / "alice.ipynb", good)
    _student_copy(src, tmp_path / "class" / "bob.ipynb", bad)
    out = tmp_path / "grades.csv"
    # The instructor's command, tasks.py grade. Its environment step (which would build a
    # fresh .venv) and its subprocess are replaced by this interpreter: the command line it
    # builds is checked, then run in-process (a new Python would import lynxlab again, ~8 s).
    monkeypatch.syspath_prepend(str(ROOT))
    import tasks

    calls = []

    def run_here(*cmd, env=None, check=True):
        calls.append([str(c) for c in cmd])
        assert [str(c) for c in cmd[:3]] == ["course-python", "-m", "lynxlab.exercises.grading"]
        return grading.main([str(c) for c in cmd[3:]])

    monkeypatch.setattr(tasks, "ensure_env", lambda: dict(os.environ))
    monkeypatch.setattr(tasks, "PY", "course-python")
    monkeypatch.setattr(tasks, "_run", run_here)
    monkeypatch.chdir(tmp_path)
    assert tasks.main(["grade", "class", "--out", "grades.csv"]) == 0
    assert calls[0][3:] == [str(tmp_path / "class"), "--out", str(out)]
    rows = list(csv.DictReader(out.open()))
    assert list(rows[0]) == ["student_id", "student_file", "exercise_id", "result", "points",
                             "max_points", "message"]
    got = {(r["student_file"], r["exercise_id"]): r["result"] for r in rows}
    expect = {}
    for i in ids:
        kind = "pass" if CATALOG[i].checkable else "rubric"
        expect[("alice.ipynb", i)] = kind
        expect[("bob.ipynb", i)] = "fail" if i in ("ex-2-5-2", "ex-2-5-3") else kind
    assert got == expect
    msg = {(r["student_file"], r["exercise_id"]): r["message"] for r in rows}
    assert "sign" in msg[("bob.ipynb", "ex-2-5-2")]
    assert "no answer" in msg[("bob.ipynb", "ex-2-5-3")]
    assert [tuple(str(v) for v in r) for r in grade_folder(tmp_path / "class")] == \
        [tuple(r.values()) for r in rows]
    assert {r["student_id"] for r in rows} == {"alice", "bob"}


def test_grader_trusts_the_answer_not_the_saved_verdict(tmp_path):
    """A saved marker that claims 'right' for a wrong answer is graded on the answer."""
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell(":::{exercise} x\n:label: ex-2-5-2\n\nx\n:::"),
                nbformat.v4.new_code_cell("check('ex-2-5-2', answer)")]
    forged = MARKER + " " + json.dumps({"id": "ex-2-5-2", "status": "right", "answer": 1.0})
    nb.cells[1].outputs = [nbformat.v4.new_output("stream", name="stdout", text=forged + "\n")]
    nbformat.write(nb, tmp_path / "x.ipynb")
    nbformat.write(nbformat.v4.new_notebook(), tmp_path / "empty.ipynb")
    (tmp_path / "broken.ipynb").write_text("{not json")
    rows = grade_folder(tmp_path)
    x = [r for r in rows if r.student_file == "x.ipynb" and r.exercise_id == "ex-2-5-2"]
    assert len(x) == 1 and x[0].result == "fail"
    broken = [r for r in rows if r.student_file == "broken.ipynb"]
    assert len(broken) == 1 and broken[0].result == "error" and "JSON" in broken[0].message
    with pytest.raises(ValueError, match="folder"):
        grade_folder(tmp_path / "missing")


#: Pages whose folded solutions' typed "Reference:" must pass their own check (issue 24:
#: ex-6-5-1's said 6 while its check said 5; ex-6-1-1's stood for a motor that made energy).
TYPED_REFERENCE_PAGES = ("book/06_results", "book/02_kinematics_and_modelling/05_dc_motor.ipynb")
_REFERENCE = re.compile(r"Reference:\s*(\[[^\]]*\]|-?[0-9][0-9.eE+-]*)")


def _typed_references():
    for where in TYPED_REFERENCE_PAGES:
        path = ROOT / where
        for nb_path in sorted(path.glob("*.ipynb")) if path.is_dir() else [path]:
            nb = nbformat.read(nb_path, as_version=4)
            for cell in nb.cells:
                m = SOLUTION.search(cell.source)
                ref = _REFERENCE.search(cell.source)
                if m and ref and CATALOG[m.group(1)].checkable:
                    yield m.group(1), json.loads(ref.group(1).rstrip("."))


@pytest.mark.parametrize(("ex_id", "typed"), list(_typed_references()))
def test_typed_references_pass_their_checks(ex_id, typed):
    assert check(ex_id, typed).ok, (ex_id, typed, CATALOG[ex_id].solution())


def test_section_4_3_normality_check_samples_the_peaks(capsys):
    """The prose says all three variables of the thesis's FLC are normal; the page's check
    cell must find every set's peak (a grid that misses the peaks printed 'normal False')."""
    from lynxlab.fuzzy import thesis_flc

    nb = nbformat.read(ROOT / "book/04_fuzzy_logic_control/03_thesis_flc.ipynb", as_version=4)
    cell = next(c for c in nb.cells if c.cell_type == "code" and "normal {normal}" in c.source)
    exec(cell.source, {"np": np, "system": thesis_flc().system})
    out = capsys.readouterr().out
    assert out.count("normal True") == 3 and "normal False" not in out, out
    assert out.count("symmetric about 0: True") == 3, out


def _exercise_cells():
    """{id: {part: source}} of the exercise cells of every section notebook."""
    out = {}
    for p in section_notebooks():
        for c in nbformat.read(p, as_version=4).cells:
            meta = c.metadata.get("lynxlab_exercise", {})
            if meta.get("id", "").startswith("ex-"):
                out.setdefault(meta["id"], {})[meta["part"]] = c.source
    return out


def test_every_prompt_states_its_tolerance(references):
    """The prompt or the student's cell says how close an answer must be (issue 20 item 5):
    the tolerance check() applies, in the words check() uses (Chapters 2-6)."""
    from lynxlab.exercises.checks import tolerance_words

    cells = _exercise_cells()
    for k in (k for k in CHECKABLE if k.split("-")[1] in "23456"):
        ex, text = CATALOG[k], cells[k]["prompt"] + cells[k]["answer"]
        if ex.kind == "value":
            words = tolerance_words(ex, references[k])
            assert words in text or (k.startswith("ex-3-7") and f"±{ex.atol:.2g}" in text), \
                (k, words)
        elif ex.kind == "integer":
            assert "exact" in text or "whole number" in text, k
        else:
            assert "band" in text or "1e-6" in text, k


def test_variant_prompts_show_the_students_data():
    """Every exercise with variants has its data cell under the prompt and the prompt points
    to it; an exercise without variants has none."""
    from lynxlab.exercises.variants import VARIANTS

    cells = _exercise_cells()
    for k, parts in cells.items():
        assert ("data" in parts) == (k in VARIANTS), k
        if k in VARIANTS:
            assert "printed under this exercise" in parts["prompt"], k
            assert any(w in parts["prompt"] for w in ("unless your copy names a student",
                                                      "a student's copy has")), k


def test_showing_an_exercise_does_not_import_python_control():
    # python-control costs ~1 s to import, scipy.optimize ~0.3 s; a page that only shows an
    # exercise's data or checks an answer must not pay for them (chapter3_metrics and
    # chapter7 import them where they are used)
    import subprocess
    import sys

    code = ("import sys; from lynxlab.exercises.variants import variant; variant('ex-4-3-1');"
            " from lynxlab.exercises import check; check('ex-2-5-2', None);"
            " print('control' in sys.modules or 'scipy.optimize' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "False"


def test_lazy_page_data_are_the_gains_and_read_only():
    from lynxlab.exercises.chapter3 import _gains
    from lynxlab.exercises.variants import VARIANTS, student_data

    page = VARIANTS["ex-3-1-2"].page
    assert student_data("ex-3-1-2") == dict(zip(("Kp", "Ki", "Kd"), _gains(), strict=True))
    with pytest.raises(TypeError):
        page["Kp"] = 1.0
    got = student_data("ex-3-1-2")
    got["Kp"] = 1.0  # a copy: the page's data stay
    assert page["Kp"] == _gains()[0]
