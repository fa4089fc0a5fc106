"""The discrete PID controller that the closed-loop engine calls once per sample.

**What this module holds**: :class:`PID`, the discrete controller that the closed-loop engine
  (:func:`lynxlab.engine.simulate`) calls once per sample. It follows the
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

import numpy as np

from ..checks import check_dt, joint_signal, positive_int, real_array, real_scalar
from .forms import pid_tf

#: Default derivative filter time constant, s: a filter pole at 1000 rad/s, far above
#: the 40-50 rad/s closed-loop poles of the arm's joints (Simulink's PID block default
#: N = 100 1/s, Tf = 0.01 s, adds about 5 points of overshoot to Appendix B's design).
DEFAULT_TF = 1e-3


#: Anti-windup schemes understood by :class:`PID`.
ANTIWINDUP = ("clamp", "backcalc", "none")


def _bad_error(r, y, n):
    """Raise for a non-finite ``r - y`` (the signal's own error when ``r`` or ``y`` is bad)."""
    joint_signal("r", r, n)
    joint_signal("y", y, n)
    raise ValueError("r - y must be finite, got an overflow")


def _overflow():
    raise ValueError("r - y is too large for these gains: the PID output overflows "
                     "(not finite); the controller state is unchanged")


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
        self.Kp = real_array("Kp", Kp)
        self.Ki = real_array("Ki", Ki)
        self.Kd = real_array("Kd", Kd)
        for name in ("Kp", "Ki", "Kd"):
            a = getattr(self, name)
            if a.ndim > 1 or (a.ndim == 1 and a.size == 0):
                raise ValueError(f"{name} must be a scalar or a non-empty 1-D array (n,), "
                                 f"got shape {a.shape}")
            a.flags.writeable = False
        self.Tf = real_scalar("Tf", Tf, nonneg=True)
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
            Tt = real_scalar("Tt", Tt, positive=True)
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
        # state [I (n), f (n), e_prev (n)] in one buffer, advanced in place by fused
        # (n,) vector operations (cost linear in n; see _fixed_coefficients)
        self._v = np.zeros(3 * n)
        lim = self.u_limit
        self._lim = None if lim is None else np.broadcast_to(lim, (n,)).astype(float)
        self._Kp = np.broadcast_to(self.Kp, (n,)).astype(float)
        self._Ki = np.broadcast_to(self.Ki, (n,)).astype(float)
        self._Kd = np.broadcast_to(self.Kd, (n,)).astype(float)
        self._dt = None
        # the same per-joint values as Python floats, for the few-joint path (_advance_few)
        self._py = (self._Kp.tolist(), self._Ki.tolist(), self._Kd.tolist(),
                    None if lim is None else self._lim.tolist())

    @property
    def integral(self) -> np.ndarray:
        """The integrator state ``I`` (V), per joint (a copy)."""
        return self._v[: self.n].copy()

    def _fixed_coefficients(self, dt):
        """Per-joint coefficients of one sample with the fixed gains, (n,) arrays.

        The same equations as :meth:`step_gains` (module docstring), with
        ``a = Tf/(Tf+dt)``, ``b = 1/(Tf+dt)``:  ``I' = I + Ki dt e``,
        ``f' = a f + b (e - e_prev)``, ``e_prev' = e`` and
        ``u = (Kp + Ki dt + Kd b) e + I + Kd a f - Kd b e_prev``.
        """
        a, b = self.Tf / (self.Tf + dt), 1.0 / (self.Tf + dt)
        kp, ki, kd = self._Kp, self._Ki, self._Kd
        self._c = (ki * dt, a, b, kd * a, kd * b, kp + ki * dt + kd * b)

    def step(self, r, y, dt):
        """One sample: volts (n,) from reference ``r`` and measurement ``y`` (rad).

        Same equations as :meth:`step_gains` with the fixed gains, as a few fused
        operations on the (n,) state (the coefficients are computed once per ``dt``),
        since the engine calls it every sample; the clamp anti-windup is applied after
        it, back-calculation takes the general path.

        Parameters
        ----------
        r, y : ndarray (n,) or float
            Reference and measured angle, rad.
        dt : float
            Sample time, s (> 0).
        """
        if (self.antiwindup == "backcalc" and self._lim is not None) or \
                type(r) is not np.ndarray or type(y) is not np.ndarray or \
                r.dtype.kind != "f" or y.dtype.kind != "f":
            return self.step_gains(r, y, dt, self._Kp, self._Ki, self._Kd)
        if type(dt) is not float or dt != self._dt:
            dt = check_dt(dt)
            if dt != self._dt:
                self._fixed_coefficients(dt)
                self._dt = dt
        n = self.n
        if r.shape != (n,) or y.shape != (n,):
            return self.step_gains(r, y, dt, self._Kp, self._Ki, self._Kd)
        if n <= self.SMALL:  # plain Python floats: the few joints of one arm
            es = (r - y).tolist()
            s = sum(es)
            if not s - s == 0.0:  # NaN or inf somewhere (a finite sum: 0)
                _bad_error(r, y, n)
            kp, ki, kd, _ = self._py
            return np.array(self._advance_few(es, dt, kp, ki, kd))
        e = r - y
        kidt, a, b, kda, kdb, ke = self._c
        v = self._v
        I, f, ep = v[:n], v[n:2 * n], v[2 * n:]
        u = ke * e
        u += I
        u += kda * f
        u -= kdb * ep
        s = u.dot(u)
        if not s < math.inf:  # NaN/inf never becomes a voltage (nor state)
            if not np.isfinite(e).all():
                joint_signal("r", r, n)
                joint_signal("y", y, n)
                raise ValueError("r - y must be finite, got an overflow")
            if not np.isfinite(u).all():
                _overflow()
        lim = self._lim
        if lim is not None and (np.abs(u) > lim).any():
            u_sat = np.clip(u, -lim, lim)
            if self.antiwindup == "clamp":  # conditional integration, as in step_gains
                winding = (u != u_sat) & (np.sign(e) == np.sign(u))
                I += np.where(winding, 0.0, kidt * e)
            else:
                I += kidt * e
            u = u_sat
        else:
            I += kidt * e
        f *= a
        f += b * (e - ep)
        ep[:] = e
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
        e = joint_signal("r", r, n) - joint_signal("y", y, n)
        if not np.isfinite(e).all():
            raise ValueError("r - y must be finite, got an overflow")
        return self._advance(e, dt, Kp, Ki, Kd)

    def _advance(self, e, dt, Kp, Ki, Kd):
        """:meth:`step_gains` after its checks: ``e`` a finite float (n,), ``dt`` > 0."""
        n = self.n
        v = self._v
        I_old, f_old, e_prev = v[:n], v[n:2 * n], v[2 * n:3 * n]
        Tf = self.Tf
        f = (Tf * f_old + (e - e_prev)) / (Tf + dt)
        I_new = I_old + (Ki * dt) * e
        u = Kp * e + I_new + Kd * f
        if not (u.dot(u) + I_new.dot(I_new) + f.dot(f) < math.inf) and not (
                np.isfinite(u).all() and np.isfinite(I_new).all() and np.isfinite(f).all()):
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

    #: up to this many joints, :meth:`step` advances the state in plain Python floats
    #: (:meth:`_advance_few`): for the five joints of the arm numpy's per-call overhead
    #: (about a microsecond per operation) costs more than the arithmetic
    SMALL = 16

    def _advance_few(self, es, dt, kps, kis, kds) -> list:
        """:meth:`_advance` on lists of floats, one joint at a time: the voltages as a list.

        The same equations in the same order of operations as :meth:`_advance` (the
        same numbers to the last bit), anti-windup included; ``es`` are the finite errors
        of the ``n`` joints, the gains lists of ``n`` floats. The state stays in the
        one array :meth:`step` and :meth:`_advance` use.
        """
        n = self.n
        v = self._v.tolist()
        I_old, f_old, e_prev = v[:n], v[n:2 * n], v[2 * n:]
        Tf = self.Tf
        c = Tf + dt
        us, Is, fs = [], [], []
        for e, ep, I0, f0, kp, ki, kd in zip(es, e_prev, I_old, f_old, kps, kis, kds, strict=True):
            f = (Tf * f0 + (e - ep)) / c
            I = I0 + (ki * dt) * e
            us.append(kp * e + I + kd * f)
            Is.append(I)
            fs.append(f)
        s = sum(us) + sum(Is) + sum(fs)
        if not s - s == 0.0 and not all(map(math.isfinite, us + Is + fs)):
            _overflow()
        lims = self._py[3]
        if lims is not None:
            aw = self.antiwindup
            g = dt / self._tracking_time() if aw == "backcalc" else 0.0
            for j, (u, lim, e) in enumerate(zip(us, lims, es, strict=True)):
                u_sat = min(max(u, -lim), lim)
                if aw == "clamp":
                    if u != u_sat and (e > 0) - (e < 0) == (u > 0) - (u < 0):
                        Is[j] = I_old[j]  # conditional integration: not winding up
                elif aw == "backcalc":
                    Is[j] = Is[j] + g * (u_sat - u)
                us[j] = u_sat
        self._v[:] = Is + fs + es
        return us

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

    def tiled(self, copies: int) -> PID:
        """A fresh PID for ``copies`` arms side by side: every per-joint array repeated.

        The engine runs a batch of independent runs as more columns; this is the
        controller of such a batch (column ``c n + j`` is joint ``j`` of copy ``c``).

        Parameters
        ----------
        copies : int
            Number of copies (>= 1).
        """
        copies = positive_int("copies", copies)
        n = self.n

        def rep(a):
            return a if a is None or a.ndim == 0 else np.tile(np.broadcast_to(a, (n,)), copies)

        return PID(rep(self.Kp), rep(self.Ki), rep(self.Kd), Tf=self.Tf,
                   u_limit=rep(self.u_limit), antiwindup=self.antiwindup, Tt=self.Tt)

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

