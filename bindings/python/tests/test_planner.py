"""Model, Planner, forecast, rendering, Robot, evaluate and train from Python."""

import json
import math
import pathlib
import subprocess

import numpy as np
import pytest

import footstepnet

REPO = pathlib.Path(__file__).resolve().parents[3]
# The README's demo scene (`footstepnet plan` with no arguments).
DEMO_START = (-1.2, 0.6, math.radians(-30))
DEMO_TARGET = (0.0, 0.0, 0.0)
DEMO_OBSTACLES = [(-0.55, 0.25, 0.15)]


def test_plan_equals_the_cli_plan_on_the_demo_scene(cli):
    out = subprocess.run([cli, "plan", "--rollouts", "16", "--json"], capture_output=True, text=True, check=True)
    ref = json.loads(out.stdout)
    plan = footstepnet.Planner().plan(DEMO_START, DEMO_TARGET, DEMO_OBSTACLES)
    assert plan.steps == ref["steps"] and plan.reached == ref["reached"] and plan.valid == ref["valid"]
    assert plan.problems == ref["problems"]
    assert plan.footsteps.shape == (ref["steps"] + 1, 3) and plan.footsteps.dtype == np.float64
    assert np.array_equal(plan.footsteps, np.array([f["pose"] for f in ref["footsteps"]]))
    assert plan.feet == [f["foot"] for f in ref["footsteps"]]
    assert len(plan) == ref["steps"] + 1
    # The CLI's forecast of the same scene.
    steps, q = footstepnet.Planner().forecast(DEMO_START, DEMO_TARGET, DEMO_OBSTACLES)
    assert steps == ref["forecast_steps"] and q < 0


def test_plan_anytime_equals_the_cli_and_polygons_are_avoided(cli):
    out = subprocess.run([cli, "plan", "--budget-rounds", "3", "--json"], capture_output=True, text=True, check=True)
    ref = json.loads(out.stdout)
    p = footstepnet.Planner()
    plan = p.plan_anytime(DEMO_START, DEMO_TARGET, DEMO_OBSTACLES, budget_rounds=3)
    assert plan.source == ref["source"] and plan.steps == ref["steps"] and plan.valid == ref["valid"]
    assert np.array_equal(plan.footsteps, np.array([f["pose"] for f in ref["footsteps"]]))
    assert plan.feet == [f["foot"] for f in ref["footsteps"]]
    # to_json is the CLI's plan, key for key where both have them.
    mine = json.loads(plan.to_json())
    assert mine["footsteps"] == ref["footsteps"]
    assert all(mine[k] == ref[k] for k in ("steps", "reached", "valid", "problems"))
    # A horizon keeps the first steps of the same plan, as `plan --horizon`.
    cut = p.plan_anytime(DEMO_START, DEMO_TARGET, DEMO_OBSTACLES, budget_rounds=3, horizon=4)
    assert cut.steps == 4 and cut.valid and not cut.reached
    assert np.array_equal(cut.footsteps, plan.footsteps[:5])
    with pytest.raises(ValueError, match="horizon must be in"):
        p.plan_anytime(DEMO_START, DEMO_TARGET, horizon=0)
    # Re-planning from the plan's fourth footstep with the plan given: never longer
    # than the rest of it.
    at = plan.footsteps[3]
    nxt = p.plan_anytime(tuple(at), DEMO_TARGET, DEMO_OBSTACLES, start_foot=plan.feet[3],
                         budget_rounds=1, previous=plan)
    assert nxt.valid and nxt.steps <= plan.steps - 3
    assert np.array_equal(nxt.footsteps[0], at)
    assert p.plan_anytime(DEMO_START, DEMO_TARGET, DEMO_OBSTACLES, budget_ms=2.0).valid
    # A wall between start and target: every footstep stays clear of it.
    wall = [[(-0.6, -0.1), (-0.5, -0.1), (-0.5, 0.9), (-0.6, 0.9)]]
    w = p.plan_anytime(DEMO_START, DEMO_TARGET, polygons=wall, budget_rounds=3)
    assert w.valid and w.reached, w.problems
    assert "<polygon" in w.svg() or "polygon" in w.svg()
    # The roll-out planner gets stuck behind it, where the anytime planner goes around.
    r = p.plan(DEMO_START, DEMO_TARGET, polygons=wall)
    assert not r.valid and r.problems == ["target not reached within 200 steps"]
    with pytest.raises(ValueError, match="polygon 0"):
        p.plan(DEMO_START, DEMO_TARGET, polygons=[[(0, 0), (1, 0)]])
    with pytest.raises(ValueError, match="not both"):
        p.plan_anytime(DEMO_START, DEMO_TARGET, budget_ms=1.0, budget_rounds=2)
    with pytest.raises(ValueError, match="budget_ms"):
        p.plan_anytime(DEMO_START, DEMO_TARGET, budget_ms=-1.0)


def test_plan_options_and_svg():
    p = footstepnet.Planner(footstepnet.Model())
    one = p.plan(DEMO_START, DEMO_TARGET, np.array(DEMO_OBSTACLES), rollouts=1)
    many = p.plan(DEMO_START, DEMO_TARGET, DEMO_OBSTACLES)
    assert one.valid and many.valid and many.steps <= one.steps
    h = p.plan(DEMO_START, DEMO_TARGET, DEMO_OBSTACLES, horizon=3)
    assert h.steps == 3 and not h.reached and h.valid
    svg = many.svg(numbers=True, title="demo")
    assert svg.lstrip().startswith(("<svg", "<?xml")) and "demo" in svg
    assert json.loads(many.to_json())["steps"] == many.steps
    capped = p.plan(DEMO_START, DEMO_TARGET, DEMO_OBSTACLES, max_steps=18, rollouts=1)
    assert not capped.valid and "target not reached within 18 steps" in capped.problems
    with pytest.raises(ValueError, match="raise max_steps"):
        p.plan(DEMO_START, DEMO_TARGET, max_steps=3)


def test_forecast_batch_matches_single_forecasts():
    p = footstepnet.Planner()
    rng = np.random.default_rng(1)
    targets = np.column_stack([rng.uniform(-1, 1, 20), rng.uniform(-1, 1, 20), rng.uniform(-3, 3, 20)])
    steps, q, best = p.forecast_batch(DEMO_START, targets, DEMO_OBSTACLES)
    assert steps.shape == (20,) and q.shape == (20,)
    assert best == int(np.argmin(steps))
    for i in range(20):
        s, qi = p.forecast(DEMO_START, tuple(targets[i]), DEMO_OBSTACLES)
        assert s == pytest.approx(steps[i], rel=1e-4)
    left, _, _ = p.forecast_batch(DEMO_START, targets, target_feet=["left"] * 20)
    assert not np.allclose(left, steps)
    assert p.forecast_batch(DEMO_START, np.zeros((0, 3)))[2] is None


def test_forecast_scene_says_how_it_forecast():
    p = footstepnet.Planner()
    steps, method, in_range = p.forecast_scene(DEMO_START, DEMO_TARGET, DEMO_OBSTACLES[:1])
    assert method == "critic" and in_range and math.isfinite(steps)
    steps, method, _ = p.forecast_scene(DEMO_START, DEMO_TARGET, DEMO_OBSTACLES, [[(-0.6, -0.5), (-0.4, -0.5), (-0.5, -0.3)]])
    assert method == "planner" and math.isfinite(steps)
    # A start beside a ball from which every step lands in it: proved, no plan.
    start = (0.0063, 0.0060, 1.4038)
    steps, method, _ = p.forecast_scene(start, (2.0, 0.0, 0.0), [(0.3, 0.0, 0.25)])
    assert method == "proof" and math.isinf(steps)
    plan = p.plan_anytime(start, (2.0, 0.0, 0.0), [(0.3, 0.0, 0.25)])
    assert not plan.valid and plan.problems[0].startswith("no plan exists: the start is trapped")


def test_bad_input_raises_with_the_librarys_message(tmp_path):
    p = footstepnet.Planner()
    with pytest.raises(ValueError, match="start pose must be finite"):
        p.plan((math.nan, 0, 0), DEMO_TARGET)
    with pytest.raises(ValueError, match="overlaps obstacle 0"):
        p.plan(DEMO_START, DEMO_TARGET, [(DEMO_START[0], DEMO_START[1], 0.2)])
    with pytest.raises(ValueError, match="rollouts must be in"):
        p.plan(DEMO_START, DEMO_TARGET, rollouts=0)
    with pytest.raises(ValueError, match="start_foot"):
        p.plan(DEMO_START, DEMO_TARGET, start_foot="middle")
    with pytest.raises(ValueError, match="radius"):
        p.forecast(DEMO_START, DEMO_TARGET, [(0.5, 0.5, -1.0)])
    with pytest.raises(ValueError, match=r"shape \(M, 3\)"):
        p.forecast_batch(DEMO_START, np.zeros((4, 2)))
    with pytest.raises(TypeError):
        p.plan(DEMO_START)
    with pytest.raises(FileNotFoundError):
        footstepnet.Model(tmp_path / "nothing")
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "model.json").write_text("{}")
    (tmp_path / "bad" / "model.safetensors").write_bytes(b"\0" * 16)
    with pytest.raises(ValueError):
        footstepnet.Model(tmp_path / "bad")
    (tmp_path / "robot.toml").write_text("foot_length = -1.0\n")
    with pytest.raises(ValueError, match="foot_length"):
        footstepnet.Robot.from_toml(tmp_path / "robot.toml")
    (tmp_path / "big.toml").write_text("foot_length = 0.3\n")
    big = footstepnet.Robot.from_toml(tmp_path / "big.toml")
    with pytest.raises(ValueError, match="robot"):
        footstepnet.Planner(footstepnet.Model(), robot=big)
    with pytest.raises(ValueError, match="unknown field"):
        footstepnet.Robot(foot_size=0.1)
    # A path that is not a model folder is not read as its parent folder.
    with pytest.raises(FileNotFoundError):
        footstepnet.Model(REPO / "models" / "default" / "typo")
    with pytest.raises(ValueError, match="not a model folder"):
        footstepnet.Model(REPO / "README.md")
    # Out-of-range poses are errors, never a made-up "1 step" from NaN.
    with pytest.raises(ValueError, match="out of range"):
        p.forecast(DEMO_START, (1e300, 0, 0))
    with pytest.raises(ValueError, match="out of range"):
        p.forecast(DEMO_START, DEMO_TARGET, [(1e300, 1e300, 1e300)])
    with pytest.raises(ValueError, match="out of range"):
        p.forecast_batch(DEMO_START, np.array([[1e6, 0.0, 0.0]]))
    # Counts that would first allocate terabytes.
    with pytest.raises(ValueError, match="episodes must be in"):
        footstepnet.evaluate(env="any", episodes=10**10)


def test_inputs_take_what_numpy_takes():
    """Lists, float32 and integer arrays, and strided slices, as numpy would read them;
    a Robot round-trips through to_dict (step sets included) and says it is immutable."""
    p = footstepnet.Planner()
    t = [[0.5, 0.2, 0.0], [1.0, 0.0, 0.3]]
    ref, _, best = p.forecast_batch(DEMO_START, np.array(t))
    for arg in (t, np.array(t, dtype=np.float32), np.array([[1, 0, 0], [2, 1, 0]])):
        steps, _, b = p.forecast_batch(DEMO_START, arg)
        assert steps.shape == (2,) and b is not None
    assert np.allclose(p.forecast_batch(DEMO_START, t)[0], ref)
    import gymnasium as gym

    env = gym.make("footsteps-planning-any-v0").unwrapped
    env.reset(seed=0)
    a = env.step(np.array([0.05, 9.0, 0.0, 9.0, 0.1, 9.0], dtype=np.float32)[::2])
    env.reset(seed=0)
    b = env.step(np.array([0.05, 0.0, 0.1], dtype=np.float32))
    assert np.array_equal(a[0], b[0])
    nao = footstepnet.Model(REPO / "models" / "nao-like").robot
    assert footstepnet.Robot(**nao.to_dict()) == nao
    assert footstepnet.Robot(foot_length=np.float32(0.16)).foot_length == pytest.approx(0.16)
    with pytest.raises(AttributeError, match="immutable"):
        nao.foot_length = 0.2


def test_model_folder_robot_and_meta(tmp_path):
    m = footstepnet.Model.default()
    m.save(tmp_path / "m")
    m2 = footstepnet.Model.load(tmp_path / "m")
    assert m2.meta == m.meta
    assert m.robot == footstepnet.Robot()
    assert m.robot.foot_length == 0.14
    assert footstepnet.Robot(foot_length=0.16).foot_length == 0.16
    a = footstepnet.Planner(m2).plan(DEMO_START, DEMO_TARGET, DEMO_OBSTACLES)
    b = footstepnet.Planner().plan(DEMO_START, DEMO_TARGET, DEMO_OBSTACLES)
    assert np.array_equal(a.footsteps, b.footsteps)
    (tmp_path / "sigmaban.toml").write_text("foot_length = 0.14\n")
    footstepnet.Planner(m, robot=footstepnet.Robot.from_toml(tmp_path / "sigmaban.toml"))
    dx, dy, dth = m.act(np.zeros(8, dtype=np.float32))
    assert abs(dx) <= 0.08 and abs(dy) <= 0.04


def test_evaluate_runs_the_rust_evaluation():
    r = footstepnet.evaluate(env="any-withball", episodes=20, seed=5)
    assert r["episodes"] == 20 and 0.5 <= r["success_rate"] <= 1.0
    assert footstepnet.evaluate(env="any-withball", episodes=20, seed=5) == r
    p = footstepnet.evaluate(footstepnet.Model(), "any-withball", 20, 5, planner=True, rollouts=4, guard=True)
    assert p["success_rate"] >= r["success_rate"]
    with pytest.raises(ValueError, match="unknown preset"):
        footstepnet.evaluate(env="nowhere")


TINY = {
    "env": "any",
    "n_timesteps": 1500,
    "seed": 3,
    "eval_freq": 500,
    "eval_episodes": 3,
    "checkpoint_freq": 500,
    "td3": {"net_arch": [8, 8], "learning_starts": 300, "batch_size": 16, "buffer_size": 2000},
}


def test_train_with_callback_stop_and_exact_resume(tmp_path):
    events = []

    def cb(event, data):
        events.append((event, data))

    m = footstepnet.train(TINY, tmp_path / "run", callback=cb)
    assert m.meta["training_steps"] == 1500
    evals = [d for e, d in events if e == "eval"]
    assert [d["steps"] for d in evals] == [500, 1000, 1500]
    assert "success_rate" in evals[0]["report"]

    class Stop(Exception):
        pass

    def stop_at_1000(event, data):
        if event == "checkpoint" and data["steps"] == 1000:
            raise Stop()

    with pytest.raises(Stop):
        footstepnet.train(TINY, tmp_path / "cut", callback=stop_at_1000)
    with pytest.raises(ValueError, match="--resume"):
        footstepnet.train(TINY, tmp_path / "cut")
    resumed = footstepnet.train(TINY, tmp_path / "cut", resume=True)
    # Bit-exact resume: the same weights as the uninterrupted run.
    a = (tmp_path / "run" / "model" / "model.safetensors").read_bytes()
    b = (tmp_path / "cut" / "model" / "model.safetensors").read_bytes()
    assert a == b
    assert resumed.meta["training_steps"] == 1500
    with pytest.raises(ValueError, match="n_timesteps"):
        footstepnet.train({**TINY, "n_timesteps": 0}, tmp_path / "bad")
    with pytest.raises(ValueError, match="unknown field"):
        footstepnet.train({**TINY, "learning_rate": 0.1}, tmp_path / "bad2")


def _double(planner, scene):
    """A worker for multiprocessing: plans with a pickled planner, returns a pickled plan."""
    return planner.plan_anytime(*scene, budget_rounds=2)


def test_robot_model_planner_and_plan_pickle_and_cross_processes():
    import copy
    import multiprocessing
    import pickle

    nao = REPO / "models" / "nao-like"
    robot = footstepnet.Robot.from_toml(str(REPO / "configs" / "robots" / "nao-like.toml"))
    assert pickle.loads(pickle.dumps(robot)) == robot and copy.deepcopy(robot) == robot
    model = footstepnet.Model(str(nao))
    m2 = pickle.loads(pickle.dumps(model))
    assert m2.meta == model.meta and m2.robot == robot
    obs = [0.5, 0.2, 1.0, 0.0, 0.0, 0.3, 0.1, 0.1]
    assert m2.act(obs) == model.act(obs)
    scene = (DEMO_START, DEMO_TARGET, DEMO_OBSTACLES)
    for planner in [footstepnet.Planner(), footstepnet.Planner(model)]:
        p2 = pickle.loads(pickle.dumps(planner))
        a, b = planner.plan_anytime(*scene, budget_rounds=2), p2.plan_anytime(*scene, budget_rounds=2)
        assert np.array_equal(a.footsteps, b.footsteps) and a.source == b.source
        a2 = pickle.loads(pickle.dumps(a))
        assert np.array_equal(a2.footsteps, a.footsteps) and a2.feet == a.feet
        assert (a2.steps, a2.reached, a2.valid, a2.problems, a2.source) == (a.steps, a.reached, a.valid, a.problems, a.source)
        assert a2.svg() == a.svg() and a2.to_json() == a.to_json()
    # With a polygon, across processes (spawn: every object crosses by pickle).
    planner = footstepnet.Planner()
    poly_scene = (DEMO_START, DEMO_TARGET, DEMO_OBSTACLES, [[(0.3, -0.6), (0.4, -0.6), (0.4, 0.6)]])
    here = planner.plan_anytime(*poly_scene, budget_rounds=2)
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        there = pool.apply(_double, (planner, poly_scene))
    assert np.array_equal(there.footsteps, here.footsteps) and there.valid == here.valid
    assert there.svg() == here.svg()
    # A tampered pickle is a clear error, not a model.
    with pytest.raises(ValueError):
        footstepnet._footstepnet._model_from_files((b"not a model", "{}"), None)


def test_forecasts_check_their_scene_and_bound_far_targets():
    p = footstepnet.Planner()
    steps, q = p.forecast((0, 0, 0), (40.0, 0, 0))
    assert math.isinf(steps) and math.isnan(q)
    s, q, best = p.forecast_batch((0, 0, 0), [(40.0, 0, 0), (1.0, 0.2, 0.0)])
    assert math.isinf(s[0]) and math.isfinite(s[1]) and best == 1
    _, _, best = p.forecast_batch((0, 0, 0), [(40.0, 0, 0)])
    assert best is None
    with pytest.raises(ValueError, match="start foot"):
        p.forecast((0, 0, 0), (1, 0, 0), [(0.0, 0.0, 0.1)])
    # A candidate no foot can stand on is out of reach, not an error.
    s, q, best = p.forecast_batch((0, 0, 0), [(0.6, 0.6, 0.0), (1.0, 0, 0)], [(0.6, 0.6, 0.3)])
    assert math.isinf(s[0]) and math.isnan(q[0]) and best == 1
    with pytest.raises(ValueError, match="target 1 pose"):
        p.forecast_batch((0, 0, 0), [(1.0, 0, 0), (float("nan"), 0, 0)])


def test_clearance_keeps_every_footstep_away_from_the_obstacles():
    """`clearance` grows the obstacles first: every footstep of the valid plan keeps its
    centre at least radius + clearance + half a foot's width from the ball (a foot
    rectangle holds the disc of half its width), which the plain plan need not."""
    planner = footstepnet.Planner()
    start, target, ball = (0.0, 0.0, 0.0), (1.5, 0.05, 0.0), (0.75, 0.0, 0.1)
    half_width = planner.robot.foot_width / 2
    for c in (0.0, 0.05, 0.1):
        for plan in (
            planner.plan_anytime(start, target, [ball], budget_rounds=5, clearance=c),
            planner.plan(start, target, [ball], clearance=c),
        ):
            assert plan.valid, (c, plan.problems)
            d = np.hypot(plan.footsteps[1:, 0] - ball[0], plan.footsteps[1:, 1] - ball[1])
            assert d.min() >= ball[2] + c + half_width - 1e-9, (c, d.min())
    steps, method, _ = planner.forecast_scene(start, target, [ball], clearance=0.05)
    assert math.isfinite(steps) and method in ("critic", "planner")
    for bad in (-0.1, 2.0, float("nan")):
        with pytest.raises(ValueError, match="clearance"):
            planner.plan_anytime(start, target, [ball], clearance=bad)


def test_generate_scene_is_the_clis_scene_and_plans(cli, tmp_path):
    out = subprocess.run(
        [cli, "generate", "--kind", "POLY", "--seed", "4", "--index", "2", "--distance", "2,3"],
        capture_output=True,
        text=True,
        check=True,
    )
    ref = json.loads(out.stdout)
    s = footstepnet.generate_scene("poly", 4, 2, distance=(2.0, 3.0))
    assert tuple(ref["start"]["pose"]) == s["start"] and ref["start"]["foot"] == s["start_foot"]
    assert tuple(ref["target"]["pose"]) == s["target"] and ref["target"]["foot"] == s["target_foot"]
    assert [[*c["center"], c["radius"]] for c in ref.get("circles", [])] == [list(o) for o in s["obstacles"]]
    assert [[list(v) for v in poly] for poly in s["polygons"]] == ref["polygons"] and s["polygons"]
    assert 2.0 <= math.dist(s["start"][:2], s["target"][:2]) < 3.0 + 1e-9
    plan = footstepnet.Planner().plan_anytime(**s, budget_rounds=2)
    assert plan.valid, plan.problems
    # Drawn for another robot's feet, as the CLI's --robot; bad kinds and ranges raise.
    toml = REPO / "configs/robots/nao-like.toml"
    out = subprocess.run(
        [cli, "generate", "--kind", "CLUTTER", "--index", "17", "--robot", str(toml)],
        capture_output=True,
        text=True,
        check=True,
    )
    ref = json.loads(out.stdout)
    s = footstepnet.generate_scene("CLUTTER", index=17, robot=footstepnet.Robot.from_toml(toml))
    # (Scene 17 is one the two robots draw differently: a Sigmaban draw the NAO-like feet reject.)
    assert s != footstepnet.generate_scene("CLUTTER", index=17)
    assert tuple(ref["target"]["pose"]) == s["target"]
    assert [[*c["center"], c["radius"]] for c in ref["circles"]] == [list(o) for o in s["obstacles"]]
    with pytest.raises(ValueError, match="unknown situation"):
        footstepnet.generate_scene("HEDGE")
    with pytest.raises(ValueError, match="FO is the paper's"):
        footstepnet.generate_scene("FO", distance=(2.0, 3.0))
    with pytest.raises(ValueError, match="distance range"):
        footstepnet.generate_scene("WALL", distance=(3.0, 2.0))


def test_forecast_scenes_plans_kick_spots_beside_the_ball():
    p = footstepnet.Planner()
    ball = [(1.0, 0.0, 0.07)]
    spots = [(0.85, -0.05, 0.0), (1.0, 0.15, -math.pi / 2), (1.15, 0.05, math.pi)]
    fcs, best = p.forecast_scenes((0.0, 0.0, 0.0), spots, ball)
    # Beside the ball the critic's value is steps too high: every spot is planned.
    assert [m for _, m, _ in fcs] == ["planner"] * 3
    steps = [s for s, _, _ in fcs]
    assert all(s == int(s) for s in steps) and steps[best] == min(steps)
    # Clear targets alone stay the critic's, and agree with forecast_scene.
    clear = [(1.0, 0.6, 0.0), (0.5, -0.8, 0.0)]
    fcs, best = p.forecast_scenes((0.0, 0.0, 0.0), clear, ball)
    assert [m for _, m, _ in fcs] == ["critic"] * 2
    for (s, _, _), t in zip(fcs, clear):
        assert s == pytest.approx(p.forecast_scene((0.0, 0.0, 0.0), t, ball)[0])
    # A bad candidate names itself.
    with pytest.raises(ValueError, match="candidate 1"):
        p.forecast_scenes((0.0, 0.0, 0.0), [(1.0, 0.6, 0.0), (1.0, 0.0, 0.0)], [(1.0, 0.0, 0.2)])
    with pytest.raises(ValueError, match="candidate 1: target pose must be finite"):
        p.forecast_scenes((0.0, 0.0, 0.0), [(1.0, 0.6, 0.0), (1.0, math.nan, 0.0)], ball)
    # A bad obstacle is no candidate's.
    with pytest.raises(ValueError, match="circle 0") as e:
        p.forecast_scenes((0.0, 0.0, 0.0), [(1.0, 0.6, 0.0)], [(1.0, 0.0, -0.2)])
    assert "candidate" not in str(e.value)


def test_re_planning_walks_on_from_the_previous_plan():
    """From each footstep of a plan round a wall, with the plan given: never longer than
    its rest, and where the planner alone plans a longer way from there, the rest comes
    back (the library's `AnytimeOptions::previous`)."""
    p = footstepnet.Planner()
    s = footstepnet.generate_scene("WALL", 0, 0)
    whole = p.plan_anytime(**s, budget_rounds=6)
    assert whole.valid, whole.problems
    kept = 0
    for k in range(1, whole.steps - 1):
        here = dict(s, start=tuple(whole.footsteps[k]), start_foot=whole.feet[k])
        afresh = p.plan_anytime(**here, budget_rounds=1)
        walked = p.plan_anytime(**here, budget_rounds=1, previous=whole)
        assert walked.valid and walked.steps <= whole.steps - k, (k, walked.steps)
        assert np.array_equal(walked.footsteps[0], whole.footsteps[k])
        if afresh.steps > whole.steps - k:
            assert walked.source.startswith("previous-plan"), (k, walked.source)
            kept += 1
    assert kept > 0, "the planner alone always did as well: the test shows nothing"
