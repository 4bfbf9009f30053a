"""The torques that keep the held joints still.

Locked joints, and the joints a task leaves unlisted, are welded in the planned model at their values
(:func:`dlcc.robot.load_robot`): the planned dynamics are those of the robot with those joints still,
but their motors must still give the torque that holds them, and a motor holds no more than its stall
torque K1 (at rest the line ``|tau + K2 qd| <= K1`` is ``|tau| <= K1``). That torque is the held
joint's row of the URDF's full model's inverse dynamics, its own rate and acceleration zero::

    tau_h = rnea_full(q, qd, qdd)_h + m_L (J_L^T (a_L - g))_h

(the payload a point mass at the payload frame's origin, as in :mod:`dlcc.dynamics`). The static
capacity at the ends counts it, and the verification checks it along the motion.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .dynamics import carrying, unit_payload_model
from .robot import Robot, full_coordinates, moving_joints
from .urdf import frame_id


class HeldLoads:
    """The held joints' torques along motions of a :class:`Robot`'s planned model.

    Attributes:
        names: The held joints whose motors are bounded (``Robot.held_lines``), in the full model's order.
        K1: Their stall torques.
    """

    def __init__(self, robot: Robot):
        full = robot.full_model
        self.names = [n for n in moving_joints(full) if n in robot.held_lines]
        self.K1 = np.array([robot.held_lines[n].K1 for n in self.names])
        self.rows = np.array([full.joints[full.getJointId(n)].idx_v for n in self.names], dtype=int)
        self.model, self.q_ref = full, robot.full_q.copy()
        fid = frame_id(full, robot.payload_frame)
        self.unit = unit_payload_model(full, fid)  # a 1 kg point at the payload frame, nothing else
        self.unit_data = self.unit.createData()
        frame = full.frames[fid]
        self.payload_joint, self.point = frame.parentJoint, frame.placement.translation.copy()
        self.bare_inertia = full.inertias[frame.parentJoint].copy()
        self.loaded, self.mass = full.copy(), None  # the full model with the payload (_carry)
        self.loaded_data = self.loaded.createData()
        # the planned model's coordinates in the full model's
        self.nv = robot.model.nv
        self.q_from, self.q_to, self.v_from, self.v_to = full_coordinates(robot.model, full)
        full_v = dict(zip(self.v_from, self.v_to))
        self.planned_cols = np.array([full_v[i] for i in robot.vp], dtype=int)  # the planned joints' columns

    def torques(self, Q, V, A, m: float) -> np.ndarray:
        """The held joints' torques (N, h) along the planned model's motion ``Q, V, A`` (N, nq / nv)
        with a payload of ``m`` kg."""
        return self._loaded(*self._full(Q, V, A), m)

    def static(self, q) -> tuple[np.ndarray, np.ndarray]:
        """The held joints' torques to hold the planned model's configuration ``q`` at rest, ``g0 + m_L gL``:
        returns (g0, gL)."""
        zero = np.zeros((1, self.nv))
        bare, load = self._parts(np.asarray(q)[None], zero, zero)
        return bare[0], load[0]

    def torque_linearize(self, dyn, Q, V, A_r, m, flow):
        """The held joints' torques along the motion the planned torques produce and their Jacobians on
        the planned ``(q_p, qd_p, tau_p, m_L)``, as :meth:`dlcc.dynamics.Dynamics.torque_linearize` gives a
        prescribed joint's: through the planned accelerations ``f`` of ``dyn``,
        ``dtau_h/dx = d rnea_h/dx + M_hp df/dx`` and ``dtau_h/dm_L = (J_L^T (a_L - g))_h + M_hp df/dm_L``.

        Args:
            dyn: The planned model's dynamics (its ``_full_accelerations``).
            flow: The planned accelerations along the motion and their Jacobians, (f, fq, fv, ftau, fm)
                (:meth:`dlcc.dynamics.Dynamics.linearize`).

        Returns:
            tau_h (N, h), dtau_dq (N, h, n), dtau_dv (N, h, n), dtau_dtau (N, h, n), dtau_dm (N, h).
        """
        f, fq, fv, ftau, fm = flow
        Qf, Vf, Af = self._full(Q, V, dyn._full_accelerations(f, A_r))
        self._carry(m)
        N, nv = len(Q), self.model.nv
        tau, load = np.empty((N, nv)), np.empty((N, nv))
        dq, dv, M = (np.empty((N, nv, nv)) for _ in range(3))
        for k in range(N):  # Pinocchio per knot; the chain rule is batched below
            dq[k], dv[k], M[k] = pin.computeRNEADerivatives(self.loaded, self.loaded_data, Qf[k], Vf[k], Af[k])
            tau[k] = self.loaded_data.tau  # the derivatives' pass computes the torques too
            load[k] = pin.rnea(self.unit, self.unit_data, Qf[k], Vf[k], Af[k])
        M = np.triu(M) + np.swapaxes(np.triu(M, 1), 1, 2)  # Pinocchio may fill only the upper triangle
        ix = np.ix_(np.arange(N), self.rows, self.planned_cols)
        dq, dv, M = dq[ix], dv[ix], M[ix]
        return (tau[:, self.rows], dq + M @ fq, dv + M @ fv, M @ ftau,
                load[:, self.rows] + np.einsum("khi,ki->kh", M, fm))

    def static_linearize(self, q, m: float):
        """The held joints' torques holding the planned model's configuration ``q`` at rest with ``m`` kg,
        their Jacobian on the planned positions and the share of a unit payload: (g (h,), dg_dq (h, n),
        gL (h,)) (a free end's holding rows, :mod:`dlcc.optimize.endpoints`)."""
        zero = np.zeros((1, self.nv))
        full = self._full(np.asarray(q)[None], zero, zero)
        load = self._unit(*full)[0]
        g = self._loaded(*full, m)[0]  # the loaded model now carries m
        dg = pin.computeGeneralizedGravityDerivatives(self.loaded, self.loaded_data, full[0][0])
        return g, dg[np.ix_(self.rows, self.planned_cols)], load

    def _carry(self, m: float) -> None:
        """The full model carrying ``m`` kg at the payload frame (its copy ``loaded``)."""
        if m != self.mass:
            self.loaded.inertias[self.payload_joint] = carrying(self.bare_inertia, m, self.point)
            self.mass = m

    def _full(self, Q, V, A):
        """The planned model's motion in the full model's coordinates, the held joints still."""
        N = len(Q)
        Qf = np.tile(self.q_ref, (N, 1))
        Qf[:, self.q_to] = np.asarray(Q)[:, self.q_from]
        Vf, Af = np.zeros((N, self.model.nv)), np.zeros((N, self.model.nv))
        Vf[:, self.v_to], Af[:, self.v_to] = np.asarray(V)[:, self.v_from], np.asarray(A)[:, self.v_from]
        return Qf, Vf, Af

    def _parts(self, Q, V, A):
        """The bare robot's and a unit payload's shares of the held joints' torques, (N, h) each."""
        full = self._full(Q, V, A)
        return self._loaded(*full, 0.0), self._unit(*full)

    def _loaded(self, Qf, Vf, Af, m: float) -> np.ndarray:
        """The held joints' torques (N, h) along a motion in the full model's coordinates, carrying ``m`` kg."""
        self._carry(m)
        tau = np.array([pin.rnea(self.loaded, self.loaded_data, q, v, a) for q, v, a in zip(Qf, Vf, Af)])
        return tau.reshape(len(Qf), -1)[:, self.rows]

    def _unit(self, Qf, Vf, Af) -> np.ndarray:
        """A unit payload's share of the held joints' torques (N, h) along a motion in full coordinates."""
        load = np.array([pin.rnea(self.unit, self.unit_data, q, v, a) for q, v, a in zip(Qf, Vf, Af)])
        return load.reshape(len(Qf), -1)[:, self.rows]
