"""On-line streaming to the SSC-32 emulator: achieved loop period and jitter per rate.

    .venv/bin/python benchmarks/bench_hardware.py [seconds per rate]

Streams a hold-still reference (and, at 50 Hz, a quintic move) to an emulator over a
pseudo-terminal with pyserial at 115200 baud, as :func:`lynxlab.hardware.stream` does for
a real board, and prints the mean period, the jitter (standard deviation of the periods),
the worst period, the latest tick and the time per tick spent writing the command and
reading the pulses back. A rate that the wire cannot carry is refused by ``stream``, as it
would be on the board; its reason is printed instead. Numbers only; nothing is asserted
(they depend on the machine's load; the emulator runs in the same process, so it shares
the interpreter with the loop).
"""

from __future__ import annotations

import sys

import numpy as np

from lynxlab.hardware import READY_DEG, connect, stream
from lynxlab.trajectory import quintic

BAUD = 115200


def main(seconds: float = 3.0) -> None:
    with connect(None, baudrate=BAUD, announce=False) as arm:
        # the emulated board, like a real one just switched on, outputs no pulse yet: the
        # arm is said to stand at the ready pose (as a person confirms it by hand)
        arm.power_on(confirm_pose=np.radians(READY_DEG))
        hold = arm.last_command
        print(f"{'rate':>8} {'period':>10} {'jitter':>10} {'max':>10} {'latest':>10} "
              f"{'busy':>10}   (ms)")
        for rate in (10, 25, 50, 100, 200):
            try:
                r = stream(arm, lambda t: hold, duration=seconds, rate_hz=rate)
            except ValueError as refused:  # more bytes per tick than the wire carries
                print(f"{rate:>6} Hz refused: {refused}")
                continue
            p = r.periods * 1e3
            print(f"{rate:>6} Hz {p.mean():10.3f} {p.std():10.3f} {p.max():10.3f} "
                  f"{r.max_lateness * 1e3:10.3f} {r.busy.mean() * 1e3:10.3f}")
        traj = quintic(hold, np.radians([30.0, 60.0, -40.0, 20.0, 10.0]), 2.0)
        r = stream(arm, traj, duration=2.2, rate_hz=50)
        print("quintic move at 50 Hz:", r.summary().replace("\n", "; "))
        arm.move(np.radians(READY_DEG), 2.0)


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 3.0)
