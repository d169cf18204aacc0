"""The team intercept's planner (docs/scenario.md, "The team intercept"): two pursuers P0 and P1
against one dribbling E, planned as one player over their joint actions.

- **Actions**: each pursuer's 33 legal actions (`legal`: 3 speeds x 11 turn rates), so
  33 x 33 joint actions (w0, w1), numbered w0 * 33 + w1 (ties go to the first: P0's slower
  speed, then P1's).
- **The shared world model**: one view of E and one preference table; the situation is the
  paper's, taken with the pursuer nearest E (P0 on a tie).
- **The single payoff** of (w0, w1) against E's virtual action u is the paper's J with each
  distance taken by the nearer pursuer,
  J = w1 exp(-min(d1_0, d1_1) / k) + w2 exp(-min(d2_0, d2_1) / k),
  so one pursuer can take E's intercepting point while the other takes the shooting line.
- **Bodies**: each pursuer's pairs with E are the solo legal planner's own (`LegalPlanner`,
  its paths, its brake rule and its contact term, in that pursuer's frame). With the brake
  rule (the default) a pursuer's path ends where the rule stops it; a pair is worth 0 where
  either pursuer is at fault (a foul by either ends the game; taken first, as the step's
  order is not kept), else 1 where either captures, else J. With the held form each
  pursuer's contact term against E is subtracted from J. In both, teammate_weight times
  the teammates' largest overlap depth along their held paths (as commanded, not braked for
  E: the brake rule asks only about E, and teammates touching is physics, no event) is
  subtracted.
- **The expected payoff** weighs E's actions by the shared row of the situation (or equally),
  and the decision is the joint action of the highest one (k = 1, the paper's).

`best_responses` is the decentralized contrast: each pursuer's own 33 actions against its
teammate's predicted action, the same payoff; `DecentralizedPlanner` holds each one's last
decided action as that prediction. Everything is vectorized over the joint actions, E's
actions and the samples; the only Python loop runs over the two pursuers.
"""

import math
import typing

import numpy as np

from pursuit_mj import finite_number
from pursuit_mj.game import scenario, situations
from pursuit_mj.pursuers import braking, contact, decision
from pursuit_mj.pursuers import legal as legal_mod
from pursuit_mj.pursuers.sampled_paths import Frame, Prefixes

TEAM_SIZE = 2
# Not tuned (a team's games need the world to host two pursuers): the legal form's price of a
# metre of overlap with E, so that the planner steers teammates apart as firmly as it keeps
# them off E; at 4 per metre an overlap of 0.05 m costs more than any J gap between actions.
DEFAULT_TEAMMATE_WEIGHT = legal_mod.DEFAULT_CONTACT_WEIGHT
# The turn rate index of "straight on" in the paper's 11 (j = -5 ... 5): a teammate's
# predicted action when it has decided none yet.
_STRAIGHT = len(scenario.PURSUER_ACTIONS_RAD_S) // 2


class TeamPlan(typing.NamedTuple):
    """The chosen joint action: each pursuer's action (index into the 33 legal actions), its
    speed (m/s) and turn rate (rad/s), (P0, P1); and the plan's value (the expected payoff)."""

    actions: tuple
    speeds_mps: tuple
    omegas_rad_s: tuple
    value: float


class _Terms(typing.NamedTuple):
    """One pursuer's part of each pair of its 33 actions and E's virtual actions, (33, N):
    exp(-d1 / k) and exp(-d2 / k) where its path ends, whether it captures, whether it is at
    fault, and its contact term against E (subtracted)."""

    near: np.ndarray
    line: np.ndarray
    capture: np.ndarray
    fault: np.ndarray
    penalty: np.ndarray

    def at(self, action):
        """These terms of one action only, (1, N)."""
        return _Terms(*(a[action:action + 1] for a in self))


def check_teammate_weight(weight, owner):
    """Returns teammate_weight as a float if it is a finite number >= 0, else raises
    ValueError naming it and `owner`."""
    return finite_number.check(owner, "teammate_weight", weight, ">= 0",
                               "the weight of the teammates' overlap, per metre")


def _poses(name, poses, rows):
    """poses as a (rows, 3) float array of finite (x m, y m, theta rad), else ValueError."""
    array = np.asarray(poses, dtype=float)
    if array.shape != (rows, 3) or not np.isfinite(array).all():
        raise ValueError(f"{name} must be {rows} finite poses (x m, y m, theta rad), shape "
                         f"({rows}, 3), got {poses!r}")
    return array


def _speeds(name, speeds):
    """speeds as a (2,) float array of finite numbers (m/s), else ValueError naming it."""
    array = np.asarray(speeds, dtype=float)
    if array.shape != (TEAM_SIZE,) or not np.isfinite(array).all():
        raise ValueError(f"{name} must be {TEAM_SIZE} finite speeds (m/s), one per pursuer, "
                         f"got {speeds!r}")
    return array


class TeamPlanner:
    """The team intercept's k = 1 planner over the 33 x 33 joint actions (module docstring).

    teammate_weight: per metre of the teammates' overlap (>= 0); planner_kwargs: the solo
    `legal.LegalPlanner`'s (prediction "brake" or "hold", contact_weight, partition, payoff,
    capture_zone, ...), whose pieces each pursuer's pairs with E are worked out with, or solo:
    that planner, made already; its horizon is 1 (the team's deeper search is not built).
    Raises ValueError naming a bad argument.
    """

    def __init__(self, teammate_weight=DEFAULT_TEAMMATE_WEIGHT, *, solo=None, **planner_kwargs):
        horizon = planner_kwargs.pop("horizon", 1) if solo is None else solo.horizon
        if horizon != 1 or isinstance(horizon, bool):
            raise ValueError(f"horizon must be 1 (the team planner plans one step, the "
                             f"paper's k), got {horizon!r}")
        if solo is not None and (planner_kwargs or not isinstance(solo, legal_mod.LegalPlanner)):
            raise ValueError(f"solo must be a LegalPlanner, given without the settings it "
                             f"already holds, got {solo!r} and {sorted(planner_kwargs)}")
        self.teammate_weight = check_teammate_weight(teammate_weight, type(self).__name__)
        self.solo = legal_mod.LegalPlanner(1, **planner_kwargs) if solo is None else solo
        self.pursuer_footprint = self.solo.pursuer_footprint
        # The teammates' centres this close (m) at the step's start can touch within it.
        self._teammate_reach_m = (2.0 * self.pursuer_footprint.circumradius_m
                                  + 2.0 * self.solo.speeds_mps.max() * self.solo.step_s)

    @property
    def partition(self):
        return self.solo.partition

    @property
    def horizon(self):
        return self.solo.horizon

    def set_capture_zone(self, zone):
        """Plans on `zone` (a `CaptureZone`) from now on, as `LegalPlanner.set_capture_zone`."""
        self.solo.set_capture_zone(zone)

    def use_fault_margin(self, fault_margin_mps):
        """Asks the referee's fault margin (m/s) from now on."""
        self.solo.use_fault_margin(fault_margin_mps)

    @property
    def action_count(self):
        """Each pursuer's actions (33)."""
        return self.solo.pursuer_actions_rad_s.size

    def __repr__(self):
        return f"TeamPlanner(teammate_weight={self.teammate_weight}, {self.solo!r})"

    # Public ----------------------------------------------------------------------------------

    def joint_values(self, pursuer_poses, evader_pose, probabilities=None,
                     pursuer_speeds_mps=(scenario.PURSUER_SPEED_MPS,) * TEAM_SIZE,
                     evader_speed_mps=None, situation=None):
        """(33, 33): the expected payoff of every joint action (w0, w1), P0's along the first
        axis. pursuer_poses (2, 3) and evader_pose (3,): (x m, y m, theta rad); probabilities:
        E's preference as `LegalPlanner.plan` takes it (None: equal); pursuer_speeds_mps:
        each pursuer's speed now; evader_speed_mps: the speed E's actions are predicted at
        (None: E's top speed); situation: the situation now, if sorted already."""
        terms, overlap, weights = self._parts(pursuer_poses, evader_pose, probabilities,
                                              pursuer_speeds_mps, evader_speed_mps, situation)
        return self._expected(self._single(terms[0], terms[1], overlap), weights)

    def plan(self, pursuer_poses, evader_pose, probabilities=None,
             pursuer_speeds_mps=(scenario.PURSUER_SPEED_MPS,) * TEAM_SIZE,
             evader_speed_mps=None, situation=None):
        """The TeamPlan of the highest expected payoff; arguments as `joint_values`'."""
        values = self.joint_values(pursuer_poses, evader_pose, probabilities,
                                   pursuer_speeds_mps, evader_speed_mps, situation)
        n = self.action_count
        (code,), value = decision.choose(values.ravel(), np.arange(n * n), n * n, 1)
        return self._team_plan(divmod(code, n), value)

    def best_responses(self, pursuer_poses, evader_pose, teammate_actions, probabilities=None,
                       pursuer_speeds_mps=(scenario.PURSUER_SPEED_MPS,) * TEAM_SIZE,
                       evader_speed_mps=None, situation=None):
        """The decentralized team's TeamPlan: each pursuer's best of its own 33 actions
        against its teammate's predicted action, teammate_actions[i] being pursuer i's (as
        its teammate predicts it; indices into the 33), the same payoff as the joint
        plan's; value: P0's expected payoff plus P1's, each against its prediction. Other
        arguments as `joint_values`'."""
        predicted = self._check_actions(teammate_actions)
        terms, overlap, weights = self._parts(pursuer_poses, evader_pose, probabilities,
                                              pursuer_speeds_mps, evader_speed_mps, situation)
        first = self._expected(self._single(terms[0], terms[1].at(predicted[1]),
                                            overlap[:, predicted[1]:predicted[1] + 1]),
                               weights)[:, 0]
        second = self._expected(self._single(terms[0].at(predicted[0]), terms[1],
                                             overlap[predicted[0]:predicted[0] + 1]),
                                weights)[0]
        n = self.action_count
        (a0,), v0 = decision.choose(first, np.arange(n), n, 1)
        (a1,), v1 = decision.choose(second, np.arange(n), n, 1)
        return self._team_plan((a0, a1), v0 + v1)

    def single_payoffs(self, pursuer_poses, evader_pose,
                       pursuer_speeds_mps=(scenario.PURSUER_SPEED_MPS,) * TEAM_SIZE,
                       evader_speed_mps=None):
        """(33, 33, N): the single payoff of every joint action against each of E's virtual
        actions; arguments as `joint_values`'."""
        terms, overlap, _ = self._parts(pursuer_poses, evader_pose, None, pursuer_speeds_mps,
                                        evader_speed_mps, None)
        return self._single(terms[0], terms[1], overlap)

    def teammate_overlap(self, pursuer_poses,
                         pursuer_speeds_mps=(scenario.PURSUER_SPEED_MPS,) * TEAM_SIZE):
        """(33, 33): the teammates' largest footprint overlap depth (m) along their held
        paths of one step, per joint action."""
        poses = _poses("pursuer_poses", pursuer_poses, TEAM_SIZE)
        speeds = _speeds("pursuer_speeds_mps", pursuer_speeds_mps)
        return self._overlap(poses, speeds, [self.solo._step_samples(float(v)) for v in speeds])

    def team_payoff(self, first_xy, second_xy, evader_pose):
        """(A0, A1): the team's J (no bodies) with P0 at each of first_xy (A0, 2) and P1 at
        each of second_xy (A1, 2), m, against a dribbling E at evader_pose (x m, y m,
        theta rad): each distance the nearer pursuer's (the joint plan's own combination)."""
        targets = self.solo._targets(Frame((0.0, 0.0, 0.0)).pose(_evader_pose(evader_pose)))
        inv = 1.0 / self.solo.payoff.scale_m
        terms = []
        for name, xy in (("first_xy", first_xy), ("second_xy", second_xy)):   # P0, P1
            points = np.asarray(xy, dtype=float)
            if points.ndim != 2 or points.shape[1] != 2 or not np.isfinite(points).all():
                raise ValueError(f"{name} must be finite points (x m, y m), shape (A, 2), "
                                 f"got {xy!r}")
            near, line = self.solo.payoff.terms_at_points_scaled(
                points[:, 0:1] * inv, points[:, 1:2] * inv, targets.intercept_xy * inv,
                targets.ball_xy * inv, self.solo._goal_xy * inv)
            none = np.zeros(near.shape, dtype=bool)
            terms.append(_Terms(near, line, none, none, np.zeros(near.shape)))
        overlap = np.zeros((len(terms[0].near), len(terms[1].near)))
        return self._single(terms[0], terms[1], overlap)[:, :, 0]

    # Internals -------------------------------------------------------------------------------

    def _check_actions(self, actions):
        n = self.action_count
        values = np.asarray(actions)
        if (values.shape != (TEAM_SIZE,) or values.dtype.kind not in "iu"
                or not ((values >= 0) & (values < n)).all()):
            raise ValueError(f"teammate_actions must be {TEAM_SIZE} action indices in 0 ... "
                             f"{n - 1} (each pursuer's predicted action), got {actions!r}")
        return tuple(int(a) for a in values)

    def _team_plan(self, actions, value):
        speeds, omegas = self.solo.action_speeds_mps, self.solo.pursuer_actions_rad_s
        a0, a1 = (int(a) for a in actions)
        return TeamPlan((a0, a1), (float(speeds[a0]), float(speeds[a1])),
                        (float(omegas[a0]), float(omegas[a1])), float(value))

    def _parts(self, pursuer_poses, evader_pose, probabilities, pursuer_speeds_mps,
               evader_speed_mps, situation):
        """(each pursuer's _Terms, the teammates' overlap (33, 33), E's weights (1, N) or
        None for equal)."""
        poses = _poses("pursuer_poses", pursuer_poses, TEAM_SIZE)
        evader = _evader_pose(evader_pose)
        speeds = _speeds("pursuer_speeds_mps", pursuer_speeds_mps)
        solo = self.solo
        evader_speed = solo._evader_speed(evader_speed_mps)
        evader_local = solo._evader_local(evader_speed)
        steps = [solo._step_samples(float(v)) for v in speeds]
        terms = [self._terms(pose, float(v), step, evader, evader_speed, evader_local)
                 for pose, v, step in zip(poses, speeds, steps)]     # the two pursuers
        nearest = nearest_pursuer(poses, evader)
        _, weights = solo._weights(poses[nearest], evader, probabilities, None, "expected",
                                   situation)
        return terms, self._overlap(poses, speeds, steps), weights

    def _terms(self, pose, speed_mps, p_paths, evader_pose, evader_speed_mps, evader_local):
        """One pursuer's _Terms, worked out in its own frame as the solo legal planner does
        (p_paths: its step's samples there)."""
        solo = self.solo
        frame = Frame(pose)
        start = frame.pose(evader_pose)
        e_paths = solo._evader_paths(start, None, evader_speed_mps, evader_local)[0]
        targets = solo._first_targets(start, evader_local)
        inv = 1.0 / solo.payoff.scale_m
        goal = frame.points(solo._goal_xy[None, :])[0] * inv
        shape = (p_paths.count, e_paths.count)
        capture = fault = np.zeros(shape, dtype=bool)
        penalty = np.zeros(shape)
        reachable = solo._reachable(start, speed_mps)
        end_x, end_y = p_paths.x[:, -1:], p_paths.y[:, -1:]
        if reachable.start < solo.samples:            # else too far apart to meet in the step
            if solo.prediction == "brake":
                outcomes = braking.outcomes(
                    solo.brake_rule, solo.bodies,
                    solo._pursuer_steps(p_paths, Prefixes.start(speed_mps), 0),
                    legal_mod._evader_steps(e_paths, evader_speed_mps))
                end_x, end_y = outcomes.end_x, outcomes.end_y
                capture = outcomes.kind == braking.CAPTURE
                fault = outcomes.kind == braking.PURSUER_FAULT
            elif solo.contact_weight:
                peak, _ = solo._contact(p_paths.samples(reachable), e_paths.samples(reachable),
                                        None)
                penalty = solo.contact_weight * peak
        near, line = solo.payoff.terms_at_points_scaled(end_x * inv, end_y * inv,
                                                        targets.intercept_xy * inv,
                                                        targets.ball_xy * inv, goal)
        return _Terms(np.broadcast_to(near, shape), np.broadcast_to(line, shape), capture,
                      fault, penalty)

    def _overlap(self, poses, speeds, steps):
        """(33, 33): the teammates' largest overlap depth (m) over the step's samples, P0's
        actions along the first axis; steps: each one's samples in its own frame."""
        n = self.action_count
        dx0, dy0 = poses[1, :2] - poses[0, :2]
        if math.hypot(dx0, dy0) > self._teammate_reach_m:    # too far apart to touch
            return np.zeros((n, n))
        # P1's paths in P0's frame, where P0's samples are.
        first = steps[0]
        second = steps[1].started_at(Frame(poses[0]).pose(poses[1]))
        depth = contact.overlap_depth(second.x[None, :, :] - first.x[:, None, :],
                                      second.y[None, :, :] - first.y[:, None, :],
                                      first.theta[:, None, :], second.theta[None, :, :],
                                      self.pursuer_footprint, self.pursuer_footprint)
        return depth.max(axis=2)

    def _single(self, first, second, overlap):
        """(A0, A1, N) single payoffs of P0's terms `first` (A0, N) and P1's `second` (A1, N)
        with the teammates' overlap (A0, A1)."""
        w1, w2 = self.solo.payoff.weights
        j = (w1 * np.maximum(first.near[:, None], second.near[None])
             + w2 * np.maximum(first.line[:, None], second.line[None]))
        capture = first.capture[:, None] | second.capture[None]
        if capture.any():
            j = np.where(capture, 1.0, j)
        fault = first.fault[:, None] | second.fault[None]
        if fault.any():
            j = np.where(fault, 0.0, j)
        if first.penalty.any() or second.penalty.any():
            j = j - (first.penalty[:, None] + second.penalty[None])
        if self.teammate_weight and overlap.any():
            j = j - self.teammate_weight * overlap[:, :, None]
        return j

    @staticmethod
    def _expected(single, weights):
        """(A0, A1): the single payoffs' expectation over E's actions (weights (1, N); None:
        equal)."""
        return single.mean(axis=2) if weights is None else single @ weights[0]


class DecentralizedPlanner:
    """The decentralized team: each pursuer best responds (`TeamPlanner.best_responses`) to
    its teammate's predicted action, the one that teammate decided last held; before a
    teammate has decided, it is predicted to drive straight on at the legal speed nearest its
    speed now. team: the TeamPlanner (None: a new one with the defaults)."""

    def __init__(self, team=None):
        if team is not None and not isinstance(team, TeamPlanner):
            raise ValueError(f"team must be a TeamPlanner or None, got {team!r}")
        self.team = TeamPlanner() if team is None else team
        self.last_actions = None

    def reset(self):
        """A game's start: nobody has decided yet."""
        self.last_actions = None

    def predicted_actions(self, pursuer_speeds_mps):
        """Each pursuer's action as its teammate predicts it (indices into the 33)."""
        if self.last_actions is not None:
            return self.last_actions
        speeds = _speeds("pursuer_speeds_mps", pursuer_speeds_mps)
        levels = self.team.solo.speeds_mps
        turns = self.team.solo.turn_rates_rad_s.size
        nearest = np.argmin(np.abs(speeds[:, None] - levels[None, :]), axis=1)
        return tuple(int(i) * turns + _STRAIGHT for i in nearest)

    def plan(self, pursuer_poses, evader_pose, probabilities=None,
             pursuer_speeds_mps=(scenario.PURSUER_SPEED_MPS,) * TEAM_SIZE,
             evader_speed_mps=None, situation=None):
        """The TeamPlan of the two best responses (arguments as `TeamPlanner.plan`'s); its
        actions are the predictions of the next plan."""
        plan = self.team.best_responses(pursuer_poses, evader_pose,
                                        self.predicted_actions(pursuer_speeds_mps),
                                        probabilities, pursuer_speeds_mps, evader_speed_mps,
                                        situation)
        self.last_actions = plan.actions
        return plan


def nearest_pursuer(pursuer_poses, evader_pose):
    """The index of the pursuer whose centre is nearest E's (0 on a tie); pursuer_poses (2, 3)
    and evader_pose (3,) are (x m, y m, theta rad)."""
    poses = _poses("pursuer_poses", pursuer_poses, TEAM_SIZE)
    evader = _evader_pose(evader_pose)
    return int(np.argmin(np.hypot(poses[:, 0] - evader[0], poses[:, 1] - evader[1])))


def situation_of(partition, pursuer_poses, evader_pose):
    """The team's situation now: the paper's, taken with the pursuer nearest E."""
    poses = _poses("pursuer_poses", pursuer_poses, TEAM_SIZE)
    return situations.situation_of(partition, poses[nearest_pursuer(poses, evader_pose)],
                                   _evader_pose(evader_pose))


def _evader_pose(evader_pose):
    """E's pose as a (3,) float array (a longer estimate's first three), else ValueError."""
    array = np.asarray(evader_pose, dtype=float).ravel()
    if array.size < 3 or not np.isfinite(array[:3]).all():
        raise ValueError(f"evader_pose must be a finite pose (x m, y m, theta rad), got "
                         f"{evader_pose!r}")
    return array[:3]
