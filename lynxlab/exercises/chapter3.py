"""Exercises of Chapter 3 (PID control): catalog entries and reference answers.

Reference answers are computed by lynxlab (the Appendix B gains of
:func:`lynxlab.ijc.course_pid_gains`, the tuning rules of :mod:`lynxlab.tuning`, the
simulation engine); the expensive ones are cached.
"""

from __future__ import annotations

import functools
from dataclasses import replace

from .. import thesis
from ..checks import frozen_mapping, real_array, real_scalar
from ..engine import LoadStep
from ..feedforward import LoadFeedforward
from ..ijc import course_pid_gains, ijc_metrics, load_deviation_deg, run_ijc
from ..motor import LYNX6_MOTORS, THESIS_MOTOR
from ..pid import PID, ParallelPID
from ..tuning import ziegler_nichols_reaction, ziegler_nichols_ultimate
from ..viz.pid_tuner import default_settings
from ..viz.pid_tuner import evaluate as evaluate_pid_tuner
from .checks import band_message, gear_factor, rubric, section
from .runs import pid_metrics

__all__ = ["EXERCISES", "PID_SPEC", "pid_step_metrics", "p_load_error", "compensator_gain",
           "ideal_times", "ultimate", "reaction_kp", "ijc_overshoot",
           "ff_reduction"]

_DIR = "book/03_pid_control/"
_m = THESIS_MOTOR
_D = -0.01  # N m, the load step of Figs. 3.7 and 6.8


@functools.cache
def _gains() -> tuple:
    g = course_pid_gains((_m,))
    return float(g.Kp[0]), float(g.Ki[0]), float(g.Kd[0])


# --- 3.1 structure and forms ---------------------------------------------------------------
_s = section(_DIR + "01_pid_structure_and_forms.ipynb")


def ideal_times(Kp: float | None = None, Ki: float | None = None,
                Kd: float | None = None) -> list:
    """[Ti, Td] in s of the ideal form of the parallel gains (ex-3-1-2; default the page's
    ``par``, the course's gains).

    Parameters
    ----------
    Kp, Ki, Kd : float, optional
        The parallel gains in V/rad, V/(rad s), V s/rad.
    """
    g = _gains()
    ide = ParallelPID(*(g[i] if v is None else v for i, v in enumerate((Kp, Ki, Kd)))).to_ideal()
    return [ide.Ti, ide.Td]


def p_load_error(d: float = _D) -> float:
    """Steady error of P control under a load step ``d``, ``Ra |d| / (gr Kt Kp)``, in rad, with
    the course's Kp (ex-3-1-1).

    Parameters
    ----------
    d : float
        The load torque in N m (default the page's -0.01 N m).
    """
    return _m.Ra * abs(d) / (_m.gr * _m.Kt * _gains()[0])


def compensator_gain(Ra: float = _m.Ra, Kt: float = _m.Kt) -> float:
    """Static gain of the ideal load compensator, Ra / (gr Kt), in V/(N m) (ex-3-3-1).

    Parameters
    ----------
    Ra : float
        Armature resistance in ohm (default Table 2.2's).
    Kt : float
        Torque constant in N m/A (default Table 2.2's).
    """
    return Ra / (_m.gr * Kt)


_S31 = (
    _s("ex-3-1-1", "The load error of P control", "derivation", "value",
       p_load_error, unit="rad", rtol=2e-3, factors=gear_factor(_m)),
    _s("ex-3-1-2", "From the parallel to the ideal form", "computation", "value",
       ideal_times, unit="s", rtol=1e-4),
    _s("ex-3-1-3", "Why the integral removes the load error", "interpretation", "rubric",
       rubric("States the steady state of the P loop: the motor must produce a torque that "
              "balances |d|, which needs a current, which needs a voltage Kp e: so e ≠ 0.",
              "Explains that with Ki the voltage can stay non-zero while e = 0 (the integral "
              "holds it), so the final error is zero.",
              "Notes the price: the integral is slow to build up (the long tail of Fig. 3.7) "
              "and adds overshoot to the reference step (PI in Fig. 3.6).")),
)

# --- 3.2 tuning methods --------------------------------------------------------------------
_s = section(_DIR + "02_tuning_methods.ipynb")


@functools.lru_cache(maxsize=256)
def ultimate(Ra: float = _m.Ra, Kt: float = _m.Kt):
    """The Ziegler-Nichols ultimate gain and period of the motor with ``Ra``, ``Kt``
    (``Kb = Kt``; the rest Table 2.2's) under P control (ex-3-2-1, ex-3-2-2).

    Parameters
    ----------
    Ra : float
        Armature resistance in ohm.
    Kt : float
        Torque constant in N m/A.
    """
    return ziegler_nichols_ultimate(replace(_m, Ra=float(Ra), Kt=float(Kt), Kb=float(Kt)).tf())


def reaction_kp(Ra: float = _m.Ra, Kt: float = _m.Kt) -> float:
    """Ziegler-Nichols Kp = 1.2/a from the reaction curve of the motor with ``Ra``, ``Kt``
    (``Kb = Kt``), in V/rad (ex-3-2-3).

    Parameters
    ----------
    Ra : float
        Armature resistance in ohm.
    Kt : float
        Torque constant in N m/A.
    """
    motor = replace(_m, Ra=float(Ra), Kt=float(Kt), Kb=float(Kt))
    return float(ziegler_nichols_reaction(motor.tf()).Kp)


_S32 = (
    _s("ex-3-2-1", "The ultimate gain by Routh-Hurwitz", "derivation", "value",
       lambda **kw: float(ultimate(**kw).Kcr), unit="V/rad", rtol=1e-3),
    _s("ex-3-2-2", "The ultimate period", "computation", "value",
       lambda **kw: float(ultimate(**kw).Pcr), unit="s", rtol=1e-3),
    _s("ex-3-2-3", "Ziegler-Nichols from the reaction curve", "computation", "value",
       reaction_kp, unit="V/rad", rtol=1e-2),
    _s("ex-3-2-4", "What the comparison table says", "interpretation", "rubric",
       rubric("Ranks the stable designs by overshoot and rise time, quoting the table.",
              "Explains why a rule made for a process with a lag and a dead time (reaction "
              "curve) fits an integrating plant badly: the position response is a ramp.",
              "Explains why gains from the speed loop (Cohen-Coon) cannot be used unchanged "
              "on the position loop (one more integrator: different units and phase).",
              "Says which design they would take for the arm, and why (a criterion, not a "
              "taste).")),
)

# --- 3.3 feedforward -----------------------------------------------------------------------
_s = section(_DIR + "03_feedforward.ipynb")


@functools.lru_cache(maxsize=64)
def ff_reduction(dt: float = 1e-3) -> float:
    """By what factor ``LoadFeedforward`` reduces the deviation caused by the page's -0.01 N m
    load step (without / with), with the loop sampled every ``dt`` s (ex-3-3-2; the
    page's 1 ms).

    Parameters
    ----------
    dt : float
        The sample time in s, > 0.
    """
    dt = real_scalar("dt", dt, positive=True)
    Kp, Ki, Kd = _gains()

    def make():
        return PID(Kp, Ki, Kd)

    kw = dict(motors=(_m,), target_deg=(120.0,), t_end=2.0, dt=dt)
    load = [LoadStep(1.0, _D)]
    _, _, d0 = load_deviation_deg(make, load, **kw)
    _, _, d1 = load_deviation_deg(make, load, feedforward=LoadFeedforward(_m), **kw)
    return float(d0[0] / d1[0])


_S33 = (
    _s("ex-3-3-1", "The static gain of the ideal compensator", "derivation", "value",
       compensator_gain, unit="V/(N m)", rtol=1e-4, factors=gear_factor(_m)),
    _s("ex-3-3-2", "How much the feedforward removes", "computation", "value",
       ff_reduction, unit="", rtol=2e-2),
    _s("ex-3-3-3", "Why a residual is left", "interpretation", "rubric",
       rubric("Notes that the compensator acts one sample after the load appears (the "
              "controller sees the load at the next sampling instant).",
              "Explains that during that sample the load accelerates the joint freely, so the "
              "deviation is about proportional to dt (the table: ten times smaller per decade).",
              "Adds that the derivative term La s of eq. 3.18 cannot be realised for a step "
              "load; only its static part Ra/(gr Kt) is.")),
)

# --- 3.4 independent joint control ---------------------------------------------------------
_s = section(_DIR + "04_independent_joint_control.ipynb")


def ijc_overshoot(kp_scale: float = 1.0) -> float:
    """The base joint's overshoot (%) in the independent-joint-control move with its Kp
    scaled by ``kp_scale`` (ex-3-4-1; 1: the page's run). The joints' loops do not interact,
    so joint 1 is run alone (home -> its Chapter 6 target, 3 s at 1 kHz, as ``run_ijc``).

    Parameters
    ----------
    kp_scale : float
        Factor on joint 1's course Kp, > 0.
    """
    f = real_scalar("kp_scale", kp_scale, positive=True)
    if f == 1.0:
        return float(pid_metrics()[0].overshoot_pct)
    return _ijc_overshoot_scaled(f)


@functools.lru_cache(maxsize=256)
def _ijc_overshoot_scaled(f: float) -> float:
    motor = LYNX6_MOTORS[0]
    g = course_pid_gains((motor,))
    ctl = PID(f * float(g.Kp[0]), float(g.Ki[0]), float(g.Kd[0]))
    run = run_ijc(ctl, motors=(motor,), target_deg=(thesis.DESIRED_DEG[0],))
    return float(ijc_metrics(run)[0].overshoot_pct)


_S34 = (
    _s("ex-3-4-1", "Overshoot of the base joint", "computation", "value",
       ijc_overshoot, unit="%", rtol=1e-2),
    _s("ex-3-4-2", "Why four joints look alike", "interpretation", "rubric",
       rubric("Notes that joints 1-4 use the same Table 2.2 motor model and the same "
              "root-locus design, so their loops are identical transfer functions.",
              "Explains that a linear loop's overshoot and rise time do not depend on the step "
              "size, only the voltage does: different targets give the same percentages.",
              "Says what the model leaves out (gravity, coupling between joints, voltage "
              "limits) that would make the joints differ on the real arm.",
              "Explains joint 5's different figures by its different motor (eq. 6.1).")),
)

# --- 3.5 live PID tuner --------------------------------------------------------------------
_s = section(_DIR + "05_live_pid_tuner.ipynb")

#: The page's design specification of ex-3-5-1, overshoot in [0, 5] % and rise time in
#: [0, 0.04] s (a student's copy gets a band of its own, :mod:`lynxlab.exercises.variants`).
PID_SPEC = frozen_mapping({"overshoot_pct": (0.0, 5.0), "rise_time": (0.0, 0.04)})


def pid_step_metrics(gains) -> object:
    """The tuner's step metrics (target 120°, no voltage limit) for ``gains`` = (Kp, Ki, Kd),
    or None for an unstable loop.

    Parameters
    ----------
    gains : array_like, shape (3,)
        In V/rad, V/(rad s), V s/rad.
    """
    g = real_array("gains", gains)
    r = evaluate_pid_tuner(replace(default_settings(), Kp=g[0], Ki=g[1], Kd=g[2]))
    return r.metrics if r.stable else None


def _accept_pid(answer, overshoot_pct=PID_SPEC["overshoot_pct"],
                rise_time=PID_SPEC["rise_time"], design=None) -> tuple:
    g = real_array("answer", answer)
    if g.shape != (3,):
        return False, f"expected (Kp, Ki, Kd), shape (3,), got shape {g.shape}"
    if g.min() < 0:
        return False, "the gains must be >= 0"
    m = pid_step_metrics(g)
    if m is None:
        return False, "this loop is unstable"
    return band_message(m, {"overshoot_pct": overshoot_pct, "rise_time": rise_time})


def _pid_design(overshoot_pct=None, rise_time=None, design=None):
    """More derivative action until the page's spec is met (the search a student would do);
    a student's band comes with the design it was drawn around (``design``)."""
    if design is not None:
        return list(design)
    Kp, Ki, Kd = _gains()
    for factor in (1.25, 1.5, 2.0, 2.5, 3.0):
        design = [Kp, Ki, factor * Kd]
        if _accept_pid(design)[0]:
            return design
    raise RuntimeError("no design found for ex-3-5-1")  # pragma: no cover


_S35 = (
    _s("ex-3-5-1", "Meet an overshoot and rise-time band", "design", "design", _pid_design,
       unit="(V/rad, V/(rad s), V s/rad)", accept=_accept_pid),
    _s("ex-3-5-2", "What a voltage limit does to the design", "interpretation", "rubric",
       rubric("Observes that with a 12 V limit the first part of the step saturates, so the "
              "rise time is set by the limit, not by Kp.",
              "Explains integrator wind-up: the error integrates while the voltage is capped, "
              "so the overshoot grows.",
              "Notes that the linear figures (poles, overshoot) no longer predict the response "
              "and that the stability verdict of the linear loop still holds near the target.")),
)

EXERCISES = _S31 + _S32 + _S33 + _S34 + _S35
