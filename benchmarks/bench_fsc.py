"""Benchmark: five-joint fuzzy supervisory PID, 3 s at 1 kHz (issue 6).

Prints, for one run of each:

* simulated time / wall time of the FSC on the tabulated fast path
  (``FuzzySupervisoryPID(fast=16)``, the default), the table build timed apart;
* the same with the exact Mamdani system called at every sample (``fast=None``);
* the same supervisor driven through ``skfuzzy.control`` once per sample and
  joint -- timed over a short stretch (``--sk-samples``, default 20 samples) and
  extrapolated linearly to the 3001 samples of the run (printed as such);
* for context, the engine with a null controller and with a fixed PID: the
  floor that any controller sits on.

Run:  .venv/bin/python benchmarks/bench_fsc.py [--sk-samples N]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from _report import goal_line, load


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def _cpu(fn):
    """CPU seconds of ``fn()`` (steadier than wall time on a shared machine)."""
    c0 = time.process_time()
    fn()
    return time.process_time() - c0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=3.0)
    ap.add_argument("--dt", type=float, default=1e-3)
    ap.add_argument("--sk-samples", type=int, default=20)
    a = ap.parse_args(argv)

    from lynxlab.ijc import course_pid, run_ijc
    from lynxlab.motor import LYNX6_MOTORS
    from lynxlab.results import fsc_ranges
    from lynxlab.supervisory import FuzzySupervisor, FuzzySupervisoryPID

    T, dt = a.t_end, a.dt
    n_samples = int(round(T / dt)) + 1
    ranges = fsc_ranges(LYNX6_MOTORS)
    sup = FuzzySupervisor()
    print(f"five joints, {T:g} s at {1 / dt:g} Hz = {n_samples} samples")

    class Null:
        def reset(self, n):
            self.z = np.zeros(n)

        def step(self, r, y, dt):
            return self.z

    run_ijc(Null(), t_end=0.01, dt=dt)  # warm up (imports, ZOH)
    _, w_null = _timed(lambda: run_ijc(Null(), t_end=T, dt=dt))
    print(f"engine, null controller : {w_null:7.3f} s wall  -> {T / w_null:7.1f}x real time")
    pid = course_pid()  # the root-locus design runs here, outside the timing
    _, w = _timed(lambda: run_ijc(pid, t_end=T, dt=dt))
    print(f"engine, fixed PID       : {w:7.3f} s wall  -> {T / w:7.1f}x real time")

    table, w_build = _timed(lambda: sup.lookup(16))
    fsc = FuzzySupervisoryPID(ranges["Kp"], ranges["Ki"], ranges["Kd"], supervisor=sup)
    res, w_fast = _timed(lambda: run_ijc(fsc, t_end=T, dt=dt))
    assert res.stable, res.reason
    print(f"FSC, table fast path    : {w_fast:7.3f} s wall  -> {T / w_fast:7.1f}x real time "
          f"(table build {w_build:.2f} s, once per supervisor; max |table - exact| "
          f"{table.max_error(1000).max():.1e})")
    w_best = min([w_fast] + [_timed(lambda: run_ijc(fsc, t_end=T, dt=dt))[1] for _ in range(2)])
    c_best = min(_cpu(lambda: run_ijc(fsc, t_end=T, dt=dt)) for _ in range(3))
    goal_line("five-joint FSC, x real time (best of 3)", T / w_best, "x", 50.0, at_most=False,
              note=f"CPU time {T / c_best:.1f}x; {load()}")

    fsc_x = FuzzySupervisoryPID(ranges["Kp"], ranges["Ki"], ranges["Kd"], supervisor=sup,
                                fast=None)
    res_x, w_exact = _timed(lambda: run_ijc(fsc_x, t_end=T, dt=dt))
    dev = np.degrees(np.max(np.abs(res_x.theta - res.theta)))
    print(f"FSC, exact Mamdani      : {w_exact:7.3f} s wall  -> {T / w_exact:7.2f}x real time "
          f"(max |theta_exact - theta_table| = {dev:.2e} deg)")

    ev, w_skbuild = _timed(lambda: sup.skfuzzy_evaluator())
    m = max(2, int(a.sk_samples))
    fsc_sk = FuzzySupervisoryPID(ranges["Kp"], ranges["Ki"], ranges["Kd"], supervisor=sup,
                                 evaluator=ev)
    T_sk = (m - 1) * dt
    res_sk, w_sk = _timed(lambda: run_ijc(fsc_sk, t_end=T_sk, dt=dt))
    w_sk_full = w_sk / m * n_samples
    dev_sk = np.degrees(np.max(np.abs(res_sk.theta - res.theta[:m])))
    print(f"FSC, skfuzzy.control    : {w_sk:7.3f} s for {m} samples (x5 joints = {5 * m} "
          f"compute() calls; ControlSystem build {w_skbuild:.1f} s)")
    print(f"                          extrapolated to {n_samples} samples: {w_sk_full:7.1f} s "
          f"-> {T / w_sk_full:.4f}x real time (max |theta_sk - theta_table| over the "
          f"stretch {dev_sk:.1e} deg)")
    print(f"ratio skfuzzy / table fast path : {w_sk_full / w_fast:8.0f}x")
    print(f"ratio skfuzzy / exact Mamdani   : {w_sk_full / w_exact:8.0f}x")
    goal = T / w_fast >= 50
    print(f"goal >= 50x real time on the fast path: {'met' if goal else 'NOT met'} "
          f"({T / w_fast:.1f}x); the engine alone (null controller) allows at most "
          f"{T / w_null:.1f}x on this machine")


if __name__ == "__main__":
    main()
