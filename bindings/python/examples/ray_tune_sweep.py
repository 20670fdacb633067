"""A Ray Tune sweep of footstepnet training runs (seeds × learning rates).

Each trial trains with ``footstepnet.train`` into its own run folder and reports every
evaluation to Tune; at each training checkpoint it hands Tune the run folder as a Tune
checkpoint. When a trial fails (a lost node, a killed worker), Tune restarts it from its
last checkpoint, the folder is restored and ``train(..., resume=True)`` continues exactly
as the uninterrupted run would have (bit-identical weights).

    python bindings/python/examples/ray_tune_sweep.py --steps 20000 --seeds 0 1 2

``--fail-once`` makes every trial raise once after its first checkpoint, to show the
restore (the tests run it so on a small config).
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile

import footstepnet


def base_config(steps: int) -> dict:
    """A small training config (the keys of configs/*.toml)."""
    return {
        "env": "any",
        "n_timesteps": steps,
        "eval_freq": max(steps // 4, 1),
        "eval_episodes": 20,
        "checkpoint_freq": max(steps // 4, 1),
        "td3": {"net_arch": [32, 32], "learning_starts": min(1000, steps // 2), "batch_size": 64, "buffer_size": 50_000},
    }


def trainable(config: dict) -> None:
    from ray import tune

    run = os.path.join(tempfile.gettempdir(), f"fsn_tune_{os.getpid()}_{config['seed']}_{config['learning_rate']}")
    shutil.rmtree(run, ignore_errors=True)
    restored = tune.get_checkpoint()
    if restored is not None:  # a restarted trial: continue from the last checkpoint
        with restored.as_directory() as d:
            shutil.copytree(d, run)
        lock = os.path.join(run, "train.lock")
        if os.path.exists(lock):
            os.remove(lock)
    cfg = base_config(config["steps"])
    cfg["seed"] = config["seed"]
    cfg["td3"]["learning_rate"] = config["learning_rate"]
    last = {}
    marker = config.get("fail_marker")

    def on_event(event: str, data: dict) -> None:
        if event == "eval":
            r = data["report"]
            last.update(steps=data["steps"], success_rate=r["success_rate"], mean_steps=r["mean_steps"], critic_loss=data["critic_loss"])
        elif event == "checkpoint" and last:
            tune.report(dict(last), checkpoint=tune.Checkpoint.from_directory(run))
            if marker and data["steps"] < config["steps"]:
                tag = f"{marker}_{config['seed']}_{config['learning_rate']}"
                if not os.path.exists(tag):
                    open(tag, "w").close()
                    raise RuntimeError("simulated failure after a checkpoint")

    model = footstepnet.train(cfg, run, resume=restored is not None, callback=on_event)
    if config.get("save_to"):
        model.save(os.path.join(config["save_to"], f"seed{config['seed']}_lr{config['learning_rate']}"))
    shutil.rmtree(run, ignore_errors=True)


def sweep(seeds, learning_rates, steps: int, storage: str, fail_once: bool = False, save_to: str | None = None):
    """Runs the sweep on a local Ray instance; returns Tune's ResultGrid."""
    import ray
    from ray import tune

    here = os.path.dirname(os.path.abspath(__file__))
    path = os.pathsep.join(p for p in (here, os.environ.get("PYTHONPATH")) if p)
    ray.init(
        num_cpus=os.cpu_count() or 1,
        include_dashboard=False,
        ignore_reinit_error=True,
        log_to_driver=False,
        runtime_env={"env_vars": {"PYTHONPATH": path}},  # workers import this module
    )
    space = {
        "seed": tune.grid_search(list(seeds)),
        "learning_rate": tune.grid_search(list(learning_rates)),
        "steps": steps,
        "fail_marker": os.path.join(storage, "failed") if fail_once else None,
        "save_to": save_to,
    }
    tuner = tune.Tuner(
        tune.with_resources(trainable, {"cpu": 1}),
        param_space=space,
        tune_config=tune.TuneConfig(metric="success_rate", mode="max"),
        run_config=tune.RunConfig(
            storage_path=storage,
            name="footstepnet_sweep",
            failure_config=tune.FailureConfig(max_failures=2),
            verbose=0,
        ),
    )
    return tuner.fit()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    ap.add_argument("--learning-rates", type=float, nargs="+", default=[1e-3])
    ap.add_argument("--steps", type=int, default=20_000)
    ap.add_argument("--storage", default=os.path.abspath("runs/tune"))
    ap.add_argument("--fail-once", action="store_true")
    a = ap.parse_args()
    results = sweep(a.seeds, a.learning_rates, a.steps, a.storage, a.fail_once)
    for r in results:
        print(r.config["seed"], r.config["learning_rate"], r.metrics.get("success_rate"), r.metrics.get("mean_steps"))
    best = results.get_best_result()
    print("best:", best.config["seed"], best.config["learning_rate"], best.metrics["success_rate"])


if __name__ == "__main__":
    main()
