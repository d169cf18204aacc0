"""P's and E's sampled paths worked out by hand, one sample at a time, for the legal planner's
plain-loop checks."""

import math

from pursuit_mj.pursuers import legal


def travelled(t, v0, v, a=legal.ACCELERATION_MPS2):
    """How far P runs in t s from v0 toward v, the speed ramping at a (m)."""
    ramp = min(t, abs(v - v0) / a)
    return v0 * ramp + 0.5 * math.copysign(a, v - v0) * ramp * ramp + v * (t - ramp)


def speed(t, v0, v, a=legal.ACCELERATION_MPS2):
    """P's speed t s after it starts from v0 toward v (m/s)."""
    return v0 + math.copysign(min(a * t, abs(v - v0)), v - v0)


def p_path(pose, v0, v, omega, a=legal.ACCELERATION_MPS2, h=0.1, n=10):
    """P's samples by hand: the speed ramps at a, each 0.1 s an arc."""
    x, y, theta = pose
    out = []
    for i in range(n):
        arc = travelled((i + 1) * h, v0, v, a) - travelled(i * h, v0, v, a)
        half = 0.5 * omega * h
        chord = arc * (math.sin(half) / half if half else 1.0)
        x, y = x + chord * math.cos(theta + half), y + chord * math.sin(theta + half)
        theta += omega * h
        out.append((x, y, theta))
    return out


def e_path(pose, v, omega, h=0.1, n=10):
    """E's samples by hand: a unicycle at v and omega."""
    x0, y0, t0 = pose
    out = []
    for i in range(1, n + 1):
        t = i * h
        if omega == 0.0:
            out.append((x0 + v * t * math.cos(t0), y0 + v * t * math.sin(t0), t0))
        else:
            out.append((x0 + v / omega * (math.sin(t0 + omega * t) - math.sin(t0)),
                        y0 - v / omega * (math.cos(t0 + omega * t) - math.cos(t0)),
                        t0 + omega * t))
    return out
