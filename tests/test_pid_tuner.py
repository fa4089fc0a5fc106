"""The PID tuner, and the common tuner base (lynxlab.viz.tuner) across the three tuners."""

import math
from dataclasses import replace

import numpy as np
import pytest

from lynxlab.engine import simulate
from lynxlab.pid import PID
from lynxlab.viz import context
from lynxlab.viz.flc_tuner import FLCSettings, FLCTuner
from lynxlab.viz.fsc_tuner import FSCSettings, FSCTuner
from lynxlab.viz.pid_tuner import PIDSettings, PIDTuner, default_settings, evaluate
from lynxlab.viz.tuner import nice_ceil, nice_limits

# short runs keep the suite quick; (class, settings, one change that must move the curve)
TUNERS = [
    (PIDTuner, None, {"Kp": 5.0}),
    (FLCTuner, FLCSettings(t_end=0.4), {"k_u": 0.5}),
    (FSCTuner, FSCSettings(t_end=0.6, load_time=0.3), {"kp_spread": 0.0}),
]
IDS = ["pid", "flc", "fsc"]


def test_builds_and_updates_in_place():
    tu = PIDTuner()
    fig, line = tu.figure, tu.l_y
    y0 = np.array(line.get_ydata())
    assert tu.result.stable and y0.size > 100
    tu.update(Kp=5.0)
    assert tu.figure is fig and tu.l_y is line  # same figure and artist, new data
    assert not np.allclose(np.array(line.get_ydata()), y0)
    assert len(fig.axes) == 2


def test_unstable_shows_text_not_a_curve_and_clear_of_the_thesis_box():
    tu = PIDTuner()
    res = tu.update(Kp=500.0)
    assert not res.stable and "UNSTABLE" in res.verdict
    assert tu.t_bad.get_text() == "unstable" and len(tu.l_y.get_ydata()) == 0
    assert math.isnan(res.metrics.overshoot_pct)
    tu.static_png()  # lays the text out
    r = tu.figure.canvas.get_renderer()
    bad, ref = tu.t_bad.get_window_extent(r), tu.t_thesis.get_window_extent(r)
    assert not bad.overlaps(ref)


def test_linear_path_equals_engine_path():
    s = replace(default_settings(), Kp=13.0, Ki=1.3, Kd=0.15, load=True, feedforward=True)
    a = evaluate(s)
    b = evaluate(replace(s, u_limit=1e6))
    assert np.allclose(a.theta_deg, b.theta_deg, atol=1e-8)
    assert math.isclose(a.deviation_deg, b.deviation_deg, rel_tol=1e-6)


def test_widgets_drive_the_tuner():
    tu = PIDTuner()
    box = tu.widgets()
    png0 = tu._image.value
    assert box is not None and png0[:8] == b"\x89PNG\r\n\x1a\n"
    tu.widgets_by_name["Kd"].value = 0.05
    assert tu.settings.Kd == pytest.approx(0.05)
    assert tu._image.value != png0  # the picture was re-encoded
    tu.widgets_by_name["Tf"].value = 2.0  # the slider is in ms
    assert tu.settings.Tf == pytest.approx(2e-3)
    tu.widgets_by_name["load"].value = True
    assert tu.settings.load and math.isfinite(tu.result.deviation_deg)
    assert all(getattr(w, "continuous_update", True) for w in tu.widgets_by_name.values())


@pytest.mark.parametrize(("field", "value", "exc"), [
    ("Kp", math.nan, ValueError), ("Kd", math.inf, ValueError), ("Ki", "1", TypeError),
    ("dt", 0.0, ValueError), ("Tf", -1e-3, ValueError), ("u_limit", -1.0, ValueError),
    ("t_end", 1e9, ValueError), ("load", 1, TypeError),
])
def test_bad_settings_name_the_field(field, value, exc):
    with pytest.raises(exc, match=field):
        replace(default_settings(), **{field: value})


def test_huge_run_is_refused_before_any_allocation():
    # t_end/dt = 1e12 would need terabytes: the settings refuse it (no MemoryError)
    with pytest.raises(ValueError, match="t_end/dt"):
        replace(default_settings(), t_end=1e9, dt=1e-3)
    with pytest.raises(ValueError, match="t_end/dt"):
        PIDTuner(t_end=1e6)


def test_nice_limits_are_stable_under_small_moves():
    assert nice_limits(0.0, 120.0) == nice_limits(0.0, 121.0)
    lo, hi = nice_limits(-3.0, 135.0)
    assert lo <= -3.0 and hi >= 135.0
    assert nice_ceil(3.2) == 5.0 and nice_ceil(0.0) == 1.0 and nice_ceil(20.0) == 20.0


# -- the common base: one parametrised test per behaviour over the three tuners -------------
@pytest.mark.parametrize(("cls", "settings", "change"), TUNERS, ids=IDS)
def test_update_keeps_the_figure_and_moves_the_lines(cls, settings, change):
    tu = cls(settings)
    fig = tu.figure
    lines = [a for a in tu._animated if hasattr(a, "get_ydata")]
    before = [np.array(a.get_ydata(), dtype=float).copy() for a in lines]
    png0 = tu.png()
    res = tu.update(**change)
    assert tu.figure is fig and tu.result is res
    after = [np.array(a.get_ydata(), dtype=float) for a in lines]
    moved = [b.shape != a.shape or not np.allclose(b, a)
             for b, a in zip(before, after, strict=True)]
    assert any(moved)
    assert tu.png() != png0  # the picture follows


@pytest.mark.parametrize(("cls", "settings", "change"), TUNERS, ids=IDS)
def test_evaluate_needs_no_display_and_is_frozen(cls, settings, change):
    import dataclasses

    tu = cls(settings)
    res = tu.evaluate(tu.settings)
    assert dataclasses.is_dataclass(res)
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.stable = False  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        tu.settings.t_end = 3.0  # type: ignore[misc]
    with pytest.raises(TypeError, match="unknown setting"):
        tu.update(no_such_knob=1.0)


@pytest.mark.parametrize(("cls", "settings", "change"), TUNERS, ids=IDS)
def test_every_axis_has_a_label_with_a_unit(cls, settings, change):
    tu = cls(settings)
    tu.static_png()
    for ax in tu.figure.axes:
        if ax is getattr(tu, "cax", None):
            assert "(" in ax.get_ylabel()
            continue
        assert "(" in ax.get_ylabel() and ax.get_ylabel().endswith(")"), ax.get_ylabel()
    assert any("(s)" in ax.get_xlabel() for ax in tu.figure.axes)


def _capture(monkeypatch, static: bool):
    import IPython.display

    shown = []
    monkeypatch.setattr(context, "static_output", lambda: static)
    monkeypatch.setattr(IPython.display, "display", lambda *objs, **kw: shown.extend(objs))
    return shown


@pytest.mark.parametrize(("cls", "settings", "change"), TUNERS, ids=IDS)
def test_static_output_shows_one_png_and_one_line(cls, settings, change, monkeypatch):
    from IPython.display import HTML, Image

    shown = _capture(monkeypatch, static=True)
    cls(settings).show()
    assert [type(o) for o in shown] == [Image, HTML]
    assert shown[0].data[:8] == b"\x89PNG\r\n\x1a\n"
    assert "tasks.py lab" in shown[1].data and "Binder" in shown[1].data


@pytest.mark.parametrize(("cls", "settings", "change"), TUNERS, ids=IDS)
def test_live_kernel_shows_the_panel(cls, settings, change, monkeypatch):
    import ipywidgets

    shown = _capture(monkeypatch, static=False)
    tu = cls(settings)
    tu._ipython_display_()  # a bare ``Tuner()`` at the end of a cell
    assert len(shown) == 1 and isinstance(shown[0], ipywidgets.VBox)
    imgs = [w for w in shown[0].children if isinstance(w, ipywidgets.Image)]
    assert len(imgs) == 1 and imgs[0].value[:4] == b"\x89PNG"
    assert set(tu.widgets_by_name) == {c.name for c in cls.controls}
    sliders = [w for w in tu.widgets_by_name.values() if hasattr(w, "continuous_update")]
    assert sliders and all(w.continuous_update for w in sliders)


@pytest.mark.parametrize("cls", [PIDTuner, FLCTuner, FSCTuner], ids=IDS)
def test_wrong_settings_type_is_refused(cls):
    with pytest.raises(TypeError, match="settings must be"):
        cls(PIDSettings(1.0, 0.0, 0.0) if cls is not PIDTuner else FSCSettings())


# ----------------------------------------- issue 24 item 8: a PD loop is not marginal
def test_a_pd_loop_has_no_integrator_pole_and_is_stable():
    # check("ex-3-5-1", [13.37, 0, 0.3]) called this PD loop unstable: the unused
    # integrator's z = 1 was counted as a pole of the loop
    from lynxlab.engine import LinearPIDLoop

    s = replace(default_settings(), Kp=13.37, Ki=0.0, Kd=0.3)
    res = evaluate(s)
    assert res.stable and res.verdict.startswith("stable"), res.verdict
    assert np.max(np.abs(res.poles)) < 1.0
    loop = LinearPIDLoop([s.motor] * 2, [13.37, 13.37], [0.0, 1.4], [0.3, 0.3], Tf=s.Tf,
                         dt=s.dt)
    pd, pid = loop.joint_poles()
    assert pd.size == 7 and pid.size == 8  # the PD loop has one state fewer
    assert np.abs(pid).max() < 1.0 and loop.is_stable()
    # the engine (sample by sample) agrees with the verdict: bounded and settling
    run = simulate(s.motor, PID(13.37, 0.0, 0.3, Tf=s.Tf), [math.radians(s.target_deg)],
                   t_end=s.t_end, dt=s.dt)
    assert run.stable
    assert run.metrics()[0].overshoot_pct == pytest.approx(res.metrics.overshoot_pct,
                                                           rel=1e-6)


def test_status_line_follows_the_run_rule():
    # a setting whose linear poles are inside the unit circle but which has not settled:
    # the status may not say plain "stable" when the run's verdict is not
    for Kp, Ki, Kd in ((13.37, 0.0, 0.3), (14.0, 1.4, 0.16), (60.0, 40.0, 0.02)):
        res = evaluate(replace(default_settings(), Kp=Kp, Ki=Ki, Kd=Kd))
        assert res.verdict.startswith("stable") == res.stable, res.verdict


def test_live_png_is_the_canvas_pixels():
    # the live picture's own PNG writer (no filter, one zlib stream): the canvas's RGB
    # pixels exactly, as Pillow reads them back; a wrong buffer is refused by name
    import io

    from PIL import Image

    from lynxlab.viz.tuner import rgb_png

    tu = PIDTuner()
    png = tu.png()
    rgba = np.asarray(tu._canvas.buffer_rgba())
    img = Image.open(io.BytesIO(png))
    assert img.mode == "RGB" and img.size == (rgba.shape[1], rgba.shape[0])
    np.testing.assert_array_equal(np.asarray(img), rgba[:, :, :3])
    with pytest.raises(ValueError, match="rgba must be an"):
        rgb_png(rgba[:, :, :3])
