"""A line runner: E runs along a side line, then cuts in toward the goal.

Until E's centre passes x = `cut_x_m`, E steers (a proportional turn, gain `steer_gain` per s)
toward the point `lookahead_m` m ahead of it along the running line, `line_offset_m` m inside
the chosen side line; from then on (for the rest of the game) it steers toward the goal's
centre. It ignores every pursuer throughout, drives at its constant speed and shoots by E's
rule 1 (docs/scenario.md: clear of every pursuer) whenever it has a clear shot (along the line
its heading misses the mouth, so it shoots only after the cut). `side` is "left" (the line
y = field width, on the left of an attacker heading for the goal at x = 10), "right" (y = 0) or
"nearest" (the line nearer E's start).

The habit a learner could exploit: E's path is the same every game, so a P that has seen it
waits where E cuts in.
"""

from pursuit_mj.evaders import steering
from pursuit_mj.game import scenario
from pursuit_mj.game.game_state import EvaderCommand

SIDES = ("nearest", "left", "right")


class LineRunnerEvader:
    """Along a side line to x = cut_x_m, then to goal; gains as parameters (module docstring)."""

    def __init__(self, side="nearest", line_offset_m=0.6, cut_x_m=7.5, lookahead_m=1.0,
                 steer_gain=2.0, speed_mps=scenario.EVADER_SPEED_MPS,
                 max_omega_rad_s=scenario.EVADER_MAX_OMEGA_RAD_S,
                 shoot_range_m=steering.SHOOT_RANGE_M,
                 shoot_clearance_m=steering.SHOOT_CLEARANCE_M):
        if side not in SIDES:
            raise ValueError(f"LineRunnerEvader: side must be one of {SIDES}, got {side!r}")
        steering.check_gains("LineRunnerEvader", line_offset_m=line_offset_m, cut_x_m=cut_x_m,
                             lookahead_m=lookahead_m, steer_gain=steer_gain,
                             speed_mps=speed_mps, max_omega_rad_s=max_omega_rad_s)
        if not line_offset_m < 0.5 * scenario.FIELD_WIDTH_M:
            raise ValueError(f"LineRunnerEvader: line_offset_m must be < half the field's width "
                             f"({0.5 * scenario.FIELD_WIDTH_M} m), got {line_offset_m!r}")
        self.side = side
        self.line_offset_m = float(line_offset_m)
        self.cut_x_m = float(cut_x_m)
        self.lookahead_m = float(lookahead_m)
        self.steer_gain = float(steer_gain)
        self.speed_mps = float(speed_mps)
        self.max_omega_rad_s = float(max_omega_rad_s)
        self._shooter = steering.shooter(shoot_range_m, shoot_clearance_m)
        self.reset(None)

    def reset(self, random_state):
        """A new game: the running line is chosen on the first call; nothing is drawn."""
        del random_state
        self.line_y_m = None        # the running line's y, m
        self.cut = False            # whether E has cut in
        self.last_phase = None      # "shoot", "line" or "cut"

    def __call__(self, state):
        e = state.evader
        if self.line_y_m is None:
            self.line_y_m = self._line_y(e.y)
        if state.evader_has_ball and self._shooter.clear_shot(state):
            self.last_phase = "shoot"
            return EvaderCommand(self.speed_mps, 0.0, shoot=True)
        self.cut = self.cut or e.x >= self.cut_x_m
        if self.cut:
            self.last_phase = "cut"
            target = scenario.GOAL_CENTRE_XY_M
        else:
            self.last_phase = "line"
            target = (e.x + self.lookahead_m, self.line_y_m)
        return EvaderCommand(self.speed_mps, steering.turn_toward(
            e, *target, self.steer_gain, self.max_omega_rad_s))

    def _line_y(self, y):
        left = scenario.FIELD_WIDTH_M - self.line_offset_m
        right = self.line_offset_m
        if self.side == "left":
            return left
        if self.side == "right":
            return right
        return left if y >= 0.5 * scenario.FIELD_WIDTH_M else right
