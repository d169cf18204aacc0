"""What the zoo's scripted evaders share: a proportional turn toward a point, the shooting rule
they all take from the rule-based evader (docs/scenario.md, E's rule 1), and the check of their
gains."""

import inspect
import math

from pursuit_mj import finite_number
from pursuit_mj.evaders.rule_based import RuleBasedEvader
from pursuit_mj.game import pitch

# E's shooting thresholds default to the rule-based evader's (docs/scenario.md, E's rule 1).
_RULE = inspect.signature(RuleBasedEvader).parameters
SHOOT_RANGE_M = _RULE["shoot_range_m"].default
SHOOT_CLEARANCE_M = _RULE["shoot_clearance_m"].default


def turn_toward(robot, x, y, gain, max_omega_rad_s):
    """Yaw rate in rad/s that turns `robot` (x, y, theta) toward the point (x, y) m:
    gain (1/s) times the bearing error, clipped to +-max_omega_rad_s."""
    error = pitch.wrap_angle(float(math.atan2(y - robot.y, x - robot.x) - robot.theta))
    return min(max(gain * error, -max_omega_rad_s), max_omega_rad_s)


def shooter(shoot_range_m, shoot_clearance_m):
    """The rule-based evader whose `clear_shot(state)` decides when a zoo evader shoots (clear
    of every pursuer in `state.pursuers`)."""
    return RuleBasedEvader(shoot_range_m=shoot_range_m, shoot_clearance_m=shoot_clearance_m)


def check_gains(owner, **gains):
    """Raises ValueError naming `owner` and the first of `gains` that is not a finite number
    >= 0."""
    for name, value in gains.items():
        finite_number.check(owner, name, value, ">= 0")
