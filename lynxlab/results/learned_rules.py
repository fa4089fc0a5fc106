"""Sec. 7.7's study: why a rule table learned from the PID fails, what fixes it, and DE's spread.

The concept modules :mod:`lynxlab.fuzzy.wang_mendel` and :mod:`lynxlab.fuzzy.rule_search`
hold the methods; this module holds the measurements the page shows:

* :func:`joint_breakdown` -- a table's cost ``J`` (:func:`~lynxlab.fuzzy.rule_search.rule_cost`)
  joint by joint, and on how many samples of each joint no rule fires (the FLC then gives
  ``U = 0``, i.e. 0 V: the joint coasts);
* :func:`kick_samples` -- the samples of the PID teacher in which the derivative term,
  driven by the error's jump at the start of a move (the *derivative kick*), is larger than
  the proportional and integral terms together;
* :func:`teacher_scaling` -- scaling factors per joint that normalise each joint's teacher
  to one law: with ``k_u,j = k_u Kp_j / Kp_ref`` and ``k_de,j = k_de Td_j / Td_ref``
  (``Td = Kd / Kp``) the PD part of every joint's PID reads the same in the FLC's units;
* :class:`MeasuredDerivativePID` -- the same PID with its derivative acting on the
  measurement (``-dy/dt``) instead of the error: no kick when the reference steps;
* :func:`fill_empty_cells` -- a fallback for cells no sample reached: the consequent of the
  nearest filled cells;
* :func:`wang_mendel_variant` / :func:`ablation` -- Wang-Mendel with any subset of these three
  fixes, and the cost of each subset, so that each fix is credited by removing it;
* :func:`seed_spread` -- the DE search (:func:`~lynxlab.fuzzy.rule_search.optimise_rules`) for
  several seeds: the spread of ``J`` and which cells all seeds agree on;
* :func:`compare_tables` -- tables side by side on the Chapter 6 move, a held-out move and
  perturbed motors (Table 6.4 figures).
"""

from __future__ import annotations

import itertools
import threading
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from .. import thesis
from ..checks import frozen_mapping, per_joint, positive_int, readonly, real_scalar
from ..engine import simulate
from ..fuzzy.flc import DEFAULT_K_DE, DEFAULT_K_E, DEFAULT_K_U, TERMS7
from ..fuzzy.rule_search import (
    DIVERGED_COST,
    HELD_OUT_DEG,
    _angles,
    _batch_run,
    _rule_cost,
    _scaling,
    _tables,
    optimise_rules,
    result_columns,
    rule_cost,
)
from ..fuzzy.wang_mendel import (
    CHAPTER6_MOVES,
    table_array,
    table_from_array,
    teacher_data,
    wang_mendel,
)
from ..ijc import course_pid_gains, ijc_metrics
from ..motor import LYNX6_MOTORS, motor_sequence
from ..pid import PID
from ..pid.controller import DEFAULT_TF
from ..robustness import perturbed_motors
from .case_study import metrics_row

__all__ = ["MeasuredDerivativePID", "teacher_scaling", "fill_empty_cells", "JointBreakdown",
           "joint_breakdown", "KickSamples", "kick_samples", "FIXES", "Variant",
           "wang_mendel_variant", "ablation", "SeedSpread", "seed_spread", "TableComparison",
           "compare_tables"]

#: The three fixes of :func:`wang_mendel_variant`, by name.
FIXES = ("per-joint scaling", "derivative on measurement", "fill empty cells")


class MeasuredDerivativePID:
    """A PID whose derivative acts on the measurement: ``u = Kp e + Ki int e - Kd dy_f/dt``.

    The P and I parts are :class:`lynxlab.pid.PID`'s (eq. 3.3); the derivative is that of the
    filtered measured angle (same filter ``Tf``), started from the first measurement, so a
    step of the reference causes no derivative kick. For a constant reference it equals the
    PID of eq. 3.3 except at the step.

    Parameters
    ----------
    Kp, Ki, Kd : float or (n,) array
        Parallel gains (V/rad, V/(rad s), V s/rad).
    Tf : float
        Derivative filter time constant, s.
    """

    def __init__(self, Kp, Ki=0.0, Kd=0.0, *, Tf: float = DEFAULT_TF):
        self._pi = PID(Kp, Ki, 0.0, Tf=Tf)
        self.Kd = per_joint("Kd", Kd, self._pi.n) if np.ndim(Kd) else \
            real_scalar("Kd", Kd, nonneg=True)
        self.Tf = real_scalar("Tf", Tf, nonneg=True, unit="s")
        self.reset(self._pi.n)

    def reset(self, n: int) -> None:
        """Clear the state for ``n`` joints.

        Parameters
        ----------
        n : int
            Number of joints.
        """
        self._pi.reset(n)
        self.n = self._pi.n
        self._y_prev = None
        self._f = np.zeros(self.n)

    def step(self, r, y, dt):
        """One sample: volts (n,) from reference ``r`` and measured angle ``y`` (rad).

        Parameters
        ----------
        r, y : ndarray (n,)
            Reference and measured angle, rad.
        dt : float
            Sample time, s.
        """
        u = self._pi.step(r, y, dt)
        y = np.asarray(y, float)
        if self._y_prev is not None:
            a, b = self.Tf / (self.Tf + dt), 1.0 / (self.Tf + dt)
            self._f = a * self._f + b * (y - self._y_prev)
        self._y_prev = y.copy()
        return u - self.Kd * self._f


def teacher_scaling(gains=None, *, ref: int = 0, k_e=DEFAULT_K_E, k_de=DEFAULT_K_DE,
                    k_u=DEFAULT_K_U) -> tuple:
    """Per-joint ``(k_e, k_de, k_u)`` that make every joint's PD teacher the same fuzzy law.

    With ``E = k_e e``, ``DE = k_de,j de/dt``, ``U = u / k_u,j`` and ``k_u,j = k_u Kp_j/Kp_ref``,
    ``k_de,j = k_de Td_j / Td_ref`` (``Td = Kd/Kp``), the PD part ``u = Kp_j e + Kd_j de/dt``
    of joint ``j`` becomes ``U = (Kp_ref/k_u)(E/k_e + Td_ref DE/k_de)`` on every joint.

    Parameters
    ----------
    gains : IJCGains, optional
        The teacher's gains (default :func:`lynxlab.ijc.course_pid_gains`).
    ref : int
        The joint whose factors stay the course's defaults (0 = joint 1).
    k_e, k_de, k_u : float
        The factors of the reference joint.

    Returns
    -------
    tuple of three (n,) arrays
    """
    g = course_pid_gains() if gains is None else gains
    Kp, Kd = np.asarray(g.Kp, float), np.asarray(g.Kd, float)
    ref = positive_int("ref", ref, minimum=0, maximum=Kp.size - 1)
    if not (np.all(Kp > 0) and np.all(Kd > 0)):
        raise ValueError("gains: teacher_scaling needs Kp > 0 and Kd > 0 on every joint")
    td = Kd / Kp
    return (np.full(Kp.size, real_scalar("k_e", k_e, positive=True)),
            real_scalar("k_de", k_de, positive=True) * td / td[ref],
            real_scalar("k_u", k_u, positive=True) * Kp / Kp[ref])


def fill_empty_cells(table) -> MappingProxyType:
    """Each empty cell takes the consequent of the nearest filled cells (a fallback).

    Nearest in the grid (city-block distance over term indices); where several are equally
    near, the rounded mean of their term indices. Filled cells are kept.

    Parameters
    ----------
    table : mapping or (7, 7) int array
        A rule table with at least one filled cell.
    """
    A = _tables(table, len(TERMS7))[0]
    filled = np.argwhere(A >= 0)
    if filled.size == 0:
        raise ValueError("table has no filled cell to extend")
    out = A.copy()
    for i, j in np.argwhere(A < 0):
        d = np.abs(filled - (i, j)).sum(1)
        near = filled[d == d.min()]
        out[i, j] = int(np.floor(A[near[:, 0], near[:, 1]].mean() + 0.5))
    return table_from_array(out)


@dataclass(frozen=True)
class JointBreakdown:
    """A table's cost and coverage joint by joint (:func:`joint_breakdown`).

    Parameters
    ----------
    J : ndarray (n,)
        Each joint's share of ``J``: its ITAE plus ``w_os`` times its overshoot, s^2.
    total : float
        ``J``, s^2 (the sum).
    no_fire : ndarray (n,)
        Fraction of each joint's samples on which no rule fired (0 V).
    overshoot : ndarray (n,)
        Overshoot as a fraction of the step.
    """

    J: np.ndarray
    total: float
    no_fire: np.ndarray
    overshoot: np.ndarray

    @property
    def share(self) -> np.ndarray:
        """Each joint's fraction of ``J``."""
        return self.J / self.total


def joint_breakdown(table, *, scaling=None, t_horizon: float = 0.8,
                    dt: float = 1e-3, w_os: float = 0.05) -> JointBreakdown:
    """Where a table's cost comes from: ``J`` per joint and no-fire coverage per joint.

    Parameters
    ----------
    table : mapping or (7, 7) int array
        The rule table.
    scaling : (k_e, k_de, k_u), optional
        The FLC's factors (float or per joint; default the course's).
    t_horizon, dt, w_os : float
        The cost's horizon (s), sample time (s) and overshoot weight (s^2), as
        :func:`~lynxlab.fuzzy.rule_search.rule_cost`.
    """
    (b,) = _breakdowns(_tables(table, len(TERMS7)), scaling, t_horizon, dt, w_os)
    if b is None:
        raise ValueError("table: a joint ran away within the horizon; no breakdown")
    return b


def _breakdowns(A, scaling, t_horizon, dt, w_os) -> list:
    """:func:`joint_breakdown` of each table of ``A`` (P, 7, 7), all with one ``scaling``,
    from one simulation: a list of JointBreakdown, None where a joint ran away."""
    c, fired = _rule_cost(A, motors=LYNX6_MOTORS, target_deg=thesis.DESIRED_DEG,
                          start_deg=None, t_horizon=t_horizon, dt=dt, w_os=w_os,
                          scaling=scaling, fired=True)
    out = [None] * A.shape[0]
    for k in np.flatnonzero(~np.asarray(c.diverged, bool)):
        J = c.itae[k] + w_os * c.overshoot[k]
        # the no-fire coverage, from the run that gave the cost
        out[k] = JointBreakdown(readonly(J), float(c.total[k]),
                                readonly(1.0 - np.nanmean(fired[:, k], axis=0)),
                                readonly(c.overshoot[k]))
    return out


@dataclass(frozen=True)
class KickSamples:
    """The teacher's derivative kick (:func:`kick_samples`).

    The kick is the part of the PID's derivative term caused by the error's jump at the
    start of a move (the derivative filter sees ``e`` jump from 0 to the step):
    ``u_kick,k = Kd b a^k e_0`` with the filter's ``a = Tf/(Tf+dt)``, ``b = 1/(Tf+dt)``.

    Parameters
    ----------
    count : ndarray (n,)
        Per joint, samples of the first move in which ``|u_kick|`` is larger than the rest of
        the PID's output.
    last_s : ndarray (n,)
        Per joint, the time of the last such sample, s (NaN: none).
    peak_U : ndarray (n,)
        Per joint, the teacher's largest ``|U|`` (FLC units), at the move's start.
    peak_U_measured : ndarray (n,)
        The same for the derivative-on-measurement teacher (no kick).
    u_limit_U : float
        The output universe's bound: a larger ``|U|`` is clipped to PB/NB.
    kick_cells : tuple
        ``(e, de, PID teacher, derivative-on-measurement teacher)`` for each Wang-Mendel cell
        whose rule differs between the two teachers (default scaling).
    """

    count: np.ndarray
    last_s: np.ndarray
    peak_U: np.ndarray
    peak_U_measured: np.ndarray
    u_limit_U: float
    kick_cells: tuple


def kick_samples(*, t_end: float = 1.0, dt: float = 1e-3) -> KickSamples:
    """The PID teacher's derivative kick on the Chapter 6 move, and the rules it sets.

    Parameters
    ----------
    t_end, dt : float
        Length of each teacher move and sample time, s (as Sec. 7.7's teacher data).
    """
    g = course_pid_gains()
    start, target = CHAPTER6_MOVES[0]
    res = simulate(list(LYNX6_MOTORS), PID(g.Kp, g.Ki, g.Kd), np.deg2rad(target),
                   t_end=t_end, dt=dt, theta0=np.deg2rad(start))
    a, b = DEFAULT_TF / (DEFAULT_TF + dt), 1.0 / (DEFAULT_TF + dt)
    kick = np.asarray(g.Kd) * b * a ** np.arange(res.t.size)[:, None] * res.e[0]
    big = np.abs(kick) > np.abs(res.u - kick)
    count = big.sum(0)
    last = np.array([res.t[np.flatnonzero(big[:, j])[-1]] if count[j] else np.nan
                     for j in range(big.shape[1])])
    teachers = (lambda: PID(g.Kp, g.Ki, g.Kd), lambda: MeasuredDerivativePID(g.Kp, g.Ki, g.Kd))
    data = [teacher_data(m, t_end=t_end, dt=dt) for m in teachers]
    pid_t, meas_t = (wang_mendel(d.E, d.DE, d.U).table for d in data)
    cells = tuple((e, de, pid_t.get((e, de), ""), meas_t.get((e, de), ""))
                  for de in TERMS7 for e in TERMS7 if pid_t.get((e, de)) != meas_t.get((e, de)))
    peaks = [np.abs(d.U.reshape(len(CHAPTER6_MOVES), res.t.size, -1)[0]).max(0) for d in data]
    count.flags.writeable = False
    return KickSamples(count, readonly(last), readonly(peaks[0]), readonly(peaks[1]),
                       float(thesis.FLC_UNIVERSES["u"][1]), cells)


@dataclass(frozen=True)
class Variant:
    """A Wang-Mendel table learned with some of the fixes (:func:`wang_mendel_variant`).

    Parameters
    ----------
    fixes : tuple of str
        The fixes applied (names from :data:`FIXES`).
    table : mapping
        The learned (and possibly filled) table.
    scaling : tuple
        ``(k_e, k_de, k_u)`` per joint, used for learning and for control.
    n_rules : int
        Filled cells.
    """

    fixes: tuple
    table: MappingProxyType
    scaling: tuple
    n_rules: int


def wang_mendel_variant(fixes=FIXES, *, t_end: float = 1.0, dt: float = 1e-3) -> Variant:
    """Wang-Mendel from the course's PID with the named fixes (any subset of :data:`FIXES`).

    Parameters
    ----------
    fixes : sequence of str
        Which of :data:`FIXES` to apply; ``()`` is the plain method of Sec. 7.7.
    t_end, dt : float
        Length of each teacher move and sample time, s.
    """
    if isinstance(fixes, str):
        raise TypeError("fixes must be a sequence of fix names, not one string")
    fixes = tuple(fixes)
    bad = [f for f in fixes if f not in FIXES]
    if bad:
        raise ValueError(f"fixes: unknown {bad}; allowed {list(FIXES)}")
    g = course_pid_gains()
    n = len(LYNX6_MOTORS)
    scaling = (teacher_scaling(g) if FIXES[0] in fixes
               else tuple(np.full(n, k) for k in (DEFAULT_K_E, DEFAULT_K_DE, DEFAULT_K_U)))
    if FIXES[1] in fixes:
        def make():
            return MeasuredDerivativePID(g.Kp, g.Ki, g.Kd)
    else:
        def make():
            return PID(g.Kp, g.Ki, g.Kd)
    d = teacher_data(make, t_end=t_end, dt=dt, k_e=scaling[0], k_de=scaling[1], k_u=scaling[2])
    table = wang_mendel(d.E, d.DE, d.U).table
    n_rules = len(table)
    if FIXES[2] in fixes:
        table = fill_empty_cells(table)
    return Variant(fixes, table, tuple(readonly(k) for k in scaling), n_rules)


def ablation(*, t_horizon: float = 0.8, dt: float = 1e-3, w_os: float = 0.05) -> list:
    """Every subset of :data:`FIXES`: rows ``(fixes, Variant, JointBreakdown or None)``.

    ``None`` marks a table under which a joint runs away within the horizon (its cost is
    :data:`~lynxlab.fuzzy.rule_search.DIVERGED_COST`). Ordered from no fix to all three.

    Parameters
    ----------
    t_horizon, dt, w_os : float
        The cost of :func:`~lynxlab.fuzzy.rule_search.rule_cost`.
    """
    variants = [wang_mendel_variant(fx, dt=dt) for k in range(len(FIXES) + 1)
                for fx in itertools.combinations(FIXES, k)]
    # the variants with the same scaling (with or without the per-joint fix) are simulated
    # together: four tables in one run cost little more than one
    breakdown = {}
    for per_joint_scaling in (False, True):
        group = [v for v in variants if (FIXES[0] in v.fixes) == per_joint_scaling]
        if group:
            A = np.concatenate([_tables(v.table, len(TERMS7)) for v in group])
            bs = _breakdowns(A, group[0].scaling, t_horizon, dt, w_os)
            breakdown.update(zip((v.fixes for v in group), bs, strict=True))
    return [(v.fixes, v, breakdown[v.fixes]) for v in variants]


@dataclass(frozen=True)
class SeedSpread:
    """The DE search repeated over seeds (:func:`seed_spread`).

    Parameters
    ----------
    seeds : tuple of int
        The seeds.
    cost : ndarray (S,)
        Each seed's best ``J``, s^2.
    tables : ndarray (S, 7, 7)
        Each seed's table (term indices, -1 empty).
    agree : ndarray (7, 7) bool
        Filled cells where every seed chose the same consequent.
    n_filled : int
        Filled cells of the starting table.
    searches : tuple
        The :class:`~lynxlab.fuzzy.rule_search.RuleSearch` of each seed.
    """

    seeds: tuple
    cost: np.ndarray
    tables: np.ndarray
    agree: np.ndarray
    n_filled: int
    searches: tuple

    @property
    def n_agree(self) -> int:
        """Number of filled cells on which all seeds agree."""
        return int(self.agree.sum())


def seed_spread(seeds=(0, 1, 2, 3, 4), *, maxiter: int = 12, popsize: int = 2) -> SeedSpread:
    """:func:`~lynxlab.fuzzy.rule_search.optimise_rules` from Table C.2 with each seed.

    Parameters
    ----------
    seeds : sequence of int
        At least two seeds.
    maxiter, popsize : int
        DE's generations and population factor (as ``optimise_rules``).
    """
    seeds = tuple(positive_int("seeds", s, minimum=0) for s in seeds)
    if len(seeds) < 2:
        raise ValueError("seeds must hold at least two seeds to show a spread")
    runs = _side_by_side([dict(seed=s, maxiter=maxiter, popsize=popsize) for s in seeds])
    T = np.stack([table_array(r.table) for r in runs])
    filled = T[0] >= 0
    agree = filled & (T == T[0]).all(0)
    T.flags.writeable = False
    agree.flags.writeable = False
    return SeedSpread(seeds, readonly([r.cost for r in runs]), T, agree, int(filled.sum()), runs)


class _Batch:
    """The cost evaluations of several searches, simulated together (:func:`_side_by_side`).

    Each search (a thread) hands its candidate tables to :meth:`evaluate` and waits; when
    every search still running has handed in its tables, one :func:`rule_cost` run
    simulates them all and each search gets its own costs back. Every table is a column
    of its own in that run, so its cost is the one a search alone would have got.
    """

    def __init__(self, n: int):
        self._cond = threading.Condition()
        self._running = n
        self._waiting = {}
        self._costs = {}

    def evaluate(self, key, tables):
        with self._cond:
            self._waiting[key] = tables
            self._run_if_all_in()
            while key not in self._costs:
                self._cond.wait()
            costs = self._costs.pop(key)
        if isinstance(costs, BaseException):
            raise costs
        return costs

    def finished(self) -> None:
        with self._cond:
            self._running -= 1
            self._run_if_all_in()

    def _run_if_all_in(self) -> None:
        if not self._waiting or len(self._waiting) < self._running:
            return
        keys = sorted(self._waiting)
        tables = [self._waiting.pop(k) for k in keys]
        try:
            total = rule_cost(np.concatenate(tables)).total
            ends = np.cumsum([t.shape[0] for t in tables])
            self._costs.update(zip(keys, np.split(np.asarray(total), ends[:-1]), strict=True))
        except BaseException as exc:  # every waiting search raises it
            self._costs.update(dict.fromkeys(keys, exc))
        self._cond.notify_all()


def _side_by_side(calls) -> tuple:
    """``optimise_rules(**kw)`` for each ``kw`` of ``calls``, the searches run side by side.

    The same results as one search after another (each its own seeded DE; the costs are
    equal, see :class:`_Batch`), in about a third of the time for five searches: a
    simulation's cost is mostly per sample, little per column (one search's population,
    36 tables, costs 0.62 s; five searches' 180 tables 1.13 s).
    """
    batch = _Batch(len(calls))
    out = [None] * len(calls)

    def search(k, kw):
        try:
            out[k] = optimise_rules(**kw, evaluate=lambda T: batch.evaluate(k, T))
        except BaseException as exc:  # raised again below, in the caller's thread
            out[k] = exc
        finally:
            batch.finished()

    threads = [threading.Thread(target=search, args=(k, kw), daemon=True)
               for k, kw in enumerate(calls)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in out:
        if isinstance(r, BaseException):
            raise r
    return tuple(out)


@dataclass(frozen=True)
class TableComparison:
    """Several rule tables on three tests (:func:`compare_tables`).

    Parameters
    ----------
    names : tuple of str
        The tables, in order.
    tables : mapping
        name -> rule table.
    chapter6, held_out : mapping
        name -> (5, 3) array of the Table 6.4 figures per joint -- overshoot %,
        rise time s, SSE deg (:func:`lynxlab.results.metrics_row`) -- on the
        Chapter 6 move and on the held-out move.
    cost : mapping
        name -> (Chapter 6 cost, held-out cost), s^2 (:func:`rule_cost`).
    perturbed_cost : mapping
        name -> (n_sets,) cost of the Chapter 6 move on each perturbed motor set, s^2.
    perturbed_overshoot : mapping
        name -> (n_sets, 5) overshoot %, within the cost's horizon.
    runs : mapping
        name -> the Chapter 6 RunResult (for plots).
    settings : mapping
        The arguments the comparison was run with.
    """

    names: tuple
    tables: MappingProxyType
    chapter6: MappingProxyType
    held_out: MappingProxyType
    cost: MappingProxyType
    perturbed_cost: MappingProxyType
    perturbed_overshoot: MappingProxyType
    runs: MappingProxyType
    settings: MappingProxyType

    def summary(self) -> list:
        """Rows ``(name, J ch. 6, J held-out, median J perturbed, worst J perturbed,
        mean overshoot %, mean rise time s, mean SSE deg)`` (means over the joints, Ch. 6)."""
        rows = []
        for n in self.names:
            m = np.nanmean(self.chapter6[n], axis=0)
            pc = self.perturbed_cost[n]
            rows.append((n, *self.cost[n], float(np.median(pc)), float(pc.max()), *map(float, m)))
        return rows


def _figures(res, nj):
    """Table 6.4 figures, (nj, 3), of the first ``nj`` columns of a run."""
    ms = ijc_metrics(result_columns(res, slice(0, nj)))
    return np.array([metrics_row(m) for m in ms], dtype=float)


def compare_tables(tables, *, scalings=None, held_out_deg=HELD_OUT_DEG, spread: float = 0.2,
                   n_sets: int = 10, seed: int = 0, t_end: float = 3.0, dt: float = 1e-3,
                   w_os: float = 0.05, t_horizon: float = 0.8) -> TableComparison:
    """Each table on the Chapter 6 move, a held-out move and perturbed motors.

    The Table 6.4 figures (3 s runs, :func:`lynxlab.ijc.ijc_metrics`) are
    measured on the two moves; on the perturbed motor sets the cost ``J`` and
    the overshoot of :func:`~lynxlab.fuzzy.rule_search.rule_cost` are reported.

    Parameters
    ----------
    tables : mapping
        name -> rule table (e.g. ``{"Table C.2": thesis.TABLE_C_2, "learned": ...}``).
    scalings : mapping, optional
        name -> ``(k_e, k_de, k_u)`` for the tables that do not use the course's factors.
    held_out_deg : sequence of float
        Targets of the held-out move from home, degrees.
    spread, n_sets, seed : float, int, int
        :func:`lynxlab.robustness.perturbed_motors` (``+-spread``, fixed seed).
    t_end, dt : float
        Length and sample time of the runs measured for the figures, s.
    w_os, t_horizon : float
        The cost of :func:`~lynxlab.fuzzy.rule_search.rule_cost`.
    """
    if not hasattr(tables, "items") or not tables:
        raise TypeError("tables must be a non-empty mapping name -> rule table")
    scalings = {} if scalings is None else scalings
    if not hasattr(scalings, "items") or set(scalings) - set(tables):
        raise TypeError("scalings must be a mapping from some of the tables' names to "
                        "(k_e, k_de, k_u)")
    names = tuple(str(k) for k in tables)
    motors = tuple(motor_sequence(LYNX6_MOTORS))
    nj = len(motors)
    home = np.asarray(thesis.HOME_DEG, float)
    held = _angles("held_out_deg", held_out_deg, nj)
    n_sets = positive_int("n_sets", n_sets, maximum=1000)
    sets = perturbed_motors(motors, spread=spread, n_samples=n_sets, seed=seed)
    out = {k: {} for k in ("tab", "c6", "ho", "cost", "pc", "po", "run")}
    As = [_tables(t, len(TERMS7))[:1] for t in tables.values()]  # one table per name
    A = np.concatenate(As)
    ks_all = [_scaling(scalings.get(name), nj) for name in names]
    kw = dict(t_horizon=t_horizon, dt=dt, w_os=w_os)
    # each table's two moves in one run of its own (columns (move, joint)); a batch of
    # tables would change the engine's summation order, and with it the noise digits of
    # the printed SSE figures (1e-12 deg: zero to rounding)
    # (no telemetry: the figures and the kept runs do not read it)
    runs = [_batch_run(a, motors * 2, np.concatenate([thesis.DESIRED_DEG, held]),
                       np.tile(home, 2), t_end, dt, tuple(np.tile(k, 2) for k in ks),
                       record="none")[0]
            for a, ks in zip(As, ks_all, strict=True)]
    # the costs of every table in one run per test: the two moves, the perturbed arms
    c6, ch = (_rule_cost(A, motors=motors, target_deg=target, start_deg=None, scaling=ks_all,
                         **kw)[0].total for target in (thesis.DESIRED_DEG, held))
    cp, _ = _rule_cost(A, motors=[m for s in sets for m in s],
                       target_deg=np.tile(thesis.DESIRED_DEG, n_sets),
                       start_deg=np.tile(home, n_sets),
                       scaling=[tuple(np.tile(k, n_sets) for k in ks) for ks in ks_all], **kw)
    for p, (name, run) in enumerate(zip(names, runs, strict=True)):
        per_set = (cp.itae[p] + w_os * cp.overshoot[p]).reshape(n_sets, nj).sum(-1)
        out["tab"][name] = table_from_array(A[p])
        out["c6"][name] = readonly(_figures(run, nj))
        out["ho"][name] = readonly(_figures(result_columns(run, slice(nj, 2 * nj)), nj))
        out["cost"][name] = (float(c6[p]), float(ch[p]))
        out["pc"][name] = readonly(np.where(cp.diverged[p], DIVERGED_COST, per_set))
        out["po"][name] = readonly(100.0 * cp.overshoot[p].reshape(n_sets, nj))
        out["run"][name] = result_columns(run, slice(0, nj))
    return TableComparison(
        names, *(frozen_mapping(out[k]) for k in ("tab", "c6", "ho", "cost", "pc", "po", "run")),
        frozen_mapping({"held_out_deg": tuple(held), "spread": spread, "n_sets": n_sets,
                        "seed": seed, "t_end": t_end, "dt": dt, "w_os": w_os,
                        "t_horizon": t_horizon}))
