"""The paper's evader: reactive, it does not predict (docs/scenario.md, "E's rules").

Evaluated every control cycle on the true state, the first rule that matches wins:

1. Shoot when E has the ball, the ball is within `shoot_range_m` of the goal's centre, the ray
   along E's heading crosses the goal line inside the mouth, and every pursuer's footprint is
   farther than `shoot_clearance_m` from the segment from the ball to where that ray meets the
   goal line.
2. Avoid when a pursuer's centre is within `avoid_range_m` of E's centre and within
   +-`avoid_half_angle_rad` of E's heading: of those pursuers E avoids the nearest (the first
   in `state.pursuers` of equals). It turns at full rate away from that P's side (P to the left:
   turn right; exactly ahead: toward the side of the goal's centre), unless the point
   `lookahead_m` ahead along E's heading turned by `lookahead_turn_rad` that way lies within
   `edge_margin_m` of a field line or outside: then turn toward the side of the goal's centre
   instead.
3. Dribble to goal: omega = clip(`steer_gain` * bearing error to the goal's centre, +-max omega).

E always drives at its constant speed. The rules read `state.pursuers`: with one pursuer (the
1-v-1 game) they are the paper's rules for P.
"""

import math

from pursuit_mj import finite_number
from pursuit_mj.game import pitch, scenario
from pursuit_mj.game.game_state import EvaderCommand
from pursuit_mj.world import footprint


class RuleBasedEvader:
    """E's three rules of docs/scenario.md, thresholds as parameters with their settled defaults.

    After each call, last_rule is the rule that gave the command ("shoot", "avoid" or
    "dribble") and last_avoided the index in `state.pursuers` of the pursuer E turned away from
    (None unless the rule was "avoid")."""

    def __init__(self, speed_mps=scenario.EVADER_SPEED_MPS,
                 max_omega_rad_s=scenario.EVADER_MAX_OMEGA_RAD_S,
                 shoot_range_m=3.5, shoot_clearance_m=0.3,
                 avoid_range_m=2.0, avoid_half_angle_rad=math.radians(60.0),
                 lookahead_m=1.0, lookahead_turn_rad=0.5, edge_margin_m=0.3, steer_gain=2.0):
        for name, value in dict(speed_mps=speed_mps, max_omega_rad_s=max_omega_rad_s,
                                shoot_range_m=shoot_range_m, shoot_clearance_m=shoot_clearance_m,
                                avoid_range_m=avoid_range_m,
                                avoid_half_angle_rad=avoid_half_angle_rad,
                                lookahead_m=lookahead_m, lookahead_turn_rad=lookahead_turn_rad,
                                edge_margin_m=edge_margin_m, steer_gain=steer_gain).items():
            finite_number.check("RuleBasedEvader", name, value, ">= 0")
        self.speed_mps = speed_mps
        self.max_omega_rad_s = max_omega_rad_s
        self.shoot_range_m = shoot_range_m
        self.shoot_clearance_m = shoot_clearance_m
        self.avoid_range_m = avoid_range_m
        self.avoid_half_angle_rad = avoid_half_angle_rad
        self.lookahead_m = lookahead_m
        self.lookahead_turn_rad = lookahead_turn_rad
        self.edge_margin_m = edge_margin_m
        self.steer_gain = steer_gain
        # P's footprint as a rectangle about its centre (front and back faces alike).
        self._pursuer_half_extents_m = tuple(footprint.footprint("pursuer"))
        self.last_rule = None
        self.last_avoided = None

    def reset(self, random_state):
        """Nothing to draw: the rules are deterministic."""
        del random_state
        self.last_rule = None
        self.last_avoided = None

    def __call__(self, state):
        e = state.evader
        self.last_avoided = None
        if state.evader_has_ball and self.clear_shot(state):
            self.last_rule = "shoot"
            return EvaderCommand(self.speed_mps, 0.0, shoot=True)
        avoided = self.pursuer_to_avoid(state)
        if avoided is not None:
            self.last_rule, self.last_avoided = "avoid", avoided
            p = state.pursuers[avoided]
            return EvaderCommand(self.speed_mps, self._avoid_turn(e, _bearing(e, p.x, p.y)))
        self.last_rule = "dribble"
        error = _bearing(e, *scenario.GOAL_CENTRE_XY_M)
        omega = min(max(self.steer_gain * error, -self.max_omega_rad_s), self.max_omega_rad_s)
        return EvaderCommand(self.speed_mps, omega)

    def pursuer_to_avoid(self, state):
        """Rule 2's test on the true state: the index in `state.pursuers` of the nearest pursuer
        whose centre lies within avoid_range_m of E's and within +-avoid_half_angle_rad of E's
        heading (the first of equals), or None where there is none."""
        e = state.evader
        nearest, nearest_m = None, math.inf
        for k, p in enumerate(state.pursuers):
            distance_m = math.hypot(p.x - e.x, p.y - e.y)
            if (distance_m <= self.avoid_range_m and distance_m < nearest_m
                    and abs(_bearing(e, p.x, p.y)) <= self.avoid_half_angle_rad):
                nearest, nearest_m = k, distance_m
        return nearest

    def clear_shot(self, state):
        """Rule 1's test on the true state (ball possession aside): in range, the heading's ray
        inside the mouth, and every pursuer's footprint clear of the line to it."""
        e, b = state.evader, state.ball
        gx, gy = scenario.GOAL_CENTRE_XY_M
        if math.hypot(b.x - gx, b.y - gy) > self.shoot_range_m:
            return False
        hits, y_cross = pitch.ray_hits_mouth(b.x, b.y, e.theta)
        if not hits:
            return False
        y_cross = float(y_cross)
        return all(_segment_to_rectangle(b.x, b.y, scenario.GOAL_LINE_X_M, y_cross, p.x, p.y,
                                         p.theta, self._pursuer_half_extents_m)
                   > self.shoot_clearance_m for p in state.pursuers)

    def _avoid_turn(self, e, bearing_to_p):
        goal_side = 1.0 if _bearing(e, *scenario.GOAL_CENTRE_XY_M) >= 0.0 else -1.0
        if bearing_to_p > 0.0:
            away = -1.0     # P to the left: turn right
        elif bearing_to_p < 0.0:
            away = 1.0
        else:
            away = goal_side
        heading = e.theta + away * self.lookahead_turn_rad
        ahead_x = e.x + self.lookahead_m * math.cos(heading)
        ahead_y = e.y + self.lookahead_m * math.sin(heading)
        margin = min(ahead_x, scenario.FIELD_LENGTH_M - ahead_x, ahead_y,
                     scenario.FIELD_WIDTH_M - ahead_y)
        if margin < self.edge_margin_m:
            away = goal_side
        return away * self.max_omega_rad_s


def _bearing(pose, x, y):
    """Angle in rad from `pose`'s heading to the point (x, y), counter-clockwise, in [-pi, pi)."""
    return pitch.wrap_angle(float(math.atan2(y - pose.y, x - pose.x) - pose.theta))


def _segment_to_rectangle(ax, ay, bx, by, cx, cy, theta, half_extents):
    """Distance in m from segment A-B to the rectangle centred at C with heading theta and
    half-extents (along, across); 0 where they overlap."""
    cos, sin = math.cos(theta), math.sin(theta)
    hx, hy = half_extents

    def local(x, y):
        dx, dy = x - cx, y - cy
        return dx * cos + dy * sin, -dx * sin + dy * cos

    (a0, a1), (b0, b1) = local(ax, ay), local(bx, by)
    if _segment_meets_box(a0, a1, b0, b1, hx, hy):
        return 0.0
    corners = [(sx * hx, sy * hy) for sx in (-1, 1) for sy in (-1, 1)]
    to_corners = [float(pitch.distance_to_segment(qx, qy, a0, a1, b0, b1)) for qx, qy in corners]
    to_ends = [math.hypot(max(abs(u) - hx, 0.0), max(abs(w) - hy, 0.0))
               for u, w in ((a0, a1), (b0, b1))]
    return min(to_corners + to_ends)


def _segment_meets_box(a0, a1, b0, b1, hx, hy):
    """Slab test: does the segment from (a0, a1) to (b0, b1) meet the box |u| <= hx, |w| <= hy?"""
    t_low, t_high = 0.0, 1.0
    for start, end, half in ((a0, b0, hx), (a1, b1, hy)):
        delta = end - start
        if abs(delta) < 1e-12:
            if abs(start) > half:
                return False
            continue
        t0, t1 = (-half - start) / delta, (half - start) / delta
        t_low, t_high = max(t_low, min(t0, t1)), min(t_high, max(t0, t1))
        if t_low > t_high:
            return False
    return True
