"""The referee: how a game ends (docs/scenario.md, "How a game ends" and "Body contact"), in one
place.

One `Referee` per task judges the whole game: the task's termination asks it for the outcome
after every control cycle (`judge`), the task's reward and P's planner take their capture zone
from it (`capture_zone`), and run_game hands it to the pursuer at each game's start.

Outcomes: capture, ball_out, ball_stopped, goal, timeout, and under the `"foul"` contact rule
pursuer_foul (P at fault: E's free kick, E wins) and evader_foul (E at fault: P wins).

A team game (two or more pursuers, `Physics.load(pursuers=n)`) is judged by the same rules, per
pursuer: any pursuer captures (it touches the ball or its centre is in the zone), and each
pursuer-E pair is judged by the contact rules on its own: a foul by any pursuer is
pursuer_foul, E's on any is evader_foul, and the `Call` names the pursuer. Teammates touching
each other is physics only: no foul, no capture. Where two pairs' calls fall in one cycle, the
earlier holding call stands, and for a ball out the pair whose contact ended last (ties: the
first pursuer in the team's order). The 1-v-1 is the one-pair case.

Contact rules (`contact`):
- `"foul"` (default): a contact is any geom of P touching any geom of E, judged at every physics
  step (MuJoCo's P-E contact sensor and the robots' centre sensors, whose histories the physics
  reads once a control cycle: `Physics.watch_robot_contact`). Steps with contact less than
  `contact_gap_s` apart (from one such step's time to the next's) make one contact, which lasts
  from its first step to its last. A foul is called when one contact has lasted
  `foul_contact_s` (pushing or holding), or when the ball leaves the field during a contact or
  within `pushed_out_s` after it ends (pushed out). The robot at fault is the one whose mean
  closing speed over the contact's steps (its velocity component toward the other's centre)
  exceeds the other's by more than `fault_margin_mps`; where neither does, nobody is at fault
  and play goes on (a ball out then is an ordinary ball out). A capture before the call stands.
- `"play_on"`: contact is physics and nothing more (every game before the foul rules).
- `"pass_through"`: P's and E's bodies do not collide with each other; the ball collides with
  both. No contact, no foul.

Timing: the game is judged at the end of each control cycle. A foul called at a physics step
ends the game at the end of that cycle, before anything else the cycle's end shows (a capture,
a goal). The time the ball left the field is where its centre crossed the line, between the
two cycles' positions.
"""

import math
import typing

from pursuit_mj import finite_number
from pursuit_mj.game import capture_zone as capture_zone_mod
from pursuit_mj.game import pitch, scenario
from pursuit_mj.world import scene

CONTACT_RULES = ("foul", "play_on", "pass_through")
OUTCOMES = ("capture", "ball_out", "ball_stopped", "goal", "timeout", "pursuer_foul",
            "evader_foul")
# P's interceptions: the wins of its own doing (the ball captured, put out or stopped); its
# other win is E's foul (E ran into P).
INTERCEPTIONS = ("capture", "ball_out", "ball_stopped")
PURSUER_WINS = (*INTERCEPTIONS, "evader_foul")
EVADER_WINS = ("goal", "pursuer_foul")
FOULS = ("pursuer_foul", "evader_foul")
# The foul rules' parameters and their settled defaults (docs/scenario.md, "Body contact").
FOUL_DEFAULTS = {"foul_contact_s": 0.3, "contact_gap_s": 0.2, "pushed_out_s": 0.5,
                 "fault_margin_mps": 0.1}
# Round-off allowance on times summed from physics steps (s).
_TIME_TOLERANCE_S = 1e-9
# The 1-v-1's one pursuer: a physics without a team's read-outs is read as the 1-v-1's.
_PURSUER = scene.ROBOT_NAMES[0]


class Contact(typing.NamedTuple):
    """One contact between P's and E's bodies: its first and last physics step's times (s),
    its steps with contact, and P's and E's closing speeds summed over them (m/s)."""

    start_s: float
    end_s: float
    steps: int
    pursuer_closing_sum: float
    evader_closing_sum: float

    @property
    def duration_s(self):
        return self.end_s - self.start_s

    @property
    def pursuer_closing_mps(self):
        """P's mean closing speed over the contact's steps."""
        return self.pursuer_closing_sum / self.steps

    @property
    def evader_closing_mps(self):
        return self.evader_closing_sum / self.steps

    def extended(self, time_s, pursuer_closing_mps, evader_closing_mps):
        return Contact(self.start_s, time_s, self.steps + 1,
                       self.pursuer_closing_sum + pursuer_closing_mps,
                       self.evader_closing_sum + evader_closing_mps)


class Call(typing.NamedTuple):
    """A foul as the referee called it: the outcome ('pursuer_foul' or 'evader_foul'), the
    game time of the call (s), why ('holding': the contact lasted foul_contact_s; 'pushed_out':
    the ball left the field during or just after it), the contact it judged and the pursuer in
    that contact with E ('pursuer' in the 1-v-1, 'pursuer_k' in a team game)."""

    outcome: str
    time_s: float
    reason: str
    contact: Contact
    pursuer: str = _PURSUER


class Referee:
    """The rules of one task's games; see the module's text. Raises ValueError naming a bad
    argument and what is allowed."""

    def __init__(self, contact="foul", *, foul_contact_s=FOUL_DEFAULTS["foul_contact_s"],
                 contact_gap_s=FOUL_DEFAULTS["contact_gap_s"],
                 pushed_out_s=FOUL_DEFAULTS["pushed_out_s"],
                 fault_margin_mps=FOUL_DEFAULTS["fault_margin_mps"],
                 capture_zone=None, time_limit_s=scenario.TIME_LIMIT_S):
        if not isinstance(contact, str) or contact not in CONTACT_RULES:
            raise ValueError(f"contact must be one of {', '.join(map(repr, CONTACT_RULES))}, "
                             f"got {contact!r}")
        for name, value in dict(foul_contact_s=foul_contact_s, contact_gap_s=contact_gap_s,
                                pushed_out_s=pushed_out_s,
                                fault_margin_mps=fault_margin_mps).items():
            finite_number.check("Referee", name, value, ">= 0")
        self.contact = contact
        self.foul_contact_s = float(foul_contact_s)
        self.contact_gap_s = float(contact_gap_s)
        self.pushed_out_s = float(pushed_out_s)
        self.fault_margin_mps = float(fault_margin_mps)
        self.capture_zone = capture_zone_mod.default() if capture_zone is None else capture_zone
        self.time_limit_s = float(time_limit_s)
        self.call = None
        self.captured_by = None
        self.contacts = []
        self.pair_contacts = {(_PURSUER, scene.EVADER): self.contacts}
        self._pursuers, self._others = (_PURSUER,), ()
        self._watches = ()
        self._previous_ball_xy = None

    def __repr__(self):
        foul = (f", foul_contact_s={self.foul_contact_s}, contact_gap_s={self.contact_gap_s}, "
                f"pushed_out_s={self.pushed_out_s}, fault_margin_mps={self.fault_margin_mps}"
                if self.contact == "foul" else "")
        return f"Referee(contact={self.contact!r}{foul}, capture_zone={self.capture_zone!r})"

    def with_time_limit(self, time_limit_s):
        """A new referee with these rules and capture zone, for games of `time_limit_s` s, that
        has judged nothing yet (a task makes its own from the rules it is given)."""
        return Referee(self.contact, foul_contact_s=self.foul_contact_s,
                       contact_gap_s=self.contact_gap_s, pushed_out_s=self.pushed_out_s,
                       fault_margin_mps=self.fault_margin_mps, capture_zone=self.capture_zone,
                       time_limit_s=time_limit_s)

    @property
    def judges_contact(self):
        """True under the foul rules (contact is watched at physics-step resolution)."""
        return self.contact == "foul"

    # A game ---------------------------------------------------------------------------------

    def start(self, physics, ball_xy):
        """A game's start: the bodies set to collide or not, contact watched or not, the zone
        in front of this model's E, nothing called; ball_xy the ball's centre now (m). The game's
        pursuers are the physics' `pursuer_names`, their steps with contact its `pair_contacts`
        (a physics without them is read as the 1-v-1's, its `robot_contacts` P's with E)."""
        front = physics.geometry("evader").front_face_m
        if front != self.capture_zone.evader_front_m:
            self.capture_zone = capture_zone_mod.CaptureZone(
                self.capture_zone.depth_m, self.capture_zone.width_m, front)
        if self.contact == "pass_through":
            physics.set_robots_collide(False)
        physics.watch_robot_contact = self.judges_contact
        self._pursuers = tuple(getattr(physics, "pursuer_names", (_PURSUER,)))
        self._others = self._pursuers[1:]
        recorded = getattr(physics, "pair_contacts", None)
        if recorded is None:
            recorded = {(self._pursuers[0], scene.EVADER): physics.robot_contacts}
        for steps in recorded.values():
            steps.clear()
        # Every contact of the game so far of each pursuer with E, the last possibly going on;
        # `contacts` is the first pursuer's (the 1-v-1's P's).
        self.pair_contacts = {(name, scene.EVADER): [] for name in self._pursuers}
        self.contacts = self.pair_contacts[self._pursuers[0], scene.EVADER]
        # (pursuer, its steps with E as the physics records them, its contacts), P0 first, then
        # (None, each two teammates' steps, None): their touching is physics, not a foul.
        self._watches = tuple((name, recorded[name, scene.EVADER], contacts)
                              for (name, _), contacts in self.pair_contacts.items()) + tuple(
            (None, steps, None) for (_, second), steps in recorded.items()
            if second != scene.EVADER)
        self.call = None
        self.captured_by = None
        self._previous_ball_xy = tuple(ball_xy)

    def judge(self, state, physics):
        """The outcome after this control cycle, or None while the game goes on. `state` is
        the true GameState at the cycle's end (its `pursuers` those of the physics given to
        `start`, in its order; ValueError where their number differs)."""
        if self.judges_contact:
            for pursuer, steps, contacts in self._watches:   # one pair in the 1-v-1
                if steps:
                    if contacts is not None:
                        self._follow_contact(pursuer, steps, contacts)
                    steps.clear()
        if self.call is not None:
            return self.call.outcome
        bx, by, vx, vy = state.ball
        (x0, y0), self._previous_ball_xy = self._previous_ball_xy, (bx, by)
        line = scenario.GOAL_LINE_X_M
        if bx >= line and x0 < line:
            # Where the centre crossed the line, between the two cycles' positions.
            y_cross = y0 + (by - y0) * (line - x0) / (bx - x0)
            if pitch.in_goal_mouth(y_cross):
                return "goal"
            return self._ball_out(state.time, (line - x0) / (bx - x0))
        if not pitch.in_field(bx, by):
            return self._ball_out(state.time, _leaving_fraction(x0, y0, bx, by))
        if self._captured(state, physics):
            return "capture"
        if not state.evader_has_ball and math.hypot(vx, vy) < scenario.BALL_STOPPED_SPEED_MPS:
            return "ball_stopped"
        if state.time >= self.time_limit_s - _TIME_TOLERANCE_S:
            return "timeout"
        return None

    def at_fault(self, contact):
        """'pursuer_foul', 'evader_foul' or None: whose mean closing speed over `contact`
        exceeds the other's by more than fault_margin_mps."""
        difference = contact.pursuer_closing_mps - contact.evader_closing_mps
        if difference > self.fault_margin_mps:
            return "pursuer_foul"
        if difference < -self.fault_margin_mps:
            return "evader_foul"
        return None

    # Rules ----------------------------------------------------------------------------------

    def _follow_contact(self, pursuer, steps, contacts):
        """Adds this cycle's contact steps of `pursuer` with E (time s, its and E's closing speed
        m/s) to that pair's `contacts`, and calls holding at the first step at which a contact
        has lasted foul_contact_s with someone at fault, unless another pair's call this cycle
        came earlier."""
        if contacts:
            start, end, count, p_sum, e_sum = contacts[-1]
        else:
            start = end = -math.inf
            count, p_sum, e_sum = 0, 0.0, 0.0
        gap, hold = self.contact_gap_s - _TIME_TOLERANCE_S, self.foul_contact_s - _TIME_TOLERANCE_S
        margin = self.fault_margin_mps
        extends_last = bool(contacts)
        for time_s, p_closing, e_closing in steps:   # only steps with contact: a few a cycle
            if time_s - end < gap:
                count, p_sum, e_sum = count + 1, p_sum + p_closing, e_sum + e_closing
            else:                                    # a new contact
                if count:
                    _keep(contacts, extends_last, Contact(start, end, count, p_sum, e_sum))
                extends_last = False
                start, count, p_sum, e_sum = time_s, 1, p_closing, e_closing
            end = time_s
            # Holding: the contact has lasted foul_contact_s and one side closes faster.
            if end - start >= hold and abs(p_sum - e_sum) >= margin * count:
                contact = Contact(start, end, count, p_sum, e_sum)
                side = self.at_fault(contact)
                if side is not None:
                    _keep(contacts, extends_last, contact)
                    if self.call is None or time_s < self.call.time_s:
                        self.call = Call(side, time_s, "holding", contact, pursuer)
                    return
        _keep(contacts, extends_last, Contact(start, end, count, p_sum, e_sum))

    def _ball_out(self, time_s, fraction):
        """ball_out, or a foul where the ball left during a pursuer's last contact with E or
        within pushed_out_s after it, with someone at fault (of such pairs, the one whose
        contact ended last). fraction: how far through the cycle the ball's centre left (0 to
        1)."""
        if self.judges_contact:
            left_s = time_s - (1.0 - fraction) * scenario.CONTROL_PERIOD_S
            call = None
            for pursuer, _, contacts in self._watches:
                if not contacts:      # no contact yet, or teammates'
                    continue
                last = contacts[-1]
                if left_s <= last.end_s + self.pushed_out_s + _TIME_TOLERANCE_S:
                    side = self.at_fault(last)
                    if side is not None and (call is None or last.end_s > call.contact.end_s):
                        call = Call(side, left_s, "pushed_out", last, pursuer)
            if call is not None:
                self.call = call
                return call.outcome
        return "ball_out"

    def _captured(self, state, physics):
        """A pursuer touches the ball, or its centre lies in the capture zone (E's while E
        dribbles, the ball's after a shot); `captured_by` names the first such pursuer."""
        zone, p = self.capture_zone, state.pursuer
        placed = zone.placement(state.evader_has_ball, state.evader, state.ball)
        if physics.touching_ball(self._pursuers[0]) or zone.contains(p.x, p.y, *placed):
            self.captured_by = self._pursuers[0]
            return True
        # P0 alone is the 1-v-1; a team's others follow in order (GameState.other_pursuers).
        others = state.other_pursuers
        if others or self._others:
            if len(others) != len(self._others):
                raise ValueError(f"Referee.judge: state must hold the {len(self._pursuers)} "
                                 f"pursuers {self._pursuers} of the physics the game started "
                                 f"on, got {1 + len(others)}")
            for name, p in zip(self._others, others):
                if physics.touching_ball(name) or zone.contains(p.x, p.y, *placed):
                    self.captured_by = name
                    return True
        return False


def _keep(contacts, replace_last, contact):
    """Puts `contact` in place of the list's last (the same contact, grown) or after it."""
    if replace_last:
        contacts[-1] = contact
    else:
        contacts.append(contact)


def _leaving_fraction(x0, y0, x1, y1):
    """How far (0 to 1) along the move from (x0, y0), inside the field, to (x1, y1), outside
    it, the point crosses the field's boundary (1 where the start was outside too)."""
    fraction = 1.0
    for start, end, high in ((x0, x1, scenario.FIELD_LENGTH_M), (y0, y1, scenario.FIELD_WIDTH_M)):
        if end < 0.0 and start >= 0.0:
            fraction = min(fraction, start / (start - end))
        elif end > high and start <= high:
            fraction = min(fraction, (high - start) / (end - start))
    return fraction
