"""The FSC tuner: settings, the run, the gain bands (no kernel needed)."""

from __future__ import annotations

import numpy as np
import pytest

from lynxlab.viz.fsc_tuner import FSCSettings, FSCTuner, evaluate

SHORT = FSCSettings(t_end=0.6, load_time=0.3)


def test_run_respects_the_knobs():
    out = evaluate(FSCSettings(t_end=0.6, load_time=0.3, kp_spread=0.0))
    assert out.stable
    kp = out.sim.extra["Kp"][:, 0]
    assert np.ptp(kp) == pytest.approx(0.0, abs=1e-12)  # zero spread: Kp cannot move
    assert out.ranges["Kp"].Kmin == pytest.approx(out.ranges["Kp"].Kmax)
    ki = out.sim.extra["Ki"][:, 0]
    rk = out.ranges["Ki"]
    assert ki.min() >= rk.Kmin - 1e-12 and ki.max() <= rk.Kmax + 1e-12


def test_figure_has_response_and_three_gains():
    tu = FSCTuner(SHORT)
    assert [ax.get_ylabel() for ax in tu.figure.axes] == [
        "joint 5 angle (deg)", "Kp (V/rad)", "Ki (V/(rad s))", "Kd (V s/rad)"]


def test_spread_moves_the_band_not_the_axes():
    tu = FSCTuner(SHORT)
    ylim = tu.axes[1].get_ylim()
    h0 = tu.bands["Kp"].get_height()
    tu.update(kp_spread=0.2)
    assert tu.axes[1].get_ylim() == ylim
    assert tu.bands["Kp"].get_height() == pytest.approx(h0 * 0.2 / 0.5)
    assert isinstance(tu._key, tuple)


@pytest.mark.parametrize(("field", "value", "exc"), [
    ("kp_spread", 1.5, ValueError), ("ki_spread", -0.1, ValueError),
    ("slope", 0.0, ValueError), ("tau_de", np.nan, ValueError), ("step_rad", 0.0, ValueError),
    ("load_time", -1.0, ValueError), ("t_end", 1e12, ValueError), ("e_scale", "2", TypeError),
])
def test_bad_knobs_name_the_field(field, value, exc):
    with pytest.raises(exc, match=field):
        FSCSettings(**{field: value})


def test_unknown_knob_is_a_type_error():
    with pytest.raises(TypeError, match="unknown setting"):
        FSCTuner(SHORT, gain=3)


@pytest.mark.parametrize("form", ["mimo", "miso"])
def test_a_new_slope_recomputes_only_the_sigmoid_outputs_bit_for_bit(form, monkeypatch):
    # the sigmoid-slope slider builds a new supervisor table: the grid's rule strengths and
    # K'i do not depend on the slope and are reused; K'p and K'd (the same S/B terms) are
    # defuzzified together, each distinct strength row once -- and the table is still the
    # supervisor's own evaluation at the grid nodes, bit for bit
    from lynxlab.supervisory import FuzzySupervisor, SupervisorTable, lookup

    def direct(sup, k):
        g = np.linspace(-1.0, 1.0, 6 * k + 1)
        E, D = np.meshgrid(g, g, indexing="ij")
        return np.stack(sup.evaluate(E.ravel(), D.ravel())).reshape(3, g.size, g.size)

    first = FuzzySupervisor(slope=21.0, form=form)
    np.testing.assert_array_equal(SupervisorTable(first, 8).values, direct(first, 8))
    calls = []
    real = lookup._defuzz_rows
    monkeypatch.setattr(lookup, "_defuzz_rows",
                        lambda sy, i, rows: calls.append(rows.shape[0]) or real(sy, i, rows))
    sup = FuzzySupervisor(slope=22.5, form=form)
    table = SupervisorTable(sup, 8)
    n = (6 * 8 + 1) ** 2
    assert calls == [2 * n]  # one defuzzification, for K'p and K'd
    np.testing.assert_array_equal(table.values, direct(sup, 8))
    assert not np.array_equal(table.values[0], SupervisorTable(first, 8).values[0])
    np.testing.assert_array_equal(table.values[1], SupervisorTable(first, 8).values[1])


@pytest.mark.parametrize("pid_kwargs", [{}, {"u_limit": 2.0},
                                        {"u_limit": 2.0, "antiwindup": "none"}])
def test_the_controllers_list_path_gives_the_tables_numbers(pid_kwargs):
    # FuzzySupervisoryPID.step runs a few joints in plain Python floats (the table's point,
    # the PID's _advance_few): the same numbers, bit for bit, as the array path
    from lynxlab.ijc import run_ijc
    from lynxlab.motor import LYNX6_MOTORS
    from lynxlab.results import fsc_ranges
    from lynxlab.supervisory import FuzzySupervisor, FuzzySupervisoryPID

    sup = FuzzySupervisor()
    table = sup.lookup(16)
    rng = np.random.default_rng(4)
    e, d = rng.uniform(-1.5, 1.5, 300), rng.uniform(-1.5, 1.5, 300)
    np.testing.assert_array_equal(np.array(table.evaluate_lists(e.tolist(), d.tolist())),
                                  table.evaluate(e, d))
    r = fsc_ranges(LYNX6_MOTORS)
    fast = FuzzySupervisoryPID(r["Kp"], r["Ki"], r["Kd"], supervisor=sup, **pid_kwargs)
    plain = FuzzySupervisoryPID(r["Kp"], r["Ki"], r["Kd"], supervisor=sup,
                                evaluator=table.evaluate, **pid_kwargs)
    assert fast._point is not None and plain._point is None
    a, b = run_ijc(fast, t_end=0.3), run_ijc(plain, t_end=0.3)
    assert fast._few and not plain._few
    np.testing.assert_array_equal(a.theta, b.theta)
    np.testing.assert_array_equal(a.u, b.u)
    if pid_kwargs:
        assert np.abs(a.u).max() == 2.0  # the limit is reached
    for name in ("Kp", "Ki", "Kd"):
        np.testing.assert_array_equal(a.extra[name], b.extra[name])
