"""``python -m footstepnet.bench``: speed of the Python entry points.

* one ``env.step`` of ``footsteps-planning-any-obstacle-multigoal-v0``, raw (the Rust
  environment's own wrapper) and through ``gymnasium.make`` (TimeLimit, order and
  checker wrappers);
* :class:`footstepnet.VectorEnv` steps per second at N = 1024 (all cores);
* ``Planner.plan`` on the README's demo scene from Python, against the same call timed in
  Rust in this process (``footstepnet.Planner`` releases the GIL around the Rust call, so
  the difference is the binding's overhead).

Timings are the median of several repeats; the machine's load shows in them.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import time

import gymnasium as gym
import numpy as np

import footstepnet


def _cpu() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def _median_per_call(fn, calls: int, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn(calls)
        times.append((time.perf_counter() - t) / calls)
    return float(np.median(times))


def bench_env_step(calls: int, repeats: int) -> dict:
    env_id = "footsteps-planning-any-obstacle-multigoal-v0"
    out = {}
    for label, env in [("raw", footstepnet.FootstepsPlanningEnv(env_id)), ("gymnasium.make", gym.make(env_id))]:
        env.reset(seed=0)
        action = np.array([0.05, 0.01, 0.1], dtype=np.float32)

        def run(n, env=env, action=action):
            step = env.step
            for _ in range(n):
                _, _, term, trunc, _ = step(action)
                if term or trunc:
                    env.reset()

        run(1000)
        out[label] = _median_per_call(run, calls, repeats) * 1e6
    return out


def bench_vector(n_envs: int, calls: int, repeats: int) -> float:
    v = footstepnet.VectorEnv("footsteps-planning-any-obstacle-multigoal-v0", n_envs)
    v.reset(seed=0)
    actions = np.random.default_rng(0).uniform(v.single_action_space.low, v.single_action_space.high, (n_envs, 3)).astype(np.float32)

    def run(k):
        for _ in range(k):
            v.step(actions)

    run(10)
    return n_envs / _median_per_call(run, calls, repeats)


def bench_plan(calls: int, repeats: int, rollouts: int) -> dict:
    p = footstepnet.Planner()
    start, target, obstacles = (-1.2, 0.6, math.radians(-30)), (0.0, 0.0, 0.0), [(-0.55, 0.25, 0.15)]

    def run(k):
        for _ in range(k):
            p.plan(start, target, obstacles, rollouts=rollouts)

    run(20)
    py = _median_per_call(run, calls, repeats) * 1e6
    rust = footstepnet._footstepnet._bench_plan_rust(start, target, obstacles, rollouts, calls, repeats) * 1e6
    return {"python_us": py, "rust_us": rust, "overhead_us": py - rust}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog="python -m footstepnet.bench", description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats (a smoke run)")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    a = ap.parse_args(argv)
    rep = 3 if a.quick else 7
    res = {
        "cpu": _cpu(),
        "env_step_us": bench_env_step(2_000 if a.quick else 100_000, rep),
        "vector_steps_per_s_1024": bench_vector(1024, 5 if a.quick else 200, rep),
        "plan_1_rollout": bench_plan(20 if a.quick else 2_000, rep, 1),
        "plan_16_rollouts": bench_plan(5 if a.quick else 200, rep, 16),
    }
    if a.json:
        print(json.dumps(res))
        return
    print(f"CPU: {res['cpu']}")
    for k, v in res["env_step_us"].items():
        print(f"env.step ({k}): {v:.2f} µs")
    print(f"VectorEnv N=1024: {res['vector_steps_per_s_1024'] / 1e6:.2f} M steps/s")
    for k in ("plan_1_rollout", "plan_16_rollouts"):
        r = res[k]
        print(f"Planner.plan ({k.replace('_', ' ')[5:]}): Python {r['python_us']:.2f} µs, Rust {r['rust_us']:.2f} µs, overhead {r['overhead_us']:.2f} µs")


if __name__ == "__main__":
    main()
