"""Behavioural organisation (§2.2, §3.3, Fig. 7) and grasp decision (§2.4.2)."""

from __future__ import annotations

import numpy as np
import pytest

from grasplab.brains.neurodynamics.behaviour import add_behaviour
from grasplab.brains.neurodynamics.grasp_decision import (
    LIFT,
    SIDE_APPROACH,
    ObjectEstimate,
    add_grasp_decision,
    face_inputs,
    face_normals,
    follow_square_angle,
    grasp_targets,
)
from grasplab.dft import Architecture, Boost, Node, Simulator

DT = 0.02


def _behaviour_sim() -> Simulator:
    arch = Architecture("behaviour")
    # Stand-ins for the estimation read-outs that make the system "ready".
    for name in ("shape/translation_peak", "shape/rotation_peak", "shape/scale_peak", "shape/circle",
                 "shape/square", "shape/oblong"):
        arch.add(Node(name, h=-1.5, self_excitation=0.0))
        arch.add(Boost(f"{name}_drive", 0.0))
        arch.connect(f"{name}_drive", name)
    add_grasp_decision(arch)
    add_behaviour(arch)
    return Simulator(arch, dt=DT)


def test_ecus_run_in_the_papers_order() -> None:
    sim = _behaviour_sim()
    for name in ("shape/translation_peak", "shape/rotation_peak", "shape/scale_peak", "shape/circle"):
        sim.set_input(f"{name}_drive", 3.0)
    sim.set_input("grasp/tall_input", 2.0)
    evidence = {"hand_open": 0.5, "at_approach": 1.5, "contact": 2.5, "lifted": 3.5}  # when each arrives (s)
    onsets: dict[str, float] = {}
    for _ in range(int(5.0 / DT)):
        for key, t in evidence.items():
            sim.set_input(f"behaviour/{key}_evidence", 1.0 if sim.t >= t else 0.0)
        sim.step()
        for node in ("open_hand/intention", "approach/intention", "grasp/intention", "lift/intention",
                     "open_hand/cos", "approach/cos", "grasp/cos", "lift/cos", "grasp/side_cylinder"):
            if node not in onsets and float(sim.output(node)) > 0.5:
                onsets[node] = sim.t
    assert onsets["grasp/side_cylinder"] < onsets["approach/intention"]
    assert onsets["open_hand/intention"] == pytest.approx(onsets["approach/intention"], abs=DT)  # in parallel
    assert onsets["open_hand/cos"] < onsets["approach/cos"] < onsets["grasp/intention"]  # grasp needs both CoS
    assert onsets["grasp/intention"] < onsets["grasp/cos"] < onsets["lift/intention"] < onsets["lift/cos"]
    assert onsets["grasp/intention"] - evidence["at_approach"] < 0.5
    # Each intention is switched off by its CoS and stays off (CoS memory).
    for b in ("open_hand", "approach", "grasp", "lift"):
        assert float(sim.output(f"{b}/intention")) < 0.1, b
        assert float(sim.output(f"{b}/cos_memory")) > 0.9, b


def test_grasp_needs_both_open_hand_and_approach() -> None:
    sim = _behaviour_sim()
    for name in ("shape/translation_peak", "shape/rotation_peak", "shape/scale_peak", "shape/oblong"):
        sim.set_input(f"{name}_drive", 3.0)
    sim.set_input("grasp/low_input", 2.0)
    sim.set_input("behaviour/at_approach_evidence", 1.0)  # hand never reported open
    for _ in range(int(3.0 / DT)):
        sim.step()
    assert float(sim.output("grasp/top")) > 0.9
    assert float(sim.output("approach/cos_memory")) > 0.9
    assert float(sim.output("grasp/intention")) < 0.1


def test_face_nodes_select_the_face_turned_to_the_arm() -> None:
    arch = Architecture("faces")
    arch.add(Boost("square_drive", 3.0))
    arch.add(Node("shape/square", h=-1.5))
    arch.add(Node("shape/circle", h=-1.5))
    arch.add(Node("shape/oblong", h=-1.5))
    arch.connect("square_drive", "shape/square")
    add_grasp_decision(arch)
    sim = Simulator(arch, dt=DT)
    sim.set_input("grasp/tall_input", 2.0)
    angle = np.radians(20.0)
    k = np.array([1.0, -0.2, 0.0])  # from the shoulder toward the object
    for i, v in enumerate(face_inputs(angle, k)):
        sim.set_input(f"grasp/face{i}_input", float(v))
    for _ in range(int(2.0 / DT)):
        sim.step()
    winners = [i for i in range(4) if float(sim.output(f"grasp/face{i}")) > 0.5]
    assert len(winners) == 1
    normal = face_normals(angle)[winners[0]]
    assert normal @ (k / np.linalg.norm(k)) == pytest.approx(-np.max(-(face_normals(angle) @ k / np.linalg.norm(k))))
    # The twin estimates θ + 90° and the 0°/90° wrap keep the face numbering continuous.
    assert follow_square_angle(np.radians(2.0), np.radians(88.0)) == pytest.approx(np.radians(-2.0))
    assert follow_square_angle(np.radians(20.0), np.radians(110.0)) == pytest.approx(np.radians(20.0))
    assert follow_square_angle(None, np.radians(100.0)) == pytest.approx(np.radians(10.0))


def _face_sim() -> Simulator:
    arch = Architecture("faces")
    arch.add(Boost("square_drive", 3.0))
    for shape in ("square", "circle", "oblong"):
        arch.add(Node(f"shape/{shape}", h=-1.5))
    arch.connect("square_drive", "shape/square")
    add_grasp_decision(arch)
    sim = Simulator(arch, dt=DT)
    sim.set_input("grasp/tall_input", 2.0)
    return sim


def _face_winners(sim: Simulator, angle_deg: float, k: np.ndarray, seconds: float) -> list[int]:
    for i, v in enumerate(face_inputs(np.radians(angle_deg), k)):
        sim.set_input(f"grasp/face{i}_input", float(v))
    for _ in range(int(seconds / DT)):
        sim.step()
    return [i for i in range(4) if float(sim.output(f"grasp/face{i}")) > 0.5]


def test_face_choice_keeps_through_jitter_and_follows_a_45_degree_turn() -> None:
    k = np.array([np.cos(np.radians(55.0)), np.sin(np.radians(55.0)), 0.0])  # wrist → object
    sim = _face_sim()
    first = _face_winners(sim, 0.0, k, 2.0)
    assert first == [3]  # the face whose inward normal is 35° from k (the other one is 55° off)
    # Estimation jitter within the pose estimate's stated 5° never flips the choice ...
    for angle in (5.0, -5.0, 3.0):
        assert _face_winners(sim, angle, k, 0.5) == [3]
    # ... but once the cuboid is turned 45°, face 3 is 80° off k and face 2 is 10° off:
    # the decision moves to face 2 (§3.4.3: the grasp follows the rotated object).
    assert _face_winners(sim, 45.0, k, 1.0) == [2]


def test_targets_of_eq_11_to_13_for_a_side_grasp() -> None:
    est = ObjectEstimate(np.array([0.7, 0.1]), 0.0, 0.25, 0.75)
    origin = np.array([0.0, 0.0, 1.05])
    t = grasp_targets(est, origin, np.eye(3), np.array([1.0, 0.0, 0.0]), np.zeros(4))
    d = np.array([0.7, 0.1, 0.0]) / np.linalg.norm([0.7, 0.1])
    assert t.approach[2] == pytest.approx(0.75 + 0.25 * 2 / 3)  # two thirds of the height
    assert np.linalg.norm(t.grasp - t.approach) == pytest.approx(SIDE_APPROACH - 0.01, abs=1e-9)
    assert (t.grasp - t.approach) / np.linalg.norm(t.grasp - t.approach) == pytest.approx(d)
    assert t.rotation[:, 2] == pytest.approx(d)  # hand z toward the object, palm vertical
    assert t.rotation[2, 0] == pytest.approx(0.0, abs=1e-9)
    assert t.lift - t.grasp == pytest.approx([0.0, 0.0, LIFT])
    top = grasp_targets(ObjectEstimate(np.array([0.7, 0.1]), np.radians(30.0), 0.12, 0.75), origin, np.eye(3),
                        np.array([0.0, 0.0, 1.0]), np.zeros(4))
    assert top.rotation[:, 2] == pytest.approx([0.0, 0.0, -1.0])  # palm parallel to the table
    assert abs(top.rotation[:, 0] @ [np.cos(np.radians(30)), np.sin(np.radians(30)), 0.0]) < 1e-9  # closes across
    assert top.approach[:2] == pytest.approx(top.grasp[:2]) and top.approach[2] > top.grasp[2]
