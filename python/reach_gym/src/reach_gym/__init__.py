"""reach_gym: the reaching task of Caligiore et al. (ICDL 2010) as a Gymnasium environment over
any plant FMU of the project's contract (docs/design.md 2.1), through fmpy.

Registered ids (``gymnasium.make(id, **overrides)``):

| id | system | plant |
| --- | --- | --- |
| ``ReachFMI/ArmReach-v0`` | ``systems/paper`` (the default, calibrated) | its ArmPlant.fmu (FMI 2.0) |
| ``ReachFMI/ArmReachFMI3-v0`` | ``systems/paper`` | ``target/fmu/fmi3/ArmPlant.fmu`` (FMI 3.0) |
| ``ReachFMI/ArmReachStated-v0`` | ``systems/paper-stated`` (the paper's stated values only) | ArmPlant.fmu |
| ``ReachFMI/ArmReachAnalytic-v0`` | ``systems/paper-stated`` | ArmPlantAnalytic.fmu |

Each id is registered with ``max_episode_steps`` = 600, the paper's trial length, which the
environment's own ``timeout`` (600) also truncates at (a larger ``timeout`` given to ``make``
needs a larger ``max_episode_steps`` too). ``step()`` after the end of an episode raises; call
``reset()``. See :mod:`reach_gym.env` for every choice.
"""

from gymnasium.envs.registration import register, registry

from .env import TIMEOUT, CupRegion, InvalidPosture, ReachEnv, parse_cup_region
from .fmu import FMUError

__all__ = ["ReachEnv", "InvalidPosture", "FMUError", "CupRegion", "parse_cup_region"]

_ENVS = {
    "ReachFMI/ArmReach-v0": {"system": "paper"},
    "ReachFMI/ArmReachFMI3-v0": {"system": "paper", "fmi": 3},
    "ReachFMI/ArmReachStated-v0": {"system": "paper-stated"},
    "ReachFMI/ArmReachAnalytic-v0": {"system": "paper-stated", "plant": "ArmPlantAnalytic"},
}

for _id, _kw in _ENVS.items():
    if _id not in registry:
        register(id=_id, entry_point="reach_gym.env:ReachEnv", kwargs=_kw, max_episode_steps=TIMEOUT,
                 disable_env_checker=False)
