"""Learned rule bases (Wang-Mendel, DE over consequents) and the inference/defuzz study."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lynxlab import thesis
from lynxlab.fuzzy import thesis_flc
from lynxlab.fuzzy.flc import TERMS7, thesis_flc_system
from lynxlab.fuzzy.inference_study import REFERENCE, StudyFLC
from lynxlab.fuzzy.rule_search import (
    HELD_OUT_DEG,
    TableFLC,
    odd_groups,
    optimise_rules,
    rule_cost,
    sign_bounds,
)
from lynxlab.fuzzy.wang_mendel import (
    changed_cells,
    table_array,
    table_from_array,
    table_grid,
    teacher_data,
    wang_mendel,
)
from lynxlab.ijc import ijc_metrics, run_ijc
from lynxlab.motor import LYNX6_MOTORS
from lynxlab.pid import PID
from lynxlab.results import learned_rules as lr
from lynxlab.results import metrics_row
from lynxlab.results.inference_choices import inference_study
from lynxlab.results.learned_rules import compare_tables

SYSTEM = thesis_flc_system()
PEAKS = [np.array([t.params[1] for t in v.terms]) for v in SYSTEM.inputs]


# --------------------------------------------------------------------- tables as data
def test_table_array_round_trip_and_grid_is_the_printed_layout():
    A = table_array(thesis.TABLE_C_2)
    assert dict(table_from_array(A)) == dict(thesis.TABLE_C_2)
    grid = table_grid(thesis.TABLE_C_2)
    assert [row[0] for row in grid] == list(TERMS7)
    assert grid[0][1:] == [thesis.TABLE_C_2.get((e, "NB"), "") for e in TERMS7]
    assert changed_cells(thesis.TABLE_C_2, thesis.TABLE_C_2) == []


# ------------------------------------------------------------------------ Wang-Mendel
@st.composite
def rule_tables(draw):
    cells = [(i, j) for i in range(7) for j in range(7)]
    filled = draw(st.lists(st.sampled_from(cells), min_size=1, max_size=49, unique=True))
    A = np.full((7, 7), -1, dtype=int)
    for c in filled:
        A[c] = draw(st.integers(0, 6))
    return A


@settings(max_examples=12, deadline=None, derandomize=True)
@given(rule_tables())
def test_wang_mendel_recovers_the_table_that_generated_its_data(A):
    # data: the FLC's own output at the centre of every filled cell (where it fires)
    i, j = np.nonzero(A >= 0)
    E, DE = PEAKS[0][i], PEAKS[1][j]
    U = TableFLC(A).surface(E, DE)
    learned = wang_mendel(E, DE, U)
    assert dict(learned.table) == dict(table_from_array(A))
    assert all(0 < d <= 1 for d in learned.degree.values())
    assert sum(learned.support.values()) == learned.n_samples == i.size


def test_wang_mendel_keeps_the_rule_of_largest_degree():
    # two samples in cell (ZE, ZE): the one nearer the term peaks wins
    r = wang_mendel([0.0, 20.0], [0.0, 5.0], [0.0, 45.0])
    assert dict(r.table) == {("ZE", "ZE"): "ZE"}
    assert r.degree[("ZE", "ZE")] == 1.0
    assert r.support[("ZE", "ZE")] == 2 and r.conflicts[("ZE", "ZE")] == 1


def test_teacher_data_is_the_pid_in_flc_units():
    def teacher():
        return PID(14.0, 1.4, 0.16)  # Appendix B's gains

    d = teacher_data(teacher, moves=[(thesis.HOME_DEG, thesis.DESIRED_DEG)], t_end=0.05)
    res = run_ijc(teacher(), t_end=0.05)
    np.testing.assert_allclose(d.U, res.u.ravel() / 0.25)
    np.testing.assert_allclose(d.E, np.degrees(res.e).ravel())
    assert not d.U.flags.writeable


# ----------------------------------------------------------------- the per-column FLC
def test_table_flc_with_table_c2_is_the_thesis_flc():
    a = run_ijc(thesis_flc(), t_end=0.5)
    b = run_ijc(TableFLC(thesis.TABLE_C_2), t_end=0.5)
    # TableFLC's array centroid sums linear forms (FastMamdani._ruspini_weights), the
    # five-joint FLC step the intervals in plain Python: equal to rounding at each step,
    # which the closed loop carries to ~1e-7 relative over 0.5 s
    np.testing.assert_allclose(a.u, b.u, rtol=1e-6, atol=1e-9)
    E, DE = np.meshgrid(np.linspace(-170, 170, 41), np.linspace(-110, 110, 37))
    np.testing.assert_allclose(TableFLC(thesis.TABLE_C_2).surface(E, DE),
                               thesis_flc().surface(E, DE), rtol=1e-12, atol=1e-12)


def _table_flc_reference(c, E, DE):
    """TableFLC's output by the dense formulation (every term of every corner cell): the
    strengths max_c w_c [t_c == term], then FastMamdani's centroid."""
    E, DE = np.broadcast_arrays(np.asarray(E, float), np.asarray(DE, float))
    mus, ks = [], []
    for x, v in zip((E, DE), SYSTEM.inputs, strict=True):
        p = np.array([t.params[1] for t in v.terms])
        x = np.clip(x, v.lo, v.hi)
        k = np.clip(np.searchsorted(p, x, side="right") - 1, 0, p.size - 2)
        a, b = p[k], p[k + 1]
        mus.append(np.clip(np.stack(((b - x) / (b - a), (x - a) / (b - a))), 0.0, 1.0))
        ks.append(k)
    (ea, eb), (da, db) = mus
    i, j = ks
    T = c.tables
    col = np.arange(E.size).reshape(E.shape) if T.shape[0] > 1 else 0
    w = np.stack((np.minimum(ea, da), np.minimum(ea, db), np.minimum(eb, da),
                  np.minimum(eb, db)), axis=-1)
    t = np.stack((T[col, i, j], T[col, i, j + 1], T[col, i + 1, j], T[col, i + 1, j + 1]),
                 axis=-1)
    s = (w[..., None] * (t[..., None] == np.arange(7))).max(axis=-2)
    return c._engine._centroid(0, s), s.max(-1) > 0


@settings(max_examples=25, deadline=None, derandomize=True)
@given(st.integers(1, 130), st.integers(0, 2**32 - 1))  # both sides of TableFLC._FEW
def test_table_flc_gathers_the_strengths_of_the_dense_formulation_bit_for_bit(n, seed):
    # fuzzy_output collects the four corner cells' strengths by index (the run's hot path);
    # it must be the dense formulation to the bit, signed zeros, edges and clipping included
    rng = np.random.default_rng(seed)
    A = rng.integers(-1, 7, (n, 7, 7))
    A[:, 3, 3] = 3
    special = np.array([-0.0, 0.0, 160.0, -160.0, 53.333333333333336, 1e300, -np.inf,
                        100.0, -100.0, 200.0])
    E = np.where(rng.random(n) < 0.3, rng.choice(special, n), rng.uniform(-200, 200, n))
    DE = np.where(rng.random(n) < 0.3, rng.choice(special, n), rng.uniform(-130, 130, n))
    for c in (TableFLC(A), TableFLC(A[0])):
        U, fired = c.fuzzy_output(E, DE)
        U0, fired0 = _table_flc_reference(c, E, DE)
        np.testing.assert_array_equal(U, U0)
        np.testing.assert_array_equal(np.signbit(U), np.signbit(U0))
        np.testing.assert_array_equal(fired, fired0)
    c = TableFLC(A[0])
    E2, DE2 = np.meshgrid(np.linspace(-170, 170, 9), np.linspace(-110, 110, 7))
    for args in ((E2, DE2), (-E2, -DE2), (E2[0], 5.0), (3.0, -2.0)):
        U, fired = c.fuzzy_output(*args)
        U0, fired0 = _table_flc_reference(c, *args)
        assert U.shape == U0.shape and fired.shape == fired0.shape
        np.testing.assert_array_equal(U, U0)
        np.testing.assert_array_equal(fired, fired0)


def test_cost_runs_without_telemetry_are_the_same_runs():
    # rule_cost simulates without telemetry (or with "fired" only): the runs must not change
    from lynxlab.fuzzy.rule_search import _batch_run
    A = np.stack([table_array(thesis.TABLE_C_2), table_array(lr.wang_mendel_variant(()).table)])
    runs = {r: _batch_run(A, LYNX6_MOTORS, thesis.DESIRED_DEG, np.zeros(5), 0.2, 1e-3,
                          record=r)[0] for r in ("all", "fired", "none")}
    for r in ("fired", "none"):
        np.testing.assert_array_equal(runs[r].theta, runs["all"].theta)
        np.testing.assert_array_equal(runs[r].u, runs["all"].u)
    assert set(runs["all"].extra) == {"E", "dE", "U", "fired"}
    assert set(runs["fired"].extra) == {"fired"} and not runs["none"].extra
    np.testing.assert_array_equal(runs["fired"].extra["fired"], runs["all"].extra["fired"])


def test_compare_tables_perturbed_costs_in_one_run_are_each_tables_own():
    # compare_tables simulates every table's perturbed arms in one run; with >= 25 columns
    # per table the engine advances each column by itself, so each table's costs are
    # those of rule_cost on its own, to the bit
    from lynxlab.robustness import perturbed_motors
    wm = lr.wang_mendel_variant(lr.FIXES)
    tables = {"C.2": thesis.TABLE_C_2, "WM fixed": wm.table}
    c = compare_tables(tables, scalings={"WM fixed": wm.scaling}, n_sets=5, t_end=0.2,
                       t_horizon=0.2)
    sets = perturbed_motors(LYNX6_MOTORS, spread=0.2, n_samples=5, seed=0)
    for name, t in tables.items():
        ks = wm.scaling if name == "WM fixed" else None
        alone = rule_cost(t, motors=[m for s in sets for m in s],
                          target_deg=np.tile(thesis.DESIRED_DEG, 5),
                          start_deg=np.tile(thesis.HOME_DEG, 5), t_horizon=0.2,
                          scaling=None if ks is None else tuple(np.tile(k, 5) for k in ks))
        per_set = (alone.itae + 0.05 * alone.overshoot).reshape(5, 5).sum(-1)
        np.testing.assert_array_equal(c.perturbed_cost[name], per_set)
        np.testing.assert_array_equal(c.perturbed_overshoot[name],
                                      100 * alone.overshoot.reshape(5, 5))
        # the two moves' costs come from one run of all tables (10 columns, not 5: the
        # engine's dense product sums in another order, so equal to rounding)
        for k, target in enumerate((thesis.DESIRED_DEG, HELD_OUT_DEG)):
            own = rule_cost(t, target_deg=target, t_horizon=0.2, scaling=ks).total[0]
            assert c.cost[name][k] == pytest.approx(own, rel=1e-9, abs=0)


def test_rule_cost_is_the_stated_itae_plus_overshoot():
    res = run_ijc(thesis_flc(), t_end=0.3)
    step = np.deg2rad(thesis.DESIRED_DEG)
    itae = (res.t[:, None] * np.abs(res.e)).sum(0) * res.dt / step
    os_ = np.maximum((res.theta / step).max(0) - 1, 0)
    c = rule_cost(thesis.TABLE_C_2, t_horizon=0.3, w_os=0.5)
    np.testing.assert_allclose(c.total[0], (itae + 0.5 * os_).sum(), rtol=1e-9)


def test_odd_groups_pair_every_cell_with_its_mirror():
    groups = odd_groups(thesis.TABLE_C_2)
    assert len(groups) == 18
    assert ((1, 1), None) in groups  # (NM, NM): its mirror (PM, PM) is empty
    A = table_array(thesis.TABLE_C_2)
    for ((i, j), m), (lo, hi) in zip(groups, sign_bounds(A, groups), strict=True):
        assert lo <= A[i, j] <= hi
        if m is not None:
            assert A[m] == 6 - A[i, j]


# --------------------------------------------------------------------- the DE search
SMALL = dict(popsize=1, maxiter=2, t_horizon=0.2, motors=LYNX6_MOTORS[:2],
             target_deg=thesis.DESIRED_DEG[:2])


def test_de_is_reproducible_and_no_worse_than_its_start():
    a = optimise_rules(seed=3, **SMALL)
    b = optimise_rules(seed=3, **SMALL)
    assert dict(a.table) == dict(b.table) and a.cost == b.cost
    assert a.cost <= a.cost_start
    kw = {k: SMALL[k] for k in ("t_horizon", "motors", "target_deg")}
    assert a.cost_start == pytest.approx(rule_cost(thesis.TABLE_C_2, **kw).total[0], rel=1e-12)
    assert a.cost == pytest.approx(rule_cost(a.table, **kw).total[0], rel=1e-12)
    assert len(a.changed) == len(changed_cells(thesis.TABLE_C_2, a.table))


def test_compare_tables_reports_table_6_4_figures_of_each_table():
    c = compare_tables({"C.2": thesis.TABLE_C_2}, n_sets=2, t_end=0.4)
    res = run_ijc(thesis_flc(), t_end=0.4)
    ours = np.array([metrics_row(m) for m in ijc_metrics(res)])
    np.testing.assert_allclose(c.chapter6["C.2"], ours, rtol=1e-6, atol=1e-9)
    assert c.perturbed_cost["C.2"].shape == (2,)


# ---------------------------------------------------------- inference / defuzz study
def test_reference_combination_is_the_existing_flc():
    s = inference_study([REFERENCE])
    ours = np.array([metrics_row(m) for m in ijc_metrics(run_ijc(thesis_flc()))])
    np.testing.assert_array_equal(s.figures[0], ours)
    assert s.exact == (True,)


def test_every_combination_gives_the_middle_where_no_rule_fires():
    combos = [(i, a, d) for i in ("min", "prod") for a in ("max", "sum")
              for d in ("centroid", "bisector", "mom", "som", "lom")]
    s = inference_study(combos, t_end=0.01)
    np.testing.assert_array_equal(s.no_fire_u, 0.0)
    assert np.all(np.abs(s.beside_u) > 25.0)  # a weakly firing PB rule: a jump


def test_sum_aggregation_is_the_sum_over_rules():
    rng = np.random.default_rng(0)
    E, DE = rng.uniform(-160, 160, 30), rng.uniform(-100, 100, 30)
    for imp in ("min", "prod"):
        s = thesis_flc_system(implication=imp, resolution=101)
        w = s.firing(E, DE)
        u, agg = s.output_sets(w, "sum")[0]
        direct = np.zeros_like(agg)
        for r, rule in enumerate(s.rules):
            mu = s.outputs[0].terms[s.outputs[0].term_names.index(rule.consequent[0])](u)
            f = np.minimum if imp == "min" else np.multiply
            direct += f(w[:, r, None], mu)
        np.testing.assert_allclose(agg, direct, rtol=1e-12, atol=1e-15)
        np.testing.assert_array_equal(s.output_sets(w)[0][1], s.aggregate(E, DE)[0][1])


# ----------------------------------------------------------------------- bad input
@pytest.mark.parametrize("call, word", [
    (lambda: table_array({("ZE", "XX"): "ZE"}), "table"),
    (lambda: table_array([1, 2]), "table"),
    (lambda: wang_mendel([0.0], [0.0, 1.0], [0.0]), "E, DE and U"),
    (lambda: wang_mendel([np.nan], [0.0], [0.0]), "E"),
    (lambda: TableFLC(np.zeros((6, 7), int)), "tables"),
    (lambda: TableFLC(np.full((7, 7), 9)), "tables"),
    (lambda: rule_cost(thesis.TABLE_C_2, target_deg=[1.0, 2.0]), "target_deg"),
    (lambda: rule_cost(thesis.TABLE_C_2, t_horizon=-1.0), "t_horizon"),
    (lambda: optimise_rules(seed=-1), "seed"),
    (lambda: optimise_rules(popsize=0), "popsize"),
    (lambda: compare_tables([]), "tables"),
    (lambda: teacher_data(1), "make_controller"),
    (lambda: teacher_data(PID, moves=[((0, 0), (1, 1))]), "moves"),
    (lambda: inference_study([("min", "max", "median")]), "combos"),
    (lambda: lr.wang_mendel_variant(["per-joint"]), "fixes"),
    (lambda: lr.wang_mendel_variant("fill empty cells"), "fixes"),
    (lambda: lr.seed_spread((0,)), "seeds"),
    (lambda: lr.fill_empty_cells(np.full((7, 7), -1)), "table"),
    (lambda: lr.teacher_scaling(ref=9), "ref"),
    (lambda: rule_cost(thesis.TABLE_C_2, scaling=(1.0, 2.0)), "scaling"),
    (lambda: rule_cost(thesis.TABLE_C_2, scaling=(1.0, 2.0, [1.0, 2.0])), "k_u"),
    (lambda: StudyFLC([REFERENCE], n_joints=0), "n_joints"),
    (lambda: SYSTEM.output_sets(np.zeros((2, 36)), "mean"), "aggregation"),
    (lambda: SYSTEM.output_sets(np.zeros((2, 5))), "w"),
])
def test_bad_input_names_the_argument(call, word):
    with pytest.raises((TypeError, ValueError), match=word):
        call()


# ------------------------------------------------- Sec. 7.7's study (issue 24, item 6)
def test_joint_breakdown_sums_to_the_cost_and_counts_no_fire_samples():
    wm = lr.wang_mendel_variant(())
    b = lr.joint_breakdown(wm.table)
    c = rule_cost(wm.table)
    assert b.total == pytest.approx(c.total[0], rel=1e-12)
    assert b.J.sum() == pytest.approx(b.total, rel=1e-12)
    # the no-fire fraction is the FLC's own: recount it from a run with the same controller
    res = run_ijc(TableFLC(wm.table), t_end=0.8)
    _, fired = TableFLC(wm.table).fuzzy_output(np.degrees(res.e), 0.1 * np.degrees(
        np.vstack([np.zeros((1, 5)), np.diff(res.e, axis=0) / res.dt])))
    np.testing.assert_allclose(b.no_fire, 1 - fired.mean(0), atol=2e-3)
    # and it is the count of a run with the FLC's full telemetry (the cost's run is used)
    from lynxlab.fuzzy.rule_search import _batch_run
    full, _ = _batch_run(wm.table, LYNX6_MOTORS, thesis.DESIRED_DEG, np.zeros(5), 0.8, 1e-3)
    np.testing.assert_array_equal(b.no_fire, 1.0 - np.nanmean(full.extra["fired"], axis=0))
    # Table C.2 has a rule almost everywhere the move goes
    assert lr.joint_breakdown(thesis.TABLE_C_2).no_fire.max() < b.no_fire.max()


def test_teacher_scaling_makes_every_joints_pd_the_same_fuzzy_law():
    g = __import__("lynxlab").ijc.course_pid_gains()
    k_e, k_de, k_u = lr.teacher_scaling(g)
    # U = u/k_u with u = Kp e + Kd de, E = k_e e, DE = k_de de: the same coefficients
    np.testing.assert_allclose(g.Kp / (k_u * k_e), g.Kp[0] / (k_u[0] * k_e[0]), rtol=1e-12)
    np.testing.assert_allclose(g.Kd / (k_u * k_de), g.Kd[0] / (k_u[0] * k_de[0]), rtol=1e-12)


def test_measured_derivative_pid_has_no_kick_and_equals_the_pid_after_it():
    from lynxlab.engine import simulate
    m = LYNX6_MOTORS[:1]
    a = simulate(m, PID(13.4, 1.3, 0.15), 1.0, t_end=0.2)
    b = simulate(m, lr.MeasuredDerivativePID(13.4, 1.3, 0.15), 1.0, t_end=0.2)
    assert abs(b.u[0, 0]) < 0.5 * abs(a.u[0, 0])        # the kick is gone
    assert b.u[0, 0] == pytest.approx(13.4 * 1.0 + 1.3 * 1e-3 * 1.0, rel=1e-9)
    # for a constant reference the two laws differ only by the kick's decaying filter
    # response: the trajectories converge to the same final angle
    assert abs(a.theta[-1, 0] - b.theta[-1, 0]) < 0.05


def test_kick_cells_are_the_cells_the_kick_samples_decide():
    k = lr.kick_samples()
    assert np.all(k.peak_U_measured <= k.peak_U)
    assert np.nanmax(k.last_s) < 0.05                    # a few samples at the start
    # a cell listed changes only because of the teacher: the PID's entry is larger in |term|
    for _e, _de, with_kick, without in k.kick_cells:
        if with_kick and without:
            assert abs(TERMS7.index(with_kick) - 3) >= abs(TERMS7.index(without) - 3)


def test_fill_empty_cells_keeps_filled_cells_and_fills_every_other():
    t = lr.fill_empty_cells(thesis.TABLE_C_2)
    assert len(t) == 49
    assert all(t[k] == v for k, v in thesis.TABLE_C_2.items())
    single = lr.fill_empty_cells({("ZE", "ZE"): "PS"})
    assert set(single.values()) == {"PS"}


def test_ablation_credits_each_fix_by_removing_it():
    rows = lr.ablation(t_horizon=0.4)  # a shorter horizon than the page's: the same order
    assert len(rows) == 2 ** len(lr.FIXES)
    assert rows[0][0] == () and rows[-1][0] == lr.FIXES
    J = {fx: (np.inf if b is None else b.total) for fx, _, b in rows}
    # the per-joint scaling is what turns the plain table into a working one: every
    # combination with it beats every combination without it on this move
    with_s = [v for fx, v in J.items() if lr.FIXES[0] in fx]
    without = [v for fx, v in J.items() if lr.FIXES[0] not in fx]
    assert max(with_s) < min(without)


def test_seed_spread_reports_the_agreeing_cells():
    s = lr.seed_spread((0, 1), maxiter=1, popsize=1)
    assert s.cost.shape == (2,)
    same = (s.tables[0] == s.tables[1]) & (s.tables[0] >= 0)
    np.testing.assert_array_equal(s.agree, same)
    assert s.n_filled == len(thesis.TABLE_C_2)
    for r in s.searches:
        assert r.cost <= r.cost_start



def test_seed_spread_runs_the_searches_side_by_side_with_the_same_results():
    # seed_spread simulates the candidates of all its searches in one run per generation
    # (optimise_rules(evaluate=...)); each search must come out as it does alone
    calls = []

    def counting(T):
        calls.append(T.shape[0])
        return rule_cost(T, motors=SMALL["motors"], target_deg=SMALL["target_deg"],
                         t_horizon=SMALL["t_horizon"]).total

    alone = [optimise_rules(seed=s, **SMALL) for s in (0, 1)]
    hooked = optimise_rules(seed=0, **SMALL, evaluate=counting)
    assert calls and sum(calls) == hooked.n_evaluations == alone[0].n_evaluations
    assert dict(hooked.table) == dict(alone[0].table)
    s = lr.seed_spread((0, 1), maxiter=2, popsize=1)
    for r, a in zip(s.searches, (optimise_rules(seed=k, maxiter=2, popsize=1) for k in (0, 1)),
                    strict=True):
        assert dict(r.table) == dict(a.table) and r.n_evaluations == a.n_evaluations
        assert r.cost == pytest.approx(a.cost, rel=1e-9, abs=0)
        np.testing.assert_allclose(r.history, a.history, rtol=1e-9, atol=0)
    with pytest.raises(TypeError, match="evaluate"):
        optimise_rules(evaluate=1.0)


def test_ablation_groups_give_each_table_its_own_breakdown():
    # ablation simulates the variants that share a scaling together
    rows = lr.ablation(t_horizon=0.3)
    for fx, v, b in rows[::3]:
        alone = lr.joint_breakdown(v.table, scaling=v.scaling, t_horizon=0.3)
        assert b.total == pytest.approx(alone.total, rel=1e-9, abs=0), fx
        np.testing.assert_allclose(b.no_fire, alone.no_fire, rtol=1e-12, atol=0)


# ------------------------------------- Sec. 7.8's sampled rows: digits that survive doubling
@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.floats(1e-3, 1e3), st.floats(-0.3, 0.3))
def test_printed_digits_are_the_same_at_both_resolutions(b, rel):
    import math

    from lynxlab.results.inference_choices import format_surviving, surviving_digits
    a = b * (1 + rel)
    n = surviving_digits(a, b)
    s = format_surviving(a, b)
    if n == 0:
        assert "–" in s
        return
    top = math.floor(math.log10(max(abs(a), abs(b))))
    q = 10.0 ** (top - n + 1)
    assert round(a / q) == round(b / q)                     # both print these digits
    if n < 3:
        q2 = q / 10                                          # and one more would differ
        assert round(a / q2) != round(b / q2) or top != math.floor(math.log10(abs(b)))
    if top >= -3:
        # the printed figure is a multiple of q within half a q of b (b = 0.155 is
        # 0.15499... in binary and prints 0.15, while round(0.155 / 0.01) is 16)
        shown = float(s.lstrip("≈"))
        assert abs(shown / q - round(shown / q)) < 1e-6
        assert abs(shown - b) <= q / 2 * (1 + 1e-9)


def test_sampled_rows_move_with_resolution_and_the_page_prints_what_survives():
    # the old page printed the sampled rows to 3 significant figures: at two resolutions
    # those strings differ; the digits resolution_check prints are the same at both
    from lynxlab.results.inference_choices import resolution_check, surviving_digits
    combos = [("min", "max", "som"), ("min", "sum", "bisector"), REFERENCE]
    chk = resolution_check(combos, resolution=81, t_end=1.0)
    moved = 0
    for c in combos:
        for k in (4, 5, 6, 7):
            a, b = chk.value(c, k)
            moved += f"{a:.3g}" != f"{b:.3g}"
            n = surviving_digits(a, b)
            if c == REFERENCE:
                assert a == b and n == 3                    # exact: independent of it
    assert moved > 0
    printed = chk.rows()
    assert [r[0] for r in printed] == [" / ".join(c) for c in combos]
    assert printed[-1][1] == "exact"
