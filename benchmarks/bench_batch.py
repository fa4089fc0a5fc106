"""Batched runs (issue 15): cost per column, 1000-trial Monte Carlo, the 50 x 50 gain map.

* time per column of one ``simulate`` call with n identical-joint columns, n = 5, 50, 500,
  5000 (PID and FLC, 3 s at 1 kHz; goal: roughly constant per column, i.e. linear cost);
* :func:`lynxlab.robustness.monte_carlo` with 1000 five-joint trials of each of PID, FLC
  and FSC, 3 s at 1 kHz (goal: <= 10 s for the three together);
* :func:`lynxlab.tuning.gain_map` on a 50 x 50 grid (goal: <= 2 s).

Wall and CPU time are both printed (a shared machine inflates the wall time).

Run: ``OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_batch.py [--quick]``
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from _report import goal_line, load  # noqa: E402


def timed(fn):
    """``(result, wall s, cpu s)`` of one call."""
    w, c = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - w, time.process_time() - c


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="100 trials, n up to 500")
    a = ap.parse_args(argv)

    from lynxlab import ijc, robustness
    from lynxlab.engine import simulate
    from lynxlab.fuzzy import thesis_flc
    from lynxlab.motor import LYNX6_MOTORS
    from lynxlab.pid import PID
    from lynxlab.results import fsc_controller
    from lynxlab.tuning.gain_map import gain_map

    g = ijc.course_pid_gains()
    fsc_controller(LYNX6_MOTORS)  # Ziegler-Nichols design, outside the timings
    simulate(LYNX6_MOTORS[0], PID(1.0), 0.1, t_end=0.01)  # imports
    print(load())
    print("cost per column, one simulate call with n columns, 3 s at 1 kHz")
    per_col = {}
    for n in (5, 50, 500) if a.quick else (5, 50, 500, 5000):
        motors = [LYNX6_MOTORS[j % 5] for j in range(n)]
        ref = np.resize(np.deg2rad([90.0, 45.0, 30.0, 60.0, 20.0]), n)
        gains = [np.resize(x, n) for x in (g.Kp, g.Ki, g.Kd)]
        for name, make in (("PID", lambda gains=gains: PID(*gains)), ("FLC", thesis_flc)):
            _, w, c = timed(lambda make=make, motors=motors, ref=ref:
                            simulate(motors, make(), ref, t_end=3.0))
            per_col.setdefault(name, []).append(c / n)
            print(f"  n={n:5d} {name}: {w:7.2f} s wall {c:7.2f} s cpu  "
                  f"{1e3 * w / n:8.3f} ms/column wall {1e3 * c / n:8.3f} ms/column cpu")
    for name, cols in per_col.items():
        # linear cost: the per-column time at the largest n is no more than at n = 50
        goal_line(f"{name} cpu per column at n={(5, 50, 500, 5000)[len(cols) - 1]} / n=50",
                  cols[-1] / cols[1], "x", 1.0, note=load())

    trials = 100 if a.quick else 1000
    sets = robustness.perturbed_motors(spread=0.2, n_samples=trials, seed=2026)
    makers = {"PID": ijc.course_pid, "FLC": thesis_flc,
              "FSC": lambda: fsc_controller(LYNX6_MOTORS)}
    total_w = total_c = 0.0
    for name, make in makers.items():
        mc, w, c = timed(lambda make=make: robustness.monte_carlo(make, sets, t_end=3.0))
        total_w += w
        total_c += c
        print(f"  Monte Carlo {name}: {trials} trials, {w:.2f} s wall, {c:.2f} s cpu "
              f"({int(mc.stable.sum())} stable)")
    # issue 23's goal is the three together (1000 trials x 3 <= 10 s); each controller's own
    # time is printed above, not held to an even third (the FLC does the most work per sample)
    goal_line(f"Monte Carlo {trials} trials x 3 controllers (wall)", total_w, "s", 10.0,
              note=f"cpu {total_c:.1f} s; {load()}")

    gm, w, c = timed(lambda: gain_map(LYNX6_MOTORS[0], np.linspace(1.0, 120.0, 50),
                                      np.linspace(0.0, 0.5, 50), Ki=float(g.Ki[0])))
    print(f"  gain map 50 x 50: {w:.2f} s wall, {c:.2f} s cpu "
          f"({int(gm.sampled_stable.sum())} cells run)")
    goal_line("gain map 50 x 50 (wall)", w, "s", 2.0, note=f"cpu {c:.2f} s; {load()}")


if __name__ == "__main__":
    main()
