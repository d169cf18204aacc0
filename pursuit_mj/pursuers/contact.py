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

__all__ = ["Footprint", "footprint", "overlap_depth", "overlap_from_parts", "masked_peak"]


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
