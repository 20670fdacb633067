"""footstepnet: fast bipedal footstep planning and forecasting (FootstepNet, IROS 2024).

A thin Python layer over the Rust crate:

* importing the package registers the reference's 15 gymnasium environments
  (``footsteps-planning-right-v0`` ... ``footsteps-planning-any-obstacle-multigoal-v0``),
  with the reference's spaces, time limits and reset options;
* :class:`VectorEnv` steps N environments in Rust (gymnasium 1.x vector API);
* :class:`Model`, :class:`Planner` (``plan``, ``forecast``, ``forecast_batch``),
  :class:`Plan` (``svg``), :class:`Robot`;
* :func:`train` and :func:`evaluate`;
* :func:`generate_scene`: the experiments' generated scenes (WALL, CLUTTER, POLY, BORDER,
  and the paper's NO, AO, FO) as ``plan_anytime`` keyword arguments.

Errors raise ``ValueError`` (bad input, config or file contents), ``FileNotFoundError`` or
``OSError`` with the library's message.
"""

from ._footstepnet import (  # noqa: F401
    Model,
    Plan,
    Planner,
    Robot,
    __version__,
    evaluate,
    generate_scene,
    presets,
    train,
)
from .envs import ENV_IDS, FootstepsPlanningEnv, VectorEnv, register_envs  # noqa: F401

register_envs()

__all__ = [
    "ENV_IDS",
    "FootstepsPlanningEnv",
    "Model",
    "Plan",
    "Planner",
    "Robot",
    "VectorEnv",
    "__version__",
    "evaluate",
    "generate_scene",
    "presets",
    "register_envs",
    "train",
]
