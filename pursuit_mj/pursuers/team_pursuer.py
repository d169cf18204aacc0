"""The team intercept's policies (docs/scenario.md, "The team intercept"): two legal pursuers
that share one view of E and the ball and one preference table, and plan together.

    team = pursuers.make_team("self_adaptive", legal=True)
    team.reset()                 # a game's start: the filters restart, what was learned is kept
    wheels = team(timestep)      # (2, 2): (P0, P1) x (left, right) wheel speeds, rad/s

The timestep's observation holds each pursuer's own state and the shared view, as the
one-against-one task's (`pursuit_mj.game.intercept.OBSERVATION_SIZES`) with the pursuer's
entries per pursuer: OBSERVATION_KEYS below (pursuer_i_pose (3,): x m, y m, theta rad;
pursuer_i_velocity (2,): speed m/s, yaw rate rad/s; the rest as the task's).

Each cycle, as the lone predictive pursuer (`predictive`): the shared filters run, E's
observed virtual action is counted in the team's situation of the cycle it shows (the
self-adaptive team), and while E dribbles the team plans (`team.TeamPlanner`: the joint plan;
`team.DecentralizedPlanner`: best responses). After a shot each pursuer plays the legal
form's own plan against the ball (nothing is learned then), as it would alone.
"""

import math
import typing

import numpy as np

from pursuit_mj.pursuers import observer, predictive, team

OBSERVATION_KEYS = ("pursuer_0_pose", "pursuer_0_velocity", "pursuer_1_pose",
                    "pursuer_1_velocity", "evader_pose", "evader_pose_fresh",
                    "evader_pose_delay", "ball_position", "ball_position_fresh",
                    "ball_position_delay", "evader_has_ball")


class TeamDecision(typing.NamedTuple):
    """What the team did this cycle: each pursuer's action (index into the 33 legal actions),
    the team's situation (-1 after a shot), the observed virtual action (-1 where none) and
    the plan's value (NaN after a shot: two plans, one per pursuer)."""

    actions: tuple
    situation: int
    observed_action: int
    value: float


class SelfAdaptiveTeam(predictive.PredictivePursuer):
    """The self-adaptive team: the paper's preference learning (c0, c), one table for both
    pursuers, and the joint plan over 33 x 33 actions.

    teammate_weight: the team planner's (`team.DEFAULT_TEAMMATE_WEIGHT`); the other keywords
    are the legal predictive pursuer's (contact_weight, legal_prediction, evader_speed,
    weights, scale_m, partition, preferences, c0, c, forgetting, the filters); the horizon is
    1. Raises ValueError naming a bad argument.
    """

    name = "team_self_adaptive"
    learns = True

    def __init__(self, *, teammate_weight=team.DEFAULT_TEAMMATE_WEIGHT, **kwargs):
        for key in ("horizon", "legal", "search", "beam_width", "dtype"):
            if key in kwargs:
                raise ValueError(f"{type(self).__name__}: {key} is not a team setting (the "
                                 f"team plays the legal form at k = 1)")
        super().__init__(1, legal=True, **kwargs)
        self.planner = team.TeamPlanner(teammate_weight, solo=self.planner)
        self.speeds_now_mps = (0.0,) * team.TEAM_SIZE

    def steps(self, timestep):
        """This cycle as steps (`pursuers.steps`), giving the (2, 2) wheel angular velocities
        (rad/s): P0's (left, right), then P1's."""
        observation = timestep.observation
        observer.check_observation(observation, OBSERVATION_KEYS, who=f"the {self.name} team")
        first = bool(timestep.first())
        if first:
            self._start_game()
        # The Observer reads E's and the ball's entries only; its key check also asks for a
        # pursuer_pose, which here is P0's.
        view = yield from self.observer.steps(
            {**observation, "pursuer_pose": observation["pursuer_0_pose"]}, first)
        poses = np.stack([np.asarray(observation[f"pursuer_{i}_pose"], dtype=float)[:3]
                          for i in range(team.TEAM_SIZE)])
        self.speeds_now_mps = tuple(float(observation[f"pursuer_{i}_velocity"][0])
                                    for i in range(team.TEAM_SIZE))
        self.evader_speed_now_mps = float(view.evader[3])
        situation, observed = -1, -1
        if view.has_ball:
            situation = team.situation_of(self.partition, poses, view.evader)
            observed = self.learn(situation, view)
            plan = self.decide(poses, view, situation)
            actions, speeds, omegas, value = plan
        else:
            self._history.clear()
            plans = [self.planner.solo.plan_ball(pose, view.ball, pursuer_speed_mps=speed,
                                                 evader_pose=view.evader[:3],
                                                 evader_speed_mps=self._evader_speed())
                     for pose, speed in zip(poses, self.speeds_now_mps)]    # the two pursuers
            actions = tuple(p.action for p in plans)
            speeds, omegas = [p.speed_mps for p in plans], [p.omega_rad_s for p in plans]
            value = math.nan
        self._had_ball = view.has_ball
        self.last_decision = TeamDecision(tuple(actions), situation, observed, float(value))
        return np.stack([self.wheels(w, v) for w, v in zip(omegas, speeds)])

    def _evader_speed(self):
        """The speed E's virtual actions are predicted at (m/s; None: E's top speed)."""
        return self.evader_speed_now_mps if self.evader_speed == "estimated" else None

    def decide(self, pursuer_poses, view, situation=None):
        """The TeamPlan against a dribbling E, the pursuers at pursuer_poses (2, 3), from the
        team's View of E (situation: the team's now, if sorted already)."""
        return self.planner.plan(pursuer_poses, view.evader[:3], self._preferences,
                                 self.speeds_now_mps, self._evader_speed(), situation)


class EqualPreferenceTeam(SelfAdaptiveTeam):
    """The contrast: the same team with p(u) equal for every action and situation."""

    name = "team_equal_preference"
    learns = False

    def decide(self, pursuer_poses, view, situation=None):
        return self.planner.plan(pursuer_poses, view.evader[:3], None, self.speeds_now_mps,
                                 self._evader_speed())


class DecentralizedTeam(SelfAdaptiveTeam):
    """The decentralized contrast: the self-adaptive team's shared view and learning, each
    pursuer best responding to its teammate's last decided action
    (`team.DecentralizedPlanner`)."""

    name = "team_decentralized"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.responses = team.DecentralizedPlanner(self.planner)

    def _start_game(self):
        super()._start_game()
        self.responses.reset()

    def decide(self, pursuer_poses, view, situation=None):
        return self.responses.plan(pursuer_poses, view.evader[:3], self._preferences,
                                   self.speeds_now_mps, self._evader_speed(), situation)
