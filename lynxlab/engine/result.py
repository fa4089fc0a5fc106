"""The one result of every closed-loop run: :class:`RunResult`.

Every engine and experiment of the course returns it: :func:`lynxlab.engine.simulate`,
:meth:`lynxlab.engine.LinearPIDLoop.simulate`, :func:`lynxlab.ijc.run_ijc`, the tuners'
runs, and (through it) the Chapter 6 studies. Like python-control's ``TimeResponseData`` it
is frozen, plots itself through :mod:`lynxlab.viz.runs`, measures itself with
:func:`lynxlab.metrics.step_metrics`, and unpacks as ``t, theta, u = result``.
"""

from __future__ import annotations

from contextvars import ContextVar
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from ..checks import as_real, readonly
from ..metrics import StepMetrics, nan_metrics, step_metrics
from .stability import StabilityVerdict, run_verdict

__all__ = ["RunResult"]

_ARRAYS = ("t", "r", "theta", "omega", "i_a", "u", "e", "d")

#: True while :meth:`RunResult._adopt` builds a result: C-contiguous float64 arrays are
#: then kept (made read-only) instead of copied -- the engine hands over records it made
#: for the result and never touches again.
_ADOPTING: ContextVar[bool] = ContextVar("_ADOPTING", default=False)


def _own(value: np.ndarray, adopt: bool) -> np.ndarray:
    """``value`` as the result's own array: a copy, or ``value`` itself when adopting a
    C-contiguous float64 array (a strided view is copied: the copy's layout, C order, is
    the one every reduction over the record has always seen)."""
    if adopt and value.dtype == np.float64 and value.flags.c_contiguous:
        return value
    return np.array(value)


@dataclass(frozen=True, eq=False)
class RunResult:
    """Time series of one closed-loop run; every array is (T, n) except ``t`` (T,).

    The arrays are read-only (a copy is yours to change: ``result.theta.copy()``).

    Parameters
    ----------
    t : ndarray (T,)
        Sample times, s.
    r : ndarray (T, n)
        Reference, rad.
    theta, omega, i_a : ndarray (T, n)
        Joint angle (rad), speed (rad/s) and armature current (A).
    u : ndarray (T, n)
        Applied (clipped) armature voltage, V.
    e : ndarray (T, n)
        Error ``r - theta``, rad.
    extra : mapping
        Controller telemetry, name -> (T, ...) (e.g. the supervisor's ``Kp``, (T, n)), plus
        ``"u_ff"`` (feedforward volts) when a feedforward was given.
    stable : bool
        As given: False if the engine stopped the run early (it diverged). After
        construction, ``stable`` is the verdict of the package's stability rule
        (:mod:`lynxlab.engine.stability`: bounded, inside ``limits``, settling -- a
        sustained oscillation is not stable); :attr:`completed` keeps what was given.
    reason : str
        As given: why the engine stopped early. After construction: why the run is not
        stable ("" when it is).
    d : ndarray (T, n)
        Load torque on the joint side, N*m.
    dt : float
        Sample time, s.
    limits : (lo, hi), optional
        Joint limits, rad, each a float or an (n,) array: a run that leaves them is not
        stable.

    Attributes
    ----------
    verdict : lynxlab.engine.stability.StabilityVerdict
        The rule's verdict: which part failed (``verdict.part``), on which joints.
    completed : bool
        The engine ran to the end (it did not stop on divergence).

    Raises
    ------
    TypeError
        If an array is not numeric (complex included) or missing.
    ValueError
        If ``t`` is not (T,), ``theta`` not (T, n), another array not the shape of
        ``theta``, or a telemetry array not (T, ...); the message names the array.

    Examples
    --------
    >>> import numpy as np
    >>> from lynxlab.engine import simulate
    >>> from lynxlab.motor import THESIS_MOTOR
    >>> from lynxlab.pid import PID
    >>> res = simulate(THESIS_MOTOR, PID(Kp=5.0, Kd=0.1), 1.0, t_end=1.0)
    >>> t, theta, u = res
    >>> theta.shape, res.n, res.stable
    ((1001, 1), 1, True)
    """

    t: np.ndarray
    r: np.ndarray
    theta: np.ndarray
    omega: np.ndarray
    i_a: np.ndarray
    u: np.ndarray
    e: np.ndarray
    extra: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    stable: bool = True
    reason: str = ""
    d: np.ndarray | None = None
    dt: float = float("nan")
    limits: tuple | None = None
    verdict: StabilityVerdict = field(init=False, repr=False, compare=False)
    completed: bool = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        adopt = _ADOPTING.get()
        for name in ("t", "theta", *(a for a in _ARRAYS if a not in ("t", "theta"))):
            value = getattr(self, name)
            if value is None:
                if name != "d":
                    raise TypeError(f"RunResult.{name} must be an array, got None")
                value = np.zeros_like(self.theta)
            arr = _own(as_real(f"RunResult.{name}", value), adopt)  # it owns its data
            if name == "t":
                if arr.ndim != 1:
                    raise ValueError(f"RunResult.t must be the sample times, shape (T,), got "
                                     f"shape {arr.shape}")
            elif name == "theta":
                if arr.ndim != 2 or arr.shape[0] != self.t.size:
                    raise ValueError(f"RunResult.theta must have shape (T, n) = "
                                     f"({self.t.size}, n) (one column per joint, T as t), "
                                     f"got shape {arr.shape}")
            elif arr.shape != self.theta.shape:
                raise ValueError(f"RunResult.{name} must have the shape of theta "
                                 f"{self.theta.shape}, got shape {arr.shape}")
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)
        extra = {}
        for key, value in dict(self.extra).items():
            arr = _own(as_real(f"RunResult.extra[{key!r}]", value), adopt)
            if arr.ndim < 1 or arr.shape[0] != self.t.size:
                raise ValueError(f"RunResult.extra[{key!r}] must have one row per sample, "
                                 f"shape ({self.t.size}, ...), got shape {arr.shape}")
            arr.flags.writeable = False
            extra[str(key)] = arr
        object.__setattr__(self, "extra", MappingProxyType(extra))
        limits = self.limits
        if limits is not None:
            try:
                lo, hi = limits
            except (TypeError, ValueError):
                raise ValueError(f"RunResult.limits must be (lo, hi) in rad, got {limits!r}") \
                    from None
            n = self.theta.shape[1]
            lo, hi = (readonly(np.broadcast_to(as_real("RunResult.limits", b, "rad"), (n,)))
                      for b in (lo, hi))
            limits = (lo, hi)
        object.__setattr__(self, "limits", limits)
        completed = bool(self.stable)
        verdict = run_verdict(self.t, self.r, self.theta, d=self.d, limits=limits,
                              ran=completed, why=str(self.reason))
        object.__setattr__(self, "completed", completed)
        object.__setattr__(self, "verdict", verdict)
        object.__setattr__(self, "stable", verdict.stable)
        object.__setattr__(self, "reason", verdict.reason if not verdict.stable
                           else str(self.reason))
        object.__setattr__(self, "dt", float(self.dt))

    @classmethod
    def _adopt(cls, **fields) -> RunResult:
        """The engines' constructor: the result takes over the arrays it is given.

        For records an engine has just made and hands over (the reference, error, load and
        time arrays of a run): the C-contiguous float64 ones are made read-only and kept,
        not copied (a batch of 1000 columns x 3001 samples is 24 MB per array); any other
        array is copied as by the ordinary constructor. The caller must hold no other
        reference it writes through. Users build results with ``RunResult(...)``, which
        copies everything.

        Parameters
        ----------
        **fields
            The fields of :class:`RunResult`.

        Returns
        -------
        RunResult
        """
        token = _ADOPTING.set(True)
        try:
            return cls(**fields)
        finally:
            _ADOPTING.reset(token)

    # -- data: pickles and deep-copies (the read-only views are rebuilt on loading) --
    def __getstate__(self) -> dict:
        """The fields as plain data (``extra`` as a dict), for pickle and copy.

        Returns
        -------
        dict
        """
        state = dict(self.__dict__)
        state["extra"] = dict(self.extra)
        return state

    def __setstate__(self, state: dict) -> None:
        """Restore from :meth:`__getstate__`: arrays read-only again, ``extra`` frozen.

        Parameters
        ----------
        state : dict
            What :meth:`__getstate__` returned.
        """
        state = dict(state)
        for value in state.values():
            if isinstance(value, np.ndarray):
                value.flags.writeable = False
        extra = {}
        for key, value in state["extra"].items():
            value.flags.writeable = False
            extra[key] = value
        state["extra"] = MappingProxyType(extra)
        if state.get("limits") is not None:
            for b in state["limits"]:
                b.flags.writeable = False
        self.__dict__.update(state)

    def _joint_indices(self, joints) -> list[int]:
        """``joints`` as a list of int column indices in 0..n-1 (named errors otherwise)."""
        if isinstance(joints, (int, np.integer)) and not isinstance(joints, bool):
            joints = [joints]
        try:
            items = list(joints)
        except TypeError:
            raise TypeError(f"joints must be a sequence of joint indices (int, 0..{self.n - 1})"
                            f", got {joints!r}") from None
        out = []
        for j in items:
            if isinstance(j, (bool, np.bool_)) or not isinstance(j, (int, np.integer)):
                raise TypeError(f"joints must hold integer joint indices 0..{self.n - 1}, "
                                f"got {j!r} in {joints!r}")
            if not 0 <= int(j) < self.n:
                raise ValueError(f"joints must be in 0..{self.n - 1}, got {int(j)}")
            out.append(int(j))
        return out

    @property
    def n(self) -> int:
        """Number of joints."""
        return self.theta.shape[1]

    def __iter__(self):
        """``t, theta, u = result`` (the three series a plot of a run needs most)."""
        return iter((self.t, self.theta, self.u))

    def columns(self, cols) -> RunResult:
        """The run of some of its columns (joints), judged on its own.

        The stability verdict is made again from those columns alone: one column's limit
        cycle does not make its neighbours unstable. (``dataclasses.replace`` would pass
        this run's verdict on as the engine's word and keep it for every column.) The
        telemetry in :attr:`extra` is dropped.

        Parameters
        ----------
        cols : slice or sequence of int
            The columns to keep.

        Returns
        -------
        RunResult
        """
        if not isinstance(cols, slice):
            idx = np.asarray(cols)
            if idx.ndim != 1 or idx.size == 0 or idx.dtype.kind not in "iu":
                raise TypeError(f"cols must be a slice or a non-empty sequence of column "
                                f"indices (int), got {cols!r}")
            if idx.min() < -self.n or idx.max() >= self.n:
                raise ValueError(f"cols must index the run's {self.n} columns, got {cols!r}")
            cols = idx
        limits = None if self.limits is None else tuple(b[cols] for b in self.limits)
        return RunResult(
            t=self.t, r=self.r[:, cols], theta=self.theta[:, cols], omega=self.omega[:, cols],
            i_a=self.i_a[:, cols], u=self.u[:, cols], e=self.e[:, cols], extra={},
            stable=self.completed, reason="" if self.completed else self.reason,
            d=None if self.d is None else self.d[:, cols], dt=self.dt, limits=limits)

    def metrics(self, *, theta0=None) -> tuple[StepMetrics, ...]:
        """:func:`lynxlab.metrics.step_metrics` of every joint, towards the final reference.

        Parameters
        ----------
        theta0 : float or array (n,), optional
            Where each step starts, rad (default: the first sample of ``theta``).

        Returns
        -------
        tuple of StepMetrics
            One per joint, ``stable`` as the run's verdict for that joint
            (:attr:`verdict` ``.joints``: a joint that oscillates or left its limits, or
            every joint of a run stopped early, has NaN figures and the run's ``reason``).
            A run stopped before its second sample gives NaN figures with the run's
            ``reason`` and its ``stable`` for every joint.
        """
        if self.t.size < 2:
            why = self.reason or "the record holds fewer than 2 samples"
            return tuple(nan_metrics(why, stable=self.stable) for _ in range(self.n))
        start = self.theta[0] if theta0 is None else np.broadcast_to(
            np.asarray(theta0, dtype=float), (self.n,))
        bad = set(self.verdict.joints)
        return tuple(step_metrics(self.t, self.theta[:, j], self.r[-1, j], start[j],
                                  stable=j not in bad, reason=self.reason if j in bad else "")
                     for j in range(self.n))

    def plot(self, quantity: str = "theta", **kwargs):
        """Plot one quantity of every joint against time (:func:`lynxlab.viz.runs.plot_run`).

        Parameters
        ----------
        quantity : str
            ``"theta"`` (with the reference), ``"e"``, ``"omega"``, ``"u"``, ``"i_a"``,
            ``"d"`` or a telemetry name.
        **kwargs
            Passed to :func:`lynxlab.viz.runs.plot_run` (``ax``, ``joints``, ``labels``,
            ``degrees``, ``title``).

        Returns
        -------
        matplotlib.axes.Axes

        Raises
        ------
        TypeError
            If ``joints`` is not a sequence of integers (``0.7`` is not a joint index).
        ValueError
            If a joint index is outside ``0 .. n-1``.
        """
        # matplotlib is imported only when a run is plotted (the engine does not need it)
        from ..viz.runs import plot_run

        if kwargs.get("joints") is not None:
            kwargs["joints"] = self._joint_indices(kwargs["joints"])

        return plot_run(self, quantity, **kwargs)
