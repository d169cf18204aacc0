"""The checks of the keyword arguments a study gives the task, its pursuers and its evaders:
each is checked against what the callee takes (and built once) before anything is simulated."""

import inspect

# Task keyword arguments a study sets itself, per game or from its own keys.
STUDY_TASK_KWARGS = ("start_angle", "random", "observation_noise", "time_limit_s", "evader")


def check_task_kwargs(task_kwargs):
    """Raises ValueError unless the task takes every keyword argument in `task_kwargs` (a
    dict) and a task can be built with them, before anything is simulated."""
    from pursuit_mj.game import intercept

    fixed = sorted(set(task_kwargs) & set(STUDY_TASK_KWARGS))
    if fixed:
        raise ValueError(f"task keyword argument(s) {', '.join(fixed)} are the study's own "
                         "(start angles, seeds, noise, time limit); set them there")
    allowed = [n for n in inspect.signature(intercept.Intercept).parameters
               if n not in STUDY_TASK_KWARGS + ("start",)]
    unknown = sorted(set(task_kwargs) - set(allowed))
    if unknown:
        raise ValueError(f"unknown task keyword argument(s) {', '.join(unknown)}; the task "
                         f"takes: {', '.join(allowed)}")
    try:
        intercept.Intercept(**task_kwargs)
    except (TypeError, ValueError) as error:
        raise ValueError(f"task keyword arguments {task_kwargs}: {error}") from None


def check_pursuer_kwargs(pursuer, kwargs):
    """Raises ValueError unless pursuer `pursuer` takes every keyword argument in `kwargs`."""
    from pursuit_mj import pursuers

    if not kwargs:
        return
    own = ("env", "horizon", "evader_filter", "ball_filter")      # the runner's to give
    given = sorted(set(kwargs) & set(own))
    if given:
        raise ValueError(f"pursuer keyword argument(s) {', '.join(given)} are the study's own "
                         "(its grid's horizons and filters, the chain's environment)")
    allowed = []
    for cls in pursuers.pursuer_class(pursuer).__mro__:       # keywords passed up the classes
        if "__init__" in vars(cls):
            allowed += [n for n, p in inspect.signature(cls.__init__).parameters.items()
                        if n not in ("self",) + own and p.kind not in (p.VAR_KEYWORD,
                                                                       p.VAR_POSITIONAL)]
    allowed = list(dict.fromkeys(allowed))
    unknown = sorted(set(kwargs) - set(allowed))
    if unknown:
        raise ValueError(f"pursuer {pursuer!r} takes no keyword argument(s) "
                         f"{', '.join(unknown)}; it takes: {', '.join(allowed) or 'none'}")


def check_evader_kwargs(evader, kwargs):
    """Raises ValueError unless evader `evader` can be built with the keyword arguments
    `kwargs` (it is built once, before anything is simulated)."""
    from pursuit_mj import evaders

    try:
        evaders.make(evader, **kwargs)
    except TypeError as error:
        raise ValueError(f"evader {evader!r}: {error}") from None
