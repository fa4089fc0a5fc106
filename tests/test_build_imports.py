"""What a book page pays before its first cell's own work (issue 23, per-notebook overhead).

Each of the book's notebooks starts a kernel and imports the exercise checker
(``from lynxlab.exercises import check``). Importing it must not pull in python-control
(with scipy.signal and scipy.stats) or scipy.optimize: 0.75-1.85 s of CPU per kernel
instead of 0.25 s on the 2-core machine. The checker needs them only inside the two
functions that build a transfer function or find a root.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np


def _loaded_after(statement: str, modules: tuple) -> list:
    code = (f"import sys; {statement}; "
            f"print([m for m in {modules!r} if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    return eval(out.stdout.strip().splitlines()[-1])  # a printed list of str


HEAVY = ("control", "scipy", "sympy", "skfuzzy", "meshcat", "ipywidgets", "matplotlib")


def test_exercise_checker_import_leaves_out_the_heavy_libraries():
    assert _loaded_after("from lynxlab.exercises import check", HEAVY) == []


def test_the_checker_still_answers_what_needs_python_control():
    # the dominant pole of Section 3.5 is computed with python-control, imported on use
    from lynxlab.exercises import chapter3_metrics

    p = chapter3_metrics.dominant_pair()
    assert isinstance(p, complex) and p.imag > 0 and p.real < 0
    # and Section 7.5's settling time on the sliding surface with scipy's brentq
    from lynxlab.exercises import chapter7

    t = chapter7._settle_on_surface()
    lam = chapter7._LAM
    assert 0 < t < 1 and abs((1 + lam * t) * np.exp(-lam * t) - 0.02) < 1e-9
