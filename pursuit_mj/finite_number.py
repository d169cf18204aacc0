"""The one check of a numeric argument: a finite real number, any, >= 0 or > 0.

Every layer's constructors call it (the world's ball, the game's task and referee, the evaders,
the pursuers), so it sits beside the layers, importing nothing of them, and every refusal reads
the same: "BodyAwareEvader: horizon_s must be a finite number > 0, got -1".
"""

import math

import numpy as np

# What a number may be held to: anything finite, at least 0, or more than 0.
BOUNDS = (None, ">= 0", "> 0")


def check(owner, name, value, bound=None, what=None):
    """value as a float if it is a finite real number (int, float or a numpy one; not a bool)
    within `bound` (one of BOUNDS), else ValueError naming `owner` (the class or function that
    takes it) and the argument `name`; `what` (a unit or a phrase) goes in brackets after the
    bound, as in "(m)"."""
    if bound not in BOUNDS:
        raise ValueError(f"bound must be one of {', '.join(map(repr, BOUNDS))}, got {bound!r}")
    if (isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating))
            or not math.isfinite(value) or (bound == ">= 0" and value < 0)
            or (bound == "> 0" and value <= 0)):
        rule = "" if bound is None else f" {bound}"
        meaning = "" if what is None else f" ({what})"
        raise ValueError(f"{owner}: {name} must be a finite number{rule}{meaning}, "
                         f"got {value!r}")
    return float(value)
