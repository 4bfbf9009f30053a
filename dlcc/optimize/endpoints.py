"""The rest conditions at the two ends of the motion, as LP rows on ``dX_0`` and ``dX_m``.

A *fixed* end is a state in joint space: the start's ``dX_0 = 0`` (eq 28), the goal's
``|X(m) - X_f| <= e`` (eq 32-33). A *free* end is a pose of the payload frame at rest
(:class:`dlcc.kinematics.PoseTarget`): its configuration is a decision variable, tied to the
pose by the linearized forward kinematics, ``|r(q) + G dq| <= e``, with zero velocity; the
planned joints it holds are rows of ``r`` too, like a fixed end's (at the start, held exactly). IK gives
only the initial guess; the optimizer picks the configuration, and the static capacity there
(the final constraint of section 4) becomes linearized holding-torque rows
``|g(q, m_L) + dg/dq dq + gL dm_L| <= K1`` in place of a fixed bound on m_L.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pinocchio as pin

from ..trajectory import Trajectory


class EndConditions:
    """Rows of the start and goal conditions of one :class:`dlcc.problem.Problem`.

    The residual stacks, in order: the free start's pose rows, then the goal's rows (a free
    goal's pose rows and its n velocities, or a fixed goal's 2n state errors).
    """

    def __init__(self, problem):
        self.problem = problem
        self.robot = problem.robot
        self.n = self.robot.n
        self.start = problem.targets.get("start")
        self.goal = problem.targets.get("goal")

    @property
    def free(self) -> bool:
        return self.start is not None or self.goal is not None

    @property
    def size(self) -> int:
        start = self.start.rows if self.start is not None else 0
        goal = self.goal.rows + self.n if self.goal is not None else 2 * self.n
        return start + goal

    def fixed_start(self) -> np.ndarray:
        """Indices of ``dX_0`` held at zero: the whole start state, or, when free, its velocities and
        the positions of the joints it holds."""
        if self.start is None:
            return np.arange(2 * self.n)
        held = [self.robot.planned.index(j) for j in self.start.held]
        return np.r_[np.array(held, dtype=int), np.arange(self.n, 2 * self.n)]

    def labels(self) -> list[tuple[str, str]]:
        """What each residual row measures: (joint or axis name, kind), for messages."""
        pose = lambda target, where: [(f"payload frame {a}", f"{where} position") for a in
                                      np.array(["x", "y", "z"])[target.axes]] + \
            [(f"payload frame rotation {a}", f"{where} orientation") for a in "xyz"][: target.turns] + \
            [(j, "position") for j in target.held]
        out = pose(self.start, "start") if self.start is not None else []
        if self.goal is not None:
            return out + pose(self.goal, "goal") + [(n, "velocity") for n in self.robot.planned]
        return out + [(n, "position") for n in self.robot.planned] + [(n, "velocity") for n in self.robot.planned]

    def weights(self, W) -> np.ndarray:
        """W of eq 46 per row: a list of 2n applies to a fixed goal's rows; free rows take its largest."""
        W = np.asarray(W, float)
        if W.ndim == 0:
            return np.full(self.size, float(W))
        w = np.full(self.size, W.max())
        if self.goal is None:
            w[-2 * self.n:] = W
        return w

    def linearize(self, traj: Trajectory):
        """The residual (size,) at ``traj`` and its Jacobians G0, Gm (size, 2n) on dX_0 and dX_m."""
        n, vp, model = self.n, self.robot.vp, self.robot.model
        r, G0, Gm = [], [], []
        if self.start is not None:
            rs, Js = self.start.residual_and_jacobian(self.robot, traj.Q[0])
            r.append(rs)
            G0.append(np.hstack([Js[:, vp], np.zeros((len(rs), n))]))
            Gm.append(np.zeros((len(rs), 2 * n)))
        if self.goal is not None:
            rg, Jg = self.goal.residual_and_jacobian(self.robot, traj.Q[-1])
            r += [rg, traj.V[-1, vp]]
            Gm.append(np.block([[Jg[:, vp], np.zeros((len(rg), n))], [np.zeros((n, n)), np.eye(n)]]))
        else:
            dq = pin.difference(model, self.problem.q_goal, traj.Q[-1])[vp]
            r += [dq, traj.V[-1, vp]]
            Gm.append(np.eye(2 * n))
        G0.append(np.zeros((len(Gm[-1]), 2 * n)))
        return np.concatenate(r), np.vstack(G0), np.vstack(Gm)

    def residual(self, traj: Trajectory) -> np.ndarray:
        return self.linearize(traj)[0]

    def holding_rows(self, traj: Trajectory):
        """The static torques of the bounded joints, then the held ones, at each free end, linearized.

        Returns:
            A list of (knot, g (b,), dg_dq (b, n), gL (b,), K1 (b,)) over the b bounded and held joints:
            ``g + dg_dq dq_knot + gL dm`` is the torque that holds the end configuration at rest
            with the payload m_L + dm, and K1 its bound.
        """
        dyn, robot, names = self.problem.dynamics, self.robot, self.problem.bounded
        vb = np.array([robot.v_index(j) for j in names], dtype=int)
        K1 = robot.K1(names)
        rows = []
        for knot, target in ((0, self.start), (len(traj.Q) - 1, self.goal)):
            if target is None:
                continue
            q = traj.Q[knot]
            g0, gL = dyn.static_torques(q)
            dyn.set_payload(traj.mass)
            dg = pin.computeGeneralizedGravityDerivatives(dyn.model, dyn.data, q)
            row = ((g0 + traj.mass * gL)[vb], dg[np.ix_(vb, robot.vp)], gL[vb], K1)
            if dyn.held is not None:  # the held joints' motors hold the end too (dlcc.held)
                row = tuple(np.concatenate(pair) for pair in zip(row, (*dyn.held.static_linearize(q, traj.mass),
                                                                      dyn.held.K1)))
            rows.append((knot, *row))
        return rows

    def corrected_bounds(self, bounds, candidate: Trajectory, x: np.ndarray, layout):
        """The step's bounds for a second-order correction: each nonlinear end row's constant
        becomes what the row really leaves at ``candidate`` minus its linear part at step ``x``."""
        nx, m = layout.nx, layout.m
        dX0, dXm = x[layout.X: layout.X + nx], x[layout.X + m * nx: layout.X + (m + 1) * nx]
        G0, Gm = bounds.end_jacobian
        end_error = self.residual(candidate) - G0 @ dX0 - Gm @ dXm
        dm = x[layout.mass]
        holding = [(knot, g - dg @ x[layout.X + knot * nx: layout.X + knot * nx + self.n] - gL * dm, dg, gL, K1)
                   for (knot, _, dg, gL, K1), (_, g, *_) in zip(bounds.holding, self.holding_rows(candidate))]
        return replace(bounds, end_error=end_error, holding=holding)
