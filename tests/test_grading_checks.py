"""check() on the answers that used to fool or crash it: complex numbers, integers beyond the
float range, 1e308; tolerances stated and never stricter than the digits the page prints;
factor diagnoses only for the factors the catalog lists for the exercise."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lynxlab.exercises import CATALOG, check
from lynxlab.exercises.checks import judge

CHECKABLE = sorted(k for k, ex in CATALOG.items() if ex.checkable)
VALUES = sorted(k for k, ex in CATALOG.items() if ex.kind == "value")


@pytest.fixture(scope="module")
def references():
    return {k: CATALOG[k].solution() for k in CHECKABLE}


def test_complex_answers_are_not_real_numbers(references):
    """solution() + 1j used to be accepted by 62 of 63 checkable exercises."""
    for k in CHECKABLE:
        r = check(k, np.asarray(references[k], dtype=float) + 1j)
        assert not r.ok, (k, str(r))
        assert "not a real number" in r.message, (k, r.message)
        # the grader sees the same: the saved answer keeps the imaginary part
        again = judge(CATALOG[k], json.loads(json.dumps(r.answer)))
        assert not again.ok and "not a real number" in again.message, (k, again.message)


def test_huge_integers_and_1e308_get_a_clear_message():
    for k in CHECKABLE:
        r = check(k, 10**400)
        assert not r.ok and "float range" in r.message, (k, r.message)
        json.dumps(r.answer)  # the record stays small and valid JSON
        assert len(json.dumps(r.answer)) < 100
    for k in VALUES:
        r = check(k, 1e308)
        assert not r.ok and "inf" not in r.message and "nan" not in r.message, (k, r.message)


def test_the_digits_the_page_prints_are_accepted():
    assert check("ex-4-1-1", [0.47, 0.53, 0]).ok
    assert check("ex-2-5-2", 3.12).ok
    r = check("ex-2-5-2", 3.1)
    assert not r.ok and "right to 2 digits; the page asks for 3" in r.message, r.message


def test_every_value_message_states_the_tolerance(references):
    for k in VALUES:
        ref = np.asarray(references[k], dtype=float)
        for answer in (ref, 1.5 * ref + 1.0):
            r = check(k, answer)
            assert "accepted within" in r.message, (k, r.message)


def test_factors_only_where_the_catalog_lists_them():
    r = check("ex-5-2-2", 0.25 * 57.908)
    assert not r.ok and "factor" not in r.message, r.message
    for k in VALUES:
        ex = CATALOG[k]
        listed = {f for f, _ in ex.all_factors}
        ref = np.asarray(ex.solution(), dtype=float)
        if np.max(np.abs(ref)) == 0:
            continue
        for f in (2.0, np.pi, 1000.0):
            msg = check(k, f * ref).message
            if f not in listed:
                assert "off by" not in msg, (k, f, msg)


def _round_sig(a, digits):
    a = np.asarray(a, dtype=float)
    scale = np.max(np.abs(a))
    if scale == 0:
        return a
    step = 10.0 ** (np.floor(np.log10(scale)) - digits + 1)
    return np.round(a / step) * step


def test_the_digits_asked_for_are_always_enough(references):
    """An answer rounded to the digits the exercise asks for is accepted, for every value
    exercise (the tolerance is never stricter than the page's digits)."""
    for k in VALUES:
        ex = CATALOG[k]
        r = check(k, _round_sig(references[k], ex.digits))
        assert r.ok, (k, str(r))


def test_every_answer_cell_states_its_tolerance(references):
    import re
    from pathlib import Path

    import nbformat

    from lynxlab.exercises.checks import tolerance_words

    root = Path(__file__).resolve().parents[1]
    for k in VALUES:
        ex = CATALOG[k]
        if not re.match(r"book/0[2-5]_", ex.notebook) or ex.notebook.endswith("07_gain_map.ipynb"):
            continue
        nb = nbformat.read(root / ex.notebook, as_version=4)
        cell = next(c for c in nb.cells if c.metadata.get("lynxlab_exercise") ==
                    {"id": k, "part": "answer"})
        assert f"({tolerance_words(ex, references[k])})" in cell.source, (k, cell.source)


# --- derivation exercises that take a formula ----------------------------------------------

FORMULA_CASES = [
    # (exercise, right formula, wrong formula, equal only at some points)
    ("ex-2-5-1", "(R_a*B_m + K_t*K_b)/(J_m*L_a)", "(K_t*K_b)/(J_m*L_a)",
     "(R_a*B_m + K_t^2)/(J_m*L_a)"),
    ("ex-2-5-2", "K_t/(R_a*B_m + K_t*K_b)", "1/K_b", "Kt/(Ra*Bm + Kt**2)"),
    ("ex-3-2-1", "(L_a*B_m + J_m*R_a)*(R_a*B_m + K_t*K_b)/(J_m*L_a*K_t)",
     "(L_a*B_m + J_m*R_a)*(R_a*B_m + K_t*K_b)/(J_m*L_a)",
     "(L_a*B_m + J_m*R_a)*(R_a*B_m + K_t^2)/(J_m*L_a*K_t)"),
    ("ex-3-3-1", "R_a/(gr*K_t)", "L_a/(gr*K_t)", "R_a/(gr*K_t)*Max(1, R_a/2)"),
]


@pytest.mark.parametrize(("ex_id", "right", "wrong", "somewhere"), FORMULA_CASES)
def test_formulas_are_checked_symbolically(ex_id, right, wrong, somewhere):
    """A formula is right when simplify(answer - derivation) == 0, whether typed as a string
    or built with sympy (its own symbols, without assumptions); a formula equal to the
    derivation only at some points (Table 2.2's data have K_b = K_t) is told so."""
    import sympy as sp

    r = check(ex_id, right)
    assert r.ok and "simplify" in r.message, str(r)
    names = {n: sp.Symbol(n) for n in ("R_a", "L_a", "J_m", "B_m", "K_t", "K_b", "gr")}
    assert check(ex_id, sp.sympify(right, locals=names)).ok
    w = check(ex_id, wrong)
    assert not w.ok and "not the derived formula" in w.message, str(w)
    assert "K_" not in w.message  # no expression that would give the reference away
    p = check(ex_id, somewhere)
    assert not p.ok and "equal at some points only, not identically" in p.message, str(p)
    # the number still works, and the grader judges the saved string as check() did
    assert check(ex_id, CATALOG[ex_id].solution()).ok
    assert judge(CATALOG[ex_id], json.loads(json.dumps(r.answer))).ok
    assert not judge(CATALOG[ex_id], json.loads(json.dumps(p.answer))).ok


HOSTILE = ["__import__('os').system('echo pwned')", "R_a.__class__", "().__class__",
           "K_t; import os", "lambda: 1", "open('/etc/passwd')", "eval('1')", "R_a if 1 else 0",
           "[R_a for R_a in (1,)]", "'text'", "R_a" * 200, "exec", "K_t @ K_t", "R_a = 1",
           "(" * 300, "K_t ** ** 2", "globals()"]


@pytest.mark.parametrize("text", HOSTILE)
def test_hostile_formula_strings_are_refused_cleanly(text, capfd):
    r = check("ex-2-5-2", text)
    assert not r.ok and r.status == "not yet"
    assert "cannot be read" in r.message, r.message
    assert "pwned" not in capfd.readouterr().out


def test_parse_formula_refuses_before_sympy_sees_the_text(monkeypatch):
    from sympy.parsing import sympy_parser

    from lynxlab.exercises.formulas import FORMULAS, parse_formula

    seen = []
    real = sympy_parser.parse_expr
    monkeypatch.setattr(sympy_parser, "parse_expr", lambda *a, **k: seen.append(a) or
                        real(*a, **k))
    names = FORMULAS["ex-2-5-2"].symbols()
    with pytest.raises(ValueError, match="not allowed"):
        parse_formula("__import__('os')", names)
    assert seen == []
    assert parse_formula("K_t/(R_a*B_m + K_t*K_b)", names) == FORMULAS["ex-2-5-2"].expression()
    with pytest.raises(TypeError, match="text"):
        parse_formula(3, names)


def test_formulas_are_the_package_derivation_of_the_page_numbers():
    """Each formula, evaluated on Table 2.2's data, gives the exercise's page reference."""
    from lynxlab.exercises.formulas import FORMULAS, _motor_values

    for ex_id, f in FORMULAS.items():
        value = float(f.expression().subs(_motor_values()))
        assert value == pytest.approx(float(CATALOG[ex_id].solution()), rel=1e-9), ex_id


def test_assessment_mode_records_a_formula_without_judging_it():
    from lynxlab.exercises import mode

    with mode.session(mode="assessment", student="s-001"):
        r = check("ex-2-5-2", "K_t/(R_a*B_m + K_t*K_b)")
        assert r.status == "recorded" and "formula" in r.message
        bad = check("ex-2-5-2", "__import__('os')")
        assert bad.status == "not yet" and "cannot be read" in bad.message
