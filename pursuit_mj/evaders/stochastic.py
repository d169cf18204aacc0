"""An evader with a known preference: each cycle it sorts the true state into a situation (with
the same partition P uses, `pursuers.situations`) and draws its turn rate from that situation's
distribution over the virtual actions. What P should learn is then known exactly: the test of
the self-adaptive policy's learning, and a tool for users.

The partition sorts one P against E, so with a team the situation is P0's (`state.pursuer`)
alone: what a team's situations are is not settled yet. Its shot (E's rule 1) is the rule-based
evader's, clear of every pursuer.
"""

import inspect

import numpy as np

from pursuit_mj.evaders.rule_based import RuleBasedEvader
from pursuit_mj.game import scenario, situations
from pursuit_mj.game.game_state import EvaderCommand

# E's shooting thresholds default to the rule-based evader's (docs/scenario.md, E's rule 1).
_RULE = inspect.signature(RuleBasedEvader).parameters


class StochasticPreferenceEvader:
    """E drawing omega from preferences[m] each cycle, m the situation of the true state.

    preferences: (partition.size, actions) probabilities, rows summing to 1, or one (actions,)
    row for every situation; partition: a `situations` partition (the paper's 108 by default);
    virtual_actions_rad_s: the turn rates drawn (E's 11 virtual actions by default);
    speed_mps: E's constant speed; shoot_range_m: E shoots by E's rule 1 of docs/scenario.md (the
    rule-based evader's, with this range and shoot_clearance_m) when it has a clear shot, or
    never when None.
    """

    def __init__(self, preferences, partition=None,
                 virtual_actions_rad_s=scenario.EVADER_VIRTUAL_ACTIONS_RAD_S,
                 speed_mps=scenario.EVADER_SPEED_MPS,
                 shoot_range_m=_RULE["shoot_range_m"].default,
                 shoot_clearance_m=_RULE["shoot_clearance_m"].default):
        self.partition = situations.check_partition(
            situations.PaperPartition() if partition is None else partition)
        self.virtual_actions_rad_s = np.asarray(virtual_actions_rad_s, dtype=float)
        actions = self.virtual_actions_rad_s.size
        p = np.array(preferences, dtype=float)
        if p.ndim == 1:
            p = np.tile(p, (self.partition.size, 1))
        if p.shape != (self.partition.size, actions):
            raise ValueError(f"preferences must have shape ({self.partition.size}, {actions}) "
                             f"(situations, virtual actions) or ({actions},), got {p.shape}")
        if not np.all(np.isfinite(p)) or np.any(p < 0.0) or not np.allclose(p.sum(axis=1), 1.0):
            raise ValueError("preferences must be finite, >= 0, each row summing to 1")
        self.preferences = p / p.sum(axis=1, keepdims=True)
        self._cumulative = np.cumsum(self.preferences, axis=1)
        self._cumulative[:, -1] = 1.0           # so a draw below 1 always lands in a row
        self.speed_mps = float(speed_mps)
        self._shooter = (None if shoot_range_m is None
                         else RuleBasedEvader(shoot_range_m=shoot_range_m,
                                              shoot_clearance_m=shoot_clearance_m))
        self._random = np.random.RandomState(0)
        self.last_situation = None
        self.last_action = None

    def reset(self, random_state):
        """Takes the game's numpy RandomState, from which every draw comes."""
        self._random = random_state
        self.last_situation = None
        self.last_action = None

    def __call__(self, state):
        if (self._shooter is not None and state.evader_has_ball
                and self._shooter.clear_shot(state)):
            self.last_situation, self.last_action = None, None
            return EvaderCommand(self.speed_mps, 0.0, shoot=True)
        p, e = state.pursuer, state.evader
        m = situations.situation_of(self.partition, (p.x, p.y, p.theta), (e.x, e.y, e.theta))
        action = int(np.searchsorted(self._cumulative[m], self._random.random_sample(),
                                     side="right"))
        self.last_situation, self.last_action = m, action
        return EvaderCommand(self.speed_mps, float(self.virtual_actions_rad_s[action]))
