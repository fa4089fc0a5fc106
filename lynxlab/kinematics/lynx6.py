"""The Lynx6 arm of thesis Table 6.2 and its closed-form inverse kinematics.

Holds :class:`Lynx6` (a :class:`~lynxlab.kinematics.dh.DHRobot` with the
structure of Table 6.2), the ready-made instance :data:`LYNX6` (metres,
radians, with our joint limits), :class:`UnreachableError`, and the helpers
that turn a 4x4 pose into joint angles (Appendix A, Eqs. A.16-A.28).

Joint limits. The thesis prints none. We use ranges that admit the home pose
and the desired pose {120, 66, 100, 45, 15} deg of Chapter 6 and keep the
geometry sensible (see :data:`LYNX6_LIMITS_DEG`). They are ours, not the
thesis's. A hobby servo travels at most about 180 deg, so a base servo centred at
home could not turn to the thesis's 120 deg (the IK notebook shows which poses a
+/-90 deg arm can still take).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import thesis
from ..checks import as_real, real_scalar
from ..errors import UnreachableError
from .dh import DHLink, DHRobot
from .lynx6_ik import LIMIT_SLACK, branch_candidates, check_poses, solve_poses, tool_poses, wrap
from .numeric_ik import IKResult
from .transforms import check_transform, pose_error

__all__ = ["Lynx6", "LYNX6", "LYNX6_LIMITS_DEG", "LIMIT_SLACK", "UnreachableError",
           "check_transform", "pose_error"]

#: Our joint limits, degrees, (qmin, qmax) per joint, with the reason for each.
LYNX6_LIMITS_DEG = (
    (-180.0, 180.0),  # q1 base: a full turn (the thesis's pose needs 120 deg)
    (-30.0, 210.0),  # q2 shoulder: the elbow stays above the base plate (12 sin 30 = 6 < 8 cm)
    (-150.0, 150.0),  # q3 elbow: the forearm cannot fold onto the upper arm
    (-150.0, 150.0),  # q4 wrist: the hand cannot fold onto the forearm
    (-180.0, 180.0),  # q5 wrist rotation: a full turn
)

_JOINT_NAMES = ("q1 (base)", "q2 (shoulder)", "q3 (elbow)", "q4 (wrist)", "q5 (wrist rotation)")
# the twist pattern the closed form relies on (Table 6.2): 90, 0, 0, -90, 0 degrees
_ALPHAS = (math.pi / 2, 0.0, 0.0, -math.pi / 2, 0.0)


def _check_tol(tol) -> float:
    """The IK acceptance tolerance, checked: > 0 and at most 0.1 (metres and radians)."""
    tol = real_scalar("tol", tol, positive=True)
    if tol > 0.1:
        raise ValueError(f"tol must be at most 0.1 (metres and radians), got {tol!r}")
    return tol


def _table_links():

    links = []
    for row, (lo, hi) in zip(thesis.TABLE_6_2, LYNX6_LIMITS_DEG, strict=True):
        links.append(
            DHLink(
                a=row["a_cm"] / 100.0,
                alpha=math.radians(row["alpha_deg"]),
                d=row["d_cm"] / 100.0,
                qmin=math.radians(lo),
                qmax=math.radians(hi),
            )
        )
    return tuple(links)


@dataclass(frozen=True, repr=False)
class Lynx6(DHRobot):
    """The 5-DOF Lynx6 arm (thesis Table 6.2), standard DH, SI units.

    Any DH table with the twist pattern ``90, 0, 0, -90, 0`` deg, ``a1 = a5 = 0``
    and ``d2 = d3 = d4 = 0`` works (other lengths are allowed); the default is
    Table 6.2 in metres with :data:`LYNX6_LIMITS_DEG`.

    Parameters
    ----------
    links : tuple of DHLink
        Five DH rows with the layout above (default Table 6.2 in m and rad, with
        :data:`LYNX6_LIMITS_DEG`).
    name : str
        A label for plots and messages.
    joint_names : tuple of str
        One name per joint, used in messages.

    Raises
    ------
    ValueError
        If the rows do not have the twist pattern or the zero lengths the closed form needs.

    Examples
    --------
    Table 6.2's arm at home stretches its links along ``x``: the tool point is at
    ``a2 + a3 + a4 = 30`` cm out and ``d1 + d5 = 14`` cm up. At the Chapter 6 test pose
    {120, 66, 100, 45, 15} deg:

    >>> import numpy as np
    >>> from lynxlab import thesis
    >>> print(np.round(100 * LYNX6.fk(np.zeros(5))[:3, 3], 2) + 0.0)
    [30.  0. 14.]
    >>> T = LYNX6.fk(np.deg2rad(thesis.DESIRED_DEG))
    >>> print(np.round(100 * T[:3, 3], 2))
    [ 4.41 -7.63 13.63]

    and the closed-form IK gives that pose back first (nearest to ``q_ref``):

    >>> sol = LYNX6.ik(T, q_ref=np.deg2rad(thesis.DESIRED_DEG))
    >>> print(np.round(np.rad2deg(sol.q), 3), len(sol.solutions))
    [120.  66. 100.  45.  15.] 3
    """

    links: tuple = field(default_factory=_table_links)
    name: str = "Lynx6"
    joint_names: tuple = _JOINT_NAMES

    def __post_init__(self):
        if len(tuple(self.links)) != 5:
            raise ValueError(f"Lynx6 needs 5 DH rows, got {len(tuple(self.links))}")
        super().__post_init__()
        L = self.links
        for i, (lk, al) in enumerate(zip(L, _ALPHAS, strict=True)):
            if abs(lk.alpha - al) > 1e-12:
                raise ValueError(
                    f"Lynx6 link {i + 1}: alpha must be {math.degrees(al):g} deg for the "
                    f"closed-form IK, got {math.degrees(lk.alpha):g} deg"
                )
        if L[0].a != 0 or L[4].a != 0 or any(L[i].d != 0 for i in (1, 2, 3)):
            raise ValueError("Lynx6 needs a1 = a5 = 0 and d2 = d3 = d4 = 0 (Table 6.2 layout)")
        if L[1].a <= 0 or L[2].a <= 0:
            raise ValueError("Lynx6 needs positive a2 and a3")

    # -- the lengths by their thesis names -----------------------------------------------
    @property
    def d1(self) -> float:
        return self.links[0].d

    @property
    def a2(self) -> float:
        return self.links[1].a

    @property
    def a3(self) -> float:
        return self.links[2].a

    @property
    def a4(self) -> float:
        return self.links[3].a

    @property
    def d5(self) -> float:
        return self.links[4].d

    # -- inverse kinematics ---------------------------------------------------------------
    def _onto_limit(self, theta, j, value, geom):
        """Candidate ``theta`` with joint ``j`` set to ``value`` and the others re-solved.

        Near a stretched elbow the pose fixes ``(theta2, theta3, theta4)`` only to about
        ``sqrt(eps)`` (a one-parameter family reproduces it to second order), so a joint
        that the algebra puts a hair beyond its limit is moved onto it and the other two
        plane joints are re-solved so that the forearm still points at the wrist point
        and ``theta_234`` is kept: the pose then changes by second-order terms only.
        """
        t1, t2, t3, t4, t5 = theta
        wx, wy, phi = geom
        a2, a3 = self.a2, self.a3
        if j == 1:
            t2n = value
            t23 = math.atan2(wy - a2 * math.sin(t2n), wx - a2 * math.cos(t2n))
            t3n = t3 + math.remainder(t23 - t2n - t3, 2 * math.pi)
            t4n = t4 + math.remainder(phi - t2n - t3n - t4, 2 * math.pi)
        elif j == 2:
            t3n = value
            t2n = t2 + math.remainder(
                math.atan2(wy, wx) - math.atan2(a3 * math.sin(t3n), a2 + a3 * math.cos(t3n))
                - t2, 2 * math.pi)
            t4n = t4 + math.remainder(phi - t2n - t3n - t4, 2 * math.pi)
        elif j == 3:
            t4n = value
            t23 = t2 + t3 + math.remainder(phi - t4n - t2 - t3, 2 * math.pi)
            t2n = t2 + math.remainder(
                math.atan2(wy - a3 * math.sin(t23), wx - a3 * math.cos(t23)) - t2, 2 * math.pi)
            t3n = t23 - t2n
        else:
            return theta
        return (t1, t2n, t3n, t4n, t5)

    def ik_branches(self, T, *, tol: float = 1e-9) -> np.ndarray:
        """The geometric branches of the closed form, before joint limits are applied.

        Rows are ``(theta1, ..., theta5)`` wrapped to ``(-pi, pi]``: two base angles
        ``pi`` apart, each with two elbow signs (up to 4 rows; fewer when the elbow is
        stretched). Raises
        :class:`UnreachableError` for poses out of reach or not achievable by a 5-DOF
        arm. :meth:`ik` is this plus the limits and the FK check.

        Parameters
        ----------
        T : array_like, shape (4, 4)
            Desired tool pose ``H_5^0`` in the base frame (m).
        tol : float
            Acceptance tolerance, metres and radians (> 0, at most 0.1).

        Returns
        -------
        numpy.ndarray, shape (k, 5)
            ``k <= 4`` candidate joint vectors, rad.

        Raises
        ------
        UnreachableError
            With ``reason`` ``"orientation"`` or ``"reach"``.
        ValueError
            If ``T`` is not a rigid transform or ``tol`` is out of range.
        """
        T = check_transform(T)

        tol = _check_tol(tol)
        theta, _, _, problem = branch_candidates(self, T[None], tol)
        if not len(theta):
            raise problem(0)
        offsets = np.array([lk.offset for lk in self.links])
        return wrap(theta - offsets)

    def ik(self, T, *, tol: float = 1e-9, q_ref=None) -> IKResult:
        """Every joint solution within the limits whose FK reproduces ``T``.

        Closed form after Appendix A (Eqs. A.16-A.28): ``theta1`` from the vertical
        plane that holds the tool point and the approach axis (two branches, 180 deg
        apart), ``theta5`` and ``theta234`` from ``[A_1]^-1 H`` (A.17), ``theta3`` by
        the law of cosines (elbow up/down), ``theta2`` and ``theta4`` from the rest.
        Each candidate is mapped into the joint limits (every ``2 pi`` copy inside the
        limits is kept when a joint's range exceeds one turn; for a range of exactly one
        turn, like ``[-pi, pi]``, the two ends count as one angle) and kept only if its
        FK reproduces ``T`` within ``tol`` (metres and radians). A joint that the algebra
        puts beyond a limit by less than :data:`LIMIT_SLACK` (the closed form's precision
        near a stretched elbow is about 1e-8 rad) is moved onto the limit and the other
        plane joints re-solved; the FK check then decides, so a pose on a limit is never
        refused for round-off.

        Parameters
        ----------
        T : array_like (4, 4)
            Desired tool pose ``H_5^0`` in the base frame (m).
        tol : float
            Acceptance tolerance, metres and radians.
        q_ref : array_like (5,), optional
            If given, solutions are sorted by wrapped distance to it (nearest first).

        Returns
        -------
        IKResult
            ``solutions`` holds the ``k >= 1`` solutions (k, 5), rad, ``q`` the first of
            them (the nearest to ``q_ref`` when it is given). At most 4 (base front/back x
            elbow up/down) plus ``2 pi`` copies where the limits span more than a turn.
            When the tool point lies on the base axis with a vertical approach axis,
            ``theta1`` and ``theta5`` are not separately defined (only their sum or
            difference); the solutions then take ``theta1 = 0`` or ``pi``.

        Raises
        ------
        UnreachableError
            With ``reason`` ``"orientation"``, ``"reach"``, ``"limits"`` or ``"tolerance"``.
        ValueError
            If ``T`` is not a rigid 4x4 transform, ``tol`` is out of range or ``q_ref``
            is not one joint vector.
        """
        T = check_transform(T)

        res = solve_poses(self, T[None], _check_tol(tol), self._check_q_ref(q_ref))[0]
        if isinstance(res, UnreachableError):
            raise res
        return res

    def ik_many(self, Ts, *, tol: float = 1e-9, q_ref=None, errors: str = "raise") -> list:
        """:meth:`ik` of a stack of poses at once: the same answers, bit for bit, in order.

        One vectorised pass over all poses (the branches, the joint limits and the FK
        check), so a grid of poses costs a fraction of one :meth:`ik` call per pose;
        ``ik_many(Ts)[i]`` equals ``ik(Ts[i])`` exactly (same solutions, same order,
        same errors).

        Parameters
        ----------
        Ts : array_like, shape (N, 4, 4)
            Desired tool poses ``H_5^0`` in the base frame (m).
        tol : float
            Acceptance tolerance, metres and radians.
        q_ref : array_like, shape (5,) or (N, 5), optional
            One reference for all poses or one per pose: solutions are sorted by wrapped
            distance to it (nearest first).
        errors : {"raise", "return"}
            ``"raise"``: the first unreachable pose raises its :class:`UnreachableError`;
            ``"return"``: the error takes that pose's place in the list.

        Returns
        -------
        list of IKResult (or UnreachableError with ``errors="return"``)
            One per pose, in order.

        Raises
        ------
        UnreachableError
            With ``errors="raise"``, for the first pose without a solution.
        TypeError
            If ``Ts`` or ``q_ref`` is not numeric.
        ValueError
            If a pose is not a rigid transform (the message names ``Ts[i]``), or ``tol``,
            ``q_ref`` or ``errors`` is not allowed.
        """
        if errors not in ("raise", "return"):
            raise ValueError(f"errors must be 'raise' or 'return', got {errors!r}")
        Ts = check_poses(Ts)
        out = solve_poses(self, Ts, _check_tol(tol), self._check_q_ref(q_ref, len(Ts)))
        if errors == "raise":
            for res in out:
                if isinstance(res, UnreachableError):
                    raise res
        return out

    def _check_q_ref(self, q_ref, n=None):
        """``q_ref`` checked: None, shape (5,), or (n, 5) when ``n`` poses are solved."""
        if q_ref is None:
            return None
        qr = self.check_q(q_ref)
        if qr.shape != (self.n,) and (n is None or qr.shape != (n, self.n)):
            many = "" if n is None else f" or ({n}, {self.n}), one per pose"
            raise ValueError(f"q_ref must have shape ({self.n},){many}, got shape {qr.shape}")
        return qr

    def tool_pose(self, p, pitch: float, roll: float) -> np.ndarray:
        """The pose with tool point ``p``, wrist angle ``pitch`` and roll ``roll``.

        ``theta1 = atan2(p_y, p_x)`` (0 if ``p`` is on the base axis), ``theta234 =
        pitch`` and ``theta5 = roll``: ``H = A_1 [Rz(pitch) Rx(-90 deg) Rz(roll), p_1]``
        as in the right-hand side of Eq. (A.17). ``pitch = 0`` points the approach axis
        ``z5`` straight up (as at home); ``pitch = pi/2`` points it horizontally back
        toward the base axis, ``-pi/2`` away from it.

        Parameters
        ----------
        p : array_like, shape (3,)
            Tool point in the base frame, m.
        pitch : float
            Wrist angle ``theta234``, rad.
        roll : float
            Wrist rotation ``theta5``, rad.

        Returns
        -------
        numpy.ndarray, shape (4, 4)

        Raises
        ------
        TypeError
            If ``p`` is not numeric.
        ValueError
            If ``p`` is not a finite 3-vector.
        """
        try:
            p = np.asarray(p, dtype=float)
        except (TypeError, ValueError):
            raise TypeError("p must be a numeric 3-vector in metres") from None
        if p.shape != (3,):
            raise ValueError(f"p must be a 3-vector (x, y, z) in metres, got shape {p.shape}")

        if not np.all(np.isfinite(p)):
            raise ValueError(f"p must be finite, got {p!r}")
        pitch = real_scalar("pitch", pitch, unit="rad")
        roll = real_scalar("roll", roll, unit="rad")
        return tool_poses(self, p[None], np.array([pitch]), np.array([roll]))[0]

    def tool_poses(self, P, pitch, roll) -> np.ndarray:
        """:meth:`tool_pose` of many points at once: the same poses, bit for bit.

        Parameters
        ----------
        P : array_like, shape (N, 3)
            Tool points in the base frame, m.
        pitch : float or array_like, shape (N,)
            Wrist angle(s) ``theta234``, rad.
        roll : float or array_like, shape (N,)
            Wrist rotation(s) ``theta5``, rad.

        Returns
        -------
        numpy.ndarray, shape (N, 4, 4)

        Raises
        ------
        TypeError
            If an argument is not numeric.
        ValueError
            If ``P`` is not an (N, 3) array, ``pitch`` or ``roll`` neither a number nor
            one per point, or a value is not finite.
        """
        P = as_real("P", P, "a numeric (N, 3) array of tool points in metres")
        if P.ndim != 2 or P.shape[1] != 3:
            raise ValueError(f"P must be an (N, 3) array of tool points (x, y, z) in metres, "
                             f"got shape {P.shape}")
        if not np.all(np.isfinite(P)):
            raise ValueError("P must be finite (it holds NaN or inf)")
        angles = []
        for name, v in (("pitch", pitch), ("roll", roll)):
            v = as_real(name, v, "a number or one number per point, in rad")
            if v.shape not in ((), (len(P),)):
                raise ValueError(f"{name} must be a number or one per point, shape "
                                 f"({len(P)},), got shape {v.shape}")
            if not np.all(np.isfinite(v)):
                raise ValueError(f"{name} must be finite (it holds NaN or inf)")
            angles.append(np.broadcast_to(v, (len(P),)))
        return tool_poses(self, P, *angles)

    def ik_position(self, p, pitch: float, roll: float = 0.0, **kw) -> IKResult:
        """IK from a tool point, a wrist pitch and a roll: ``ik(tool_pose(p, pitch, roll))``.

        A 5-DOF arm cannot take an arbitrary orientation; position + pitch + roll is the
        orientation it can always be asked for. See :meth:`tool_pose` for the angles.

        Parameters
        ----------
        p : array_like, shape (3,)
            Tool point in the base frame, m.
        pitch : float
            Wrist angle ``theta234``, rad.
        roll : float
            Wrist rotation ``theta5``, rad.
        **kw
            Passed to :meth:`ik` (``tol``, ``q_ref``); an unknown name raises TypeError.

        Returns
        -------
        numpy.ndarray, shape (k, 5)
            The solutions, rad (as :meth:`ik`).
        """
        return self.ik(self.tool_pose(p, pitch, roll), **kw)

    def ik_position_many(self, P, pitch, roll=0.0, **kw) -> list:
        """:meth:`ik_position` of many points at once: ``ik_many(tool_poses(P, pitch, roll))``.

        Parameters
        ----------
        P : array_like, shape (N, 3)
            Tool points in the base frame, m.
        pitch : float or array_like, shape (N,)
            Wrist angle(s) ``theta234``, rad.
        roll : float or array_like, shape (N,)
            Wrist rotation(s) ``theta5``, rad.
        **kw
            Passed to :meth:`ik_many` (``tol``, ``q_ref``, ``errors``); an unknown name
            raises TypeError.

        Returns
        -------
        list
            As :meth:`ik_many`.
        """
        return self.ik_many(self.tool_poses(P, pitch, roll), **kw)

    def __repr__(self) -> str:
        return f"Lynx6(a2={self.a2}, a3={self.a3}, a4={self.a4}, d1={self.d1}, d5={self.d5})"


#: The Lynx6 of Table 6.2 in metres and radians, with :data:`LYNX6_LIMITS_DEG`.
LYNX6 = Lynx6()
