"""Live tuner of the fuzzy supervisory PID on the fifth joint (Chapter 5, Figs. 6.17-6.18).

What this module holds:

* :func:`run` -- one motor-5 run (eq. 6.1, a step, then a load step) of the FSC
  with the knobs the tuner exposes: the gain ranges around the Ziegler-Nichols
  gains (one spread per gain), the slope of the S/B sigmoids, the input
  scaling factors (``e_max`` as a multiple of the step, the derivative time
  scale ``tau_de``) and the load step;
* :func:`figure` -- the response and the three gain trajectories (4 panels);
* :func:`static_figure` -- the figure of the default state (what the static
  book shows);
* :func:`tuner` -- the ipywidgets panel: sliders, and the same figure redrawn
  in place whenever a slider is released.
"""

from __future__ import annotations

import functools

import numpy as np

__all__ = ["DEFAULTS", "run", "figure", "static_figure", "tuner"]

#: Default knob positions (the book's default figure).
DEFAULTS = {
    "kp_spread": 0.5, "ki_spread": 0.5, "kd_spread": 0.5,
    "slope": 15.0, "e_scale": 1.0, "tau_de": 0.1,
    "load_torque": -0.5, "load_time": 1.0, "step_rad": 1.0, "t_end": 2.0,
}

_SLIDERS = {  # name -> (min, max, step, description)
    "kp_spread": (0.0, 1.0, 0.05, "Kp spread"),
    "ki_spread": (0.0, 1.0, 0.05, "Ki spread"),
    "kd_spread": (0.0, 1.0, 0.05, "Kd spread"),
    "slope": (4.0, 40.0, 1.0, "sigmoid slope"),
    "e_scale": (0.25, 4.0, 0.25, "e_max / step"),
    "tau_de": (0.01, 0.5, 0.01, "tau_de [s]"),
    "load_torque": (-1.0, 1.0, 0.05, "load [N m]"),
    "load_time": (0.2, 1.8, 0.1, "load at [s]"),
}


@functools.lru_cache(maxsize=8)
def _supervisor(slope: float):
    from lynxlab.supervisory import FuzzySupervisor

    return FuzzySupervisor(slope=slope)


def _params(overrides):
    unknown = set(overrides) - set(DEFAULTS)
    if unknown:
        raise TypeError(f"unknown tuner parameter(s) {sorted(unknown)}; known: {sorted(DEFAULTS)}")
    p = {**DEFAULTS, **overrides}
    for k, v in p.items():
        if not np.isfinite(float(v)):
            raise ValueError(f"{k} must be finite, got {v!r}")
    return p


def run(**overrides):
    """One FSC run on motor 5 with the tuner's knobs; returns ``(SimResult, ranges)``."""
    from lynxlab.motor import MOTOR5
    from lynxlab.simulate import LoadStep, simulate
    from lynxlab.supervisory import FuzzySupervisoryPID, gain_ranges_around
    from lynxlab.tuning import ziegler_nichols_ultimate

    p = _params(overrides)
    zn = ziegler_nichols_ultimate(MOTOR5.tf())
    ranges = gain_ranges_around(*zn.gains, spread={"Kp": p["kp_spread"], "Ki": p["ki_spread"],
                                                   "Kd": p["kd_spread"]})
    step = float(p["step_rad"])
    fsc = FuzzySupervisoryPID(ranges["Kp"], ranges["Ki"], ranges["Kd"],
                              supervisor=_supervisor(float(p["slope"])),
                              e_max=abs(step) * float(p["e_scale"]), tau_de=float(p["tau_de"]))
    loads = [LoadStep(float(p["load_time"]), float(p["load_torque"]))] if p["load_torque"] else []
    res = simulate(MOTOR5, fsc, [step], t_end=float(p["t_end"]), loads=loads)
    return res, ranges


def figure(res, ranges, fig=None):
    """Response (top) and the gains Kp, Ki, Kd against their ranges (Fig. 6.18)."""
    import matplotlib.pyplot as plt

    if fig is None:
        fig, _ = plt.subplots(4, 1, figsize=(7.5, 7.5), sharex=True)
    axes = fig.axes
    for ax in axes:
        ax.clear()
    axes[0].plot(res.t, np.degrees(res.r[:, 0]), "k--", lw=1, label="reference")
    axes[0].plot(res.t, np.degrees(res.theta[:, 0]), lw=1.5, label="FSC")
    axes[0].set_ylabel("theta5 [deg]")
    axes[0].legend(loc="lower right", fontsize=8)
    if not res.stable:
        axes[0].set_title(f"unstable: {res.reason}", color="C3", fontsize=9)
    for ax, name in zip(axes[1:], ("Kp", "Ki", "Kd"), strict=True):
        rg = ranges[name]
        ax.axhspan(float(rg.Kmin), float(rg.Kmax), color="0.9")
        ax.plot(res.t, res.extra[name][:, 0], lw=1.2)
        ax.set_ylabel(name)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    return fig


def static_figure(**overrides):
    """The tuner's figure at its default state (plus ``overrides``)."""
    res, ranges = run(**overrides)
    return figure(res, ranges)


def tuner(**overrides):
    """The live panel (ipywidgets): sliders on the left, the figure redrawn in place."""
    import ipywidgets as w
    from IPython.display import display
    from matplotlib.figure import Figure

    p = _params(overrides)
    sliders = {k: w.FloatSlider(value=float(p[k]), min=lo, max=hi, step=st, description=desc,
                                continuous_update=False, style={"description_width": "initial"})
               for k, (lo, hi, st, desc) in _SLIDERS.items()}
    out = w.Output()
    status = w.HTML()
    fig = Figure(figsize=(7.5, 7.5))
    fig.subplots(4, 1, sharex=True)

    def redraw(_change=None):
        vals = {k: s.value for k, s in sliders.items()}
        res, ranges = run(**{**p, **vals})
        figure(res, ranges, fig)
        out.clear_output(wait=True)
        with out:
            display(fig)
        status.value = "stable" if res.stable else f"<b>unstable</b>: {res.reason}"

    for s in sliders.values():
        s.observe(redraw, names="value")
    redraw()
    return w.HBox([w.VBox([*sliders.values(), status]), out])
