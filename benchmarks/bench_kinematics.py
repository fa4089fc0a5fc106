"""Speed of the kinematics: batched FK against a Python loop, closed-form against numeric IK.

    .venv/bin/python benchmarks/bench_kinematics.py

Prints times and ratios only (no assertions; the tests check correctness).
"""

import time

import numpy as np

from lynxlab.kinematics import LYNX6, ik_numeric


def best(f, repeat=5):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times)


def main():
    rng = np.random.default_rng(0)
    lo, hi = LYNX6.qlim
    Q = rng.uniform(lo, hi, size=(10000, 5))
    t_batch = best(lambda: LYNX6.fk(Q))
    t_loop = best(lambda: [LYNX6.fk(q) for q in Q[:1000]], repeat=3) * 10
    print(f"FK of 10000 poses: batched {t_batch * 1e3:.1f} ms, loop {t_loop * 1e3:.0f} ms "
          f"(x{t_loop / t_batch:.0f})")
    t_jac = best(lambda: LYNX6.jacobian(Q))
    print(f"Jacobian of 10000 poses, batched: {t_jac * 1e3:.1f} ms")
    Ts = LYNX6.fk(Q[:200])
    t_ik = best(lambda: [LYNX6.ik(T) for T in Ts], repeat=3) / len(Ts)
    t_num = best(lambda: [ik_numeric(LYNX6, T, q + 0.1) for T, q in zip(Ts[:20], Q[:20],
                                                                       strict=True)],
                 repeat=1) / 20
    print(f"closed-form IK: {t_ik * 1e6:.0f} us per pose (all branches); numeric DLS from a "
          f"nearby start: {t_num * 1e3:.1f} ms per pose (x{t_num / t_ik:.0f})")


if __name__ == "__main__":
    main()
