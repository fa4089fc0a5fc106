"""A live tuner for the thesis FLC (Chapter 4): ipywidgets + matplotlib.

* :func:`tuner_figure` -- one figure for a given setting: the joint's step
  response under the FLC beside the course PID, with rise time, overshoot and
  SSE of both, and the FLC's control surface ``U(E, DE)`` (no-fire regions
  shaded). Static; the book shows it in its default state.
* :func:`flc_tuner` -- the widget: sliders for ``k_e``, ``k_de``, ``k_u``, the
  number of terms (5 or 7), the term overlap, Mamdani/Larsen and the
  defuzzification method; the figure is redrawn in place on every change.
  It needs a running kernel (JupyterLab via ``make lab``, or Binder).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

import numpy as np

__all__ = ["TunerSettings", "tuner_figure", "flc_tuner", "simulate_setting"]


@dataclass(frozen=True)
class TunerSettings:
    """One setting of the tuner (defaults: the course's thesis FLC)."""

    k_e: float = 180.0 / np.pi
    k_de: float = 0.1 * 180.0 / np.pi
    k_u: float = 0.25
    n_terms: int = 7
    overlap: float = 1.0
    implication: str = "min"  # "min" Mamdani, "prod" Larsen
    defuzz: str = "centroid"
    joint: int = 0  # 0-based joint of the Lynx6
    t_end: float = 1.0


def _controller(s: TunerSettings):
    from ..fuzzy.flc import thesis_flc

    return thesis_flc(s.k_e, s.k_de, s.k_u, n_terms=s.n_terms, overlap=s.overlap,
                      implication=s.implication, defuzz=s.defuzz)


def simulate_setting(s: TunerSettings = TunerSettings()):
    """FLC and PID runs of one joint (home -> its Chapter 6 target): dict of results/metrics."""
    from .. import thesis
    from ..ijc import thesis_pid
    from ..metrics import step_metrics
    from ..motor import LYNX6_MOTORS
    from ..simulate import simulate

    motor = LYNX6_MOTORS[s.joint]
    target = np.deg2rad(thesis.DESIRED_DEG[s.joint])
    out = {}
    for name, ctl in (("FLC", _controller(s)), ("PID", thesis_pid((motor,)))):
        res = simulate(motor, ctl, np.array([target]), t_end=s.t_end, dt=1e-3)
        m = step_metrics(res.t, res.theta[:, 0], target, stable=res.stable, reason=res.reason)
        out[name] = (res, m)
    return out


def _surface(ctl, n):
    sysm = ctl.system
    (elo, ehi), (dlo, dhi) = ((v.lo, v.hi) for v in sysm.inputs)
    E, D = np.meshgrid(np.linspace(elo, ehi, n), np.linspace(dlo, dhi, n), indexing="ij")
    if ctl.fast:
        U = ctl.surface(E, D)
    else:
        U = np.stack([sysm.evaluate(E[i], D[i])[0] for i in range(n)])
    fires = sysm.fires(E, D)[..., 0]
    return E, D, U, fires


def tuner_figure(s: TunerSettings = TunerSettings(), fig=None):
    """The tuner's figure for setting ``s`` (draws into ``fig`` if given)."""
    import matplotlib.pyplot as plt

    from .. import thesis

    runs = simulate_setting(s)
    ctl = _controller(s)
    E, D, U, fires = _surface(ctl, 121 if ctl.fast else 61)
    if fig is None:
        fig = plt.figure(figsize=(11, 4.2))
    fig.clear()
    ax1 = fig.add_subplot(1, 2, 1)
    ax2 = fig.add_subplot(1, 2, 2)
    target = thesis.DESIRED_DEG[s.joint]
    lines = []
    for name, style in (("FLC", "-"), ("PID", "--")):
        res, m = runs[name]
        ax1.plot(res.t, np.degrees(res.theta[:, 0]), style, label=name)
        lines.append(f"{name}: t_r = {m.rise_time:.3f} s, OS = {m.overshoot_pct:.2f} %, "
                     f"SSE = {np.degrees(m.sse):.2g} deg")
    ax1.axhline(target, color="k", lw=0.6, ls=":")
    ax1.set(xlabel="t [s]", ylabel=f"theta_{s.joint + 1} [deg]",
            title=f"joint {s.joint + 1}: home -> {target:g} deg")
    ax1.legend(loc="lower right")
    ax1.text(0.02, 0.02, "\n".join(lines), transform=ax1.transAxes, fontsize=8,
             va="bottom", bbox=dict(fc="white", ec="0.8"))
    cs = ax2.contourf(E, D, U, levels=21, cmap="coolwarm")
    if (~fires).any():
        ax2.contourf(E, D, (~fires).astype(float), levels=[0.5, 1.5], colors="none",
                     hatches=["////"])
    fig.colorbar(cs, ax=ax2, label="U (fuzzy units); v_a = k_u U")
    ax2.set(xlabel="E = k_e e", ylabel="DE = k_de de/dt",
            title=f"control surface ({s.n_terms} terms, overlap {s.overlap:g}, "
                  f"{'Mamdani' if s.implication == 'min' else 'Larsen'}, {s.defuzz}); "
                  "hatched: no rule fires")
    ax2.title.set_fontsize(8)
    fig.tight_layout()
    return fig


def flc_tuner(settings: TunerSettings = TunerSettings()):
    """The live tuner widget (needs a kernel); returns the ipywidgets box."""
    import ipywidgets as w
    from IPython.display import display
    from matplotlib.figure import Figure

    from ..fuzzy.defuzz import METHODS

    st = asdict(settings)
    ctrls = {
        "k_e": w.FloatLogSlider(value=st["k_e"], base=10, min=0, max=2.5, description="k_e"),
        "k_de": w.FloatLogSlider(value=st["k_de"], base=10, min=-1, max=2, description="k_de"),
        "k_u": w.FloatLogSlider(value=st["k_u"], base=10, min=-2, max=0.5, description="k_u"),
        "n_terms": w.ToggleButtons(options=[5, 7], value=st["n_terms"], description="terms"),
        "overlap": w.FloatSlider(value=st["overlap"], min=0.6, max=1.6, step=0.05,
                                 description="overlap"),
        "implication": w.ToggleButtons(options=[("Mamdani", "min"), ("Larsen", "prod")],
                                       value=st["implication"], description="method"),
        "defuzz": w.Dropdown(options=sorted(METHODS), value=st["defuzz"], description="defuzz"),
        "joint": w.Dropdown(options=[(f"joint {j + 1}", j) for j in range(5)],
                            value=st["joint"], description="joint"),
    }
    out = w.Output()
    # a Figure outside pyplot: redrawn on every change, never shown twice by the backend
    fig = Figure(figsize=(11, 4.2))

    def redraw(*_):
        s = replace(settings, **{k: c.value for k, c in ctrls.items()})
        tuner_figure(s, fig)
        with out:
            out.clear_output(wait=True)
            display(fig)

    for c in ctrls.values():
        c.observe(redraw, names="value")
    redraw()
    box = w.VBox([w.HBox([w.VBox(list(ctrls.values())[:4]), w.VBox(list(ctrls.values())[4:])]),
                  out])
    box.figure, box.controls = fig, ctrls  # for scripting and tests
    return box
