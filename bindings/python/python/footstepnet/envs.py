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
        render_mode: ``None`` or ``"rgb_array"`` (``render()`` returns a top-down
            ``(256, 256, 3)`` uint8 image: the footsteps since the reset, the support foot,
            the target and the obstacle; what Stable-Baselines3's ``make_vec_env`` and
            video recorders ask for). For a picture of a plan, ``Planner.plan(...).svg()``.

    Reset options (each optional, as the reference): ``start_foot_pose`` ``[x, y, θ]``,
    ``start_support_foot`` (``"left"``/``"right"``), ``target_foot_pose``,
    ``target_support_foot``, ``obstacle_radius``, and our ``obstacle_position`` ``[x, y]``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(self, preset: str = "any", collision: str = "exact", render_mode: Optional[str] = None):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(
                f"render_mode {render_mode!r} is not supported: None or 'rgb_array' "
                "(for a picture of a plan, Planner.plan(...).svg())"
            )
        self._env = _native.Env(_preset(preset), collision)
        self.preset = _preset(preset)
        self.action_space, self.observation_space = _spaces(self._env.action_high)
        self.render_mode = render_mode
        self._seeded = False
        self._trail: list[tuple[str, tuple[float, float, float]]] = []

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        if seed is None and not self._seeded:
            seed = int(self.np_random.integers(0, 2**63))
        self._seeded = True
        r = (options or {}).get("obstacle_radius") if isinstance(options, dict) else None
        if r is not None and not (0.0 <= float(r) <= float(OBS_HIGH[7])):
            raise ValueError(
                f"obstacle_radius must be in [0, {float(OBS_HIGH[7])}] m (the observation box), got {r}"
            )
        obs = self._env.reset(seed, _options_json(options))
        if self.render_mode is not None:
            st = self._env.state()
            self._trail = [(st["support_foot"], st["support_pose"])]
        return obs, {}

    def step(self, action):
        out = self._env.step(action)
        if self.render_mode is not None:
            st = self._env.state()
            self._trail.append((st["support_foot"], st["support_pose"]))
        return out

    def render(self):
        """The scene as an RGB image (``render_mode="rgb_array"``), else ``None``."""
        if self.render_mode != "rgb_array":
            return None
        return render_rgb(self._env.state(), self._trail)

    def state(self) -> dict[str, Any]:
        """Support and target feet and poses, and the obstacle ``(x, y, r)`` or ``None``."""
        return self._env.state()


#: The Sigmaban foot of the reference's environments (length, width), m.
_FOOT = (0.14, 0.08)
_COLORS = {
    "left": np.array([60, 110, 200], np.uint8),
    "right": np.array([40, 160, 90], np.uint8),
    "target": np.array([235, 140, 30], np.uint8),
    "obstacle": np.array([200, 60, 60], np.uint8),
}


def render_rgb(state: dict[str, Any], trail: Optional[list] = None, size: int = 256) -> np.ndarray:
    """A top-down ``(size, size, 3)`` uint8 image of an environment's ``state()``: the
    footsteps of ``trail`` (``(foot, (x, y, θ))``, older ones paler), the support foot,
    the target foot (orange) and the obstacle (red), on a white field with a 0.5 m grid,
    x to the right and y up, framed round all of them."""
    feet = list(trail or []) + [(state["support_foot"], state["support_pose"])]
    pts = [p[:2] for _, p in feet] + [state["target_pose"][:2]]
    obstacle = state.get("obstacle")
    if obstacle is not None:
        ox, oy, r = obstacle
        pts += [(ox - r, oy - r), (ox + r, oy + r)]
    lo = np.min(np.array(pts, float), axis=0) - 0.3
    hi = np.max(np.array(pts, float), axis=0) + 0.3
    half = max(float(np.max(hi - lo)) / 2.0, 0.5)
    centre = (lo + hi) / 2.0
    scale = size / (2.0 * half)  # pixels per metre
    img = np.full((size, size, 3), 255, np.uint8)
    # World coordinates of every pixel centre (row 0 at the top: y up).
    cols = (np.arange(size) + 0.5) / scale + centre[0] - half
    rows = centre[1] + half - (np.arange(size) + 0.5) / scale
    X, Y = np.meshgrid(cols, rows)
    step = 0.5
    grid = (np.abs(X / step - np.round(X / step)) * step * scale < 0.5) | (
        np.abs(Y / step - np.round(Y / step)) * step * scale < 0.5
    )
    img[grid] = (225, 225, 225)
    if obstacle is not None:
        img[(X - ox) ** 2 + (Y - oy) ** 2 <= r * r] = _COLORS["obstacle"]

    def foot(pose, color, fill: bool = True) -> None:
        x, y, th = pose
        c, s = np.cos(th), np.sin(th)
        u = (X - x) * c + (Y - y) * s
        v = -(X - x) * s + (Y - y) * c
        inside = (np.abs(u) <= _FOOT[0] / 2) & (np.abs(v) <= _FOOT[1] / 2)
        if fill:
            img[inside] = color
        else:
            edge = 1.5 / scale
            img[inside & ((np.abs(u) >= _FOOT[0] / 2 - edge) | (np.abs(v) >= _FOOT[1] / 2 - edge))] = color

    n = len(feet)
    for i, (f, p) in enumerate(feet):
        # Older footsteps fade towards white.
        fade = 0.65 * (1.0 - (i + 1) / n) if n > 1 else 0.0
        col = (_COLORS[f] * (1.0 - fade) + 255 * fade).astype(np.uint8)
        foot(p, col)
    foot(state["target_pose"], _COLORS["target"], fill=False)
    return img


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
        # An unknown preset is named as such (before asking for its time limit).
        one = _native.Env(_preset(env_id), collision)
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
        self.single_action_space, self.single_observation_space = _spaces(one.action_high)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._seeded = False

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        if isinstance(seed, (list, tuple, np.ndarray)):
            return self._reset_each(list(seed), options)
        if isinstance(seed, np.integer):
            seed = int(seed)
        if seed is not None and not isinstance(seed, int):
            raise ValueError("VectorEnv.reset takes an int seed (environment i gets seed + i) or a list of num_envs seeds")
        super().reset(seed=seed)
        if seed is None and not self._seeded:
            seed = int(self.np_random.integers(0, 2**62))
        self._seeded = True
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if mask is not None:
            mask = [bool(m) for m in np.asarray(mask).reshape(-1)]
        return self._env.reset(seed, _options_json(options), mask), {}

    def _reset_each(self, seeds: list, options: Optional[dict]):
        """gymnasium's list of seeds: environment i reset with seeds[i] (as a single
        environment reset with it), one masked reset each."""
        if len(seeds) != self.num_envs:
            raise ValueError(f"reset got {len(seeds)} seeds for {self.num_envs} environments")
        options = dict(options or {})
        if options.pop("reset_mask", None) is not None:
            raise ValueError("reset takes a list of seeds or a reset_mask, not both")
        opts = _options_json(options)
        obs = None
        for i, s in enumerate(seeds):
            if s is None:
                s = int(self.np_random.integers(0, 2**62))
            s = int(s)
            if not 0 <= s < 2**64:
                raise ValueError(f"seed {s} of environment {i} must be in [0, 2**64)")
            mask = [j == i for j in range(self.num_envs)]
            # The native reset seeds environment i with (seed + i) mod 2**64.
            obs = self._env.reset((s - i) % 2**64, opts, mask)
        self._seeded = True
        return obs, {}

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
