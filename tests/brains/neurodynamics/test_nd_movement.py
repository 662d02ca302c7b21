"""Movement generation (§2.4.1, eq. 1–9): attractor dynamics of the wrist and hand."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from grasplab.brains.neurodynamics.movement import (
    ArmDynamics,
    MovementParameters,
    wrist_acceleration,
)
from grasplab.control.ik import ArmIK
from grasplab.geometry import frame_from_z_and_x
from grasplab.world.robots import get_robot

M = MovementParameters()
vectors = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).map(np.array)


def test_at_rest_far_away_the_hand_accelerates_straight_at_the_target() -> None:
    a = wrist_acceleration(np.zeros(3), np.zeros(3), np.array([0.5, 0.0, 0.0]), M)
    assert a[1:] == pytest.approx(0.0, abs=1e-9)
    assert a[0] == pytest.approx(M.alpha_vel * M.v_des, rel=1e-3)  # eq. 5 with v = 0 along k


@settings(max_examples=60, deadline=None)
@given(vectors, vectors)
def test_far_from_the_target_the_direction_term_turns_v_toward_k(v: np.ndarray, k: np.ndarray) -> None:
    if np.linalg.norm(v) < 0.05 or np.linalg.norm(k) < 0.05:
        return
    k = k / np.linalg.norm(k) * 0.6  # beyond d_thr: σ ≈ 1
    cos_before = v @ k / (np.linalg.norm(v) * np.linalg.norm(k))
    if cos_before > 0.999 or cos_before < -0.999:
        return
    v2 = v + 1e-3 * wrist_acceleration(np.zeros(3), v, k, M)
    cos_after = v2 @ k / (np.linalg.norm(v2) * np.linalg.norm(k))
    assert cos_after > cos_before  # eq. 2: φ decreases


def test_cruise_speed_is_v_des_and_the_local_law_brings_the_hand_to_rest() -> None:
    g, v, p, dt = np.zeros(3), np.zeros(3), np.array([0.6, 0.2, -0.1]), 0.002
    speeds = []
    for _ in range(int(6.0 / dt)):
        v = v + dt * wrist_acceleration(g, v, p, M)
        g = g + dt * v
        speeds.append(float(np.linalg.norm(v)))
    assert max(speeds) == pytest.approx(M.v_des, rel=0.05)  # eq. 5/7 cap
    assert np.linalg.norm(g - p) < 1e-3 and speeds[-1] < 1e-3  # eq. 6–7 attractor at the target


@pytest.fixture(scope="module")
def lwr() -> tuple[ArmIK, np.ndarray]:
    robot = get_robot("lwr4-sdh")
    return ArmIK(robot, np.array([-0.2, 0.0, 0.45]), 0.0, np.radians(-45.0)), np.array(robot.home_qpos)


def test_joint_space_dynamics_reach_a_side_pregrasp(lwr) -> None:
    """Eq. 8 through J⁺ on A1–A4 and eq. 9 on A5–A7 bring TCP and hand to the target."""
    ik, home = lwr
    arm = ArmDynamics(ik, home, home)
    p = np.array([0.55, -0.05, 0.92])
    d = np.array([1.0, 0.3, 0.0]) / np.linalg.norm([1.0, 0.3, 0.0])
    R = frame_from_z_and_x(d, np.cross([0.0, 0.0, 1.0], d))
    for _ in range(int(5.0 / 0.02)):
        info = arm.step(p, R, 0.02)
    p_tcp, R_tcp = ik.forward(arm.q)
    assert np.linalg.norm(p_tcp - p) < 0.005
    assert np.degrees(np.arccos(np.clip((np.trace(R_tcp.T @ R) - 1) / 2, -1, 1))) < 3.0
    assert info["speed"] < 0.01
    assert np.all(arm.q >= ik._lower) and np.all(arm.q <= ik._upper)


def test_the_wrist_centre_moves_with_a1_to_a4_only(lwr) -> None:
    ik, home = lwr
    arm = ArmDynamics(ik, home, home)
    g0, _, _ = arm.wrist()
    arm.q = home + np.array([0, 0, 0, 0, 0.4, -0.3, 0.7])
    g1, _, _ = arm.wrist()
    assert np.linalg.norm(g1 - g0) < 1e-9


def test_the_forward_model_tells_a_reachable_approach_from_one_out_of_reach(lwr) -> None:
    ik, home = lwr
    arm = ArmDynamics(ik, home, home)
    q0 = arm.q.copy()
    d = np.array([1.0, 0.3, 0.0]) / np.linalg.norm([1.0, 0.3, 0.0])
    R = frame_from_z_and_x(d, np.cross([0.0, 0.0, 1.0], d))
    assert arm.rollout_reaches(np.array([0.55, -0.05, 0.92]), R)  # the pre-grasp reached above
    assert not arm.rollout_reaches(np.array([1.6, -0.05, 0.92]), R)  # 1.8 m from the base: beyond the arm
    assert np.array_equal(arm.q, q0) and not np.any(arm.qd)  # the planned state is untouched
