"""Evaders: the paper's rule-based one and others to learn against, selectable by name.

Any object with `reset(random_state)` and `__call__(state: GameState) -> EvaderCommand` can play E;
`make(name, **kwargs)` builds the named ones and `resolve` turns the suite's `evader` task argument
into an object. The evaders sit above the game: the task takes the object, the suite the name.
This module imports only the rule-based evader; another's module is imported when it is made.
"""

import importlib

from pursuit_mj.evaders.rule_based import RuleBasedEvader

_CLASSES = {
    "rule_based": ("rule_based", "RuleBasedEvader"),
    "stochastic_preference": ("stochastic", "StochasticPreferenceEvader"),
    "stochastic": ("stochastic", "StochasticPreferenceEvader"),   # stochastic_preference, short
    "potential_field": ("potential_field", "PotentialFieldEvader"),
    # The zoo: scripted habits a learner could exploit (each module's docstring says which).
    "feint": ("feint", "FeintEvader"),
    "line_runner": ("line_runner", "LineRunnerEvader"),
    "switcher": ("switcher", "SwitcherEvader"),
    # The rule-based evader that looks before it drives and yields rather than foul P.
    "foul_aware": ("foul_aware", "FoulAwareEvader"),
    # The same rules checked against P braking or standing too: it goes round P, not into it.
    "body_aware": ("body_aware", "BodyAwareEvader"),
    # An MLP residual on the rule-based evader, trained by CMA-ES (learned.py; learned.npz).
    "learned": ("learned", "LearnedEvader"),
}
NAMES = tuple(_CLASSES)
# The evaders a chain of games (Table 1, a league) builds by name alone: the stochastic preference
# evader needs its `preferences` table.
PLAYABLE_BY_NAME = tuple(name for name, (module, _) in _CLASSES.items() if module != "stochastic")

__all__ = ["make", "resolve", "evader_class", "NAMES", "PLAYABLE_BY_NAME", "RuleBasedEvader"]


def evader_class(name):
    """The class of the evader called `name` (one of NAMES)."""
    try:
        module, cls = _CLASSES[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown evader {name!r}; valid names: {', '.join(NAMES)}") from None
    return getattr(importlib.import_module(f"pursuit_mj.evaders.{module}"), cls)


def make(name, **kwargs):
    """A new evader called `name` (one of NAMES), built with `kwargs`."""
    return evader_class(name)(**kwargs)


def resolve(evader):
    """An evader object from the suite's `evader` task argument: None (the rule-based evader), a
    name from NAMES, or any object with `reset` and `__call__` (given back as it is)."""
    if evader is None:
        return RuleBasedEvader()
    if isinstance(evader, str):
        return make(evader)
    if not (callable(evader) and callable(getattr(evader, "reset", None))):
        raise TypeError(f"evader must be None, one of {NAMES}, or an object with "
                        f"reset(random_state) and __call__(state) -> EvaderCommand; got {evader!r}")
    return evader
