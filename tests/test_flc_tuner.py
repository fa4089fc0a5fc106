"""The FLC tuner: the static figure and the widget's redraw (no kernel needed)."""

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from lynxlab.viz.flc_tuner import TunerSettings, flc_tuner, simulate_setting, tuner_figure  # noqa: E402

FAST = TunerSettings(t_end=0.4)


def test_simulate_setting_matches_a_direct_run():
    from lynxlab.fuzzy import thesis_flc
    from lynxlab.motor import LYNX6_MOTORS
    from lynxlab.simulate import simulate

    out = simulate_setting(FAST)
    res = simulate(LYNX6_MOTORS[0], thesis_flc(), np.array([np.deg2rad(120.0)]), t_end=0.4)
    np.testing.assert_allclose(out["FLC"][0].theta, res.theta)
    assert set(out) == {"FLC", "PID"}


def test_figure_has_response_and_surface():
    fig = tuner_figure(FAST)
    titles = [ax.get_title() for ax in fig.axes]
    assert any("joint 1" in t for t in titles) and any("control surface" in t for t in titles)


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
def test_widget_redraws_on_change():
    box = flc_tuner(FAST)
    before = box.figure.axes[0].lines[0].get_ydata().copy()
    box.controls["k_u"].value = 0.5  # triggers a redraw in place
    after = box.figure.axes[0].lines[0].get_ydata()
    assert before.shape == after.shape and not np.allclose(before, after)
