"""Tests of lynxlab.viz.fsc_tuner: default figure, knobs, widget panel."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from lynxlab.viz import fsc_tuner  # noqa: E402


def test_run_respects_the_knobs():
    res, ranges = fsc_tuner.run(t_end=0.6, load_time=0.3, kp_spread=0.0)
    assert res.stable
    kp = res.extra["Kp"][:, 0]
    assert np.ptp(kp) == pytest.approx(0.0, abs=1e-12)  # zero spread: Kp cannot move
    assert ranges["Kp"].Kmin == pytest.approx(ranges["Kp"].Kmax)
    ki = res.extra["Ki"][:, 0]
    assert ki.min() >= ranges["Ki"].Kmin - 1e-12 and ki.max() <= ranges["Ki"].Kmax + 1e-12


def test_static_figure_has_response_and_three_gains():
    import matplotlib.pyplot as plt

    fig = fsc_tuner.static_figure(t_end=0.5, load_time=0.3)
    assert [ax.get_ylabel() for ax in fig.axes] == ["theta5 [deg]", "Kp", "Ki", "Kd"]
    plt.close(fig)


def test_bad_knobs_raise():
    with pytest.raises(TypeError, match="unknown tuner parameter"):
        fsc_tuner.run(gain=3)
    with pytest.raises(ValueError, match="finite"):
        fsc_tuner.run(slope=float("nan"))


def test_tuner_panel_builds():
    import ipywidgets

    w = fsc_tuner.tuner(t_end=0.3, load_time=0.2)
    assert isinstance(w, ipywidgets.HBox)
    sliders = [c for c in w.children[0].children if isinstance(c, ipywidgets.FloatSlider)]
    assert len(sliders) == 8
