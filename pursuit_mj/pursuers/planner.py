"""What every predictive planner shares: the search's settings, the capture zone it plans on,
the check of E's preference table, and `plan_together`, the plans of many games at once.

The paper's form (`decision.Planner`: P at its constant speed, 11 turn rates) and the legal form
(`legal.LegalPlanner`: speeds x turn rates, P's body and the foul rules) differ in what they
predict and how they score a pair of paths; the skeleton below is written once for both.
"""

import collections
import collections.abc
import inspect

import numpy as np

from pursuit_mj import finite_number
from pursuit_mj.game import capture_zone as capture_zone_mod
from pursuit_mj.game import situations

HORIZONS = (1, 2, 3, 4)
SEARCHES = ("exhaustive", "beam")
AGGREGATES = ("expected", "minimax")


def check_horizon(horizon):
    """Returns horizon if it is an int in 1..4, else raises ValueError naming it."""
    if isinstance(horizon, bool) or not isinstance(horizon, (int, np.integer)) or (
            horizon not in HORIZONS):
        raise ValueError(f"horizon must be an integer in 1 ... 4 (prediction steps), "
                         f"got {horizon!r}")
    return int(horizon)


def call_type(plan):
    """A namedtuple class of the arguments of the method `plan` (after self), in its order and
    with its defaults: calling it with one call's keyword arguments binds them as the call
    would (a TypeError naming a missing or unknown one)."""
    parameters = list(inspect.signature(plan).parameters.values())[1:]
    return collections.namedtuple(
        "PlanCall", [p.name for p in parameters],
        defaults=[p.default for p in parameters if p.default is not p.empty])


def plan_together(calls):
    """The Plans of calls, a list of (planner, kwargs) pairs, kwargs the keyword arguments of
    one `planner.plan(**kwargs)`: the list `[planner.plan(**kwargs) for planner, kwargs in
    calls]` gives, worked out together where the planners can (`_together_key`: the calls
    of one key go to the first one's `_plans_together`), each of the others alone. Raises
    TypeError naming calls where it is not such a list; what a plan raises, as it would."""
    pairs = _checked_calls(calls)
    plans = [None] * len(pairs)
    groups = {}
    for index, (owner, kwargs) in enumerate(pairs):
        bind = getattr(owner, "_Call", None)
        call = None if bind is None else bind(**kwargs)
        key = None if call is None else owner._together_key(call)
        if key is None:
            plans[index] = owner.plan(**kwargs)
        else:
            groups.setdefault(key, []).append((index, owner, call))
    for members in groups.values():
        together = members[0][1]._plans_together([(owner, call) for _, owner, call in members])
        for (index, _, _), plan in zip(members, together):
            plans[index] = plan
    return plans


def _checked_calls(calls):
    """calls as a list of (planner, kwargs) pairs, or TypeError naming calls."""
    if isinstance(calls, (str, bytes, collections.abc.Mapping)) or not isinstance(
            calls, collections.abc.Iterable):
        raise TypeError(f"calls must be a list of (planner, kwargs) pairs, got "
                        f"{type(calls).__name__}")
    pairs = list(calls)
    for index, item in enumerate(pairs):
        if not (isinstance(item, (tuple, list)) and len(item) == 2
                and callable(getattr(item[0], "plan", None))
                and isinstance(item[1], collections.abc.Mapping)):
            what = (f"({', '.join(type(v).__name__ for v in item)})"
                    if isinstance(item, (tuple, list)) else type(item).__name__)
            raise TypeError(f"calls[{index}] must be a (planner, kwargs) pair: a planner "
                            f"with a plan method and a dict of its keyword arguments, got "
                            f"{what}")
    return pairs


def is_expected(aggregate):
    """Whether aggregate is "expected" (without raising for any other object)."""
    return isinstance(aggregate, str) and aggregate == "expected"


def check_aggregate(aggregate):
    """Returns aggregate if it is one of AGGREGATES, else raises ValueError naming it."""
    if aggregate not in AGGREGATES:
        raise ValueError(f"aggregate must be one of {AGGREGATES}, got {aggregate!r}")
    return aggregate


class PlannerBase:
    """The settings of a search over P's action sequences: horizon k (1 .. 4) steps of step_s
    seconds, search ('exhaustive' or 'beam', beam_width prefixes kept), the situations'
    partition (None: the paper's 108), the `CaptureZone` planned on and the dtype E's
    preference table is read in. Raises ValueError naming a bad argument."""

    def __init__(self, horizon, *, search, beam_width, step_s, partition, capture_zone,
                 dtype=np.float64):
        self.horizon = check_horizon(horizon)
        if search not in SEARCHES:
            raise ValueError(f"search must be one of {SEARCHES}, got {search!r}")
        if search == "beam" and (isinstance(beam_width, bool) or not isinstance(
                beam_width, (int, np.integer)) or beam_width < 1):
            raise ValueError(f"beam_width must be a positive integer, got {beam_width!r}")
        finite_number.check(type(self).__name__, "step_s", step_s, "> 0", "s")
        self.search = search
        self.beam_width = int(beam_width) if search == "beam" else None
        self.step_s = float(step_s)
        self.partition = situations.check_partition(
            situations.PaperPartition() if partition is None else partition)
        self.dtype = np.dtype(dtype)
        self.capture_zone = capture_zone_mod.default() if capture_zone is None else capture_zone

    @property
    def evader_front_face_m(self):
        """Where the capture zone starts ahead of E's centre (m)."""
        return self.capture_zone.evader_front_m

    def set_capture_zone(self, zone):
        """Plans on `zone` (a `CaptureZone`: d1's target and the predicted captures) from now
        on; what depends on it is worked out again only where it differs."""
        if zone != self.capture_zone:
            self.capture_zone = zone
            self._zone_changed()

    def _zone_changed(self):
        """Drops what was worked out for the zone planned on so far (subclasses)."""

    # The calls of `plan_together`: a subclass that works some out together sets _Call (its
    # plan's arguments bound, `call_type`) and defines `_together_key(call)` (everything about
    # the planner that plan reads in the call, or None: planned alone) and
    # `_plans_together(members)` (the Plans of [(planner, _Call)] of one key, in order).
    _Call = None

    def _check_probabilities(self, probabilities, rows=None):
        """E's preference (rows, virtual actions) as an array of the planner's dtype; rows None:
        every situation of the partition. Raises ValueError naming a wrong shape."""
        p = np.asarray(probabilities, dtype=self.dtype)
        expected = (self.partition.size if rows is None else rows, self.evader_actions_rad_s.size)
        if p.shape != expected:
            raise ValueError(f"probabilities must have shape {expected} (situations of "
                             f"{self.partition!r}, virtual actions), got {p.shape}")
        return p

    def _width_repr(self):
        return f", beam_width={self.beam_width}" if self.beam_width else ""
