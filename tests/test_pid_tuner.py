"""The PID tuner builds and updates without a display (matplotlib Agg)."""

import math

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from lynxlab.viz.pid_tuner import PIDTuner, TunerState, evaluate, static_figure  # noqa: E402


def test_builds_and_updates_in_place():
    tu = PIDTuner()
    line = tu.l_y
    y0 = np.array(line.get_ydata())
    assert tu.result.stable and y0.size > 100
    tu.update(Kp=5.0)
    assert tu.l_y is line  # same artist, new data
    assert not np.allclose(np.array(line.get_ydata()), y0)
    assert len(tu.fig.axes) == 2


def test_unstable_shows_text_not_a_curve():
    tu = PIDTuner()
    res = tu.update(Kp=500.0)
    assert not res.stable and "UNSTABLE" in res.verdict
    assert tu.t_bad.get_text() == "unstable" and len(tu.l_y.get_ydata()) == 0
    assert math.isnan(res.metrics.overshoot_pct)


def test_linear_path_equals_engine_path():
    s = TunerState(13.0, 1.3, 0.15, load=True, feedforward=True)
    a = evaluate(s)
    b = evaluate(TunerState(13.0, 1.3, 0.15, load=True, feedforward=True, u_limit=1e6))
    assert np.allclose(a.theta_deg, b.theta_deg, atol=1e-8)
    assert math.isclose(a.deviation_deg, b.deviation_deg, rel_tol=1e-6)


def test_widgets_drive_the_tuner():
    tu = PIDTuner()
    box = tu.widgets()
    assert box is not None
    tu._widgets["Kd"].value = 0.05
    assert tu.state.Kd == pytest.approx(0.05)
    tu._widgets["load"].value = True
    assert tu.state.load and math.isfinite(tu.result.deviation_deg)


def test_static_figure_and_bad_state():
    fig = static_figure()
    assert len(fig.axes) == 2
    with pytest.raises(ValueError, match="Kp"):
        TunerState(math.nan, 0.0, 0.0)
    with pytest.raises(ValueError, match="dt"):
        TunerState(1.0, 0.0, 0.0, dt=0.0)
