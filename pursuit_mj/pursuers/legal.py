"""The legal form of the predictive pursuers' planner (docs/scenario.md, "The legal pursuer").

The paper's P drives at a constant 1.5 m/s and its payoff knows nothing of bodies. The legal
form plays the same method on robots that may not push:

- **Actions**: speeds (0, 0.75, 1.5) m/s x the paper's 11 turn rates, 33 actions, numbered
  speed-major: action a = speed index * 11 + turn index (so ties go to the slower speed, then,
  as in the paper's form, to the turn rates from right to left).
- **P's own motion**: P predicts itself as a unicycle whose speed moves toward the commanded
  one at most at ACCELERATION_MPS2 (measured in the simulator: 0 -> 1.5 m/s and back take
  about 0.38 s; a step command saturates the wheels' force, so the speed ramps linearly),
  from the speed it has now; each later step starts at the speed the step before commanded.
  The turn rate is taken as commanded at once.
- **P's and E's bodies** (`prediction`): P's and E's footprints (`contact`) are sampled every
  sample_s along each prediction step as P's action and E's virtual action play out. Two
  predictions of what the bodies do:
  - `"brake"` (the default): the brake rule (`braking`). Where P's path would run into E's
    and P can still brake for it, P's path stops short, standing; the referee's fault rule
    says who a contact is on. A pair's single payoff is 1 for a predicted capture (a stop on
    E's path that E's zone reaches first is one), 0 for a contact with P at fault (a foul:
    E's free kick), else the paper's J at where P's path ends. From k = 2, a pair whose step
    ended in an event keeps it: P stays where it stopped.
  - `"hold"`: each action is held for the whole step, and a pair of paths costs the largest
    overlap depth before a predicted capture (P's centre in E's capture zone), contact_weight
    times it subtracted from the paper's J.
  The paper's two features, their weights and E's virtual actions and preferences are
  unchanged.

A sequence's value is, as in `decision`, the sum over depths of the expected (or, for minimax,
E's worst) single payoff. The search is vectorized over actions,
sequences and samples. `search="beam"` keeps the beam_width best prefixes at each depth over
all first actions (at k = 2 the paper's form's beam, beam_width per first action, would keep
all 33 x 33 sequences); `exhaustive` keeps them all. After a shot E is the ball and P plans
against its path, at its legal speeds, with the contact feature of E's body expected over E's
virtual actions held equal (in both predictions: E's body has no capture zone then).

Many games at once (`plan_together`, for games played in lockstep): the "brake" prediction at
k = 1 works out any number of games' plans in one pass, every array with a leading axis of
games, and each game's Plan is the one it has alone to the last bit; `plan` runs the same code
for its one game.
"""

import math

import numpy as np

from pursuit_mj import finite_number
from pursuit_mj.game import scenario, situations
from pursuit_mj.pursuers import braking, contact, decision, planner
from pursuit_mj.pursuers import prediction as prediction_mod
from pursuit_mj.pursuers import payoff as payoff_mod
from pursuit_mj.pursuers.sampled_paths import Aggregate, Frame, Paths, Prefixes, children_of
from pursuit_mj.world import robot

SPEEDS_MPS = scenario.LEGAL_PURSUER_SPEEDS_MPS
# P's speed changes at most this fast (m/s^2): measured, 1.5 m/s <-> 0 in 0.37-0.38 s
# (tests/test_legal_pursuer.py measures it in the simulator).
ACCELERATION_MPS2 = braking.BRAKING_MPS2
# What the legal prediction does with P's and E's bodies (module docstring), and the speed E's
# virtual actions are predicted at (the speed P's filter estimates is clipped to [0, top]).
PREDICTIONS = scenario.LEGAL_PREDICTIONS
EVADER_SPEEDS = scenario.LEGAL_EVADER_SPEEDS
# Chosen on the tuning set, never on Table 1 (examples/tuning_set.py: the dribble task at ten
# start angles Table 1 does not use and 200 `random` games, against the body-aware evader; the
# most wins that are not E's fouls with P's own fouls at most 10 %): with the brake rule, E at
# its estimated speed won 244 of 700 (29 own fouls), at its top speed 23 (1), the held form 62
# and 34.
DEFAULT_EVADER_SPEED = "estimated"
SAMPLE_S = scenario.LEGAL_CONTACT_SAMPLE_S
# Chosen once on the `random` task (seeds 5000-5199, foul rules, k = 1), never on Table 1: of
# 0, 0.5, 1, 2, 4 and 8 the weight with the most wins of the two legal pursuers' 400 games,
# within 8 games of the best the fewest own fouls: 4 (148 wins, 1 own foul; 0 gave 156, 34).
DEFAULT_CONTACT_WEIGHT = 4.0
# (P path, E path, sample) triples above which the contact is worked out only at the samples
# with the centres within reach.
_DENSE_PAIRS = 20_000
# Children whose contact the beam works out at a time, in the order of their bounds.
_BOUND_BATCH = 24


def plan_together(calls):
    """The Plans of calls, a list of (planner, kwargs) pairs (kwargs: every argument of one
    `planner.plan(**kwargs)` by name, as `PredictivePursuer.decide` passes them): the list
    `[planner.plan(**kwargs) for planner, kwargs in calls]` gives, each Plan equal to the
    last bit (action, omega, speed, sequence and value), the Plans of many games worked out
    together (`planner.plan_together`).

    Vectorized over a leading axis of games: the legal form's "brake" prediction at k = 1
    with aggregate "expected" (the default pursuer's plan: `LegalPlanner._first_step_values`,
    which plan runs too, for one game) and the paper's form at k = 1 (`decision.Planner`,
    expected, E's first action not known), in groups of the calls whose planners share a
    settings key (`_together_key`: all that plan reads of the planner, the capture zone of
    `set_capture_zone` and the fault margin of `use_fault_margin` included). Every other call
    (k >= 2, "hold", minimax, the paper's form with E's first action known, a subclass with a
    plan of its own) runs `planner.plan(**kwargs)`. Nothing depends on the batch: the
    arithmetic is elementwise, and each product over the games is numpy's batched matmul,
    which calls BLAS once a game on the shapes a game alone has (folding the games into one
    product would change last bits). Raises TypeError naming calls where it is not a list of
    (planner, dict) pairs, and what a plan raises, as it would.

    Microseconds per plan of the default planner (`pursuers.make("self_adaptive",
    legal=True)`) on the arguments its games pass it (83 calls recorded in six intercept
    games, P and E within reach of each other in 80 % of them; 32 planners), the best of 9
    runs, measured on a loaded 2-core machine (runs vary by up to half with its load):

        planner.plan, one at a time      560-620   (590-650 before plan ran this code)
        plan_together, N = 1             590-660
        plan_together, N = 8             165-180
        plan_together, N = 32            115-145

    The paper's form at k = 1: plan 95-100 (80-85 before), N = 8 41-45, N = 32 30-33.
    """
    return planner.plan_together(calls)


def check_legal(legal):
    """Returns legal if it is a bool, else raises ValueError naming it."""
    if not isinstance(legal, (bool, np.bool_)):
        raise ValueError(f"legal must be True (the robot-level legal form) or False (the "
                         f"paper's form), got {legal!r}")
    return bool(legal)


def check_contact_weight(weight, owner):
    """Returns contact_weight as a float if it is a finite number >= 0, else raises ValueError
    naming it and `owner`, the class that takes it."""
    return finite_number.check(owner, "contact_weight", weight, ">= 0",
                               "the weight of the contact feature, per metre of overlap")


def check_evader_speed(evader_speed):
    """Returns evader_speed if it is one of EVADER_SPEEDS, else raises ValueError naming it."""
    if not isinstance(evader_speed, str) or evader_speed not in EVADER_SPEEDS:
        raise ValueError(f"evader_speed must be one of {', '.join(map(repr, EVADER_SPEEDS))} "
                         f"(E's virtual actions at E's top speed, or at the speed P's filter "
                         f"estimates), got {evader_speed!r}")
    return evader_speed


def check_prediction(prediction_name):
    """Returns the legal prediction's name if it is one of PREDICTIONS, else raises ValueError
    naming it."""
    if not isinstance(prediction_name, str) or prediction_name not in PREDICTIONS:
        raise ValueError(f"legal_prediction must be one of {', '.join(map(repr, PREDICTIONS))} "
                         f"(the brake rule, or each action held for the whole step), got "
                         f"{prediction_name!r}")
    return prediction_name


def action_table(speeds_mps=SPEEDS_MPS, turn_rates_rad_s=scenario.PURSUER_ACTIONS_RAD_S):
    """(speeds (A,), turn rates (A,)) of the legal actions, speed-major."""
    speeds = np.asarray(speeds_mps, dtype=float)
    omegas = np.asarray(turn_rates_rad_s, dtype=float)
    return np.repeat(speeds, omegas.size), np.tile(omegas, speeds.size)


class LegalPlanner(planner.PlannerBase):
    """The legal form's predictor, payoff and decision tree; `plan` and `plan_ball` as
    `decision.Planner`'s, with P's speed now (m/s) as an extra argument.

    horizon: k steps (1 .. 4) of step_s seconds, each sampled every sample_s (step_s must be
    a whole number of samples); prediction: "brake" (the default) or "hold" (module
    docstring); contact_weight: per metre of overlap, the "hold" prediction's contact feature
    and, in both, E's body's after a shot; acceleration_mps2: P's speed change limit in its own
    prediction (math.inf: at once); braking_mps2, reaction_s, fault_margin_mps: the brake
    rule's (`braking.BrakeRule`; the fault margin is the referee's, which `use_referee` hands
    over); capture_zone: the `CaptureZone` planned on (None: the scenario's;
    `set_capture_zone` changes it, as the pursuers do to the task's).
    """

    def __init__(self, horizon=1, *, search="exhaustive", beam_width=8, step_s=1.0,
                 sample_s=SAMPLE_S, payoff=None, partition=None,
                 contact_weight=DEFAULT_CONTACT_WEIGHT, speeds_mps=SPEEDS_MPS,
                 turn_rates_rad_s=scenario.PURSUER_ACTIONS_RAD_S,
                 evader_actions_rad_s=scenario.EVADER_VIRTUAL_ACTIONS_RAD_S,
                 evader_speed_mps=scenario.EVADER_SPEED_MPS,
                 acceleration_mps2=ACCELERATION_MPS2, prediction="brake",
                 braking_mps2=braking.BRAKING_MPS2, reaction_s=braking.REACTION_S,
                 fault_margin_mps=braking.BrakeRule().fault_margin_mps,
                 capture_zone=None, ball_deceleration_mps2=scenario.BALL_DECELERATION_MPS2):
        self.prediction = check_prediction(prediction)
        self.brake_rule = braking.BrakeRule.checked(braking_mps2, reaction_s, fault_margin_mps)
        samples = step_s / sample_s if np.isfinite(sample_s) and sample_s > 0.0 else 0.0
        if not (samples >= 1.0 and abs(samples - round(samples)) < 1e-9):
            raise ValueError(f"sample_s must divide step_s ({step_s} s) into a whole number "
                             f"of samples, got {sample_s!r}")
        if not (acceleration_mps2 > 0.0):
            raise ValueError(f"acceleration_mps2 must be > 0 (m/s^2; math.inf: at once), got "
                             f"{acceleration_mps2!r}")
        self.sample_s = float(sample_s)
        self.samples = int(round(samples))
        self.contact_weight = check_contact_weight(contact_weight, type(self).__name__)
        self.payoff = payoff_mod.Payoff() if payoff is None else payoff
        self.speeds_mps = np.asarray(speeds_mps, dtype=float)
        self.turn_rates_rad_s = np.asarray(turn_rates_rad_s, dtype=float)
        self.action_speeds_mps, self.pursuer_actions_rad_s = action_table(
            self.speeds_mps, self.turn_rates_rad_s)
        self.evader_actions_rad_s = np.asarray(evader_actions_rad_s, dtype=float)
        self.evader_speed_mps = float(evader_speed_mps)
        self.acceleration_mps2 = float(acceleration_mps2)
        self.ball_deceleration_mps2 = float(ball_deceleration_mps2)
        self.evader_dribbler_offset_m = robot.default_geometry("evader").dribbler_offset_m
        self.pursuer_footprint = contact.footprint("pursuer")
        self.evader_footprint = contact.footprint("evader")
        super().__init__(horizon, search=search, beam_width=beam_width, step_s=step_s,
                         partition=partition, capture_zone=capture_zone)
        self._zone_changed()
        h, n = self.sample_s, self.samples
        self._times_s = h * np.arange(1, n + 1)
        omega = self.turn_rates_rad_s[:, None]
        # Per turn rate and sample interval: the chord's direction (from the start heading)
        # per metre of arc, and the heading at the interval's end.
        mid = omega * (np.arange(n) + 0.5) * h
        chord = np.sinc(omega * h / (2.0 * np.pi))
        unit_x, unit_y = chord * np.cos(mid), chord * np.sin(mid)
        # The sample positions are running sums of each interval's chord: one matrix takes a
        # speed's arc lengths (S,) to its x then y at every sample for every turn rate.
        running = np.triu(np.ones((n, n)))                      # interval i counts at j >= i
        self._chords = np.concatenate([
            (unit_x[:, :, None] * running[None]).transpose(1, 0, 2).reshape(n, -1),
            (unit_y[:, :, None] * running[None]).transpose(1, 0, 2).reshape(n, -1)], axis=1)
        self._travelled_at_speed = self.speeds_mps[:, None] * self._times_s[None, :]
        self._heading = np.tile(omega * self._times_s, (self.speeds_mps.size, 1))
        self._heading_cos, self._heading_sin = np.cos(self._heading), np.sin(self._heading)
        # Steps after the first start at the speed the step before commanded.
        table = [self._step_samples(v) for v in self.speeds_mps]
        self._from_speed = Paths(*(np.stack([getattr(t, c) for t in table])
                                   for c in ("x", "y", "theta", "speed_mps", "run_m")))
        self._speed_index = np.repeat(np.arange(self.speeds_mps.size), self.turn_rates_rad_s.size)
        self._e_local = Paths(*prediction_mod.unicycle(0.0, 0.0, 0.0, self.evader_speed_mps,
                                                     self.evader_actions_rad_s[:, None],
                                                     self._times_s[None, :]))
        self._goal_xy = np.asarray(scenario.GOAL_CENTRE_XY_M, dtype=float)
        self._first = np.arange(self.pursuer_actions_rad_s.size)

    def _zone_changed(self):
        self.bodies = contact.Bodies(self.pursuer_footprint, self.evader_footprint,
                                     self.capture_zone)
        self._reach_m = self.bodies.reach_m

    def use_fault_margin(self, fault_margin_mps):
        """Asks the referee's fault margin (m/s) from now on."""
        self.brake_rule = braking.BrakeRule.checked(self.brake_rule.braking_mps2,
                                                    self.brake_rule.reaction_s, fault_margin_mps)

    def __repr__(self):
        return (f"LegalPlanner(horizon={self.horizon}, search={self.search!r}"
                f"{self._width_repr()}, prediction={self.prediction!r}, "
                f"contact_weight={self.contact_weight}, payoff={self.payoff!r}, "
                f"partition={self.partition!r})")

    # P's and E's predicted samples -----------------------------------------------------------

    def _step_samples(self, speed_mps):
        """P's local samples of one step from speed_mps: a Paths of (A, S) arrays (x m, y m,
        theta rad, speed m/s, distance run m), per action: the speed ramps to the commanded one
        at the acceleration limit. speed_mps an array (G,) of speeds (one per game): x, y,
        speed and distance (G, A, S), theta (and its cos and sin) (A, S), shared."""
        t = self._times_s
        speeds = np.asarray(speed_mps, dtype=float)
        lead = speeds.shape
        if math.isinf(self.acceleration_mps2):
            travelled = np.broadcast_to(self._travelled_at_speed,
                                        lead + self._travelled_at_speed.shape)
            speed = np.broadcast_to(self.speeds_mps[:, None], travelled.shape)
        else:
            # v(t) = speed + sign(gap) a min(t, |gap| / a): the commanded speed's distance less
            # what the ramp loses (or gains) on the way.
            now = speeds[..., None, None]
            gap = self.speeds_mps[:, None] - now
            ramp = np.minimum(t, np.abs(gap) * (1.0 / self.acceleration_mps2))
            travelled = self._travelled_at_speed - gap * ramp
            travelled += (0.5 * self.acceleration_mps2) * np.sign(gap) * ramp * ramp
            speed = now + np.sign(gap) * self.acceleration_mps2 * ramp
        arcs = travelled.copy()
        arcs[..., 1:] -= travelled[..., :-1]
        xy = arcs @ self._chords                     # (..., speeds, 2 * turn rates * S)
        half = xy.shape[-1] // 2
        x = xy[..., :half].reshape(lead + (-1, t.size))
        y = xy[..., half:].reshape(lead + (-1, t.size))
        turns = self.turn_rates_rad_s.size
        paths = Paths(x, y, self._heading, np.repeat(speed, turns, axis=-2),
                      np.repeat(travelled, turns, axis=-2))
        paths._cos, paths._sin = self._heading_cos, self._heading_sin
        return paths

    def step_samples(self, speed_mps):
        """(33, S, 3): P's local predicted (x m, y m, theta rad) at each sample of a step that
        starts at speed_mps, per action."""
        return self._step_samples(float(speed_mps)).stacked()

    def _evader_speed(self, evader_speed_mps):
        """The speed E's virtual actions are predicted at (m/s): E's top speed where
        evader_speed_mps is None, else that estimate within [0, E's top speed]."""
        if evader_speed_mps is None:
            return self.evader_speed_mps
        return min(max(float(evader_speed_mps), 0.0), self.evader_speed_mps)

    def _evader_local(self, speed_mps):
        """E's local samples of one step, every virtual action, at speed_mps."""
        if speed_mps == self.evader_speed_mps:
            return self._e_local
        return Paths(*prediction_mod.unicycle(0.0, 0.0, 0.0, speed_mps,
                                              self.evader_actions_rad_s[:, None],
                                              self._times_s[None, :]))

    def _evader_paths(self, start, evader_first_omega=None, speed_mps=None, local=None):
        """Per depth: E's samples, a Paths of (N_d, S) arrays, of every E sequence from E's
        pose `start` (a Paths without samples) at speed_mps (None: E's top speed), E's first
        action known where evader_first_omega is given; local: `_evader_local(speed_mps)`
        where the caller has it already."""
        speed_mps = self.evader_speed_mps if speed_mps is None else speed_mps
        local = [self._evader_local(speed_mps) if local is None else local] * self.horizon
        if evader_first_omega is not None:
            first = prediction_mod.unicycle(0.0, 0.0, 0.0, speed_mps,
                                        float(evader_first_omega), self._times_s[None, :])
            local = [Paths(*first)] + local[1:]
        out, parents = [], start
        for steps in local:                     # depths, k <= 4
            paths = steps.started_at(parents)
            out.append(paths)
            parents = paths.ends()
        return out

    # Public ----------------------------------------------------------------------------------

    def plan(self, pursuer_pose, evader_pose, probabilities=None, evader_first_omega=None,
             aggregate="expected", situation=None, pursuer_speed_mps=scenario.PURSUER_SPEED_MPS,
             evader_speed_mps=None):
        """The Plan (`decision.Plan`, with its speed) against a dribbling E at evader_pose;
        arguments as `decision.Planner.plan`'s, P's speed now pursuer_speed_mps (m/s), and the
        speed E's virtual actions are predicted at, evader_speed_mps (m/s, within [0, E's top
        speed]; None: E's top speed, the paper's constant one)."""
        values, sequences = self._values(pursuer_pose, evader_pose, probabilities,
                                         evader_first_omega, aggregate, situation,
                                         pursuer_speed_mps, evader_speed_mps)
        return self._best(values, sequences)

    # One call of plan, its arguments bound: _Call(**kwargs) (TypeError as plan's).
    _Call = planner.call_type(plan)

    def _together_key(self, call):
        """`plan_together`'s key: the "brake" prediction's first step (k = 1, expected) is
        worked out with the others of the same settings (whether E's first action is known,
        and all that plan reads of the planner: the capture zone, the brake rule with its
        fault margin, the bodies, the actions, speeds and samples, the payoff); anything else
        (k >= 2, "hold", minimax, a subclass's own plan) alone (None)."""
        if (type(self).plan is not LegalPlanner.plan or self.prediction != "brake"
                or self.horizon != 1 or not planner.is_expected(call.aggregate)):
            return None
        return (type(self), call.evader_first_omega is None, self.horizon, self.search,
                self.beam_width, self.step_s, self.sample_s, self.samples, self.contact_weight,
                type(self.payoff), self.payoff.weights, self.payoff.scale_m,
                self.speeds_mps.tobytes(), self.turn_rates_rad_s.tobytes(),
                self.evader_actions_rad_s.tobytes(), self.evader_speed_mps,
                self.acceleration_mps2, self.brake_rule, self.capture_zone, self.bodies.pursuer,
                self.bodies.evader, self.bodies.zone, self.evader_dribbler_offset_m,
                self._goal_xy.tobytes(), self._times_s.tobytes())

    def _plans_together(self, members):
        """The Plans of members [(planner, _Call)] of self's `_together_key`, in order."""
        digits, values = decision.choose_rows(self._first_step_values(members), self._first,
                                              self.pursuer_actions_rad_s.size, 1)
        return [self._plan_of(d, v) for d, v in zip(digits, values)]

    def sequence_values(self, pursuer_pose, evader_pose, probabilities=None,
                        evader_first_omega=None, aggregate="expected",
                        pursuer_speed_mps=scenario.PURSUER_SPEED_MPS, evader_speed_mps=None):
        """V of every P sequence, shape (33,) * k, first action first (exhaustive only)."""
        if self.search != "exhaustive":
            raise ValueError("sequence_values needs search='exhaustive'")
        values, _ = self._values(pursuer_pose, evader_pose, probabilities, evader_first_omega,
                                 aggregate, None, pursuer_speed_mps, evader_speed_mps)
        return values.reshape((self.pursuer_actions_rad_s.size,) * self.horizon)

    def plan_ball(self, pursuer_pose, ball_state, pursuer_speed_mps=scenario.PURSUER_SPEED_MPS,
                  evader_pose=None, evader_speed_mps=None):
        """The Plan after a shot: E is the ball on its straight decelerating path, from its
        estimate (x m, y m, vx m/s, vy m/s); P at its legal speeds. With evader_pose (E's body
        after its shot) the contact feature is that body's, expected over E's virtual actions
        held equal (nothing is learned while the ball is shot; no capture zone at E), at
        evader_speed_mps (as in `plan`)."""
        times = self.step_s * np.arange(1, self.horizon + 1)
        path = prediction_mod.ball_path(ball_state, times, self.ball_deceleration_mps2)
        ball = payoff_mod.ball_targets(path, self.capture_zone)
        n, inv = self.pursuer_actions_rad_s.size, 1.0 / self.payoff.scale_m
        frame = Frame(pursuer_pose)
        goal = frame.points(self._goal_xy[None, :])[0] * inv
        intercept, ball_xy = frame.points(ball.intercept_xy) * inv, frame.points(ball.ball_xy) * inv
        e_paths = (None if evader_pose is None or not self.contact_weight
                   else self._evader_paths(frame.pose(evader_pose), None,
                                           self._evader_speed(evader_speed_mps)))
        prefixes = Prefixes.start(pursuer_speed_mps)
        for d in range(self.horizon):
            p_paths = self._children(prefixes, d)
            j = self.payoff.pairwise_scaled(p_paths.end_xy(inv), intercept[d:d + 1],
                                            ball_xy[d:d + 1], goal)[:, 0]
            if e_paths is not None:
                peak, _ = self._contact(p_paths, e_paths[d], None, zone=False)
                j -= self.contact_weight * peak.mean(axis=1)
            values = (j.reshape(-1, n) + prefixes.values[:, None]).ravel()
            sequences = prefixes.children(n)
            if d == self.horizon - 1:
                return self._best(values, sequences)
            keep = self._select(values, sequences)
            prefixes = self._kept(prefixes, p_paths, values, sequences, keep)
        raise AssertionError("unreachable")

    # Internals -------------------------------------------------------------------------------

    def _children(self, prefixes, d):
        """Paths (P * 33, S): the samples of every kept prefix's children at depth d, in the
        frame of P's pose now (where the first step starts at the origin)."""
        if d == 0:
            return self._step_samples(prefixes.speed_mps)
        return self._from_speed.take(prefixes.speed_index).started_at(prefixes.poses,
                                                                        per_parent=True)

    def _kept(self, prefixes, p_paths, values, sequences, keep):
        n = self.pursuer_actions_rad_s.size
        return Prefixes(p_paths.ends().take(keep), self._speed_index[keep % n], None,
                         sequences[keep], values[keep])

    def _values(self, pursuer_pose, evader_pose, probabilities, evader_first_omega, aggregate,
                situation, pursuer_speed_mps, evader_speed_mps):
        """(values, sequences) of the P sequences left at the last depth."""
        planner.check_aggregate(aggregate)
        if self.prediction == "brake" and self.horizon == 1 and aggregate == "expected":
            call = self._Call(pursuer_pose, evader_pose, probabilities, evader_first_omega,
                              aggregate, situation, pursuer_speed_mps, evader_speed_mps)
            return self._first_step_values([(self, call)])[0], self._first
        evader_speed_mps = self._evader_speed(evader_speed_mps)
        evader_local = self._evader_local(evader_speed_mps)
        # The search works in P's frame now: P's first step needs no moving, and distances
        # and overlaps do not depend on the frame; situations are sorted in the world's.
        frame = Frame(pursuer_pose)
        evader_start = frame.pose(evader_pose)
        search = _Search(frame, evader_start,
                         self._evader_paths(evader_start, evader_first_omega, evader_speed_mps,
                                            evader_local),
                         frame.points(self._goal_xy[None, :])[0] * (1.0 / self.payoff.scale_m),
                         float(pursuer_speed_mps), aggregate, evader_first_omega,
                         evader_speed_mps, evader_local)
        search.table, search.weights = self._weights(pursuer_pose, evader_pose, probabilities,
                                                     evader_first_omega, aggregate, situation)
        if self.prediction == "brake":
            return self._brake_values(search)
        if self.horizon == 1 and aggregate == "expected":
            return self._hold_first_step(search)
        return self._hold_values(search)

    def _weights(self, pursuer_pose, evader_pose, probabilities, evader_first_omega, aggregate,
                 situation):
        """(table, weights): E's preference table where later depths look situations up in it
        (else None), and the weights of E's first step (one row; None: equal)."""
        if probabilities is None or aggregate != "expected":
            return None, None
        getter = getattr(probabilities, "probabilities", None)
        if evader_first_omega is not None:              # E's first action known
            return self._check_probabilities(getter() if getter is not None
                                             else probabilities), np.ones((1, 1))
        now = (situations.situation_of(self.partition, pursuer_pose, evader_pose)
               if situation is None else situation)
        if getter is not None and self.horizon == 1:    # the one row used
            return None, self._check_probabilities(getter(now)[None, :], rows=1)
        table = self._check_probabilities(getter() if getter is not None else probabilities)
        return table, table[now][None, :]

    def _first_step_targets(self, search):
        """E's Targets after its first step, in P's frame."""
        if search.evader_first_omega is None:
            return self._first_targets(search.evader_start, search.evader_local)
        return self._targets(search.evader_paths[0].ends())

    def _first_step_values(self, calls):
        """(G, 33): the "brake" prediction's values at the paper's k = 1 (one step, no
        prefixes: the same values as `_brake_values`, with less bookkeeping) of G calls
        [(planner, `_Call`)], the planners of self's settings (`_together_key`) and E's first
        action known in all calls or in none: worked out together, every array with a leading
        axis of games, each game's values those it has alone (the module's `plan_together`)."""
        n = self.pursuer_actions_rad_s.size
        inv = 1.0 / self.payoff.scale_m
        known = calls[0][1].evader_first_omega is not None
        # The closing speed's bound of `_reachable`, and the goal's centre as a world pose.
        top_mps = float(self.speeds_mps.max())
        last_s = float(self._times_s[-1])
        goal_pose = (float(self._goal_xy[0]), float(self._goal_xy[1]), 0.0)
        rows, weights = [], []
        for owner, call in calls:           # each game's numbers, as plan works them out
            speed = float(call.pursuer_speed_mps)
            frame = Frame(call.pursuer_pose)
            x0, y0, t0 = frame.relative(call.evader_pose)
            goal_x, goal_y, _ = frame.relative(goal_pose)
            closing = max(abs(speed), top_mps) + self.evader_speed_mps
            # Too far apart to meet in the step (`_reachable`): no contact or capture.
            far = closing * last_s < math.hypot(x0, y0) - self._reach_m
            rows.append((speed, self._evader_speed(call.evader_speed_mps), x0, y0, t0,
                         math.cos(t0), math.sin(t0),
                         float(call.evader_first_omega) if known else 0.0,
                         goal_x * inv, goal_y * inv, far))
            weights.append(owner._weights(call.pursuer_pose, call.evader_pose,
                                          call.probabilities, call.evader_first_omega,
                                          "expected", call.situation)[1])
        rows = np.array(rows)
        speed, e_speed, x0, y0, t0, c0, s0, omega, _, _, far = rows.T
        goal = rows[:, 8:10]
        p_paths = self._step_samples(speed)                             # (G, 33, S)
        # E's first step in its own frame (`_evader_local`), then from its pose in P's.
        lx, ly, lt = prediction_mod.unicycle(
            0.0, 0.0, 0.0, e_speed[:, None, None],
            omega[:, None, None] if known else self.evader_actions_rad_s[:, None],
            self._times_s[None, :])
        at = (slice(None), None, None)
        ex = x0[at] + (c0[at] * lx - s0[at] * ly)
        ey = y0[at] + (s0[at] * lx + c0[at] * ly)
        et = t0[at] + lt
        evader = braking.EvaderSteps(ex, ey, np.cos(et), np.sin(et), e_speed)
        targets = (self._targets(Paths(ex[..., -1], ey[..., -1], et[..., -1])) if known
                   else self._moved_targets(lx, ly, lt, x0, y0, c0, s0))
        near = np.flatnonzero(far == 0.0)
        if near.size == speed.size:         # every game: no copies
            outcomes = self._outcomes(p_paths, evader, speed, slice(None))
        else:
            count_e = ex.shape[1]
            outcomes = braking.Outcomes(
                np.full((speed.size, n, count_e), braking.CLEAR),
                np.repeat(p_paths.x[..., -1:], count_e, axis=-1),
                np.repeat(p_paths.y[..., -1:], count_e, axis=-1))
            if near.size:
                for whole, part in zip(outcomes, self._outcomes(p_paths, evader, speed, near)):
                    whole[near] = part
        payoffs = self._brake_payoffs(outcomes, targets, goal)
        if n * ex.shape[1] > _DENSE_PAIRS // self.samples:
            # Apart, `_payoffs` takes the float32 form at so many pairs: each game alone.
            for g in np.flatnonzero(far):
                payoffs[g] = self._payoffs(Paths(p_paths.x[g], p_paths.y[g], self._heading),
                                           payoff_mod.Targets(targets.intercept_xy[g],
                                                              targets.ball_xy[g]), goal[g])
        weighted = [g for g, w in enumerate(weights) if w is not None]
        if len(weighted) == speed.size:     # E's preference in every game
            return np.matmul(payoffs, np.array([w[0] for w in weights])[:, :, None])[..., 0]
        values = payoffs.mean(axis=-1)
        if weighted:
            rows_w = np.array([weights[g][0] for g in weighted])[:, :, None]
            values[weighted] = np.matmul(payoffs[weighted], rows_w)[..., 0]
        return values

    def _outcomes(self, p_paths, evader, speed, games):
        """`braking.outcomes` of the first step of the games `games` (an index) of P's paths
        p_paths (G, 33, S), from its speeds now (G,) m/s, against E's `evader`."""
        return braking.outcomes(
            self.brake_rule, self.bodies,
            braking.PursuerSteps(p_paths.x[games], p_paths.y[games], p_paths.cos, p_paths.sin,
                                 p_paths.speed_mps[games], p_paths.run_m[games], 0.0, 0.0, 1.0,
                                 0.0, speed[games, None]),
            braking.EvaderSteps(*(v[games] for v in evader[:4]), evader.speed_mps[games]))

    def _moved_targets(self, lx, ly, lt, x0, y0, c0, s0):
        """E's Targets after its first step (every virtual action), in P's frame, (G, E, 2)
        each, as `_first_targets` works them out: in E's own frame (lx, ly, lt: E's local
        samples, (G, E, S) and (E, S)), then moved to E's start (x0, y0 m, and the cos c0 and
        sin s0 of its heading, (G,))."""
        ends = Paths(lx[..., -1], ly[..., -1], np.broadcast_to(lt[..., -1], lx.shape[:-1]))
        local = self._targets(ends)
        local = np.concatenate([local.intercept_xy, local.ball_xy], axis=-2)
        rotation = np.empty((c0.size, 2, 2))        # [[c, s], [-s, c]] per game
        rotation[:, 0, 0], rotation[:, 0, 1] = c0, s0
        rotation[:, 1, 0], rotation[:, 1, 1] = -s0, c0
        moved = np.matmul(local, rotation)
        moved[..., 0] += x0[:, None]
        moved[..., 1] += y0[:, None]
        half = moved.shape[1] // 2
        return payoff_mod.Targets(moved[:, :half], moved[:, half:])

    def _brake_payoffs(self, outcomes, targets, goal):
        """Each pair's single payoff by the brake rule: 1 for a capture, 0 for P's fault, else
        the paper's J where P's path ends."""
        inv = 1.0 / self.payoff.scale_m
        payoffs = self.payoff.at_points_scaled(outcomes.end_x * inv, outcomes.end_y * inv,
                                               targets.intercept_xy * inv,
                                               targets.ball_xy * inv, goal)
        return np.where(outcomes.kind == braking.CAPTURE, 1.0,
                        np.where(outcomes.kind == braking.PURSUER_FAULT, 0.0, payoffs))

    def _hold_first_step(self, search):
        """The "hold" prediction's values at the paper's k = 1: one step, no prefixes."""
        evader_step = search.evader_paths[0]
        targets = self._first_step_targets(search)
        p_paths = self._step_samples(search.speed_mps)
        payoffs = self._payoffs(p_paths, targets, search.goal)
        reachable = self._reachable(search.evader_start, search.speed_mps)
        if self.contact_weight and reachable.start < self.samples:   # else too far apart
            payoffs -= self.contact_weight * self._contact(p_paths.samples(reachable),
                                                           evader_step.samples(reachable),
                                                           None)[0]
        weights = search.weights
        return (payoffs.mean(axis=1) if weights is None else payoffs @ weights[0]), self._first

    def _hold_values(self, search):
        """The "hold" prediction's values, depth by depth over kept prefixes."""
        n, k, aggregate = self.pursuer_actions_rad_s.size, self.horizon, search.aggregate
        prefixes = Prefixes.start(search.speed_mps)
        captured = None             # (P prefixes, E sequences): capture predicted before
        path_sums = None            # minimax: each pair's sum over depths so far
        for depth in range(k):      # k <= 4
            evader_step = search.evader_paths[depth]
            targets = self._targets(evader_step.ends())
            p_paths = self._children(prefixes, depth)
            payoffs = self._payoffs(p_paths, targets, search.goal)
            branch = self._branch(search, depth)
            captured_before = None if captured is None else children_of(captured, n, branch)
            if aggregate == "minimax" and path_sums is not None:
                payoffs += children_of(path_sums, n, branch)
            sequences = prefixes.children(n)
            value = Aggregate(aggregate, search.weights, prefixes.values, n)
            exact = None if self.beam_width is None else 1 if depth == k - 1 else self.beam_width
            values, captured, payoffs = self._with_contact(p_paths, evader_step, captured_before,
                                                           payoffs, value, sequences, exact)
            if aggregate == "minimax":
                path_sums = payoffs
            if depth == k - 1:
                return values, sequences
            keep, prefixes, path_sums = self._next_depth(search, prefixes, p_paths, evader_step,
                                                         values, sequences, path_sums)
            captured = captured[keep]
        raise AssertionError("unreachable")

    def _brake_values(self, search):
        """The "brake" prediction's values (`braking`), depth by depth over kept prefixes: a
        pair whose step ended in an event (a capture, a foul, P standing) keeps it at later
        depths, with P where its path ended."""
        n, k, aggregate = self.pursuer_actions_rad_s.size, self.horizon, search.aggregate
        prefixes = Prefixes.start(search.speed_mps)
        ended = None                # (P prefixes, E sequences): braking.Outcomes so far
        path_sums = None            # minimax: each pair's sum over depths so far
        for depth in range(k):      # k <= 4
            evader_step = search.evader_paths[depth]
            targets = self._targets(evader_step.ends())
            p_paths = self._children(prefixes, depth)
            p_steps = self._pursuer_steps(p_paths, prefixes, depth)
            branch = self._branch(search, depth)
            examine = before = None
            if ended is not None:       # an event at an earlier depth stands
                before = braking.Outcomes(*(children_of(a, n, branch) for a in ended))
                examine = (before.kind == braking.CLEAR) & self._may_meet(
                    p_steps, search.evader_paths[depth - 1].ends(), branch)
            outcomes = braking.outcomes(self.brake_rule, self.bodies, p_steps,
                                        _evader_steps(evader_step, search.evader_speed_mps),
                                        examine)
            if before is not None:
                settled = before.kind != braking.CLEAR
                outcomes = braking.Outcomes(*(np.where(settled, b, o)
                                              for b, o in zip(before, outcomes)))
            payoffs = self._brake_payoffs(outcomes, targets, search.goal)
            if aggregate == "minimax" and path_sums is not None:
                payoffs += children_of(path_sums, n, branch)
            sequences = prefixes.children(n)
            values = Aggregate(aggregate, search.weights, prefixes.values, n)(payoffs, None)
            if aggregate == "minimax":
                path_sums = payoffs
            if depth == k - 1:
                return values, sequences
            keep, prefixes, path_sums = self._next_depth(search, prefixes, p_paths, evader_step,
                                                         values, sequences, path_sums)
            ended = braking.Outcomes(*(a[keep] for a in outcomes))
        raise AssertionError("unreachable")

    def _next_depth(self, search, prefixes, p_paths, evader_step, values, sequences, path_sums):
        """(keep, prefixes, path_sums) for the next depth: the indices of the children kept,
        those children as prefixes, and their pairs' sums so far (minimax; else None); E's
        weights move on with them."""
        keep = self._select(values, sequences)
        self._next_weights(search, p_paths, evader_step, keep)
        return (keep, self._kept(prefixes, p_paths, values, sequences, keep),
                None if path_sums is None else path_sums[keep])

    def _pursuer_steps(self, p_paths, prefixes, depth):
        """P's paths at depth as the brake rule reads them (`braking.PursuerSteps`)."""
        n = self.pursuer_actions_rad_s.size
        if depth == 0:
            start_x = start_y = start_sin = np.zeros(p_paths.count)
            start_cos = np.ones(p_paths.count)
            start_speed = np.full(p_paths.count, prefixes.speed_mps)
        else:
            poses = prefixes.poses
            start_x, start_y = np.repeat(poses.x, n), np.repeat(poses.y, n)
            start_cos, start_sin = np.repeat(poses.cos, n), np.repeat(poses.sin, n)
            start_speed = np.repeat(self.speeds_mps[prefixes.speed_index], n)
        return braking.PursuerSteps(p_paths.x, p_paths.y, p_paths.cos, p_paths.sin,
                                    p_paths.speed_mps, p_paths.run_m, start_x, start_y,
                                    start_cos, start_sin, start_speed)

    def _may_meet(self, p_steps, evader_starts, branch):
        """(P paths, E sequences): whether the pair's players start the step close enough to
        touch or capture in it, at their top speeds; E's sequences start at evader_starts
        (each one's branch children in a row)."""
        ex = np.repeat(evader_starts.x, branch)
        ey = np.repeat(evader_starts.y, branch)
        gap = np.hypot(p_steps.start_x[:, None] - ex[None, :],
                       p_steps.start_y[:, None] - ey[None, :])
        return gap <= self._reach_m + (self.speeds_mps.max() + self.evader_speed_mps) * self.step_s

    def _branch(self, search, depth):
        """How many children each E sequence of the depth before has at depth."""
        paths = search.evader_paths
        return paths[depth].count // (1 if depth == 0 else paths[depth - 1].count)

    def _targets(self, evader_ends):
        """E's Targets (intercepting points and ball points, in P's frame) at evader_ends."""
        return payoff_mod.evader_targets(evader_ends.stacked(), self.evader_front_face_m,
                                         self.evader_dribbler_offset_m, self.capture_zone)

    def _next_weights(self, search, p_paths, evader_step, keep):
        """E's preference weights of the kept prefixes' next depth, each pair's predicted
        situation looked up in the table (nothing to do with equal weights)."""
        if search.weights is None:
            return
        n = self.pursuer_actions_rad_s.size
        px, py, pt = search.frame.world(p_paths.ends().take(keep))
        ex, ey, et = search.frame.world(evader_step.ends())
        m = situations.classify(self.partition, px[:, None], py[:, None], pt[:, None],
                                ex[None, :], ey[None, :], et[None, :])
        weights = search.weights
        parent = weights[keep // n] if weights.shape[0] > 1 else np.broadcast_to(
            weights, (keep.size, weights.shape[1]))
        search.weights = (parent[:, :, None] * search.table[m]).reshape(keep.size, -1)

    def _first_targets(self, e_start, local):
        """E's targets after its first step (every virtual action) from e_start (a pose in P's
        frame), local E's first step in its own frame (`_evader_local`): worked out there,
        then moved (`_moved_targets`)."""
        t0 = float(e_start.theta[0])
        moved = self._moved_targets(local.x[None], local.y[None], local.theta, e_start.x,
                                    e_start.y, np.array([math.cos(t0)]),
                                    np.array([math.sin(t0)]))
        return payoff_mod.Targets(moved.intercept_xy[0], moved.ball_xy[0])

    def _reachable(self, e_start, speed_mps):
        """The first step's samples (a slice) at which P, at the origin now, and E, at e_start
        (a pose in P's frame), can be within reach of a contact or a capture: the centres
        close at most at the two players' top speeds' sum."""
        gap = math.hypot(float(e_start.x[0]), float(e_start.y[0])) - self._reach_m
        closing = max(abs(float(speed_mps)), self.speeds_mps.max()) + self.evader_speed_mps
        return slice(int(np.searchsorted(closing * self._times_s, gap)), None)

    def _payoffs(self, p_paths, targets, goal):
        """(P paths, E sequences): the paper's J at the step's end (targets in metres, goal
        divided by the scale k, all in P's frame), float64; in float32 through
        `Payoff.outer_parts` where the arrays are large (from k = 2), as the paper's form."""
        inv = 1.0 / self.payoff.scale_m
        intercept, ball = targets.intercept_xy * inv, targets.ball_xy * inv
        if p_paths.count * ball.shape[0] <= _DENSE_PAIRS // self.samples:
            return self.payoff.pairwise_scaled(p_paths.end_xy(inv), intercept, ball, goal)
        rows = self.payoff.p_matrix(p_paths.end_xy(1.0), (0.0, 0.0), np.float32)
        parts = self.payoff.outer_parts(rows, payoff_mod.Payoff.prepare_scaled(
            intercept, ball, goal, np.float32))
        w1, w2 = self.payoff.weights
        return (w1 * parts[0] + w2 * parts[1]).astype(float)

    def _with_contact(self, p_paths, e_paths, before, j, value, sequences, need):
        """(values, captured, j): each child's value with the contact feature, whether each
        pair has a predicted capture by the step's end, and j less the feature (rows not
        worked out keep j). need: how many best values must be exact (None: all).

        The feature only lowers a value, so a child's value without it bounds its value from
        above. With a beam (need set) the feature is worked out in batches of children in the
        order of that bound, until the next bound falls below the need-th best value found:
        every child left out could not have been chosen (the same choice as working out all).
        """
        count = p_paths.count
        weight = self.contact_weight
        if need is None or count <= _BOUND_BATCH or not weight:
            peak, captured = self._contact(p_paths, e_paths, before)
            j = j - weight * peak if weight else j
            return value(j, None), captured, j
        bounds = value(j, None)
        order = np.lexsort((sequences, -bounds))
        values = np.full(count, -np.inf)
        captured = np.zeros(j.shape, dtype=bool)
        j = j.copy()
        for start in range(0, count, _BOUND_BATCH):   # batches, while a bound may still win
            rows = order[start:start + _BOUND_BATCH]
            peak, captured[rows] = self._contact(p_paths.take(rows), e_paths,
                                                 None if before is None else before[rows])
            j[rows] -= weight * peak
            values[rows] = value(j[rows], rows)
            stop = start + _BOUND_BATCH
            if stop >= count or np.partition(values, -need)[-need] > bounds[order[stop]]:
                break
        return values, captured, j

    def _contact(self, p_paths, e_paths, captured_before, zone=True):
        """(peak, captured_after), each (P paths, E paths): the largest overlap depth of each
        pair's samples before a predicted capture, and whether a capture is predicted by the
        step's end (or before it: captured_before); zone=False: E has no capture zone."""
        a, e, n = p_paths.count, e_paths.count, self.samples
        if a * e * n <= _DENSE_PAIRS:
            depth, inside = self._sampled_pairs(p_paths, e_paths)
            return contact.masked_peak(depth, inside & zone, captured_before, axis=0)
        # Only samples with the centres within reach can touch or capture: the overlap and
        # the capture test are worked out for those alone, in (pair, sample) order.
        dx = p_paths.x[:, None, :] - e_paths.x[None, :, :]
        dy = p_paths.y[:, None, :] - e_paths.y[None, :, :]
        near = np.flatnonzero(np.hypot(dx, dy) <= self._reach_m)
        pair, sample = np.divmod(near, n)
        p_at = (pair // e) * n + sample
        e_at = (pair % e) * n + sample
        depth, inside = self.bodies.sampled(dx.ravel()[near], dy.ravel()[near],
                                      p_paths.cos.ravel()[p_at], p_paths.sin.ravel()[p_at],
                                      e_paths.cos.ravel()[e_at], e_paths.sin.ravel()[e_at])
        inside &= zone
        captured = (np.zeros(a * e, dtype=bool) if captured_before is None
                    else captured_before.ravel().copy())
        peak = np.zeros(a * e)
        if near.size:
            # A sample counts while no capture came at or before it in its pair: the latest
            # pair with a capture so far, in (pair, sample) order, is another one.
            last_capture = np.maximum.accumulate(np.where(inside, pair, -1))
            counted = (last_capture != pair) & ~captured[pair]
            starts = np.flatnonzero(np.r_[True, pair[1:] != pair[:-1]])
            peak[pair[starts]] = np.maximum.reduceat(np.where(counted, depth, 0.0), starts)
            captured[pair[inside]] = True
        return peak.reshape(a, e), captured.reshape(a, e)

    def _sampled_pairs(self, p_paths, e_paths):
        """`contact.Bodies.sampled` of every P path against every E path: (S, P paths, E paths)
        arrays.
        Each player's samples are first repeated out to the full size, samples first: numpy
        runs a broadcast or a reduction over a short last axis several times slower than a
        flat pass."""
        a, e = p_paths.count, e_paths.count

        def spread_p(values):
            return np.repeat(values.T[:, :, None], e, axis=2)

        def spread_e(values):
            return np.repeat(values.T[:, None, :], a, axis=1)

        dx = spread_p(p_paths.x)
        dx -= spread_e(e_paths.x)
        dy = spread_p(p_paths.y)
        dy -= spread_e(e_paths.y)
        return self.bodies.sampled(dx, dy, spread_p(p_paths.cos), spread_p(p_paths.sin),
                             spread_e(e_paths.cos), spread_e(e_paths.sin))

    def _select(self, values, sequences):
        """Indices of the prefixes to expand: all, or the beam_width best (ties: the first
        sequence)."""
        if self.beam_width is None or values.size <= self.beam_width:
            return np.arange(values.size)
        order = np.lexsort((sequences, -values))
        return np.sort(order[:self.beam_width])

    def _check_probabilities(self, probabilities, rows=None):
        p = np.asarray(probabilities, dtype=float)
        expected = (self.partition.size if rows is None else rows, self.evader_actions_rad_s.size)
        if p.shape != expected:
            raise ValueError(f"probabilities must have shape {expected} (situations of "
                             f"{self.partition!r}, virtual actions), got {p.shape}")
        return p

    def _best(self, values, sequences):
        n = self.pursuer_actions_rad_s.size
        return self._plan_of(*decision.choose(values, sequences, n, self.horizon))

    def _plan_of(self, digits, value):
        """The Plan of the chosen sequence (its digits) and its value."""
        first = digits[0]
        return decision.Plan(first, float(self.pursuer_actions_rad_s[first]), digits, value,
                             float(self.action_speeds_mps[first]))


class _Search:
    """One plan's frame (P's pose now), E's start and its paths per depth in that frame, the
    goal's centre there divided by the payoff's scale, P's speed now (m/s), the aggregate, E's
    first turn rate where known (rad/s), the speed E is predicted at (m/s) and E's first step
    at it in E's own frame, and E's preference table and weights (set by
    `LegalPlanner._weights`)."""

    def __init__(self, frame, evader_start, evader_paths, goal, speed_mps, aggregate,
                 evader_first_omega, evader_speed_mps, evader_local):
        self.frame, self.evader_start, self.evader_paths = frame, evader_start, evader_paths
        self.goal, self.speed_mps, self.aggregate = goal, speed_mps, aggregate
        self.evader_first_omega, self.evader_speed_mps = evader_first_omega, evader_speed_mps
        self.evader_local = evader_local
        self.table = self.weights = None


def _evader_steps(paths, speed_mps):
    """E's paths as the brake rule reads them (`braking.EvaderSteps`)."""
    return braking.EvaderSteps(paths.x, paths.y, paths.cos, paths.sin, speed_mps)
