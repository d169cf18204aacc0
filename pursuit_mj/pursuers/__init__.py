"""Pursuers: the paper's self-adaptive predictive policy, its contrasts and classic steering laws,
behind one interface.

    p = pursuers.make("self_adaptive", horizon=1)
    p = pursuers.make("self_adaptive", legal=True)   # the robot-level legal form (`legal`)
    p.reset()                  # a game's start: filters restart, what was learned is kept
    action = p(timestep)       # (2,) P's wheel angular velocities (left, right), rad/s
    team = pursuers.make_team("self_adaptive", legal=True)   # two pursuers: (2, 2) wheels

One file per step of the method: `prediction`, `payoff`, `preference` (Eqs. 8-10), `decision`
(the tree), `observer` (filters and the observed action); the legal form's planner is `legal`
(speeds x turn rates) with its contact feature in `contact`; the policies live in `predictive`
and `classic`. The situations P sorts states into are a description of the game, shared with the
evaders, and live in `pursuit_mj.game.situations` (also reachable here as `pursuers.situations`).
This module imports only the light ones; a policy's module is imported when it is made.
"""

from pursuit_mj.game import situations
from pursuit_mj.game.situations import (FunctionPartition, NoPartition, PaperPartition,
                                        RelativePartition)
from pursuit_mj.pursuers.preference import PreferenceFileError, PreferenceTable

_CLASSES = {
    "self_adaptive": ("predictive", "SelfAdaptivePursuer"),
    "equal_preference": ("predictive", "EqualPreferencePursuer"),
    "oracle": ("predictive", "OraclePursuer"),
    "minimax": ("predictive", "MinimaxPursuer"),
    "dirichlet_forgetting": ("predictive", "DirichletForgettingPursuer"),
    "pure_pursuit": ("classic", "PurePursuit"),
    "proportional_navigation": ("classic", "ProportionalNavigation"),
}
NAMES = tuple(_CLASSES)
# The policies built on the predictor, which take horizon=k (1 .. 4).
PREDICTIVE = tuple(name for name, (module, _) in _CLASSES.items() if module == "predictive")

# The team intercept's policies: two legal pursuers planning together (`team_pursuer`), and
# the classic contrast of two pure-pursuit laws, one on E, one on the shooting line (`classic`).
_TEAMS = {
    "self_adaptive": ("team_pursuer", "SelfAdaptiveTeam"),
    "equal_preference": ("team_pursuer", "EqualPreferenceTeam"),
    "decentralized": ("team_pursuer", "DecentralizedTeam"),
    "classic": ("classic", "ClassicTeam"),
}
TEAM_NAMES = tuple(_TEAMS)

__all__ = ["make", "make_team", "NAMES", "TEAM_NAMES", "PREDICTIVE", "PreferenceTable",
           "PreferenceFileError", "PaperPartition", "RelativePartition", "NoPartition", "FunctionPartition",
           "pursuer_class", "situations"]


def pursuer_class(name):
    """The class of the pursuer called `name` (one of NAMES)."""
    import importlib
    try:
        module, cls = _CLASSES[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown pursuer {name!r}; valid names: {', '.join(NAMES)}") from None
    return getattr(importlib.import_module(f"pursuit_mj.pursuers.{module}"), cls)


def make(name, **kwargs):
    """A new pursuer called `name` (one of NAMES) built with kwargs ("oracle" needs env=)."""
    return pursuer_class(name)(**kwargs)


def make_team(name, legal=True, **kwargs):
    """A new team of two pursuers called `name` (one of TEAM_NAMES) built with kwargs; legal
    must be True (the team plays the legal form only)."""
    import importlib
    if not isinstance(name, str) or name not in _TEAMS:
        raise ValueError(f"unknown team {name!r}; valid names: {', '.join(TEAM_NAMES)}")
    if legal is not True:
        raise ValueError(f"legal must be True (the team plays the robot-level legal form "
                         f"only), got {legal!r}")
    module, cls = _TEAMS[name]
    return getattr(importlib.import_module(f"pursuit_mj.pursuers.{module}"), cls)(**kwargs)
