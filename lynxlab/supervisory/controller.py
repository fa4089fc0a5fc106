"""The fuzzy supervisory PID of thesis Fig. 5.1: :class:`FuzzySupervisoryPID`.

The lower level is a :class:`lynxlab.pid.PID` driven through ``PID.step_gains``; the upper
level, a :class:`~lynxlab.supervisory.FuzzySupervisor` (or its fast
:class:`~lynxlab.supervisory.SupervisorTable`), sets ``Kp``, ``Ki`` and ``Kd`` at every
sample from eqs. (5.3)-(5.5). It follows the engine's controller protocol and records the
gains as telemetry.
"""

from __future__ import annotations

import math

import numpy as np

from ..checks import check_dt, joint_signal, known_keywords, positive_int, real_scalar
from ..errors import SupervisorError
from ..pid import PID
from ..pid.controller import _bad_error, _overflow
from .rules import OUTPUTS
from .supervisor import TAU_DE, FuzzySupervisor, _as_range, default_supervisor


# ---------------------------------------------------------------------------
# the supervised PID (controller protocol)
# ---------------------------------------------------------------------------
class FuzzySupervisoryPID:
    """PID whose gains a :class:`FuzzySupervisor` sets at every sample (Fig. 5.1).

    Parameters
    ----------
    Kp, Ki, Kd : GainRange or (Kmin, Kmax)
        Ranges of eqs. (5.3)-(5.5); scalars or per joint (n,). See
        :func:`gain_ranges_around` to set them around Ziegler-Nichols gains.
    supervisor : FuzzySupervisor, optional
        Default: :func:`default_supervisor` (MIMO, Tables 5.1-5.3, shared).
    e_max : float, (n,) array or "auto"
        Error scaling (rad): ``e_n = e / e_max``. "auto": ``|e|`` at the first
        sample after :meth:`reset`, per joint (floored at 1e-6 rad).
    de_max : float, (n,) array or "auto"
        Error-rate scaling (rad/s): ``de_n = (de/dt) / de_max`` with ``de``
        from eq. (5.2). "auto": ``e_max / tau_de``.
    tau_de : float
        Time scale of the "auto" ``de_max`` (s).
    fast : int or None
        ``k`` of the tabulated fast path (:class:`SupervisorTable`, default
        16); ``None`` calls the exact Mamdani system at every sample (about
        1 ms per sample).
    evaluator : callable, optional
        Replaces the supervisor's evaluation: ``(e_n, de_n) -> (3, n)``
        outputs in [0, 1] (e.g. :meth:`FuzzySupervisor.skfuzzy_evaluator`).
    pid_kwargs :
        Passed to :class:`lynxlab.pid.PID` (``Tf``, ``u_limit``, ``antiwindup``).

    Telemetry: ``{"Kp", "Ki", "Kd"}`` -- the gains used at the last step.
    """

    def __init__(self, Kp, Ki, Kd, *, supervisor=None, e_max="auto", de_max="auto",
                 tau_de=TAU_DE, fast=16, evaluator=None, **pid_kwargs):
        known_keywords("FuzzySupervisoryPID", pid_kwargs, ("Tf", "u_limit", "antiwindup", "Tt"))
        self.ranges = {"Kp": _as_range(Kp, "Kp"), "Ki": _as_range(Ki, "Ki"),
                       "Kd": _as_range(Kd, "Kd")}
        self.supervisor = default_supervisor() if supervisor is None else supervisor
        if not isinstance(self.supervisor, FuzzySupervisor):
            raise TypeError(f"supervisor must be a FuzzySupervisor, got {type(supervisor)}")
        self.e_max = self._scale(e_max, "e_max")
        self.de_max = self._scale(de_max, "de_max")
        tau_de = real_scalar("tau_de", tau_de)
        if not tau_de > 0:
            raise SupervisorError(f"tau_de must be a finite number > 0 s, got {tau_de}")
        self.tau_de = tau_de
        self.fast = None if fast is None else positive_int("fast", fast, minimum=2, maximum=512)
        if self.fast is not None and self.fast % 2:
            raise SupervisorError(f"fast must be None or an even integer >= 2 (the table's k), "
                                  f"got {fast!r}")

        allowed = {"Tf", "u_limit", "antiwindup", "Tt"}
        unknown = sorted(set(pid_kwargs) - allowed)
        if unknown:
            raise TypeError(f"unexpected keyword argument(s) {unknown}; PID options are "
                            f"{sorted(allowed)}")
        g = self._mid_gains()
        PID(g["Kp"], g["Ki"], g["Kd"], **pid_kwargs)  # validates Tf, u_limit, ... now
        self._eval_given = evaluator
        if evaluator is not None:
            if not callable(evaluator):
                raise TypeError(f"evaluator must be callable, got {type(evaluator).__name__}")
            self._eval = evaluator
        else:
            self._eval = (self.supervisor.evaluate if self.fast is None
                          else self.supervisor.lookup(self.fast).evaluate)
        # the table's float path for a few joints (the same numbers as its evaluate)
        table = None if evaluator is not None or self.fast is None \
            else self.supervisor.lookup(self.fast)
        self._point = None if table is None else table.point
        self._small = 0 if table is None else table.SMALL
        self.pid_kwargs = dict(pid_kwargs)
        self._pid = None
        self._n = None

    @staticmethod
    def _scale(value, name):
        if isinstance(value, str):
            if value != "auto":
                raise SupervisorError(f"{name} must be a positive number or 'auto', got {value!r}")
            return None
        if value is None:
            raise TypeError(f"{name} must be a positive number, an array or 'auto', got None")
        try:
            v = np.array(value, dtype=float)  # a copy
        except (TypeError, ValueError):
            raise TypeError(f"{name} must be a positive number, an array or 'auto', "
                            f"got {value!r}") from None
        if v.ndim > 1 or not np.all(np.isfinite(v)) or np.any(v <= 0):
            raise SupervisorError(f"{name} must be finite and > 0 (scalar or (n,)), got {v}")
        v.flags.writeable = False
        return v

    def _mid_gains(self):
        return {k: r.gain(0.5) for k, r in self.ranges.items()}

    def reset(self, n: int) -> None:
        """Clear all state for ``n`` joints."""

        n = positive_int("n", n)
        for name, v in (("e_max", self.e_max), ("de_max", self.de_max)):
            if v is not None and v.ndim == 1 and v.size not in (1, n):
                raise ValueError(f"{name} has {v.size} entries but the controller was reset "
                                 f"for n={n}")
        g = self._mid_gains()
        self._pid = PID(g["Kp"], g["Ki"], g["Kd"], **self.pid_kwargs)
        self._pid.reset(n)
        self._n = n
        self._e_prev = None
        self._emax = None if self.e_max is None else np.broadcast_to(self.e_max, (n,)).copy()
        self._demax = None if self.de_max is None else np.broadcast_to(self.de_max, (n,)).copy()
        for name, rg in self.ranges.items():
            for label, v in (("Kmin", rg.Kmin), ("Kmax", rg.Kmax)):
                if v.ndim and v.shape != (n,):
                    raise ValueError(f"{name} range {label} has shape {v.shape}; reset for n={n}")
        # eqs. (5.3)-(5.5) for all three gains at once: G = Kmin + (Kmax - Kmin) K'
        self._Kmin = np.stack([np.broadcast_to(self.ranges[k].Kmin, (n,)) for k in OUTPUTS])
        self._span = np.stack([np.broadcast_to(self.ranges[k].Kmax, (n,)) for k in OUTPUTS]
                              ) - self._Kmin
        self._G = np.stack([np.broadcast_to(g[k], (n,)) for k in OUTPUTS]).astype(float)
        # a few joints on the table: the whole sample in plain Python floats (_step_few)
        self._few = self._point is not None and n <= self._small
        self._few_dt = None
        self._state = [(0.0, 0.0, 0.0)] * n  # I, f, e_prev of the PID (_step_few)

    def step(self, r, y, dt):
        """One sample: supervisor -> gains (eqs. 5.1-5.5) -> ``PID.step_gains``."""
        if self._pid is None:
            raise RuntimeError("call reset(n) before step()")
        if not (type(dt) is float and 0.0 < dt < np.inf):  # the engine passes a float
            dt = check_dt(dt)
        n = self._n
        if not (type(r) is np.ndarray and type(y) is np.ndarray and r.shape == y.shape == (n,)
                and r.dtype == y.dtype == np.float64):
            r = joint_signal("r", r, n)
            y = joint_signal("y", y, n)
        if self._few:
            return self._step_few(r, y, dt)
        e = r - y  # eq. (5.1)
        if not e.dot(e) < np.inf and not np.isfinite(e).all():
            _bad_error(r, y, n)
        if self._emax is None:
            self._emax = np.maximum(np.abs(e), 1e-6) * np.ones(self._n)
        if self._demax is None:
            self._demax = self._emax / self.tau_de
        de = np.zeros_like(e) if self._e_prev is None else e - self._e_prev  # eq. (5.2)
        self._e_prev = e
        en, dn = e / self._emax, de / (dt * self._demax)
        k = self._eval(en, dn)
        G = self._G = self._Kmin + self._span * k  # (3, n): Kp, Ki, Kd
        return self._pid._advance(e, dt, G[0], G[1], G[2])  # = step_gains, checks done

    def _step_few(self, r, y, dt):
        """:meth:`step` for a few joints on the table, in plain Python floats.

        The same equations in the same order of operations as the array path of
        :meth:`step` (the same numbers to the last bit): for the five joints of the arm,
        numpy's per-call overhead (about a microsecond per operation) would cost more
        than the arithmetic. ``r`` and ``y`` are float (n,) arrays here.
        """
        n = self._n
        es = (r - y).tolist()  # eq. (5.1)
        s = sum(es)
        if not s - s == 0.0:  # NaN or inf somewhere (a finite sum gives 0)
            _bad_error(r, y, n)
        if self._few_dt != dt or self._emax is None:
            if self._emax is None:  # "auto": the first error, as the array path
                e = np.array(es)
                self._emax = np.maximum(np.abs(e), 1e-6) * np.ones(n)
            if self._demax is None:
                self._demax = self._emax / self.tau_de
            # per joint: e_max, dt de_max, then Kmin and Kmax - Kmin of Kp, Ki, Kd
            self._consts = list(zip(self._emax.tolist(), (dt * self._demax).tolist(),
                                    *self._Kmin.tolist(), *self._span.tolist(), strict=True))
            self._few_dt = dt
        prev = es if self._e_prev is None else self._e_prev  # de = 0 at the first sample
        self._e_prev = es
        point, pid = self._point, self._pid
        if pid._lim is not None:  # saturation and anti-windup: the PID's own float path
            kp, ki, kd = [], [], []
            for (em, dd, a0, a1, a2, s0, s1, s2), e, ep in zip(self._consts, es, prev,
                                                              strict=True):
                q0, q1, q2 = point(e / em, (e - ep) / dd)  # eq. (5.2), the table
                kp.append(a0 + s0 * q0)  # eqs. (5.3)-(5.5)
                ki.append(a1 + s1 * q1)
                kd.append(a2 + s2 * q2)
            out = np.array(pid._advance_few(es, dt, kp, ki, kd) + kp + ki + kd)
            self._G = out[n:].reshape(3, n)  # a new array every step, as the array path's
            return out[:n]
        # no limit (the default): the PID's three equations (PID._advance_few) in the same
        # loop, its state (I, f, e_prev) per joint kept here
        Tf = pid.Tf
        c = Tf + dt
        out, state = [], []
        for (em, dd, a0, a1, a2, s0, s1, s2), e, ep, (I0, f0, pe) in zip(
                self._consts, es, prev, self._state, strict=True):
            q0, q1, q2 = point(e / em, (e - ep) / dd)  # eq. (5.2), the table
            kp = a0 + s0 * q0  # eqs. (5.3)-(5.5)
            ki = a1 + s1 * q1
            kd = a2 + s2 * q2
            f = (Tf * f0 + (e - pe)) / c  # derivative filter, integral, output
            I = I0 + (ki * dt) * e
            out += (kp * e + I + kd * f, kp, ki, kd)
            state.append((I, f, e))
        s = sum(out)
        if not s - s == 0.0 and not all(map(math.isfinite, out)):
            _overflow()  # the state is unchanged
        self._state = state
        out = np.array(out).reshape(n, 4).T
        self._G = out[1:]  # a new array every step, as the array path's
        return out[0]

    def tiled(self, copies: int) -> FuzzySupervisoryPID:
        """A fresh controller for ``copies`` arms side by side (per-joint values repeated).

        The ranges, ``e_max`` and ``de_max`` are repeated; the supervisor is shared.

        Parameters
        ----------
        copies : int
            Number of copies (>= 1); column ``c n + j`` is joint ``j`` of copy ``c``.
        """
        copies = positive_int("copies", copies)
        sizes = {v.size for rg in self.ranges.values() for v in (rg.Kmin, rg.Kmax) if v.ndim}
        sizes |= {v.size for v in (self.e_max, self.de_max) if v is not None and v.ndim}
        n = self._n if self._n is not None else (max(sizes) if sizes else 1)

        def rep(a):
            return a if a is None or a.ndim == 0 else np.tile(np.broadcast_to(a, (n,)), copies)

        ranges = {k: (rep(rg.Kmin), rep(rg.Kmax)) for k, rg in self.ranges.items()}
        scale = {k: "auto" if v is None else rep(v)
                 for k, v in (("e_max", self.e_max), ("de_max", self.de_max))}
        fast = self.fast
        return FuzzySupervisoryPID(ranges["Kp"], ranges["Ki"], ranges["Kd"],
                                   supervisor=self.supervisor, tau_de=self.tau_de,
                                   fast=fast, evaluator=None if self._eval_given is None
                                   else self._eval_given, **scale, **self.pid_kwargs)

    def telemetry_rows(self) -> tuple:
        """:meth:`telemetry` as ``(("Kp", "Ki", "Kd"), (3, n) array)``: one block per sample.

        The engine records it as one row of a (T, 3, n) array (cheaper than three).
        """
        return OUTPUTS, self._G

    def telemetry(self) -> dict:
        """The gains used at the last step: ``{"Kp", "Ki", "Kd"}`` each (n,)."""
        G = self._G  # a new array every step (never changed in place): no copies needed
        return {"Kp": G[0], "Ki": G[1], "Kd": G[2]}

