"""PID controllers: the three textbook forms and a discrete PID for the engine.

**What this module holds**

* The parallel, ideal and series forms of the thesis (eqs. 3.4-3.6) as small
  frozen dataclasses, with exact conversions between them.
* :func:`pid_tf` -- the continuous controller as a python-control transfer
  function, for analysis (root locus, margins, closed-loop poles).
* :class:`PID` -- the discrete controller that the closed-loop engine
  (:func:`lynxlab.simulate.simulate`) calls once per sample. It follows the
  controller protocol of the course: ``reset(n)`` and ``step(r, y, dt) -> u``.

**How PID is sampled**

With ``e_k = r_k - y_k`` and sample time ``dt`` the controller output is

    u_k = Kp e_k + I_k + Kd * f_k

* Integral (backward Euler): ``I_k = I_{k-1} + Ki dt e_k``.  The state stores
  the *integrated product* ``Ki e`` (not ``int e``), so changing ``Ki`` from one
  sample to the next (the fuzzy supervisor does) does not make the output jump.
* Derivative with a first-order filter ``s / (Tf s + 1)`` (backward Euler):
  ``f_k = (Tf f_{k-1} + e_k - e_{k-1}) / (Tf + dt)``.  ``Tf = 0`` is the raw
  backward difference.  The filter is stable for every ``Tf >= 0`` and
  ``dt > 0``.  After ``reset`` the previous error is 0, exactly like a
  continuous transfer function started from rest, so a reference step gives a
  derivative "kick" of ``Kd / (Tf + dt)`` times the step (the same as the
  continuous filtered PID; ``Tf`` bounds it).
* Anti-windup, only active when ``u_limit`` is given (the controller then
  saturates its own output to ``[-u_limit, u_limit]``):

  - ``"clamp"`` (default; conditional integration): the integral is not
    advanced on a sample where the unsaturated output is beyond the limit
    *and* the error would push it further out.
  - ``"backcalc"`` (back-calculation): ``I_k += (dt / Tt) (u_sat - u_unsat)``
    with tracking time ``Tt`` (default ``sqrt(Ti Td)`` or ``Ti``, see
    :class:`PID`).
  - ``"none"``: the integrator winds up freely (for demonstrations).

Gains are scalars or arrays of shape ``(n,)`` (one per joint).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .checks import check_dt, joint_signal, per_joint, positive_int, real_array, real_scalar

__all__ = [
    "ParallelPID",
    "IdealPID",
    "SeriesPID",
    "parallel_to_ideal",
    "ideal_to_parallel",
    "parallel_to_series",
    "series_to_parallel",
    "pid_tf",
    "PID",
    "DEFAULT_TF",
    "ANTIWINDUP",
]

#: Default derivative filter time constant, s: a filter pole at 1000 rad/s, far above
#: the 40-50 rad/s closed-loop poles of the arm's joints (Simulink's PID block default
#: N = 100 1/s, Tf = 0.01 s, adds about 5 points of overshoot to Appendix B's design).
DEFAULT_TF = 1e-3
#: Anti-windup schemes understood by :class:`PID`.
ANTIWINDUP = ("clamp", "backcalc", "none")


def _finite(name: str, value, *, nonneg: bool = False) -> np.ndarray:
    """``value`` as a new float array; TypeError/ValueError naming ``name`` if not finite."""
    return real_array(name, value, nonneg=nonneg)


def _scalar(name: str, value, *, nonneg: bool = False, positive: bool = False) -> float:
    return real_scalar(name, value, nonneg=nonneg, positive=positive)


_signal = joint_signal


def _overflow():
    raise ValueError("r - y is too large for these gains: the PID output overflows "
                     "(not finite); the controller state is unchanged")


# --------------------------------------------------------------------------
# The three forms (eqs. 3.4-3.6)
# --------------------------------------------------------------------------
def _validate_gains(form) -> None:
    """Check and store ``Kp``, ``Ki``, ``Kd`` of a frozen form as finite floats."""
    for name in ("Kp", "Ki", "Kd"):
        object.__setattr__(form, name, _scalar(name, getattr(form, name)))


@dataclass(frozen=True)
class ParallelPID:
    """Parallel form ``Kp + Ki/s + Kd s`` (thesis eq. 3.4)."""

    Kp: float
    Ki: float = 0.0
    Kd: float = 0.0

    def __post_init__(self):
        _validate_gains(self)

    def tf(self, Tf: float = 0.0):
        """Continuous TF (see :func:`pid_tf`)."""
        return pid_tf(self.Kp, self.Ki, self.Kd, Tf=Tf)

    def to_ideal(self) -> IdealPID:
        return parallel_to_ideal(self)

    def to_series(self) -> SeriesPID:
        return parallel_to_series(self)


@dataclass(frozen=True)
class IdealPID:
    """Ideal (ISA) form ``Kp (1 + 1/(Ti s) + Td s)`` (thesis eq. 3.5).

    ``Ti = inf`` means no integral action.
    """

    Kp: float
    Ti: float = math.inf
    Td: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "Kp", _scalar("Kp", self.Kp))
        Ti = real_scalar("Ti", self.Ti, allow_inf=True)
        if not Ti > 0:
            raise ValueError(f"Ti must be > 0 (inf for no integral action), got {self.Ti!r}")
        object.__setattr__(self, "Ti", Ti)
        object.__setattr__(self, "Td", _scalar("Td", self.Td, nonneg=True))

    def to_parallel(self) -> ParallelPID:
        return ideal_to_parallel(self)


@dataclass(frozen=True)
class SeriesPID:
    """Series (interacting) form ``(Kp + Ki/s)(Kd s + 1)`` (thesis eq. 3.6).

    Note that here ``Kd`` is a *time* (s): the PD factor is ``Kd s + 1``.
    """

    Kp: float
    Ki: float = 0.0
    Kd: float = 0.0

    def __post_init__(self):
        _validate_gains(self)

    def to_parallel(self) -> ParallelPID:
        return series_to_parallel(self)


def parallel_to_ideal(p: ParallelPID) -> IdealPID:
    """Eq. (3.5): ``Ti = Kp/Ki``, ``Td = Kd/Kp``. Needs ``Kp != 0``."""
    if p.Kp == 0:
        raise ValueError("Kp must be non-zero to write a PID in ideal form (Ti = Kp/Ki)")
    Ti = math.inf if p.Ki == 0 else p.Kp / p.Ki
    return IdealPID(p.Kp, Ti, p.Kd / p.Kp)


def ideal_to_parallel(q: IdealPID) -> ParallelPID:
    """Inverse of eq. (3.5): ``Ki = Kp/Ti``, ``Kd = Kp Td``."""
    return ParallelPID(q.Kp, 0.0 if math.isinf(q.Ti) else q.Kp / q.Ti, q.Kp * q.Td)


def series_to_parallel(s: SeriesPID) -> ParallelPID:
    """Expand eq. (3.6): ``(Kp' + Ki'/s)(Kd' s + 1) = (Kp' + Ki' Kd') + Ki'/s + Kp' Kd' s``."""
    return ParallelPID(s.Kp + s.Ki * s.Kd, s.Ki, s.Kp * s.Kd)


def parallel_to_series(p: ParallelPID) -> SeriesPID:
    """Factor a parallel PID into the series form of eq. (3.6).

    With ``Ki' = Ki`` and ``Kp' Kd' = Kd`` the remaining condition
    ``Kp' + Ki Kd / Kp' = Kp`` is a quadratic in ``Kp'``; we take the root
    ``Kp' = (Kp + sqrt(Kp**2 - 4 Ki Kd)) / 2`` that tends to ``Kp`` when
    ``Ki Kd -> 0``.  A series PID has real zeros only, so a parallel PID with
    ``Kp**2 < 4 Ki Kd`` (complex zeros) has no series form: ValueError.
    """
    disc = p.Kp**2 - 4.0 * p.Ki * p.Kd
    if disc < 0:
        raise ValueError(
            f"this PID has complex zeros (Kp^2 - 4 Ki Kd = {disc:.4g} < 0): "
            "the series form (3.6) cannot represent it"
        )
    if p.Kp <= 0:
        raise ValueError("Kp must be > 0 for the series form")
    kps = 0.5 * (p.Kp + math.sqrt(disc))
    return SeriesPID(kps, p.Ki, p.Kd / kps)


def pid_tf(Kp, Ki=0.0, Kd=0.0, *, Tf: float = 0.0):
    """The continuous parallel PID as a python-control ``TransferFunction``.

    ``Kp + Ki/s + Kd s / (Tf s + 1)`` (eq. 3.4 with a derivative filter).
    With ``Tf = 0`` the TF is the ideal eq. (3.4), ``(Kd s^2 + Kp s + Ki)/s``,
    which is *improper* when ``Kd != 0``: python-control accepts it in TF
    algebra (``feedback(C*G, 1)`` is fine when ``G`` has relative degree >= 2)
    but ``control.ss(C)`` raises.  Use ``Tf > 0`` for a proper controller.
    """
    import control

    Kp = _scalar("Kp", Kp)
    Ki = _scalar("Ki", Ki)
    Kd = _scalar("Kd", Kd)
    Tf = _scalar("Tf", Tf, nonneg=True)
    s = control.tf("s")
    C = control.tf([Kp], [1])
    if Ki:
        C = C + Ki / s
    if Kd:
        C = C + (Kd * s if Tf == 0 else Kd * s / (Tf * s + 1))
    return control.minreal(C, verbose=False) if Tf else C


# --------------------------------------------------------------------------
# The discrete controller
# --------------------------------------------------------------------------
class PID:
    """Discrete parallel PID with filtered derivative and anti-windup.

    Implements eq. (3.3)/(3.4) sampled as described in the module docstring.

    Parameters
    ----------
    Kp, Ki, Kd : float or array (n,)
        Parallel gains (V/rad, V/(rad s), V s/rad).  Must be finite.
    Tf : float, default :data:`DEFAULT_TF`
        Derivative filter time constant, s (``>= 0``; 0 = unfiltered).
    u_limit : float or array (n,), optional
        Symmetric output limit, V (``> 0``).  ``None``: no limit and no
        anti-windup.
    antiwindup : {"clamp", "backcalc", "none"}
        Scheme used when ``u_limit`` is set (see module docstring).
    Tt : float, optional
        Tracking time for ``"backcalc"``, s (``> 0``).  Default ``sqrt(Ti Td)``
        when both are finite and positive, else ``Ti``, else 0.1 s.
    """

    def __init__(self, Kp, Ki=0.0, Kd=0.0, *, Tf: float = DEFAULT_TF, u_limit=None,
                 antiwindup: str = "clamp", Tt: float | None = None):
        # copies, read-only: editing the caller's array later cannot change the gains
        self.Kp = _finite("Kp", Kp)
        self.Ki = _finite("Ki", Ki)
        self.Kd = _finite("Kd", Kd)
        for name in ("Kp", "Ki", "Kd"):
            a = getattr(self, name)
            if a.ndim > 1 or (a.ndim == 1 and a.size == 0):
                raise ValueError(f"{name} must be a scalar or a non-empty 1-D array (n,), "
                                 f"got shape {a.shape}")
            a.flags.writeable = False
        self.Tf = _scalar("Tf", Tf, nonneg=True)
        if u_limit is not None:
            u_limit = real_array("u_limit", u_limit, positive=True, ndim=(0, 1), nonempty=True)
            u_limit.flags.writeable = False
        self.u_limit = u_limit
        if not isinstance(antiwindup, str):
            raise TypeError(f"antiwindup must be one of {ANTIWINDUP}, got {antiwindup!r}")
        if antiwindup not in ANTIWINDUP:
            raise ValueError(f"antiwindup must be one of {ANTIWINDUP}, got {antiwindup!r}")
        self.antiwindup = antiwindup
        if Tt is not None:
            Tt = _scalar("Tt", Tt, positive=True)
        self.Tt = Tt
        self.n = None
        self.reset(self._infer_n())

    # -- protocol -----------------------------------------------------------
    def _infer_n(self) -> int:
        sizes = {a.size for a in (self.Kp, self.Ki, self.Kd) if a.ndim == 1}
        if self.u_limit is not None and self.u_limit.ndim == 1:
            sizes.add(self.u_limit.size)
        if len(sizes) > 1:
            raise ValueError(f"Kp, Ki, Kd arrays must have the same length, got {sorted(sizes)}")
        return sizes.pop() if sizes else 1

    def reset(self, n: int) -> None:
        """Clear the integrator and derivative filter for ``n`` joints."""
        n = positive_int("n", n)
        for name in ("Kp", "Ki", "Kd", "u_limit"):
            a = getattr(self, name)
            if a is not None and a.ndim == 1 and a.size != n:
                raise ValueError(
                    f"{name} has {a.size} entries but the controller was reset for n={n}")
        self.n = n
        # state [I (n), f (n), e_prev (n), e (n)]: one buffer, so that the fast path
        # of step() is a single matrix-vector product (see _fast_matrix)
        self._v = np.zeros(4 * n)
        lim = self.u_limit
        self._lim = None if lim is None else np.broadcast_to(lim, (n,)).astype(float)
        self._Kp = np.broadcast_to(self.Kp, (n,)).astype(float)
        self._Ki = np.broadcast_to(self.Ki, (n,)).astype(float)
        self._Kd = np.broadcast_to(self.Kd, (n,)).astype(float)
        self._dt = None

    @property
    def integral(self) -> np.ndarray:
        """The integrator state ``I`` (V), per joint (a copy)."""
        return self._v[: self.n].copy()

    def _fast_matrix(self, dt):
        """``[I', f', e', u] = K [I, f, e_prev, e]`` for fixed gains and no limit.

        The same equations as :meth:`step_gains` (module docstring), with
        ``a = Tf/(Tf+dt)``, ``b = 1/(Tf+dt)``:  ``I' = I + Ki dt e``,
        ``f' = a f + b (e - e_prev)``, ``e_prev' = e`` and
        ``u = (Kp + Ki dt + Kd b) e + I + Kd a f - Kd b e_prev``.
        """
        n = self.n
        a, b = self.Tf / (self.Tf + dt), 1.0 / (self.Tf + dt)
        kp, ki, kd = self._Kp, self._Ki, self._Kd
        K = np.zeros((4 * n, 4 * n))
        idx = np.arange(n)
        rows = {  # row block -> {column block: diagonal}
            0: {0: np.ones(n), 3: ki * dt},
            1: {1: np.full(n, a), 2: np.full(n, -b), 3: np.full(n, b)},
            2: {3: np.ones(n)},
            3: {0: np.ones(n), 1: kd * a, 2: -kd * b, 3: kp + ki * dt + kd * b},
        }
        for rb, cols in rows.items():
            for cb, diag in cols.items():
                K[rb * n + idx, cb * n + idx] = diag
        return K

    def step(self, r, y, dt):
        """One sample: volts (n,) from reference ``r`` and measurement ``y`` (rad).

        Same equations as :meth:`step_gains` with the fixed gains, computed as
        one matrix-vector product on the state (the matrix is built once per
        ``dt``), since the engine calls it every sample; the clamp anti-windup
        is applied after it, back-calculation takes the general path.
        """
        if (self.antiwindup == "backcalc" and self._lim is not None) or \
                type(r) is not np.ndarray or type(y) is not np.ndarray or \
                r.dtype.kind != "f" or y.dtype.kind != "f":
            return self.step_gains(r, y, dt, self._Kp, self._Ki, self._Kd)
        if type(dt) is not float or dt != self._dt:
            dt = check_dt(dt)
            if dt != self._dt:
                self._K = self._fast_matrix(dt)
                self._dt = dt
        n = self.n
        v = self._v
        if r.shape != (n,) or y.shape != (n,):
            return self.step_gains(r, y, dt, self._Kp, self._Ki, self._Kd)
        np.subtract(r, y, out=v[3 * n:])
        if not np.isfinite(v[3 * n:]).all():  # NaN/inf never becomes a voltage (nor state)
            _signal("r", r, n)
            _signal("y", y, n)
            raise ValueError("r - y must be finite, got an overflow")
        w = self._K.dot(v)
        u = w[3 * n:]
        if not np.isfinite(w).all():
            _overflow()
        lim = self._lim
        if lim is not None and (np.abs(u) > lim).any():
            u_sat = np.clip(u, -lim, lim)
            if self.antiwindup == "clamp":  # conditional integration, as in step_gains
                e = v[3 * n:]
                winding = (u != u_sat) & (np.sign(e) == np.sign(u))
                w[:n] = np.where(winding, v[:n], w[:n])
            v[: 3 * n] = w[: 3 * n]
            return u_sat
        v[: 3 * n] = w[: 3 * n]
        return u

    def step_gains(self, r, y, dt, Kp, Ki, Kd):
        """One sample with the gains given for this sample (scalars or (n,)).

        Same integrator and derivative-filter state as :meth:`step`; this is
        how a gain scheduler (the fuzzy supervisor of Chapter 5) drives the
        PID.  Gains are not validated here (hot path); pass finite values.  ``r`` and
        ``y`` must be finite scalars or (n,) (ValueError otherwise; the state is kept).
        """
        dt = check_dt(dt)
        n = self.n
        v = self._v
        e = _signal("r", r, n) - _signal("y", y, n)
        if not np.isfinite(e).all():
            raise ValueError("r - y must be finite, got an overflow")
        I_old, f_old, e_prev = v[:n], v[n:2 * n], v[2 * n:3 * n]
        Tf = self.Tf
        f = (Tf * f_old + (e - e_prev)) / (Tf + dt)
        I_new = I_old + (Ki * dt) * e
        u = Kp * e + I_new + Kd * f
        if not (np.isfinite(u).all() and np.isfinite(I_new).all() and np.isfinite(f).all()):
            _overflow()
        lim = self._lim
        if lim is not None:
            u_sat = np.clip(u, -lim, lim)
            if self.antiwindup == "clamp":
                winding = (u != u_sat) & (np.sign(e) == np.sign(u))
                I_new = np.where(winding, I_old, I_new)
            elif self.antiwindup == "backcalc":
                I_new = I_new + (dt / self._tracking_time()) * (u_sat - u)
            u = u_sat
        v[:n] = I_new
        v[n:2 * n] = f
        v[2 * n:3 * n] = e
        return u

    def _tracking_time(self) -> float:
        if self.Tt is not None:
            return self.Tt
        kp = float(np.max(np.abs(self._Kp)))
        ki = float(np.max(np.abs(self._Ki)))
        kd = float(np.max(np.abs(self._Kd)))
        if kp > 0 and ki > 0:
            Ti = kp / ki
            Td = kd / kp
            return math.sqrt(Ti * Td) if Td > 0 else Ti
        return 0.1

    # -- analysis -----------------------------------------------------------
    def tf(self, joint: int = 0):
        """Continuous counterpart (same gains and filter) of one joint's PID."""
        joint = positive_int("joint", joint, minimum=0, maximum=self.n - 1)
        return pid_tf(self._Kp[joint], self._Ki[joint], self._Kd[joint], Tf=self.Tf)

    def __repr__(self) -> str:
        def f(a):
            return np.array2string(np.asarray(a), precision=4) if np.ndim(a) else f"{float(a):.4g}"
        return (f"PID(Kp={f(self.Kp)}, Ki={f(self.Ki)}, Kd={f(self.Kd)}, Tf={self.Tf:g}, "
                f"u_limit={None if self.u_limit is None else f(self.u_limit)}, "
                f"antiwindup={self.antiwindup!r})")


# --------------------------------------------------------------------------
# The same sampled loop as one linear recurrence (fast path, no saturation)
# --------------------------------------------------------------------------
class LinearPIDLoop:
    """The engine's sampled loop ``PID + motor (+ load feedforward)`` as one LTI recurrence.

    Without a voltage limit the loop of :func:`lynxlab.simulate.simulate` with
    a :class:`PID` (and optionally a :class:`lynxlab.feedforward.LoadFeedforward`)
    is linear and time-invariant.  Per joint the state is
    ``[i_a, theta, omega, I, f, e_prev, g, d_prev]`` (plant, PID integrator,
    derivative filter and previous error, feedforward filter and previous
    load), the inputs ``[r, d]``; one sample is ``z+ = A z + B w``.  The run
    is then a plain matrix recurrence with no controller call per sample:
    the same numbers as the engine (to rounding) at a fraction of the cost,
    which is what the live tuner uses.  ``A``'s eigenvalues are the exact
    closed-loop poles of the sampled loop (stable iff all ``|z| < 1``).

    Parameters
    ----------
    motors : DCMotor or sequence of n
    Kp, Ki, Kd : float or (n,)
    Tf : float
        PID derivative filter, s.
    dt : float
        Sample time, s.
    feedforward : bool
        Include :class:`lynxlab.feedforward.LoadFeedforward` (``ff_Tf`` its filter).
    """

    NS = 8

    def __init__(self, motors, Kp, Ki=0.0, Kd=0.0, *, Tf=DEFAULT_TF, dt=1e-3,
                 feedforward=False, ff_Tf=0.0):
        from .motor import DCMotor, motor_sequence
        from .simulate import discretize

        ms = [motors] if isinstance(motors, DCMotor) else motor_sequence(motors)
        n = len(ms)
        dt = _scalar("dt", dt, positive=True)
        Tf = _scalar("Tf", Tf, nonneg=True)
        ff_Tf = _scalar("ff_Tf", ff_Tf, nonneg=True)
        Kp, Ki, Kd = (per_joint(nm, g, n) for nm, g in (("Kp", Kp), ("Ki", Ki), ("Kd", Kd)))
        feedforward = bool(feedforward)
        ns = self.NS
        A = np.zeros((ns * n, ns * n))
        B = np.zeros((ns * n, 2 * n))
        Cy = np.zeros((n, ns * n))
        Cu = np.zeros((n, ns * n))
        Du = np.zeros((n, 2 * n))
        a, b = Tf / (Tf + dt), 1.0 / (Tf + dt)
        af, bf = ff_Tf / (ff_Tf + dt), 1.0 / (ff_Tf + dt)
        for j, m in enumerate(ms):
            Ad, Bv, Bw = discretize(m, dt)
            o = ns * j
            cy = np.zeros(ns)
            cy[1] = 1.0
            # e = r - y ; u = ke e + I + Kd a f - Kd b ep (+ cR d + cL (af g + bf (d - dp)))
            ke = Kp[j] + Ki[j] * dt + Kd[j] * b
            cu = np.zeros(ns)
            cu[:3] = -ke * cy[:3]
            cu[3], cu[4], cu[5] = 1.0, Kd[j] * a, -Kd[j] * b
            du = np.array([ke, 0.0])
            if feedforward:
                cR, cL = -m.Ra / (m.gr * m.Kt), -m.La / (m.gr * m.Kt)
                cu[6], cu[7] = cL * af, -cL * bf
                du[1] = cR + cL * bf
            Cy[j, o:o + ns] = cy
            Cu[j, o:o + ns] = cu
            Du[j, [j, n + j]] = du
            blk = np.zeros((ns, ns))
            bw = np.zeros((ns, 2))
            # plant: x+ = Ad x + Bv u + Bw d
            blk[:3, :] += np.outer(Bv, cu)
            blk[:3, :3] += Ad
            bw[:3, 0] = Bv * du[0]
            bw[:3, 1] = Bv * du[1] + Bw
            # I+ = I + Ki dt e
            blk[3, :] += -Ki[j] * dt * cy
            blk[3, 3] += 1.0
            bw[3, 0] = Ki[j] * dt
            # f+ = a f + b (e - ep)
            blk[4, :] += -b * cy
            blk[4, 4] += a
            blk[4, 5] += -b
            bw[4, 0] = b
            # ep+ = e
            blk[5, :] += -cy
            bw[5, 0] = 1.0
            # g+ = af g + bf (d - dp) ; dp+ = d
            blk[6, 6], blk[6, 7], bw[6, 1] = af, -bf, bf
            bw[7, 1] = 1.0
            A[o:o + ns, o:o + ns] = blk
            B[o:o + ns, [j, n + j]] = bw
        self.n, self.dt, self.motors = n, dt, ms
        self.A, self.B, self.Cy, self.Cu, self.Du = A, B, Cy, Cu, Du

    def poles(self) -> np.ndarray:
        """Closed-loop poles of the sampled loop (z-plane)."""
        return np.linalg.eigvals(self.A)

    def is_stable(self) -> bool:
        """All sampled closed-loop poles strictly inside the unit circle."""
        return bool(np.all(np.abs(self.poles()) < 1.0 - 1e-12))

    def simulate(self, reference, *, t_end, loads=(), theta0=None):
        """``(t, theta, u)``, each (T, n) but ``t`` (T,), for a constant ``reference`` (rad).

        Same sampling and load-step conventions as :func:`lynxlab.simulate.simulate`.
        Stops early (shorter arrays) if ``|theta|`` exceeds the engine's
        divergence limit.
        """
        from .checks import MAX_SAMPLES
        from .simulate import DIVERGENCE_LIMIT_RAD, check_loads

        n, dt = self.n, self.dt
        t_end = _scalar("t_end", t_end, positive=True)
        if not t_end / dt <= MAX_SAMPLES:
            raise ValueError(f"t_end/dt = {t_end / dt:.3g} samples is too long a record")
        N = int(round(t_end / dt))
        if N < 1:
            raise ValueError(f"t_end must be at least one sample (dt={dt:g}), got {t_end!r}")
        if (N + 1) * n > MAX_SAMPLES:
            raise ValueError(f"t_end/dt = {N} samples x {n} joints is too long a record "
                             f"(> {MAX_SAMPLES:g})")
        t = np.arange(N + 1) * dt
        r = per_joint("reference", reference, n)
        D = np.zeros((N + 1, n))
        loads = check_loads(loads, n)
        for ld in loads:
            k0 = int(math.ceil(ld.time / dt - 1e-9))
            if ld.joint is None:
                D[k0:] += ld.torque
            else:
                D[k0:, ld.joint] += ld.torque
        W = np.concatenate([np.broadcast_to(r, (N + 1, n)), D], axis=1)
        # einsum, not BLAS: a (T, 2n) x (2n, 8n) product spins up BLAS threads for nothing
        BW = np.einsum("tk,sk->ts", W, self.B)
        z = np.zeros(self.A.shape[0])
        if theta0 is not None:
            th0 = per_joint("theta0", theta0, n)
            z[1::self.NS] = th0
        if self.is_stable():
            # stable: the recurrence by doubling on each constant-input segment
            # (z_{k+m} = A^m z_k + sum_{i<m} A^i c), a few matrix products instead
            # of one Python step per sample
            Z = np.empty((N + 1, z.size))
            change = np.flatnonzero(np.any(BW[1:] != BW[:-1], axis=1)) + 1
            cuts = [0, *change.tolist(), N + 1]
            ns = self.NS
            for j in range(n):  # block-diagonal: one small (ns, ns) block per joint
                sl = slice(ns * j, ns * j + ns)
                Aj, zj = self.A[sl, sl], z[sl]
                for k0, k1 in zip(cuts[:-1], cuts[1:], strict=True):
                    Z[k0:k1, sl] = _doubling(Aj, BW[k0, sl], zj, k1 - k0)
                    zj = Aj @ Z[k1 - 1, sl] + BW[k1 - 1, sl]
            last = N + 1
        else:
            Z = np.empty((N + 1, z.size))
            adot = self.A.dot
            lim2 = DIVERGENCE_LIMIT_RAD**2
            last = N + 1
            for k in range(N + 1):
                Z[k] = z
                z = adot(z) + BW[k]
                th = z[1::self.NS]
                if not th.dot(th) <= lim2:
                    last = k + 1
                    break
        Z = Z[:last]
        theta = Z[:, 1::self.NS].copy()
        u = np.einsum("ts,js->tj", Z, self.Cu) + np.einsum("tk,jk->tj", W[:last], self.Du)
        return t[:last], theta, u


def _doubling(A, c, z0, m_total):
    """Rows ``z_0 .. z_{m_total-1}`` of ``z_{k+1} = A z_k + c`` by repeated doubling."""
    Z = z0[None, :].copy()
    Am, sm = A.copy(), c.copy()
    while Z.shape[0] < m_total:
        Z = np.vstack([Z, Z @ Am.T + sm])
        sm = Am @ sm + sm
        Am = Am @ Am
    return Z[:m_total]
