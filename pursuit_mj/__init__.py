"""pursuit-mj: a MuJoCo robot-level simulation of a RoboCup middle-size-league pursuit-evasion
game, built around Luo, Cao and Zhao's self-adaptive predictive pursuing policy.

The package is grouped by layer, each importing only the ones below it (import-linter checks
this in `make test`):

- `world`: the MuJoCo scene (`models/`, shipped as package data), physics read-outs, the robots'
  geometry, the ball's rolling and dribble mechanics;
- `game`: the settled rules (`scenario`), the field, the task, the true game state, one game
  played to its end (`play`);
- `evaders`: the rule-based evader and the zoo, which read the game state; above them `suite`,
  the dm_control-style `load`, which looks evaders up by name for the task;
- `pursuers`: the paper's method step by step, its contrasts and classic steering laws;
- `experiments`: Table 1, noise studies, benchmarks, rendering and plots; beside it `multiagent`
  (a PettingZoo environment for learners on either side) and `gym` (Gymnasium ids, registered
  on import);
- `cli`: the `pursuit-mj` command.

`estimation` (noise models, filters, identification) is a package of its own beside this one and
knows nothing of MuJoCo. `import pursuit_mj` imports mujoco and dm_control with GL off (no GL
library is loaded until a frame is rendered: `world.graphics`); the names below are imported on
first use.
"""

import importlib
import os

# Headless by default: with no display, render through EGL (Mesa's llvmpipe on a CPU-only
# machine). This must happen before mujoco is first imported; a user's own setting wins.
if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
# mujoco and dm_control are imported now with GL off; the backend loads with the first frame.
from pursuit_mj.world import graphics  # noqa: E402,F401

# Public name -> (module, attribute or None for the module itself).
_LAZY = {
    "BallState": ("pursuit_mj.game.game_state", "BallState"),
    "EvaderCommand": ("pursuit_mj.game.game_state", "EvaderCommand"),
    "GameState": ("pursuit_mj.game.game_state", "GameState"),
    "RobotState": ("pursuit_mj.game.game_state", "RobotState"),
    "GameResult": ("pursuit_mj.game.play", "GameResult"),
    "run_game": ("pursuit_mj.game.play", "run_game"),
    "RuleBasedEvader": ("pursuit_mj.evaders.rule_based", "RuleBasedEvader"),
    "suite": ("pursuit_mj.suite", None),
    "pursuers": ("pursuit_mj.pursuers", None),
    "evaders": ("pursuit_mj.evaders", None),
    "multiagent": ("pursuit_mj.multiagent", None),
}

__all__ = sorted(_LAZY)
__version__ = "0.1.0"


def __getattr__(name):
    try:
        module, attribute = _LAZY[name]
    except KeyError:
        raise AttributeError(f"module 'pursuit_mj' has no attribute {name!r}") from None
    value = importlib.import_module(module)
    if attribute is not None:
        value = getattr(value, attribute)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
