"""The engine's sampled ``PID + motor (+ load feedforward)`` loop as one linear recurrence.

:class:`LinearPIDLoop` gives the numbers of :func:`lynxlab.engine.simulate` with a
:class:`lynxlab.pid.PID` (no voltage limit) without a controller call per sample; the live
PID tuner uses it. It returns the same :class:`~lynxlab.engine.result.RunResult`.
"""

from __future__ import annotations

import numpy as np

from ..checks import MAX_SAMPLES, per_joint, real_scalar
from ..motor import DCMotor, motor_sequence
from ..pid.controller import DEFAULT_TF
from .loads import check_loads, load_samples
from .loop import DIVERGENCE_LIMIT_RAD, discretize_many, sample_count
from .result import RunResult


# --------------------------------------------------------------------------
# The same sampled loop as one linear recurrence (fast path, no saturation)
# --------------------------------------------------------------------------
class LinearPIDLoop:
    """The engine's sampled loop ``PID + motor (+ load feedforward)`` as one LTI recurrence.

    Without a voltage limit the loop of :func:`lynxlab.engine.simulate` with
    a :class:`PID` (and optionally a :class:`lynxlab.feedforward.LoadFeedforward`)
    is linear and time-invariant.  Per joint the state is
    ``[i_a, theta, omega, I, f, e_prev, g, d_prev]`` (plant, PID integrator,
    derivative filter and previous error, feedforward filter and previous
    load), the inputs ``[r, d]``; one sample is ``z+ = A_j z + B_j w`` with one
    ``8 x 8`` block ``A_j`` per joint (``blocks``, ``(n, 8, 8)``; ``B_blocks``
    ``(n, 8, 2)``), so the cost is linear in the number of joints.  The run
    is then a plain matrix recurrence with no controller call per sample:
    the same numbers as the engine (to rounding) at a fraction of the cost,
    which is what the live tuner uses (and the engine itself for an
    unsaturated PID, :func:`closed_form_run`).  The blocks' eigenvalues are the
    exact closed-loop poles of the sampled loop (stable iff all ``|z| < 1``).

    Parameters
    ----------
    motors : DCMotor or sequence of n
    Kp, Ki, Kd : float or (n,)
    Tf : float
        PID derivative filter, s.
    dt : float
        Sample time, s.
    feedforward : bool
        Include :class:`lynxlab.feedforward.LoadFeedforward` (``ff_Tf`` its filter).
    """

    NS = 8

    def __init__(self, motors, Kp, Ki=0.0, Kd=0.0, *, Tf=DEFAULT_TF, dt=1e-3,
                 feedforward=False, ff_Tf=0.0):

        ms = [motors] if isinstance(motors, DCMotor) else motor_sequence(motors)
        n = len(ms)
        dt = real_scalar("dt", dt, positive=True)
        Tf = real_scalar("Tf", Tf, nonneg=True)
        ff_Tf = real_scalar("ff_Tf", ff_Tf, nonneg=True)
        Kp, Ki, Kd = (per_joint(nm, g, n) for nm, g in (("Kp", Kp), ("Ki", Ki), ("Kd", Kd)))
        feedforward = bool(feedforward)
        ns = self.NS
        a, b = Tf / (Tf + dt), 1.0 / (Tf + dt)
        af, bf = ff_Tf / (ff_Tf + dt), 1.0 / (ff_Tf + dt)
        Ad, Bv, Bw = discretize_many(ms, dt)  # (n, 3, 3), (n, 3), (n, 3)
        # one (ns, ns) block per joint, built for all joints at once (cost linear in n)
        cy = np.zeros(ns)
        cy[1] = 1.0
        # e = r - y ; u = ke e + I + Kd a f - Kd b ep (+ cR d + cL (af g + bf (d - dp)))
        ke = Kp + Ki * dt + Kd * b
        cu = np.zeros((n, ns))
        cu[:, :3] = -ke[:, None] * cy[:3]
        cu[:, 3], cu[:, 4], cu[:, 5] = 1.0, Kd * a, -Kd * b
        du = np.zeros((n, 2))
        du[:, 0] = ke
        if feedforward:
            par = np.array([[m.Ra, m.La, m.gr, m.Kt] for m in ms]).T
            cR, cL = -par[0] / (par[2] * par[3]), -par[1] / (par[2] * par[3])
            cu[:, 6], cu[:, 7] = cL * af, -cL * bf
            du[:, 1] = cR + cL * bf
        blk = np.zeros((n, ns, ns))
        bw = np.zeros((n, ns, 2))
        # plant: x+ = Ad x + Bv u + Bw d
        blk[:, :3, :] += Bv[:, :, None] * cu[:, None, :]
        blk[:, :3, :3] += Ad
        bw[:, :3, 0] = Bv * du[:, :1]
        bw[:, :3, 1] = Bv * du[:, 1:] + Bw
        # I+ = I + Ki dt e
        blk[:, 3, :] += -(Ki * dt)[:, None] * cy
        blk[:, 3, 3] += 1.0
        bw[:, 3, 0] = Ki * dt
        # f+ = a f + b (e - ep)
        blk[:, 4, :] += -b * cy
        blk[:, 4, 4] += a
        blk[:, 4, 5] += -b
        bw[:, 4, 0] = b
        # ep+ = e
        blk[:, 5, :] += -cy
        bw[:, 5, 0] = 1.0
        # g+ = af g + bf (d - dp) ; dp+ = d
        blk[:, 6, 6], blk[:, 6, 7], bw[:, 6, 1] = af, -bf, bf
        bw[:, 7, 1] = 1.0
        self.n, self.dt, self.motors, self.Ki = n, dt, ms, Ki
        self.blocks, self.B_blocks, self.cu, self.du = blk, bw, cu, du

    #: Index of the PID integrator ``I`` in a joint's state.
    INTEGRATOR = 3

    def joint_poles(self) -> tuple:
        """Closed-loop poles of each joint's sampled loop (z-plane), one array per joint.

        A joint whose ``Ki`` is 0 has 7 poles, not 8: its integrator state ``I`` starts
        at 0 and is never driven (``I+ = I + Ki dt e``), so its eigenvalue ``z = 1`` is
        an uncontrollable mode of the block, not a pole of the loop (a PD loop is not
        marginally stable). The state is left out of that joint's block.

        Returns
        -------
        tuple of numpy.ndarray
            ``n`` arrays of 8 (Ki > 0) or 7 (Ki = 0) complex poles.
        """
        out = [None] * self.n
        for idx, p in self._grouped_poles():
            for j, pj in zip(idx, p, strict=True):
                out[j] = pj
        return tuple(out)

    def _grouped_poles(self):
        """(joint indices, their poles (k, 7 or 8)) for the joints with Ki = 0 and the others."""
        keep = [i for i in range(self.NS) if i != self.INTEGRATOR]
        pd = self.Ki == 0
        for mask, reduced in ((pd, True), (~pd, False)):
            idx = np.flatnonzero(mask)
            if idx.size:
                blk = self.blocks[idx]
                yield idx, np.linalg.eigvals(blk[:, keep][:, :, keep] if reduced else blk)

    def poles(self) -> np.ndarray:
        """Closed-loop poles of the sampled loop (z-plane), all joints, concatenated.

        Returns
        -------
        numpy.ndarray
            The poles of :meth:`joint_poles`, joint after joint.
        """
        return np.concatenate(self.joint_poles())

    def max_abs_pole(self) -> np.ndarray:
        """Largest ``|z|`` of each joint's closed-loop poles (:meth:`joint_poles`), (n,).

        Returns
        -------
        numpy.ndarray, shape (n,)
        """
        out = np.empty(self.n)
        for idx, p in self._grouped_poles():
            out[idx] = np.abs(p).max(axis=1)
        return out

    def is_stable(self) -> bool:
        """All sampled closed-loop poles strictly inside the unit circle.

        Returns
        -------
        bool
        """
        return bool(np.all(self.max_abs_pole() < 1.0 - 1e-12))

    def simulate(self, reference, *, t_end, loads=(), theta0=None):
        """The run for a constant ``reference``: the same numbers as the engine.

        Same sampling and load-step conventions as :func:`lynxlab.engine.simulate`.
        Stops early (shorter arrays, ``stable=False``) if ``|theta|`` exceeds the engine's
        divergence limit.

        Parameters
        ----------
        reference : float or array (n,)
            Target joint angles, rad.
        t_end : float
            Final time, s.
        loads : sequence of LoadStep
            Load-torque steps (joint side).
        theta0 : float or array (n,), optional
            Initial joint angles, rad.

        Returns
        -------
        RunResult
            Unpacks as ``t, theta, u = ...``. With ``feedforward=True`` the voltage ``u``
            includes the feedforward's share.
        """

        n, dt, ns = self.n, self.dt, self.NS
        N = sample_count(t_end, dt)
        if (N + 1) * n > MAX_SAMPLES:
            raise ValueError(f"t_end/dt = {N} samples x {n} joints is too long a record "
                             f"(> {MAX_SAMPLES:g})")
        t = np.arange(N + 1) * dt
        r = per_joint("reference", reference, n)
        D = load_samples(check_loads(loads, n), t, n)
        blk, bw = self.blocks, self.B_blocks
        if np.abs(r).max() > DIVERGENCE_LIMIT_RAD:  # as the engine's reference
            raise ValueError(f"reference must stay within +-{DIVERGENCE_LIMIT_RAD:g} rad (beyond "
                             f"it the engine declares divergence), got up to "
                             f"{np.abs(r).max():.3g}")
        BWr = bw[:, :, 0] * r[:, None]  # (n, ns): the reference's part of every sample
        z = np.zeros((n, ns))
        if theta0 is not None:
            z[:, 1] = per_joint("theta0", theta0, n)
        Z = np.empty((N + 1, n, ns))
        z_start = z.copy()
        doubled = self.is_stable()
        if doubled:
            # stable: the recurrence by doubling on each constant-input segment
            # (z_{k+m} = A^m z_k + sum_{i<m} A^i c), a few batched products instead
            # of one Python step per sample
            change = np.flatnonzero(np.any(D[1:] != D[:-1], axis=1)) + 1
            cuts = [0, *change.tolist(), N + 1]
            with np.errstate(over="ignore", invalid="ignore"):
                for k0, k1 in zip(cuts[:-1], cuts[1:], strict=True):
                    c = BWr + bw[:, :, 1] * D[k0][:, None]
                    Z[k0:k1] = _doubling(blk, c, z, k1 - k0)
                    z = np.einsum("nij,nj->ni", blk, Z[k1 - 1]) + c
            last = N + 1
            # a transient beyond the engine's bound (huge inputs): the step-by-step run
            # below stops where the engine would, instead of overflowing to NaN
            doubled = bool(np.all(np.abs(Z[:, :, 1]) <= DIVERGENCE_LIMIT_RAD))
            z = z_start
        if not doubled:
            lim2 = DIVERGENCE_LIMIT_RAD**2
            last = N + 1
            with np.errstate(over="ignore", invalid="ignore"):  # stopped below, by name
                for k in range(N + 1):
                    Z[k] = z
                    z = np.einsum("nij,nj->ni", blk, z) + BWr + bw[:, :, 1] * D[k][:, None]
                    th = z[:, 1]
                    if not th.dot(th) <= lim2 and not np.abs(th).max() <= DIVERGENCE_LIMIT_RAD:
                        last = k + 1
                        break
        Z = Z[:last]
        theta = Z[:, :, 1]
        with np.errstate(over="ignore", invalid="ignore"):
            u = (np.einsum("tns,ns->tn", Z, self.cu) + self.du[:, 0] * r
                 + self.du[:, 1] * D[:last])
        R = np.broadcast_to(r, theta.shape)
        stable = last == N + 1
        reason = "" if stable else (f"diverged: |theta| > {DIVERGENCE_LIMIT_RAD:g} rad at "
                                    f"t={t[last - 1] + dt:.6g} s")
        return RunResult._adopt(t=t[:last], r=R, theta=theta, omega=Z[:, :, 2],
                                i_a=Z[:, :, 0], u=u, e=R - theta, stable=stable,
                                reason=reason, d=D[:last], dt=dt)


def _doubling(A, c, z0, m_total):
    """Rows ``z_0 .. z_{m_total-1}`` of ``z_{k+1} = A z_k + c`` per joint, by doubling.

    ``A`` (n, s, s), ``c`` and ``z0`` (n, s); returns (m_total, n, s).
    """
    n, s = z0.shape
    Z = np.empty((n, m_total, s))  # joint-major: one batched matrix product per doubling
    Z[:, 0] = z0
    Am, sm = A.copy(), c.copy()
    m = 1
    while m < m_total:
        k = min(m, m_total - m)
        np.matmul(Z[:, :k], Am.transpose(0, 2, 1), out=Z[:, m:m + k])
        Z[:, m:m + k] += sm[:, None, :]
        m += k
        if m < m_total:
            sm = np.einsum("nji,ni->nj", Am, sm) + sm
            Am = np.matmul(Am, Am)
    return Z.transpose(1, 0, 2)


def closed_form_run(motors, pid, r, D, theta0, dt):
    """The engine's run of an unsaturated :class:`lynxlab.pid.PID` in closed form, or None.

    :func:`lynxlab.engine.simulate` calls this for a plain ``PID`` with no voltage limit,
    no feedforward and a constant reference: the loop is then the linear recurrence of
    :class:`LinearPIDLoop`, whose stable runs take a few batched products per load segment
    instead of one controller call per sample (the same numbers to rounding). Returns
    ``(Z, u)`` -- the per-joint states (T, n, 8) and the voltages (T, n) -- after writing
    the controller's final state back into ``pid`` (as if it had been stepped), or None
    when the loop is not stable or a transient leaves the engine's bound (the engine then
    runs it sample by sample and reports the divergence).

    Parameters
    ----------
    motors : sequence of DCMotor
        One per column.
    pid : PID
        The controller (reset for n columns).
    r : ndarray (n,)
        The constant reference, rad.
    D : ndarray (T, n)
        Load torque per sample, N*m.
    theta0 : ndarray (n,)
        Initial angles, rad.
    dt : float
        Sample time, s.
    """
    n = len(motors)
    loop = LinearPIDLoop(motors, pid._Kp, pid._Ki, pid._Kd, Tf=pid.Tf, dt=dt)
    if not loop.is_stable():
        return None
    blk, bw = loop.blocks, loop.B_blocks
    T = D.shape[0]
    z = np.zeros((n, loop.NS))
    z[:, 1] = theta0
    Z = np.empty((T, n, loop.NS))
    BWr = bw[:, :, 0] * r[:, None]
    # joints grouped by the samples where their own load changes: a joint's numbers do not
    # depend on another joint's load steps (not even in the last bit)
    groups: dict[tuple, list] = {}
    for j in range(n):
        groups.setdefault(tuple(np.flatnonzero(D[1:, j] != D[:-1, j]) + 1), []).append(j)
    for change, js in groups.items():
        js = np.array(js)
        zj = z[js]
        cuts = [0, *change, T]
        for k0, k1 in zip(cuts[:-1], cuts[1:], strict=True):
            c = BWr[js] + bw[js, :, 1] * D[k0, js][:, None]
            Z[k0:k1, js] = _doubling(blk[js], c, zj, k1 - k0)
            zj = np.einsum("nij,nj->ni", blk[js], Z[k1 - 1, js]) + c
        z[js] = zj
    if not np.abs(Z[:, :, 1]).max() <= DIVERGENCE_LIMIT_RAD:
        return None
    u = np.einsum("tns,ns->tn", Z, loop.cu) + loop.du[:, 0] * r
    pid._v[:n], pid._v[n:2 * n], pid._v[2 * n:] = z[:, 3], z[:, 4], z[:, 5]
    return Z, u
