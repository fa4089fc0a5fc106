"""The order of the book build's parallel read (.ci/jb_build.py), as plain functions.

Sphinx cuts the sorted documents into a few large chunks (sphinx.util.parallel.make_chunks:
~19 documents each here), one process per chunk, so Chapter 7's slow notebooks all landed
in one chunk and the build waited on one core for minutes (a forced build: read 329 s for
478 s of notebooks on 2 processes). Instead every notebook is a chunk of its own, the
slowest first (longest processing time first keeps both cores busy to the end: 240 s for
the same notebooks), and the cheap Markdown pages follow in chunks of four. The API pages
(autodoc: up to 2.5 s each) are slow documents too, each a chunk of its own in the same
order. A notebook's expected time is the one the last build recorded (exec_times.txt,
which jb_build.py writes), else SLOW_NOTEBOOKS' (a forced build on this 2-core machine),
else DEFAULT_NOTEBOOK_S; an API page's is AUTOMODULE_S per module it documents: it only
orders the work, nothing else depends on it.
"""

from __future__ import annotations

from pathlib import Path

SLOW_NOTEBOOKS = {
    # a forced build of this round's code on the quiet 2-core machine (exec_times.txt,
    # `python3 tasks.py book --force`, load ~1): every notebook of 4 s or more
    "book/07_beyond_the_thesis/06_coupled_dynamics": 18.0,
    "book/07_beyond_the_thesis/03_parameter_uncertainty": 14.7,
    "book/07_beyond_the_thesis/07_learned_rule_base": 12.0,
    "book/07_beyond_the_thesis/08_inference_and_defuzzification": 11.4,
    "book/07_beyond_the_thesis/09_driving_the_real_arm": 10.0,
    "book/05_fuzzy_supervisory_control/02_mimo_miso_and_gains": 6.2,
    "book/04_fuzzy_logic_control/03_thesis_flc": 5.6,
    "book/05_fuzzy_supervisory_control/01_structure_and_rules": 5.5,
    "book/06_results/04_complete_comparison": 5.0,
    "book/06_results/01_pid_independent_joint_control": 5.0,
    "book/03_pid_control/02_tuning_methods": 4.9,
    "book/06_results/02_flc_on_the_arm": 4.7,
    "book/02_kinematics_and_modelling/05_dc_motor": 4.7,
    "book/appendix_a_derivations/01_kinematics_derivations": 4.7,
    "book/03_pid_control/03_feedforward": 4.6,
    "book/07_beyond_the_thesis/04_takagi_sugeno": 4.4,
    "book/appendix_d_from_simulink/02_matlab_scripts": 4.0,
    "book/appendix_a_derivations/02_motor_derivations": 4.0,
    "book/07_beyond_the_thesis/05_sliding_mode": 4.0,
}
DEFAULT_NOTEBOOK_S = 3.0
OTHERS_PER_CHUNK = 4
#: expected read time of a Markdown page per ``automodule`` directive, s: the API pages run
#: autodoc (one page 0.3-2.5 s of CPU on the quiet machine, 16 s in all, the rest of the
#: Markdown ~2 s); read four to a chunk behind the notebooks, two such chunks were the
#: read's last 7-11 s
AUTOMODULE_S = 0.15
#: documents per chunk of the parallel write (.ci/jb_build.py: each chunk is one forked
#: worker; small chunks start the workers early and end them together)
WRITE_PER_CHUNK = 4


def recorded_times(outdir) -> dict:
    """docname -> seconds from the last build's exec_times.txt (empty if there is none)."""
    try:
        text = (Path(outdir).parent / "exec_times.txt").read_text()
    except OSError:
        return {}
    times = {}
    for line in text.splitlines()[1:]:
        parts = line.split()
        if len(parts) >= 4 and parts[1] == "s":
            try:
                times[parts[3]] = float(parts[0])
            except ValueError:
                pass
    return times


def _automodules(srcdir, docname) -> int:
    """How many ``automodule`` directives the Markdown page ``docname`` holds."""
    try:
        return (Path(srcdir) / f"{docname}.md").read_text().count("automodule::")
    except OSError:
        return 0


def read_order(docnames, srcdir, recorded=None) -> tuple:
    """``(the slow documents slowest first, the other documents)`` of a parallel read.

    The slow ones are the notebooks (each executes) and the API pages (each runs autodoc).
    """
    recorded = recorded or {}
    expected = {}
    for d in docnames:
        if (Path(srcdir) / f"{d}.ipynb").is_file():
            expected[d] = recorded.get(d, SLOW_NOTEBOOKS.get(d, DEFAULT_NOTEBOOK_S))
        elif (n := _automodules(srcdir, d)):
            expected[d] = AUTOMODULE_S * n
    slow = sorted(expected, key=expected.get, reverse=True)
    return slow, [d for d in docnames if d not in expected]


def chunks(docnames, srcdir, recorded=None, nproc: int = 2) -> list:
    """The read's chunks in the order to hand them to Sphinx's ParallelTasks.

    ParallelTasks starts the first ``nproc`` tasks at once, then the waiting ones
    last-added first (``dict.popitem``): the rest is handed over reversed, so that the
    tasks start in :func:`read_order`'s order.
    """
    slow, others = read_order(docnames, srcdir, recorded)
    # every slow document a chunk of its own, longest first (so the last to finish is a
    # short one), then the cheap Markdown pages in small chunks
    out = [[d] for d in slow] + [others[i:i + OTHERS_PER_CHUNK]
                                 for i in range(0, len(others), OTHERS_PER_CHUNK)]
    return out[:nproc] + out[nproc:][::-1]


def write_chunks(docnames, per_chunk: int = WRITE_PER_CHUNK) -> list:
    """The parallel write's chunks: the documents in their (sorted) order, a few each."""
    docnames = list(docnames)
    return [docnames[i:i + per_chunk] for i in range(0, len(docnames), per_chunk)]
