"""Grasp decision (§2.3.2, §2.4.2): grasp type, face selection and target points.

Grasp-decision nodes: ``grasp/top`` (the oblong, low object, from above),
``grasp/side_cylinder`` and ``grasp/side_square`` (tall objects from the side); each
needs its shape node and, for side grasps, the "tall" evidence from the height field.
Four competing face nodes ``grasp/face0..3`` pick the square cuboid's side whose outer
normal best matches a direction k toward the object (their input is n_i · k̂).

The paper takes k from the moving wrist. Here k comes from the wrist where it rests
before the reach: with the moving wrist's k the approach point circles the object as
the hand moves, and on this arm's hollow reach shell (wrist 0.42–0.77 m from the
shoulder) that loop ran into the stretched-arm singularity.

`grasp_targets` evaluates eq. 11 (approach point) and eq. 12 (grasp point) as sums
weighted by the decision nodes, the lift point, and the hand orientation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from grasplab.dft import Architecture, Boost, Node
from grasplab.geometry import frame_from_z_and_x

GRASP_TYPES = ("side_cylinder", "side_square", "top")
TALL_HEIGHT = 0.18  # m: taller objects are grasped from the side (§2.3.2 "sufficient height")
SIDE_APPROACH = 0.19  # m back from the object axis: the open SDH's fingertips 5 cm clear of 7 cm objects
TOP_APPROACH = 0.25  # m above the grasp point: the hanging fingers pass over the 12 cm object
TOP_DEPTH = 0.035  # m below the top face where the TCP closes (palm above, fingers around)
TOP_CLEARANCE = 0.105  # m, lowest TCP height above the table: the open fingertips reach 9 cm past the TCP
SIDE_GRASP_OFFSET = 0.01  # m (eq. 12 d_i): the palm stops short of pushing the object away
SIDE_HEIGHT = 2.0 / 3.0  # of the object height (§2.4.2)
LIFT = 0.20  # m above the grasp point (paper: 50 cm above the table; out of this arm's reach)
# Grasp-type nodes need their shape node *and* the height evidence (−1.5 + 1 + 1 + 0.4
# > 0) and cannot hold themselves on with the height evidence alone (−1.5 + 1 + 0.4 < 0):
# when two shape nodes flicker on together and one loses, its grasp type goes off too
# instead of averaging two approach points in eq. 11. They also inhibit each other, so
# eq. 11's weights settle on one grasp type.
TYPE_SELF_EXCITATION = 0.4
TYPE_INHIBITION = 2.0
# Face competition (input gain 3 · cos of the angle between −n_i and k): a winning
# face stays on while its input is > 0 and a rival comes on once its input exceeds
# 1 + FACE_INHIBITION = 2.2 (within 43° of k); the rival then switches the winner off
# if that one is more than 66° from k (input < 1.2), else both stay on and the more
# active one sets the approach. So a cuboid turned 45° mid-reach hands the approach to
# the face that now looks at the arm instead of dragging the hand around to a face it
# cannot reach (paper 000 §3.4.3), while estimation jitter never flips faces.
FACE_SELF_EXCITATION = 1.0
FACE_INHIBITION = 1.2
UP = np.array([0.0, 0.0, 1.0])
DOWN = -UP


def add_grasp_decision(arch: Architecture) -> None:
    arch.add(Boost("grasp/tall_input", 0.0))
    arch.add(Node("grasp/tall", h=-1.5, self_excitation=1.0))
    arch.connect("grasp/tall_input", "grasp/tall")
    arch.add(Boost("grasp/low_input", 0.0))
    arch.add(Node("grasp/low", h=-1.5, self_excitation=1.0))
    arch.connect("grasp/low_input", "grasp/low")
    pairs = {"side_cylinder": ("shape/circle", "grasp/tall"), "side_square": ("shape/square", "grasp/tall"),
             "top": ("shape/oblong", "grasp/low")}
    for kind, (shape, height) in pairs.items():
        arch.add(Node(f"grasp/{kind}", h=-1.5, self_excitation=TYPE_SELF_EXCITATION))
        arch.connect(shape, f"grasp/{kind}", gain=1.0)
        arch.connect(height, f"grasp/{kind}", gain=1.0)
    for kind in pairs:
        for other in pairs:
            if other != kind:
                arch.connect(f"grasp/{other}", f"grasp/{kind}", gain=-TYPE_INHIBITION)
    for i in range(4):
        arch.add(Boost(f"grasp/face{i}_input", 0.0))
        arch.add(Node(f"grasp/face{i}", h=-2.0, self_excitation=FACE_SELF_EXCITATION))
        arch.connect(f"grasp/face{i}_input", f"grasp/face{i}")
        arch.connect("grasp/side_square", f"grasp/face{i}", gain=1.0)
    for i in range(4):
        for j in range(4):
            if i != j:
                arch.connect(f"grasp/face{j}", f"grasp/face{i}", gain=-FACE_INHIBITION)


def face_normals(angle: float) -> np.ndarray:
    """The four outer side normals (4 × 3) of a square base turned by `angle`."""
    a = angle + np.arange(4) * np.pi / 2.0
    return np.stack([np.cos(a), np.sin(a), np.zeros(4)], axis=1)


def follow_square_angle(previous: float | None, estimate: float) -> float:
    """The square's rotation estimate made continuous over its 90° symmetry: the
    rotation field's twin peaks θ and θ + 90°, and the wrap at 0°/90°, then keep naming
    each face node's face (the change is taken within ±45°)."""
    if previous is None:
        return estimate % (np.pi / 2.0)
    quarter = np.pi / 2.0
    return previous + ((estimate - previous + quarter / 2.0) % quarter - quarter / 2.0)


def face_inputs(angle: float, k: np.ndarray, gain: float = 3.0) -> np.ndarray:
    """Face-node inputs: how well the approach along −n_i matches the direction k from
    the wrist to the object (the inner product of §2.4.2, positive part)."""
    k = np.array([k[0], k[1], 0.0])
    k /= max(np.linalg.norm(k), 1e-9)
    return gain * np.maximum(0.0, -(face_normals(angle) @ k))


@dataclass(frozen=True)
class ObjectEstimate:
    """What the perceptual side hands on to the motor side."""

    xy: np.ndarray  # m, world, base-shape centre on the table
    angle: float  # rad, template rotation estimate
    height: float  # m above the table (height field peak)
    table_z: float  # m, table plane height


def face_approach_pose(est: ObjectEstimate, face: int, R_now: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """TCP approach point and hand rotation (eq. 11) for grasping `face` of a square cuboid."""
    d = -face_normals(est.angle)[face]
    centre_side = np.array([est.xy[0], est.xy[1], est.table_z + SIDE_HEIGHT * est.height])
    return centre_side - SIDE_APPROACH * d, _closest_variant(frame_from_z_and_x(d, np.cross(UP, d)), R_now)


@dataclass(frozen=True)
class GraspTargets:
    approach: np.ndarray  # TCP points (eq. 11, 12) and lift point
    grasp: np.ndarray
    lift: np.ndarray
    rotation: np.ndarray  # hand rotation at the grasp


def _closest_variant(R: np.ndarray, R_now: np.ndarray) -> np.ndarray:
    """R or R turned 180° about its z, whichever needs less wrist rotation: the
    three-finger hand grasps the same either way."""
    flipped = R @ np.diag([-1.0, -1.0, 1.0])
    return R if np.trace(R.T @ R_now) >= np.trace(flipped.T @ R_now) else flipped


def grasp_targets(est: ObjectEstimate, origin: np.ndarray, R_now: np.ndarray, type_weights: np.ndarray,
                  face_weights: np.ndarray) -> GraspTargets:
    """Eq. 11–12 and the lift point; orientation of the best-weighted grasp type."""
    centre_side = np.array([est.xy[0], est.xy[1], est.table_z + SIDE_HEIGHT * est.height])
    k = centre_side - origin
    k[2] = 0.0
    k_hat = k / max(np.linalg.norm(k), 1e-9)
    square_dir = k_hat
    if face_weights.max() > 0.1:  # the most active face node's inward normal
        # Not the weighted sum: two neighbouring faces active together (the hysteresis
        # band) would average to the corner between them.
        square_dir = -face_normals(est.angle)[int(np.argmax(face_weights))]
    directions = {"side_cylinder": k_hat, "side_square": square_dir}
    top_grasp = np.array([est.xy[0], est.xy[1], est.table_z + max(est.height - TOP_DEPTH, TOP_CLEARANCE)])
    approaches, grasps, rotations = [], [], []
    for kind in GRASP_TYPES:
        if kind == "top":
            approaches.append(top_grasp + TOP_APPROACH * UP)
            grasps.append(top_grasp)
            narrow = np.array([-np.sin(est.angle), np.cos(est.angle), 0.0])
            rotations.append(_closest_variant(frame_from_z_and_x(DOWN, narrow), R_now))
        else:
            d = directions[kind]
            approaches.append(centre_side - SIDE_APPROACH * d)
            grasps.append(centre_side - SIDE_GRASP_OFFSET * d)  # eq. 12: d_i short of the object axis
            rotations.append(_closest_variant(frame_from_z_and_x(d, np.cross(UP, d)), R_now))
    w = np.asarray(type_weights, dtype=float)
    w = w / w.sum() if w.sum() > 1e-6 else np.ones(len(w)) / len(w)
    approach = np.einsum("i,ij->j", w, np.array(approaches))  # eq. 11 (normalised weights)
    grasp = np.einsum("i,ij->j", w, np.array(grasps))  # eq. 12
    rotation = rotations[int(np.argmax(w))]
    return GraspTargets(approach, grasp, grasp + LIFT * UP, rotation)
