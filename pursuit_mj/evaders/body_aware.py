"""A body-aware evader: the rule-based evader that reckons with what P's body may do next.

Under the foul rules (docs/scenario.md, "Body contact") the robot that closes faster in a long
contact is at fault. The foul-aware evader looks half a second ahead with P holding its motion,
so it still runs into a P that brakes in its way, and where P blocks it, it stops and lets the
clock run. This evader plays the same three rules (`RuleBasedEvader`, with its thresholds) and
checks each command, on the true state, against four futures of P, for every pursuer P in
`state.pursuers` (a team's pursuers each; in the 1-v-1 game the one P):

- P holds its speed and turn rate; P brakes to a stop at `pursuer_braking_mps2` along its
  present arc (its turn rate falls with its speed); P stands where it is; P turns toward E's
  centre at `pursuer_max_omega_rad_s` (then drives straight) at its present speed.
- E's own speed ramps from its present one to the command's at `evader_acceleration_mps2` (both
  robots change speed at about 4 m/s^2 in the simulator), its turn rate changes at once.
- Both footprints (`pursuit_mj.world.footprint`) are sampled every `sample_s` (0.1 s, E's
  control cycle) for `horizon_s` (1.0 s, well over E's 0.375 s stop from full speed), as chained
  arcs of `robot.unicycle`, all candidates against all futures at once.
- A command is safe if, against every future of every pursuer and at every sample, E's
  footprint grown by `gap_m` on every side overlaps that P's by no more than it does now, or
  than P's own motion would bring onto E left where it stands (a P that drives into E's place
  is P's to answer for; E only must not add to it), and if the ball at E's dribbler comes no
  closer to a line (the goal line inside the mouth aside) than the rules' `edge_margin_m`, or
  than it is now (a ball out is P's win as surely as a foul).

E takes the rules' command where it is safe, and a shot (rule 1) always: it is never held back.
Otherwise E goes round: among the safe candidates at full speed (E's speed), then at half speed,
with the turn rates of E's 11 virtual actions and the rules' own, it takes the one whose end
point after `horizon_s` lies nearest the goal's centre. Only where no candidate moving forward
is safe does E give way: it turns in place, or else backs off at half speed, at the safe turn
rate nearest the full rate to one side, and keeps to that side for as long as it gives way (the
side of the goal's centre, or where E faces it already, the rules' side). Where nothing is safe
it stops (speed 0, no turn): a stopped E closes on nothing, so a contact that P then makes is
P's. Nothing is drawn at random.

A P that chases E closely leaves no candidate clear of every future of P, and an E that gave
way for ever would let the clock run out. So E gives way clear of P for at most `give_way_s`
(1 s); then, and wherever nothing clear is left, it also takes commands whose only contacts
would be P's fault, as the referee judges one (P closing on E faster than E on P, by more than
`fault_margin_mps`): the rules' command, then going round, then giving way.

The habit a learner could exploit: E never closes on P's body and never takes the ball near a
line, so it cannot be made to foul, but it can be kept out. A P that parks in the goal's mouth
keeps E's shot blocked (rule 1 wants 0.3 m of clearance), and E, which will not push past,
turns off and comes round again and again, until P's reach or the clock ends the game.
"""

import math

import numpy as np

from pursuit_mj import finite_number
from pursuit_mj.evaders import steering
from pursuit_mj.evaders.rule_based import RuleBasedEvader
from pursuit_mj.game import referee, scenario
from pursuit_mj.game.game_state import EvaderCommand
from pursuit_mj.world import footprint, robot

# Both robots change speed at about this rate (m/s^2): 1.5 m/s to rest in 0.37-0.38 s in the
# simulator (the legal pursuer's measured limit, docs/scenario.md).
_ACCELERATION_MPS2 = 4.0
# Below this speed (m/s) P is taken to stand: its braking future is its standing one.
_STANDING_MPS = 1e-6
# Within this bearing error (rad) E faces the goal's centre: it gives way to the rules' side.
_FACING_GOAL_RAD = 0.1
# Overlap depths (m) closer than this to the present one count as equal (rounding).
_DEPTH_TOLERANCE_M = 1e-9


class BodyAwareEvader:
    """The rule-based evader that goes round P rather than run into it (module docstring).

    horizon_s: how far ahead E looks (s); sample_s: how often along it (s); gap_m: the
    clearance E keeps from P's footprint (m); pursuer_braking_mps2: how hard P may brake;
    evader_acceleration_mps2: how fast E's own speed changes; pursuer_max_omega_rad_s: how
    fast P may turn toward E; fault_margin_mps: the referee's (a contact is P's fault where P
    closes faster than E by more than this); give_way_s: how long E gives way clear of P before
    it goes on where a contact could only be P's fault (s); rule_kwargs: RuleBasedEvader's
    thresholds (its speed_mps is E's full speed, its edge_margin_m the ball's margin from the
    lines)."""

    def __init__(self, horizon_s=1.0, sample_s=0.1, gap_m=0.05,
                 pursuer_braking_mps2=_ACCELERATION_MPS2,
                 evader_acceleration_mps2=_ACCELERATION_MPS2,
                 pursuer_max_omega_rad_s=scenario.PURSUER_MAX_OMEGA_RAD_S,
                 fault_margin_mps=referee.FOUL_DEFAULTS["fault_margin_mps"], give_way_s=1.0,
                 **rule_kwargs):
        _check_positive(horizon_s=horizon_s, pursuer_braking_mps2=pursuer_braking_mps2,
                        give_way_s=give_way_s,
                        evader_acceleration_mps2=evader_acceleration_mps2)
        steering.check_gains("BodyAwareEvader", sample_s=sample_s, gap_m=gap_m,
                             pursuer_max_omega_rad_s=pursuer_max_omega_rad_s,
                             fault_margin_mps=fault_margin_mps)
        if not (0.0 < sample_s <= horizon_s):
            raise ValueError(f"BodyAwareEvader: sample_s must be > 0 and at most horizon_s "
                             f"({horizon_s!r} s), got {sample_s!r}")
        self.rules = RuleBasedEvader(**rule_kwargs)
        self.horizon_s, self.sample_s, self.gap_m = float(horizon_s), float(sample_s), float(gap_m)
        self.pursuer_braking_mps2 = float(pursuer_braking_mps2)
        self.evader_acceleration_mps2 = float(evader_acceleration_mps2)
        self.pursuer_max_omega_rad_s = float(pursuer_max_omega_rad_s)
        self.fault_margin_mps = float(fault_margin_mps)
        self.give_way_s = float(give_way_s)
        self._times_s = np.arange(1, int(self.horizon_s / self.sample_s + 1e-9) + 1) * self.sample_s
        own = footprint.footprint("evader")
        self._evader_footprint = footprint.Footprint(own.half_length_m + self.gap_m,
                                                     own.half_width_m + self.gap_m)
        self._pursuer_footprint = footprint.footprint("pursuer")
        self._dribbler_offset_m = robot.default_geometry("evader").dribbler_offset_m
        self._turn_rates_rad_s = np.asarray(scenario.EVADER_VIRTUAL_ACTIONS_RAD_S, dtype=float)
        self.yielded = False
        self.last_choice = None
        self._turn_sign = 0.0      # the side E gives way to while it does: +1 left, -1 right
        self._giving_way_since = None   # the game time E started to give way (s)

    def reset(self, random_state):
        """Nothing to draw: the rules and the check are deterministic."""
        self.rules.reset(random_state)
        self.yielded = False
        self.last_choice = None
        self._turn_sign = 0.0
        self._giving_way_since = None

    @property
    def last_rule(self):
        """The rule-based evader's rule this cycle ("shoot", "avoid" or "dribble")."""
        return self.rules.last_rule

    def __call__(self, state):
        command = self.rules(state)
        self.yielded, self.last_choice = False, "rules"
        if command.shoot:
            self._stop_giving_way("rules")
            return command
        speeds, omegas, kinds = self._candidates(command)
        motion = self._evader_motion(state.evader, speeds, omegas)
        clear, not_at_fault = self._safe(state, motion)
        if clear[0]:
            self._stop_giving_way("rules")
            return command
        self.yielded = True
        end_x, end_y = motion[0], motion[1]
        gx, gy = scenario.GOAL_CENTRE_XY_M
        # Going round: the end point nearest the goal's centre, full speed before half; clear
        # of P if it can, else where a contact could only be P's fault (E does not stand and
        # wait for a P that chases it).
        to_goal_m = np.hypot(gx - end_x[:, -1], gy - end_y[:, -1])
        patient = (self._giving_way_since is None
                   or state.time - self._giving_way_since < self.give_way_s - 1e-9)
        for safe in (clear, not_at_fault):
            if safe is not_at_fault:
                if patient and (clear & (kinds == "give_way")).any():
                    break                       # give way clear of P a while first
                if safe[0]:
                    self._stop_giving_way("rules")
                    return command
            for kind in ("full", "half"):
                pick = safe & (kinds == kind)
                if pick.any():
                    self._stop_giving_way("go_round")
                    return self._command(speeds, omegas, np.where(pick, to_goal_m, np.inf))
        safe = clear if (clear & (kinds == "give_way")).any() else not_at_fault
        give = safe & (kinds == "give_way")
        if self._giving_way_since is None:
            self._giving_way_since = state.time
        if give.any():
            # One side for as long as E gives way: the rules' sides flip as E turns (avoid,
            # then dribble back into P), and a turn that flips every cycle gets nowhere.
            if not self._turn_sign:
                self._turn_sign = _give_way_side(state.evader, command)
            wanted = self._turn_sign * self.rules.max_omega_rad_s
            self.last_choice = "give_way"
            return self._command(speeds, omegas, np.where(give, np.abs(omegas - wanted), np.inf))
        self.last_choice = "stop"
        return EvaderCommand(0.0, 0.0)

    def _stop_giving_way(self, choice):
        self._turn_sign, self._giving_way_since, self.last_choice = 0.0, None, choice

    @staticmethod
    def _command(speeds, omegas, score):
        """The candidate of the lowest score (the first of equals) as an EvaderCommand."""
        best = int(np.argmin(score))
        return EvaderCommand(float(speeds[best]), float(omegas[best]))

    def _candidates(self, command):
        """(speeds m/s, turn rates rad/s, kinds): the rules' command first, then at full and at
        half speed with each of E's virtual turn rates and the rules' own, then turning in
        place (no turn there is the stop, kept for last) and backing off at half speed with
        the same turn rates."""
        rates = np.concatenate([[command.omega], self._turn_rates_rad_s])
        full = self.rules.speed_mps
        groups = (("full", full, rates), ("half", 0.5 * full, rates),
                  ("give_way", 0.0, rates[rates != 0.0]), ("give_way", -0.5 * full, rates))
        speeds = np.concatenate([[command.v]] + [np.full(r.size, v) for _, v, r in groups])
        omegas = np.concatenate([[command.omega]] + [r for _, _, r in groups])
        kinds = np.array(["rules"] + [kind for kind, _, r in groups for _ in r])
        return speeds, omegas, kinds

    def _evader_motion(self, e, speeds_mps, omegas_rad_s):
        """E's predicted (x, y, theta) and speed over each interval (m/s), each (candidates,
        samples), for each command: its speed ramping from e.v at E's acceleration, its turn
        rate at once."""
        interval_mps = _ramped_speeds(e.v, speeds_mps[:, None], self.evader_acceleration_mps2,
                                      self._times_s)
        omegas = np.broadcast_to(omegas_rad_s[:, None], interval_mps.shape)
        return (*_chained_arcs(e.x, e.y, e.theta, interval_mps, omegas, self._times_s),
                interval_mps)

    def _pursuer_paths(self, p, e):
        """P's predicted (x, y, theta) and speed over each interval (m/s), each (futures,
        samples): holding its motion, braking to a stop along its arc, standing, and turning
        toward E's centre now at its full turn rate (then straight on) at its present
        speed."""
        t = self._times_s
        hold_mps = np.full(t.shape, p.v)
        brake_mps = _ramped_speeds(p.v, 0.0, self.pursuer_braking_mps2, t)
        # Braking along the arc: the turn rate falls with the speed (the curvature is held).
        brake_omega = (p.omega * brake_mps / p.v if abs(p.v) > _STANDING_MPS
                       else np.zeros(t.shape))
        # Turning toward E: the bearing error taken off at the full rate, then held at 0.
        error = math.remainder(math.atan2(e.y - p.y, e.x - p.x) - p.theta, 2.0 * math.pi)
        reach = self.pursuer_max_omega_rad_s * t
        turned = np.clip(error, -reach, reach)
        chase_omega = np.diff(turned, prepend=0.0) / np.diff(t, prepend=0.0)
        speeds = np.stack([hold_mps, brake_mps, np.zeros(t.shape), hold_mps])
        omegas = np.stack([np.full(t.shape, p.omega), brake_omega, np.zeros(t.shape),
                           chase_omega])
        return (*_chained_arcs(p.x, p.y, p.theta, speeds, omegas, t), speeds)

    def _safe(self, state, motion):
        """(clear, not_at_fault), bool arrays with one entry per candidate, each with the ball
        kept in and each against every pursuer in `state.pursuers` (`_apart_from`). motion:
        `_evader_motion` of the candidates."""
        e = state.evader
        ex, ey, et, _ = motion                                        # (C, S)
        clear = not_at_fault = np.ones(ex.shape[0], dtype=bool)
        for p in state.pursuers:
            clear_of_p, not_at_fault_p = self._apart_from(p, e, motion)
            clear, not_at_fault = clear & clear_of_p, not_at_fault & not_at_fault_p
        # The ball kept in: no closer to a line than the rules' edge margin, or than now.
        keep_m = min(self._ball_margin_m(e.x, e.y, e.theta), self.rules.edge_margin_m)
        inside = np.all(self._ball_margin_m(ex, ey, et) >= keep_m - _DEPTH_TOLERANCE_M, axis=1)
        return clear & inside, not_at_fault & inside

    def _apart_from(self, p, e, motion):
        """(clear, not_at_fault) against the pursuer `p`, bool arrays with one entry per
        candidate: clear where E's grown footprint overlaps P's, against every future of P and
        at every sample, no more than it does now (or than P's own motion would bring onto E
        left where it stands); not_at_fault where, against every future, the first sample
        beyond that has P closing faster than E by more than fault_margin_mps (each one's
        velocity toward the other's centre, as the referee compares them): a contact P drives
        into, P's fault. e: E's RobotState now; motion: `_evader_motion` of the candidates."""
        ex, ey, et, ev = motion                                       # (C, S)
        px, py, pt, pv = self._pursuer_paths(p, e)                    # (F, S)
        depth = footprint.overlap_depth(px[None] - ex[:, None], py[None] - ey[:, None],
                                        et[:, None], pt[None], self._evader_footprint,
                                        self._pursuer_footprint)    # (C, F, S)
        now = footprint.overlap_depth(p.x - e.x, p.y - e.y, e.theta, p.theta,
                                      self._evader_footprint, self._pursuer_footprint)
        # What P's own motion brings: the overlap with E left where it is now (F, S). A P
        # that drives into E's place is P's to answer for; E must only not add to it.
        brought = footprint.overlap_depth(px - e.x, py - e.y, e.theta, pt,
                                          self._evader_footprint, self._pursuer_footprint)
        allowed = np.maximum(now, brought) + _DEPTH_TOLERANCE_M
        touching = depth > allowed[None]                              # (C, F, S)
        first = touching.argmax(axis=2)                               # the first such sample
        c, f = np.indices(first.shape)
        # Closing speeds at that sample: E's velocity toward P's centre, and P's toward E's.
        dx = px[f, first] - ex[c, first]
        dy = py[f, first] - ey[c, first]
        norm = np.maximum(np.hypot(dx, dy), _DEPTH_TOLERANCE_M)
        e_closing = ev[c, first] * (np.cos(et[c, first]) * dx + np.sin(et[c, first]) * dy) / norm
        p_closing = -pv[f, first] * (np.cos(pt[f, first]) * dx + np.sin(pt[f, first]) * dy) / norm
        p_fault = p_closing > e_closing + self.fault_margin_mps
        apart = ~touching.any(axis=2)                                 # (C, F)
        return np.all(apart, axis=1), np.all(apart | p_fault, axis=1)

    def _ball_margin_m(self, x, y, theta):
        """How far (m) a ball at E's dribbler lies inside the field for E at (x, y, theta),
        negative outside; the goal line does not count inside the mouth (a goal is no ball
        out). Broadcasts."""
        bx = x + self._dribbler_offset_m * np.cos(theta)
        by = y + self._dribbler_offset_m * np.sin(theta)
        low_y, high_y = scenario.GOAL_MOUTH_Y_M
        in_mouth = (by > low_y) & (by < high_y)
        to_goal_line = np.where(in_mouth, np.inf, scenario.GOAL_LINE_X_M - bx)
        return np.minimum(np.minimum(bx, to_goal_line),
                          np.minimum(by, scenario.FIELD_WIDTH_M - by))


def _give_way_side(e, command):
    """The side (+1 left, -1 right) E turns to when it starts to give way: toward the goal's
    centre, or where E faces it already, the rules' own side (their avoid rule goes round P)."""
    gx, gy = scenario.GOAL_CENTRE_XY_M
    error = math.remainder(math.atan2(gy - e.y, gx - e.x) - e.theta, 2.0 * math.pi)
    if abs(error) > _FACING_GOAL_RAD:
        return math.copysign(1.0, error)
    return -1.0 if command.omega < 0.0 else 1.0


def _ramped_speeds(speed_mps, target_mps, acceleration_mps2, times_s):
    """The mean speed (m/s) over each interval that ends at times_s (from 0) of a robot whose
    speed ramps from speed_mps to target_mps at acceleration_mps2 and then holds: the exact
    distance of each interval over its length. Broadcasts target_mps against times_s."""
    gap = np.asarray(target_mps, dtype=float) - speed_mps
    ramp = np.minimum(times_s, np.abs(gap) / acceleration_mps2)
    # Distance so far: the starting speed's, plus what the ramp adds (or takes) on the way.
    travelled = speed_mps * times_s + np.sign(gap) * acceleration_mps2 * (ramp * times_s
                                                                          - 0.5 * ramp * ramp)
    steps = np.diff(times_s, prepend=0.0)
    return np.diff(travelled, axis=-1, prepend=0.0) / steps


def _chained_arcs(x, y, theta, speeds_mps, omegas_rad_s, times_s):
    """(x, y, theta) at times_s of a unicycle from (x, y, theta) that holds speeds_mps[..., k]
    and omegas_rad_s[..., k] over the k-th interval: one exact arc (`robot.unicycle`) per
    interval, chained."""
    steps = np.diff(times_s, prepend=0.0)
    turned = np.cumsum(omegas_rad_s * steps, axis=-1)
    start_theta = theta + turned - omegas_rad_s * steps
    dx, dy, _ = robot.unicycle(0.0, 0.0, start_theta, speeds_mps, omegas_rad_s, steps)
    return x + np.cumsum(dx, axis=-1), y + np.cumsum(dy, axis=-1), theta + turned


def _check_positive(**values):
    """Raises ValueError naming the first of `values` that is not a finite number > 0."""
    for name, value in values.items():
        finite_number.check("BodyAwareEvader", name, value, "> 0")
