"""Per-student variants: two students get different numbers, each one's right answer fails
for the other, in check() and in the grader; the page's data give the page's reference."""

from __future__ import annotations

from pathlib import Path

import nbformat
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lynxlab.exercises import CATALOG, check, mode, set_student
from lynxlab.exercises.assignment import Assignment
from lynxlab.exercises.grading import grade_folder
from lynxlab.exercises.release import release
from lynxlab.exercises.variants import NO_VARIANT, VARIANTS, reference_for, student_data, variant

ROOT = Path(__file__).resolve().parents[1]


CH2_6 = sorted(k for k, ex in CATALOG.items() if ex.checkable and k.split("-")[1] in "23456")
VALUE_VARIANTS = sorted(k for k in VARIANTS if CATALOG[k].kind != "design")
DESIGN_VARIANTS = sorted(k for k in VARIANTS if CATALOG[k].kind == "design")
BANDS = sorted(k for k in DESIGN_VARIANTS if "design" in VARIANTS[k].hidden)


def test_every_checkable_exercise_of_chapters_2_to_6_has_a_variant_or_a_reason():
    """A value or design exercise of Chapters 2-6 has per-student data, or its catalog entry
    says why not (issue 20: 'at least the value and design exercises of Chapters 2-6')."""
    for k in CH2_6:
        ex = CATALOG[k]
        assert (k in VARIANTS) != bool(ex.fixed), (k, ex.fixed)
        assert k in VARIANTS or len(ex.fixed) > 30, k
    assert set(NO_VARIANT) == {k for k in CH2_6 if k not in VARIANTS}
    assert set(BANDS) == {"ex-3-5-1", "ex-4-5-1", "ex-5-3-1"}
    assert {k for k in CH2_6 if CATALOG[k].kind == "design"} <= set(VARIANTS)
    assert len(VARIANTS) >= 25 and {k.split("-")[1] for k in VARIANTS} == set("23456")


@pytest.mark.parametrize("ex_id", VALUE_VARIANTS)
def test_two_students_two_answers(ex_id):
    ex = CATALOG[ex_id]
    page = np.asarray(ex.solution(), dtype=float)
    assert np.allclose(reference_for(ex_id, None), page)
    assert np.allclose(ex.solution(**student_data(ex_id, None)), page)
    a, b = (np.asarray(reference_for(ex_id, s), dtype=float) for s in ("s-001", "s-002"))
    assert student_data(ex_id, "s-001") != student_data(ex_id, "s-002")
    assert student_data(ex_id, "s-001") == student_data(ex_id, "s-001")  # deterministic
    with mode.session(student="s-001"):
        assert check(ex_id, a).ok and not check(ex_id, b).ok
        # the page's printed reference does not answer the student's variant
        assert not check(ex_id, page).ok
        assert "s-001" in str(variant(ex_id))
    with mode.session(student="s-002"):
        assert check(ex_id, b).ok and not check(ex_id, a).ok and not check(ex_id, page).ok
    set_student(None)
    assert check(ex_id, page).ok
    assert "page's data" in str(variant(ex_id))


def test_a_pose_of_ones_own_for_the_branch_design():
    """ex-2-2-1: each student's pose is given by angles beyond a limit (so they are not an
    answer); a branch inside the limits reaches it, and fails the other student's pose."""
    ex = CATALOG["ex-2-2-1"]
    q = {s: student_data("ex-2-2-1", s)["q_deg"] for s in ("s-001", "s-002")}
    branch = {s: ex.solution(q_deg=q[s]) for s in q}
    for me, other in (("s-001", "s-002"), ("s-002", "s-001")):
        with mode.session(student=me):
            assert check("ex-2-2-1", branch[me]).ok
            assert not check("ex-2-2-1", branch[other]).ok
            own = check("ex-2-2-1", np.radians(q[me]))
            assert not own.ok and "limit" in own.message
    set_student(None)


@pytest.mark.parametrize("ex_id", BANDS)
def test_design_bands_are_attainable_and_apart(ex_id):
    """Each student's band (overshoot in [a, b] %, rise time in [c, d] s) holds a design the
    package computed and ran for that student; one student's design fails the other's band;
    the page's design meets the page's spec but not a student's band; the band shows in the
    prompt's data cell, the design it was drawn around does not."""
    ex = CATALOG[ex_id]
    bands = {s: {k: v for k, v in student_data(ex_id, s).items() if k != "design"}
             for s in ("s-001", "s-002")}
    assert bands["s-001"] != bands["s-002"]
    for band in bands.values():
        (o_lo, o_hi), (r_lo, r_hi) = band["overshoot_pct"], band["rise_time"]
        assert 0 <= o_lo < o_hi <= o_lo + 1.2 and 0 < r_lo < r_hi < 1.07 * r_lo
    design = {s: ex.solution(**student_data(ex_id, s)) for s in bands}
    page_design = ex.solution()
    for me, other in (("s-001", "s-002"), ("s-002", "s-001")):
        with mode.session(student=me):
            mine = check(ex_id, design[me])
            assert mine.ok, str(mine)
            assert not check(ex_id, design[other]).ok
            assert not check(ex_id, page_design).ok
            shown = str(variant(ex_id))
            assert "overshoot_pct = [" in shown and "rise_time = [" in shown
            assert "design" not in shown
    set_student(None)
    assert check(ex_id, page_design).ok


def test_the_page_data_cell_shows_the_page_spec():
    set_student(None)
    shown = str(variant("ex-3-5-1"))
    assert "overshoot_pct = [0, 5] %" in shown and "rise_time = [0, 0.04] s" in shown


def test_the_grader_uses_the_released_students_data(tmp_path):
    nb = "book/02_kinematics_and_modelling/05_dc_motor.ipynb"
    assignment = Assignment("v", "variants", {nb: {"ex-2-5-2": 1.0, "ex-2-5-4": 1.0}})
    paths = release(assignment, tmp_path / "out", students=["s-001", "s-002"])
    sub = tmp_path / "sub"
    sub.mkdir()
    mine = {"s-001": {k: reference_for(k, "s-001") for k in ("ex-2-5-2", "ex-2-5-4")}}
    for p in paths:
        who = p.parent.name
        notebook = nbformat.read(p, as_version=4)
        with mode.session(mode="assessment", student=who):
            for c in notebook.cells:
                meta = c.metadata.get("lynxlab_exercise", {})
                if c.cell_type == "code" and meta.get("part") == "answer":
                    # both hand in s-001's right numbers: s-002 copied them
                    r = check(meta["id"], mine["s-001"][meta["id"]])
                    c.outputs = [nbformat.from_dict(r.display_output())]
        nbformat.write(notebook, sub / f"{who}.ipynb")
    rows = grade_folder(sub, assignment)
    got = {(r.student_id, r.exercise_id): r.result for r in rows}
    assert got == {("s-001", "ex-2-5-2"): "pass", ("s-001", "ex-2-5-4"): "pass",
                   ("s-002", "ex-2-5-2"): "fail", ("s-002", "ex-2-5-4"): "fail"}


def test_bad_student_ids_are_refused():
    for bad in ("", "a b", "x" * 101, 3, "../etc"):
        with pytest.raises(ValueError, match="student"):
            set_student(bad)
    with pytest.raises(ValueError, match="exercise_id"):
        variant("ex-3-6-1")


def test_the_roster_wins_over_a_forged_student_id(tmp_path):
    """A notebook whose metadata names another student is graded as the roster's student,
    with that student's data, and the conflict is an error row."""
    nb = "book/02_kinematics_and_modelling/05_dc_motor.ipynb"
    assignment = Assignment("v", "variants", {nb: {"ex-2-5-4": 1.0}})
    (path,) = release(assignment, tmp_path / "out", students=["s-002"])
    notebook = nbformat.read(path, as_version=4)
    notebook.metadata["lynxlab"]["student"] = "s-001"  # s-002 claims s-001's data
    for c in notebook.cells:
        if c.metadata.get("lynxlab_exercise") == {"id": "ex-2-5-4", "part": "answer"}:
            r = check("ex-2-5-4", reference_for("ex-2-5-4", "s-001"))
            c.outputs = [nbformat.from_dict(r.display_output())]
    (tmp_path / "sub").mkdir()
    nbformat.write(notebook, tmp_path / "sub" / "x.ipynb")
    rows = grade_folder(tmp_path / "sub", assignment, roster={"x.ipynb": "s-002"})
    assert [(r.student_id, r.result) for r in rows] == [("s-002", "error"), ("s-002", "fail")]
    assert "roster" in rows[0].message


def test_joint_1_alone_is_the_five_joint_runs_joint_1():
    """ex-3-4-1's variant runs joint 1 alone: with kp_scale = 1 that run gives the page's
    five-joint figure (the loops of independent joint control do not interact)."""
    from lynxlab.exercises.chapter3 import _ijc_overshoot_scaled, ijc_overshoot

    assert _ijc_overshoot_scaled(1.0) == pytest.approx(ijc_overshoot(1.0), rel=1e-9)
    assert ijc_overshoot(1.3) > ijc_overshoot(1.0) > ijc_overshoot(0.7)


def test_joint_1_alone_gives_the_chapters_flc_and_pid_overshoots():
    """ex-6-2-2's variant runs joint 1 alone to another target: at the chapter's 120° that
    run gives the five-joint studies' figures; the FLC's overshoot changes with the step."""
    from lynxlab.exercises.chapter6 import _joint1_overshoots
    from lynxlab.exercises.runs import flc_metrics, pid_metrics

    flc, pid = _joint1_overshoots(120.0)
    assert flc == pytest.approx(flc_metrics()[0].overshoot_pct, rel=1e-9)
    assert pid == pytest.approx(pid_metrics()[0].overshoot_pct, rel=1e-9)
    assert abs(_joint1_overshoots(90.0)[0] - flc) > 1.0


def test_each_overshoot_bound_of_ex_3_7_1_gives_its_own_grid_kp():
    """The grid is coarse: a bound between the same two grid overshoots gives the same Kp,
    so the drawn bounds must each land on another grid point (and none on the page's)."""
    from lynxlab.exercises.chapter3_gain_map import row_limit

    bounds = {student_data("ex-3-7-1", f"s-{i:03d}")["threshold"] for i in range(40)}
    kps = [row_limit(b)[0] for b in sorted(bounds | {20.0})]
    assert len(set(kps)) == len(kps) and len(bounds) >= 6


def test_the_worked_example_exercises_share_one_students_inputs():
    """ex-4-2-2 and ex-4-2-3 build on ex-4-2-1's memberships: one student gets the same
    inputs in all three, and the page's are the thesis's (its four rules fire for all)."""
    from lynxlab import thesis

    for s in ("s-001", "s-002", "s-003"):
        data = {k: student_data(k, s) for k in ("ex-4-2-1", "ex-4-2-2", "ex-4-2-3")}
        assert len({tuple(sorted(d.items())) for d in data.values()}) == 1
        a2, a3, b2, b3 = reference_for("ex-4-2-1", s)
        assert min(a2, a3, b2, b3) > 0  # the same four rules fire
    assert student_data("ex-4-2-1", None) == {"x1": thesis.SECTION_4_3_3["x1"],
                                              "x2": thesis.SECTION_4_3_3["x2"]}


def test_the_grader_judges_a_design_against_the_students_band(tmp_path):
    """Two released copies of ex-3-5-1; both hand in s-001's design: the grader passes it
    for s-001 and fails it for s-002 (whose band it misses)."""
    nb = "book/03_pid_control/05_live_pid_tuner.ipynb"
    assignment = Assignment("b", "bands", {nb: {"ex-3-5-1": 2.0}})
    paths = release(assignment, tmp_path / "out", students=["s-001", "s-002"])
    design = CATALOG["ex-3-5-1"].solution(**student_data("ex-3-5-1", "s-001"))
    (tmp_path / "sub").mkdir()
    for p in paths:
        who = p.parent.name
        notebook = nbformat.read(p, as_version=4)
        with mode.session(mode="assessment", student=who):
            for c in notebook.cells:
                if c.metadata.get("lynxlab_exercise") == {"id": "ex-3-5-1", "part": "answer"}:
                    c.outputs = [nbformat.from_dict(check("ex-3-5-1", design).display_output())]
        nbformat.write(notebook, tmp_path / "sub" / f"{who}.ipynb")
    rows = grade_folder(tmp_path / "sub", assignment)
    assert {(r.student_id, r.result) for r in rows} == {("s-001", "pass"), ("s-002", "fail")}


@settings(max_examples=15, deadline=None, derandomize=True)
@given(student=st.from_regex(r"[a-z][a-z0-9-]{0,15}", fullmatch=True))
def test_any_student_gets_data_whose_reference_passes(student):
    """For any student id, the drawn data are the student's alone (deterministic) and the
    package's reference for them passes check() in that student's session."""
    for ex_id in ("ex-2-5-2", "ex-3-1-2", "ex-4-2-1", "ex-6-4-1"):
        assert student_data(ex_id, student) == student_data(ex_id, student)
        with mode.session(student=student):
            assert check(ex_id, reference_for(ex_id, student)).ok
