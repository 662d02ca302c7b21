"""The imprecise-computation runtime measured: quality against budget, deadline misses
under CPU load, and the tradeoff map the deadline planner reads (paper 002 §5.3, §7.3).

Scenes: one paper-002 object at a seeded place in Dreamer's reach; the Kinect depth
image is taken before the clock starts (sensing is not part of the computation) and
the supervisor's click lands a few seeded pixels off the object's centre. Each grasp
computation runs with deadline = declared mandatory worst case + budget, once idle
and once with `load_workers` busy-loop processes started (and stopped) here. Quality
is the ground-truth error of the object position the grasp was planned for.

The map combines two measured rates, assumed independent: the reach study's share of
trials within REACH_TOLERANCE of D* at completion time T, and this study's share of
grasp poses planned within POSE_TOLERANCE of the object at budget B. Its checkpoint is
the stand-in pose source.

`source="network"` runs the same study with a trained NEAT network as the pose source
(`network_pose_source`: the network's pose, then local search on the simulated grasp
quality), on scenes of the network's training object with the body at S* (the arm out
of the Kinect's view) and budgets up to a second. Its quality is the best candidate's
simulated epsilon; its `object_error` is that of the bounding box's table point, which
the search does not move.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from grasplab.atomic import write_bytes_atomic
from grasplab.brains.neuroevolution.network import GraspNetwork
from grasplab.control.wbc.model import WbcModel
from grasplab.errors import ConfigError
from grasplab.experiments.schema import ResultFile, package_versions
from grasplab.perception.pointcloud import CAMERA_T_OPTICAL, project_points
from grasplab.realtime.anytime import DEFAULT_GUARD_S, calibrate_guard, run_anytime
from grasplab.realtime.grasp_pose import (
    DepthCentroidStandIn,
    GraspObservation,
    GraspPoseSource,
    grasp_task,
)
from grasplab.realtime.motion_plan import ready_posture
from grasplab.realtime.network_pose_source import NetworkPoseSource
from grasplab.realtime.planner import MapEntry, TradeoffMap
from grasplab.realtime.tracking import REACH_TOLERANCE
from grasplab.tasks.scenes import table_scene
from grasplab.world.cameras import RGBDCamera
from grasplab.world.scene import ObjectPlacement
from grasplab.world.sim import World

POSE_TOLERANCE = 0.01  # m: object-position error the open Meka hand still closes around
BUDGETS_MS = (0.0, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0)
NETWORK_BUDGETS_MS = (0.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0)  # one simulated grasp ≈ 15 ms
DEFAULT_NETWORK = Path("results/neat-networks/neat-cylinder-bbox.json")
SOURCES = ("stand-in", "network")
OBJECTS = ("neat-cylinder", "neat-cube-6cm", "neat-sphere-4cm", "neat-mug")
PLACES = ((0.36, 0.42), (-0.12, 0.08))  # x, y ranges on the table within Dreamer's reach
CLICK_JITTER_PX = 3.0
WCET_MARGIN = 1.5  # declared mandatory worst case = margin × the slowest calibration run
BACKGROUND_WAIT_S = 5.0  # s: longest wait for a cut increment (one simulated grasp) to end


@dataclass(frozen=True)
class _Scene:
    world: World
    obs: GraspObservation
    object_p: np.ndarray
    source: GraspPoseSource


def _scenes(n: int, rng: np.random.Generator, network: GraspNetwork | None = None,
            network_name: str = "network") -> list[_Scene]:
    """Seeded scenes; with a `network`, of its training object and with it as the source."""
    objects = OBJECTS if network is None else (network.metadata["target"],)
    scenes = []
    for i in range(n):
        model = objects[i % len(objects)]
        xy = (float(rng.uniform(*PLACES[0])), float(rng.uniform(*PLACES[1])))
        world = World(table_scene("dreamer", [ObjectPlacement(name="target", model=model, position=xy,
                                                              yaw_deg=float(rng.uniform(0, 90)))]))
        world.step(50)  # let it settle on the table
        if network is not None:  # the arm out of the Kinect's view, as the network was trained
            ready_posture(world, WbcModel.dreamer(world.model))
        mujoco.mj_forward(world.model, world.data)
        with RGBDCamera(world.model, world.data, "kinect", shadows=False) as camera:
            frame = camera.capture()
        p_obj, _ = world.object_pose("target")
        optical = np.linalg.inv(frame.world_T_camera @ CAMERA_T_OPTICAL) @ np.r_[p_obj, 1.0]
        u, v = project_points(optical[None, :3], frame.intrinsics)[0] + rng.normal(0, CLICK_JITTER_PX, 2)
        obs = GraspObservation(frame, (round(v), round(u)), world.object("target").model,
                               world.scene.table.height)
        source: GraspPoseSource
        if network is None:
            source = DepthCentroidStandIn(world.robot.tool_pose(world.data)[1])
        else:
            source = NetworkPoseSource.sense(world, network, "target", int(rng.integers(2**31)),
                                             name=network_name)
        scenes.append(_Scene(world, obs, p_obj, source))
    return scenes


def _task(scene: _Scene, wcet: float):
    wm = WbcModel.dreamer(scene.world.model)
    return grasp_task(scene.source, scene.obs, wm, scene.world.data, wcet)


def calibrate_mandatory(scenes: list[_Scene], runs: int = 5) -> float:
    """Declared worst case of the mandatory part: WCET_MARGIN × the slowest measured run."""
    worst = 0.0
    for scene in scenes:
        task = _task(scene, 0.0)
        for _ in range(runs):
            start = time.perf_counter()
            task.mandatory()
            worst = max(worst, time.perf_counter() - start)
    return WCET_MARGIN * worst


def _start_load(workers: int, seconds: float) -> list[subprocess.Popen]:
    """Busy-loop processes that end by themselves after `seconds` (and are killed after use)."""
    code = f"import time\nend = time.time() + {seconds}\nwhile time.time() < end: pass\n"
    return [subprocess.Popen([sys.executable, "-c", code]) for _ in range(workers)]


def _stop_load(processes: list[subprocess.Popen]) -> None:
    for p in processes:
        p.kill()
        p.wait()


def _phase(scenes: list[_Scene], wcet: float, budgets_ms: tuple[float, ...],
           repeats: int, guard: float) -> list[dict[str, Any]]:
    records = []
    for budget in budgets_ms:
        for index, scene in enumerate(scenes):
            task = _task(scene, wcet)
            for _ in range(repeats):
                r = run_anytime(task, wcet + guard + budget / 1e3, guard_s=guard)
                r.wait_background(BACKGROUND_WAIT_S)  # the next run is timed on a CPU of its own
                error = float(np.linalg.norm(r.best.value.object_p[:2] - scene.object_p[:2]))
                records.append({"budget_ms": budget, "scene": index, "met_deadline": r.met_deadline,
                                "mandatory_overrun": r.mandatory_overrun,
                                "lateness_ms": r.lateness_s * 1e3, "elapsed_ms": r.elapsed_s * 1e3,
                                "deadline_ms": r.deadline_s * 1e3, "stage": r.best.stage,
                                "increments": r.increments, "object_error": error,
                                "quality": r.best.quality,
                                "reachable": r.best.value.reachable})
    return records


def _summary(records: list[dict[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {"miss_rate": float(np.mean([not r["met_deadline"] for r in records])),
                           "mandatory_overruns": int(sum(r["mandatory_overrun"] for r in records)),
                           "n": len(records), "max_lateness_ms": max(r["lateness_ms"] for r in records),
                           "by_budget": {}}
    for b in sorted({r["budget_ms"] for r in records}):
        rs = [r for r in records if r["budget_ms"] == b]
        out["by_budget"][f"{b:g}"] = {
            "miss_rate": float(np.mean([not r["met_deadline"] for r in rs])),
            "object_error_mean": float(np.mean([r["object_error"] for r in rs])),
            "quality_mean": float(np.mean([r["quality"] for r in rs])),
            "quality_positive": float(np.mean([r["quality"] > 0 for r in rs])),  # network: force closure
            "pose_success": float(np.mean([r["object_error"] <= POSE_TOLERANCE for r in rs])),
            "mean_increments": float(np.mean([r["increments"] for r in rs]))}
    return out


def run_anytime_study(out: Path, *, n_scenes: int = 8, repeats: int = 3, seed: int = 0,
                      load_workers: int = 2, budgets_ms: tuple[float, ...] | None = None,
                      source: str = "stand-in", network_path: Path = DEFAULT_NETWORK) -> dict[str, Any]:
    if source not in SOURCES:
        raise ConfigError(f"pose source must be one of {', '.join(SOURCES)}, got {source!r}")
    network = GraspNetwork.load(network_path) if source == "network" else None
    if network is not None and network.metadata.get("target") is None:
        raise ConfigError(f"network {network_path} does not name its training object (metadata 'target')")
    source_name = f"network:{Path(network_path).stem}" if network else DepthCentroidStandIn.name
    if budgets_ms is None:
        budgets_ms = NETWORK_BUDGETS_MS if network else BUDGETS_MS
    rng = np.random.default_rng(seed)
    scenes = _scenes(n_scenes, rng, network, source_name)
    wcet = calibrate_mandatory(scenes)
    guards = {"idle": calibrate_guard()}
    idle = _phase(scenes, wcet, budgets_ms, repeats, DEFAULT_GUARD_S)
    idle_guarded = _phase(scenes, wcet, budgets_ms, repeats, guards["idle"])
    expected = 2.0 * sum(r["deadline_ms"] for r in idle) / 1e3
    load = _start_load(load_workers, seconds=3.0 * expected + 30.0)
    try:
        time.sleep(0.5)  # let the load start
        guards["cpu_load"] = calibrate_guard()
        loaded = _phase(scenes, wcet, budgets_ms, repeats, DEFAULT_GUARD_S)
        loaded_guarded = _phase(scenes, wcet, budgets_ms, repeats, guards["cpu_load"])
    finally:
        _stop_load(load)
    result = {"schema": "grasplab.anytime-study/1", "seed": seed, "versions": package_versions(),
              "config": {"n_scenes": n_scenes, "repeats": repeats, "load_workers": load_workers,
                         "budgets_ms": list(budgets_ms), "guard_ms": DEFAULT_GUARD_S * 1e3,
                         "pose_tolerance_m": POSE_TOLERANCE, "pose_source": source_name,
                         "source": source, **({"network": str(network_path)} if network else {})},
              "mandatory_wcet_ms": wcet * 1e3,
              "calibrated_guard_ms": {k: v * 1e3 for k, v in guards.items()},
              "summary": {"idle": _summary(idle), "cpu_load": _summary(loaded),
                          "idle_calibrated_guard": _summary(idle_guarded),
                          "cpu_load_calibrated_guard": _summary(loaded_guarded)},
              "records": {"idle": idle, "cpu_load": loaded, "idle_calibrated_guard": idle_guarded,
                          "cpu_load_calibrated_guard": loaded_guarded}}
    write_bytes_atomic(out, (json.dumps(result, indent=1) + "\n").encode())
    return result


def tradeoff_map(completion: ResultFile, anytime: dict[str, Any]) -> TradeoffMap:
    """The stand-in's map: P(reach ≤ tolerance | T) × P(pose ≤ tolerance | budget)."""
    if anytime["config"].get("source", "stand-in") != "stand-in":
        raise ConfigError("the tradeoff map reads the stand-in's pose success; this anytime study "
                          f"used pose source {anytime['config']['pose_source']}")
    by_time: dict[float, list[bool]] = {}
    for t in completion.trials:
        if "error_at_deadline" in t.metrics:
            by_time.setdefault(t.condition["completion_time"], []).append(
                t.metrics["error_at_deadline"] <= REACH_TOLERANCE)
    entries = []
    for budget, row in anytime["summary"]["idle"]["by_budget"].items():
        for T, reached in sorted(by_time.items()):
            entries.append(MapEntry(checkpoint=anytime["config"]["pose_source"], training_minutes=0.0,
                                    completion_time_s=T, optional_budget_s=float(budget) / 1e3,
                                    success_rate=float(np.mean(reached)) * row["pose_success"],
                                    n_trials=len(reached)))
    return TradeoffMap(tuple(entries), mandatory_s=anytime["mandatory_wcet_ms"] / 1e3,
                       source=f"{completion.experiment} (seed {completion.seed}) × anytime study "
                              f"(seed {anytime['seed']}); pose source {anytime['config']['pose_source']}")


def anytime_plot(result: dict[str, Any], path: Path) -> Path:
    import io

    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 3.4), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2)
    network = result["config"].get("source") == "network"
    for phase, style in (("idle", "o-"), ("cpu_load", "s--"), ("cpu_load_calibrated_guard", "^:")):
        rows = result["summary"][phase]["by_budget"]
        b = [float(k) for k in rows]
        quality = ([rows[k]["quality_mean"] for k in rows] if network
                   else [rows[k]["object_error_mean"] * 1e3 for k in rows])
        ax1.plot(b, quality, style, label=phase)
        ax2.plot(b, [100 * rows[k]["miss_rate"] for k in rows], style, label=phase)
    ax1.set_xlabel("optional budget (ms)")
    ax1.set_ylabel("mean grasp quality ε (best candidate)" if network else "object position error (mm)")
    ax1.set_title("quality against budget")
    ax2.set_xlabel("optional budget (ms)")
    ax2.set_ylabel("deadline misses (%)")
    ax2.set_title(f"misses ({result['config']['load_workers']} busy workers under load)")
    for ax in (ax1, ax2):
        ax.set_xscale("symlog", linthresh=1.0)
        ax.legend(fontsize="small")
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    write_bytes_atomic(path, buffer.getvalue())
    return path
