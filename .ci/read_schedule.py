"""The order of the book build's parallel read (.ci/jb_build.py), as plain functions.

Sphinx cuts the sorted documents into a few large chunks (sphinx.util.parallel.make_chunks:
~19 documents each here), one process per chunk, so Chapter 7's slow notebooks all landed
in one chunk and the build waited on one core for minutes (a forced build: read 329 s for
478 s of notebooks on 2 processes). Instead every notebook is a chunk of its own, the
slowest first (longest processing time first keeps both cores busy to the end: 240 s for
the same notebooks), and the cheap Markdown pages follow in chunks of four. A notebook's
expected time is the one the last build recorded (exec_times.txt, which jb_build.py
writes), else SLOW_NOTEBOOKS' (a forced build on this 2-core machine), else
DEFAULT_NOTEBOOK_S: it only orders the work, nothing else depends on it.
"""

from __future__ import annotations

from pathlib import Path

SLOW_NOTEBOOKS = {
    # the forced CI build of the last landing (load ~5), 7.7 and 7.8 scaled by this round's
    # cuts of their CPU (learned rules 50.6 -> 30.3 s, inference 26.0 -> 19.4 s)
    "book/07_beyond_the_thesis/03_parameter_uncertainty": 34.7,
    "book/07_beyond_the_thesis/06_coupled_dynamics": 33.6,
    "book/07_beyond_the_thesis/07_learned_rule_base": 28.2,
    "book/03_pid_control/03_feedforward": 21.7,
    "book/appendix_a_derivations/01_kinematics_derivations": 17.8,
    "book/04_fuzzy_logic_control/03_thesis_flc": 16.3,
    "book/07_beyond_the_thesis/08_inference_and_defuzzification": 16.1,
    "book/07_beyond_the_thesis/09_driving_the_real_arm": 14.4,
    "book/07_beyond_the_thesis/01_smooth_trajectories": 14.1,
    "book/02_kinematics_and_modelling/03_workspace_and_jacobian": 13.6,
}
DEFAULT_NOTEBOOK_S = 8.0
OTHERS_PER_CHUNK = 4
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


def read_order(docnames, srcdir, recorded=None) -> tuple:
    """``(notebooks slowest first, the other documents)`` of a parallel read."""
    recorded = recorded or {}
    notebooks = [d for d in docnames if (Path(srcdir) / f"{d}.ipynb").is_file()]
    nb = set(notebooks)

    def expected(d):
        return recorded.get(d, SLOW_NOTEBOOKS.get(d, DEFAULT_NOTEBOOK_S))

    notebooks.sort(key=expected, reverse=True)
    return notebooks, [d for d in docnames if d not in nb]


def chunks(docnames, srcdir, recorded=None, nproc: int = 2) -> list:
    """The read's chunks in the order to hand them to Sphinx's ParallelTasks.

    ParallelTasks starts the first ``nproc`` tasks at once, then the waiting ones
    last-added first (``dict.popitem``): the rest is handed over reversed, so that the
    tasks start in :func:`read_order`'s order.
    """
    notebooks, others = read_order(docnames, srcdir, recorded)
    # the Markdown pages (the API pages run autodoc) come last, in small chunks, so the
    # last chunk to finish is a short one
    out = [[d] for d in notebooks] + [others[i:i + OTHERS_PER_CHUNK]
                                      for i in range(0, len(others), OTHERS_PER_CHUNK)]
    return out[:nproc] + out[nproc:][::-1]


def write_chunks(docnames, per_chunk: int = WRITE_PER_CHUNK) -> list:
    """The parallel write's chunks: the documents in their (sorted) order, a few each."""
    docnames = list(docnames)
    return [docnames[i:i + per_chunk] for i in range(0, len(docnames), per_chunk)]
