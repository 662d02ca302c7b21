"""Fixtures for the demonstration brain: a throwaway PostgreSQL server, reduced-size models."""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import tempfile
from pathlib import Path

import pytest

from grasplab.brains.demonstration.pipeline import Sizes, prepare_object
from grasplab.brains.demonstration.teaching import weights_digest
from grasplab.brains.demonstration.training import ObjectModels, TrainConfig, load_models

PG_BIN_ROOT = Path("/usr/lib/postgresql")


def _pg_bin() -> Path | None:
    versions = sorted(PG_BIN_ROOT.glob("*/bin/pg_ctl"))
    return versions[-1].parent if versions else None


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="session")
def postgres_url():
    """A real PostgreSQL cluster (initdb + pg_ctl on a loopback port), stopped afterwards.

    As root the server runs as the `postgres` user (PostgreSQL refuses to run as root).
    """
    bindir = _pg_bin()
    if bindir is None:
        pytest.fail("PostgreSQL is not installed (Debian package `postgresql`)")
    root = os.geteuid() == 0
    tmp = Path(tempfile.mkdtemp(prefix="grasplab-pg-"))
    data = tmp / "data"
    port = _free_port()
    as_pg = ["runuser", "-u", "postgres", "--"] if root else []
    if root:
        shutil.chown(tmp, "postgres")
    tmp.chmod(0o755)
    subprocess.run([*as_pg, str(bindir / "initdb"), "-D", str(data), "-U", "postgres", "-A", "trust",
                    "--no-sync"], check=True, capture_output=True)
    subprocess.run([*as_pg, str(bindir / "pg_ctl"), "-D", str(data), "-l", str(tmp / "log"), "-w", "-o",
                    f"-p {port} -k {tmp} -c listen_addresses=127.0.0.1 -c fsync=off", "start"],
                   check=True, capture_output=True)
    subprocess.run([*as_pg, str(bindir / "createdb"), "-h", "127.0.0.1", "-p", str(port), "-U", "postgres",
                    "grasplab"], check=True, capture_output=True)
    try:
        yield f"postgresql+psycopg://postgres@127.0.0.1:{port}/grasplab"
    finally:
        subprocess.run([*as_pg, str(bindir / "pg_ctl"), "-D", str(data), "-m", "fast", "-w", "stop"],
                       capture_output=True)
        shutil.rmtree(tmp, ignore_errors=True)


# The reduced-size mug models the execution and experiment tests grasp with: the default
# (simulated human) demonstrator at seed 0, augmented to 30 trajectory and 300 grasp
# repeats, at most 120 epochs (patience 15). Training them costs ~16 CPU s (25-40 s of a
# busy CI worker), so the suite loads the ones this recipe gave, committed beside this
# file. GRASPLAB_FULL=1 trains them afresh and fails if the weights differ from the
# committed ones (training changed: they are stale); GRASPLAB_REFRESH_TEST_MODELS=1 trains
# them and writes them there. test_lfd_pipeline runs that pipeline in CI, at a tiny size.
MUG_MODELS = Path(__file__).parent / "data" / "mug-models"
MUG_SIZES = Sizes(trajectory_repeats=30, grasp_repeats=300)
MUG_TRAINING = TrainConfig(seed=0, max_epochs=120, patience=15)


def _train_mug_models(root: Path) -> ObjectModels:
    return prepare_object("ycb-mug", 0, root, MUG_SIZES, train=MUG_TRAINING).models


@pytest.fixture(scope="session")
def mug_models(tmp_path_factory) -> tuple[Path, ObjectModels]:
    """(a model folder holding ycb-mug's models, those models): the recipe above."""
    root = tmp_path_factory.mktemp("lfd-models")
    if os.environ.get("GRASPLAB_REFRESH_TEST_MODELS") == "1":
        _train_mug_models(MUG_MODELS)
    shutil.copytree(MUG_MODELS / "ycb-mug", root / "ycb-mug")  # a copy: no test can change the committed files
    models = load_models(root, "ycb-mug")
    if os.environ.get("GRASPLAB_FULL") == "1":
        fresh = _train_mug_models(tmp_path_factory.mktemp("lfd-models-fresh"))
        assert weights_digest(fresh) == weights_digest(models), (
            f"training no longer gives the committed test models in {MUG_MODELS}: "
            "rerun with GRASPLAB_REFRESH_TEST_MODELS=1 and commit them")
    return root, models
