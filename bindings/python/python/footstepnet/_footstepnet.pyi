"""Type stubs of the native module (Rust, PyO3). Units: metres and radians."""

from os import PathLike
from typing import Any, Callable, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

_Pose = Sequence[float]  # (x, y, θ)
_Obstacles = Optional[Union[Sequence[Sequence[float]], npt.NDArray[np.float64]]]  # rows (x, y, r)
_Path = Union[str, PathLike[str]]
_Polygons = Optional[Sequence[Sequence[Sequence[float]]]]  # convex vertex lists [(x, y), ...]

class Env:
    """One environment of a preset, without time limit (gymnasium's TimeLimit truncates)."""

    def __init__(self, preset: str, collision: str = "exact") -> None: ...
    def reset(self, seed: Optional[int] = None, options: Optional[str] = None) -> npt.NDArray[np.float32]:
        """Resets (re-seeding when `seed` is given); `options` is a JSON object of the reset options."""
    def step(self, action: Union[Sequence[float], npt.NDArray[Any]]) -> tuple[npt.NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """`(obs, reward, terminated, False, {})`; raises ValueError for a non-finite or mis-sized action."""
    def state(self) -> dict[str, Any]: ...
    @property
    def action_high(self) -> tuple[float, float, float]: ...

class VecEnv:
    """N environments stepped in Rust with next-step or same-step autoreset."""

    def __init__(self, preset: str, num_envs: int, max_episode_steps: int, collision: str = "exact", same_step: bool = False) -> None: ...
    def reset(self, seed: Optional[int] = None, options: Optional[str] = None, mask: Optional[Sequence[bool]] = None) -> npt.NDArray[np.float32]: ...
    def step(
        self, actions: npt.NDArray[Any]
    ) -> tuple[
        npt.NDArray[np.float32],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        Optional[tuple[npt.NDArray[np.float32], npt.NDArray[np.bool_]]],
    ]: ...
    @property
    def num_envs(self) -> int: ...

class Robot:
    """A biped's geometry and step limits (distances in m, angles in degrees)."""

    foot_length: float
    foot_width: float
    feet_spacing: float
    max_forward: float
    max_backward: float
    max_lateral: float
    max_rotation_deg: float
    distance_tolerance: float
    angle_tolerance_deg: float
    def __init__(self, **fields: float) -> None:
        """The default robot (Sigmaban), with any fields replaced; ValueError for an unknown or invalid field."""
    @staticmethod
    def from_toml(path: _Path) -> Robot: ...
    def to_dict(self) -> dict[str, float]: ...

class Model:
    """A trained model: `Model()` is the embedded default, `Model(path)` a saved folder."""

    def __init__(self, path: Optional[_Path] = None) -> None: ...
    @staticmethod
    def default() -> Model: ...
    @staticmethod
    def load(path: _Path) -> Model: ...
    def save(self, path: _Path) -> None: ...
    @property
    def meta(self) -> dict[str, Any]: ...
    @property
    def robot(self) -> Robot: ...
    def act(self, obs: Sequence[float]) -> tuple[float, float, float]:
        """The deterministic actor's physical action (dx, dy, dθ) for an 8-float observation."""

class Plan:
    """A planned footstep sequence."""

    @property
    def footsteps(self) -> npt.NDArray[np.float64]:
        """(K, 3) world poses x, y, θ; row 0 is the start support foot."""
    @property
    def feet(self) -> list[str]: ...
    @property
    def steps(self) -> int: ...
    @property
    def reached(self) -> bool: ...
    @property
    def valid(self) -> bool: ...
    @property
    def problems(self) -> list[str]: ...
    @property
    def source(self) -> Optional[str]:
        """The anytime planner's method that produced the plan (None for a roll-out plan)."""
    def to_json(self) -> str: ...
    def svg(self, numbers: bool = False, title: Optional[str] = None) -> str: ...
    def __len__(self) -> int: ...

class Planner:
    """The actor (roll-out planner) and critic (forecast) of a model."""

    def __init__(self, model: Optional[Model] = None, robot: Optional[Robot] = None) -> None: ...
    def plan(
        self,
        start: _Pose,
        target: _Pose,
        obstacles: _Obstacles = None,
        polygons: _Polygons = None,
        *,
        start_foot: str = "left",
        target_foot: str = "right",
        horizon: Optional[int] = None,
        max_steps: int = 200,
        rollouts: int = 16,
        seed: int = 0,
        guard: bool = True,
        allow_start_in_obstacle: bool = False,
        clearance: float = 0.0,
    ) -> Plan:
        """The roll-out planner, as `footstepnet plan --rollouts 16` (same defaults); ValueError for bad input."""
    def plan_anytime(
        self,
        start: _Pose,
        target: _Pose,
        obstacles: _Obstacles = None,
        polygons: _Polygons = None,
        *,
        start_foot: str = "left",
        target_foot: str = "right",
        budget_ms: Optional[float] = None,
        budget_rounds: Optional[int] = None,
        max_steps: int = 200,
        seed: int = 0,
        allow_start_in_obstacle: bool = False,
        clearance: float = 0.0,
        horizon: Optional[int] = None,
        previous: Optional[Plan] = None,
    ) -> Plan:
        """The anytime planner, as `footstepnet plan` (the CLI's default budget; budget_rounds for a reproducible plan); clearance (m, 0-1) grows every obstacle first, as `--clearance`; horizon keeps the plan's first H steps, as `--horizon`; previous is the plan being walked, to start from, as `--previous`."""
    def forecast_scene(
        self,
        start: _Pose,
        target: _Pose,
        obstacles: _Obstacles = None,
        polygons: _Polygons = None,
        *,
        start_foot: str = "left",
        target_foot: str = "right",
        clearance: float = 0.0,
    ) -> tuple[float, str, bool]:
        """(steps, method, in_training_range): method "critic", "planner" (an anytime plan, inf if none) "proof" (start proved trapped: no plan, inf) or "bound" (no plan of at most 200 steps reaches it, inf)."""
    def forecast_scenes(
        self,
        start: _Pose,
        targets: Sequence[_Pose],
        obstacles: _Obstacles = None,
        polygons: _Polygons = None,
        *,
        start_foot: str = "left",
        target_foot: str = "right",
        clearance: float = 0.0,
    ) -> tuple[list[tuple[float, str, bool]], Optional[int]]:
        """([(steps, method, in_training_range), ...], best): candidate targets forecast so that their steps compare (where methods would mix, up to 16 critic ones are planned too); best is the index of the fewest finite steps, None if none."""
    def forecast(self, start: _Pose, target: _Pose, obstacles: _Obstacles = None, *, start_foot: str = "left", target_foot: str = "right") -> tuple[float, float]:
        """(steps, q): the critic's estimate of the steps to the target."""
    def forecast_batch(
        self,
        start: _Pose,
        targets: npt.NDArray[np.float64],
        obstacles: _Obstacles = None,
        *,
        start_foot: str = "left",
        target_feet: Optional[Union[str, Sequence[str]]] = None,
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], Optional[int]]:
        """(steps, q, best) for (M, 3) candidate targets."""
    @property
    def robot(self) -> Robot: ...

def evaluate(
    model: Optional[Model] = None,
    env: str = "general",
    episodes: int = 300,
    seed: int = 1_000_000,
    *,
    collision: str = "exact",
    planner: bool = False,
    rollouts: int = 1,
    guard: bool = False,
) -> dict[str, Any]:
    """Success, collision and truncation rates and step statistics on fixed episodes."""

def generate_scene(
    kind: str,
    seed: int = 0,
    index: int = 0,
    *,
    distance: Optional[tuple[float, float]] = None,
    robot: Optional[Robot] = None,
) -> dict[str, Any]:
    """Scene ``index`` of a generated kind (``WALL``, ``CLUTTER``, ``POLY``, ``BORDER``; the
    paper's ``NO``, ``AO``, ``FO``), the one ``footstepnet generate`` writes, as the keyword
    arguments of ``Planner.plan_anytime``: ``start``, ``target``, ``obstacles``,
    ``polygons``, ``start_foot``, ``target_foot``. ``distance=(lo, hi)`` draws start and
    target that far apart (m; not for the paper's kinds); ``robot`` draws for its feet
    (default: Sigmaban). ValueError for an unknown kind or a bad range; OverflowError
    for a negative ``seed`` or ``index`` (unsigned, as every seed of this module)."""

def train(
    config: Union[_Path, dict[str, Any]],
    out: _Path,
    *,
    resume: bool = False,
    seed: Optional[int] = None,
    steps: Optional[int] = None,
    callback: Optional[Callable[[str, dict[str, Any]], None]] = None,
) -> Model:
    """TD3 training into the run folder `out` (as `footstepnet train`); resume is bit-exact."""

def presets() -> list[str]: ...
def _bench_plan_rust(start: _Pose, target: _Pose, obstacles: Sequence[Sequence[float]], rollouts: int, calls: int, repeats: int) -> float: ...
