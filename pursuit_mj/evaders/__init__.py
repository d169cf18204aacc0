"""Evaders: the paper's rule-based one and others to learn against, selectable by name.

Any object with `reset(random_state)` and `__call__(state: GameState) -> EvaderCommand` can play E;
`make(name, **kwargs)` builds the named ones.
"""

from pursuit_mj.evaders.rule_based import RuleBasedEvader


def _stochastic(**kwargs):
    from pursuit_mj.evaders.stochastic import StochasticPreferenceEvader
    return StochasticPreferenceEvader(**kwargs)


def _potential_field(**kwargs):
    from pursuit_mj.evaders.potential_field import PotentialFieldEvader
    return PotentialFieldEvader(**kwargs)


def _feint(**kwargs):
    from pursuit_mj.evaders.feint import FeintEvader
    return FeintEvader(**kwargs)


def _line_runner(**kwargs):
    from pursuit_mj.evaders.line_runner import LineRunnerEvader
    return LineRunnerEvader(**kwargs)


def _learned(**kwargs):
    from pursuit_mj.evaders.learned import LearnedEvader
    return LearnedEvader(**kwargs)


def _foul_aware(**kwargs):
    from pursuit_mj.evaders.foul_aware import FoulAwareEvader
    return FoulAwareEvader(**kwargs)


def _body_aware(**kwargs):
    from pursuit_mj.evaders.body_aware import BodyAwareEvader
    return BodyAwareEvader(**kwargs)


def _switcher(**kwargs):
    from pursuit_mj.evaders.switcher import SwitcherEvader
    return SwitcherEvader(**kwargs)


_REGISTRY = {
    "rule_based": RuleBasedEvader,
    "stochastic_preference": _stochastic,
    "stochastic": _stochastic,          # the short name of stochastic_preference
    "potential_field": _potential_field,
    # The zoo: scripted habits a learner could exploit (each module's docstring says which).
    "feint": _feint,
    "line_runner": _line_runner,
    "switcher": _switcher,
    # The rule-based evader that looks before it drives and yields rather than foul P.
    "foul_aware": _foul_aware,
    # The same rules checked against P braking or standing too: it goes round P, not into it.
    "body_aware": _body_aware,
    # An MLP residual on the rule-based evader, trained by CMA-ES (learned.py; learned.npz).
    "learned": _learned,
}
NAMES = tuple(_REGISTRY)
# The evaders a chain of games (Table 1, a league) builds by name alone: the stochastic preference
# evader needs its `preferences` table.
PLAYABLE_BY_NAME = tuple(name for name in NAMES
                         if name not in ("stochastic_preference", "stochastic"))


def make(name, **kwargs):
    """The evader called `name` (one of NAMES), built with `kwargs`."""
    try:
        factory = _REGISTRY[name]
    except KeyError:
        raise ValueError(f"unknown evader {name!r}; valid names: {', '.join(NAMES)}") from None
    return factory(**kwargs)


def resolve(evader):
    """An evader object from the task's `evader` argument: None (the rule-based evader), a name
    from NAMES, or any object with `reset` and `__call__`."""
    if evader is None:
        return RuleBasedEvader()
    if isinstance(evader, str):
        return make(evader)
    if not (callable(evader) and callable(getattr(evader, "reset", None))):
        raise TypeError(f"evader must be None, one of {NAMES}, or an object with reset(random_state)"
                        f" and __call__(state) -> EvaderCommand; got {evader!r}")
    return evader
