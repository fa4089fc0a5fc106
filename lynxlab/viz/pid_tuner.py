"""The live PID tuner of Chapter 3 (ipywidgets + matplotlib).

**What this module holds**

* :class:`TunerState` -- the tuner's settings (gains, derivative filter,
  voltage limit, load on/off, feedforward on/off), validated.
* :func:`evaluate` -- one tuner update without any display: simulation,
  metrics and a stability verdict (:class:`TunerResult`).
* :class:`PIDTuner` -- the figure and the widgets; every change updates the
  existing lines (``Line2D.set_data``) and redraws the same canvas; in a
  notebook the figure sits in one reused ``Output`` widget.
* :func:`static_figure` -- the default-state figure for the static book.

The loop is joint 1 of the arm (Table 2.2 motor) stepping 0 -> 120 deg, with an
optional load step.  Without a voltage limit the sampled loop is linear, and the
tuner runs it as one matrix recurrence (:class:`lynxlab.pid.LinearPIDLoop`, the
same numbers as the engine); with a limit it calls the engine
(:func:`lynxlab.simulate.simulate`).  The verdict comes from the sampled
closed-loop poles (``|z| < 1``); an unstable setting shows "UNSTABLE" and the
poles instead of an exploding curve.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

import numpy as np

from .. import thesis
from ..checks import store_real_fields

__all__ = ["TunerState", "TunerResult", "evaluate", "PIDTuner", "static_figure", "default_state"]


@dataclass(frozen=True)
class TunerState:
    """Settings of the tuner (SI; the angle in degrees since a person types it)."""

    Kp: float
    Ki: float
    Kd: float
    Tf: float = 1e-3  #: derivative filter, s
    u_limit: float = 0.0  #: volts; 0 = no limit
    load: bool = False
    feedforward: bool = False
    torque: float = -0.05  #: load step, N*m (joint side)
    t_load: float = 1.0  #: s
    target_deg: float = thesis.DESIRED_DEG[0]
    t_end: float = 2.0
    dt: float = 1e-3

    def __post_init__(self):
        store_real_fields(self, ("Kp", "Ki", "Kd", "Tf", "u_limit", "torque", "t_load",
                                 "target_deg", "t_end", "dt"))
        for name in ("Tf", "u_limit", "t_load"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)!r}")
        for name in ("t_end", "dt"):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)!r}")


def default_state(motor=None) -> TunerState:
    """Appendix B's root-locus gains for the Table 2.2 motor (recomputed, not typed)."""
    from ..ijc import thesis_pid_gains
    from ..motor import THESIS_MOTOR

    g = thesis_pid_gains((motor or THESIS_MOTOR,))
    return TunerState(float(g.Kp[0]), float(g.Ki[0]), float(g.Kd[0]))


@dataclass(frozen=True)
class TunerResult:
    t: np.ndarray
    theta_deg: np.ndarray
    u: np.ndarray
    stable: bool
    poles: np.ndarray  #: sampled closed-loop poles (z-plane) of the linear loop
    metrics: object  #: lynxlab.metrics.StepMetrics
    #: max ``|theta - theta_unloaded|`` after the load step, deg (nan without a load)
    deviation_deg: float
    verdict: str


def evaluate(state: TunerState, motor=None) -> TunerResult:
    """One tuner update: simulate, measure, judge stability (no display needed)."""
    from ..feedforward import LoadFeedforward
    from ..metrics import step_metrics
    from ..motor import THESIS_MOTOR
    from ..pid import PID, LinearPIDLoop
    from ..simulate import LoadStep, simulate

    motor = motor or THESIS_MOTOR
    s = state
    r = math.radians(s.target_deg)
    loop = LinearPIDLoop(motor, s.Kp, s.Ki, s.Kd, Tf=s.Tf, dt=s.dt, feedforward=s.feedforward)
    poles = loop.poles()
    lin_stable = bool(np.all(np.abs(poles) < 1.0 - 1e-12))
    loads = [LoadStep(s.t_load, s.torque)] if s.load else []
    if s.u_limit > 0:
        res = simulate(motor, PID(s.Kp, s.Ki, s.Kd, Tf=s.Tf, u_limit=s.u_limit), [r],
                       t_end=s.t_end, dt=s.dt, loads=loads, u_limit=s.u_limit,
                       feedforward=LoadFeedforward(motor) if s.feedforward else None)
        t, th, u, stable = res.t, res.theta[:, 0], res.u[:, 0], res.stable
        base = None
        if loads and stable:
            b = simulate(motor, PID(s.Kp, s.Ki, s.Kd, Tf=s.Tf, u_limit=s.u_limit), [r],
                         t_end=s.t_end, dt=s.dt, u_limit=s.u_limit)
            base = b.theta[:, 0]
    else:
        if lin_stable:
            t, th, u = loop.simulate(r, t_end=s.t_end, loads=loads)
            th, u = th[:, 0], u[:, 0]
            base = None
            if loads:
                base = loop.simulate(r, t_end=s.t_end)[1][:, 0]
        else:
            t, th, u, base = np.zeros(0), np.zeros(0), np.zeros(0), None
        stable = lin_stable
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
            verdict = ("saturated run stayed bounded, but the linear loop is unstable "
                       f"(|z| = {rho:.4f})")
    else:
        verdict = f"UNSTABLE (largest |z| = {rho:.4f} >= 1)"
    return TunerResult(t, np.degrees(th), u, bool(stable), poles, m, dev, verdict)


def _thesis_text() -> str:
    os_, tr, sse = thesis.TABLE_6_3[1]
    b = thesis.TABLE_B_1["pid"]
    return (f"thesis, Table 6.3 motor 1: OS {os_:g}, tr {tr:g} s, SSE {sse:g}\n"
            f"thesis, Table B.1 PID: OS {b['OS_pct']:g} %, Ts {b['Ts']:g} s, Tp {b['Tp']:g} s")


def _ours_text(res: TunerResult) -> str:
    m = res.metrics
    lines = [res.verdict]
    if res.stable:
        lines.append(f"ours: OS {m.overshoot_pct:.2f} %, tr {m.rise_time:.3f} s, "
                     f"ts {m.settling_time:.3f} s, SSE {math.degrees(m.sse):.3g} deg")
        if math.isfinite(res.deviation_deg):
            lines.append(f"load deviation {res.deviation_deg:.3g} deg")
    return "\n".join(lines)


class PIDTuner:
    """Figure + widgets.  ``PIDTuner().update(Kp=...)`` works without a display.

    Parameters
    ----------
    state : TunerState, optional
        Initial settings (default :func:`default_state`).
    motor : DCMotor, optional
        The joint (default the Table 2.2 motor).
    """

    def __init__(self, state: TunerState | None = None, motor=None):
        import matplotlib.pyplot as plt

        self.motor = motor
        self.state = state or default_state(motor)
        fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True,
                                       gridspec_kw={"height_ratios": [2, 1]})
        plt.close(fig)  # we manage display ourselves (no duplicate inline figure)
        self.fig, self.ax1, self.ax2 = fig, ax1, ax2
        (self.l_ref,) = ax1.plot([], [], "k--", lw=1, label="reference")
        (self.l_y,) = ax1.plot([], [], "C0", lw=1.6, label=r"$\theta_1$")
        (self.l_u,) = ax2.plot([], [], "C1", lw=1.2)
        ax1.set_ylabel("angle (deg)")
        ax2.set_ylabel("voltage (V)")
        ax2.set_xlabel("time (s)")
        ax1.legend(loc="lower right")
        ax1.grid(True, alpha=0.3)
        ax2.grid(True, alpha=0.3)
        self.t_ours = ax1.text(0.02, 0.04, "", transform=ax1.transAxes, fontsize=8, va="bottom",
                               family="monospace",
                               bbox=dict(boxstyle="round", fc="white", alpha=0.85))
        self.t_thesis = ax1.text(0.98, 0.60, _thesis_text(), transform=ax1.transAxes, fontsize=7,
                                 ha="right", va="top", color="0.3")
        self.t_bad = ax1.text(0.5, 0.55, "", transform=ax1.transAxes, fontsize=22, ha="center",
                              color="C3", weight="bold")
        self.result = None
        self._widgets = None
        self._out = None
        self.update()

    # -- drawing ------------------------------------------------------------
    def update(self, **changes) -> TunerResult:
        """Apply ``changes`` to the state, re-run, update the lines in place."""
        if changes:
            self.state = replace(self.state, **changes)
        res = evaluate(self.state, self.motor)
        self.result = res
        s = self.state
        T = np.array([0.0, s.t_end])
        self.l_ref.set_data(T, [s.target_deg, s.target_deg])
        if res.stable:
            self.l_y.set_data(res.t, res.theta_deg)
            self.l_u.set_data(res.t, res.u)
            self.t_bad.set_text("")
            lo = min(0.0, float(np.min(res.theta_deg)))
            hi = max(s.target_deg, float(np.max(res.theta_deg)))
            pad = 0.08 * (hi - lo or 1.0)
            self.ax1.set_ylim(lo - pad, hi + pad)
            umax = float(np.max(np.abs(res.u))) or 1.0
            self.ax2.set_ylim(-1.1 * umax, 1.1 * umax)
        else:
            self.l_y.set_data([], [])
            self.l_u.set_data([], [])
            self.t_bad.set_text("unstable")
            self.ax1.set_ylim(-0.1 * s.target_deg, 1.3 * s.target_deg)
            self.ax2.set_ylim(-1, 1)
        self.ax1.set_xlim(0, s.t_end)
        self.t_ours.set_text(_ours_text(res))
        self.ax1.set_title(f"Kp={s.Kp:.3g}  Ki={s.Ki:.3g}  Kd={s.Kd:.3g}  Tf={s.Tf * 1e3:.3g} ms  "
                           f"u_limit={'off' if s.u_limit == 0 else f'{s.u_limit:g} V'}  "
                           f"load={'on' if s.load else 'off'}  "
                           f"ff={'on' if s.feedforward else 'off'}",
                           fontsize=9)
        self.fig.canvas.draw_idle()
        if self._out is not None:
            from IPython.display import display

            with self._out:
                self._out.clear_output(wait=True)
                display(self.fig)
        return res

    # -- widgets ------------------------------------------------------------
    def widgets(self):
        """The control panel and the figure (an ``ipywidgets.VBox``)."""
        import ipywidgets as W

        s = self.state
        cu = {"continuous_update": False}
        sl = {
            "Kp": W.FloatSlider(value=s.Kp, min=0, max=60, step=0.1, description="Kp", **cu),
            "Ki": W.FloatSlider(value=s.Ki, min=0, max=100, step=0.05, description="Ki", **cu),
            "Kd": W.FloatSlider(value=s.Kd, min=0, max=1.0, step=0.002, description="Kd",
                                readout_format=".3f", **cu),
            "Tf": W.FloatSlider(value=s.Tf * 1e3, min=0, max=20, step=0.1,
                                description="Tf (ms)", **cu),
            "u_limit": W.FloatSlider(value=s.u_limit, min=0, max=50, step=0.5,
                                     description="|u| max (V)", **cu),
            "load": W.Checkbox(value=s.load, description="load step"),
            "feedforward": W.Checkbox(value=s.feedforward, description="feedforward"),
        }
        self._out = W.Output()

        def on_change(_change=None):
            vals = {k: w.value for k, w in sl.items()}
            vals["Tf"] = vals["Tf"] * 1e-3
            self.update(**vals)

        for w in sl.values():
            w.observe(on_change, names="value")
        self._widgets = sl
        box = W.VBox([W.HBox([W.VBox([sl["Kp"], sl["Ki"], sl["Kd"]]),
                              W.VBox([sl["Tf"], sl["u_limit"], sl["load"], sl["feedforward"]])]),
                      self._out])
        self.update()
        return box

    def state_dict(self) -> dict:
        return asdict(self.state)


def static_figure(state: TunerState | None = None, motor=None):
    """The tuner's figure in its default state (for the static book)."""
    return PIDTuner(state, motor).fig
