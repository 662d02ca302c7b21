"""Inverse kinematics for a robot's tool site.

IK runs on a robot-only model placed at the robot's base pose, so it never sees the
scene's objects; the trunk and finger joints stay fixed and only the arm moves.

The solver is damped least squares on MuJoCo's site Jacobian with a null-space pull
toward a preferred posture and joint limits enforced by projection: about 1 ms per
solve, no QP solver needed (DESIGN.md proposed mink; see docs/world.md for why not).
"""

from __future__ import annotations

import mujoco
import numpy as np

from grasplab.errors import InvalidValueError, UnreachableTargetError
from grasplab.geometry import mat_to_quat, vector_norm, yaw_quat
from grasplab.world.robots import RobotModel

MAX_STEP = 0.15  # rad: largest joint change per iteration (keeps the linearisation valid)
DAMPING = 1e-2  # Levenberg–Marquardt damping (m, rad), bounds steps near singularities
LIMIT_ZONE = np.radians(15.0)  # rad: inside this of a limit the null space pushes the joint out
LIMIT_GAIN = 0.1  # rate of that push per iteration
GOOD_MARGIN = np.radians(8.0)  # rad: solutions closer than this to a limit are a last resort
RANDOM_STARTS = 24  # extra seeded random starts when no given start yields a good solution
STALL_ITERS = 100  # iterations without a 1 % better error after which a solve gives up
POS_TOL, ROT_TOL, MAX_ITERS = 1e-3, 1e-2, 400  # m, rad, iterations: a full solve's defaults


class ArmIK:
    """Solves world_T_tcp targets for the arm joints of one robot."""

    def __init__(self, robot: RobotModel, base_pos: np.ndarray, base_yaw_deg: float = 0.0,
                 trunk_rad: float = 0.0, posture_gain: float = 0.02) -> None:
        spec = mujoco.MjSpec()
        frame = spec.worldbody.add_frame(pos=base_pos, quat=yaw_quat(base_yaw_deg))
        spec.attach(robot.build(), prefix="ik/", frame=frame)
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self.robot = robot
        arm_ids = [mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, "ik/" + j)
                   for j in robot.arm_joints]
        self._qadr = self.model.jnt_qposadr[arm_ids]
        self._dadr = self.model.jnt_dofadr[arm_ids]
        self._lower = self.model.jnt_range[arm_ids, 0].copy()
        self._upper = self.model.jnt_range[arm_ids, 1].copy()
        for j in robot.trunk_joints:
            jid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, "ik/" + j)
            self.data.qpos[self.model.jnt_qposadr[jid]] = trunk_rad
        self._site = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SITE, "ik/" + robot.tool_site)
        self.posture_gain = posture_gain
        self._jacp = np.zeros((3, self.model.nv))
        self._jacr = np.zeros((3, self.model.nv))

    def forward(self, q_arm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """world_p_tcp and world_R_tcp for arm joints `q_arm`."""
        self.data.qpos[self._qadr] = q_arm
        mujoco.mj_kinematics(self.model, self.data)
        return (self.data.site_xpos[self._site].copy(),
                self.data.site_xmat[self._site].reshape(3, 3).copy())

    def jacobian(self, q_arm: np.ndarray) -> np.ndarray:
        """6×n Jacobian (linear; angular) of the tool site w.r.t. the arm joints; the
        site's pose at `q_arm` is left in `self.data`."""
        self.data.qpos[self._qadr] = q_arm
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)
        mujoco.mj_jacSite(self.model, self.data, self._jacp, self._jacr, self._site)
        return np.vstack([self._jacp[:, self._dadr], self._jacr[:, self._dadr]])

    def solve(self, world_p_tcp: np.ndarray, world_R_tcp: np.ndarray, q_start: np.ndarray,
              q_posture: np.ndarray | None = None, *, pos_tol: float = POS_TOL,
              rot_tol: float = ROT_TOL, max_iters: int = MAX_ITERS) -> np.ndarray:
        """Arm joints that put the TCP at the target; UnreachableTargetError if none found."""
        q, err = self._descend(world_p_tcp, world_R_tcp, q_start, q_posture, pos_tol, rot_tol, max_iters)
        if err is None:
            return q
        raise UnreachableTargetError(
            f"{self.robot.name}: IK did not reach p={np.round(world_p_tcp, 3).tolist()} "
            f"from q={np.round(q_start, 2).tolist()} (residual {_residual(err)})")

    def _descend(self, world_p_tcp: np.ndarray, world_R_tcp: np.ndarray, q_start: np.ndarray,
                 q_posture: np.ndarray | None, pos_tol: float, rot_tol: float,
                 max_iters: int) -> tuple[np.ndarray, np.ndarray | None]:
        """Local solve: (q, None) on reaching the target, else (last q, its 6-D error)."""
        target_p = np.asarray(world_p_tcp, dtype=float)
        target_R = np.asarray(world_R_tcp, dtype=float)
        if not (np.all(np.isfinite(target_p)) and np.all(np.isfinite(target_R))):
            raise InvalidValueError(f"IK target is not finite: p={target_p}, R={target_R}")
        target_q = mat_to_quat(target_R)
        q = np.clip(np.asarray(q_start, dtype=float), self._lower, self._upper)
        posture = q.copy() if q_posture is None else np.asarray(q_posture, dtype=float)
        err = np.zeros(6)
        damping = DAMPING**2 * np.eye(6)
        identity = np.eye(len(q))
        best, best_at = np.inf, 0
        for it in range(max_iters):
            J = self.jacobian(q)
            err[:3] = target_p - self.data.site_xpos[self._site]
            current_R = self.data.site_xmat[self._site].reshape(3, 3)
            local = np.zeros(3)
            mujoco.mju_subQuat(local, target_q, mat_to_quat(current_R))  # in the TCP frame
            err[3:] = current_R @ local  # the Jacobian's angular rows are in the world frame
            # vector_norm: np.linalg.norm's values without its dispatch (a planner runs
            # this loop ~10⁵ times).
            if vector_norm(err[:3]) < pos_tol and vector_norm(err[3:]) < rot_tol:
                return q, None
            # A solve stuck against joint limits stops early instead of running out its
            # iterations (planners try many starts, most of them hopeless).
            size = vector_norm(err)
            if size < 0.99 * best:
                best, best_at = size, it
            elif it - best_at > STALL_ITERS:
                break
            # One factorisation gives both the damped step and the null-space projector.
            X = np.linalg.solve(J @ J.T + damping, np.column_stack([err, J]))
            dq = J.T @ X[:, 0]
            # Null-space pull toward the preferred posture resolves redundancy; joints
            # near a limit are pushed back out (a redundant arm can almost always do so).
            null = identity - J.T @ X[:, 1:]
            dq += null @ (self.posture_gain * (posture - q) + LIMIT_GAIN * self._limit_push(q))
            largest = np.max(np.abs(dq))
            if largest > MAX_STEP:
                dq *= MAX_STEP / largest
            q = np.minimum(np.maximum(q + dq, self._lower), self._upper)  # np.clip, less its overhead
        return q, err

    def _limit_push(self, q: np.ndarray) -> np.ndarray:
        """Per joint, how far (rad) it is inside LIMIT_ZONE of a limit, signed away from it."""
        return (np.maximum(0.0, self._lower + LIMIT_ZONE - q)
                - np.maximum(0.0, q - (self._upper - LIMIT_ZONE)))

    def limit_margin(self, q_arm: np.ndarray) -> float:
        """Smallest distance (rad) of any arm joint to its nearer limit."""
        q = np.asarray(q_arm, dtype=float)
        return float(np.min(np.minimum(q - self._lower, self._upper - q)))

    def solve_from_any(self, world_p_tcp: np.ndarray, world_R_tcp: np.ndarray,
                       starts: list[np.ndarray], q_posture: np.ndarray | None = None) -> np.ndarray:
        """Try each start in turn (local IK can stall at joint limits).

        The first solution at least GOOD_MARGIN inside the joint limits wins; if no start
        gives one, seeded random starts are tried too, and failing those the solution
        farthest from the limits is returned. When no start reaches the target the error
        names the nearest miss over all starts (not the last start's, which would be one of
        the random ones and say nothing about where the arm is).
        """
        fallback: tuple[float, np.ndarray] | None = None
        miss: np.ndarray | None = None
        rng = np.random.default_rng(0)  # fixed seed: the same target always gets the same answer
        randoms = (rng.uniform(self._lower * 0.9, self._upper * 0.9) for _ in range(RANDOM_STARTS))
        for q0 in [*starts, *randoms]:
            q, err = self._descend(world_p_tcp, world_R_tcp, q0, q_posture, POS_TOL, ROT_TOL, MAX_ITERS)
            if err is not None:
                if miss is None or np.linalg.norm(err) < np.linalg.norm(miss):
                    miss = err
                continue
            margin = self.limit_margin(q)
            if margin >= GOOD_MARGIN:
                return q
            if fallback is None or margin > fallback[0]:
                fallback = (margin, q)
        if fallback is not None:
            return fallback[1]
        assert miss is not None
        tool_z = np.asarray(world_R_tcp, dtype=float)[:, 2]
        raise UnreachableTargetError(
            f"{self.robot.name}: no IK solution for p={np.round(world_p_tcp, 3).tolist()} with the "
            f"tool's z along {np.round(tool_z, 2).tolist()} from {len(starts)} given start(s)"
            + (f" (the first q={np.round(starts[0], 2).tolist()})" if starts else "")
            + f" and {RANDOM_STARTS} random ones; "
            f"nearest miss {_residual(miss)}")


def _residual(err: np.ndarray) -> str:
    return f"{np.linalg.norm(err[:3]) * 1000:.1f} mm, {np.degrees(np.linalg.norm(err[3:])):.1f} deg"
