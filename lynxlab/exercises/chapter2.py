"""Exercises of Chapter 2 (kinematics and the DC motor): catalog entries and reference answers.

Every reference answer is computed by lynxlab from the thesis data (``lynxlab.thesis``,
``LYNX6``, ``THESIS_MOTOR``), never typed in.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from .. import thesis
from ..checks import readonly
from ..kinematics import LYNX6, pose_error
from ..motor import THESIS_MOTOR
from .checks import gear_factor, rubric, section, spec_message

__all__ = ["EXERCISES", "reach_out", "no_load_speed", "load_speed_loss", "tool_point",
           "reach_radius", "rod_length", "time_constants", "s1_coefficient"]

_DIR = "book/02_kinematics_and_modelling/"
Q_HOME = readonly(np.radians(thesis.HOME_DEG))
Q_GOAL = readonly(np.radians(thesis.DESIRED_DEG))


def _t_goal(q_deg=None) -> np.ndarray:
    return LYNX6.fk(Q_GOAL if q_deg is None else np.radians(np.asarray(q_deg, dtype=float)))


def tool_point(q1_deg: float = 0.0) -> np.ndarray:
    """The tool point of H_5^0 at home with the base turned by ``q1_deg`` (ex-2-1-1), in m.

    Parameters
    ----------
    q1_deg : float
        The base angle in degrees (the other joints at zero; default home).
    """
    return LYNX6.fk(np.radians([float(q1_deg), 0.0, 0.0, 0.0, 0.0]))[:3, 3]


def reach_out(q_deg=tuple(thesis.DESIRED_DEG)) -> float:
    """Distance of the tool point from the base axis at the joint angles ``q_deg`` (in
    degrees, as the page prints them), in m (ex-2-1-2; default the desired pose).

    Parameters
    ----------
    q_deg : array_like, shape (5,)
        Joint angles in degrees.
    """
    T = LYNX6.fk(np.radians(np.asarray(q_deg, dtype=float)))
    return float(np.hypot(*T[:2, 3]))


# --- 2.1 DH and forward kinematics -------------------------------------------------------
_s = section(_DIR + "01_dh_and_forward_kinematics.ipynb")
_S21 = (
    _s("ex-2-1-1", "The tool point at home, by hand", "computation", "value",
       tool_point, unit="m", rtol=1e-3, atol=1e-4),
    _s("ex-2-1-2", "How far the desired pose reaches out", "computation", "value",
       reach_out, unit="m", rtol=1e-3),
    _s("ex-2-1-3", "Eq. 2.7 from the four elementary motions", "derivation", "rubric",
       rubric("Writes Rot(z, θ), Trans(z, d), Trans(x, a), Rot(x, α) as 4×4 matrices.",
              "Multiplies them in this order (right-multiplication: each motion is about the "
              "frame the previous one produced).",
              "Finds the rotation block [cθ, -sθ cα, sθ sα; sθ, cθ cα, -cθ sα; 0, sα, cα] and "
              "the translation (a cθ, a sθ, d).",
              "Notes that α appears only in the second and third columns, d only in the "
              "z translation, and checks one entry against the page's numeric comparison.")),
)

# --- 2.2 inverse kinematics ----------------------------------------------------------------
_s = section(_DIR + "02_inverse_kinematics.ipynb")


def _accept_branch(answer, q_deg=None) -> tuple:
    q = np.asarray(answer, dtype=float)
    if q.shape != (5,):
        return False, f"expected five joint angles in rad, shape (5,), got shape {q.shape}"
    if not np.all(np.isfinite(q)):
        return False, "the answer contains NaN or inf"
    T = _t_goal(q_deg)
    dp, dr = (float(x) for x in pose_error(LYNX6.fk(q), T))
    inside = bool(LYNX6.within_limits(q))
    if not (dp < 1e-6 and dr < 1e-6):
        qr = np.radians(q)
        dpr, drr = (float(x) for x in pose_error(LYNX6.fk(qr), T))
        if dpr < 1e-6 and drr < 1e-6:
            return False, "degrees instead of radians? (in rad this reaches the pose)"
        return False, (f"does not reach the desired pose: position error {dp:.3g} m, "
                       f"orientation error {dr:.3g} rad")
    if not inside:
        return False, "reaches the pose but breaks a limit: " + "; ".join(
            LYNX6.limit_violations(q))
    return spec_message(True, f"position error {dp:.1e} m, all joints within their limits",
                        "reach the desired pose inside the joint limits")


def _theta234(q_deg=None) -> float:
    """theta_234 from [A1]^-1 H (the page's closed form) on the thesis's branch theta1 + pi,
    for the pose of the angles ``q_deg`` (default the desired pose)."""
    T = _t_goal(q_deg)
    M = np.linalg.inv(LYNX6.links[0].A(math.atan2(T[1, 3], T[0, 3]) + math.pi)) @ T
    return float(math.atan2(-M[0, 2], M[1, 2]))


def _allowed_branch(q_deg=None) -> np.ndarray:
    """The branch inside the limits nearest to the angles of the pose (default the thesis's)."""
    q0 = Q_GOAL if q_deg is None else np.radians(np.asarray(q_deg, dtype=float))
    B = LYNX6.ik_branches(_t_goal(q_deg))
    B = B[LYNX6.within_limits(B)]
    return B[np.argmin(np.abs(B - q0).max(axis=1))]


_S22 = (
    _s("ex-2-2-1", "Choose the branch that respects the joint limits", "design", "design",
       _allowed_branch, unit="rad", accept=_accept_branch),
    _s("ex-2-2-2", "The pitch angle θ234 from the closed form", "derivation", "value",
       _theta234,
       unit="rad", atol=1e-4, rtol=0.0, angle=True),
    _s("ex-2-2-3", "How many branches are allowed", "computation", "integer",
       lambda: int(np.sum(LYNX6.within_limits(LYNX6.ik_branches(_t_goal())))),
       fixed=("a count of branches takes only a few values (1-4): a neighbour's count is right "
              "for most poses, so a variant would not stop copying")),
    _s("ex-2-2-4", "Hobby servos and the thesis's pose", "interpretation", "rubric",
       rubric("Names the joint(s) whose ±90° range the thesis's angles leave (read from the "
              "UnreachableError message).",
              "Explains that the other branches of the same pose need angles outside ±90° too, "
              "so no branch is left.",
              "Proposes a remedy: a different target orientation, servos with a wider range, "
              "or re-zeroing the servo horns so the needed range is centred.")),
)

# --- 2.3 workspace and Jacobian ------------------------------------------------------------
_s = section(_DIR + "03_workspace_and_jacobian.ipynb")


def reach_radius(a2: float = LYNX6.a2, a3: float = LYNX6.a3) -> float:
    """Radius a2 + a3 + sqrt(a4^2 + d5^2) of the reach sphere, in m (ex-2-3-1).

    Parameters
    ----------
    a2, a3 : float
        The upper-arm and forearm lengths in m (default the DH table's).
    """
    return float(a2 + a3 + math.hypot(LYNX6.a4, LYNX6.d5))


def rod_length(a2: float = LYNX6.a2, a3: float = LYNX6.a3) -> float:
    """Sum of all ``|a_i| + |d_i|`` of the DH table with ``a2``, ``a3`` in place of the arm's, in
    m (ex-2-4-1).

    Parameters
    ----------
    a2, a3 : float
        The upper-arm and forearm lengths in m (default the DH table's).
    """
    total = float(sum(abs(lk.a) + abs(lk.d) for lk in LYNX6.links))
    return total - abs(LYNX6.a2) - abs(LYNX6.a3) + abs(a2) + abs(a3)


def _largest_joint_speed(q3_deg: float = 10.0) -> float:
    q3 = math.radians(q3_deg)
    q = np.array([0.0, -q3 / 2, q3, -q3 / 2, 0.0])
    twist = np.array([0.01, 0.0, 0.0, 0.0, 0.0, 0.0])
    qdot, *_ = np.linalg.lstsq(LYNX6.jacobian(q), twist, rcond=None)
    return float(np.abs(qdot).max())


_S23 = (
    _s("ex-2-3-1", "The radius of the reach sphere", "computation", "value",
       reach_radius, unit="m", rtol=1e-3),
    _s("ex-2-3-2", "Joint speed near the straight elbow", "computation", "value",
       _largest_joint_speed, unit="rad/s", rtol=1e-3),
    _s("ex-2-3-3", "Reading the manipulability formula", "derivation", "rubric",
       rubric("Starts from w = a2 a3 |sin θ3| sqrt(X² + sin²θ234) (the page's formula, checked "
              "against the numeric Jacobian).",
              "Finds the two singular families: sin θ3 = 0 (elbow straight or folded) and "
              "X = 0 with sin θ234 = 0 (wrist centre on the base axis, tool axis vertical).",
              "Says what is lost in each: a tool velocity direction along the arm (elbow), "
              "the ability to move sideways without turning the base (axis).",
              "Links the elbow case to the 1/sin θ3 growth of joint speeds in the plot.")),
)

# --- 2.4 the arm in 3D ---------------------------------------------------------------------
_s = section(_DIR + "04_arm_in_3d.ipynb")


def _first_violating_joint() -> int:
    q = np.radians([0.0, -60.0, 0.0, 0.0, 0.0])
    lo, hi = LYNX6.qlim
    return int(np.flatnonzero((q < lo) | (q > hi))[0]) + 1


_S24 = (
    _s("ex-2-4-1", "Total length of the rods", "computation", "value",
       rod_length, unit="m", rtol=1e-3),
    _s("ex-2-4-2", "Which joint is beyond its limit", "interpretation", "integer",
       _first_violating_joint,
       fixed=("a joint number 1-5: with a pose per student a neighbour's number would still be "
              "right about one time in five, so a variant would not stop copying")),
)

# --- 2.5 the DC motor ----------------------------------------------------------------------
_s = section(_DIR + "05_dc_motor.ipynb")
_m = THESIS_MOTOR
_D_LOAD = -0.05  # N m, the load step of the page


def _q0(Ra: float = _m.Ra, Kt: float = _m.Kt) -> float:
    """Q(0) = Ra Bm + Kt Kb (Kb = Kt in SI units, as in Table 2.2)."""
    return Ra * _m.Bm + Kt * Kt


def no_load_speed(Ra: float = _m.Ra, Kt: float = _m.Kt) -> float:
    """Final speed per volt with no load, Kt / Q(0), in rad/(V s) (ex-2-5-2).

    Parameters
    ----------
    Ra : float
        Armature resistance in ohm (default Table 2.2's).
    Kt : float
        Torque constant in N m/A, equal to Kb in V s/rad (default Table 2.2's).
    """
    return Kt / _q0(Ra, Kt)


def _motor(Ra: float, Kt: float):
    return replace(_m, Ra=float(Ra), Kt=float(Kt), Kb=float(Kt))


def s1_coefficient(Ra: float = _m.Ra, Kt: float = _m.Kt) -> float:
    """The s^1 coefficient (Ra Bm + Kt Kb)/(Jm La) of eq. 2.28's monic denominator, in 1/s^2,
    for ``Ra`` and ``Kt`` (``Kb = Kt``; the rest Table 2.2's) (ex-2-5-1).

    Parameters
    ----------
    Ra : float
        Armature resistance in ohm.
    Kt : float
        Torque constant in N m/A.
    """
    num, den = _motor(Ra, Kt).position_coeffs()
    return float(den[2] / den[0])


def time_constants(Ra: float = _m.Ra, Kt: float = _m.Kt) -> np.ndarray:
    """[electrical, mechanical] time constants ``1/|p3|``, ``1/|p2|`` in s, for ``Ra`` and ``Kt``
    (``Kb = Kt``; the rest Table 2.2's) (ex-2-5-3).

    Parameters
    ----------
    Ra : float
        Armature resistance in ohm.
    Kt : float
        Torque constant in N m/A.
    """
    p = _motor(Ra, Kt).poles()
    return np.array([1 / abs(p[2].real), 1 / abs(p[1].real)])


def load_speed_loss(d: float = _D_LOAD) -> float:
    """Speed lost to a constant load torque ``d``, ``Ra |d| / (gr Q(0))``, in rad/s (ex-2-5-4).

    Parameters
    ----------
    d : float
        The load torque in N m (default the page's -0.05 N m).
    """
    return _m.Ra * abs(d) / (_m.gr * _q0())


_S25 = (
    _s("ex-2-5-1", "The s¹ coefficient of eq. 2.28, derived", "derivation", "value",
       s1_coefficient, unit="1/s²", rtol=1e-4),
    _s("ex-2-5-2", "No-load speed per volt", "derivation", "value",
       no_load_speed, unit="rad/(V s)", rtol=1e-4),
    _s("ex-2-5-3", "Electrical and mechanical time constants", "computation", "value",
       time_constants, unit="s", rtol=1e-3),
    _s("ex-2-5-4", "Speed lost to a load torque", "derivation", "value",
       load_speed_loss, unit="rad/s", rtol=1e-3,
       factors=gear_factor(_m)),
)

EXERCISES = _S21 + _S22 + _S23 + _S24 + _S25
