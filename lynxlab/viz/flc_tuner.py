"""The live FLC tuner of Chapter 4 (§4.5), on the common :mod:`lynxlab.viz.tuner` base.

**What this module holds**

* :class:`FLCSettings` -- the scaling factors ``k_e``, ``k_de``, ``k_u``, the number of
  terms (5 or 7), their overlap, Mamdani/Larsen, the defuzzifier and the joint; frozen
  and validated;
* :func:`evaluate` -- one run without any display (:class:`FLCResult`): the joint's step
  (home -> its Chapter 6 target) under the FLC and under the course PID, step figures of
  both, and the control surface ``U(E, DE)`` with its no-fire cells;
* :class:`FLCTuner` -- the figure (response beside the surface) and the live panel;
  ``FLCTuner().show()`` in a notebook.

What does not depend on a moved slider is cached: the PID run (per joint and run
length), the fuzzy system and its surface (per terms, overlap, method, defuzzifier).
Moving ``k_e``, ``k_de`` or ``k_u`` costs one FLC run and a redraw of the response
curves; the surface is redrawn only when its own knobs change, and a new joint redraws the
response axes alone (the surface's axes, colour bar and surface stay cached).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from .. import thesis
from ..checks import field_choice, field_int, field_range, field_samples, store_real_fields
from ..engine import simulate
from ..fuzzy.flc import FuzzyController, thesis_flc_system
from ..ijc import course_pid
from ..metrics import step_metrics
from ..motor import LYNX6_MOTORS
from .tuner import MAX_SAMPLES, Control, Tuner, keep_limits

__all__ = ["FLCSettings", "FLCResult", "Surface", "evaluate", "FLCTuner"]

#: the defuzzifiers of Appendix C (lynxlab.fuzzy.defuzz.METHODS)
DEFUZZ = ("centroid", "bisector", "mom", "som", "lom")


@dataclass(frozen=True)
class FLCSettings:
    """One setting of the FLC tuner (defaults: the course's thesis FLC).

    Parameters
    ----------
    k_e : float
        Error scaling factor, 1/rad (> 0).
    k_de : float
        Error-rate scaling factor, s/rad (> 0).
    k_u : float
        Output scaling factor, V (> 0).
    n_terms : int
        Terms per variable, 5 or 7.
    overlap : float
        Half-width of each triangle in units of the peak spacing, in [0.3, 3].
    implication : str
        ``"min"`` (Mamdani) or ``"prod"`` (Larsen).
    defuzz : str
        One of :data:`DEFUZZ`.
    joint : int
        Joint of the Lynx6, 0-based (0..4).
    t_end, dt : float
        Run length and sample time, s (at most ``tuner.MAX_SAMPLES`` samples).
    """

    k_e: float = 180.0 / np.pi
    k_de: float = 0.1 * 180.0 / np.pi
    k_u: float = 0.25
    n_terms: int = 7
    overlap: float = 1.0
    implication: str = "min"
    defuzz: str = "centroid"
    joint: int = 0
    t_end: float = 1.0
    dt: float = 1e-3

    def __post_init__(self):
        store_real_fields(self, ("k_e", "k_de", "k_u", "overlap", "t_end", "dt"))
        for name in ("k_e", "k_de", "k_u"):
            field_range(self, name, 0.0, lo_open=True)
        field_range(self, "overlap", 0.3, 3.0)
        field_choice(self, "n_terms", (5, 7))
        object.__setattr__(self, "n_terms", int(self.n_terms))
        field_choice(self, "implication", ("min", "prod"))
        field_choice(self, "defuzz", DEFUZZ)
        field_int(self, "joint", 0, 4)
        field_samples(self, max_samples=MAX_SAMPLES)


@dataclass(frozen=True)
class Surface:
    """The FLC's control surface on a grid of its input universes.

    Parameters
    ----------
    E, DE : ndarray
        Grid of the scaled inputs (``k_e e``, ``k_de de/dt``), fuzzy units.
    U : ndarray
        Crisp output, fuzzy units (``v_a = k_u U``).
    fires : ndarray of bool
        Where at least one rule fires.
    """

    E: np.ndarray
    DE: np.ndarray
    U: np.ndarray
    fires: np.ndarray


@dataclass(frozen=True)
class FLCResult:
    """One FLC tuner run (see :func:`evaluate`).

    Parameters
    ----------
    t : ndarray
        Sample times of the FLC run, s.
    theta_deg : ndarray
        Joint angle under the FLC, deg.
    t_pid, pid_theta_deg : ndarray
        The same under the course PID.
    target_deg : float
        The step target, deg.
    metrics, pid_metrics : lynxlab.metrics.StepMetrics
        Step figures of both runs.
    stable : bool
        The FLC run is stable by the package's rule (:mod:`lynxlab.engine.stability`:
        bounded and settling; a sustained oscillation is not stable).
    reason : str
        Why not, if not.
    surface : Surface
        The control surface for the setting's terms, overlap, method and defuzzifier.
    """

    t: np.ndarray
    theta_deg: np.ndarray
    t_pid: np.ndarray
    pid_theta_deg: np.ndarray
    target_deg: float
    metrics: object
    pid_metrics: object
    stable: bool
    reason: str
    surface: Surface


@functools.lru_cache(maxsize=32)
def _system(n_terms: int, overlap: float, implication: str, defuzz: str):

    return thesis_flc_system(n_terms=n_terms, overlap=overlap, implication=implication,
                             defuzz=defuzz)


def _controller(s: FLCSettings):

    return FuzzyController(_system(s.n_terms, s.overlap, s.implication, s.defuzz),
                           k_e=s.k_e, k_de=s.k_de, k_u=s.k_u)


class _Untraced:
    """A controller's ``reset`` and ``step`` without its ``telemetry``: the tuner shows the
    joint angle only, and the engine records a controller's telemetry at every sample
    (~3 us of the ~40 us an FLC sample costs); the run itself is the same, sample for
    sample (tests/test_flc_tuner.py).

    Parameters
    ----------
    controller : object
        Any controller of the engine's protocol.
    """

    def __init__(self, controller):
        self.reset, self.step = controller.reset, controller.step


def _frozen(*arrays):
    for a in arrays:
        a.flags.writeable = False
    return arrays


@functools.lru_cache(maxsize=16)
def _pid_run(joint: int, t_end: float, dt: float):

    motor = LYNX6_MOTORS[joint]
    target = np.deg2rad(thesis.DESIRED_DEG[joint])
    res = simulate(motor, course_pid((motor,)), np.array([target]), t_end=t_end, dt=dt)
    m = step_metrics(res.t, res.theta[:, 0], target, stable=res.stable, reason=res.reason)
    return (*_frozen(res.t.copy(), np.degrees(res.theta[:, 0])), m)


@functools.lru_cache(maxsize=16)
def _surface(n_terms: int, overlap: float, implication: str, defuzz: str) -> Surface:

    ctl = FuzzyController(_system(n_terms, overlap, implication, defuzz))
    sysm = ctl.system
    # enough for the picture; the cost is per grid point: the closed-form centroid (a
    # triangular partition) costs ~0.2 us a point, the exact interval path (any other
    # overlap, or another defuzzifier) ~5-15 us
    closed = ctl.fast and defuzz == "centroid" and ctl._engine._ruspini[0] is not None
    n = 61 if closed else 41
    (elo, ehi), (dlo, dhi) = ((v.lo, v.hi) for v in sysm.inputs)
    E, D = np.meshgrid(np.linspace(elo, ehi, n), np.linspace(dlo, dhi, n), indexing="ij")
    if ctl.fast:  # the crisp output and "some rule fired" of the same pass
        U, fires = (np.asarray(a) for a in ctl.fuzzy_output(E, D))
        U, fires = U.astype(float), fires.astype(bool)
    else:
        U = np.stack([sysm.evaluate(E[i], D[i])[0] for i in range(n)])
        fires = np.asarray(sysm.fires(E, D)[..., 0], dtype=bool)
    return Surface(*_frozen(E, D, U, fires))


def evaluate(settings: FLCSettings = FLCSettings()) -> FLCResult:
    """FLC and PID runs of one joint (home -> its Chapter 6 target), and the surface.

    Parameters
    ----------
    settings : FLCSettings
        What to run.
    """

    if not isinstance(settings, FLCSettings):
        raise TypeError(f"settings must be an FLCSettings, got {type(settings).__name__}")
    s = settings
    motor = LYNX6_MOTORS[s.joint]
    target_deg = float(thesis.DESIRED_DEG[s.joint])
    target = np.deg2rad(target_deg)
    res = simulate(motor, _Untraced(_controller(s)), np.array([target]), t_end=s.t_end,
                   dt=s.dt)
    m = step_metrics(res.t, res.theta[:, 0], target, stable=res.stable, reason=res.reason)
    t_pid, th_pid, m_pid = _pid_run(s.joint, s.t_end, s.dt)
    t, th = _frozen(res.t, np.degrees(res.theta[:, 0]))
    return FLCResult(t, th, t_pid, th_pid, target_deg, m, m_pid, bool(res.stable),
                     res.reason, _surface(s.n_terms, s.overlap, s.implication, s.defuzz))


def _metrics_line(name, m) -> str:
    return (f"{name}: rise time {m.rise_time:.3f} s, overshoot {m.overshoot_pct:.2f} %, "
            f"SSE {np.degrees(m.sse):.2g} deg")


class FLCTuner(Tuner):
    """The FLC tuner: a joint's step under the FLC and the PID, beside the control surface.

    Parameters
    ----------
    settings : FLCSettings, optional
        Initial settings (default: the thesis FLC on joint 1).
    **changes
        Fields to change on top of ``settings``.
    """

    settings_type = FLCSettings
    figsize = (11.0, 4.2)
    controls_per_column = 4
    live_note = ("sliders for k<sub>e</sub>, k<sub>de</sub>, k<sub>u</sub> and the term overlap, "
                 "and buttons for the number of terms, Mamdani or Larsen, the defuzzifier and "
                 "the joint, redraw the response and the surface as you move them")
    controls = (
        Control("k_e", "k_e (1/rad)", kind="log", lo=0.0, hi=2.5, step=0.01),
        Control("k_de", "k_de (s/rad)", kind="log", lo=-1.0, hi=2.0, step=0.01),
        Control("k_u", "k_u (V)", kind="log", lo=-2.0, hi=0.5, step=0.01),
        Control("overlap", "overlap", lo=0.6, hi=1.6, step=0.05),
        Control("n_terms", "terms", kind="toggle", options=(("5", 5), ("7", 7))),
        Control("implication", "method", kind="toggle",
                options=(("Mamdani", "min"), ("Larsen", "prod"))),
        Control("defuzz", "defuzzifier", kind="dropdown",
                options=tuple((d, d) for d in DEFUZZ)),  # all exact and fast (FastMamdani)
        Control("joint", "joint", kind="dropdown",
                options=tuple((f"joint {j + 1}", j) for j in range(5))),
    )

    #: the run (the module-level :func:`evaluate`)
    evaluate = staticmethod(evaluate)

    def status(self, result: FLCResult) -> str:
        """Step figures of the FLC and the PID runs.

        Parameters
        ----------
        result : FLCResult
            The current result.
        """
        bad = "" if result.stable else f" <b style='color:#c0392b'>not stable: {result.reason}</b>"
        return (f"<div style='font-size:90%'>{_metrics_line('FLC', result.metrics)}{bad}<br>"
                f"{_metrics_line('PID', result.pid_metrics)}</div>")

    def _build(self, fig):
        ax1, ax2 = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.0, 1.0]})
        self.ax1, self.ax2 = ax1, ax2
        (self.l_flc,) = ax1.plot([], [], "-", color="C0", lw=1.5, label="FLC")
        (self.l_pid,) = ax1.plot([], [], "--", color="C1", lw=1.2, label="PID")
        (self.l_ref,) = ax1.plot([], [], ":", color="k", lw=0.8, label="target")
        ax1.set_xlabel("time (s)")
        ax1.legend(handles=[self.l_flc, self.l_pid, self.l_ref], loc="center right", fontsize=8)
        ax1.grid(True, alpha=0.3)
        self.t_metrics = ax1.text(0.02, 0.02, "", transform=ax1.transAxes, fontsize=8,
                                  va="bottom", bbox=dict(fc="white", ec="0.8"))
        self.t_bad = ax1.text(0.5, 0.6, "", transform=ax1.transAxes, fontsize=18,
                              ha="center", color="C3", weight="bold")
        ax2.set_xlabel(r"$E = k_e\,e$ (fuzzy units)")
        ax2.set_ylabel(r"$DE = k_{de}\,\dot e$ (fuzzy units)")
        fig.subplots_adjust(left=0.07, right=0.87, bottom=0.13, top=0.9, wspace=0.3)
        pos = ax2.get_position()
        self.cax = fig.add_axes((pos.x1 + 0.01, pos.y0, 0.012, pos.height))
        # one colour scale for every setting (the output universe): the colour bar is drawn
        # once, and the surface is a layer over the cached axes (Tuner.render), so a new
        # surface (terms, overlap, method, defuzzifier) redraws no tick or label
        from matplotlib.cm import ScalarMappable
        from matplotlib.colors import Normalize

        ulo, uhi = thesis.FLC_UNIVERSES["u"]
        self._levels = np.linspace(ulo, uhi, 22)
        self._norm = Normalize(ulo, uhi)
        fig.colorbar(ScalarMappable(self._norm, "coolwarm"), cax=self.cax,
                     label=r"$U$ (fuzzy units); $v_a = k_u U$ (V)")
        ax2.set_xlim(*thesis.FLC_UNIVERSES["e"])
        ax2.set_ylim(*thesis.FLC_UNIVERSES["de"])
        self._surface_artists: list = []
        self._surface_key = None
        self._animated = [self.l_flc, self.l_pid, self.l_ref, self.t_bad]
        self._static_only = [self.t_metrics]
        # the chrome key (limits, run length, joint) is the response axes' alone: a new
        # joint redraws them, not the surface's axes and colour bar (Tuner.render)
        self._chrome_axes = (ax1,)

    def _draw_surface(self, s: FLCSettings, sf: Surface):
        for a in self._surface_artists:
            a.remove()
        # the colour bar's limits, as numbers: a contour set sharing the colour bar's norm
        # object would have the colour bar rebuild its artists on every new surface
        cs = self.ax2.contourf(sf.E, sf.DE, sf.U, levels=self._levels, cmap="coolwarm",
                               vmin=self._norm.vmin, vmax=self._norm.vmax, extend="both")
        arts = [cs]
        if (~sf.fires).any():
            arts.append(self.ax2.contourf(sf.E, sf.DE, (~sf.fires).astype(float),
                                          levels=[0.5, 1.5], colors="none", hatches=["////"]))
        method = "Mamdani" if s.implication == "min" else "Larsen"
        self.ax2.set_title(f"control surface: {s.n_terms} terms, overlap {s.overlap:g}, "
                           f"{method}, {s.defuzz}; hatched: no rule fires", fontsize=8)
        for a in arts:
            a.set_animated(True)  # drawn as the layer over the cached axes (Tuner.render)
        self.ax2.title.set_animated(True)
        self._surface_artists = arts
        self._layer = [*arts, self.ax2.title]
        self._layer_key = (s.n_terms, s.overlap, s.implication, s.defuzz)

    def _draw(self, s: FLCSettings, res: FLCResult):
        self.l_flc.set_data(res.t, res.theta_deg)
        self.l_pid.set_data(res.t_pid, res.pid_theta_deg)
        self.l_ref.set_data([0.0, s.t_end], [res.target_deg, res.target_deg])
        self.t_metrics.set_text(f"{_metrics_line('FLC', res.metrics)}\n"
                                f"{_metrics_line('PID', res.pid_metrics)}")
        self.t_bad.set_text("" if res.stable else "not stable")
        ys = [res.target_deg, 0.0]
        for y in (res.theta_deg, res.pid_theta_deg):
            if y.size:
                ys += [float(np.min(y)), float(np.max(y))]
        ylim = keep_limits(None if self._key is None else self._key[0], min(ys), max(ys))
        skey = (s.n_terms, s.overlap, s.implication, s.defuzz)
        key = (ylim, s.t_end, s.joint, skey)
        self._chrome_key = key[:3]  # the surface is a layer: it alone redraws no axis
        if key != self._key:
            if skey != self._surface_key:
                self._draw_surface(s, res.surface)
                self._surface_key = skey
            self.ax1.set_ylim(*ylim)
            self.ax1.set_xlim(0.0, s.t_end)
            self.ax1.set_ylabel(f"joint {s.joint + 1} angle (deg)")
            # y given: the axes has no top ticks, so the automatic title position is 1.0, and
            # placing it costs every redraw the tight boxes of the top axis (~1/6 of a draw)
            self.ax1.set_title(f"joint {s.joint + 1}: home -> {res.target_deg:g} deg", fontsize=9,
                               y=1.0)
        return key
