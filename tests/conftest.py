"""Running the suite on several processes (`make test`: pytest-xdist, `--dist loadgroup`).

Each test file runs whole on one worker, so its module-scoped fixtures (compiled
worlds, simulator pools) are built once, not once per worker; a few costly files without
such fixtures are split per test instead (`_ONE_GROUP_PER_TEST`). Files that share an
expensive session fixture share a group, so it is built once too. A test may name its
own group with `@pytest.mark.xdist_group("name")`.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
from hypothesis import settings as hypothesis_settings

# Property tests draw the same examples on every run (derandomize): a counterexample fails
# for everyone, on every machine, instead of once in a while in CI (where a random draw
# found a degenerate grasp and shrinking it took 5 minutes). HYPOTHESIS_PROFILE=explore
# draws fresh examples each run, to hunt for new counterexamples; add any it finds as an
# @example.
hypothesis_settings.register_profile("repeatable", derandomize=True, database=None, print_blob=True)
hypothesis_settings.register_profile("explore", derandomize=False, print_blob=True)
hypothesis_settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "repeatable"))

RAY = Path(sys.executable).with_name("ray")

# Files -> the group they share, for session fixtures too costly to build twice.
_SHARED_GROUPS = {
    # ray_cluster: one Ray cluster per session, and its teardown (`ray stop`) stops every one
    "tests/brains/neuroevolution/test_neat_ray.py": "ray-cluster",
    "tests/experiments/test_ray_backend.py": "ray-cluster",
}


# Costly files whose tests share no module or session fixture: no group, so each test is
# a unit of its own (loadgroup) and both workers can take a share of the file.
_ONE_GROUP_PER_TEST = {
    "tests/brains/neurodynamics/test_nd_experiments.py",
    "tests/brains/neurodynamics/test_nd_closed_loop.py",
    "tests/brains/demonstration/test_lfd_human_demonstrator.py",
    "tests/realtime/test_rt_experiments.py",
    "tests/realtime/test_rt_motion_plan.py",
    "tests/realtime/test_rt_surface.py",
    "tests/control/test_wbc_controller.py",
}

# The costliest groups (or files split per test), costliest first, from the durations of a
# whole-suite run. xdist hands groups out in collection order (its reordering by test
# count is turned off in pytest_configure): the long groups start first and the short
# ones fill the end, instead of one worker running a long group alone at the end.
_COSTLIEST_FIRST = (
    "tests/panel/test_browser.py",
    "tests/brains/demonstration/test_lfd_cli.py",
    "tests/realtime/test_rt_training_effort.py",  # one ~30 s test: late, it ran alone at the end
    "tests/realtime/test_rt_surface.py",
    "tests/panel/test_demonstration_view.py",
    "tests/realtime/test_rt_experiments.py",
    "tests/brains/neurodynamics/test_nd_experiments.py",
    "tests/brains/neurodynamics/test_nd_closed_loop.py",
    "tests/brains/neuroevolution/test_neat_evaluators.py",
    "ray-cluster",
    "tests/brains/neuroevolution/test_neat_evolution.py",
    "tests/experiments/test_experiment_runner.py",
    "tests/brains/demonstration/test_lfd_human_demonstrator.py",
    "tests/realtime/test_rt_motion_plan.py",
    "tests/control/test_wbc_controller.py",
    "tests/tasks/test_robustness.py",
    "tests/world/test_scene_fuzz.py",
    "tests/realtime/test_rt_fits.py",
    "tests/brains/demonstration/test_lfd_grasp_heads.py",
    "tests/brains/neurodynamics/test_nd_scene.py",
    "tests/dft/test_cli.py",
    "tests/brains/neuroevolution/test_neat_experiments.py",
)


def pytest_configure(config: pytest.Config) -> None:
    if hasattr(config.option, "loadscopereorder"):  # pytest-xdist: keep our order
        config.option.loadscopereorder = False


@pytest.hookimpl(tryfirst=True)  # before xdist reads the marks to distribute the tests
def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    rank = {name: i for i, name in enumerate(_COSTLIEST_FIRST)}

    def cost_rank(item: pytest.Item) -> int:
        path = item.nodeid.split("::")[0]
        return rank.get(_SHARED_GROUPS.get(path, path), len(rank))

    for item in items:
        path = item.nodeid.split("::")[0]
        if item.get_closest_marker("xdist_group") is None and path not in _ONE_GROUP_PER_TEST:
            item.add_marker(pytest.mark.xdist_group(_SHARED_GROUPS.get(path, path)))
    items.sort(key=cost_rank)  # stable: a file's tests keep their order
    users = [item.nodeid for item in items if "ray_cluster" in item.fixturenames]
    _RAY.last_user = users[-1] if users else None


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_teardown(item: pytest.Item, nextitem: pytest.Item | None) -> object:
    """Stop the Ray cluster after the last test that uses it (its module fixtures torn
    down first): idle, its eleven processes take ~5 % of a core for the rest of the session."""
    yield
    if item.nodeid == _RAY.last_user:
        _RAY.stop()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class _RayCluster:
    """`ray start --head` plus a second node joining it, both on 127.0.0.1, 1 CPU each."""

    def __init__(self) -> None:
        self.address: str | None = None
        self.last_user: str | None = None  # node id of the last collected test that needs it
        self._temp: Path | None = None
        self._saved: dict[str, str | None] = {}

    def start(self) -> str:
        if self.address is not None:
            return self.address
        if not RAY.exists():
            pytest.fail(f"ray CLI not found next to {sys.executable}")
        port = _free_port()
        # A short folder: Ray's sockets live under it and AF_UNIX paths stop at 107 bytes,
        # which pytest's per-worker temp paths (…/popen-gw1/ray0/session_…/sockets/…) exceed.
        self._temp = Path(tempfile.mkdtemp(prefix="ray", dir="/tmp"))
        # Loopback-only test cluster: no token auth (Ray 2.60 turns it on when a local token
        # file exists, and a node joining without the token is refused).
        settings = {"RAY_USAGE_STATS_ENABLED": "0", "RAY_DISABLE_DOCKER_CPU_WARNING": "1", "RAY_AUTH_MODE": "disabled"}
        self._saved = {k: os.environ.get(k) for k in settings}
        os.environ.update(settings)  # the driver's ray.init reads them too
        store = str(80 * 1024 * 1024)
        head = [str(RAY), "start", "--head", "--node-ip-address=127.0.0.1", f"--port={port}", "--num-cpus=1",
                f"--object-store-memory={store}", "--include-dashboard=false", "--disable-usage-stats",
                f"--temp-dir={self._temp}"]
        worker = [str(RAY), "start", f"--address=127.0.0.1:{port}", "--node-ip-address=127.0.0.1", "--num-cpus=1",
                  f"--object-store-memory={store}"]
        self.address = f"127.0.0.1:{port}"  # set first: stop() cleans up a half-started cluster
        for command in (head, worker):
            started = subprocess.run(command, env=dict(os.environ), timeout=120, capture_output=True, text=True)
            if started.returncode != 0:  # say why: Ray's own message is on its stderr
                self.stop()
                pytest.fail(f"{' '.join(command[1:3])} failed ({started.returncode}):\n"
                            f"{started.stderr[-3000:]}{started.stdout[-2000:]}")
        return self.address

    def stop(self) -> None:
        """Safe to call twice; the session's end calls it if no test did."""
        if self.address is None:
            return
        import ray

        if ray.is_initialized():
            ray.shutdown()
        subprocess.run([str(RAY), "stop", "--force"], env=dict(os.environ), timeout=120, capture_output=True,
                       check=False)
        if self._temp is not None:
            shutil.rmtree(self._temp, ignore_errors=True)
        for k, v in self._saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
        self.address, self._temp, self._saved = None, None, {}


_RAY = _RayCluster()


@pytest.fixture(scope="session")
def ray_cluster():
    """The address of a two-node Ray cluster on loopback (see `_RayCluster`)."""
    try:
        yield _RAY.start()
    finally:
        _RAY.stop()


class GroundTruthRead(AssertionError):
    """A brain read the world's object poses while deciding."""


@pytest.fixture
def forbid_ground_truth(monkeypatch: pytest.MonkeyPatch):
    """`install(BrainClass, allowed=("observe",))`: while `BrainClass.update` runs, the
    world's object accessors (`World.object_pose`, `World.object`) raise, except inside
    functions named in `allowed` (a documented privileged helper, e.g. NEAT's simulated
    supervisor). Single process only: run the trial with workers=1."""
    import sys

    from grasplab.world.sim import World

    deciding = {"now": False}

    def install(brain_cls: type, allowed: tuple[str, ...] = ()) -> None:
        update = brain_cls.update

        def guarded_update(self, ctx):  # type: ignore[no-untyped-def]
            deciding["now"] = True
            try:
                return update(self, ctx)
            finally:
                deciding["now"] = False

        monkeypatch.setattr(brain_cls, "update", guarded_update)
        for name in ("object_pose", "object"):
            accessor = getattr(World, name)

            def guarded(self, *args, _accessor=accessor, _name=name, **kwargs):  # type: ignore[no-untyped-def]
                if deciding["now"]:
                    frame, callers = sys._getframe(1), []
                    while frame is not None:
                        callers.append(frame.f_code.co_name)
                        frame = frame.f_back
                    if not set(callers) & set(allowed):
                        raise GroundTruthRead(f"{brain_cls.__name__}.update read World.{_name} "
                                              f"(call chain: {' <- '.join(callers[:6])})")
                return _accessor(self, *args, **kwargs)

            monkeypatch.setattr(World, name, guarded)

    return install


class SideGrasp:
    """A floating 2F-85 closed on an object's middle from the side: a rig for grasp physics.

    `lift(height, seconds)` raises the hand along a minimum-jerk path; `step(n)` steps on;
    `monitor` (a shared-protocol Monitor, when asked for) judges as in any trial.
    """

    def __init__(self, model: str, profile: str = "ideal", grip_force: float = 100.0,
                 protocol=None) -> None:  # type: ignore[no-untyped-def]
        import mujoco
        import numpy as np

        from grasplab.control.hand import HandController
        from grasplab.tasks.monitor import Monitor, Protocol
        from grasplab.tasks.scenes import robot_placement
        from grasplab.world.realism import RealismSpec
        from grasplab.world.scene import ObjectPlacement, SceneSpec
        from grasplab.world.sim import World

        scene = SceneSpec(name="side-grasp", robot=robot_placement("2f85-floating"),
                          objects=(ObjectPlacement(name="target", model=model, position=(0.5, 0.0)),))
        overrides = () if profile == "ideal" else (("visible_experimenter", False),)
        self.world = world = World(scene, RealismSpec(profile, overrides=overrides), 0)
        m, d, robot = world.model, world.data, world.robot
        self.gripper = robot.hand_actuator_ids[0]
        m.actuator_forcerange[self.gripper] = [-grip_force, grip_force]
        q = np.zeros(6)
        q[4] = 1.45  # pitch: the palm faces +x, 3 degrees inside the carrier's stop
        robot.set_arm_qpos(d, q)
        mujoco.mj_forward(m, d)
        self.start = world.object_pose("target")[0]
        q[:3] += self.start - robot.tool_pose(d)[0]
        robot.set_arm_qpos(d, q)
        mujoco.mj_forward(m, d)
        d.ctrl[robot.arm_actuator_ids] = q
        self.q = q
        self.monitor = Monitor(world, "target", protocol or Protocol())
        self.verdict = (False, None, "")
        # The hand controller closes the fingers at the 2F-85's rated speed and then presses
        # with the force limit, as in every trial.
        self.hand = HandController(m, robot)
        d.ctrl[self.gripper] = 0.085
        self.step(200)
        self.hand.set_posture("closed")
        self.step(600)

    def step(self, n: int) -> None:
        for i in range(n):
            self.hand.update(self.world.data, self.world.dt)
            self.world.step()
            if i % 10 == 0 and not self.verdict[0]:
                self.verdict = self.monitor.check()

    def lift(self, height: float, seconds: float = 0.6) -> None:
        z0, steps = self.q[2], round(seconds / self.world.dt)
        for k in range(1, steps + 1):
            s = k / steps
            self.world.data.ctrl[self.world.robot.arm_actuator_ids[2]] = z0 + height * (
                10 * s**3 - 15 * s**4 + 6 * s**5)
            self.step(1)
        self.q[2] = z0 + height

    def in_hand(self):  # type: ignore[no-untyped-def]
        tcp, rot = self.world.robot.tool_pose(self.world.data)
        return rot.T @ (self.world.object_pose("target")[0] - tcp)

    def height_gain(self) -> float:
        return float(self.world.object_pose("target")[0][2] - self.start[2])


@pytest.fixture
def side_grasp() -> type[SideGrasp]:
    return SideGrasp
