"""The 15 gymnasium environments: registration, checkers, determinism, parity, vector env."""

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import footstepnet
from footstepnet import ENV_IDS

IDS = sorted(ENV_IDS)


def test_the_fifteen_reference_ids_are_registered_with_their_limits():
    assert len(IDS) == 15
    for env_id in IDS:
        spec = gym.spec(env_id)
        assert spec.max_episode_steps == ENV_IDS[env_id]
    assert gym.spec("footsteps-planning-any-withball-v0").max_episode_steps == 50
    assert gym.spec("footsteps-planning-right-obstacle-multigoal-v0").max_episode_steps == 90
    assert gym.spec("footsteps-planning-left-multigoal-v0").max_episode_steps == 70


@pytest.mark.parametrize("env_id", IDS)
def test_gymnasium_check_env_passes_without_warnings(env_id):
    env = gym.make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_sb3_rules_reward_float_obs_in_space_seeding(env_id):
    env = gym.make(env_id)
    high = np.array([0.08, 0.04, math.radians(20)], dtype=np.float32)
    assert env.action_space == gym.spaces.Box(-high, high, dtype=np.float32)
    assert env.observation_space.shape == (8,)
    assert env.observation_space.dtype == np.float32
    np.testing.assert_allclose(env.observation_space.high[[0, 1, 5, 6, 7]], [math.sqrt(32)] * 4 + [0.25], rtol=1e-6)

    def run(seed):
        obs, info = env.reset(seed=seed)
        assert info == {}
        env.action_space.seed(seed)
        out = [obs]
        for _ in range(120):
            obs, r, term, trunc, info = env.step(env.action_space.sample())
            assert type(r) is float, type(r)
            assert isinstance(term, bool) and isinstance(trunc, bool)
            assert obs.dtype == np.float32 and obs in env.observation_space
            assert info == {}
            out.append((obs, r, term, trunc))
            if term or trunc:
                break
        return out

    a, b, c = run(3), run(3), run(4)
    assert len(a) == len(b)
    for x, y in zip(a, b):
        assert np.array_equal(x[0], y[0]) if isinstance(x, tuple) else np.array_equal(x, y)
        if isinstance(x, tuple):
            assert x[1:] == y[1:]
    assert not np.array_equal(a[0], c[0])
    # The episode is cut at the reference's limit.
    env.reset(seed=0, options={"start_foot_pose": [1.9, 1.9, 0.0], "target_foot_pose": [-1.9, -1.9, 0.0]})
    zero = np.zeros(3, dtype=np.float32)
    for t in range(ENV_IDS[env_id]):
        _, _, term, trunc, _ = env.step(zero)
        assert not term
    assert trunc


def test_reset_options_as_the_reference():
    env = gym.make("footsteps-planning-any-obstacle-multigoal-v0")
    obs, _ = env.reset(
        seed=1,
        options={
            "start_foot_pose": np.array([0.5, 0.0, 0.0]),
            "start_support_foot": "right",
            "target_foot_pose": [1.5, 0.0, 0.0],
            "target_support_foot": "right",
            "obstacle_radius": 0.1,
        },
    )
    np.testing.assert_allclose(obs, [1.0, 0.0, 1.0, 0.0, 1.0, -0.2, 0.0, 0.1], atol=1e-6)
    s = env.unwrapped.state()
    assert s["support_foot"] == "right" and s["target_foot"] == "right"
    assert s["obstacle"] == pytest.approx((0.3, 0.0, 0.1))


def test_bad_input_raises_value_error():
    env = gym.make("footsteps-planning-any-withball-v0").unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must be finite"):
        env.step(np.array([np.nan, 0.0, 0.0], dtype=np.float32))
    with pytest.raises(ValueError, match="3 entries"):
        env.step([0.1, 0.0])
    with pytest.raises(ValueError, match="sequence of 3 numbers"):
        env.step("forward")
    with pytest.raises(ValueError, match="unknown field"):
        env.reset(options={"start_pose": [0, 0, 0]})
    with pytest.raises(ValueError, match="obstacle_radius"):
        env.reset(options={"obstacle_radius": -1.0})
    plain = gym.make("footsteps-planning-any-v0").unwrapped
    with pytest.raises(ValueError, match="no obstacle"):
        plain.reset(options={"obstacle_radius": 0.1})
    with pytest.raises(ValueError, match="unknown preset"):
        footstepnet.FootstepsPlanningEnv("sideways")
    with pytest.raises(ValueError, match="collision"):
        footstepnet.FootstepsPlanningEnv("any", collision="circles")
    # Beyond the observation box's radius, or absurd poses: errors, not clipped or NaN
    # observations.
    with pytest.raises(ValueError, match="observation box"):
        env.reset(options={"obstacle_radius": 5.0})
    with pytest.raises(ValueError, match="out of range"):
        env.reset(options={"start_foot_pose": [1e308, 0, 0]})
    with pytest.raises(ValueError, match="render_mode"):
        footstepnet.FootstepsPlanningEnv("any", render_mode="ansi")


def test_vector_env_takes_a_list_of_seeds():
    """gymnasium's reset(seed=[...]): environment i as a single one reset with seed i."""
    v = footstepnet.VectorEnv("footsteps-planning-any-withball-v0", 3)
    seeds = [7, 0, 123]
    obs, _ = v.reset(seed=seeds)
    for i, s in enumerate(seeds):
        o, _ = gym.make("footsteps-planning-any-withball-v0").reset(seed=s)
        assert np.array_equal(o, obs[i])
    same, _ = v.reset(seed=np.int64(7))
    listed, _ = v.reset(seed=[7, 8, 9])
    assert np.array_equal(same, listed)
    with pytest.raises(ValueError, match="2 seeds for 3"):
        v.reset(seed=[1, 2])


def test_rgb_array_renders_the_scene():
    """What SB3's make_vec_env and video recorders ask for: gym.make(id, render_mode=
    "rgb_array"), then render() after each step."""
    env = gym.make("footsteps-planning-any-withball-v0", render_mode="rgb_array")
    env.reset(seed=3)
    first = env.render()
    assert first.shape == (256, 256, 3) and first.dtype == np.uint8
    for _ in range(4):
        env.step(np.array([0.08, 0.0, 0.0], dtype=np.float32))
    img = env.render()
    assert img.shape == (256, 256, 3)
    # The ball (red), the target (orange) and the support foot (left blue, right green)
    # are drawn; the earlier footsteps paler.
    colors = {tuple(int(v) for v in c) for c in img.reshape(-1, 3)}
    support = (60, 110, 200) if env.unwrapped.state()["support_foot"] == "left" else (40, 160, 90)
    for c in [(200, 60, 60), (235, 140, 30), support]:
        assert c in colors, c
    assert not np.array_equal(first, img)
    plain = gym.make("footsteps-planning-any-v0")
    plain.reset(seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert plain.render() is None


def test_replays_the_reference_transitions(parity_episodes):
    """The recorded episodes of footstepnet_envs (tests/data, from shared/parity) through
    the Python environment with the reference's corner collision test."""
    assert len(parity_episodes) == 80
    n = 0
    for k, ep in enumerate(parity_episodes):
        env = gym.make(f"footsteps-planning-{ep['preset']}-v0", collision="corners").unwrapped
        opts = dict(ep["reset"])
        if "target_support_foot" not in opts:
            start = opts["start_support_foot"]
            other = "left" if start == "right" else "right"
            opts["target_support_foot"] = start if ep["obs0"][4] == 1.0 else other
        obs, _ = env.reset(seed=k, options=opts)
        np.testing.assert_allclose(obs, ep["obs0"], atol=1e-4, err_msg=f"episode {k} obs0")
        for t, s in enumerate(ep["steps"]):
            obs, r, term, _, _ = env.step(np.array(s["action"]))
            np.testing.assert_allclose(obs, s["obs"], atol=1e-4, err_msg=f"episode {k} step {t}")
            assert abs(r - s["reward"]) <= 1e-4, (k, t, r, s["reward"])
            assert term == s["terminated"], (k, t)
            n += 1
    assert n == 2285


@pytest.mark.parametrize("env_id", ["footsteps-planning-any-obstacle-multigoal-v0", "footsteps-planning-right-v0"])
def test_vector_env_equals_n_single_envs(env_id):
    n = 5
    venv = footstepnet.VectorEnv(env_id, n)
    assert venv.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    singles = [gym.make(env_id) for _ in range(n)]
    obs, _ = venv.reset(seed=100)
    assert obs.shape == (n, 8) and obs.dtype == np.float32
    for i, e in enumerate(singles):
        o, _ = e.reset(seed=100 + i)
        assert np.array_equal(o, obs[i])
    rng = np.random.default_rng(0)
    done = np.zeros(n, dtype=bool)
    ends = 0
    for t in range(300):
        acts = rng.uniform(venv.single_action_space.low, venv.single_action_space.high, size=(n, 3)).astype(np.float32)
        obs, rew, term, trunc, info = venv.step(acts)
        assert rew.dtype == np.float64 and obs in venv.observation_space
        for i, e in enumerate(singles):
            if done[i]:  # next-step autoreset: this step resets, reward 0
                o, _ = e.reset()
                assert np.array_equal(o, obs[i]) and rew[i] == 0.0 and not term[i] and not trunc[i]
            else:
                o, r, te, tr, _ = e.step(acts[i])
                assert np.array_equal(o, obs[i]), (t, i)
                assert r == rew[i] and te == term[i] and tr == trunc[i], (t, i)
        done = term | trunc
        ends += int(done.sum())
    assert ends >= n, "each environment ended at least once"


def test_same_step_autoreset_and_make_vec():
    env_id = "footsteps-planning-any-v0"
    a = footstepnet.VectorEnv(env_id, 3, autoreset_mode="same_step")
    b = footstepnet.VectorEnv(env_id, 3)
    oa, _ = a.reset(seed=7)
    ob, _ = b.reset(seed=7)
    assert np.array_equal(oa, ob)
    zero = np.zeros((3, 3), dtype=np.float32)
    for _ in range(50):
        oa, ra, ta, tra, info = a.step(zero)
        ob, rb, tb, trb, _ = b.step(zero)
    assert tra.all() and trb.all()
    assert np.array_equal(info["_final_obs"], tra)
    for i in range(3):
        assert np.array_equal(info["final_obs"][i], ob[i])
    ob2, rb2, _, _, _ = b.step(zero)  # next-step mode resets now
    assert np.array_equal(ob2, oa) and (rb2 == 0).all()

    v = gym.make_vec("footsteps-planning-left-withball-v0", num_envs=4)
    assert isinstance(v, footstepnet.VectorEnv) and v.num_envs == 4
    o, _ = v.reset(seed=0)
    assert o.shape == (4, 8)
    with pytest.raises(ValueError, match="shape"):
        v.step(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="finite"):
        v.step(np.full((4, 3), np.inf))
    with pytest.raises(ValueError, match="autoreset_mode"):
        footstepnet.VectorEnv(env_id, 2, autoreset_mode="disabled")
    with pytest.raises(ValueError, match="num_envs"):
        footstepnet.VectorEnv(env_id, 0)
