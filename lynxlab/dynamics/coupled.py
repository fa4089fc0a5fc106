"""The joints' DC motors driving the rigid arm: the coupled plant under any controller.

**The model.** Each joint ``j`` has the motor of :mod:`lynxlab.motor` in its
joint-side form (``theta_j = q_j`` is the joint angle, a load torque enters through
``1/gr``, thesis eqs. 2.20-2.24)::

    La_j di_j/dt + Ra_j i_j = v_j - Kb_j q'_j
    Jm_j q''_j + Bm_j q'_j = Kt_j i_j - tau_j / gr_j

where ``tau_j`` is the torque the drive puts on link ``j``; the arm answers with
``M(q) q'' + C(q, q') q' + g(q) = tau + d`` (``d``: external load steps, the
:class:`~lynxlab.engine.LoadStep` of the engine). Eliminating ``tau``::

    (M(q) + diag(gr Jm)) q'' + (C(q, q') + diag(gr Bm)) q' + g(q) = diag(gr Kt) i + d

For a motor whose rotor has inertia ``J_r``, friction ``B_r`` and back-EMF constant
``K_r`` behind a gear ``gr``, the joint-side parameters are ``Jm = gr J_r``,
``Bm = gr B_r``, ``Kb = gr K_r``, ``Kt = K_t`` (:func:`geared_motor`), so the drive
adds ``gr^2 J_r`` to the diagonal of ``M``: the arm's inertia as the *rotor* sees it
is divided by ``gr^2``. With ``M = C = g = 0`` each joint is exactly the motor of
:func:`lynxlab.engine.simulate`; independent joint control (IJC) is the
assumption that the arm's torque ``tau_arm = -(M q'' + C q' + g)`` is a small load.

**The integration** (:func:`simulate_coupled`), per sample ``[t_k, t_k + dt)`` with
the voltage ``u_k`` held (zero-order hold, as in :func:`lynxlab.engine.simulate`):

1. ``M_k = M(q_k)``, ``h_k = C(q_k, q'_k) q'_k + g(q_k)`` are frozen over the sample;
2. each motor advances exactly (ZOH, :func:`lynxlab.engine.discretize`) under a
   constant joint-side torque ``d_k``: ``x_{k+1} = Ad x_k + Bv u_k + Bw d_k``;
3. ``d_k`` is chosen so that the arm's equation holds with the *mean* acceleration
   over the sample, ``d_k = d_ext - h_k - M_k (q'_{k+1} - q'_k)/dt``; since
   ``q'_{k+1} = w0 + b d_k`` is affine in ``d_k`` this is one ``n x n`` solve,
   ``(I + M_k diag(b)/dt) d_k = d_ext - h_k - M_k (w0 - q'_k)/dt``.

The electrical pole (about -2300 1/s for joint 5) and the motors' linear part are
integrated exactly, however fast; the arm's inertia is implicit (no stability limit
however much heavier than the rotor the arm is); only the arm's nonlinear torques
and the frozen ``M`` are approximated: they are evaluated at the sample's midpoint,
extrapolated with the previous sample's mean acceleration, which makes the scheme
second order in ``dt`` (the tests measure the order against a fine RK4
reference: about 1e-4 rad after 0.3 s of a fast open-loop move at 1 kHz).
``substeps`` splits each held sample into equal sub-steps; by default (``"auto"``,
:func:`converged_coupled`) the run is repeated with 1, 2, 4, ... sub-steps until two in a
row agree to 0.5 deg on every joint, or :class:`ConvergenceError` is raised. A joint that
leaves its limits stops the run (``stable=False``, the reason names joint and limit).
With ``M = 0`` and ``h = 0`` step 3 gives ``d_k = d_ext``: the engine of
:func:`lynxlab.engine.simulate`, to rounding.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..checks import (
    controller_protocol,
    joint_angles_within,
    per_joint,
    positive_int,
    real_array,
    real_scalar,
)
from ..engine import DIVERGENCE_LIMIT_RAD, RunResult, discretize, load_samples
from ..engine.loop import (  # the engine's own reference checks and telemetry record
    _reference,
    _sample,
    record_telemetry,
    sample_count,
)
from ..kinematics.lynx6 import LIMIT_SLACK
from ..motor import DCMotor, motor_sequence
from .rigid_body import RigidArm, arm_motors

__all__ = ["simulate_coupled", "converged_coupled", "Convergence", "ConvergenceError",
           "CONVERGENCE_TOL_DEG", "MAX_SUBSTEPS", "geared_motor", "arm_terms", "coupled_rhs",
           "DYNAMICS_PATHS"]

#: Default tolerance of :func:`simulate_coupled`'s step doubling, deg per joint.
CONVERGENCE_TOL_DEG = 0.5
#: Default cap of the step doubling's sub-steps per held sample.
MAX_SUBSTEPS = 16

#: How :func:`simulate_coupled` evaluates ``M`` and ``C q' + g``: ``"compiled"`` (the
#: Euler-Lagrange polynomials of :mod:`lynxlab.symbolic.lagrange`, ~60 us a state,
#: derived once per arm in ~2 s) or ``"numeric"`` (Newton-Euler, ~5x slower, no sympy).
DYNAMICS_PATHS = ("compiled", "numeric")


def geared_motor(rotor: DCMotor, gr: float) -> DCMotor:
    """The joint-side :class:`~lynxlab.motor.DCMotor` of ``rotor`` behind a gear ``gr``.

    Parameters
    ----------
    rotor : DCMotor
        The bare motor (its ``gr`` is ignored): ``Jm``, ``Bm``, ``Kb`` on the rotor side.
    gr : float
        Gear ratio (rotor turns per joint turn), > 0.

    Returns
    -------
    DCMotor
        ``Jm = gr Jm_r``, ``Bm = gr Bm_r``, ``Kb = gr Kb_r``, ``Kt``, ``Ra``, ``La``
        unchanged and ``gr``: the voltage -> joint-angle TF is ``1/gr`` of the rotor's
        with the same poles, and the load path ``1/gr`` (module docstring).

    Examples
    --------
    >>> from lynxlab.motor import THESIS_MOTOR
    >>> m = geared_motor(THESIS_MOTOR, 100.0)
    >>> round(m.gr * m.Jm / THESIS_MOTOR.Jm)  # reflected rotor inertia: gr^2 J_r
    10000
    """
    if not isinstance(rotor, DCMotor):
        raise TypeError(f"rotor must be a DCMotor, got {type(rotor).__name__}")
    gr = real_scalar("gr", gr, positive=True)
    return replace(rotor, Jm=rotor.Jm * gr, Bm=rotor.Bm * gr, Kb=rotor.Kb * gr, gr=gr)


def coupled_rhs(arm: RigidArm, plants, dynamics: str = "compiled"):
    """The continuous coupled model as ``f(x, u, d) -> dx/dt`` (module docstring), for checks.

    Parameters
    ----------
    arm : RigidArm
        The arm.
    plants : sequence of n DCMotor
        The joint motors (joint-side form).
    dynamics : {"compiled", "numeric"}
        How ``M`` and ``C q' + g`` are evaluated (:data:`DYNAMICS_PATHS`).

    Returns
    -------
    callable
        ``f(x, u, d)`` with ``x = [i_a (n), q (n), q' (n)]`` (a flat (3n,) array, grouped
        by quantity, not by joint), voltages ``u`` (n,) and external torques ``d`` (n,).
    """
    if not isinstance(arm, RigidArm):
        raise TypeError(f"arm must be a RigidArm, got {type(arm).__name__}")
    motors = motor_sequence(plants, "plants")
    if len(motors) != arm.n:
        raise ValueError(f"plants must hold {arm.n} motors, got {len(motors)}")
    p = {k: np.array([getattr(m, k) for m in motors]) for k in
         ("Ra", "La", "Kb", "Kt", "Jm", "Bm", "gr")}
    n = arm.n
    evaluate = _evaluator(arm, dynamics)

    def f(x, u, d):
        i, q, w = x[:n], x[n:2 * n], x[2 * n:]
        M, h, _ = evaluate(q, w)
        acc = np.linalg.solve(M + np.diag(p["gr"] * p["Jm"]),
                              p["gr"] * (p["Kt"] * i - p["Bm"] * w) - h + d)
        return np.concatenate([(u - p["Ra"] * i - p["Kb"] * w) / p["La"], w, acc])

    return f


def _evaluator(arm: RigidArm, dynamics: str):
    if dynamics == "compiled":
        # sympy (heavy) only when the compiled model is asked for
        from ..symbolic.lagrange import lagrange_model

        return _OneState(lagrange_model(arm))
    if dynamics == "numeric":
        return arm._mass_bias
    raise ValueError(f"dynamics must be one of {DYNAMICS_PATHS}, got {dynamics!r}")


def _one_system_solver():
    """``np.linalg.solve`` of one float64 ``(n, n)`` system, without its per-call checks.

    ``np.linalg.solve`` is LAPACK's ``gesv`` (the gufunc ``_umath_linalg.solve1``) behind
    argument checks and dtype dispatch that cost more than a 5 x 5 solve; the simulation's
    matrices are float64 and square by construction, so the gufunc is called directly,
    under the same error state (a singular matrix raises ``LinAlgError``): the same numbers
    bit for bit (tests/test_dynamics_coupled.py). numpy's private module may move: then
    the public function.
    """
    try:
        from numpy.linalg import _umath_linalg
        from numpy.linalg._linalg import _raise_linalgerror_singular
        solve1 = _umath_linalg.solve1
    except (ImportError, AttributeError):  # another numpy layout: the public function
        return np.linalg.solve
    state = dict(call=_raise_linalgerror_singular, invalid="call", over="ignore",
                 divide="ignore", under="ignore")

    def solve(a, b):
        with np.errstate(**state):
            return solve1(a, b, signature="dd->d")

    return solve


_solve = _one_system_solver()


class _OneState:
    """``model.mass_bias`` for the one (n,) state of a simulation step, bit for bit.

    :meth:`lynxlab.symbolic.lagrange.LagrangeModel.mass_bias` serves any batch shape; a
    simulation asks for one state per sub-step, where numpy's per-call overheads
    (``concatenate``, the ``(K, D)`` gather of ``np.prod``) cost as much as the arithmetic.
    Here ``[1, cos q, sin q]`` is written into one buffer, gathered as a ``(D, K)`` table
    (factor ``d`` of every monomial in row ``d``) and reduced over the rows, which
    multiplies each monomial's factors in the same left-to-right order as ``np.prod`` over
    its ``D`` factors (a product of ``D`` <= 8 numbers is reduced sequentially), then the
    same coefficient products: the same numbers (the tests hold the two equal), about
    twice as fast.
    """

    def __init__(self, model):
        self.model = model
        factors, _ = model._eval
        self._rows = np.ascontiguousarray(factors.T)
        self._hot, self._n = model._hot, model.n
        self._x = np.ones(1 + 2 * model.n)

    def __call__(self, q, qd):
        n, x = self._n, self._x
        if q.shape != (n,):  # a batch: the model's own evaluation
            return self.model.mass_bias(q, qd)
        np.cos(q, out=x[1:n + 1])
        np.sin(q, out=x[n + 1:])
        v = np.multiply.reduce(x.take(self._rows), axis=0) @ self._hot
        nn = n * n
        G = v[nn:nn + n ** 3].reshape(n, nn)
        g = v[nn + n ** 3:]
        return (v[:nn].reshape(n, n),
                (G @ (qd[:, None] * qd[None, :]).reshape(nn, 1))[:, 0] + g, g)


def arm_terms(arm: RigidArm, q, qd, qdd):
    """The arm's torque on each joint split as the book plots it, N*m, each (..., n).

    Parameters
    ----------
    arm : RigidArm
        The arm.
    q, qd, qdd : array (..., n)
        Joint angles (rad), speeds (rad/s), accelerations (rad/s^2).

    Returns
    -------
    dict
        ``"gravity"`` ``-g(q)``; ``"own_inertia"`` ``-M_jj q''_j``; ``"coupling"``
        ``-(sum_{k != j} M_jk q''_k + (C q')_j)`` (what the other joints and the
        velocity products do); ``"total"`` the sum ``-(M q'' + C q' + g)``.
    """
    if not isinstance(arm, RigidArm):
        raise TypeError(f"arm must be a RigidArm, got {type(arm).__name__}")
    q, qd, qdd = arm._state(q=q, qd=qd, qdd=qdd)
    M = arm.mass_matrix(q)
    g = arm.gravity(q)
    total = -arm.inverse_dynamics(q, qd, qdd)
    own = -np.einsum("...jj,...j->...j", M, qdd)
    return {"gravity": -g, "own_inertia": own, "coupling": total + g - own, "total": total}


def simulate_coupled(arm: RigidArm, plants, controller, reference, *, t_end: float,
                     dt: float = 1e-3, loads=(), u_limit=None, feedforward=None,
                     theta0=None, substeps="auto", tol_deg: float = CONVERGENCE_TOL_DEG,
                     max_substeps: int = MAX_SUBSTEPS, joint_limits=True,
                     dynamics: str = "compiled") -> RunResult:
    """The sampled closed loop of :func:`lynxlab.engine.simulate` on the coupled arm.

    Parameters
    ----------
    arm : RigidArm
        The rigid arm the motors drive (e.g. :data:`lynxlab.dynamics.LYNX6_ARM`).
    plants : DCMotor or sequence of n DCMotor
        The joint motors (joint-side form, :mod:`lynxlab.motor`); one is broadcast.
    controller : object
        ``reset(n)``, ``step(r, y, dt) -> volts (n,)``, optional ``telemetry()``:
        the same protocol as :func:`~lynxlab.engine.simulate`.
    reference : array (n,), array (T, n), or callable ``t -> (n,)``
        Target joint angles, rad.
    t_end, dt : float
        Record length and sample time, s (> 0).
    loads : sequence of LoadStep
        External torque steps on the joints, N*m (added to the arm's equation).
    u_limit : float or (n,), optional
        Symmetric voltage limit, V.
    feedforward : object, optional
        ``reset(n)``, ``step(d, dt) -> volts`` given the external load (as in simulate).
    theta0 : float or (n,), optional
        Initial joint angles, rad (default 0). Speeds and currents start at 0.
    substeps : "auto" or int
        Integration sub-steps per held sample. ``"auto"`` (default): step doubling
        (:func:`converged_coupled`): the run is repeated with 1, 2, 4, ... sub-steps
        until two in a row differ by at most ``tol_deg`` on every joint (the finer is
        returned), else :class:`ConvergenceError`. An int (>= 1) runs once with that many
        and does *not* check convergence.
    tol_deg : float
        Convergence tolerance of ``"auto"``, deg (> 0; default 0.5).
    max_substeps : int
        Largest number of sub-steps ``"auto"`` tries (a power of two is natural; default 16).
    joint_limits : bool or array (2, n)
        ``True`` (default): the arm's joint limits (``arm.robot.qlim``, e.g.
        :data:`lynxlab.kinematics.LYNX6_LIMITS_DEG`); the model has no mechanical stops,
        so a run in which a joint leaves its limits is stopped there with
        ``stable=False`` and a reason naming the joint and the limit. ``False``: no check
        (only the divergence guard). An array: ``[lower, upper]`` in rad. ``theta0`` must
        be inside the limits.
    dynamics : {"compiled", "numeric"}
        How ``M`` and ``C q' + g`` are evaluated (:data:`DYNAMICS_PATHS`).

    Returns
    -------
    RunResult
        As :func:`~lynxlab.engine.simulate`; ``d`` holds the external load,
        ``extra`` adds ``"tau_arm"`` (the arm's torque on each joint, N*m, joint side),
        ``"tau_gravity"`` (``-g(q)``) and ``"tau_coupling"`` (``tau_arm`` minus gravity
        minus the joint's own inertia ``-M_jj q''_j``), each (T, n), the last row NaN.

    Raises
    ------
    TypeError, ValueError
        On a bad argument (named), as :func:`~lynxlab.engine.simulate`.
    ConvergenceError
        ``substeps="auto"`` and halving the step still changes the result by more than
        ``tol_deg`` at ``max_substeps`` (typically an unstable loop: its runs drift apart
        under any step; :mod:`lynxlab.dynamics.ijc_stability` says so before simulating).
    """
    kw = dict(t_end=t_end, dt=dt, loads=loads, u_limit=u_limit, feedforward=feedforward,
              theta0=theta0, joint_limits=joint_limits, dynamics=dynamics)
    if isinstance(substeps, str):
        if substeps != "auto":
            raise ValueError(f"substeps must be 'auto' or an int >= 1, got {substeps!r}")
        return converged_coupled(arm, plants, controller, reference, tol_deg=tol_deg,
                                 max_substeps=max_substeps, **kw).result
    return _simulate_once(arm, plants, controller, reference, substeps=substeps, **kw)


def _simulate_once(arm, plants, controller, reference, *, t_end, dt, loads, u_limit,
                   feedforward, theta0, substeps, joint_limits, dynamics) -> RunResult:
    if not isinstance(arm, RigidArm):
        raise TypeError(f"arm must be a RigidArm, got {type(arm).__name__}")
    dt = real_scalar("dt", dt, positive=True, unit="s")
    substeps = positive_int("substeps", substeps, maximum=1000)
    evaluate = _evaluator(arm, dynamics)
    N = sample_count(t_end, dt)
    controller_protocol("controller", controller)
    if feedforward is not None:
        controller_protocol("feedforward", feedforward)
    n = arm.n
    motors = [plants] * n if isinstance(plants, DCMotor) else arm_motors(arm, plants, "plants")
    t = np.arange(N + 1) * dt
    T = N + 1
    R = _reference(reference, t, n)

    # exact ZOH of each motor over one sub-step, as flat per-state arrays
    h_sub = dt / substeps
    Ad = np.zeros((3 * n, 3 * n))
    Bv = np.zeros((3 * n, n))
    Bw = np.zeros((3 * n, n))
    for j, m in enumerate(motors):
        a, bv, bw = discretize(m, h_sub)
        Ad[3 * j:3 * j + 3, 3 * j:3 * j + 3] = a
        Bv[3 * j:3 * j + 3, j] = bv
        Bw[3 * j:3 * j + 3, j] = bw
    b = Bw[2::3].sum(axis=1)  # speed response to a unit joint torque, per joint
    eye = np.eye(n)

    D = load_samples(loads, t, n)

    ulim = None if u_limit is None else per_joint("u_limit", u_limit, n, positive=True)
    x = np.zeros(3 * n)
    qlo, qhi = _limits(arm, joint_limits)
    if theta0 is not None:
        th0 = per_joint("theta0", theta0, n)
        if np.abs(th0).max() > DIVERGENCE_LIMIT_RAD:
            raise ValueError(f"theta0 must be within +-{DIVERGENCE_LIMIT_RAD:g} rad, "
                             f"got {theta0!r}")
        lo0, hi0 = _limits(arm, True if joint_limits is False else joint_limits)
        joint_angles_within("theta0", th0, lo0, hi0)
        x[1::3] = th0

    X = np.empty((T, 3 * n))
    U = np.empty((T, n))
    # each sample's sums over its sub-steps of d, g and M_jj q''_j (the arm's torques,
    # made means after the loop: the same arithmetic, one array operation for all samples)
    S_tau, S_g, S_own = (np.full((T, n), np.nan) for _ in range(3))
    UFF = np.empty((T, n)) if feedforward is not None else None
    extra: dict[str, np.ndarray] = {}
    telemetry = getattr(controller, "telemetry", None)
    controller.reset(n)
    if feedforward is not None:
        feedforward.reset(n)
    R.flags.writeable = False
    L2 = DIVERGENCE_LIMIT_RAD ** 2
    check_limits = joint_limits is not False
    if check_limits:  # the sliver of slack of the kinematics (LIMIT_SLACK)
        qlo, qhi = qlo - LIMIT_SLACK, qhi + LIMIT_SLACK
    stable, reason, last = True, "", T
    solve, adot, bvdot, bwdot = _solve, Ad.dot, Bv.dot, Bw.dot
    step = controller.step
    inv_h, half, quarter = 1.0 / h_sub, 0.5 * h_sub, 0.125 * h_sub * h_sub
    b_h = b * inv_h
    # the step's constants as (n,) arrays: numpy multiplies by an array faster than by a
    # Python float (the same products)
    inv_h, half, quarter = (np.full(n, c) for c in (inv_h, half, quarter))
    acc = np.zeros(n)  # the last sub-step's mean acceleration
    for k in range(T):
        X[k] = x
        u = _as_volts(step(R[k], x[1::3].copy(), dt), n)
        if telemetry is not None:
            record_telemetry(extra, telemetry(), k, (T, n))
        if feedforward is not None:
            uff = _as_volts(_sample(feedforward.step(D[k].copy(), dt),
                                    "feedforward.step(d, dt)"), n, "feedforward.step")
            UFF[k] = uff
            u = u + uff
        if ulim is not None:
            u = np.minimum(np.maximum(u, -ulim), ulim)
        U[k] = u
        if k == T - 1:
            break
        free = bvdot(u)
        Dk = D[k]
        tau_sum = g_sum = own_sum = 0.0
        for _ in range(substeps):
            q, w = x[1::3], x[2::3]
            # the arm's terms at the sub-step's midpoint, extrapolated with the last
            # mean acceleration (no extra evaluation; second order in h_sub)
            M, h, g = evaluate(q + half * w + quarter * acc, w + half * acc)
            x0 = adot(x) + free
            d = solve(eye + M * b_h, Dk - h - M.dot((x0[2::3] - w) * inv_h))
            x = x0 + bwdot(d)
            acc = (x[2::3] - w) * inv_h
            tau_sum = tau_sum + d
            g_sum = g_sum + g
            own_sum = own_sum + M.diagonal() * acc
        S_tau[k], S_g[k], S_own[k] = tau_sum, g_sum, own_sum  # means: after the loop
        th = x[1::3]
        if check_limits and ((th < qlo).any() or (th > qhi).any()) and th.dot(th) <= L2:
            j = int(np.flatnonzero((th < qlo) | (th > qhi))[0])
            side, lim = ("lower", qlo[j]) if th[j] < qlo[j] else ("upper", qhi[j])
            stable, last = False, k + 1
            reason = (f"joint {j + 1} left its limits: theta{j + 1} = {np.degrees(th[j]):.1f} "
                      f"deg passes the {side} limit {np.degrees(lim):g} deg at "
                      f"t={t[k] + dt:.6g} s (the arm would hit its mechanical stop; the "
                      f"model has none)")
            break
        if not (th.dot(th) <= L2 and x.dot(x) < 1e18):  # also catches NaN/inf
            stable = False
            if not np.all(np.isfinite(u)):
                reason, last = f"non-finite controller voltage at t={t[k]:.6g} s", k
            else:
                reason, last = (f"diverged: |theta| > {DIVERGENCE_LIMIT_RAD:g} rad at "
                                f"t={t[k] + dt:.6g} s"), k + 1
            break
    R.flags.writeable = True
    X = X.reshape(T, n, 3)
    sl = slice(0, last)
    theta = X[sl, :, 1]
    ex = {key: val[sl] for key, val in extra.items()}
    TA = S_tau[sl] / substeps - D[sl]  # the sample's means over its sub-steps
    ex.update(tau_arm=TA, tau_gravity=-S_g[sl] / substeps,
              tau_coupling=TA + (S_g[sl] + S_own[sl]) / substeps)
    if UFF is not None:
        ex["u_ff"] = UFF[sl]
    return RunResult(t=t[sl], r=R[sl], theta=theta, omega=X[sl, :, 2], i_a=X[sl, :, 0],
                     u=U[sl], e=R[sl] - theta, extra=ex, stable=stable, reason=reason,
                     d=D[sl], dt=dt)


def _as_volts(u, n: int, what: str = "controller.step") -> np.ndarray:
    """A controller's output as a float (n,) array (a scalar is broadcast)."""
    if type(u) is np.ndarray and u.shape == (n,) and u.dtype == np.float64:
        return u
    try:
        u = np.asarray(u, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{what} must return volts, a float array ({n},); got {u!r}") \
            from None
    if u.shape != (n,):
        if u.size != 1:
            raise ValueError(f"{what} must return shape ({n},), got {u.shape}")
        u = np.full(n, float(u.reshape(-1)[0]))
    return u


def _limits(arm: RigidArm, joint_limits):
    """The joint limits ``(lo, hi)`` (rad) a run is checked against (``False``: none)."""
    if joint_limits is False:
        return np.full(arm.n, -np.inf), np.full(arm.n, np.inf)
    if joint_limits is True:
        lo, hi = arm.robot.qlim
        return lo, hi
    lim = real_array("joint_limits", joint_limits, shape=(2, arm.n))
    if np.any(lim[0] >= lim[1]):
        raise ValueError(f"joint_limits must be [lower, upper] with lower < upper, got {lim!r}")
    return lim[0], lim[1]


class ConvergenceError(ValueError):
    """Step doubling did not converge: halving the step still changes the run too much.

    Parameters
    ----------
    message : str
        What changed, by how much, against which tolerance.
    convergence : Convergence
        The record of the doubling (the last two runs included).
    """

    def __init__(self, message: str, convergence):
        super().__init__(message)
        self.convergence = convergence


@dataclass(frozen=True)
class Convergence:
    """The step doubling of :func:`converged_coupled`.

    Parameters
    ----------
    result : RunResult
        The run with the finest step tried (the one returned when converged).
    coarse : RunResult
        The run with half as many sub-steps.
    substeps : int
        Sub-steps per held sample of ``result``.
    change_deg : ndarray (n,)
        Largest ``|theta_fine - theta_coarse|`` per joint over the common record, deg.
    tol_deg : float
        The tolerance, deg.
    converged : bool
        ``change_deg <= tol_deg`` on every joint and both runs end the same way.
    history : tuple of (int, float)
        ``(substeps, largest change over the joints in deg)`` of each comparison made.
    """

    result: object
    coarse: object
    substeps: int
    change_deg: np.ndarray
    tol_deg: float
    converged: bool
    history: tuple


def _change_deg(a, b) -> tuple[np.ndarray, bool]:
    """Largest angle difference per joint over the common record and whether the runs end alike."""
    k = min(len(a.t), len(b.t))
    change = np.degrees(np.abs(a.theta[:k] - b.theta[:k]).max(axis=0))
    same_end = a.completed == b.completed and abs(len(a.t) - len(b.t)) <= 2 + 0.01 * k
    return change, same_end


def converged_coupled(arm: RigidArm, plants, controller, reference, *, t_end: float,
                      dt: float = 1e-3, loads=(), u_limit=None, feedforward=None,
                      theta0=None, joint_limits=True, dynamics: str = "compiled",
                      tol_deg: float = CONVERGENCE_TOL_DEG, max_substeps: int = MAX_SUBSTEPS,
                      raise_if_not: bool = True) -> Convergence:
    """:func:`simulate_coupled` by step doubling: 1, 2, 4, ... sub-steps until it holds.

    Two runs with ``n`` and ``2 n`` sub-steps are compared (largest joint-angle difference
    over the common record, per joint); when every joint differs by at most ``tol_deg``
    and both runs end the same way (both bounded and inside the limits, or both stopped
    at the same sample within 1 %), the ``2 n`` run is the answer. The scheme is second
    order, so the returned run's own error is about a quarter of the last change.

    Parameters
    ----------
    arm : RigidArm
        The arm.
    plants : DCMotor or sequence of n DCMotor
        The joint motors.
    controller : object
        The controller (reset before each of the runs).
    reference : array (n,), array (T, n), or callable
        Target joint angles, rad.
    tol_deg : float
        Tolerance, deg (> 0).
    max_substeps : int
        Largest sub-step count tried (>= 2).
    t_end, dt : float
        Record length and sample time, s.
    loads : sequence of LoadStep
        External torque steps, N*m.
    u_limit : float or (n,), optional
        Voltage limit, V.
    feedforward : object, optional
        The engine's load feedforward.
    theta0 : float or (n,), optional
        Initial joint angles, rad.
    joint_limits : bool or array (2, n)
        As :func:`simulate_coupled`.
    dynamics : {"compiled", "numeric"}
        As :func:`simulate_coupled`.
    raise_if_not : bool
        Raise :class:`ConvergenceError` when the doubling fails (default); False returns
        the record with ``converged=False`` (to show a non-converged run *as such*).

    Returns
    -------
    Convergence

    Raises
    ------
    ConvergenceError
        When ``raise_if_not`` and the change at ``max_substeps`` exceeds ``tol_deg``.
    """
    tol_deg = real_scalar("tol_deg", tol_deg, positive=True, unit="deg")
    max_substeps = positive_int("max_substeps", max_substeps, minimum=2, maximum=1000)
    kwargs = dict(t_end=t_end, dt=dt, loads=loads, u_limit=u_limit, feedforward=feedforward,
                  theta0=theta0, joint_limits=joint_limits, dynamics=dynamics)
    coarse = _simulate_once(arm, plants, controller, reference, substeps=1, **kwargs)
    n, history = 1, []
    while True:
        fine = _simulate_once(arm, plants, controller, reference, substeps=2 * n, **kwargs)
        change, same_end = _change_deg(fine, coarse)
        history.append((2 * n, float(change.max())))
        ok = same_end and bool(np.all(change <= tol_deg))
        if ok or 4 * n > max_substeps:
            break
        coarse, n = fine, 2 * n
    conv = Convergence(fine, coarse, 2 * n, change, tol_deg, ok, tuple(history))
    if not ok and raise_if_not:
        j = int(np.argmax(change))
        ends = "" if same_end else (f"; the runs end differently ({coarse.reason or 'bounded'}"
                                    f" vs {fine.reason or 'bounded'})")
        raise ConvergenceError(
            f"simulate_coupled did not converge: going from {n} to {2 * n} sub-steps per "
            f"sample still changes theta{j + 1} by {change[j]:.3g} deg (tolerance "
            f"tol_deg={tol_deg:g} deg, max_substeps={max_substeps}){ends}. An unstable "
            "loop drifts apart under any step (check its poles first: "
            "lynxlab.dynamics.ijc_stability.pid_pole_map); or raise max_substeps.", conv)
    return conv
