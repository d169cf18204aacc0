"""E's capture zone (docs/scenario.md, "How a game ends"): the one place its geometry is written.

While E dribbles, the zone starts at E's front face and reaches `depth_m` along E's heading,
`width_m` wide about the heading line; after a shot it starts at the ball's centre and reaches
along the ball's velocity. P's centre inside it is a capture. Its centre is the paper's
intercepting point, the target of the payoff's d1. The judge (`referee`), the task's reward
(`features`), the planner and the steering laws all take their zone from a `CaptureZone`, so a
task's `capture_zone_*` arguments reach every one of them.

Methods broadcast over numpy arrays and take a plain-float path for single points (the judge and
the reward ask once per control cycle). Metres and radians.
"""

import dataclasses
import functools
import math

import numpy as np

from pursuit_mj import finite_number
from pursuit_mj.game import pitch, scenario


@dataclasses.dataclass(frozen=True)
class CaptureZone:
    """The zone's size (depth_m along the heading, width_m across) and where it starts ahead of
    a dribbling E's centre (evader_front_m: E's front face, read from the model; None: the
    intercept scene's E)."""

    depth_m: float = scenario.CAPTURE_ZONE_DEPTH_M
    width_m: float = scenario.CAPTURE_ZONE_WIDTH_M
    evader_front_m: float = None

    def __post_init__(self):
        if self.evader_front_m is None:
            from pursuit_mj.world import robot  # compiles the scene once (cached)
            front = robot.default_geometry("evader").front_face_m
            object.__setattr__(self, "evader_front_m", front)
        for name in ("depth_m", "width_m", "evader_front_m"):
            value = finite_number.check("CaptureZone", name, getattr(self, name), ">= 0", "m")
            object.__setattr__(self, name, value)

    def placement(self, has_ball, evader_pose, ball):
        """Where the zone is now, as (x m, y m, heading rad, start_offset_m): ahead of E's front
        face along E's heading while E dribbles (`evader_pose` (x, y, theta)), from the ball's
        centre along its velocity after a shot (`ball` (x, y, vx, vy); a ball at rest points
        along +x). The judge, the reward, the steering laws and the plots all place it here; the
        result goes to `centre`, `contains` and `corners`."""
        if has_ball:
            x, y, theta = evader_pose[:3]
            return float(x), float(y), float(theta), self.evader_front_m
        bx, by, vx, vy = (float(value) for value in ball[:4])
        return bx, by, (math.atan2(vy, vx) if (vx or vy) else 0.0), 0.0

    def centre(self, x, y, heading, start_offset_m):
        """The zone's centre (the intercepting point) for a zone that starts start_offset_m
        ahead of (x, y) along heading: (x, y) in m, floats for a float heading."""
        reach = start_offset_m + 0.5 * self.depth_m
        if type(heading) is float:
            return x + reach * math.cos(heading), y + reach * math.sin(heading)
        return x + reach * np.cos(heading), y + reach * np.sin(heading)

    def contains(self, px, py, x, y, heading, start_offset_m):
        """True where P's centre (px, py) lies in the zone that starts start_offset_m ahead of
        (x, y) along heading."""
        ox, oy = x + start_offset_m * _cos(heading), y + start_offset_m * _sin(heading)
        return pitch.in_zone(px, py, ox, oy, heading, self.depth_m, self.width_m)

    def corners(self, x, y, heading, start_offset_m):
        """(4, 2) corners of the zone in m, going round (for drawing)."""
        along = start_offset_m + np.array([0.0, self.depth_m, self.depth_m, 0.0])
        across = 0.5 * self.width_m * np.array([-1.0, -1.0, 1.0, 1.0])
        c, s = math.cos(heading), math.sin(heading)
        return np.stack([x + along * c - across * s, y + along * s + across * c], axis=1)


def _cos(theta):
    return math.cos(theta) if type(theta) is float else np.cos(theta)


def _sin(theta):
    return math.sin(theta) if type(theta) is float else np.sin(theta)


@functools.lru_cache(maxsize=None)
def default():
    """The scenario's zone in front of the intercept scene's E (built once)."""
    return CaptureZone()
