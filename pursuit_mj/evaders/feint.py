"""A feinting evader: it shows P one side, then breaks to the other.

E dribbles to the goal (a proportional turn toward the goal's centre, as the rule-based evader's
rule 3) until a pursuer's centre comes within `trigger_range_m` of E's and within
+-`trigger_half_angle_rad` of E's heading (any pursuer in `state.pursuers`: with a team, the
first that comes there starts the feint). Then, on the true state and by the game clock:

1. show: for `show_s` s E turns at `show_rate_rad_s` to the shown side (left: counter-clockwise);
2. break: for `break_s` s E turns at `break_rate_rad_s` the other way;
3. dribble to the goal again; no new feint starts within `cooldown_s` s of the break's end.

E drives at its constant speed throughout and shoots by E's rule 1 (docs/scenario.md: clear of
every pursuer) whenever it has a clear shot. The habit a learner could exploit: the first turn
announces the second, so a P that has seen it waits on the break side. `show_side` is "left",
"right" or "random" (drawn for each feint from the game's random state).
"""

import math

from pursuit_mj.evaders import steering
from pursuit_mj.game import pitch, scenario
from pursuit_mj.game.game_state import EvaderCommand

SIDES = ("left", "right", "random")


class FeintEvader:
    """Show one side, break to the other; gains as parameters (module docstring for units)."""

    def __init__(self, show_side="left", trigger_range_m=2.5,
                 trigger_half_angle_rad=math.radians(60.0), show_s=0.8,
                 show_rate_rad_s=scenario.EVADER_MAX_OMEGA_RAD_S, break_s=1.4,
                 break_rate_rad_s=scenario.EVADER_MAX_OMEGA_RAD_S, cooldown_s=2.0,
                 steer_gain=2.0, speed_mps=scenario.EVADER_SPEED_MPS,
                 max_omega_rad_s=scenario.EVADER_MAX_OMEGA_RAD_S,
                 shoot_range_m=steering.SHOOT_RANGE_M,
                 shoot_clearance_m=steering.SHOOT_CLEARANCE_M):
        if show_side not in SIDES:
            raise ValueError(f"FeintEvader: show_side must be one of {SIDES}, got {show_side!r}")
        steering.check_gains("FeintEvader", trigger_range_m=trigger_range_m,
                             trigger_half_angle_rad=trigger_half_angle_rad, show_s=show_s,
                             show_rate_rad_s=show_rate_rad_s, break_s=break_s,
                             break_rate_rad_s=break_rate_rad_s, cooldown_s=cooldown_s,
                             steer_gain=steer_gain, speed_mps=speed_mps,
                             max_omega_rad_s=max_omega_rad_s)
        self.show_side = show_side
        self.trigger_range_m = float(trigger_range_m)
        self.trigger_half_angle_rad = float(trigger_half_angle_rad)
        self.show_s = float(show_s)
        self.show_rate_rad_s = float(show_rate_rad_s)
        self.break_s = float(break_s)
        self.break_rate_rad_s = float(break_rate_rad_s)
        self.cooldown_s = float(cooldown_s)
        self.steer_gain = float(steer_gain)
        self.speed_mps = float(speed_mps)
        self.max_omega_rad_s = float(max_omega_rad_s)
        self._shooter = steering.shooter(shoot_range_m, shoot_clearance_m)
        self._random = None
        self.reset(None)

    def reset(self, random_state):
        """A new game: no feint under way; "random" sides are drawn from random_state."""
        self._random = random_state
        self.feint_start_s = None       # game time the last feint began, s
        self.shown = 0.0                # +1: it showed left, -1: right
        self.last_phase = None          # "shoot", "show", "break" or "dribble"

    def __call__(self, state):
        e = state.evader
        if state.evader_has_ball and self._shooter.clear_shot(state):
            self.last_phase = "shoot"
            return EvaderCommand(self.speed_mps, 0.0, shoot=True)
        t = state.time
        if self._may_start(t) and any(self._triggered(e, p) for p in state.pursuers):
            self.feint_start_s = t
            self.shown = self._draw_side()
        phase = self._phase(t)
        self.last_phase = phase
        if phase == "show":
            return EvaderCommand(self.speed_mps, self.shown * self.show_rate_rad_s)
        if phase == "break":
            return EvaderCommand(self.speed_mps, -self.shown * self.break_rate_rad_s)
        return EvaderCommand(self.speed_mps, steering.turn_toward(
            e, *scenario.GOAL_CENTRE_XY_M, self.steer_gain, self.max_omega_rad_s))

    def _phase(self, t):
        if self.feint_start_s is None:
            return "dribble"
        into = t - self.feint_start_s
        if into < self.show_s - 1e-9:
            return "show"
        if into < self.show_s + self.break_s - 1e-9:
            return "break"
        return "dribble"

    def _may_start(self, t):
        return (self.feint_start_s is None or t - self.feint_start_s
                >= self.show_s + self.break_s + self.cooldown_s - 1e-9)

    def _triggered(self, e, p):
        if math.hypot(p.x - e.x, p.y - e.y) > self.trigger_range_m:
            return False
        bearing = pitch.wrap_angle(math.atan2(p.y - e.y, p.x - e.x) - e.theta)
        return abs(bearing) <= self.trigger_half_angle_rad

    def _draw_side(self):
        if self.show_side == "left":
            return 1.0
        if self.show_side == "right":
            return -1.0
        if self._random is None:
            raise RuntimeError("FeintEvader: call reset(random_state) before a game with "
                               "show_side='random'")
        return 1.0 if self._random.random_sample() < 0.5 else -1.0
