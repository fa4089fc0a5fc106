"""Matplotlib pictures of DH arms: stick figures, frames and workspace plots.

Holds :func:`plot_arm` (a 3D stick figure of one pose, optionally with the DH
frames), :func:`plot_arm_plane` (the same pose drawn in its vertical arm
plane), :func:`workspace_points` and :func:`plot_workspace` (the reachable
tool points of a sampled joint space) and :func:`set_axes_equal`. matplotlib
is imported inside the functions.
"""

from __future__ import annotations

import numpy as np

__all__ = ["plot_arm", "plot_arm_plane", "workspace_points", "plot_workspace",
           "set_axes_equal"]


def _axes3d(ax):
    import matplotlib.pyplot as plt

    if ax is None:
        fig = plt.figure(figsize=(5.5, 5))
        ax = fig.add_subplot(projection="3d")
    return ax


def set_axes_equal(ax, points=None, margin: float = 0.05) -> None:
    """Equal scale on the three axes of a 3D ``ax`` (optionally fitted to ``points`` (N, 3)).

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
        The axes.
    points : array_like, shape (N, 3), optional
        Points the limits must hold, m.
    margin : float
        Extra room, a fraction of the largest span.
    """
    if points is None:
        lims = np.array([ax.get_xlim3d(), ax.get_ylim3d(), ax.get_zlim3d()])
    else:
        P = np.asarray(points, dtype=float).reshape(-1, 3)
        lims = np.stack([P.min(axis=0), P.max(axis=0)], axis=1)
    centre = lims.mean(axis=1)
    half = max((lims[:, 1] - lims[:, 0]).max() / 2, 1e-9) * (1 + margin)
    ax.set_xlim3d(centre[0] - half, centre[0] + half)
    ax.set_ylim3d(centre[1] - half, centre[1] + half)
    ax.set_zlim3d(centre[2] - half, centre[2] + half)
    if hasattr(ax, "set_box_aspect"):
        ax.set_box_aspect((1, 1, 1))


def plot_arm(robot, q, ax=None, *, frames: bool | str = "tool", frame_length: float = 0.03,
             color: str = "C0", label: str | None = None, ground: bool = True):
    """3D stick figure of ``robot`` at ``q``: links between the DH frame origins.

    Parameters
    ----------
    robot : DHRobot
        The arm (lengths in m).
    q : array_like (n,)
        Joint angles, rad.
    ax : mpl_toolkits.mplot3d.Axes3D, optional
        Draw into this axes (a new figure otherwise).
    frames : bool or "tool"
        Draw the x (red), y (green), z (blue) axes of every frame (True), of the
        base and tool only ("tool"), or none (False).
    frame_length : float
        Length of the drawn frame axes, metres.
    color, label : str
        Line colour and legend label.
    ground : bool
        Draw a small square for the base plate at z = 0.

    Returns
    -------
    ax
    """
    q = robot.check_q(q)
    if q.ndim != 1:
        raise ValueError(f"plot_arm draws one pose; q has shape {q.shape}")
    ax = _axes3d(ax)
    F = robot.fk_all(q)
    P = F[:, :3, 3]
    # the DH origins alone can skip corners (o_0 and o_1 coincide for d1 = 0); draw
    # o_{i-1} -> o_{i-1} + d_i z_{i-1} -> o_i so that the offset d and the length a show
    pts = [P[0]]
    for i, lk in enumerate(robot.links):
        if lk.d != 0.0 and lk.a != 0.0:
            pts.append(P[i] + lk.d * F[i, :3, 2])
        pts.append(P[i + 1])
    pts = np.array(pts)
    ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], "-", color=color, lw=3, label=label)
    ax.plot(P[:-1, 0], P[:-1, 1], P[:-1, 2], "o", color="k", ms=4)
    ax.plot(*P[-1], "s", color=color, ms=5)
    show = range(len(F)) if frames is True else ((0, len(F) - 1) if frames == "tool" else ())
    for i in show:
        for k, c in enumerate(("r", "g", "b")):
            e = F[i, :3, k] * frame_length
            ax.plot([P[i, 0], P[i, 0] + e[0]], [P[i, 1], P[i, 1] + e[1]],
                    [P[i, 2], P[i, 2] + e[2]], color=c, lw=1.2)
    if ground:
        s = 0.05
        sq = np.array([[-s, -s, 0], [s, -s, 0], [s, s, 0], [-s, s, 0], [-s, -s, 0]])
        ax.plot(sq[:, 0], sq[:, 1], sq[:, 2], color="0.6", lw=1)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    # fit the view to everything drawn so far (several calls on one axes accumulate)
    drawn = np.vstack([np.asarray(line.get_data_3d()).T for line in ax.get_lines()])
    set_axes_equal(ax, drawn, margin=0.15)
    return ax


def plot_arm_plane(robot, q, ax=None, *, color: str = "C0", label: str | None = None):
    """The pose drawn in its vertical arm plane: signed radius ``r`` against height ``z``.

    For arms whose first joint turns about the vertical base axis (like the Lynx6) all
    later joint origins lie in one vertical plane; this view shows their true lengths.

    Parameters
    ----------
    robot : DHRobot
        The arm (e.g. :data:`lynxlab.kinematics.LYNX6`; lengths in m).
    q : array_like, shape (n,)
        Joint angles, rad.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).
    color : str
        Line colour.
    label : str, optional
        Legend label.

    Returns
    -------
    matplotlib.axes.Axes
    """
    import matplotlib.pyplot as plt

    q = robot.check_q(q)
    if ax is None:
        _, ax = plt.subplots(figsize=(5, 4))
    F = robot.fk_all(q)
    P = F[:, :3, 3]
    u = np.array([np.cos(q[0] + robot.links[0].offset), np.sin(q[0] + robot.links[0].offset)])
    r = P[:, :2] @ u
    ax.plot(r, P[:, 2], "-o", color=color, lw=3, ms=4, label=label)
    ax.axhline(0.0, color="0.6", lw=1)
    ax.set_xlabel("r [m] (in the arm plane)")
    ax.set_ylabel("z [m]")
    ax.set_aspect("equal")
    return ax


def workspace_points(robot, n: int = 20000, seed: int = 0, fixed=None) -> np.ndarray:
    """Tool points ``(n, 3)`` of ``n`` joint vectors drawn uniformly within the limits.

    ``fixed`` maps joint index -> value to hold some joints constant (e.g. ``{0: 0.0}``
    for the cross-section in the x-z plane). Seeded: the same call gives the same points.

    Parameters
    ----------
    robot : DHRobot
        The arm (e.g. :data:`lynxlab.kinematics.LYNX6`; lengths in m).
    n : int
        Number of joint vectors.
    seed : int
        Random seed.
    fixed : dict, optional
        Joint index -> value (rad) held constant.

    Returns
    -------
    numpy.ndarray, shape (n, 3)
        Tool points, m.
    """
    lo, hi = robot.qlim
    lo = np.maximum(lo, -np.pi)
    hi = np.minimum(hi, np.pi)
    rng = np.random.default_rng(seed)
    Q = rng.uniform(lo, hi, size=(int(n), robot.n))
    for j, v in (fixed or {}).items():
        Q[:, j] = v
    return robot.fk(Q)[:, :3, 3]


def plot_workspace(robot, n: int = 20000, seed: int = 0, axes=None, color="C0"):
    """Reachable tool points: a top view (x-y) and the arm-plane section (r-z), side by side.

    The section holds ``q1 = 0`` so that ``r = x``; for a base that turns a full circle
    the whole workspace is this section swept about the base axis.

    Parameters
    ----------
    robot : DHRobot
        The arm (e.g. :data:`lynxlab.kinematics.LYNX6`; lengths in m).
    n : int
        Number of joint vectors.
    seed : int
        Random seed.
    axes : tuple of matplotlib.axes.Axes, optional
        ``(ax_top, ax_side)`` to draw into (default: a new figure).
    color : str
        Marker colour.

    Returns
    -------
    (fig, (ax_top, ax_side))
    """
    import matplotlib.pyplot as plt

    if axes is None:
        fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    else:
        fig = axes[0].figure
    top, side = axes
    P = workspace_points(robot, n, seed)
    S = workspace_points(robot, n, seed + 1, fixed={0: 0.0})
    # opaque dots without edges: the same picture as translucent ones, but a PNG a third
    # the size (translucent overlaps make every pixel a different shade; issue 22)
    dots = dict(s=1, linewidths=0, color=color, rasterized=True)
    top.scatter(P[:, 0], P[:, 1], **dots)
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.set_title("top view")
    top.set_aspect("equal")
    side.scatter(S[:, 0], S[:, 2], **dots)
    side.axhline(0.0, color="0.5", lw=1)
    side.set_xlabel("r [m] (q1 = 0)")
    side.set_ylabel("z [m]")
    side.set_title("section in the arm plane")
    side.set_aspect("equal")
    return fig, axes
