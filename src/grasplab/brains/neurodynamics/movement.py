"""Movement generation (§2.4.1): attractor dynamics of the wrist, orientation, hand.

Wrist position (eq. 1–8, after Reimann et al. 2011): the planned Cartesian wrist
velocity v turns toward the target direction k (eq. 1–4), its speed relaxes to v_des
(eq. 5), and near the target a local safe law takes over (eq. 6–7); the sigmoid
σ(|k| − d_thr) blends the two regimes (eq. 8). The resulting Cartesian accelerations
go through the pseudo-inverse of the wrist-position Jacobian (the wrist point — A6 —
moves with A1–A4 only) into joint accelerations, which are integrated into the
planned joint state that the arm's servos track.

Orientation (eq. 9): the three distal joints A5–A7 follow second-order attractors to
the joint angles that give the desired hand rotation for the current A1–A4.

Hand (eq. 10) is `HandController`'s first-order dynamics toward
w_grasp θ_closed + w_approach θ_open (set by the brain from the ECU activations).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from grasplab.control.ik import ArmIK

WRIST_BODY = "link6"  # A6 sits on the A5 and A7 axes: the spherical-wrist centre


@dataclass(frozen=True)
class MovementParameters:
    # The paper gives the form of eq. 1–9 but no values; these are chosen for the
    # LWR4's speed (≤ 0.25 m/s, the paper's "safety measure" cap) and a 20 ms step.
    alpha_dir: float = 6.0  # 1/s, eq. 2
    alpha_vel: float = 6.0  # 1/s, eq. 5
    v_des: float = 0.22  # m/s, eq. 5 and 7
    alpha_pos: float = 8.0  # 1/s, eq. 7
    beta_pos: float = 2.5  # 1/s, eq. 6: v_local = β (p − g); 0.22 m/s from 9 cm in
    d_thr: float = 0.09  # m, eq. 8: switch to the local law
    sigmoid_slope: float = 80.0  # 1/m, eq. 8's σ
    alpha_rot: float = 10.0  # 1/s, eq. 9
    beta_rot: float = 3.0  # 1/s, eq. 9
    posture_gain: float = 1.0  # 1/s² null-space pull of A1–A4 toward home (paper: none)
    joint_speed_limit: float = 1.2  # rad/s, planned joint speeds are clipped here
    limit_margin: float = 0.05  # rad kept from each joint limit


def logistic(x: float, slope: float) -> float:
    return float(0.5 + 0.5 * np.tanh(0.5 * slope * x))


def wrist_acceleration(g: np.ndarray, v: np.ndarray, p: np.ndarray, m: MovementParameters) -> np.ndarray:
    """Eq. 1–8 in Cartesian space: the planned rate of change of the wrist velocity."""
    k = p - g
    dist = float(np.linalg.norm(k))
    speed = float(np.linalg.norm(v))
    k_hat = k / dist if dist > 1e-9 else np.zeros(3)
    v_hat = v / speed if speed > 1e-6 else k_hat  # at rest the movement starts toward k
    f_dir = np.zeros(3)
    if speed > 1e-6 and dist > 1e-9:
        phi = float(np.arccos(np.clip(np.dot(v_hat, k_hat), -1.0, 1.0)))  # eq. 1
        axis = np.cross(np.cross(k, v), v)  # eq. 3
        n = float(np.linalg.norm(axis))
        if n > 1e-12:
            v_perp = speed * axis / n
            phi_dot = -m.alpha_dir * phi  # eq. 2
            phi_dot_dev = speed * np.sin(phi) / dist  # the target's bearing turning as the hand moves
            f_dir = v_perp * (phi_dot - phi_dot_dev)  # eq. 4
    f_vel = v_hat * (-m.alpha_vel * (speed - m.v_des))  # eq. 5
    v_local = -m.beta_pos * (g - p)  # eq. 6
    n_local = float(np.linalg.norm(v_local))
    target_v = min(n_local, m.v_des) * v_local / n_local if n_local > 1e-9 else np.zeros(3)
    f_pos = -m.alpha_pos * (v - target_v)  # eq. 7
    w = logistic(dist - m.d_thr, m.sigmoid_slope)  # eq. 8
    return w * (f_dir + f_vel) + (1.0 - w) * f_pos


class ArmDynamics:
    """The planned joint state (q, q̇) of the 7-DoF arm driven by eq. 1–9."""

    def __init__(self, ik: ArmIK, q0: np.ndarray, q_home: np.ndarray,
                 m: MovementParameters = MovementParameters()) -> None:
        self.ik, self.m = ik, m
        self.q = np.array(q0, dtype=float)
        self.qd = np.zeros_like(self.q)
        self.q_home = np.array(q_home, dtype=float)
        self.lower = ik._lower + m.limit_margin
        self.upper = ik._upper - m.limit_margin
        self._wrist = mujoco.mj_name2id(ik.model, mujoco.mjtObj.mjOBJ_BODY, "ik/" + WRIST_BODY)
        self._jacp = np.zeros((3, ik.model.nv))
        self._jacr = np.zeros((3, ik.model.nv))
        p_tcp, R_tcp = ik.forward(self.q)
        # The wrist centre is fixed in the hand frame: tcp_p_wrist.
        self.tcp_p_wrist = R_tcp.T @ (ik.data.xpos[self._wrist] - p_tcp)

    def wrist(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(wrist position, tcp rotation, 3×4 wrist-position Jacobian of A1–A4) at q."""
        _, R = self.ik.forward(self.q)
        mujoco.mj_comPos(self.ik.model, self.ik.data)
        g = self.ik.data.xpos[self._wrist].copy()
        mujoco.mj_jacBody(self.ik.model, self.ik.data, self._jacp, self._jacr, self._wrist)
        return g, R, self._jacp[:, self.ik._dadr[:4]].copy()

    def wrist_target(self, p_tcp: np.ndarray, R_tcp: np.ndarray) -> np.ndarray:
        return p_tcp + R_tcp @ self.tcp_p_wrist

    def distal_target(self, R_des: np.ndarray, iterations: int = 8) -> np.ndarray:
        """A5–A7 angles giving hand rotation R_des with A1–A4 as they are (Newton on
        the rotation error over the three distal columns of the rotational Jacobian)."""
        q = self.q.copy()
        for _ in range(iterations):
            _, R = self.ik.forward(q)
            err = _rotation_error(R, R_des)
            if np.linalg.norm(err) < 1e-4:
                break
            mujoco.mj_comPos(self.ik.model, self.ik.data)
            mujoco.mj_jacSite(self.ik.model, self.ik.data, self._jacp, self._jacr, self.ik._site)
            Jr = self._jacr[:, self.ik._dadr[4:]]
            q[4:] += np.linalg.lstsq(Jr, err, rcond=1e-3)[0]
            q[4:] = np.clip(q[4:], self.lower[4:], self.upper[4:])
        return q[4:]

    def step(self, p_tcp: np.ndarray, R_tcp: np.ndarray, dt: float) -> dict[str, float]:
        """Advance the planned state by dt toward the TCP target (p_tcp, R_tcp)."""
        m = self.m
        g, R, J = self.wrist()
        target = self.wrist_target(p_tcp, R_tcp)
        v = J @ self.qd[:4]
        a = wrist_acceleration(g, v, target, m)
        J_pinv = np.linalg.pinv(J, rcond=1e-3)
        null = np.eye(4) - J_pinv @ J
        posture = m.posture_gain * (self.q_home[:4] - self.q[:4]) - 2.0 * self.qd[:4]
        qdd = np.zeros(7)
        qdd[:4] = J_pinv @ a + null @ posture
        theta_des = self.distal_target(R_tcp)
        qdd[4:] = -m.alpha_rot * (self.qd[4:] + m.beta_rot * (self.q[4:] - theta_des))  # eq. 9
        self.qd = np.clip(self.qd + qdd * dt, -m.joint_speed_limit, m.joint_speed_limit)
        q_new = self.q + self.qd * dt
        clipped = np.clip(q_new, self.lower, self.upper)
        self.qd[clipped != q_new] = 0.0
        self.q = clipped
        return {"distance": float(np.linalg.norm(target - g)),
                "rotation_error": float(np.linalg.norm(_rotation_error(R, R_tcp))),
                "speed": float(np.linalg.norm(v))}


    def rollout_reaches(self, p_tcp: np.ndarray, R_tcp: np.ndarray, horizon: float = 4.0,
                        dt: float = 0.04, tolerance: float = 0.02) -> bool:
        """Forward model: would the dynamics, run from the current planned state, bring
        the wrist to (p_tcp, R_tcp) within `horizon` seconds without any joint being
        held at its limit? The state is restored afterwards."""
        q, qd = self.q.copy(), self.qd.copy()
        try:
            for _ in range(int(horizon / dt)):
                info = self.step(p_tcp, R_tcp, dt)
                if info["distance"] < tolerance and info["rotation_error"] < 0.1:
                    return True
            return False
        finally:
            self.q, self.qd = q, qd


def _rotation_error(R: np.ndarray, R_des: np.ndarray) -> np.ndarray:
    """World-frame rotation vector taking R to R_des."""
    E = R_des @ R.T
    angle = np.arccos(np.clip((np.trace(E) - 1.0) / 2.0, -1.0, 1.0))
    if angle < 1e-9:
        return np.zeros(3)
    axis = np.array([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]])
    s = np.linalg.norm(axis)
    if s < 1e-9:  # 180°: any axis from the symmetric part
        _, V = np.linalg.eigh((E + E.T) / 2.0)
        return angle * V[:, -1]
    return angle * axis / s
