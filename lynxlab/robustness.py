"""Robustness of a controller to motor-parameter uncertainty (Monte Carlo).

Chapter 4 of the thesis closes with the claim that a fuzzy logic controller is
"more robust" than a classical one, and §1.2.1 notes that load and parameter
variations degrade fixed-gain control, but the thesis never varies a parameter.
This module does: every motor parameter of every joint is scaled by an
independent factor drawn uniformly from ``[1 - spread, 1 + spread]`` (seeded, so
a run is reproducible), the Chapter 6 move is repeated with the same controller
design, and the spread of the step-response figures measures how sensitive the
design is.

The controller is *designed on the nominal motors* and then run on the perturbed
ones: that is what uncertainty means for a real arm, whose true parameters are
never the data-sheet values.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass

import numpy as np

from . import thesis
from .checks import as_real, positive_int, readonly, real_array, real_scalar
from .engine.loop import DIVERGENCE_LIMIT_RAD
from .engine.stability import run_verdict
from .ijc import ijc_metrics, run_ijc
from .metrics import step_figures
from .motor import LYNX6_MOTORS, DCMotor, motor_sequence

__all__ = ["PARAMETERS", "perturbed_motors", "MonteCarloResult", "monte_carlo", "SpreadCI",
           "spread_ci"]

#: The DCMotor fields that are perturbed (the gear ratio is a known design value).
PARAMETERS = ("Jm", "Bm", "Kb", "Kt", "Ra", "La")


def perturbed_motors(motors=LYNX6_MOTORS, spread: float = 0.2, n_samples: int = 20,
                     seed: int = 0) -> list[tuple[DCMotor, ...]]:
    """``n_samples`` copies of ``motors`` with every parameter of :data:`PARAMETERS` scaled.

    Each factor is drawn independently from ``U(1 - spread, 1 + spread)``;
    ``Kt`` and ``Kb`` share one factor per motor (in SI units they are the same
    constant of the machine).

    Parameters
    ----------
    motors : sequence of DCMotor
    spread : float
        Relative half-width of the uniform spread, in ``[0, 0.9]``.
    n_samples : int
        Number of perturbed sets, >= 1.
    seed : int
        Seed of the numpy generator (fixed: the book is deterministic).
    """

    motors = tuple(motor_sequence(motors))
    spread = real_scalar("spread", spread)
    if not 0.0 <= spread <= 0.9:
        raise ValueError(f"spread must be in [0, 0.9] (relative), got {spread!r}")
    n_samples = positive_int("n_samples", n_samples, maximum=100_000)
    seed = positive_int("seed", seed, minimum=0)
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(int(n_samples)):
        sample = []
        for m in motors:
            f = rng.uniform(1.0 - spread, 1.0 + spread, size=len(PARAMETERS))
            f[PARAMETERS.index("Kb")] = f[PARAMETERS.index("Kt")]
            sample.append(dataclasses.replace(
                m, **{p: getattr(m, p) * fi for p, fi in zip(PARAMETERS, f, strict=True)}))
        out.append(tuple(sample))
    return out


@dataclass(frozen=True)
class MonteCarloResult:
    """Step figures of every run: arrays of shape ``(n_samples, n_joints)``.

    ``overshoot_pct`` [%], ``rise_time`` [s], ``sse`` [rad]; ``stable`` is
    ``(n_samples,)``. Runs that could not be measured hold NaN.
    """

    overshoot_pct: np.ndarray
    rise_time: np.ndarray
    sse: np.ndarray
    stable: np.ndarray

    def summary(self) -> dict:
        """Per figure: (median, 95th percentile, worst) over runs and joints, NaN ignored."""
        out = {}
        for name in ("overshoot_pct", "rise_time", "sse"):
            a = getattr(self, name)
            a = a[np.isfinite(a)]
            out[name] = ((float(np.median(a)), float(np.percentile(a, 95)), float(a.max()))
                         if a.size else (np.nan, np.nan, np.nan))
        out["unstable_runs"] = int((~self.stable).sum())
        return out


def _stack(motor_sets):
    try:
        motor_sets = [tuple(motor_sequence(ms, "motor_sets[i]")) for ms in motor_sets]
    except TypeError:
        raise TypeError(f"motor_sets must be a sequence of motor sequences, got "
                        f"{motor_sets!r}") from None
    if not motor_sets:
        raise ValueError("motor_sets must hold at least one set of motors")
    if len({len(ms) for ms in motor_sets}) > 1:
        raise ValueError("motor_sets must all hold the same number of motors")
    return motor_sets


def _failing_columns(res, k, n):
    """The columns of a batch of ``k`` trials (``n`` columns each) that fail the rule.

    A trial is stable when none of its columns fails, and a failing column gets NaN
    figures (as :meth:`lynxlab.engine.RunResult.metrics` of the trial run alone). The rule
    judges each column on its own once the judged segment (after the last change of the
    reference or the load) is fixed, so when every trial has the same reference and load
    one verdict over all columns names them
    (:attr:`~lynxlab.engine.stability.StabilityVerdict.joints`) in one pass over the record;
    otherwise (or when the record itself is unbounded) it is one verdict per trial. That
    verdict is the run's own :attr:`~lynxlab.engine.RunResult.verdict` when the run had no
    joint limits (the same rule on the same record).
    """
    T = res.t.size
    r3, d3 = res.r.reshape(T, k, n), res.d.reshape(T, k, n)
    if (r3 == r3[:, :1]).all() and (d3 == d3[:, :1]).all():
        # the run's own verdict is this one when it was judged without joint limits
        # (run_ijc's): no second pass over the (T, k n) record
        v = (res.verdict if res.limits is None and res.completed
             else run_verdict(res.t, res.r, res.theta, d=res.d))
        if v.part != "bounded":
            return np.array(v.joints, dtype=int)
    bad = []
    for m in range(k):
        cols = slice(m * n, (m + 1) * n)
        v = run_verdict(res.t, res.r[:, cols], res.theta[:, cols], d=res.d[:, cols])
        bad += [m * n + j for j in v.joints] if not v.stable else []
    return np.array(bad, dtype=int)


def monte_carlo(make_controller, motor_sets, *, t_end: float = 3.0, dt: float = 1e-3,
                target_deg=None, batch: int | None = 200) -> MonteCarloResult:
    """Run the Chapter 6 move once per motor set with a freshly made controller.

    With ``batch`` set (default 200) the trials run ``batch`` at a time as the columns of
    one engine call (``controller.tiled(k)``, see :meth:`lynxlab.pid.PID.tiled`), and are
    measured by :func:`lynxlab.metrics.step_figures`: the same numbers as one
    :func:`lynxlab.ijc.run_ijc` per trial (``batch=None``; the tests hold the two to
    rounding), at a cost linear in the number of trials and with bounded memory. A trial
    that diverges is re-run on its own, so it cannot stop the others.

    Parameters
    ----------
    make_controller : callable
        ``make_controller() -> controller`` (designed on the nominal motors).
    motor_sets : sequence of sequences of DCMotor
        From :func:`perturbed_motors`.
    t_end, dt : float
        Run length and sample time, s.
    target_deg : array (n,), optional
        Target joint angles, degrees (default :data:`lynxlab.thesis.DESIRED_DEG`).
    batch : int or None
        Trials per engine call (needs a controller with ``tiled``); None: one call per
        trial.
    """

    if not callable(make_controller):
        raise TypeError(f"make_controller must be callable, got {make_controller!r}")
    motor_sets = _stack(motor_sets)
    N, n = len(motor_sets), len(motor_sets[0])
    target = real_array("target_deg", thesis.DESIRED_DEG if target_deg is None else target_deg)
    if target.shape != (n,):
        raise ValueError(f"target_deg must hold one target angle per joint (degrees), shape "
                         f"({n},) for motor sets of {n} motors, got shape {target.shape}")
    figs = np.full((3, N, n), np.nan)
    stable = np.ones(N, dtype=bool)
    proto = make_controller() if batch is not None else None
    if proto is not None and not callable(getattr(proto, "tiled", None)):
        proto = None
    if proto is not None:
        batch = positive_int("batch", batch)
    alone = []
    for c0 in range(0, N if proto is not None else 0, batch or 1):
        todo = list(range(c0, min(N, c0 + batch)))
        while todo:
            motors = [m for i in todo for m in motor_sets[i]]
            res = run_ijc(proto.tiled(len(todo)), motors=motors,
                          target_deg=np.tile(target, len(todo)), t_end=t_end, dt=dt)
            if res.completed:  # no column diverged: each trial judged by the rule
                f = step_figures(res.t, res.theta, res.r[-1], res.theta[0])
                for k, a in enumerate((f.overshoot_pct, f.rise_time, f.sse)):
                    figs[k, todo] = a.reshape(len(todo), n)
                if not res.stable:
                    bad = _failing_columns(res, len(todo), n)
                    rows = np.asarray(todo)[bad // n]
                    stable[rows] = False
                    figs[:, rows, bad % n] = np.nan
                break
            # the trials whose angles left the bound run alone; the rest again
            th = res.theta[-1].reshape(len(todo), n)
            bad = ~(np.abs(th) <= 0.5 * DIVERGENCE_LIMIT_RAD).all(axis=1)
            if not bad.any():  # cannot tell which: all alone
                bad[:] = True
            alone += [i for i, b in zip(todo, bad, strict=True) if b]
            todo = [i for i, b in zip(todo, bad, strict=True) if not b]
    for i in (alone if proto is not None else range(N)):
        res = run_ijc(make_controller(), motors=motor_sets[i], target_deg=target, t_end=t_end,
                      dt=dt)
        ms = ijc_metrics(res)
        for k, name in enumerate(("overshoot_pct", "rise_time", "sse")):
            figs[k, i] = [getattr(m, name) for m in ms]
        stable[i] = res.stable
    return MonteCarloResult(figs[0], figs[1], figs[2], stable)


@dataclass(frozen=True)
class SpreadCI:
    """Bootstrap confidence interval of a per-joint spread (see :func:`spread_ci`).

    Parameters
    ----------
    estimate : ndarray (n,)
        The statistic on the trials themselves (per joint).
    low, high : ndarray (n,)
        The percentile bootstrap interval at ``level``.
    level : float
        Confidence level (e.g. 0.95).
    n_boot : int
        Number of bootstrap resamples.
    """

    estimate: np.ndarray
    low: np.ndarray
    high: np.ndarray
    level: float
    n_boot: int

    def __post_init__(self):
        for name in ("estimate", "low", "high"):
            object.__setattr__(self, name, readonly(getattr(self, name)))


def _figure(name, value) -> np.ndarray:
    """A (trials, n) float copy; NaN allowed (an unmeasured figure), inf not."""
    arr = np.array(as_real(name, value, "an array (trials, n) of real numbers"))
    if arr.ndim != 2 or arr.shape[0] < 2 or arr.shape[1] < 1:
        raise ValueError(f"{name} must have shape (trials >= 2, n >= 1), got {arr.shape}")
    if np.isinf(arr).any():
        raise ValueError(f"{name} must not hold inf (NaN marks an unmeasured figure)")
    few = np.flatnonzero((~np.isnan(arr)).sum(axis=0) < 2)
    if few.size:
        raise ValueError(f"{name} must hold at least 2 measured (non-NaN) trials per column; "
                         f"column(s) {few.tolist()} hold fewer, so their spread is undefined")
    return arr


def _spread(a, q_lo, q_hi, axis):
    """``P_hi - P_lo`` of ``a`` along ``axis``: numpy's default ("linear") percentiles.

    Read off one sort (several times quicker than two ``np.percentile`` partitions on a
    bootstrap's (resamples, trials, n) array); with NaN present, :func:`_nan_spread`.
    """
    if np.isnan(a).any():
        return _nan_spread(a, q_lo, q_hi, axis)
    x = np.sort(np.moveaxis(a, axis, -1), axis=-1)
    N = x.shape[-1]

    def pick(q):
        h = (N - 1) * q / 100.0
        i = int(math.floor(h))
        j = min(i + 1, N - 1)
        return x[..., i] + (x[..., j] - x[..., i]) * (h - i)

    return pick(q_hi) - pick(q_lo)


def _nan_spread(a, q_lo, q_hi, axis):
    """``np.nanpercentile(a, [q_hi])  - np.nanpercentile(a, [q_lo])`` along ``axis``, bit for bit.

    ``np.nanpercentile`` drops the NaN of every 1-D slice and interpolates its sorted
    values one slice at a time (``apply_along_axis``: 5000 Python-level calls on a
    bootstrap's (1000, 1000, 5) array). Here one sort puts every slice's NaN last and
    numpy's own "linear" rule is applied to all slices at once, with its exact operations
    (virtual index ``(c - 1) * (q / 100)`` for ``c`` measured values, its two-sided lerp);
    a slice with no measured value gives NaN, as numpy does.
    """
    x = np.sort(np.moveaxis(a, axis, -1), axis=-1)  # NaN sort last
    c = (~np.isnan(x)).sum(axis=-1)
    top = np.maximum(c - 1, 0)[..., None]

    def pick(q):
        virtual = (c - 1) * np.true_divide(q, 100)
        prev = np.floor(virtual)
        last = virtual >= c - 1  # numpy's index -1 (the last measured value) there
        gamma = (virtual - np.where(last, -1.0, prev))[..., None]
        i = np.where(last, c - 1, prev).astype(np.intp)[..., None]
        lo = np.take_along_axis(x, np.maximum(i, 0), axis=-1)
        hi = np.take_along_axis(x, np.clip(i + 1, 0, top), axis=-1)
        diff = hi - lo
        out = lo + diff * gamma
        np.subtract(hi, diff * (1 - gamma), out=out, where=gamma >= 0.5)
        return out[..., 0]

    s = pick(q_hi) - pick(q_lo)
    s[c == 0] = np.nan
    return s


def spread_ci(a, b=None, *, q=(5.0, 95.0), n_boot: int = 1000, level: float = 0.95,
              seed: int = 0) -> SpreadCI:
    """Per-joint spread ``P95 - P5`` over trials, with a percentile-bootstrap interval.

    The trials (rows) are resampled with replacement ``n_boot`` times (a seeded
    ``numpy.random.Generator``; Efron & Tibshirani, *An Introduction to the Bootstrap*,
    1993, ch. 13). With ``b`` given the statistic is the *paired* difference
    ``spread(a) - spread(b)``: the same resampled trials for both, since both controllers
    ran on the same perturbed motors.

    Parameters
    ----------
    a : array (trials, n)
        One figure per trial and joint (e.g. ``MonteCarloResult.overshoot_pct``).
    b : array (trials, n), optional
        The same figure of another controller on the same trials.
    q : (float, float)
        The two percentiles whose distance is the spread.
    n_boot : int
        Number of resamples (>= 100).
    level : float
        Confidence level, in (0, 1).
    seed : int
        Seed of the generator.

    Examples
    --------
    The spread P95 - P5 of a standard normal is 2 x 1.645 = 3.29; 4000 draws estimate it,
    and the interval holds the true value:

    >>> import numpy as np
    >>> x = np.random.default_rng(1).normal(size=(4000, 1))
    >>> ci = spread_ci(x, n_boot=200)
    >>> print(np.round([ci.low[0], ci.estimate[0], ci.high[0]], 2))
    [3.21 3.3  3.37]
    """
    a = _figure("a", a)
    if b is not None:
        b = _figure("b", b)
        if b.shape != a.shape:
            raise ValueError(f"b must have the shape of a {a.shape}, got {b.shape}")
    n_boot = positive_int("n_boot", n_boot, minimum=100, maximum=100_000)
    level = real_scalar("level", level)
    if not 0.0 < level < 1.0:
        raise ValueError(f"level must be in (0, 1), got {level!r}")
    seed = positive_int("seed", seed, minimum=0)
    q_arr = real_array("q", q)
    if q_arr.shape != (2,):
        raise ValueError(f"q must be two percentiles (lo, hi), e.g. (5, 95), got {q!r}")
    q_lo, q_hi = (float(v) for v in q_arr)
    if not 0.0 <= q_lo < q_hi <= 100.0:
        raise ValueError(f"q must be two percentiles 0 <= lo < hi <= 100, got {q!r}")

    def stat(x, y, axis):
        s = _spread(x, q_lo, q_hi, axis)
        return s if y is None else s - _spread(y, q_lo, q_hi, axis)

    est = stat(a, b, 0)
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, a.shape[0], size=(n_boot, a.shape[0]))
    with warnings.catch_warnings():  # a resample that drew no measured trial of a column
        warnings.filterwarnings("ignore", "All-NaN slice", RuntimeWarning)  # gives NaN,
        boot = stat(a[idx], None if b is None else b[idx], 1)  # dropped below; (n_boot, n)
    alpha = 100.0 * (1.0 - level) / 2.0
    lo, hi = np.nanpercentile(boot, [alpha, 100.0 - alpha], axis=0)
    return SpreadCI(est, lo, hi, level, n_boot)
