"""The live PID tuner of Chapter 3 (§3.5), on the common :mod:`lynxlab.viz.tuner` base.

**What this module holds**

* :class:`PIDSettings` -- gains, derivative filter, voltage limit, load on/off,
  feedforward on/off, the step and the run length; frozen and validated;
* :func:`evaluate` -- one tuner update without any display: simulation, metrics and a
  stability verdict (:class:`PIDResult`);
* :func:`default_settings` -- Appendix B's root-locus gains, recomputed;
* :class:`PIDTuner` -- the figure (angle and voltage) and the live panel;
  ``PIDTuner().show()`` in a notebook.

The loop is joint 1 of the arm (Table 2.2 motor) stepping 0 -> 120 deg, with an
optional load step. Without a voltage limit the sampled loop is linear, and the tuner
runs it as one matrix recurrence (:class:`lynxlab.engine.LinearPIDLoop`, the same numbers
as the engine); with a limit it calls the engine (:func:`lynxlab.engine.simulate`).
The verdict comes from the sampled closed-loop poles (``|z| < 1``); an unstable
setting shows "unstable" and the largest pole instead of an exploding curve.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import thesis
from ..checks import field_bool, field_range, field_samples, store_real_fields
from ..engine import LinearPIDLoop, LoadStep, simulate
from ..feedforward import LoadFeedforward
from ..ijc import course_pid_gains
from ..metrics import step_metrics
from ..motor import THESIS_MOTOR, DCMotor
from ..pid import PID
from .tuner import MAX_SAMPLES, Control, Tuner, keep_limits, nice_ceil, nice_limits

__all__ = ["PIDSettings", "PIDResult", "evaluate", "default_settings", "PIDTuner"]


@dataclass(frozen=True)
class PIDSettings:
    """Settings of the PID tuner (SI; the target angle in degrees since a person types it).

    Parameters
    ----------
    Kp, Ki, Kd : float
        PID gains (V/rad, V/(rad s), V s/rad), finite.
    Tf : float
        Derivative filter time constant, s (>= 0).
    u_limit : float
        Voltage limit, V (>= 0; 0 = no limit, the linear fast path).
    load : bool
        Apply the load-torque step ``torque`` at ``t_load``.
    feedforward : bool
        Add the load feedforward (:class:`lynxlab.feedforward.LoadFeedforward`).
    torque : float
        Load step, N m (joint side).
    t_load : float
        Time of the load step, s (>= 0).
    target_deg : float
        Step target, deg.
    t_end, dt : float
        Run length and sample time, s (> 0; at most ``tuner.MAX_SAMPLES`` samples).
    motor : DCMotor
        The joint's motor (default Table 2.2).
    """

    Kp: float
    Ki: float
    Kd: float
    Tf: float = 1e-3
    u_limit: float = 0.0
    load: bool = False
    feedforward: bool = False
    torque: float = -0.05
    t_load: float = 1.0
    target_deg: float = thesis.DESIRED_DEG[0]
    t_end: float = 2.0
    dt: float = 1e-3
    motor: DCMotor = THESIS_MOTOR

    def __post_init__(self):
        store_real_fields(self, ("Kp", "Ki", "Kd", "Tf", "u_limit", "torque", "t_load",
                          "target_deg", "t_end", "dt"))
        for name in ("Tf", "u_limit", "t_load"):
            field_range(self, name, 0.0)
        field_samples(self, max_samples=MAX_SAMPLES)
        field_bool(self, "load")
        field_bool(self, "feedforward")
        if not isinstance(self.motor, DCMotor):
            raise TypeError(f"motor must be a DCMotor, got {type(self.motor).__name__}")


def default_settings(motor: DCMotor | None = None) -> PIDSettings:
    """Appendix B's root-locus gains for ``motor`` (recomputed, not typed).

    Parameters
    ----------
    motor : DCMotor, optional
        Default: the Table 2.2 motor.
    """

    m = motor or THESIS_MOTOR
    g = course_pid_gains((m,))
    return PIDSettings(float(g.Kp[0]), float(g.Ki[0]), float(g.Kd[0]), motor=m)


@dataclass(frozen=True)
class PIDResult:
    """One PID tuner update (see :func:`evaluate`).

    Parameters
    ----------
    t : ndarray
        Sample times, s (empty when unstable on the linear path).
    theta_deg : ndarray
        Joint angle, deg.
    u : ndarray
        Voltage, V.
    stable : bool
        The run stayed bounded (the linear loop: every sampled pole inside the unit circle).
    poles : ndarray
        Sampled closed-loop poles (z-plane) of the linear loop.
    metrics : lynxlab.metrics.StepMetrics
        Step figures (NaN when unstable).
    deviation_deg : float
        Max ``|theta - theta_unloaded|`` after the load step, deg (NaN without a load).
    verdict : str
        One line for the reader.
    """

    t: np.ndarray
    theta_deg: np.ndarray
    u: np.ndarray
    stable: bool
    poles: np.ndarray
    metrics: object
    deviation_deg: float
    verdict: str


def evaluate(settings: PIDSettings) -> PIDResult:
    """One tuner update: simulate, measure, judge stability (no display needed).

    Parameters
    ----------
    settings : PIDSettings
        What to run.
    """

    if not isinstance(settings, PIDSettings):
        raise TypeError(f"settings must be a PIDSettings, got {type(settings).__name__}")
    s, motor = settings, settings.motor
    r = math.radians(s.target_deg)
    loop = LinearPIDLoop(motor, s.Kp, s.Ki, s.Kd, Tf=s.Tf, dt=s.dt, feedforward=s.feedforward)
    poles = loop.poles()
    lin_stable = bool(np.all(np.abs(poles) < 1.0 - 1e-12))
    loads = [LoadStep(s.t_load, s.torque)] if s.load else []
    base = None
    if s.u_limit > 0:
        def pid():
            return PID(s.Kp, s.Ki, s.Kd, Tf=s.Tf, u_limit=s.u_limit)

        res = simulate(motor, pid(), [r], t_end=s.t_end, dt=s.dt, loads=loads,
                       u_limit=s.u_limit,
                       feedforward=LoadFeedforward(motor) if s.feedforward else None)
        t, th, u, stable = res.t, res.theta[:, 0], res.u[:, 0], res.stable
        if loads and stable:
            base = simulate(motor, pid(), [r], t_end=s.t_end, dt=s.dt,
                            u_limit=s.u_limit).theta[:, 0]
    elif lin_stable:
        res = loop.simulate(r, t_end=s.t_end, loads=loads)
        t, th, u = res.t, res.theta[:, 0], res.u[:, 0]
        if loads:
            base = loop.simulate(r, t_end=s.t_end).theta[:, 0]
        stable = res.stable  # the package's rule (engine.stability): bounded and settling
    else:
        t, th, u, stable = np.zeros(0), np.zeros(0), np.zeros(0), False
    if stable and t.size:
        m = step_metrics(t, th, r)
    else:
        m = step_metrics(np.array([0.0, 1.0]), np.zeros(2), r, stable=False,
                         reason="unstable closed loop")
    dev = math.nan
    if base is not None and stable:
        k = t >= s.t_load
        dev = float(np.degrees(np.max(np.abs(th[k] - base[k])))) if np.any(k) else math.nan
    rho = float(np.max(np.abs(poles)))
    if stable:
        verdict = f"stable (largest |z| = {rho:.6f})"
        if s.u_limit > 0 and not lin_stable:
            verdict = ("saturated run stayed bounded and settled, but the linear loop is "
                       f"unstable (|z| = {rho:.4f})")
    elif lin_stable or s.u_limit > 0 and t.size:
        verdict = f"NOT STABLE: {res.reason} (largest |z| = {rho:.4f})"
    else:
        verdict = f"UNSTABLE (largest |z| = {rho:.4f} >= 1)"
    return PIDResult(t, np.degrees(th), u, bool(stable), poles, m, dev, verdict)


def _thesis_text() -> str:
    os_, tr, sse = thesis.TABLE_6_3[1]
    b = thesis.TABLE_B_1["pid"]
    return (f"thesis, Table 6.3 motor 1: OS {os_:g}, tr {tr:g} s, SSE {sse:g}\n"
            f"thesis, Table B.1 PID: OS {b['overshoot_pct']:g} %, Ts {b['Ts']:g} s, "
            f"Tp {b['Tp']:g} s")


def _ours_text(res: PIDResult) -> str:
    m = res.metrics
    lines = [res.verdict]
    if res.stable:
        lines.append(f"ours: OS {m.overshoot_pct:.2f} %, tr {m.rise_time:.3f} s, "
                     f"ts {m.settling_time:.3f} s, SSE {math.degrees(m.sse):.3g} deg")
        lines.append(f"peak |u| {float(np.max(np.abs(res.u))):.3g} V")
        if math.isfinite(res.deviation_deg):
            lines.append(f"load deviation {res.deviation_deg:.3g} deg")
    return "\n".join(lines)


class PIDTuner(Tuner):
    """The PID tuner: joint 1's step response and voltage, with the stability verdict.

    Parameters
    ----------
    settings : PIDSettings, optional
        Initial settings (default :func:`default_settings`).
    **changes
        Fields to change on top of ``settings``.

    Examples
    --------
    >>> tu = PIDTuner()                 # doctest: +SKIP
    >>> tu.update(Kp=500.0).verdict     # doctest: +SKIP
    'UNSTABLE (largest |z| = ... >= 1)'
    """

    settings_type = PIDSettings
    figsize = (8.0, 6.0)
    controls_per_column = 4
    live_note = ("sliders for K<sub>p</sub>, K<sub>I</sub>, K<sub>D</sub>, the derivative filter "
                 "and a voltage limit, and boxes for the load step and the feedforward, "
                 "redraw this figure while you drag")
    controls = (
        Control("Kp", "Kp (V/rad)", lo=0.0, hi=60.0, step=0.1),
        Control("Ki", "Ki (V/(rad s))", lo=0.0, hi=100.0, step=0.05),
        Control("Kd", "Kd (V s/rad)", lo=0.0, hi=1.0, step=0.002, fmt=".3f"),
        Control("Tf", "Tf (ms)", lo=0.0, hi=20.0, step=0.1, scale=1e-3),
        Control("u_limit", "|u| max (V; 0 = none)", lo=0.0, hi=50.0, step=0.5),
        Control("load", "load step", kind="check"),
        Control("feedforward", "load feedforward", kind="check"),
    )

    @classmethod
    def default_settings(cls) -> PIDSettings:
        """Appendix B's gains for the Table 2.2 motor (see :func:`default_settings`)."""
        return default_settings()

    #: the run (the module-level :func:`evaluate`)
    evaluate = staticmethod(evaluate)

    def status(self, result: PIDResult) -> str:
        """The verdict line under the controls.

        Parameters
        ----------
        result : PIDResult
            The current result.
        """
        import html

        colour = "inherit" if result.stable else "#c0392b"
        ours = _ours_text(result).split("\n")[1:]
        verdict = html.escape(result.verdict)
        return (f"<div style='font-size:90%'><b style='color:{colour}'>{verdict}</b><br>"
                f"{html.escape('; '.join(ours))}</div>")

    def _build(self, fig):
        ax1, ax2 = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [2, 1]})
        self.ax1, self.ax2 = ax1, ax2
        (self.l_ref,) = ax1.plot([], [], "k--", lw=1, label="reference")
        (self.l_y,) = ax1.plot([], [], "C0", lw=1.6, label=r"$\theta_1$")
        (self.l_u,) = ax2.plot([], [], "C1", lw=1.2)
        ax1.set_ylabel("joint angle (deg)")
        ax2.set_ylabel("voltage (V)")
        ax2.set_xlabel("time (s)")
        ax1.legend(handles=[self.l_ref, self.l_y], loc="center right")
        ax1.grid(True, alpha=0.3)
        ax2.grid(True, alpha=0.3)
        box = dict(boxstyle="round", fc="white", ec="0.8", alpha=0.9)
        self.t_ours = ax1.text(0.02, 0.04, "", transform=ax1.transAxes, fontsize=8,
                               va="bottom", family="monospace", bbox=box)
        # the thesis's printed figures: bottom right, clear of the curve's early rise
        self.t_thesis = ax1.text(0.98, 0.04, _thesis_text(), transform=ax1.transAxes,
                                 fontsize=7, ha="right", va="bottom", color="0.3", bbox=box)
        # "unstable": upper middle, above both text boxes
        self.t_bad = ax1.text(0.5, 0.72, "", transform=ax1.transAxes, fontsize=22,
                              ha="center", va="center", color="C3", weight="bold")
        self.t_title = ax1.text(0.5, 1.02, "", transform=ax1.transAxes, fontsize=9,
                                ha="center", va="bottom")
        fig.subplots_adjust(left=0.1, right=0.97, top=0.93, bottom=0.09, hspace=0.08)
        self._animated = [self.l_ref, self.l_y, self.l_u, self.t_bad]
        self._static_only = [self.t_ours, self.t_title]

    def _draw(self, s: PIDSettings, res: PIDResult):
        self.l_ref.set_data([0.0, s.t_end], [s.target_deg, s.target_deg])
        if res.stable:
            self.l_y.set_data(res.t, res.theta_deg)
            self.l_u.set_data(res.t, res.u)
            self.t_bad.set_text("")
            prev = None if self._key is None else self._key[0]
            ylim = keep_limits(prev, min(0.0, float(np.min(res.theta_deg))),
                               max(s.target_deg, float(np.max(res.theta_deg))))
            # scale to the bulk of the voltage: the derivative kick of the step's first
            # sample (hundreds of volts unlimited) would flatten the rest; its peak is printed
            q = 1.1 * float(np.quantile(np.abs(res.u), 0.98))
            prev_u = None if self._key is None else self._key[1]
            if prev_u is not None and 0.3 * prev_u <= q <= prev_u:
                umax = prev_u
            else:  # grown past the axis (e.g. dragging u_limit up): room for the next steps
                umax = nice_ceil(2.0 * q if prev_u is not None and q > prev_u else q)
        else:
            self.l_y.set_data([], [])
            self.l_u.set_data([], [])
            self.t_bad.set_text("unstable")
            ylim = nice_limits(min(0.0, s.target_deg), max(0.0, s.target_deg))
            umax = 1.0
        self.t_ours.set_text(_ours_text(res))
        lim = "off" if s.u_limit == 0 else f"{s.u_limit:g} V"
        self.t_title.set_text(
            f"Kp={s.Kp:.3g}  Ki={s.Ki:.3g}  Kd={s.Kd:.3g}  Tf={s.Tf * 1e3:.3g} ms  "
            f"u_limit={lim}  load={'on' if s.load else 'off'}  "
            f"ff={'on' if s.feedforward else 'off'}")
        key = (ylim, umax, s.t_end)
        if key != self._key:
            self.ax1.set_ylim(*ylim)
            self.ax2.set_ylim(-umax, umax)
            self.ax1.set_xlim(0.0, s.t_end)
        return key
