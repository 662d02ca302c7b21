"""Poses and rotations. Quaternions are (w, x, y, z), MuJoCo's order, unit norm.

Thin wrappers over MuJoCo's own quaternion routines so conventions never drift.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from grasplab.errors import InvalidValueError


def vector_norm(q: np.ndarray) -> float:
    """np.linalg.norm(q) to the bit (it is sqrt of the flat dot product), without its ~3 µs
    of dispatch: quaternions are normalised several times per control tick, and IK takes
    three norms per iteration."""
    return math.sqrt(float(np.vdot(q, q)))


def normalize_quat(q: np.ndarray) -> np.ndarray:
    """Unit quaternion with w >= 0 (the stored, sign-normalised form)."""
    q = np.asarray(q, dtype=float)
    n = vector_norm(q)
    if not np.isfinite(n) or n < 1e-12:
        raise InvalidValueError(f"quaternion {q.tolist()} has no direction")
    q = q / n
    return -q if q[0] < 0 else q


def quat_to_mat(q: np.ndarray) -> np.ndarray:
    m = np.empty(9)
    q = np.asarray(q, dtype=float)
    mujoco.mju_quat2Mat(m, q / vector_norm(q))
    return m.reshape(3, 3)


def mat_to_quat(R: np.ndarray) -> np.ndarray:
    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.asarray(R, dtype=float).reshape(9))
    return normalize_quat(q)


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.empty(4)
    mujoco.mju_mulQuat(out, np.asarray(a, dtype=float), np.asarray(b, dtype=float))
    return out


def quat_conj(q: np.ndarray) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    return np.array([q[0], -q[1], -q[2], -q[3]])


def axis_angle_to_quat(axis: np.ndarray, angle: float) -> np.ndarray:
    axis = np.asarray(axis, dtype=float)
    n = np.linalg.norm(axis)
    if n < 1e-12:
        return np.array([1.0, 0.0, 0.0, 0.0])
    s = math.sin(angle / 2.0)
    return np.concatenate([[math.cos(angle / 2.0)], s * axis / n])


def quat_to_axis_angle(q: np.ndarray) -> tuple[np.ndarray, float]:
    """Axis (unit) and angle in [0, pi] of a rotation."""
    q = normalize_quat(q)
    angle = 2.0 * math.atan2(np.linalg.norm(q[1:]), q[0])
    axis = q[1:] / max(np.linalg.norm(q[1:]), 1e-12)
    if np.linalg.norm(q[1:]) < 1e-12:
        axis = np.array([1.0, 0.0, 0.0])
    return axis, angle


def rotation_vector(q: np.ndarray) -> np.ndarray:
    axis, angle = quat_to_axis_angle(q)
    return axis * angle


def quat_angle(a: np.ndarray, b: np.ndarray) -> float:
    """Angle (rad) of the rotation taking a to b, in [0, pi]."""
    d = abs(float(np.dot(normalize_quat(a), normalize_quat(b))))
    return 2.0 * math.acos(min(1.0, d))


def yaw_quat(yaw_deg: float) -> np.ndarray:
    half = math.radians(yaw_deg) / 2.0
    return np.array([math.cos(half), 0.0, 0.0, math.sin(half)])


def rot_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def tilt_from_vertical(q: np.ndarray) -> float:
    """Angle (rad) between a body's z axis and the world's z axis."""
    # min/max, not np.clip: the trial monitor asks this every brain period
    return math.acos(min(max(float(quat_to_mat(q)[2, 2]), -1.0), 1.0))


def frame_from_z_and_x(z_axis: np.ndarray, x_hint: np.ndarray) -> np.ndarray:
    """Rotation whose z column is `z_axis` and whose x column is as close to `x_hint` as possible."""
    z = np.asarray(z_axis, dtype=float)
    z = z / np.linalg.norm(z)
    x = np.asarray(x_hint, dtype=float) - np.dot(x_hint, z) * z
    if np.linalg.norm(x) < 1e-9:
        raise InvalidValueError("x_hint is parallel to z_axis")
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def slerp(q0: np.ndarray, q1: np.ndarray, s: float) -> np.ndarray:
    """Spherical linear interpolation between unit quaternions (shortest arc)."""
    q0, q1 = normalize_quat(q0), normalize_quat(q1)
    d = float(np.dot(q0, q1))
    if d < 0.0:
        q1, d = -q1, -d
    if d > 0.9995:
        return normalize_quat(q0 + s * (q1 - q0))
    theta = math.acos(d)
    return normalize_quat((math.sin((1 - s) * theta) * q0 + math.sin(s * theta) * q1) / math.sin(theta))
