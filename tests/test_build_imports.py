"""What a book page pays before its first cell's own work (issue 23, per-notebook overhead).

Each of the book's notebooks starts a kernel and imports the exercise checker
(``from lynxlab.exercises import check``). Importing it must not pull in python-control
(with scipy.signal and scipy.stats, ~1 s of CPU per kernel on the 2-core machine): the
checker needs it only inside the one function that builds a transfer function.
"""

from __future__ import annotations

import subprocess
import sys


def _loaded_after(statement: str, modules: tuple) -> list:
    code = (f"import sys; {statement}; "
            f"print([m for m in {modules!r} if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    return eval(out.stdout.strip().splitlines()[-1])  # a printed list of str


def test_exercise_checker_import_leaves_out_python_control():
    assert _loaded_after("from lynxlab.exercises import check", ("control",)) == []


def test_the_checker_still_answers_what_needs_python_control():
    # the dominant pole of Section 3.5 is computed with python-control, imported on use
    from lynxlab.exercises import chapter3_metrics

    p = chapter3_metrics.dominant_pair()
    assert isinstance(p, complex) and p.imag > 0 and p.real < 0
