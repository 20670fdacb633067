"""The Ray Tune example (bindings/python/examples/ray_tune_sweep.py) on a local Ray
instance: two trials, each failing once after a checkpoint, restored by Tune and ending
with the weights of an uninterrupted run."""

import os
import pathlib
import sys

import pytest

import footstepnet

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"

if os.environ.get("FOOTSTEPNET_REQUIRE_RAY"):
    import ray  # noqa: F401  (CI installs it: a missing ray is a failure there)
else:
    ray = pytest.importorskip("ray")


def test_tune_sweep_restores_failed_trials_exactly(tmp_path):
    sys.path.insert(0, str(EXAMPLES))
    try:
        import ray_tune_sweep as ex
    finally:
        sys.path.pop(0)
    steps = 2000
    try:
        results = ex.sweep([0, 1], [1e-3], steps, str(tmp_path / "storage"), fail_once=True, save_to=str(tmp_path / "models"))
    finally:
        import ray

        ray.shutdown()
    assert results.num_errors == 0 and len(results) == 2
    failed = sorted(p.name for p in (tmp_path / "storage").iterdir() if p.name.startswith("failed_"))
    assert len(failed) == 2, "each trial failed once and was restored"
    for r in results:
        assert r.metrics["steps"] == steps
    for seed in (0, 1):
        cfg = ex.base_config(steps)
        cfg["seed"] = seed
        cfg["td3"]["learning_rate"] = 1e-3
        footstepnet.train(cfg, tmp_path / f"ref{seed}")
        ref = (tmp_path / f"ref{seed}" / "model" / "model.safetensors").read_bytes()
        got = (tmp_path / "models" / f"seed{seed}_lr0.001" / "model.safetensors").read_bytes()
        assert got == ref, f"seed {seed}: the restored trial's weights differ"
