"""Gymnasium environments of the reference's 15 ids, stepped in Rust.

Same spaces, time limits (``TimeLimit`` via the registration), reset options and (empty)
info dicts as footstepnet_envs (``gym_footsteps_planning``). Differences: ``reset(seed=...)``
seeds everything (deterministic), rewards are Python floats, observations are float32 and
clipped into the declared box (only positions beyond √32 m from the support foot are
affected), and the collision test is the exact rectangle–circle one unless
``collision="corners"`` (the reference's corner test) is passed to ``gymnasium.make``.
"""

from __future__ import annotations

import json
from typing import Any, Optional

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector.utils import batch_space

from . import _footstepnet as _native

#: The reference's registered ids and their ``max_episode_steps`` (its
#: ``gym_footsteps_planning/__init__.py``).
ENV_IDS: dict[str, int] = {}
for _scene, _limit in [
    ("", 50),
    ("-withball", 50),
    ("-multigoal", 70),
    ("-withball-multigoal", 90),
    ("-obstacle-multigoal", 90),
]:
    for _foot in ("right", "left", "any"):
        ENV_IDS[f"footsteps-planning-{_foot}{_scene}-v0"] = _limit

_SQRT32 = np.float32(np.sqrt(2 * 4**2))
OBS_LOW = np.array([-_SQRT32, -_SQRT32, -1, -1, 0, -_SQRT32, -_SQRT32, 0], dtype=np.float32)
OBS_HIGH = np.array([_SQRT32, _SQRT32, 1, 1, 1, _SQRT32, _SQRT32, 0.25], dtype=np.float32)


def _preset(env_id: str) -> str:
    name = env_id.split("/")[-1]
    if name.startswith("footsteps-planning-"):
        name = name[len("footsteps-planning-") :]
    if name.endswith("-v0"):
        name = name[: -len("-v0")]
    return name


def _options_json(options: Optional[dict]) -> Optional[str]:
    if not options:
        return None
    if not isinstance(options, dict):
        raise ValueError(f"reset options must be a dict, got {type(options).__name__}")
    return json.dumps(options, default=lambda o: o.tolist() if hasattr(o, "tolist") else str(o))


def _spaces(action_high) -> tuple[spaces.Box, spaces.Box]:
    high = np.array(action_high, dtype=np.float32)
    return spaces.Box(-high, high, dtype=np.float32), spaces.Box(OBS_LOW, OBS_HIGH, dtype=np.float32)


class FootstepsPlanningEnv(gym.Env):
    """One footstep-planning environment (a preset of the Rust crate).

    Args:
        preset: a preset name (``"any-obstacle-multigoal"``) or a full id.
        collision: ``"exact"`` (rectangle–circle, default) or ``"corners"`` (the reference's
            test: a foot corner strictly inside the obstacle).
        render_mode: only ``None``.

    Reset options (each optional, as the reference): ``start_foot_pose`` ``[x, y, θ]``,
    ``start_support_foot`` (``"left"``/``"right"``), ``target_foot_pose``,
    ``target_support_foot``, ``obstacle_radius``, and our ``obstacle_position`` ``[x, y]``.
    """

    metadata = {"render_modes": []}

    def __init__(self, preset: str = "any", collision: str = "exact", render_mode: Optional[str] = None):
        if render_mode is not None:
            raise ValueError(f"render_mode {render_mode!r} is not supported (use Planner.plan(...).svg())")
        self._env = _native.Env(_preset(preset), collision)
        self.preset = _preset(preset)
        self.action_space, self.observation_space = _spaces(self._env.action_high)
        self.render_mode = None
        self._seeded = False

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        if seed is None and not self._seeded:
            seed = int(self.np_random.integers(0, 2**63))
        self._seeded = True
        return self._env.reset(seed, _options_json(options)), {}

    def step(self, action):
        return self._env.step(action)

    def state(self) -> dict[str, Any]:
        """Support and target feet and poses, and the obstacle ``(x, y, r)`` or ``None``."""
        return self._env.state()


def register_envs() -> None:
    """Registers the 15 ids with gymnasium (done on ``import footstepnet``)."""
    for env_id, limit in ENV_IDS.items():
        if env_id in gym.registry:
            continue
        gym.register(
            id=env_id,
            entry_point="footstepnet.envs:FootstepsPlanningEnv",
            max_episode_steps=limit,
            kwargs={"preset": _preset(env_id)},
            vector_entry_point="footstepnet.envs:VectorEnv",
        )


_AUTORESET = {
    "next_step": gym.vector.AutoresetMode.NEXT_STEP,
    "same_step": gym.vector.AutoresetMode.SAME_STEP,
    gym.vector.AutoresetMode.NEXT_STEP: gym.vector.AutoresetMode.NEXT_STEP,
    gym.vector.AutoresetMode.SAME_STEP: gym.vector.AutoresetMode.SAME_STEP,
    "NextStep": gym.vector.AutoresetMode.NEXT_STEP,
    "SameStep": gym.vector.AutoresetMode.SAME_STEP,
}


class VectorEnv(gym.vector.VectorEnv):
    """N environments of one id stepped in Rust (gymnasium 1.x ``VectorEnv``).

    Args:
        env_id: one of :data:`ENV_IDS` (or a preset name with ``max_episode_steps``).
        num_envs: number of environments.
        max_episode_steps: the time limit (default: the id's registered one).
        collision: ``"exact"`` or ``"corners"``.
        autoreset_mode: ``"next_step"`` (gymnasium's default: the step after an episode
            ends resets that environment, ignoring its action, with reward 0) or
            ``"same_step"`` (reset at once; the last observation is in
            ``info["final_obs"]``, with ``info["_final_obs"]`` its mask).

    ``reset(seed=s)`` seeds environment ``i`` with ``s + i``, so environment ``i`` steps
    exactly as ``gymnasium.make(env_id)`` reset with seed ``s + i``.
    """

    metadata = {"autoreset_mode": gym.vector.AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        env_id: Optional[str] = None,
        num_envs: int = 1,
        max_episode_steps: Optional[int] = None,
        collision: str = "exact",
        autoreset_mode: Any = "next_step",
        render_mode: Optional[str] = None,
        preset: Optional[str] = None,
    ):
        # gymnasium.make_vec(id, num_envs) passes the registration's `preset`.
        if env_id is None:
            env_id = "any" if preset is None else preset
        if render_mode is not None:
            raise ValueError("render_mode is not supported")
        mode = _AUTORESET.get(autoreset_mode)
        if mode is None:
            raise ValueError(f"autoreset_mode must be next_step or same_step, got {autoreset_mode!r}")
        if max_episode_steps is None:
            key = env_id if env_id in ENV_IDS else f"footsteps-planning-{_preset(env_id)}-v0"
            if key not in ENV_IDS:
                raise ValueError(f"max_episode_steps is needed for {env_id!r} (not a registered id)")
            max_episode_steps = ENV_IDS[key]
        self.metadata = {"autoreset_mode": mode}
        self.spec = None
        self.render_mode = None
        self.num_envs = int(num_envs)
        self._same_step = mode == gym.vector.AutoresetMode.SAME_STEP
        self._env = _native.VecEnv(_preset(env_id), self.num_envs, int(max_episode_steps), collision, self._same_step)
        one = _native.Env(_preset(env_id), collision)
        self.single_action_space, self.single_observation_space = _spaces(one.action_high)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._seeded = False

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        if seed is not None and not isinstance(seed, int):
            raise ValueError("VectorEnv.reset takes one int seed (environment i gets seed + i)")
        super().reset(seed=seed)
        if seed is None and not self._seeded:
            seed = int(self.np_random.integers(0, 2**62))
        self._seeded = True
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if mask is not None:
            mask = [bool(m) for m in np.asarray(mask).reshape(-1)]
        return self._env.reset(seed, _options_json(options), mask), {}

    def step(self, actions):
        obs, rewards, terminated, truncated, final = self._env.step(np.asarray(actions))
        info: dict[str, Any] = {}
        if final is not None:
            final_obs, ended = final
            if ended.any():
                info["final_obs"] = np.array([final_obs[i] if ended[i] else None for i in range(self.num_envs)], dtype=object)
                info["_final_obs"] = ended
                info["final_info"] = {}
        return obs, rewards, terminated, truncated, info
