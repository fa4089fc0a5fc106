"""The one line format of every benchmark result beside its goal (issue 15).

Each ``bench_*.py`` prints its detail as it likes and, for every number that has a goal,
one line made by :func:`goal_line`::

    GOAL | <what> | <value> <unit> | goal <op> <goal> <unit> | met | <note>; load ...

(``NOT met`` when missed: ``python3 tasks.py bench`` then exits non-zero.)

``python3 tasks.py bench`` runs the scripts and gathers these lines into one table at the
end (:func:`parse`). Not part of the package: the benchmarks' own helper.
"""

from __future__ import annotations

import os
import time

PREFIX = "GOAL |"
#: iterations of :func:`host_ms`'s loop
PROBE_N = 200_000


def host_ms() -> float:
    """How long this machine takes, now, for a fixed pure-Python loop (ms per 10^6
    iterations, the best of three): the host's own speed beside the load average.

    The load counts this machine's runnable processes only. On the 2-core VM the same loop
    took 1.24 to 2.35 s per 10^7 iterations within one minute at load ~1 (the host's
    other tenants, its clock), and the tuner lines moved with it by up to 2x: a line read
    beside this number says whether it was measured on a fast or a slow host.
    """
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        s = 0
        for i in range(PROBE_N):
            s += i * i
        best = min(best, time.perf_counter() - t0)
    return best * 1e3 * (1_000_000 / PROBE_N)


def load() -> str:
    """The 1-minute load average, the core count and :func:`host_ms`, for the record
    beside the numbers."""
    return (f"load {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores, "
            f"host {host_ms():.0f} ms/1e6 loop")


def goal_line(what: str, value: float, unit: str, goal: float, *, at_most: bool = True,
              note: str = "") -> str:
    """Print (and return) one result line; ``at_most``: lower is better (else higher).

    Parameters
    ----------
    what : str
        What was measured.
    value, goal : float
        The measurement and its goal, in ``unit``.
    unit : str
        Unit of both.
    at_most : bool
        The goal is an upper bound (times) rather than a lower one (speed-ups).
    note : str
        Anything the reader needs beside the number. The machine's load (:func:`load`) is
        added to it when it does not say it already: every goal line carries the load it
        was measured at.
    """
    if "load " not in note:
        note = f"{note}; {load()}" if note else load()
    met = value <= goal if at_most else value >= goal
    op = "<=" if at_most else ">="
    line = (f"{PREFIX} {what} | {value:.4g} {unit} | goal {op} {goal:g} {unit} | "
            f"{'met' if met else 'NOT met'}" + (f" | {note}" if note else ""))
    print(line, flush=True)
    return line


def parse(text: str) -> list[list[str]]:
    """The goal lines of a benchmark's output, each split into its fields."""
    return [[f.strip() for f in ln[len(PREFIX):].split("|")] for ln in text.splitlines()
            if ln.startswith(PREFIX)]
