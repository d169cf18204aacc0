"""The legal pursuer's contact feature: how deep P's and E's predicted footprints overlap.

The footprints and their separating-axis overlap depth are the world's
(`pursuit_mj.world.footprint`). The feature of one pair of predicted paths is the largest
overlap depth over the samples of a step, counting only samples before a predicted capture
(`masked_peak`): while E dribbles, P's centre inside E's capture zone
(`pursuit_mj.game.capture_zone`) is a capture (the touch that wins is no foul), and nothing
after it is played. All functions broadcast over leading axes.
"""

import numpy as np

from pursuit_mj.world.footprint import Footprint, footprint, overlap_depth, overlap_from_parts

__all__ = ["Bodies", "Footprint", "footprint", "overlap_depth", "overlap_from_parts",
           "masked_peak"]


def masked_peak(depth, captured, captured_before=None, axis=-1):
    """(peak, captured_after): the largest depth along `axis` (samples in time order)
    counting only samples before the first capture, a capture before the step (captured_before,
    shaped as the result) masking the whole step; and whether a capture has been predicted by
    the step's end."""
    depth, captured = np.asarray(depth), np.asarray(captured)
    any_capture = captured.any(axis=axis)
    if captured_before is not None:
        any_capture = any_capture | np.asarray(captured_before)
    if not any_capture.any():
        return depth.max(axis=axis), any_capture
    # From the first capture on nothing counts (the game has ended).
    samples = depth.shape[axis]
    first = np.where(captured.any(axis=axis), captured.argmax(axis=axis), samples)
    if captured_before is not None:
        first = np.where(captured_before, 0, first)
    order = np.arange(samples).reshape([-1 if i == axis % depth.ndim else 1
                                        for i in range(depth.ndim)])
    played = order < np.expand_dims(first, axis)
    return np.where(played, depth, 0.0).max(axis=axis), any_capture


class Bodies:
    """P's and E's footprints and E's capture zone, as the legal planner samples them: how deep
    the two footprints overlap and whether P's centre is in E's zone, at sampled poses.

    pursuer, evader: `Footprint`s; zone: the `CaptureZone` (while E dribbles)."""

    def __init__(self, pursuer, evader, zone):
        self.pursuer, self.evader, self.zone = pursuer, evader, zone
        zone_reach = np.hypot(zone.evader_front_m + zone.depth_m, 0.5 * zone.width_m)
        # A contact or a capture is possible only with the centres this close (m); screens
        # that drop what lies farther apart allow for round-off (screen_m).
        self.reach_m = float(max(pursuer.circumradius_m + evader.circumradius_m, zone_reach))
        self.screen_m = self.reach_m + _SCREEN_SLACK_M

    def sampled(self, dx, dy, cp, sp, ce, se):
        """(depth m, in_zone) at each sample: P's centre (dx, dy) m from E's (in any one frame),
        cos and sin of P's heading (cp, sp) and of E's (ce, se); broadcast."""
        cos_abs = np.abs(cp * ce + sp * se)
        sin_abs = np.abs(sp * ce - cp * se)
        # The centres' offset on P's axes (its sign does not matter to the overlap); P's
        # centre from E's on E's axes (the zone's frame).
        e_along, e_across = dx * cp + dy * sp, dx * sp - dy * cp
        p_along, p_across = dx * ce + dy * se, dy * ce - dx * se
        depth = overlap_from_parts(e_along, e_across, p_along, p_across, cos_abs, sin_abs,
                                   self.pursuer, self.evader)
        zone = self.zone
        return depth, zone.contains(p_along, p_across, 0.0, 0.0, 0.0, zone.evader_front_m)

    def touching(self, dx, dy, pursuer, evader):
        """(touch, in_zone): the flat indices (ascending) of the samples of dx, dy (rows, S:
        P's centre from E's, m) at which `sampled`'s depth > 0, and at which P's centre lies
        in E's zone. pursuer, evader: (cos, sin, rows), the headings' cos and sin as
        (paths, S) arrays (or (paths, 1): one heading a path) and the path of each row of dx.
        Only the samples with the centres within screen_m are worked out: farther apart
        neither can hold. The same flags as `sampled`'s at every sample."""
        close = np.flatnonzero(self._may_touch(dx, dy))
        if not close.size:
            return close, close
        samples = np.shape(dx)[-1]
        row = close // samples
        sample = close - row * samples
        cp, sp = _at(pursuer, row, sample)
        ce, se = _at(evader, row, sample)
        depth, inside = self.sampled(dx.ravel()[close], dy.ravel()[close], cp, sp, ce, se)
        return close[depth > 0.0], close[inside]

    def _may_touch(self, dx, dy):
        """True where the centres (dx, dy) m apart lie within screen_m."""
        return dx * dx + dy * dy <= self.screen_m * self.screen_m


# Round-off allowance (m) of the screens by distance: well above the error of any distance
# compared (a few 1e-16 of a metre), well below anything the bodies resolve.
_SCREEN_SLACK_M = 1e-6


def _at(headings, row, sample):
    """(cos, sin) at each (row, sample) of `touching`'s headings (cos, sin, rows)."""
    cos, sin, rows = headings
    width = cos.shape[1]
    flat = rows[row] * width + (sample if width > 1 else 0)
    return cos.ravel()[flat], sin.ravel()[flat]
