"""Optimising the FLC's rule consequents against a stated cost (thesis Ch. 7 future work).

**The controller.** :class:`TableFLC` is the Table C.2 controller of
:mod:`lynxlab.fuzzy.flc` (same terms, universes, scaling, min AND, min
implication, max aggregation, exact centroid, no-fire ``U = 0``) with one
rule table *per column*: a simulation of ``P`` candidate tables on the five
joints is one run of :func:`lynxlab.engine.simulate` with ``5 P`` columns.
Its evaluation is exact: with triangular partitions on both inputs at most
four cells fire, their strengths and consequents are found by index
arithmetic, and the centroid of the aggregated set is the closed form of
:class:`lynxlab.fuzzy.fast.FastMamdani`. With Table C.2 in every column it
gives the numbers of :func:`lynxlab.fuzzy.flc.thesis_flc`.

**The cost** (:func:`rule_cost`), per candidate, summed over the joints:

.. math:: J = \\sum_j \\Big[\\frac{1}{|\\Delta_j|}\\sum_k t_k\\,|e_j(t_k)|\\,\\Delta t
          \\; + \\; w_{os}\\,\\mathrm{OS}_j\\Big]

-- the ITAE of the error normalised by the step ``Delta_j`` (units s^2),
plus ``w_os`` (s^2) times the overshoot as a fraction of the step, over a
short horizon of the Chapter 6 move.

**The search** (:func:`optimise_rules`): seeded
:func:`scipy.optimize.differential_evolution` (``polish=False``,
``vectorized=True``: one simulation per generation) over the consequent term
index of every filled cell (integers 0..6, ``integrality``). The
parametrisation is *odd*: a cell and its mirror ``(-e, -de)`` share one
variable, the mirror taking the opposite term, so the learned surface keeps
Table C.2's symmetry ``U(-E, -DE) = -U(E, DE)`` and a move in the negative
direction is treated like a positive one. That halves the variables (18 for
Table C.2: 17 mirrored pairs and the cell (NM, NM), whose mirror is empty;
(ZE, ZE) is its own mirror and stays ZE). The starting table is put into the
initial population (``x0``), and DE keeps the best member, so the result is
never worse than the start on the cost.

The comparison of tables on other moves and perturbed motors, and the study of
Sec. 7.7, live in :mod:`lynxlab.results.learned_rules` (a concept module does not
import the book's studies).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from .. import thesis
from ..checks import frozen_mapping, per_joint, positive_int, readonly, real_array, real_scalar
from ..engine import simulate
from ..motor import LYNX6_MOTORS, motor_sequence
from .flc import DEFAULT_K_DE, DEFAULT_K_E, DEFAULT_K_U, TERMS7, FuzzyController, thesis_flc_system
from .wang_mendel import changed_cells, table_array, table_from_array

__all__ = ["TableFLC", "RuleCost", "rule_cost", "odd_groups", "RuleSearch", "optimise_rules",
           "HELD_OUT_DEG", "DIVERGED_COST", "sign_bounds", "result_columns"]

#: Cost given to a table under which a joint runs away within the horizon, s^2.
DIVERGED_COST = 1e3
#: The held-out move (degrees): other targets, two of them negative.
HELD_OUT_DEG = (-60.0, 30.0, -45.0, 90.0, 40.0)


def _tables(tables, n_terms: int) -> np.ndarray:
    """``tables`` (a mapping, an (n, n) array or a (P, n, n) stack) as an int (P, n, n) array."""
    if hasattr(tables, "items"):
        tables = table_array(tables)
    A = np.asarray(tables)
    if A.ndim == 2:
        A = A[None]
    if (A.ndim != 3 or A.shape[1:] != (n_terms, n_terms) or A.shape[0] < 1
            or not np.issubdtype(A.dtype, np.integer)):
        raise ValueError(f"tables must be a rule table mapping or integer arrays of shape "
                         f"(P, {n_terms}, {n_terms}), got {A.dtype} {A.shape}")
    if ((A < -1) | (A >= n_terms)).any():
        raise ValueError(f"tables must hold term indices 0..{n_terms - 1} or -1 (empty)")
    empty = np.flatnonzero((A < 0).all(axis=(1, 2)))
    if empty.size:  # as MamdaniSystem refuses an empty rule base
        raise ValueError(f"tables must hold at least one rule each (a consequent 0.."
                         f"{n_terms - 1}); table(s) {empty.tolist()} have every cell empty (-1)")
    return A.astype(int)


class TableFLC(FuzzyController):
    """The Table C.2 FLC with one rule table per column (exact, vectorised).

    Parameters
    ----------
    tables : mapping, (7, 7) or (m, 7, 7) int array
        Consequent term index per ``[e, de]`` cell (-1: empty), one table per
        column (``m`` = the ``n`` of :meth:`reset`) or one for all columns.
    k_e, k_de, k_u : float or (n,) array
        Scaling factors, as :class:`lynxlab.fuzzy.flc.FuzzyController`.
    u_limit : float, optional
        Voltage limit, V.

    Examples
    --------
    >>> import numpy as np
    >>> from lynxlab import thesis
    >>> from lynxlab.fuzzy import thesis_flc
    >>> c, ref = TableFLC(thesis.TABLE_C_2), thesis_flc()
    >>> E, DE = np.array([30.0, -140.0]), np.array([-20.0, 75.0])
    >>> bool(np.allclose(c.surface(E, DE), ref.surface(E, DE), rtol=1e-12, atol=1e-12))
    True
    """

    def __init__(self, tables, k_e=DEFAULT_K_E, k_de=DEFAULT_K_DE, k_u=DEFAULT_K_U,
                 u_limit=None):
        system = thesis_flc_system()
        self.tables = _tables(tables, len(TERMS7))
        self.tables.flags.writeable = False
        self._ready = False  # FuzzyController.__init__ resets for one column
        super().__init__(system, k_e=k_e, k_de=k_de, k_u=k_u, fast=True, u_limit=u_limit)
        self._ready = True
        # per input: peaks, interval widths (b - a of each interval, as the cell path
        # computes them), last interval index, universe
        self._inputs = []
        for pl, v in zip(self._engine.ins, system.inputs, strict=True):
            p = np.array(pl.b)
            self._inputs.append((p, p[1:] - p[:-1], p.size - 2, v.lo, v.hi))
        # consequent of each cell, an empty cell pointing at a spare eighth slot (see
        # fuzzy_output), flat: cell [i, j] of table c at 49 c + 7 i + j
        m = len(TERMS7)
        self._slot = np.where(self.tables >= 0, self.tables, m).ravel()
        self._slot.flags.writeable = False

    def reset(self, n: int) -> None:
        """Clear the state for ``n`` columns (one table each, or one table for all).

        Parameters
        ----------
        n : int
            Number of columns (joints x tables) of the run.
        """
        super().reset(n)
        if self._ready and self.tables.shape[0] not in (1, self.n):
            raise ValueError(f"TableFLC holds {self.tables.shape[0]} tables but was reset for "
                             f"n={self.n} columns")

    def fuzzy_output(self, E, DE):
        """Crisp ``U`` and "some rule fired" per column (exact closed-form centroid).

        At most four cells fire per column (triangular partitions): cell ``[i, j]`` with
        ``i`` the error's interval and ``j`` the rate's, and its three neighbours
        ``[i, j + 1]``, ``[i + 1, j]``, ``[i + 1, j + 1]``, with strengths the min of the
        two memberships (min AND). Each consequent term's strength is the max over the
        cells that name it (max aggregation), gathered by index; an empty cell fires
        nothing.

        Parameters
        ----------
        E, DE : array_like
            Scaled error and error rate, one per column (or broadcastable); clipped
            to their universes. Column ``k`` uses table ``k`` (or the only table).
        """
        E, DE = np.asarray(E, float), np.asarray(DE, float)
        if E.shape != DE.shape:
            E, DE = np.broadcast_arrays(E, DE)
        if np.isnan(E).any() or np.isnan(DE).any():
            raise ValueError("inputs 'e' and 'de' must not contain NaN")
        shape, n = E.shape, E.size
        mus, ks = [], []
        for x, (p, width, kmax, lo, hi) in zip((E.ravel(), DE.ravel()), self._inputs,
                                               strict=True):
            x = x.clip(lo, hi)
            k = np.searchsorted(p, x, side="right") - 1
            np.minimum(np.maximum(k, 0, out=k), kmax, out=k)
            a, b, h = p[k], p[k + 1], width[k]
            # the same expressions as FastMamdani's cell path (falling, rising edge)
            mus.append((((b - x) / h).clip(0.0, 1.0), ((x - a) / h).clip(0.0, 1.0)))
            ks.append(k)
        (ea, eb), (da, db) = mus
        m = len(TERMS7)
        col, table = self._offsets(n)
        cell = m * ks[0] + ks[1]
        if self.tables.shape[0] > 1:
            cell += table
        # strengths in (n, 8) slots: a column's seven terms and a spare one that the
        # empty cells write to (it is dropped)
        S = np.zeros((m + 1) * n)
        many = n > self._FEW
        fired = np.zeros(n, bool) if many else None
        for w, off in ((np.minimum(ea, da), 0), (np.minimum(ea, db), 1),
                       (np.minimum(eb, da), m), (np.minimum(eb, db), m + 1)):
            term = self._slot[cell + off]
            slot = term + col
            S[slot] = np.maximum(S[slot], w)
            if many:  # a filled cell with a non-zero strength (a max over a short axis
                fired |= (w > 0.0) & (term < m)  # is slow for many columns)
        s = S.reshape(*shape, m + 1)[..., :m].copy()
        # the exact centroid of FastMamdani for this output partition (one implementation)
        U = self._engine._centroid(0, s)
        return U, (fired.reshape(shape) if many else s.max(-1) > 0)

    #: up to this many columns "fired" is the max of the strengths, beyond it it is
    #: gathered with them (the same booleans)
    _FEW = 64

    def _offsets(self, n: int) -> tuple:
        """``(8 arange(n), 49 arange(n))``: each column's first strength slot and first
        cell of its table (read-only; kept for the last ``n``)."""
        last = self.__dict__.get("_last_offsets")
        if last is None or last[0] != n:
            ar = np.arange(n)
            col, table = (len(TERMS7) + 1) * ar, len(TERMS7) ** 2 * ar
            col.flags.writeable = table.flags.writeable = False
            last = self._last_offsets = (n, col, table)
        return last[1], last[2]


def _tile_motors(motors, P):
    return list(motors) * P


class _FiredOnlyFLC(TableFLC):
    """:class:`TableFLC` whose runs record only ``fired`` (the engine's ``telemetry_rows``):
    a cost needs no telemetry, a no-fire count needs one row, not four."""

    _FIRED = ("fired",)

    def telemetry_rows(self):
        """``(("fired",), (1, n) array)`` of the last step (1.0 where a rule fired)."""
        return self._FIRED, self._tele["fired"][None]


class _QuietFLC(TableFLC):
    """:class:`TableFLC` without telemetry (the engine records none)."""

    telemetry = None


def _batch_run(tables, motors, target_deg, start_deg, t_end, dt, scaling=None,
               record="all"):
    """One simulation of every table on every motor: columns ``(table, joint)``.

    ``scaling``: None (the default factors) or ``(k_e, k_de, k_u)``, each a float or
    one value per motor, the same for every table; or a list with one such entry per
    table. ``record``: the telemetry kept in ``res.extra`` -- ``"all"`` (the FLC's E, dE,
    U, fired), ``"fired"`` or ``"none"``; the run itself is the same.
    """
    A = _tables(tables, len(TERMS7))
    P, nj = A.shape[0], len(motors)
    target = np.deg2rad(np.asarray(target_deg, float))
    start = np.deg2rad(np.asarray(start_deg, float))
    if isinstance(scaling, list):  # one scaling per table
        if len(scaling) != P:
            raise ValueError(f"scaling: {len(scaling)} entries for {P} tables")
        ks = tuple(np.concatenate(k) for k in zip(*(_scaling(sc, nj) for sc in scaling),
                                                  strict=True))
    else:
        ks = tuple(np.tile(k, P) for k in _scaling(scaling, nj))
    flc = {"all": TableFLC, "fired": _FiredOnlyFLC, "none": _QuietFLC}[record]
    c = flc(np.repeat(A, nj, axis=0), *ks)
    res = simulate(_tile_motors(motors, P), c, np.tile(target, P), t_end=t_end, dt=dt,
                   theta0=np.tile(start, P) if np.any(start) else None)
    return res, P


def _scaling(scaling, nj):
    """``scaling`` (None or ``(k_e, k_de, k_u)``) as three (nj,) arrays."""
    if scaling is None:
        scaling = (DEFAULT_K_E, DEFAULT_K_DE, DEFAULT_K_U)
    try:
        k_e, k_de, k_u = scaling
    except (TypeError, ValueError):
        raise TypeError(f"scaling must be None or (k_e, k_de, k_u), got {scaling!r}") from None
    return tuple(per_joint(n, k, nj, positive=True)
                 for n, k in (("k_e", k_e), ("k_de", k_de), ("k_u", k_u)))


def _angles(name, v, n):
    a = real_array(name, v, ndim=1)
    if a.size != n:
        raise ValueError(f"{name} must hold one angle per motor ({n}), got {a.size}")
    return a


@dataclass(frozen=True)
class RuleCost:
    """Cost of candidate tables (:func:`rule_cost`): arrays, read-only.

    Parameters
    ----------
    total : ndarray (P,)
        The cost ``J`` of each table, s^2.
    itae : ndarray (P, n_joints)
        Normalised ITAE per joint, s^2.
    overshoot : ndarray (P, n_joints)
        Overshoot as a fraction of the step.
    w_os : float
        Weight of the overshoot term, s^2.
    diverged : ndarray (P,)
        True where a table made a joint run away (its total is :data:`DIVERGED_COST`,
        its figures NaN).
    """

    total: np.ndarray
    itae: np.ndarray
    overshoot: np.ndarray
    w_os: float
    diverged: np.ndarray


def rule_cost(tables, *, motors=LYNX6_MOTORS, target_deg=thesis.DESIRED_DEG,
              start_deg=None, t_horizon: float = 0.8, dt: float = 1e-3,
              w_os: float = 0.05, scaling=None) -> RuleCost:
    """The search's cost ``J`` (module docstring) of each table, in one simulation.

    Parameters
    ----------
    tables : mapping or (P, 7, 7) int array
        Candidate rule tables (see :class:`TableFLC`).
    motors : sequence of DCMotor
        The joint models.
    target_deg, start_deg : sequence of float
        The move, degrees per joint (default the Chapter 6 move; ``start_deg``
        None is the home pose, 0 on every joint).
    t_horizon : float
        Horizon of the cost, s: short, the response has arrived by then.
    dt : float
        Sample time, s.
    w_os : float
        Weight of the overshoot fraction, s^2 (0.05: 10 % overshoot on a joint
        costs as much as an ITAE of 0.005 s^2, about that of a 70 ms lag).
    scaling : (k_e, k_de, k_u), optional
        The FLC's scaling factors, each a float or one per motor (default the
        course's :data:`~lynxlab.fuzzy.flc.DEFAULT_K_E`, ``DEFAULT_K_DE``, ``DEFAULT_K_U``).
    """
    return _rule_cost(tables, motors=motors, target_deg=target_deg, start_deg=start_deg,
                      t_horizon=t_horizon, dt=dt, w_os=w_os, scaling=scaling)[0]


def _rule_cost(tables, *, motors, target_deg, start_deg, t_horizon, dt, w_os, scaling,
               fired=False):
    """:func:`rule_cost`, and with ``fired=True`` also the runs' ``fired`` record.

    ``scaling`` may also be a list, one scaling per table (:func:`_batch_run`). Returns
    ``(RuleCost, F)``: ``F`` None, or a ``(T, P, n_joints)`` float array, 1.0 where a rule
    fired, taken from the very runs that gave the cost (NaN for a table that ran away).
    """
    motors = tuple(motor_sequence(motors, "motors"))
    target = _angles("target_deg", target_deg, len(motors))
    start = _angles("start_deg", np.zeros(len(motors)) if start_deg is None else start_deg,
                    len(motors))
    t_horizon = real_scalar("t_horizon", t_horizon, positive=True, unit="s")
    w_os = real_scalar("w_os", w_os, nonneg=True)
    step = np.deg2rad(target - start)
    if not np.all(step != 0):
        raise ValueError("target_deg must differ from start_deg on every joint (the cost is "
                         "normalised by the step)")
    A = _tables(tables, len(TERMS7))
    nj = len(motors)
    itae = np.zeros((A.shape[0], nj))
    os_ = np.zeros((A.shape[0], nj))
    bad = np.zeros(A.shape[0], bool)
    F = None
    todo = [np.arange(A.shape[0])]
    while todo:
        idx = todo.pop()
        sc = [scaling[i] for i in idx] if isinstance(scaling, list) else scaling
        res, P = _batch_run(A[idx], motors, target, start, t_horizon, dt, sc,
                            record="fired" if fired else "none")
        if not res.completed:
            # the engine stops the whole run when one column runs away: split the batch
            # and give a runaway table the cost DIVERGED_COST
            if idx.size == 1:
                bad[idx] = True
            else:
                todo += [idx[: idx.size // 2], idx[idx.size // 2:]]
            continue
        e = np.abs(res.e).reshape(-1, P, nj)
        itae[idx] = (res.t[:, None, None] * e).sum(0) * res.dt / np.abs(step)
        y = (res.theta.reshape(-1, P, nj) - np.deg2rad(start)) / step
        os_[idx] = np.maximum(y.max(0) - 1.0, 0.0)
        if fired:
            if F is None:
                F = np.full((res.t.size, A.shape[0], nj), np.nan)
            F[:, idx] = res.extra["fired"].reshape(-1, P, nj)
    total = np.where(bad, DIVERGED_COST, (itae + w_os * os_).sum(-1))
    itae[bad] = os_[bad] = np.nan
    return RuleCost(readonly(total), readonly(itae), readonly(os_), w_os, readonly(bad)), F


def odd_groups(table) -> tuple:
    """The odd parametrisation of a table's filled cells (see module docstring).

    Parameters
    ----------
    table : mapping or (7, 7) int array
        The starting table.

    Returns
    -------
    tuple of ((i, j), mirror or None)
        One entry per decision variable: a filled cell ``[e, de]`` and its
        mirror cell ``(6 - i, 6 - j)`` if that is filled too. The centre
        cell is left out (it stays as it is).
    """
    A = _tables(table, len(TERMS7))[0]
    n = A.shape[0] - 1
    out, seen = [], set()
    for j in range(n + 1):
        for i in range(n + 1):
            if A[i, j] < 0 or (i, j) in seen or (i, j) == (n - i, n - j):
                continue
            m = (n - i, n - j)
            mirror = m if A[m] >= 0 else None
            seen.update({(i, j), m})
            out.append(((i, j), mirror))
    return tuple(out)


def sign_bounds(table, groups) -> list:
    """Per variable, the term indices it may take: the sign of the starting consequent kept.

    A positive consequent may become any of ZE..PB, a negative one NB..ZE, a
    ZE one NS..PS. The search thus never turns a rule into one that pushes
    the joint the other way (a positive-feedback table, which makes joints
    run away), and the space shrinks from 7 to at most 4 levels per variable.

    Parameters
    ----------
    table : mapping or (7, 7) int array
        The starting table.
    groups : tuple
        From :func:`odd_groups`.
    """
    A = _tables(table, len(TERMS7))[0]
    z = (A.shape[0] - 1) // 2
    out = []
    for (i, j), _ in groups:
        c = A[i, j]
        out.append((z, 2 * z) if c > z else (0, z) if c < z else (z - 1, z + 1))
    return out


def _decode(X, groups, base):
    """Decision matrix ``X`` (N, S) -> tables (S, 7, 7)."""
    X = np.rint(np.atleast_2d(np.asarray(X, float).T).T).astype(int)
    n = base.shape[0] - 1
    T = np.repeat(base[None], X.shape[1], axis=0)
    for g, ((i, j), m) in enumerate(groups):
        T[:, i, j] = X[g]
        if m is not None:
            T[:, m[0], m[1]] = n - X[g]
    return T


@dataclass(frozen=True)
class RuleSearch:
    """Result of :func:`optimise_rules`.

    Parameters
    ----------
    start, table : mapping
        The starting table and the best table found (read-only ``{(e, de): u}``).
    cost_start, cost : float
        Their cost ``J``, s^2.
    changed : tuple
        ``(e, de, before, after)`` for each changed cell.
    history : np.ndarray
        Best cost after each generation, s^2.
    n_variables, n_evaluations : int
        Decision variables and candidate tables simulated.
    seconds : float
        Wall time of the search, s.
    settings : mapping
        The arguments (seed, population, horizon, ...).
    """

    start: MappingProxyType
    table: MappingProxyType
    cost_start: float
    cost: float
    changed: tuple
    history: np.ndarray
    n_variables: int
    n_evaluations: int
    seconds: float
    settings: MappingProxyType


def optimise_rules(start=thesis.TABLE_C_2, *, seed: int = 0, popsize: int = 2,
                   maxiter: int = 12, motors=LYNX6_MOTORS, target_deg=thesis.DESIRED_DEG,
                   t_horizon: float = 0.8, dt: float = 1e-3, w_os: float = 0.05,
                   evaluate=None) -> RuleSearch:
    """Search the consequents of ``start``'s filled cells with seeded differential evolution.

    Parameters
    ----------
    start : mapping or (7, 7) int array
        The starting table (default Table C.2); its filled cells are searched,
        its empty cells stay empty.
    seed : int
        Seed of :func:`scipy.optimize.differential_evolution` (same seed, same result).
    popsize : int
        Population = ``popsize`` x number of variables (:func:`odd_groups`).
    maxiter : int
        Generations at most.
    motors, target_deg, t_horizon, dt, w_os : see rule_cost
        The cost, as :func:`rule_cost`.
    evaluate : callable, optional
        ``evaluate(tables) -> (P,) costs`` for a (P, 7, 7) array of candidate tables; it
        must return :func:`rule_cost`'s ``total`` with the arguments above (the default).
        :func:`lynxlab.results.learned_rules.seed_spread` passes one that simulates the
        candidates of several searches in one run.
    """
    from scipy.optimize import differential_evolution  # heavy, used only here

    base = _tables(start, len(TERMS7))[0]
    seed = positive_int("seed", seed, minimum=0)
    popsize = positive_int("popsize", popsize, minimum=1, maximum=100)
    maxiter = positive_int("maxiter", maxiter, maximum=10_000)
    groups = odd_groups(base)
    if not groups:
        raise ValueError("start has no filled cell to search")
    kw = dict(motors=motors, target_deg=target_deg, t_horizon=t_horizon, dt=dt, w_os=w_os)
    n_eval, history = [0], []

    if evaluate is not None and not callable(evaluate):
        raise TypeError(f"evaluate must be None or a callable tables -> costs, got {evaluate!r}")
    if evaluate is None:
        def evaluate(T):
            return rule_cost(T, **kw).total

    def cost(X):
        T = _decode(X, groups, base)
        n_eval[0] += T.shape[0]
        return np.asarray(evaluate(T))

    x0 = np.array([base[c] for c, _ in groups], dtype=float)
    cost_start = float(cost(x0[:, None])[0])
    t0 = time.perf_counter()
    res = differential_evolution(
        cost, sign_bounds(base, groups), x0=x0, seed=seed, popsize=popsize,
        maxiter=maxiter, polish=False, vectorized=True, updating="deferred",
        integrality=np.ones(len(groups), bool),
        callback=lambda intermediate_result: history.append(float(intermediate_result.fun)))
    seconds = time.perf_counter() - t0
    best = _decode(res.x[:, None], groups, base)[0]
    start_map, best_map = table_from_array(base), table_from_array(best)
    return RuleSearch(start_map, best_map, cost_start, float(res.fun),
                      tuple(changed_cells(start_map, best_map)), readonly(history),
                      len(groups), n_eval[0], seconds,
                      frozen_mapping({"seed": seed, "popsize": popsize, "maxiter": maxiter,
                                      "t_horizon": t_horizon, "dt": dt, "w_os": w_os,
                                      "target_deg": tuple(target_deg),
                                      "generations": int(res.nit), "message": res.message}))


def result_columns(res, cols):
    """The :class:`~lynxlab.engine.RunResult` of some columns of a batched run.

    Each column set is judged on its own (:meth:`lynxlab.engine.RunResult.columns`).

    Parameters
    ----------
    res : RunResult
        A run of several tables (or combinations) side by side.
    cols : slice or index array
        Its columns to keep (telemetry is dropped).
    """
    return res.columns(cols)
