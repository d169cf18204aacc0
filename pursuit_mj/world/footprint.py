"""A robot's footprint on the field and how deep two footprints overlap.

Each robot's footprint is the rectangle of its collision shell, read from the model through
`pursuit_mj.world.robot` (the MSL robots' 0.5 m squares). Two footprints overlap by the
separating-axis depth: the smallest overlap of their projections on the four axes of the two
rectangles, 0 where an axis separates them (for rectangles this is the penetration depth, the
shortest push that parts them). The legal pursuer's contact feature and the foul-aware evader
both measure with it. All functions broadcast over leading axes.
"""

import typing

import numpy as np

from pursuit_mj.world import robot


class Footprint(typing.NamedTuple):
    """A robot's footprint about its centre: half its length along the heading and half its
    width, in metres."""

    half_length_m: float
    half_width_m: float

    @property
    def circumradius_m(self):
        """The distance from the centre to a corner (m)."""
        return float(np.hypot(self.half_length_m, self.half_width_m))


def footprint(name):
    """The Footprint of robot `name` ('pursuer', 'evader' or a team's 'pursuer_0' ...), from
    the model: the shell is centred on the chassis, so its front face is half its length ahead
    of the centre."""
    geometry = robot.default_geometry(name)
    return Footprint(geometry.front_face_m, geometry.half_width_m)


def overlap_depth(dx, dy, theta_a, theta_b, a, b):
    """Separating-axis overlap depth (m, >= 0) of footprint a at heading theta_a and footprint
    b at heading theta_b whose centre lies (dx, dy) m from a's (world axes)."""
    ca, sa = np.cos(theta_a), np.sin(theta_a)
    cb, sb = np.cos(theta_b), np.sin(theta_b)
    delta = theta_b - theta_a
    c, s = np.abs(np.cos(delta)), np.abs(np.sin(delta))
    return overlap_from_parts(dx * ca + dy * sa, dy * ca - dx * sa, dx * cb + dy * sb,
                              dy * cb - dx * sb, c, s, a, b)


def overlap_from_parts(a_along, a_across, b_along, b_across, cos_abs, sin_abs, a, b):
    """`overlap_depth` from the centre offset projected on a's axes (a_along, a_across) and on
    b's (b_along, b_across), and |cos|, |sin| of the angle between the headings: for callers
    that have the projections already (the capture test needs b's)."""
    la, wa = a.half_length_m, a.half_width_m
    lb, wb = b.half_length_m, b.half_width_m
    if la == wa and lb == wb:
        # Two squares: each one's axes see the same extents, so the two largest separations
        # (in a's frame and in b's) decide.
        spread = cos_abs + sin_abs
        depth = np.minimum(
            (la + lb * spread) - np.maximum(np.abs(a_along), np.abs(a_across)),
            (lb + la * spread) - np.maximum(np.abs(b_along), np.abs(b_across)))
        return np.maximum(depth, 0.0)
    # On each axis: the two half extents minus the centres' separation along it.
    depth = np.minimum(
        np.minimum((la + lb * cos_abs + wb * sin_abs) - np.abs(a_along),
                   (wa + lb * sin_abs + wb * cos_abs) - np.abs(a_across)),
        np.minimum((lb + la * cos_abs + wa * sin_abs) - np.abs(b_along),
                   (wb + la * sin_abs + wa * cos_abs) - np.abs(b_across)))
    return np.maximum(depth, 0.0)
