"""The predictive pursuing policies: the paper's self-adaptive one and its contrasts.

Each cycle: sort the situation, predict, evaluate the payoffs, choose on the decision tree
(`decision.Planner`), and (self-adaptive ones) count E's observed virtual action in the
situation of the last cycle (`preference.PreferenceTable`). While the ball is shot, E is the ball
and nothing is learned.

- `SelfAdaptivePursuer`: the paper's policy (counts from c0, + c per observation).
- `EqualPreferencePursuer`: the paper's contrast, p held equal for every action and situation.
- `OraclePursuer`: knows the command E is about to execute (an upper bound): the first step
  of E's tree is that command, later steps equal preference; a known shot is planned as the ball.
- `MinimaxPursuer`: assumes E's worst virtual action sequence for P.
- `DirichletForgettingPursuer`: the self-adaptive policy whose counts decay by gamma per update
  toward c0, for evaders that change.
"""

import collections
import copy

import numpy as np

from pursuit_mj.game import scenario, situations
from pursuit_mj.pursuers import decision, legal as legal_mod, observer, payoff
from pursuit_mj.pursuers import steps as steps_mod
from pursuit_mj.pursuers.preference import PreferenceTable

_SITUATION_HISTORY = 16     # cycles of situations kept, for delayed measurements


class PredictivePursuer(observer.ObservingPursuer):
    """The shared machinery; the subclasses choose how E's actions are weighted.

    horizon: k steps (1 .. 4) of step_s seconds; search 'exhaustive', 'beam' or 'auto'
    (exhaustive up to k = 3, beam of beam_width per first action at k = 4; the legal form:
    exhaustive at k = 1, its beam of beam_width prefixes from k = 2); legal: the robot-level
    legal form (`legal.LegalPlanner`: speeds x turn rates, the contact feature weighted by
    contact_weight) instead of the paper's (the default), whose legal_prediction is "brake"
    (the brake rule, the default) or "hold" (each action held for the step), and whose
    evader_speed is "constant" (E's virtual actions at E's top speed, the paper's) or
    "estimated" (at the speed P's filter estimates; None: the legal form's default,
    legal.DEFAULT_EVADER_SPEED, and the paper's form's "constant"); weights (w1, w2)
    and scale_m k of the single payoff; preferences: a PreferenceTable to start from (else a
    new one with c0, c and forgetting);
    partition: any `situations` partition (the paper's 108 by default); evader_filter,
    ball_filter, identify: see `observer`; dtype: float32 (fast) or float64.
    """

    name = "predictive"
    learns = False

    def __init__(self, horizon=1, *, step_s=1.0, search="auto", beam_width=8,
                 weights=payoff.features.PAPER_WEIGHTS, scale_m=payoff.features.PAPER_SCALE_M,
                 partition=None, preferences=None, c0=1.0, c=1.0, forgetting=1.0,
                 evader_filter=observer.default_evader_filter,
                 ball_filter=observer.default_ball_filter, identify=observer.default_identify,
                 dtype=np.float32, legal=False, contact_weight=legal_mod.DEFAULT_CONTACT_WEIGHT,
                 legal_prediction="brake", evader_speed=None):
        super().__init__(evader_filter, ball_filter, identify)
        horizon = decision.check_horizon(horizon)
        self.legal = legal_mod.check_legal(legal)
        contact_weight = legal_mod.check_contact_weight(contact_weight, type(self).__name__)
        legal_prediction = legal_mod.check_prediction(legal_prediction)
        if evader_speed is None:        # each form's own
            evader_speed = legal_mod.DEFAULT_EVADER_SPEED if self.legal else "constant"
        self.evader_speed = legal_mod.check_evader_speed(evader_speed)
        if self.evader_speed != "constant" and not self.legal:
            raise ValueError(f"evader_speed={evader_speed!r} is an option of the legal form "
                             f"(legal=True); the paper's form predicts E at its constant speed")
        if search == "auto":
            search = "exhaustive" if horizon <= (1 if self.legal else 3) else "beam"
        self.partition = situations.check_partition(
            situations.PaperPartition() if partition is None else partition)
        if self.legal:
            self.planner = legal_mod.LegalPlanner(horizon, search=search, beam_width=beam_width,
                                                  step_s=step_s,
                                                  payoff=payoff.Payoff(weights, scale_m),
                                                  partition=self.partition,
                                                  contact_weight=contact_weight,
                                                  prediction=legal_prediction)
        else:
            self.planner = decision.Planner(horizon, search=search, beam_width=beam_width,
                                            step_s=step_s, payoff=payoff.Payoff(weights, scale_m),
                                            partition=self.partition, dtype=dtype)
        # P's measured speed (m/s) this cycle, which the legal form's prediction starts from,
        # and E's as P's filter estimates it (evader_speed "estimated").
        self.speed_now_mps = scenario.PURSUER_SPEED_MPS
        self.evader_speed_now_mps = scenario.EVADER_SPEED_MPS
        self._preferences = None
        self.preferences = (PreferenceTable(self.partition.size, scenario.NUM_ACTIONS, c0=c0,
                                            c=c, forgetting=forgetting)
                            if preferences is None else preferences)
        self._history = collections.deque(maxlen=_SITUATION_HISTORY)
        self._had_ball = False

    @property
    def _own(self):
        """What the legal planner needs beyond the poses: P's speed now, and E's estimated
        speed where E's virtual actions are predicted at it."""
        if not self.legal:
            return {}
        if self.evader_speed == "estimated":
            return {"pursuer_speed_mps": self.speed_now_mps,
                    "evader_speed_mps": self.evader_speed_now_mps}
        return {"pursuer_speed_mps": self.speed_now_mps}

    def _body(self, view):
        """What the legal form's plan after a shot needs: E's body, to keep clear of."""
        return {"evader_pose": view.evader[:3]} if self.legal else {}

    @property
    def horizon(self):
        return self.planner.horizon

    @property
    def preferences(self):
        """The PreferenceTable (situations x virtual actions); assign a loaded one to go on."""
        return self._preferences

    @preferences.setter
    def preferences(self, table):
        if not isinstance(table, PreferenceTable):
            raise TypeError(f"preferences must be a PreferenceTable, got {type(table).__name__}")
        expected = (self.partition.size, scenario.NUM_ACTIONS)
        if table.shape != expected:
            raise ValueError(f"preferences must have shape {expected} (situations of "
                             f"{self.partition!r}, virtual actions), got {table.shape}")
        self._preferences = table

    def __repr__(self):
        return f"{type(self).__name__}({self.planner!r}, {self.preferences!r})"

    def _start_game(self):
        self._history.clear()
        self._had_ball = False

    def _use_capture_zone(self, zone):
        self.planner.set_capture_zone(zone)

    def use_referee(self, referee):
        """As `ObservingPursuer.use_referee`; the legal form also asks the referee's fault
        margin."""
        super().use_referee(referee)
        if self.legal:
            self.planner.use_fault_margin(referee.fault_margin_mps)

    def reset(self):
        super().reset()
        self._start_game()

    def learn(self, situation, view):
        """Learns E's preference from the virtual action `view` says E took, in the situation of
        the cycle whose motion the measurement shows, and records this cycle's `situation`;
        returns the observed action's index (-1 where none was seen)."""
        observed = -1
        if view.observed_action is not None and self._had_ball:
            observed = view.observed_action
            back = 1 + view.delay_cycles     # the cycle whose motion this measurement shows
            if self.learns and len(self._history) >= back:
                self._preferences.update(self._history[-back], observed)
        self._history.append(situation)
        return observed

    def steps(self, timestep):
        """This cycle as steps (`pursuers.steps`), giving P's wheel angular velocities (2,)
        rad/s."""
        view, pose = yield from self.observe_steps(timestep)
        if self.legal:
            self.speed_now_mps = float(timestep.observation["pursuer_velocity"][0])
            self.evader_speed_now_mps = float(view.evader[3])
        situation, observed = -1, -1
        if view.has_ball:
            situation = situations.situation_of(self.partition, pose, view.evader)
            observed = self.learn(situation, view)
            plan = yield self.plan_call(pose, view, situation)
        else:
            self._history.clear()
            plan = yield steps_mod.PlanCall(self.planner, "plan_ball", (pose, view.ball),
                                            {**self._own, **self._body(view)})
        self._had_ball = view.has_ball
        self.last_decision = observer.Decision(plan.action, plan.omega_rad_s, situation,
                                               observed, plan.value)
        if self.legal:
            return self.wheels(plan.omega_rad_s, plan.speed_mps)
        return self.wheels(plan.omega_rad_s)

    def decide(self, pursuer_pose, view, situation=None):
        """The Plan against a dribbling E, P at pursuer_pose, from P's View of E (situation:
        the one now, if sorted already)."""
        return self.plan_call(pursuer_pose, view, situation).run()

    def plan_call(self, pursuer_pose, view, situation=None):
        """`decide`'s plan as a `steps.PlanCall`: what a policy changes to weigh E's actions
        its own way."""
        return steps_mod.PlanCall(self.planner, "plan", (pursuer_pose, view.evader[:3]),
                                  {"probabilities": self._preferences, "situation": situation,
                                   **self._own})


class SelfAdaptivePursuer(PredictivePursuer):
    """The paper's self-adaptive predictive pursuing policy (c0 and c of Eqs. 8-10)."""

    name = "self_adaptive"
    learns = True

    def __init__(self, horizon=1, *, c0=1.0, c=1.0, **kwargs):
        super().__init__(horizon, c0=c0, c=c, **kwargs)


class DirichletForgettingPursuer(PredictivePursuer):
    """Self-adaptive with counts that decay by gamma (0 < gamma <= 1) at each update of a
    situation, toward c0: about 1 / (1 - gamma) recent observations per situation count."""

    name = "dirichlet_forgetting"
    learns = True

    def __init__(self, horizon=1, *, gamma=0.98, c0=1.0, c=1.0, **kwargs):
        if isinstance(gamma, bool) or not isinstance(gamma, (int, float)) or not (
                0.0 < gamma <= 1.0):
            raise ValueError(f"gamma must be a number in (0, 1], got {gamma!r}")
        super().__init__(horizon, c0=c0, c=c, forgetting=gamma, **kwargs)


class EqualPreferencePursuer(PredictivePursuer):
    """The paper's contrast: the same predictor with p(u) equal for every action and situation
    (its table stays at c0)."""

    name = "equal_preference"

    def plan_call(self, pursuer_pose, view, situation=None):
        return steps_mod.PlanCall(self.planner, "plan", (pursuer_pose, view.evader[:3]),
                                  {"probabilities": None, **self._own})


class MinimaxPursuer(PredictivePursuer):
    """Assumes E plays the virtual action sequence worst for P."""

    name = "minimax"

    def plan_call(self, pursuer_pose, view, situation=None):
        return steps_mod.PlanCall(self.planner, "plan", (pursuer_pose, view.evader[:3]),
                                  {"probabilities": None, "aggregate": "minimax", **self._own})


class OraclePursuer(PredictivePursuer):
    """Knows the command E is about to execute: it asks a copy of the task's evader, on the
    true state, what it will command this cycle (the copy keeps the real one's random state
    untouched). An upper bound for the learners, not a fair player."""

    name = "oracle"

    def __init__(self, env, horizon=1, **kwargs):
        task = getattr(env, "task", None)
        if task is None or not hasattr(task, "evader") or not hasattr(task, "game_state"):
            raise TypeError(f"env must be an intercept environment (env.task.evader and "
                            f"env.task.game_state), got {env!r}")
        super().__init__(horizon, **kwargs)
        self.env = env
        self.last_command = None
        if hasattr(task, "referee"):
            self.use_referee(task.referee)

    def next_command(self):
        """The EvaderCommand E will execute this cycle."""
        task = self.env.task
        state = task.game_state(self.env.physics)
        return copy.deepcopy(task.evader)(state)

    def plan_call(self, pursuer_pose, view, situation=None):
        command = self.next_command()
        self.last_command = command
        if command.shoot:
            heading = float(view.evader[2])
            ball = np.r_[view.ball[:2],
                         scenario.SHOT_SPEED_MPS * np.array([np.cos(heading), np.sin(heading)])]
            return steps_mod.PlanCall(self.planner, "plan_ball", (pursuer_pose, ball),
                                      {**self._own, **self._body(view)})
        omega = float(np.clip(command.omega, -scenario.EVADER_MAX_OMEGA_RAD_S,
                              scenario.EVADER_MAX_OMEGA_RAD_S))
        return steps_mod.PlanCall(self.planner, "plan", (pursuer_pose, view.evader[:3]),
                                  {"probabilities": None, "evader_first_omega": omega,
                                   **self._own})
