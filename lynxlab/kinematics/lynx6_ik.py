"""The Lynx6's closed-form inverse kinematics, vectorised over a stack of poses.

The algebra of Appendix A (Eqs. A.16-A.28) and the joint-limit handling of
:meth:`lynxlab.kinematics.Lynx6.ik`, written once for ``N`` poses at a time:
:func:`tool_poses` (the poses :meth:`~lynxlab.kinematics.Lynx6.tool_pose` builds),
:func:`branch_candidates` (the geometric branches) and :func:`solve_poses` (the
solutions inside the limits, or the reason there are none). ``Lynx6.ik`` of one pose
is :func:`solve_poses` of a stack of one, so a batch gives exactly (bit for bit) what
one call per pose gives, in the same order; only the Python overhead per pose goes.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import UnreachableError
from .dh import dh_transform
from .euler import rot_x, rot_z
from .numeric_ik import IKResult
from .transforms import check_transform, pose_error

__all__ = ["LIMIT_SLACK", "tool_poses", "check_poses", "branch_candidates", "solve_poses"]

_TWO_PI = 2.0 * math.pi

#: Joint-limit slack of :meth:`Lynx6.ik`, rad: a solution this close to a limit (the
#: closed form's precision near a stretched elbow is about 1e-8 rad) is moved onto the
#: limit, the other plane joints re-solved, and kept if its FK still reproduces ``T``.
LIMIT_SLACK = 1e-6


def wrap(x):
    """Angles mapped to (-pi, pi].

    Parameters
    ----------
    x : float or array_like
        Angles, radians.
    """
    return -((-np.asarray(x) + math.pi) % _TWO_PI - math.pi)


def tool_poses(robot, P, pitch, roll) -> np.ndarray:
    """Poses with tool points ``P``, wrist angles ``pitch`` and rolls ``roll`` (checked).

    The batch form of :meth:`~lynxlab.kinematics.Lynx6.tool_pose`:
    ``H = A_1 [Rz(pitch) Rx(-90 deg) Rz(roll), p_1]`` (right-hand side of Eq. A.17).

    Parameters
    ----------
    robot : Lynx6
        The arm (its ``d1``).
    P : numpy.ndarray, shape (N, 3)
        Finite tool points, m.
    pitch, roll : numpy.ndarray, shape (N,)
        Finite wrist angles ``theta234`` and rolls ``theta5``, rad.

    Returns
    -------
    numpy.ndarray, shape (N, 4, 4)
    """
    px, py = P[:, 0], P[:, 1]
    t1 = np.where(np.hypot(px, py) > 0, np.arctan2(py, px), 0.0)
    A1 = dh_transform(t1, robot.d1, 0.0, math.pi / 2)
    H1 = np.zeros((len(P), 4, 4))
    H1[:, 3, 3] = 1.0
    H1[:, :3, :3] = rot_z(pitch) @ rot_x(-math.pi / 2) @ rot_z(roll)
    p1 = np.concatenate([P, np.ones((len(P), 1))], axis=1)[:, :, None]
    H1[:, :3, 3] = np.linalg.solve(A1, p1)[:, :3, 0]
    H1[:, 2, 3] = 0.0  # exactly in the arm plane (rounding only)
    return A1 @ H1


def check_poses(Ts, name: str = "Ts") -> np.ndarray:
    """``Ts`` as a float ``(N, 4, 4)`` stack of rigid transforms, or the error of the first bad one.

    The tests are those of :func:`~lynxlab.kinematics.transforms.check_transform`, run on
    the whole stack; a pose that fails is checked again alone, so the message is the one
    ``check_transform`` gives, naming ``Ts[i]``.

    Parameters
    ----------
    Ts : array_like, shape (N, 4, 4)
        Homogeneous transforms (positions in m).
    name : str
        Argument name used in the messages.

    Returns
    -------
    numpy.ndarray, shape (N, 4, 4)

    Raises
    ------
    TypeError
        If ``Ts`` is not numeric.
    ValueError
        If it is not a stack of rigid 4x4 transforms.
    """
    try:
        Ts = np.asarray(Ts, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a numeric (N, 4, 4) stack of transforms") from None
    if Ts.ndim != 3 or Ts.shape[1:] != (4, 4):
        raise ValueError(f"{name} must be a stack of 4x4 homogeneous transforms, shape "
                         f"(N, 4, 4), got shape {Ts.shape}")
    tol = 1e-6
    good = np.all(np.isfinite(Ts), axis=(1, 2))
    R = np.where(good[:, None, None], Ts[:, :3, :3], np.eye(3))
    good &= np.abs(Ts[:, 3] - [0.0, 0.0, 0.0, 1.0]).max(axis=1, initial=0.0) <= tol
    good &= np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max(axis=(1, 2), initial=0.0) <= tol
    good &= np.linalg.det(R) >= 0
    for i in np.flatnonzero(~good):
        check_transform(Ts[i], name=f"{name}[{i}]")
    return Ts


def _arm_plane_azimuths(Ts):
    """Base angle theta1 of each pose's arm plane (the other branch is theta1 + pi).

    The plane must hold the horizontal part of the tool point and of the approach axis.
    The tool point decides whenever it is off the base axis by more than about a
    micrometre (so an unreachable orientation is reported as such, against the plane
    through the tool point); on the axis the approach axis decides, and where neither
    defines it (tool on the base axis, pointing straight up or down) theta1 = 0.
    """
    p_h = Ts[:, :2, 3]
    a_h = Ts[:, :2, 2]
    eps = 1e-6  # metres: below this the approach axis takes over
    S = (p_h[:, :, None] * p_h[:, None, :]) / eps**2 + a_h[:, :, None] * a_h[:, None, :]
    w, V = np.linalg.eigh(S)
    return np.where(w[:, -1] < 1e-24, 0.0, np.arctan2(V[:, 1, -1], V[:, 0, -1]))


def branch_candidates(robot, Ts, tol: float):
    """All (theta1..theta5) candidates of Eqs. (A.16)-(A.28) for each pose of ``Ts``.

    Parameters
    ----------
    robot : Lynx6
        The arm.
    Ts : numpy.ndarray, shape (N, 4, 4)
        Checked poses.
    tol : float
        Acceptance tolerance, metres and radians.

    Returns
    -------
    theta : numpy.ndarray, shape (M, 5)
        The candidates (DH angles, offsets included), pose by pose: front base angle
        first, then the mirrored one; elbow sign + before - (one row when stretched).
    owner : numpy.ndarray of int, shape (M,)
        The pose of each candidate (non-decreasing).
    geom : numpy.ndarray, shape (M, 3)
        The candidate's arm-plane wrist point and ``theta_234``: ``(wx, wy, phi)``.
    problem : callable
        ``problem(i)``: the :class:`~lynxlab.errors.UnreachableError` of pose ``i`` (one
        with no candidate): the front branch's reason.
    """
    a2, a3, a4, d5 = robot.a2, robot.a3, robot.a4, robot.d5
    base = _arm_plane_azimuths(Ts)
    t1 = np.stack([base, base + math.pi], axis=1)  # (N, 2)
    A1 = dh_transform(t1, robot.d1, 0.0, math.pi / 2)
    M = np.linalg.solve(A1, Ts[:, None])  # [A_1]^-1 H_5 = A_2 A_3 A_4 A_5  (A.16)-(A.17)
    off_rot = np.arcsin(np.minimum(1.0, np.abs(M[..., 2, 2])))  # (A.20): must be 0
    off_pos = np.abs(M[..., 2, 3])  # (A.21): must be 0
    t5 = np.arctan2(-M[..., 2, 0], -M[..., 2, 1])  # (A.18)-(A.19), (A.23)
    phi = np.arctan2(-M[..., 0, 2], M[..., 1, 2])  # theta_234 from the third column of (A.17)
    wx = M[..., 0, 3] - a4 * np.cos(phi) + d5 * np.sin(phi)
    wy = M[..., 1, 3] - a4 * np.sin(phi) - d5 * np.cos(phi)
    # distance shoulder -> wrist point o_3, and its square: math.hypot and Python's
    # r ** 2 (libm pow), whose roundings numpy's hypot and r * r do not always share
    r = [math.hypot(x, y) for x, y in zip(wx.ravel().tolist(), wy.ravel().tolist(), strict=True)]
    r2 = np.array([v**2 for v in r]).reshape(wx.shape)
    r = np.array(r).reshape(wx.shape)
    outer, inner = a2 + a3, abs(a2 - a3)
    plane_ok = (off_rot <= tol) & (off_pos <= tol)
    reach_ok = plane_ok & (r <= outer + tol) & (r >= inner - tol)
    # (A.27)-(A.28): planar two-link arm, cos(theta3) by the law of cosines
    s3 = np.sqrt(np.maximum(0.0, (outer**2 - r2) * (r2 - inner**2)) / (2 * a2 * a3) ** 2)
    c3 = np.minimum(1.0, np.maximum(-1.0, (r2 - a2**2 - a3**2) / (2 * a2 * a3)))
    t3 = np.arctan2(np.stack([s3, -s3], axis=-1), c3[..., None])  # (N, 2, 2): elbow + / -
    t2 = np.arctan2(wy, wx)[..., None] - np.arctan2(a3 * np.sin(t3), a2 + a3 * np.cos(t3))
    t4 = phi[..., None] - t2 - t3  # (A.26): theta_4 = theta_234 - theta_2 - theta_3
    keep = reach_ok[..., None] & np.stack([np.ones_like(s3, bool), s3 != 0.0], axis=-1)
    full = np.broadcast_shapes(t3.shape)
    cols = [np.broadcast_to(t1[..., None], full), t2, t3, t4, np.broadcast_to(t5[..., None], full)]
    theta = np.stack([c[keep] for c in cols], axis=-1)
    owner = np.nonzero(keep)[0]
    geom = np.stack([np.broadcast_to(g[..., None], full)[keep] for g in (wx, wy, phi)], axis=-1)

    def problem(i):
        if not plane_ok[i, 0]:
            rot, pos = float(off_rot[i, 0]), float(off_pos[i, 0])
            extra = f" (and the tool point by {pos:.3g} m)" if pos > tol else ""
            return UnreachableError(
                "orientation not achievable by a 5-DOF arm: the tool's approach axis "
                "z5 must lie in the vertical plane through the base axis and the tool "
                f"point; it leaves that plane by {rot:.3g} rad "
                f"({math.degrees(rot):.3g} deg){extra}",
                "orientation",
                rot if rot > tol else pos,
            )
        ri = float(r[i, 0])
        by = ri - outer if ri > outer else inner - ri
        where = "too far from" if ri > outer else "too close to"
        return UnreachableError(
            f"target out of reach by {by:.4g} m: with this tool orientation the "
            f"wrist point o3 is {ri:.4g} m from the shoulder, {where} the "
            f"[{inner:.4g}, {outer:.4g}] m the upper arm and forearm can span",
            "reach",
            by,
        )

    return theta, owner, geom, problem


def _joint_copies(q, lo, hi, slack):
    """Per candidate and joint: the first ``2 pi`` multiple ``k`` inside the limits, and how many.

    Every copy ``q + 2 pi k`` inside ``[lo - slack, hi + slack]`` counts; for a range of
    one turn (like ``[-pi, pi]``) two copies are its two ends, the same physical angle,
    and only the one nearest the wrapped value is kept.
    """
    k0 = np.ceil((lo - slack - q) / _TWO_PI)
    count = np.maximum(np.floor((hi + slack - q) / _TWO_PI) - k0 + 1, 0)
    one_turn = (hi - lo <= _TWO_PI + 2 * slack) & (count > 1)
    if one_turn.any():
        # two copies: keep the nearer one (the first on a tie, as a stable sort would)
        nearer_second = (np.abs(q + _TWO_PI * (k0 + 1) - q) < np.abs(q + _TWO_PI * k0 - q))
        k0 = np.where(one_turn & nearer_second, k0 + 1, k0)
        count = np.where(one_turn, 1, count)
    return k0.astype(np.int64), count.astype(np.int64)


def _expand(q, k0, count):
    """Every combination of the joints' ``2 pi`` copies (last joint fastest), per candidate."""
    per = np.prod(count, axis=1)
    src = np.repeat(np.arange(len(q)), per)
    r = np.arange(len(src)) - np.repeat(np.cumsum(per) - per, per)
    qq = np.empty((len(src), q.shape[1]))
    for j in range(q.shape[1] - 1, -1, -1):
        c = count[src, j]
        qq[:, j] = q[src, j] + _TWO_PI * (k0[src, j] + r % c)
        r = r // c
    return qq, src, per


def _outside_excess(q, lo, hi):
    """How far each joint is outside its range at its best ``2 pi`` copy, per candidate."""
    ex = [np.maximum(np.maximum(lo - (q + k), (q + k) - hi), 0.0)
          for k in (-_TWO_PI, 0.0, _TWO_PI)]
    return np.minimum(np.minimum(ex[0], ex[1]), ex[2])


def solve_poses(robot, Ts, tol: float, q_ref=None) -> list:
    """The closed-form IK of every pose of ``Ts``: an IK result or an error each.

    What :meth:`lynxlab.kinematics.Lynx6.ik` documents, for a stack of checked poses.

    Parameters
    ----------
    robot : Lynx6
        The arm.
    Ts : numpy.ndarray, shape (N, 4, 4)
        Checked poses.
    tol : float
        Checked acceptance tolerance, metres and radians.
    q_ref : numpy.ndarray, shape (5,) or (N, 5), optional
        Checked reference(s): solutions sorted by wrapped distance to it.

    Returns
    -------
    list of IKResult or lynxlab.errors.UnreachableError
        One per pose, in order.
    """
    theta, owner, geom, problem = branch_candidates(robot, Ts, tol)
    offsets = np.array([lk.offset for lk in robot.links])
    lo, hi = robot.qlim
    # a joint this close to a limit counts as on it (the solver's own precision near a
    # stretched elbow is ~1e-8 rad); the FK check below still decides
    slack = max(tol, LIMIT_SLACK)
    q = wrap(theta - offsets)
    k0, count = _joint_copies(q, lo, hi, slack)
    qq, src, per = _expand(q, k0, count)
    excess = np.maximum(np.maximum(lo - qq, qq - hi), 0.0)
    for i in np.flatnonzero((excess[:, 1:4] > 0).any(axis=1)):
        # onto the limit, re-solving the other plane joints (the joint furthest out
        # first); clipping alone would move the pose by first-order terms
        j = 1 + int(np.argmax(excess[i, 1:4]))
        th = robot._onto_limit(tuple(qq[i] + offsets), j,
                               float(np.clip(qq[i, j], lo[j], hi[j])) + offsets[j], geom[src[i]])
        qq[i] = np.array(th) - offsets
    sols = np.clip(qq, lo, hi)
    dp, dr = pose_error(robot.fk(sols), Ts[owner[src]])
    ok = (dp <= tol) & (dr <= tol)
    exc_max = excess.max(axis=1)
    moved = exc_max > tol
    out_ex = _outside_excess(q, lo, hi)
    out_sum = out_ex.sum(axis=1)
    c_start = np.searchsorted(owner, np.arange(len(Ts) + 1))
    r_start = np.concatenate([[0], np.cumsum(per)])
    results = []
    for n in range(len(Ts)):
        ca, cb = c_start[n], c_start[n + 1]
        if ca == cb:
            results.append(problem(n))
            continue
        worst = None  # (excess, joint, q, value) of the best candidate outside the limits
        for c in range(ca, cb):
            if per[c] == 0 and (worst is None or out_sum[c] < worst[0]):
                j = int(np.argmax(out_ex[c]))
                worst = (out_sum[c], j, q[c], out_ex[c, j])
        ra, rb = r_start[ca], r_start[cb]
        best_gap = None
        if ra < rb:
            for i in np.flatnonzero(moved[ra:rb] & ~ok[ra:rb]) + ra:
                if worst is None or exc_max[i] < worst[0]:  # beyond a limit by < the slack
                    e = float(exc_max[i])
                    worst = (e, int(np.argmax(excess[i])), q[src[i]], e)
            plain = ~moved[ra:rb]
            if plain.any():
                best_gap = (float(dp[ra:rb][plain].min()), float(dr[ra:rb][plain].min()))
            rows = np.flatnonzero(ok[ra:rb]) + ra
            if len(rows):
                S = sols[rows]
                keep = [0]
                for i in range(1, len(S)):
                    if np.abs(S[keep] - S[i]).max(axis=1).min() > 1e-9:
                        keep.append(i)
                S, rows = S[keep], rows[keep]
                if q_ref is not None:
                    qr = q_ref if q_ref.ndim == 1 else q_ref[n]
                    order = np.argsort(np.abs(wrap(S - qr)).sum(axis=1), kind="stable")
                    S, rows = S[order], rows[order]
                # the FK check's errors of the first row are its pose errors
                p0, r0 = float(dp[rows[0]]), float(dr[rows[0]])
                results.append(IKResult(q=S[0], converged=True, residual=math.hypot(p0, r0),
                                        position_error=p0, rotation_error=r0, iterations=0,
                                        reason=f"closed form (Appendix A): {len(S)} "
                                               "solution(s) inside the joint limits",
                                        solutions=S))
                continue
        results.append(_no_solution(robot, worst, best_gap, tol))
    return results


def _no_solution(robot, worst, best_gap, tol):
    """The :class:`~lynxlab.errors.UnreachableError` of a pose whose candidates all failed."""
    if worst is not None and best_gap is None:
        _, j, q_best, exc = worst
        lk = robot.links[j]
        others = [v for v in robot.limit_violations(q_best) if not v.startswith(
            robot.joint_names[j] + " ")]
        more = f"; it also needs {', '.join(others)}" if others else ""
        return UnreachableError(
            f"pose reachable only outside the joint limits: the nearest solution needs "
            f"{robot.joint_names[j]} = {math.degrees(q_best[j]):.3f} deg, outside "
            f"[{math.degrees(lk.qmin):.1f}, {math.degrees(lk.qmax):.1f}] deg "
            f"(by {math.degrees(exc):.3g} deg){more}",
            "limits",
            float(exc),
            robot.joint_names[j],
        )
    dp, dr = best_gap if best_gap is not None else (float("nan"), float("nan"))
    return UnreachableError(
        f"no joint solution reproduces T within tol = {tol:g}: the closest is off by "
        f"{dp:.3g} m and {dr:.3g} rad (T may be slightly non-rigid; pass a larger tol)",
        "tolerance",
        max(dp, dr),
    )
