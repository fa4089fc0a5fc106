"""Every design check of the exercise catalog agrees with the engine on the same gains.

Issue 24 item 8: ``check("ex-3-5-1", [13.37, 0, 0.3])`` called a PD loop "unstable" while
the engine ran it to 1.33 % overshoot. Here each design exercise that judges a run is
checked against an independent engine run of the same controller: the verdict (stable /
meets the spec) and the figures must be the engine's.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from lynxlab.engine import simulate
from lynxlab.exercises import CATALOG, check
from lynxlab.exercises.chapter3 import PID_SPEC
from lynxlab.exercises.chapter5 import FSC_SPEC, fsc_step
from lynxlab.motor import MOTOR5
from lynxlab.pid import PID
from lynxlab.supervisory import FuzzySupervisoryPID
from lynxlab.viz.pid_tuner import default_settings

_S = default_settings()
#: PD, the course PID, more derivative, an oscillatory and an unstable setting
GAINS = [(13.37, 0.0, 0.3), (_S.Kp, _S.Ki, _S.Kd), (_S.Kp, _S.Ki, 2.0 * _S.Kd),
         (40.0, 0.0, 0.02), (14.0, 30.0, 0.0), (500.0, 0.0, 0.0), (5.0, 0.0, 0.1)]


def test_the_catalog_has_the_design_checks_this_file_covers():
    design = {i for i, ex in CATALOG.items() if ex.kind == "design"}
    assert {"ex-3-5-1", "ex-5-3-1"} <= design


@pytest.mark.parametrize("gains", GAINS)
def test_ex_3_5_1_agrees_with_the_engine(gains):
    Kp, Ki, Kd = gains
    run = simulate(_S.motor, PID(Kp, Ki, Kd, Tf=_S.Tf), [math.radians(_S.target_deg)],
                   t_end=_S.t_end, dt=_S.dt)
    (m,) = run.metrics()
    (o_lo, o_hi), (r_lo, r_hi) = PID_SPEC["overshoot_pct"], PID_SPEC["rise_time"]
    meets = bool(run.stable and o_lo <= m.overshoot_pct <= o_hi and r_lo <= m.rise_time <= r_hi)
    res = check("ex-3-5-1", list(gains))
    assert res.ok == meets, (gains, str(res), run.verdict)
    if run.stable:
        assert f"overshoot {m.overshoot_pct:.2f} %" in str(res)
    else:
        assert "unstable" in str(res) or "not" in str(res)


def test_ex_3_5_1_accepts_the_pd_design_of_the_issue():
    assert check("ex-3-5-1", [13.37, 0, 0.3]).ok


@pytest.mark.parametrize("scale", [1.0, 0.5, 3.0])
def test_ex_5_3_1_agrees_with_the_engine(scale):
    design = np.asarray(CATALOG["ex-5-3-1"].solution(), dtype=float) * scale
    run = simulate(MOTOR5, FuzzySupervisoryPID(*map(tuple, design)), [1.0], t_end=2.0)
    (m,) = run.metrics(theta0=0.0)
    got = fsc_step(design)
    assert got.stable == run.stable
    if run.stable:
        assert got.overshoot_pct == pytest.approx(m.overshoot_pct, rel=1e-9)
    (o_lo, o_hi), (r_lo, r_hi) = FSC_SPEC["overshoot_pct"], FSC_SPEC["rise_time"]
    meets = bool(run.stable and o_lo <= m.overshoot_pct <= o_hi and r_lo <= m.rise_time <= r_hi)
    assert check("ex-5-3-1", design).ok == meets

