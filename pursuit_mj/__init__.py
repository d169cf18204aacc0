"""pursuit-mj: a MuJoCo robot-level simulation of a RoboCup middle-size-league pursuit-evasion
game, built around Luo, Cao and Zhao's self-adaptive predictive pursuing policy."""

import os

# Headless by default: with no display, render through EGL (Mesa's llvmpipe on a CPU-only
# machine). This must happen before mujoco is first imported; a user's own setting wins.
if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

from pursuit_mj.game_state import BallState, EvaderCommand, GameState, RobotState  # noqa: E402
from pursuit_mj.evaders import RuleBasedEvader  # noqa: E402
from pursuit_mj import pursuers, suite  # noqa: E402
from pursuit_mj.game import GameResult, run_game  # noqa: E402

__all__ = ["BallState", "EvaderCommand", "GameResult", "GameState", "RobotState",
           "RuleBasedEvader", "pursuers", "run_game", "suite"]
__version__ = "0.1.0"
