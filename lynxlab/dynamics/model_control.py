"""Using the arm model in control: feedforward, PD + gravity, computed-torque feedback.

Every controller here drives the joint motors with voltages (the protocol of
:func:`lynxlab.engine.simulate` and :func:`~lynxlab.dynamics.simulate_coupled`) and turns a
wanted joint torque ``tau`` and motion ``(q', q'')`` into a voltage through the motor's
inverse (joint-side form of :mod:`lynxlab.motor`, the ``La di/dt`` term left out: the
electrical pole is fast; :class:`ComputedTorque` keeps it, by a backward difference)::

    i = (Jm q'' + Bm q' + tau / gr) / Kt,      v = Ra i + Kb q' (+ La di/dt)

* :class:`ModelFeedforward` -- any feedback controller plus a feedforward voltage:
  ``mode="motor"`` inverts the motor alone along the planned move (``tau = 0``: no arm
  model -- the baseline that credits what the arm model adds), ``"gravity"`` the voltage
  that holds ``g(q)`` at the measured pose, ``"computed_torque"`` the full inverse
  dynamics of the planned move, ``tau_d = M(q_d) q''_d + C(q_d, q'_d) q'_d + g(q_d)``.
* :class:`PDGravity` -- PD on the joint error plus gravity compensation (Takegaki &
  Arimoto 1981). With the motor's static model ``gr Kt i = (gr Kt / Ra)(v - Kb q')`` the
  drive's torque is ``K_P e - (K_D + gr Kt Kb / Ra) q' + g(q)`` with
  ``K_P = gr Kt Kp / Ra``; with ``V = 1/2 q'^T (M + G_J) q' + 1/2 e^T K_P e`` (a set
  point, ``G_J = diag(gr Jm)``) ``dV/dt = -q'^T D q' <= 0`` for the positive damping
  ``D = K_D + gr Kt Kb / Ra + gr Bm`` (``M' - 2C`` skew), and LaSalle gives ``e -> 0``
  from every start: stable for any positive gains, whatever the inertia -- *if the
  current follows the voltage* (``La -> 0``). With the armature's lag (Table 2.2:
  ``La = 0.23 H``, slower than the mechanics) each joint at a frozen pose is the
  third-order loop ``Jeff La s^3 + (Jeff Ra + Bm La) s^2 + (Bm Ra + Kt (Kb + Kd)) s +
  Kt Kp``, and Routh's condition holds for *every* inertia ``Jeff`` if and only if
  ``Kp <= Ra (Bm Ra + Kt (Kb + Kd)) / (La Kt)`` (:meth:`PDGravity.kp_bound`).
* :class:`ComputedTorque` -- inverse dynamics *in the loop* (feedback linearisation):
  ``tau = M(q) a + C(q, q') q' + g(q)`` with ``a = q''_d + K_d e' + K_p e``; with an exact
  model the closed loop is ``e'' + K_d e' + K_p e = 0`` for every joint, decoupled and
  linear (Spong, Hutchinson & Vidyasagar, the inverse-dynamics chapter): stable for
  ``K_p, K_d > 0``, poles at ``-zeta w_n +- j w_n sqrt(1 - zeta^2)``.

The speed is the backward difference of the measured angle (the controllers receive
angles only, like the course's PID), which adds a one-sample delay the linearised
argument leaves out; at 1 ms and ``w_n`` of tens of rad/s it is negligible.
"""

from __future__ import annotations

import numpy as np

from ..checks import controller_protocol, per_joint, real_scalar
from ..motor import motor_sequence
from .coupled import _OneState
from .rigid_body import RigidArm

__all__ = ["ModelFeedforward", "PDGravity", "ComputedTorque", "FEEDFORWARD_MODES"]

#: The modes of :class:`ModelFeedforward`.
FEEDFORWARD_MODES = ("motor", "gravity", "computed_torque")


class _MotorInverse:
    """The joint motors' parameters as arrays and the voltage for a torque and motion."""

    def __init__(self, arm: RigidArm | None, motors, n_needed: int | None):
        motors = motor_sequence(motors)
        if n_needed is not None and len(motors) != n_needed:
            raise ValueError(f"motors must hold one DCMotor per joint of the arm ({n_needed}), "
                             f"got {len(motors)}")
        self.p = {k: np.array([getattr(m, k) for m in motors]) for k in
                  ("Ra", "La", "Kb", "Kt", "Jm", "Bm", "gr")}
        self.model = None
        if arm is not None:
            # sympy (heavy) only when a model-based controller is built
            from ..symbolic.lagrange import lagrange_model

            self.model = lagrange_model(arm)
            self.mass_bias = _OneState(self.model)  # the same numbers, per state faster

    def volts(self, tau, w, a, dt=None):
        """``Ra i + Kb q'`` (and ``La di/dt`` by a backward difference when ``dt`` is given)."""
        p = self.p
        i = (p["Jm"] * a + p["Bm"] * w + tau / p["gr"]) / p["Kt"]
        v = p["Ra"] * i + p["Kb"] * w
        if dt is not None:
            prev = getattr(self, "_i", None)
            if prev is not None:
                v = v + p["La"] * (i - prev) / dt
            self._i = i
        return v

    def reset(self):
        self._i = None


class _PlanSamples:
    """A trajectory's position, speed and acceleration at the samples ``t_k = k dt``.

    Evaluated a block of samples at a time (the same elementwise operations as one call
    per sample, so the same numbers bit for bit) and kept across the runs of a step
    doubling, which reset the controller but replay the same clock.
    """

    BLOCK = 512

    def __init__(self, trajectory):
        self.trajectory = trajectory
        self._dt, self._rows = None, ([], [], [])

    def __call__(self, k: int, dt: float):
        """``(q_d, q'_d, q''_d)`` at sample ``k`` (read-only (n,) rows)."""
        rows = self._rows
        if dt != self._dt or k >= len(rows[0]):
            if dt != self._dt:
                self._dt, rows = dt, ([], [], [])
                self._rows = rows
            k0 = len(rows[0])
            t = np.arange(k0, max(k + 1, k0 + self.BLOCK)) * dt
            tr = self.trajectory
            for kept, a in zip(rows, (tr.position(t), tr.velocity(t), tr.acceleration(t)),
                               strict=True):
                a.flags.writeable = False
                kept.extend(a)
        return rows[0][k], rows[1][k], rows[2][k]


def _arm(arm, required: bool):
    if arm is None and not required:
        return None
    if not isinstance(arm, RigidArm):
        raise TypeError(f"arm must be a RigidArm, got {type(arm).__name__}")
    return arm


class ModelFeedforward:
    """Any controller plus a feedforward voltage: the motor alone, gravity, or computed torque.

    Parameters
    ----------
    controller : object
        The feedback controller (``reset``/``step``/optional ``telemetry``).
    arm : RigidArm or None
        The model used for the feedforward (``None`` only for ``mode="motor"``).
    motors : sequence of DCMotor
        The joint motors (one per joint of ``arm``).
    mode : {"motor", "gravity", "computed_torque"}
        Which feedforward (module docstring).
    trajectory : lynxlab.trajectory.JointTrajectory, optional
        The planned move (``"motor"`` and ``"computed_torque"``).
    """

    def __init__(self, controller, arm, motors, mode: str = "gravity", trajectory=None):
        controller_protocol("controller", controller)
        if mode not in FEEDFORWARD_MODES:
            raise ValueError(f"mode must be one of {FEEDFORWARD_MODES}, got {mode!r}")
        arm = _arm(arm, mode != "motor")
        if mode != "gravity" and trajectory is None:
            raise ValueError(f"mode={mode!r} needs a trajectory")
        self.controller, self.arm, self.mode, self.trajectory = controller, arm, mode, trajectory
        self._inv = _MotorInverse(arm if mode != "motor" else None, motors,
                                  None if arm is None else arm.n)
        # along the plan the model's volts depend on the sample only: computed once per
        # sample time and replayed by the later runs of a step doubling
        self._plan = None if trajectory is None else _PlanSamples(trajectory)
        self._uff_at: dict = {}
        self._uff_for = mode

    def reset(self, n: int) -> None:
        """Reset the controller and the clock.

        Parameters
        ----------
        n : int
            Number of joints.
        """
        self.controller.reset(n)
        self._k, self._uff = 0, np.zeros(n)
        if self._plan is None or self._plan.trajectory is not self.trajectory \
                or self._uff_for != self.mode:  # attributes changed since: start afresh
            self._plan = None if self.trajectory is None else _PlanSamples(self.trajectory)
            self._uff_at, self._uff_for = {}, self.mode

    def step(self, r, y, dt):
        """Feedback voltage plus the model's, V.

        Parameters
        ----------
        r, y : array (n,)
            Reference and measured joint angles, rad.
        dt : float
            Sample time, s.
        """
        u = np.asarray(self.controller.step(r, y, dt), dtype=float)
        inv = self._inv
        if self.mode == "gravity":
            _, _, g = inv.mass_bias(np.asarray(y, dtype=float), np.zeros_like(u, dtype=float))
            uff = inv.p["Ra"] * g / (inv.p["gr"] * inv.p["Kt"])
        else:
            key = (self._k, dt)
            uff = self._uff_at.get(key)
            if uff is None:
                qd, wd, ad = self._plan(self._k, dt)
                tau = np.zeros_like(u)
                if self.mode == "computed_torque":
                    M, h, _ = inv.mass_bias(qd, wd)
                    tau = M @ ad + h
                uff = inv.volts(tau, wd, ad)
                uff.flags.writeable = False
                self._uff_at[key] = uff
        self._k += 1
        self._uff = uff
        return u + uff

    def telemetry(self) -> dict:
        """The inner controller's telemetry plus ``"u_model"`` (the model's volts)."""
        tel = getattr(self.controller, "telemetry", None)
        out = dict(tel()) if tel is not None else {}
        out["u_model"] = self._uff
        return out


class _SpeedEstimate:
    def reset(self, n):
        self._y = None

    def __call__(self, y, dt):
        w = np.zeros_like(y) if self._y is None else (y - self._y) / dt
        self._y = y
        return w


class PDGravity:
    """PD on the joint error plus the voltage that holds ``g(q)`` (module docstring).

    Parameters
    ----------
    arm : RigidArm
        The model for ``g(q)``.
    motors : sequence of DCMotor
        The joint motors.
    Kp : float or array (n,)
        Proportional gain, V/rad (> 0).
    Kd : float or array (n,)
        Derivative gain on the measured speed, V*s/rad (>= 0).
    """

    def __init__(self, arm: RigidArm, motors, Kp, Kd):
        arm = _arm(arm, True)
        self._inv = _MotorInverse(arm, motors, arm.n)
        self.Kp = per_joint("Kp", Kp, arm.n, positive=True)
        self.Kd = per_joint("Kd", Kd, arm.n, nonneg=True)
        self._speed = _SpeedEstimate()

    @staticmethod
    def kp_bound(motors, Kd) -> np.ndarray:
        """The largest ``Kp`` (V/rad) with a stable frozen-pose loop at *every* inertia.

        ``Ra (Bm Ra + Kt (Kb + Kd)) / (La Kt)`` per joint: Routh's condition of the
        third-order loop (module docstring) in the limit of a large inertia, which is
        the hardest case (a finite inertia adds ``Bm La`` on the stable side).

        Parameters
        ----------
        motors : sequence of DCMotor
            The joint motors.
        Kd : float or array (n,)
            The derivative gain on the measured speed, V*s/rad (>= 0).

        Returns
        -------
        ndarray (n,)
        """
        motors = motor_sequence(motors)
        Kd = per_joint("Kd", Kd, len(motors), nonneg=True)
        return np.array([m.Ra * (m.Bm * m.Ra + m.Kt * (m.Kb + kd)) / (m.La * m.Kt)
                         for m, kd in zip(motors, Kd, strict=True)])

    def reset(self, n: int) -> None:
        """Start a run.

        Parameters
        ----------
        n : int
            Number of joints.
        """
        self._speed.reset(n)

    def step(self, r, y, dt):
        """Voltages, V.

        Parameters
        ----------
        r, y : array (n,)
            Set point and measured joint angles, rad.
        dt : float
            Sample time, s.
        """
        y = np.asarray(y, dtype=float)
        w = self._speed(y, dt)
        inv = self._inv
        _, _, g = inv.mass_bias(y, np.zeros_like(y))
        return self.Kp * (np.asarray(r, float) - y) - self.Kd * w \
            + inv.p["Ra"] * g / (inv.p["gr"] * inv.p["Kt"])


class ComputedTorque:
    """Inverse dynamics in the loop: ``tau = M(q) a + C q' + g``, ``a = q''_d + Kd e' + Kp e``.

    Parameters
    ----------
    arm : RigidArm
        The model.
    motors : sequence of DCMotor
        The joint motors (their inverse turns ``tau`` into volts).
    wn : float
        Natural frequency of the error dynamics, rad/s (> 0): ``Kp = wn^2``.
    zeta : float
        Damping ratio (> 0): ``Kd = 2 zeta wn``.
    trajectory : lynxlab.trajectory.JointTrajectory, optional
        The planned move (its speed and acceleration); without it the reference is a set
        point (``q'_d = q''_d = 0``).
    """

    def __init__(self, arm: RigidArm, motors, wn: float = 30.0, zeta: float = 1.0,
                 trajectory=None):
        arm = _arm(arm, True)
        self._inv = _MotorInverse(arm, motors, arm.n)
        self.wn = real_scalar("wn", wn, positive=True, unit="rad/s")
        self.zeta = real_scalar("zeta", zeta, positive=True)
        self.trajectory = trajectory
        self._plan = None if trajectory is None else _PlanSamples(trajectory)
        self._speed = _SpeedEstimate()

    def error_poles(self) -> np.ndarray:
        """Poles of ``e'' + Kd e' + Kp e = 0`` (each joint), rad/s."""
        return np.roots([1.0, 2 * self.zeta * self.wn, self.wn ** 2])

    def reset(self, n: int) -> None:
        """Start a run.

        Parameters
        ----------
        n : int
            Number of joints.
        """
        self._speed.reset(n)
        self._inv.reset()
        self._k = 0
        if self.trajectory is None:
            self._plan = None
        elif self._plan is None or self._plan.trajectory is not self.trajectory:
            self._plan = _PlanSamples(self.trajectory)

    def step(self, r, y, dt):
        """Voltages, V.

        Parameters
        ----------
        r, y : array (n,)
            Reference and measured joint angles, rad.
        dt : float
            Sample time, s.
        """
        y = np.asarray(y, dtype=float)
        w = self._speed(y, dt)
        if self.trajectory is None:
            wd = ad = np.zeros_like(y)
        else:
            _, wd, ad = self._plan(self._k, dt)
        self._k += 1
        a = ad + 2 * self.zeta * self.wn * (wd - w) + self.wn ** 2 * (np.asarray(r, float) - y)
        inv = self._inv
        M, h, _ = inv.mass_bias(y, w)
        return inv.volts(M @ a + h, w, a, dt)
