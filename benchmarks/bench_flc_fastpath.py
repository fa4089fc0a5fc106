"""Fast exact FLC path vs skfuzzy.control: seconds per evaluation and accuracy, one run.

    .venv/bin/python benchmarks/bench_flc_fastpath.py

Same FLC (Table C.2, seven triangles per variable, min-max, centroid) three ways:
skfuzzy ``ControlSystemSimulation.compute()`` (stock settings, novel inputs so its
cache never hits), our dense-universe ``MamdaniSystem`` and our exact
``FastMamdani``. Accuracy: max |du| / output span of the fast path against the dense
reference at 8001 samples on a 201 x 201 (e, de) grid over 1.25x the universes
(no-fire regions and out-of-range inputs included) and against skfuzzy on 300 of
those points.
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from lynxlab import thesis
from lynxlab.fuzzy.fast import FastMamdani
from lynxlab.fuzzy.flc import thesis_flc_system
from lynxlab.fuzzy.skfuzzy_bridge import to_skfuzzy

warnings.filterwarnings("ignore", category=DeprecationWarning)


def per_call(fn, n_min=0.5):
    """Median seconds per call over repeated batches lasting >= n_min s in total."""
    fn()
    times, total = [], 0.0
    while total < n_min or len(times) < 5:
        t = time.perf_counter()
        fn()
        dt = time.perf_counter() - t
        times.append(dt)
        total += dt
    return float(np.median(times))


def main():
    (elo, ehi), (dlo, dhi), (ulo, uhi) = (thesis.FLC_UNIVERSES[k] for k in ("e", "de", "u"))
    span = uhi - ulo
    system = thesis_flc_system(resolution=2001)
    fast = FastMamdani(system)
    E, D = np.meshgrid(np.linspace(1.25 * elo, 1.25 * ehi, 201),
                       np.linspace(1.25 * dlo, 1.25 * dhi, 201), indexing="ij")

    # --- accuracy ----------------------------------------------------------
    ref_sys = thesis_flc_system(resolution=8001)
    t0 = time.perf_counter()
    u_ref = np.stack([ref_sys.evaluate(E[i], D[i])[0] for i in range(E.shape[0])])
    t_dense_grid = time.perf_counter() - t0
    u_fast = fast.evaluate(E, D)[0]
    err_grid = np.abs(u_fast - u_ref).max() / span
    nofire = int((~ref_sys.fires(E, D)[..., 0]).sum())
    outside = int(((np.abs(E) > ehi) | (np.abs(D) > dhi)).sum())

    sk = to_skfuzzy(system.structure())
    rng = np.random.default_rng(0)
    idx = rng.choice(E.size, 300, replace=False)
    e_s, d_s = E.ravel()[idx], D.ravel()[idx]
    t0 = time.perf_counter()
    u_sk = sk.evaluate(e_s, d_s)[0]
    t_sk_bridge = (time.perf_counter() - t0) / idx.size
    err_sk = np.abs(fast.evaluate(e_s, d_s)[0] - u_sk).max() / span

    # --- speed ---------------------------------------------------------------
    from skfuzzy import control as ctrl
    stock = ctrl.ControlSystemSimulation(sk.system)  # stock settings (cache on)
    pts = rng.uniform([elo, dlo], [ehi, dhi], size=(200, 2))
    t0 = time.perf_counter()
    for e, d in pts:
        stock.input["e"], stock.input["de"] = e, d
        stock.compute()
    t_sk = (time.perf_counter() - t0) / len(pts)

    x1 = np.array([37.0]), np.array([-12.0])
    x5 = np.array([120.0, 66.0, 100.0, 45.0, 15.0]), np.array([-20.0, 5.0, 30.0, -60.0, 0.0])
    t_fast_1 = per_call(lambda: fast.evaluate(*x1))
    t_eval2 = per_call(lambda: fast.eval2(37.0, -12.0))
    t_fast_5 = per_call(lambda: fast.evaluate(*x5)) / 5
    t_fast_batch = per_call(lambda: fast.evaluate(E, D)) / E.size
    t_dense_1 = per_call(lambda: system.evaluate(*x1))

    print("FLC of Table C.2: 7x7 triangles, 36 rules, min-max, centroid")
    print(f"accuracy, fast vs dense reference (8001 samples) on 201x201 grid "
          f"({nofire} no-fire points, {outside} out-of-range points):")
    print(f"  max |du| / span = {err_grid:.2e}   (criterion <= 1e-3)")
    print(f"accuracy, fast vs skfuzzy compute() on 300 grid points: max |du| / span = "
          f"{err_sk:.2e}")
    print("seconds per evaluation:")
    print(f"  skfuzzy compute(), stock ControlSystemSimulation : {t_sk:.3e} s")
    print(f"  skfuzzy compute(), bridge (cache=False)          : {t_sk_bridge:.3e} s")
    print(f"  lynxlab dense MamdaniSystem (2001 samples), 1 pt  : {t_dense_1:.3e} s")
    print(f"  lynxlab FastMamdani.eval2 (the FLC's per-sample) : {t_eval2:.3e} s")
    print(f"  lynxlab FastMamdani, one point per call          : {t_fast_1:.3e} s")
    print(f"  lynxlab FastMamdani, 5 joints per call (per joint): {t_fast_5:.3e} s")
    print(f"  lynxlab FastMamdani, 40401-point batch (per point): {t_fast_batch:.3e} s")
    print("speed-up over stock skfuzzy compute() (goal >= 1000x):")
    print(f"  eval2, one point    : {t_sk / t_eval2:8.0f}x   (what FuzzyController.step uses)")
    print(f"  one point per call  : {t_sk / t_fast_1:8.0f}x")
    print(f"  5 joints per call   : {t_sk / t_fast_5:8.0f}x   (a simulation step of the arm)")
    print(f"  batch of the grid   : {t_sk / t_fast_batch:8.0f}x")
    print(f"(dense reference grid took {t_dense_grid:.1f} s)")


if __name__ == "__main__":
    main()
