"""A potential-field evader, in the manner of the MSL teams the paper cites (EIGEN's fuzzy
potential method, Zhong et al.'s reactive potential fields): E steers down an artificial field
made of an attraction to the goal and repulsions from every pursuer and from the field's lines.

Force on E (dimensionless), summed:
- attraction: attraction_gain times the unit vector from E to the goal's centre;
- repulsion from each pursuer P in `state.pursuers` (Khatib's form): repulsion_gain *
  (1/d - 1/d0) / d^2 along the unit vector from P to E, for d < d0 = influence_radius_m (d in
  metres, so repulsion_gain is in m^3); a team's repulsions add, P0's first;
- repulsion from the side lines and the back line: boundary_gain * (1/s - 1/s0) / s^2 away
  from each line closer than s0 = boundary_influence_m (s in metres; boundary_gain in m^3).
  The goal line has none: E is drawn there.
E turns toward the force: omega = clip(steer_gain * heading error, +-max), at constant speed;
it shoots by E's rule 1 of docs/scenario.md (the rule-based evader's own test: clear of
every pursuer).
"""

import inspect
import math

import numpy as np

from pursuit_mj import finite_number
from pursuit_mj.evaders.rule_based import RuleBasedEvader
from pursuit_mj.game import pitch, scenario
from pursuit_mj.game.game_state import EvaderCommand

# E's shooting thresholds default to the rule-based evader's (docs/scenario.md, E's rule 1).
_RULE = inspect.signature(RuleBasedEvader).parameters


class PotentialFieldEvader:
    """E on an attraction-repulsion field; gains as parameters (module docstring for units)."""

    def __init__(self, attraction_gain=1.0, repulsion_gain=1.0, influence_radius_m=2.5,
                 boundary_gain=0.2, boundary_influence_m=0.8, steer_gain=2.0,
                 speed_mps=scenario.EVADER_SPEED_MPS,
                 max_omega_rad_s=scenario.EVADER_MAX_OMEGA_RAD_S,
                 shoot_range_m=_RULE["shoot_range_m"].default,
                 shoot_clearance_m=_RULE["shoot_clearance_m"].default):
        for name, value in dict(attraction_gain=attraction_gain, repulsion_gain=repulsion_gain,
                                boundary_gain=boundary_gain, steer_gain=steer_gain,
                                speed_mps=speed_mps, max_omega_rad_s=max_omega_rad_s).items():
            finite_number.check("PotentialFieldEvader", name, value, ">= 0")
        # The fields fall off over these radii, so they divide and must not be 0.
        for name, value in dict(influence_radius_m=influence_radius_m,
                                boundary_influence_m=boundary_influence_m).items():
            finite_number.check("PotentialFieldEvader", name, value, "> 0")
        self.attraction_gain = float(attraction_gain)
        self.repulsion_gain = float(repulsion_gain)
        self.influence_radius_m = float(influence_radius_m)
        self.boundary_gain = float(boundary_gain)
        self.boundary_influence_m = float(boundary_influence_m)
        self.steer_gain = float(steer_gain)
        self.speed_mps = float(speed_mps)
        self.max_omega_rad_s = float(max_omega_rad_s)
        self._shooter = RuleBasedEvader(shoot_range_m=shoot_range_m,
                                        shoot_clearance_m=shoot_clearance_m)
        self.last_force = None

    def reset(self, random_state):
        """Nothing to draw: the field is deterministic."""
        del random_state
        self.last_force = None

    def force(self, state):
        """The field's (fx, fy) at E's position (dimensionless)."""
        e = state.evader
        gx, gy = scenario.GOAL_CENTRE_XY_M
        to_goal = math.hypot(gx - e.x, gy - e.y)
        fx, fy = 0.0, 0.0
        if to_goal > 0.0:
            fx += self.attraction_gain * (gx - e.x) / to_goal
            fy += self.attraction_gain * (gy - e.y) / to_goal
        for p in state.pursuers:
            d = math.hypot(e.x - p.x, e.y - p.y)
            if 0.0 < d < self.influence_radius_m:
                push = self.repulsion_gain * (1.0 / d - 1.0 / self.influence_radius_m) / (d * d)
                fx += push * (e.x - p.x) / d
                fy += push * (e.y - p.y) / d
        # Side lines (y = 0, y = width) and the back line (x = 0): (distance, away direction).
        for s, nx, ny in ((e.y, 0.0, 1.0), (scenario.FIELD_WIDTH_M - e.y, 0.0, -1.0),
                          (e.x, 1.0, 0.0)):
            s = max(s, 1e-3)    # on or over a line: the strongest push, still finite
            if s < self.boundary_influence_m:
                push = self.boundary_gain * (1.0 / s - 1.0 / self.boundary_influence_m) / (s * s)
                fx += push * nx
                fy += push * ny
        return fx, fy

    def __call__(self, state):
        if state.evader_has_ball and self._shooter.clear_shot(state):
            return EvaderCommand(self.speed_mps, 0.0, shoot=True)
        fx, fy = self.force(state)
        self.last_force = (fx, fy)
        if fx == 0.0 and fy == 0.0:
            return EvaderCommand(self.speed_mps, 0.0)
        error = float(pitch.wrap_angle(math.atan2(fy, fx) - state.evader.theta))
        omega = float(np.clip(self.steer_gain * error, -self.max_omega_rad_s,
                              self.max_omega_rad_s))
        return EvaderCommand(self.speed_mps, omega)
