"""A dm_control-style suite of the intercept game: `load(domain, task)`, `ALL_TASKS`, tags.

The suite is where the game's tasks meet the evaders: a task (`pursuit_mj.game.intercept`) takes
E as an object, and `load` turns the `evader` task argument into one (None: the rule-based
evader; a name from `pursuit_mj.evaders.NAMES`; an object as it is). So it sits above both
packages, in a layer of its own, and is `pursuit_mj.suite`.
"""

import collections
import inspect

from pursuit_mj import evaders
from pursuit_mj.game import intercept

_DOMAINS = {"intercept": intercept}

# As dm_control's suite orders them: domains by name, each domain's tasks as it registers them.
ALL_TASKS = tuple((domain, task) for domain, module in sorted(_DOMAINS.items())
                  for task in module.SUITE)
TASKS_BY_DOMAIN = collections.OrderedDict(
    (domain, tuple(module.SUITE)) for domain, module in sorted(_DOMAINS.items()))


def _tagged(tag):
    return tuple((domain, task) for domain, module in sorted(_DOMAINS.items())
                 for task in module.SUITE.tagged(tag))


BENCHMARKING = _tagged("benchmarking")
TRAINING = _tagged("training")
PAPER = _tagged("paper")


def load(domain_name, task_name, task_kwargs=None, environment_kwargs=None, visualize_reward=False):
    """A `control.Environment` for `task_name` of `domain_name`.

    task_kwargs go to the task (start_angle, random, evader, observation_noise, limits, ...);
    `evader` may be None (the rule-based evader, the default), a name from
    `pursuit_mj.evaders.NAMES` or an evader object. environment_kwargs go to
    `dm_control.rl.control.Environment`. Unknown names raise ValueError listing the valid ones.
    """
    del visualize_reward  # accepted for dm_control compatibility; the scene has no reward colours
    if domain_name not in _DOMAINS:
        raise ValueError(f"unknown domain {domain_name!r}; valid domains: {', '.join(_DOMAINS)}")
    tasks = _DOMAINS[domain_name].SUITE
    if task_name not in tasks:
        raise ValueError(f"unknown task {task_name!r} of domain {domain_name!r}; valid tasks: "
                         f"{', '.join(sorted(tasks))}")
    factory = tasks[task_name]
    task_kwargs = dict(task_kwargs or {})
    try:
        inspect.signature(intercept.Intercept).bind(**task_kwargs)
    except TypeError as error:
        raise ValueError(f"bad task_kwargs for {domain_name}/{task_name}: {error}") from None
    task_kwargs["evader"] = evaders.resolve(task_kwargs.get("evader"))
    return factory(environment_kwargs=environment_kwargs, **task_kwargs)
