"""`ensure_models` and `prepare_object` end to end at a tiny size: demonstrate, augment,
train, save, then reuse the cached object or retrain it when its recipe differs. (The
execution tests grasp with the committed mug models of conftest.py; this is where the
pipeline that made them runs in CI.)"""

import numpy as np

from grasplab.brains.demonstration import pipeline
from grasplab.brains.demonstration.pipeline import Recipe, Sizes, ensure_models, object_seeds
from grasplab.brains.demonstration.teaching import weights_digest
from grasplab.brains.demonstration.training import load_models


def test_models_are_made_once_saved_reused_and_remade_for_another_recipe(tmp_path, monkeypatch):
    recipe = Recipe(Sizes(trajectory_repeats=2, grasp_repeats=10))
    seed = object_seeds(0, ["ycb-mug"])[0]
    made = ensure_models(["ycb-mug"], 0, tmp_path, recipe)["ycb-mug"]
    assert made.meta["recipe"] == recipe.record(seed) and made.meta["seed"] == seed
    counts = made.meta["counts"]
    assert counts["generated_trajectories"] > counts["recorded_trajectories"] > 0
    assert counts["generated_grasps"] > counts["recorded_grasps"] > 0
    loaded = load_models(tmp_path, "ycb-mug")
    assert weights_digest(loaded) == weights_digest(made)
    grasp = loaded.predict_grasp(np.array([0.5, 0.0, 0.05, 1.0, 0.0, 0.0, 0.0]))
    assert grasp.shape == (7,) and np.all(np.isfinite(grasp))

    remade = []

    def prepare(*args, **kwargs):  # records a retraining; the training itself ran above
        remade.append((args, kwargs))
        return pipeline.Prepared(made, None, {})  # type: ignore[arg-type]

    monkeypatch.setattr(pipeline, "prepare_object", prepare)
    again = ensure_models(["ycb-mug"], 0, tmp_path, recipe, retrain_mismatched=True)["ycb-mug"]
    assert remade == [] and weights_digest(again) == weights_digest(made)  # a matching cache is loaded
    other = Recipe(Sizes(trajectory_repeats=2, grasp_repeats=12))
    ensure_models(["ycb-mug"], 0, tmp_path, other, retrain_mismatched=True)
    assert [(a[:2], k["demonstrator"], a[3]) for a, k in remade] == [(("ycb-mug", seed), other.demonstrator, other.sizes)]
    ensure_models(["ycb-mug"], 0, tmp_path, other)  # without retrain_mismatched a folder's models are used as they are
    assert len(remade) == 1
