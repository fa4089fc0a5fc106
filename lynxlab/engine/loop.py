"""The closed-loop engine: n DC-motor joints under any controller, at a fixed sample time.

What this module holds: :func:`simulate`, the sampled closed loop of n DC-motor joints;
:func:`discretize` (the exact zero-order-hold model of one motor, also used by the tests);
and :class:`OpenLoop` (a fixed-voltage "controller"). Runs return a
:class:`~lynxlab.engine.result.RunResult`; loads are :class:`~lynxlab.engine.loads.LoadStep`.

How a run goes (design.md section 3). With sample time ``dt`` and ``t_k = k dt``,
``k = 0 .. N`` (``N = round(t_end/dt)``), at every sample ``k``:

1. measure ``y_k = theta(t_k)``, read the reference ``r_k`` and the load ``d_k``;
2. ``u_k = controller.step(r_k, y_k, dt)`` (once per sample), plus
   ``feedforward.step(d_k, dt)`` if given, then clipped to ``+-u_limit``;
3. hold ``u_k`` and ``d_k`` constant over ``[t_k, t_k+1)`` and advance the plant
   exactly: ``x_{k+1} = Ad x_k + Bv u_k + Bw d_k`` with ``Ad, Bv, Bw`` from the matrix
   exponential of the augmented matrix (zero-order hold, no integration error).

A plain :class:`~lynxlab.pid.PID` without voltage limit or feedforward, on a constant
reference and at most :data:`DENSE_MAX_JOINTS` joints, makes the whole loop linear: it is
then run in closed form
(:func:`lynxlab.engine.linear_pid.closed_form_run`, the same numbers to rounding, the
controller left in the state the samples would have left it in).

All joints advance together, each with its own ``3 x 3`` block: a batch of independent
runs is just more columns (one motor per column; identical motors are discretised once),
and the cost of a sample grows linearly with the number of columns.

A load step ``LoadStep(time, torque, joint)`` is active from the first sample ``t_k``
with ``t_k >= time`` (steps between samples are rounded up to the next sample); load
torques are on the joint side and enter through ``1/gr`` (eq. 2.24). Divergence: the run
stops early, with ``stable=False`` and a ``reason``, as soon as a state is not finite or
the ``|theta|`` of any joint exceeds :data:`DIVERGENCE_LIMIT_RAD`; the arrays then end at the
last good sample (no NaN, no overflow).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..checks import (
    MAX_SAMPLES,
    as_real,
    controller_protocol,
    per_joint,
    positive_int,
    real_array,
    real_scalar,
)
from ..motor import DCMotor, motor_sequence
from ..pid import PID
from .loads import LoadStep, check_loads, load_samples
from .result import RunResult

#: A joint angle beyond this (rad, about 16 turns) means the loop has diverged.
DIVERGENCE_LIMIT_RAD = 100.0


#: Up to this many joints one dense product advances the plant; beyond it, per-joint
#: blocks on (n,) rows (linear cost; the dense product grows as n**2).
DENSE_MAX_JOINTS = 24


class OpenLoop:
    """A "controller" that ignores r and y and applies a given voltage (open-loop tests).

    Parameters
    ----------
    voltage : float, array (n,), or callable ``t -> volts``
        The armature voltage; a callable is evaluated at ``t_k = k dt`` (the object
        counts its own samples from ``reset``).
    """

    def __init__(self, voltage):
        if not callable(voltage):

            voltage = real_array("voltage", voltage, ndim=(0, 1), nonempty=True)
            voltage.flags.writeable = False
        self.voltage = voltage

    def reset(self, n: int) -> None:

        n = positive_int("n", n)
        if not callable(self.voltage) and self.voltage.ndim == 1 and self.voltage.size not in (
                1, n):
            raise ValueError(f"voltage has {self.voltage.size} entries but the loop has n={n}")
        self._n, self._k = n, 0

    def step(self, r, y, dt):
        v = self.voltage(self._k * dt) if callable(self.voltage) else self.voltage
        self._k += 1
        return per_joint("voltage", v, self._n)


def discretize(motor: DCMotor, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exact zero-order-hold model ``(Ad, Bv, Bw)`` of one motor for sample time ``dt``.

    ``expm([[A, B, Bd], [0, 0, 0]] dt) = [[Ad, Bv, Bw], [0, I, 0] ...]``: the standard
    augmented-matrix construction (the same as ``control.c2d(..., 'zoh')``).

    Parameters
    ----------
    motor : DCMotor
        The motor.
    dt : float
        Sample time, s (> 0).

    Raises
    ------
    TypeError
        If ``motor`` is not a :class:`~lynxlab.motor.DCMotor` or ``dt`` not a number.
    ValueError
        If ``dt`` is not a finite number > 0, or the motor's time constants are so far
        from ``dt`` that the exponential cannot be computed in floating point.
    """
    if not isinstance(motor, DCMotor):
        raise TypeError(f"motor must be a DCMotor, got {type(motor).__name__}")
    dt = real_scalar("dt", dt, positive=True, unit="s")
    Ad, Bv, Bw = discretize_many([motor], dt)
    return Ad[0], Bv[0], Bw[0]


def discretize_many(motors: Sequence[DCMotor], dt: float):
    """:func:`discretize` for many motors at once: ``(Ad, Bv, Bw)`` of shapes (n, 3, 3), (n, 3).

    Identical motors are discretised once (one batched matrix exponential over the
    distinct ones), so thousands of Monte Carlo columns cost one call.

    Parameters
    ----------
    motors : sequence of DCMotor
        One per column.
    dt : float
        Sample time, s (> 0).
    """
    from scipy.linalg import expm

    dt = real_scalar("dt", dt, positive=True, unit="s")
    index: dict[DCMotor, int] = {}
    which = np.fromiter((index.setdefault(m, len(index)) for m in motors), dtype=np.intp)
    distinct = list(index)
    M = np.zeros((len(distinct), 5, 5))
    for i, m in enumerate(distinct):
        A, B, Bd, _ = m.matrices()
        M[i, :3, :3] = A
        M[i, :3, 3] = B
        M[i, :3, 4] = Bd
    with np.errstate(all="ignore"):
        Mdt = M * dt
        ok = np.isfinite(Mdt).all(axis=(1, 2))
        E = np.full_like(M, np.nan)
        if ok.any():
            E[ok] = expm(Mdt[ok])
    bad = ~np.isfinite(E).all(axis=(1, 2))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"motor {distinct[i]!r} cannot be discretised with dt={dt:g} s: its model matrix "
            f"has entries up to {np.abs(M[i]).max():.3g} 1/s, and exp(A dt) is not finite in "
            "floating point (check La, Jm and dt)"
        )
    E = E[which]
    return E[:, :3, :3], E[:, :3, 3], E[:, :3, 4]


def _plants(plants) -> list[DCMotor] | DCMotor:
    """One motor (broadcast to every joint) or a validated list of them."""
    return plants if isinstance(plants, DCMotor) else motor_sequence(plants, "plants")


def _sample(value, what: str) -> np.ndarray:
    """One reference value as a float array; TypeError naming ``what`` for a non-number."""
    return as_real(what, value, "a real number or an array of joint angles (rad)")


def _reference(reference, t: np.ndarray, n: int | None) -> np.ndarray:
    """The reference as a (T, n) float array (n inferred when None)."""
    T = t.size
    if callable(reference):
        first = np.atleast_1d(_sample(reference(float(t[0])), "reference(t)"))
        if first.ndim != 1 or first.size == 0:
            raise ValueError(f"reference(t) must return a scalar or (n,), got shape {first.shape}")
        m = first.size if n is None else n
        if first.size not in (1, m):
            raise ValueError(f"reference(t) must return a scalar or ({m},), got {first.size}")
        if T * m > MAX_SAMPLES:
            raise ValueError(f"t_end/dt = {T - 1} samples x {m} joints is too long a record "
                             f"(> {MAX_SAMPLES:g})")
        R = np.empty((T, m))
        R[0] = first
        for k in range(1, T):
            v = _sample(reference(float(t[k])), "reference(t)")
            if v.shape not in ((), (1,), (m,)):
                raise ValueError(f"reference(t) changed shape to {v.shape} at t={t[k]:g}")
            R[k] = v
            if not np.all(np.isfinite(R[k])):
                raise ValueError(f"reference(t) must be finite, got {v!r} at t={t[k]:g} s")
    else:
        a = _sample(reference, "reference")
        if a.size == 0:
            raise ValueError("reference must hold at least one joint angle, got an empty array")
        if a.ndim <= 1:
            a = np.atleast_1d(a)
            m = a.size if n is None else n
            if a.size not in (1, m):
                raise ValueError(f"reference must have shape ({m},), got {a.shape}")
            if T * m > MAX_SAMPLES:
                raise ValueError(f"t_end/dt = {T - 1} samples x {m} joints is too long a "
                                 f"record (> {MAX_SAMPLES:g})")
            R = np.broadcast_to(a, (T, m)).copy()
        elif a.ndim == 2:
            m = a.shape[1] if n is None else n
            if a.shape[0] != T or a.shape[1] not in (1, m):
                raise ValueError(
                    f"reference samples must have shape ({T}, {m}) for t_end/dt, got {a.shape}"
                )
            R = np.broadcast_to(a, (T, m)).copy()
        else:
            raise ValueError(f"reference must be (n,), (T, n) or callable, got shape {a.shape}")
    if not np.all(np.isfinite(R)):
        raise ValueError("reference must be finite (it contains NaN or inf)")
    if np.abs(R).max() > DIVERGENCE_LIMIT_RAD:
        raise ValueError(f"reference must stay within +-{DIVERGENCE_LIMIT_RAD:g} rad (beyond "
                         f"it the engine declares divergence), got up to {np.abs(R).max():.3g}")
    return R


def sample_count(t_end, dt: float) -> int:
    """``N = round(t_end / dt)``, the number of steps of a run, checked.

    Parameters
    ----------
    t_end : float
        Final time, s (> 0).
    dt : float
        Sample time, s (> 0, already checked).

    Returns
    -------
    int
        At least 1 and at most :data:`lynxlab.checks.MAX_SAMPLES`.

    Raises
    ------
    TypeError, ValueError
        Naming ``t_end`` when it is not a number > 0, shorter than one sample or too long a
        record.
    """
    t_end = real_scalar("t_end", t_end, positive=True, unit="s")
    if not t_end / dt <= MAX_SAMPLES:
        raise ValueError(f"t_end/dt = {t_end / dt:.3g} samples is too long a record "
                         f"(> {MAX_SAMPLES:g})")
    N = int(round(t_end / dt))
    if N < 1:
        raise ValueError(f"t_end must be at least one sample (dt={dt:g}), got {t_end!r}")
    if N > MAX_SAMPLES:
        raise ValueError(f"t_end/dt = {N} samples is too long a record (> {MAX_SAMPLES:g})")
    return N


def record_telemetry(extra: dict, values: dict, k: int, shape: tuple) -> None:
    """Store one sample of controller telemetry: ``extra[name][k] = value``.

    Parameters
    ----------
    extra : dict
        name -> (T, n) record, filled with NaN where a name was not reported; grown here.
    values : dict
        What ``controller.telemetry()`` returned at sample ``k``, name -> (n,).
    k : int
        The sample index.
    shape : tuple of int
        ``(T, n)`` of a new record.
    """
    for key, val in values.items():
        arr = extra.get(key)
        if arr is None:
            arr = extra[key] = np.full(shape, np.nan)
        arr[k] = val


def _block_columns(names, block, upto) -> dict:
    """``telemetry_rows`` records as ``extra`` entries: name -> (T, n), NaN from ``upto``."""
    block[upto:] = np.nan
    return {name: block[:, i] for i, name in enumerate(names)}


def simulate(
    plants: DCMotor | Sequence[DCMotor],
    controller,
    reference,
    *,
    t_end: float,
    dt: float = 1e-3,
    loads: Sequence[LoadStep] = (),
    u_limit=None,
    feedforward=None,
    theta0=None,
    limits=None,
) -> RunResult:
    """Run the sampled closed loop of n joints (design.md section 3).

    Parameters
    ----------
    plants : DCMotor or sequence of n DCMotor
        One motor is used for every joint. A batch of independent runs is just more
        columns (one motor per column; identical motors are discretised once).
    controller : object
        ``reset(n)`` and ``step(r, y, dt) -> u`` (volts, (n,)); optional
        ``telemetry() -> dict[str, (n,)]``, recorded after every step; a controller
        whose telemetry is the rows of one array may also offer
        ``telemetry_rows() -> (names, (m, n) array)`` (the same values, ``names`` the
        same tuple object every sample), recorded as one block per sample.
    reference : array (n,), array (T, n), or callable ``t -> (n,)``
        Target joint angles, rad. Samples must have ``T = round(t_end/dt) + 1`` rows.
    t_end : float
        Final time, s (> 0).
    dt : float
        Sample time, s (> 0).
    loads : sequence of LoadStep
        Load-torque steps (joint side, through ``1/gr``).
    u_limit : float or (n,), optional
        Symmetric voltage limit applied after controller and feedforward.
    feedforward : object, optional
        ``reset(n)`` and ``step(d, dt) -> volts (n,)`` given the load torque ``d``;
        added to the controller output before the limit (eqs. 3.16-3.19).
    theta0 : float or (n,), optional
        Initial joint angles, rad (default 0: the home pose). Current and speed start at 0.
    limits : (lo, hi), optional
        Joint limits, rad (floats or (n,) arrays, e.g. ``LYNX6.qlim``): a run that leaves
        them is not stable (:mod:`lynxlab.engine.stability`). The engine does not stop the
        joints there (no mechanical stop is modelled); it judges the run.

    Returns
    -------
    RunResult
        ``stable`` is the package's stability rule applied to the run.

    Raises
    ------
    ValueError, TypeError
        On bad ``dt``, ``t_end``, ``reference``, ``plants``, ``loads``, ``u_limit``,
        ``theta0``, or a controller output of the wrong shape.
    """
    dt = real_scalar("dt", dt, positive=True, unit="s")
    N = sample_count(t_end, dt)
    controller_protocol("controller", controller)
    if feedforward is not None:
        controller_protocol("feedforward", feedforward)
    t = np.arange(N + 1) * dt
    T = N + 1

    pl = _plants(plants)
    n = None if isinstance(pl, DCMotor) else len(pl)
    R = _reference(reference, t, n)
    n = R.shape[1]
    if limits is not None:  # checked before the run (RunResult checks it again, cheaply)
        try:
            lo, hi = limits
        except (TypeError, ValueError):
            raise ValueError(f"limits must be (lo, hi) in rad, got {limits!r}") from None
        bounds = []
        for b in (lo, hi):
            a = as_real("limits", b, "(lo, hi) in rad, floats or (n,) arrays")
            if a.shape not in ((), (1,), (n,)) or np.isnan(a).any():
                raise ValueError(f"limits must be (lo, hi) in rad, each a float or ({n},) "
                                 f"(+-inf: no limit, no NaN), got {limits!r}")
            bounds.append(np.broadcast_to(a.reshape(-1) if a.size == 1 else a, (n,)))
        if np.any(bounds[0] > bounds[1]):
            raise ValueError(f"limits must have lo <= hi for every joint, got {limits!r}")
        limits = tuple(bounds)
    if T * n > MAX_SAMPLES:
        raise ValueError(f"t_end/dt = {N} samples x {n} joints is too long a record "
                         f"(> {MAX_SAMPLES:g})")
    motors = [pl] * n if isinstance(pl, DCMotor) else pl

    # exact ZOH per distinct motor; the state is stored component-major with the held
    # voltage appended, xa = [i_a (n), theta (n), omega (n), u (n)], and one sample is
    # x+ = M xa (+ the load). M is applied as one dense (3n, 4n) product for few joints
    # (fastest there) and as per-joint 3 x 4 blocks on (n,) rows otherwise (cost linear
    # in n: a batch of independent runs is just more columns).
    Ad, Bv, Bw = discretize_many(motors, dt)
    Ma = np.concatenate([Ad, Bv[:, :, None]], axis=2).transpose(1, 2, 0).copy()  # (3, 4, n)
    dense = n <= DENSE_MAX_JOINTS
    if dense:
        M = np.zeros((3 * n, 4 * n))
        idx = np.arange(n)
        for r in range(3):
            for c in range(4):
                M[r * n + idx, c * n + idx] = Ma[r, c]

    # load torque per sample
    loads = check_loads(loads, n)
    D = load_samples(loads, t, n)
    # the load's contribution to x_{k+1}, (T, 3n); None without loads
    WD = (D[:, None, :] * Bw.T[None]).reshape(T, 3 * n) if loads else None

    ulim = None
    if u_limit is not None:
        ulim = per_joint("u_limit", u_limit, n, positive=True)
        nlim = -ulim
    XA = np.empty((T, 4 * n))
    XA[0, :3 * n] = 0.0
    if theta0 is not None:
        th0 = per_joint("theta0", theta0, n)
        if np.abs(th0).max() > DIVERGENCE_LIMIT_RAD:
            raise ValueError(f"theta0 must be within +-{DIVERGENCE_LIMIT_RAD:g} rad, "
                             f"got {theta0!r}")
        XA[0, n:2 * n] = th0

    extra: dict[str, np.ndarray] = {}
    UFF = np.empty((T, n)) if feedforward is not None else None
    telemetry = getattr(controller, "telemetry", None)
    rows = getattr(controller, "telemetry_rows", None) if telemetry is not None else None
    names = block = None  # telemetry_rows: its names and the (T, m, n) record

    controller.reset(n)
    if feedforward is not None:
        feedforward.reset(n)

    if (dense and type(controller).__name__ == "PID" and feedforward is None and ulim is None
            and getattr(controller, "u_limit", 0) is None and not np.any(R[1:] != R[0])):
        # an unsaturated PID on a constant reference is a linear loop: closed form (for
        # a few joints; its (T, n, 8) state would be large for a batch of many columns)
        # (the module-level import would be circular: linear_pid builds on this module)
        from .linear_pid import closed_form_run

        if type(controller) is PID:
            out = closed_form_run(motors, controller, R[0], D, XA[0, n:2 * n].copy(), dt)
            if out is not None:
                Z, u = out
                theta = Z[:, :, 1]
                return RunResult._adopt(t=t, r=R, theta=theta, omega=Z[:, :, 2],
                                        i_a=Z[:, :, 0], u=u, e=R - theta, extra={},
                                        stable=True, reason="", d=D, dt=dt, limits=limits)

    L2 = DIVERGENCE_LIMIT_RAD**2
    # the controller cannot corrupt the state or the record: a read-only reference
    # and a copy of the measurement
    R.flags.writeable = False
    step = controller.step
    n2, n3 = 2 * n, 3 * n
    NXT, TH = XA[:, :n3], XA[:, n:n2]  # per-sample rows as views of one index each
    if dense:
        mdot = M.dot
    else:
        XA3 = XA.reshape(T, 4, n)
    stable, reason, last = True, "", T
    for k in range(T):
        row = XA[k]
        u = step(R[k], TH[k].copy(), dt)
        if type(u) is not np.ndarray or u.shape != (n,) or u.dtype != np.float64:
            u = as_real("controller.step's output", u, f"volts, a float array ({n},)")
            if u.shape != (n,):
                if u.size != 1:
                    raise ValueError(f"controller.step must return shape ({n},), got {u.shape}")
                u = np.full(n, float(u.reshape(-1)[0]))
        if rows is not None:  # one block per sample (see the docstring)
            got, a = rows()
            if got is not names:
                if names is not None:  # other names than before: per name from here on
                    extra.update(_block_columns(names, block, k))
                    rows = None
                    record_telemetry(extra, dict(zip(got, a, strict=True)), k, (T, n))
                else:
                    names, block = got, np.full((T, len(got), n), np.nan)
                    block[k] = a
            else:
                block[k] = a
        elif telemetry is not None:
            record_telemetry(extra, telemetry(), k, (T, n))
        if feedforward is not None:
            uff = _sample(feedforward.step(D[k].copy(), dt), "feedforward.step(d, dt)")
            if uff.shape != (n,):
                if uff.size != 1:
                    raise ValueError(f"feedforward.step must return shape ({n},), "
                                     f"got {uff.shape}")
                uff = np.full(n, float(uff.reshape(-1)[0]))
            UFF[k] = uff
            u = u + uff
        if ulim is not None:
            np.minimum(np.maximum(u, nlim), ulim, out=row[n3:])
        else:
            row[n3:] = u
        if k + 1 == T:  # the record ends here: x_T is not needed
            if not np.all(np.isfinite(row[n3:])):
                stable, reason, last = False, f"non-finite controller voltage at t={t[k]:.6g} s", k
            break
        nxt = NXT[k + 1]
        if dense:
            mdot(row, out=nxt)
        else:
            np.einsum("rcj,cj->rj", Ma, XA3[k], out=nxt.reshape(3, n))
        if WD is not None:
            nxt += WD[k]
        th = TH[k + 1]
        # the sum of squares bounds every column's |theta|; only when it is over the limit
        # (or not finite) is each column looked at (a batch of runs has many columns)
        if not th.dot(th) <= L2 and not np.abs(th).max() <= DIVERGENCE_LIMIT_RAD:
            stable = False
            if not np.all(np.isfinite(row[n3:])):
                reason, last = f"non-finite controller voltage at t={t[k]:.6g} s", k
            else:
                reason, last = (f"diverged: |theta| > {DIVERGENCE_LIMIT_RAD:g} rad at "
                                f"t={t[k] + dt:.6g} s"), k + 1
            break

    if rows is not None and names is not None:
        extra.update(_block_columns(names, block, T))
    X = XA.reshape(T, 4, n)
    R.flags.writeable = True
    sl = slice(0, last)
    theta = X[sl, 1]
    ex = {key: val[sl] for key, val in extra.items()}
    if UFF is not None:
        ex["u_ff"] = UFF[sl]
    return RunResult._adopt(
        t=t[sl], r=R[sl], theta=theta, omega=X[sl, 2], i_a=X[sl, 0], u=X[sl, 3],
        e=R[sl] - theta, extra=ex, stable=stable, reason=reason, d=D[sl], dt=dt,
        limits=limits,
    )

