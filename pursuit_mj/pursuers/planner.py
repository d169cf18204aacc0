"""What every predictive planner shares: the search's settings, the capture zone it plans on and
the check of E's preference table.

The paper's form (`decision.Planner`: P at its constant speed, 11 turn rates) and the legal form
(`legal.LegalPlanner`: speeds x turn rates, P's body and the foul rules) differ in what they
predict and how they score a pair of paths; the skeleton below is written once for both.
"""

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
