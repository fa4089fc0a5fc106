"""Independent joint control of the Lynx6 (thesis §3.4 and Chapter 6).

**What this module holds**

* :func:`run_ijc` -- the Chapter 6 test move: every joint from the home pose
  to :data:`lynxlab.thesis.DESIRED_DEG` at once, one controller per joint
  (any controller of the course's protocol), optional load steps and
  feedforward, on the engine of :mod:`lynxlab.engine`.
* :func:`ijc_metrics` -- :class:`lynxlab.metrics.StepMetrics` per joint.
* :func:`course_pid_gains` -- the PID gains the course uses for each joint and
  how they were obtained (:class:`IJCGains`).
* :func:`course_pid` -- a :class:`lynxlab.pid.PID` with those gains.

Independent joint control treats each joint as its own SISO loop: the coupling
torques between links are ignored (they would enter as load torques), which is
what Figs. 3.12-3.16 and D.1 build in SIMULINK.

**Where the per-joint gains come from**

The thesis prints one PID design (Appendix B, for the Table 2.2 motor:
``Kp = 14, Ki = 1.4, Kd = 0.16``) and no gains for the individual joints of
Table 6.3.  The course therefore applies the *same procedure* (Appendix B's
root-locus design, 10 % overshoot, design point 1.5x further out on the
damping line, PI zero at 0.1) to every joint's motor model, so the gains are
computed, not picked.  For joints 1-4 (Table 2.2 model) this gives Appendix
B's design; for joint 5 (eq. 6.1) a different one.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from . import thesis
from .checks import controller_protocol, known_keywords, readonly, real_array, real_scalar
from .engine import RunResult, check_loads, simulate
from .engine.linear_pid import LinearPIDLoop
from .engine.loop import sample_count
from .feedforward import LoadFeedforward
from .motor import LYNX6_MOTORS, motor_sequence
from .pid import PID
from .tuning import root_locus_design

__all__ = ["IJCGains", "course_pid_gains", "course_pid", "run_ijc", "ijc_metrics",
           "load_deviation_deg", "LoadDeviation", "JOINT_NAMES"]

#: Joint names of Table 6.1 (the gripper is not a DH joint and is not controlled here).
JOINT_NAMES = tuple(name for name, _ in thesis.TABLE_6_1[:5])


@dataclass(frozen=True)
class IJCGains:
    """Per-joint PID gains and their provenance (made by :func:`course_pid_gains`).

    Parameters
    ----------
    Kp, Ki, Kd : numpy.ndarray, shape (n,)
        Gains of each joint's PID, V/rad, V/(rad*s), V*s/rad (read-only).
    designs : tuple of lynxlab.tuning.RootLocusDesign
        The per-joint Appendix B designs the gains come from.
    method : str
        A sentence for the book saying how the gains were obtained.
    """

    Kp: np.ndarray
    Ki: np.ndarray
    Kd: np.ndarray
    designs: tuple
    method: str

    def rows(self):
        """``(joint, Kp, Ki, Kd)`` rows for a table.

        Returns
        -------
        list of tuple
            One ``(joint name, Kp, Ki, Kd)`` per joint (names of Table 6.1).
        """
        return [(JOINT_NAMES[j] if j < len(JOINT_NAMES) else f"joint {j + 1}",
                 float(self.Kp[j]), float(self.Ki[j]), float(self.Kd[j]))
                for j in range(len(self.Kp))]


@functools.lru_cache(maxsize=64)
def _design_one(motor, overshoot_pct: float, speedup: float, pi_zero: float):
    # one design per distinct motor: a joint set repeats its motor (servo_motors: four)
    return root_locus_design(motor.tf(), overshoot_pct=overshoot_pct, speedup=speedup,
                             pi_zero=pi_zero)


@functools.lru_cache(maxsize=16)
def _design_cached(motors: tuple, overshoot_pct: float, speedup: float, pi_zero: float):

    return tuple(_design_one(m, overshoot_pct, speedup, pi_zero) for m in motors)


def course_pid_gains(motors=LYNX6_MOTORS, *, overshoot_pct: float | None = None,
                     speedup: float = 1.5, pi_zero: float | None = None) -> IJCGains:
    """The course's PID gains for each joint: Appendix B's root-locus design per motor.

    Parameters
    ----------
    motors : sequence of DCMotor
        One per joint (default :data:`lynxlab.motor.LYNX6_MOTORS`).
    overshoot_pct, speedup, pi_zero : float
        Appendix B's design choices: overshoot (%), design-point factor and PI zero
        (rad/s). Defaults: the thesis's 10 % and PI zero 0.1 from
        :data:`lynxlab.thesis.APPENDIX_B`; speed-up 1.5, inferred from Table B.1.

    Returns
    -------
    IJCGains
    """

    motors = tuple(motor_sequence(motors))
    overshoot_pct = (thesis.APPENDIX_B["spec_overshoot_pct"] if overshoot_pct is None
              else real_scalar("overshoot_pct", overshoot_pct))
    pi_zero = (-thesis.APPENDIX_B["pi_zero"] if pi_zero is None
               else real_scalar("pi_zero", pi_zero, positive=True))
    speedup = real_scalar("speedup", speedup, positive=True)
    designs = _design_cached(motors, overshoot_pct, speedup, pi_zero)
    # read-only copies: the designs are cached and shared between calls
    return IJCGains(
        readonly([d.Kp for d in designs]), readonly([d.Ki for d in designs]),
        readonly([d.Kd for d in designs]), designs,
        f"Appendix B root-locus design on each joint's motor TF ({overshoot_pct:g} % overshoot, "
        f"design point {speedup:g}x the uncompensated dominant pole, PI zero at -{pi_zero:g})",
    )


def course_pid(motors=LYNX6_MOTORS, **pid_kwargs):
    """A :class:`lynxlab.pid.PID` with :func:`course_pid_gains` (keyword args go to PID).

    Parameters
    ----------
    motors : sequence of DCMotor
        One per joint (default :data:`lynxlab.motor.LYNX6_MOTORS`).
    **pid_kwargs
        Passed to :class:`lynxlab.pid.PID` (``Tf``, ``u_limit``, ``antiwindup``, ``Tt``);
        an unknown name raises TypeError.

    Returns
    -------
    lynxlab.pid.PID
    """
    # before the five root-locus designs: a misspelt option fails at once
    known_keywords("course_pid", pid_kwargs, ("Tf", "u_limit", "antiwindup", "Tt"))
    g = course_pid_gains(motors)
    return PID(g.Kp, g.Ki, g.Kd, **pid_kwargs)


def run_ijc(controller, motors=LYNX6_MOTORS, target_deg=thesis.DESIRED_DEG, t_end: float = 3.0,
            dt: float = 1e-3, loads=(), feedforward=None, u_limit=None):
    """Home (:data:`lynxlab.thesis.HOME_DEG`) -> ``target_deg`` on all joints at once.

    ``u_limit=None`` by default: the thesis's SIMULINK model (Figs. 3.13-3.16)
    limits the *angle* inputs, not the motor voltage.  Returns the engine's
    :class:`lynxlab.engine.RunResult` (angles in rad).

    Parameters
    ----------
    controller : object
        Any controller of the engine's protocol (``reset(n)``, ``step(r, y, dt)``), sized
        for the motors.
    motors : sequence of DCMotor
        One per joint (default :data:`lynxlab.motor.LYNX6_MOTORS`).
    target_deg : array_like, shape (n,)
        Target joint angles, degrees (default :data:`lynxlab.thesis.DESIRED_DEG`).
    t_end : float
        Duration of the run, s.
    dt : float
        Sample time, s.
    loads : sequence of lynxlab.engine.LoadStep
        Load-torque steps on the joints.
    feedforward : object, optional
        A feedforward of the engine's protocol (``reset(n)``, ``step(d, dt)``).
    u_limit : float or array_like, optional
        Armature-voltage limit, V (default: none).

    Returns
    -------
    lynxlab.engine.RunResult

    Raises
    ------
    TypeError
        If ``controller`` lacks the protocol's methods.
    ValueError
        If ``target_deg`` does not have one angle per motor.
    """

    controller_protocol("controller", controller)
    motors = tuple(motor_sequence(motors, "motors"))
    target = real_array("target_deg", target_deg)
    if target.ndim != 1 or target.size != len(motors):
        raise ValueError(f"target_deg must have one angle per motor ({len(motors)}), "
                         f"got shape {target.shape}")
    home = np.deg2rad(np.asarray(thesis.HOME_DEG[: len(motors)], dtype=float))
    return simulate(list(motors), controller, np.deg2rad(target), t_end=t_end, dt=dt,
                    loads=loads, u_limit=u_limit, feedforward=feedforward,
                    theta0=home if np.any(home) else None)


def _linear_feedforward_run(controller, motors, loads, feedforward, *,
                            target_deg=thesis.DESIRED_DEG, t_end=3.0, dt=1e-3, u_limit=None):
    """:func:`run_ijc` of a plain PID with a :class:`~lynxlab.feedforward.LoadFeedforward`,
    in closed form; None when the loop is not that one (or not stable).

    Without a voltage limit, PID + motor + ``LoadFeedforward`` (gain 1, no derivative
    filter, designed from the plant's own motors) is the linear recurrence of
    :class:`lynxlab.engine.linear_pid.LinearPIDLoop` (``feedforward=True``): the same
    numbers as the engine's sample-by-sample run to rounding (tests/test_ijc.py), as the
    engine does itself for a PID without feedforward, with a few batched products per load
    segment instead of a controller and a feedforward call per sample (the 10 us sampling
    of the feedforward page is 200 000 of them). ``extra["u_ff"]`` is the feedforward's
    own arithmetic on the load samples, vectorised (bit for bit its ``step``), and the
    feedforward is left in its state after the last sample; the controller (a fresh one
    from ``make_controller``, never seen by the caller) is left reset.
    """
    if (type(controller) is not PID or type(feedforward) is not LoadFeedforward
            or controller.u_limit is not None or u_limit is not None
            or feedforward.gain != 1.0 or feedforward.Tf != 0.0):
        return None
    motors = tuple(motor_sequence(motors, "motors"))
    n = len(motors)
    ff_motors = feedforward.motors * n if len(feedforward.motors) == 1 else feedforward.motors
    target = real_array("target_deg", target_deg)
    if tuple(ff_motors) != motors or target.shape != (n,):
        return None  # another loop, or run_ijc raises the error
    dt = real_scalar("dt", dt, positive=True, unit="s")  # checked as the engine does,
    sample_count(t_end, dt)  # before the controller is sized
    controller.reset(n)
    feedforward.reset(n)
    loop = LinearPIDLoop(list(motors), controller._Kp, controller._Ki, controller._Kd,
                         Tf=controller.Tf, dt=dt, feedforward=True)
    if not loop.is_stable():
        return None
    home = np.deg2rad(np.asarray(thesis.HOME_DEG[:n], dtype=float))
    res = loop.simulate(np.deg2rad(target), t_end=t_end, loads=loads,
                        theta0=home if np.any(home) else None)
    if not res.completed:
        return None
    # LoadFeedforward.step with Tf = 0: f = (0 f + (d - d_prev)) / (0 + dt) = (d - d_prev)/dt
    D = res.d
    f = np.diff(D, axis=0, prepend=np.zeros((1, n))) / dt
    u_ff = feedforward._cR * D + feedforward._cL * f
    feedforward._d_prev, feedforward._f = D[-1].copy(), f[-1].copy()
    return RunResult(t=res.t, r=res.r, theta=res.theta, omega=res.omega, i_a=res.i_a,
                     u=res.u, e=res.e, extra={"u_ff": u_ff}, stable=res.stable,
                     reason=res.reason, d=D, dt=dt)


def ijc_metrics(result) -> list:
    """:func:`lynxlab.metrics.step_metrics` for each joint of a :func:`run_ijc` result.

    The same as ``list(result.metrics())`` (:meth:`lynxlab.engine.RunResult.metrics`). A
    run stopped before its second sample (e.g. a controller whose first voltage is not
    finite) gives NaN figures with the run's ``reason`` for every joint.

    Parameters
    ----------
    result : lynxlab.engine.RunResult
        A run of :func:`run_ijc` (each joint measured from its start to its final reference).

    Returns
    -------
    list of lynxlab.metrics.StepMetrics
        One per joint.

    Raises
    ------
    TypeError
        If ``result`` is not a RunResult.
    """
    if not isinstance(result, RunResult):
        raise TypeError(f"result must be a RunResult, got {type(result).__name__}")
    return list(result.metrics())


@dataclass(frozen=True, eq=False)
class LoadDeviation:
    """What a load schedule does to the five-joint move (:func:`load_deviation_deg`).

    Parameters
    ----------
    loaded, unloaded : RunResult
        The move with and without the loads.
    deg : ndarray (n,)
        ``max |theta_loaded - theta_unloaded|`` per joint from the first load time on, deg.
    """

    loaded: RunResult
    unloaded: RunResult
    deg: np.ndarray

    def __post_init__(self):
        deg = np.array(self.deg, dtype=float)
        deg.flags.writeable = False
        object.__setattr__(self, "deg", deg)

    def __iter__(self):
        """``loaded, unloaded, deg = deviation``."""
        return iter((self.loaded, self.unloaded, self.deg))


def load_deviation_deg(make_controller, loads, *, motors=LYNX6_MOTORS, feedforward=None,
                       unloaded=None, **kwargs):
    """Deviation caused by ``loads``: ``max |theta_loaded - theta_unloaded|`` per joint, degrees.

    ``make_controller()`` builds a fresh controller (called twice: with and
    without the loads, or once when ``unloaded`` is given); ``feedforward`` is
    used in the loaded run only (it sees no load in the other).  The deviation is
    measured from the first load time on, against the same move without loads, so
    the step's own transient and its slow tail are not counted.  Other keyword
    arguments go to :func:`run_ijc`.

    Parameters
    ----------
    make_controller : callable
        ``make_controller() -> controller``; called twice (a fresh controller per run).
    loads : sequence of lynxlab.engine.LoadStep
        At least one load step.
    motors : sequence of DCMotor
        One per joint.
    feedforward : object, optional
        A feedforward used in the loaded run only.
    unloaded : RunResult, optional
        The same move without loads, from an earlier call (its ``.unloaded``), so that
        comparing several feedforwards runs the unloaded move once. It must have the
        loaded run's time grid.
    **kwargs
        Passed to :func:`run_ijc` (``target_deg``, ``t_end``, ``dt``, ``u_limit``).

    Returns
    -------
    LoadDeviation
        The two runs and the deviation per joint, degrees, shape (n,); it unpacks as
        ``loaded, unloaded, deg = ...``.

    Raises
    ------
    TypeError
        If ``make_controller`` is not callable, or ``unloaded`` is not a RunResult.
    ValueError
        If ``loads`` is empty, a run diverges, or ``unloaded`` has another time grid.
    """

    if not callable(make_controller):
        raise TypeError(f"make_controller must be callable, got {make_controller!r}")
    loads = check_loads(loads)
    if not loads:
        raise ValueError("loads must hold at least one LoadStep")
    if unloaded is not None and not isinstance(unloaded, RunResult):
        raise TypeError(f"unloaded must be a RunResult (a LoadDeviation's .unloaded), "
                        f"got {type(unloaded).__name__}")
    controller = make_controller()
    loaded = _linear_feedforward_run(controller, motors, loads, feedforward, **kwargs)
    if loaded is None:
        loaded = run_ijc(controller, motors, loads=loads, feedforward=feedforward, **kwargs)
    base = run_ijc(make_controller(), motors, **kwargs) if unloaded is None else unloaded
    if base.t.shape != loaded.t.shape or not np.array_equal(base.t, loaded.t):
        raise ValueError("unloaded must be the same move on the loaded run's time grid "
                         f"({loaded.t.size} samples to {loaded.t[-1]:g} s), got "
                         f"{base.t.size} samples to {base.t[-1]:g} s")
    if not (loaded.completed and base.completed):
        raise ValueError(f"a run diverged: {loaded.reason or base.reason}")
    k = loaded.t >= min(ld.time for ld in loads)
    dev = np.rad2deg(np.max(np.abs(loaded.theta[k] - base.theta[k]), axis=0))
    return LoadDeviation(loaded, base, dev)
