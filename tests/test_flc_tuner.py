"""The FLC tuner: settings, the run, the cached surface, the figure (no kernel needed)."""

import numpy as np
import pytest

from lynxlab.viz import flc_tuner
from lynxlab.viz.flc_tuner import FLCSettings, FLCTuner, evaluate

FAST = FLCSettings(t_end=0.4)


@pytest.mark.parametrize(("overlap", "defuzz"), [(1.0, "centroid"), (1.3, "centroid"),
                                                 (1.15, "bisector"), (0.8, "lom")])
def test_evaluate_matches_a_direct_run(overlap, defuzz):
    # the tuner's run (its controller without telemetry) is the controller's own run,
    # sample for sample
    from lynxlab.engine import simulate
    from lynxlab.fuzzy import thesis_flc
    from lynxlab.motor import LYNX6_MOTORS

    out = evaluate(FLCSettings(t_end=0.4, overlap=overlap, defuzz=defuzz))
    res = simulate(LYNX6_MOTORS[0], thesis_flc(overlap=overlap, defuzz=defuzz),
                   np.array([np.deg2rad(120.0)]), t_end=0.4)
    np.testing.assert_array_equal(out.theta_deg, np.degrees(res.theta[:, 0]))
    assert out.stable and out.target_deg == 120.0 and out.t_pid.shape == out.t.shape


@pytest.mark.parametrize(("field", "value", "exc"), [
    ("joint", -1, ValueError), ("joint", 5, ValueError), ("joint", 1.5, ValueError),
    ("joint", True, TypeError), ("k_e", 0.0, ValueError), ("k_u", -0.1, ValueError),
    ("n_terms", 6, ValueError), ("implication", "max", ValueError),
    ("defuzz", "median", ValueError), ("overlap", np.nan, ValueError),
    ("t_end", 1e12, ValueError),
])
def test_bad_settings_name_the_field(field, value, exc):
    with pytest.raises(exc, match=field):
        FLCSettings(**{field: value})


def test_joint_minus_one_is_not_joint_five():
    # the old tuner indexed LYNX6_MOTORS[-1] and quietly ran joint 5
    with pytest.raises(ValueError, match="joint must be an integer >= 0"):
        FLCTuner(joint=-1)


def test_surface_is_cached_and_drawn_only_when_its_knobs_change():
    tu = FLCTuner(FAST)
    art = list(tu._surface_artists)
    sf = tu.result.surface
    tu.update(k_e=30.0, k_u=0.3)  # scaling factors: same surface, same artists
    assert tu.result.surface is sf and tu._surface_artists == art
    tu.update(overlap=1.2)
    assert tu.result.surface is not sf and tu._surface_artists[0] is not art[0]
    assert "overlap 1.2" in tu.ax2.get_title()


def test_figure_has_response_and_surface():
    tu = FLCTuner(FAST)
    titles = [ax.get_title() for ax in tu.figure.axes]
    assert any("joint 1" in t for t in titles) and any("control surface" in t for t in titles)
    tu.update(joint=2)
    assert "joint 3" in tu.ax1.get_title() and tu.result.target_deg == 100.0
    assert flc_tuner._pid_run.cache_info().currsize >= 2


def test_a_new_surface_is_a_layer_over_the_cached_axes():
    # a new surface (overlap, terms) is drawn over the cached axes without redrawing them;
    # the picture is the same, pixel for pixel, as one drawn from scratch
    import io

    from PIL import Image

    def pixels(png):
        return np.asarray(Image.open(io.BytesIO(png)))

    tu = FLCTuner(FLCSettings(t_end=0.3))
    tu.png()
    full, layer = [], []  # full draws of the figure, and draws of the surface's layer
    draw, draw_artist = tu._canvas.draw, tu.figure.draw_artist
    tu._canvas.draw = lambda: (full.append(1), draw())[1]
    tu.figure.draw_artist = lambda a: (layer.append(a) if a in tu._layer else None,
                                       draw_artist(a))[1]
    for change in ({"overlap": 1.2}, {"k_u": 0.3}, {"n_terms": 5}, {"joint": 2},
                   {"joint": 4, "overlap": 0.9}):
        chrome = tu._chrome
        full.clear(), layer.clear()
        tu.update(**change)
        live = tu.png()
        if "overlap" in change or "n_terms" in change:
            assert layer  # a new surface is drawn ...
        if "joint" not in change:
            assert tu._chrome is chrome and not full  # ... over the cached axes
        else:
            # a new joint redraws the response axes alone, over the cached chrome, and
            # keeps the cached surface unless it changed too
            assert tu._chrome is not chrome and not full
            assert bool(layer) == ("overlap" in change)
        tu._bg = tu._chrome = None
        np.testing.assert_array_equal(pixels(live), pixels(tu.png()))


@pytest.mark.parametrize(("overlap", "defuzz"), [(1.0, "centroid"), (1.3, "centroid"),
                                                 (0.7, "bisector"), (1.0, "mom")])
def test_surface_is_the_dense_system_to_a_sample(overlap, defuzz):
    # the surface comes from the exact fast path (its "fired" from the same pass); the
    # dense-universe system gives the same no-fire cells and values within its sample step
    sf = flc_tuner._surface(7, overlap, "min", defuzz)
    sysm = flc_tuner._system(7, overlap, "min", defuzz)
    np.testing.assert_array_equal(sf.fires, sysm.fires(sf.E, sf.DE)[..., 0])
    dense = np.stack([sysm.evaluate(sf.E[i], sf.DE[i])[0] for i in range(sf.E.shape[0])])
    span = sysm.outputs[0].hi - sysm.outputs[0].lo
    assert np.abs(sf.U - dense).max() <= 2 * span / (sysm.resolution - 1)
