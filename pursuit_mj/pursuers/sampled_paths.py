"""Sampled paths of the legal planner's search: P's and E's predicted poses every sample along
each step, the search's frame (P's pose now), P's kept prefixes and the value of a depth.

A `Paths` holds N paths' x (m), y (m) and theta (rad) arrays, paths along the first axis and
samples in time order along the last; P's also carry their speed (m/s) and the distance run
since the step's start (m), which the brake rule (`braking`) asks.
"""

import math

import numpy as np


class Paths:
    """Predicted samples of N paths: x (m), y (m) and theta (rad) arrays of one shape, the
    paths along the first axis, samples in time order along the last (poses: no sample
    axis); cos and sin of theta worked out once. P's paths may carry speed_mps and run_m
    (arrays of the same shape: the speed at each sample and the distance run since the
    step's start), which a take or a move carries along."""

    def __init__(self, x, y, theta, speed_mps=None, run_m=None):
        self.x, self.y, self.theta = x, y, theta
        self.speed_mps, self.run_m = speed_mps, run_m
        self._cos = self._sin = None

    def _with_motion(self, index, shape=None):
        """self's speed_mps and run_m at index (reshaped to shape), or None."""
        if self.speed_mps is None:
            return None, None
        speed, run = self.speed_mps[index], self.run_m[index]
        if shape is not None:
            speed, run = speed.reshape(shape), run.reshape(shape)
        return speed, run

    @classmethod
    def pose(cls, pose):
        return cls(*(np.array([float(v)]) for v in pose[:3]))

    @property
    def count(self):
        return self.x.shape[0]

    @property
    def cos(self):
        if self._cos is None:
            self._cos = np.cos(self.theta)
        return self._cos

    @property
    def sin(self):
        if self._sin is None:
            self._sin = np.sin(self.theta)
        return self._sin

    def take(self, index):
        out = Paths(self.x[index], self.y[index], self.theta[index], *self._with_motion(index))
        if self._cos is not None:
            out._cos, out._sin = self._cos[index], self._sin[index]
        return out

    def samples(self, index):
        """These paths at the samples `index` (a slice of the last axis)."""
        out = Paths(self.x[..., index], self.y[..., index], self.theta[..., index],
                    *self._with_motion((Ellipsis, index)))
        if self._cos is not None:
            out._cos, out._sin = self._cos[..., index], self._sin[..., index]
        return out

    def ends(self):
        """The poses at the last sample, (N,) arrays."""
        out = Paths(self.x[..., -1], self.y[..., -1], self.theta[..., -1])
        if self._cos is not None:
            out._cos, out._sin = self._cos[..., -1], self._sin[..., -1]
        return out

    def end_xy(self, scale):
        """(N, 2): the last samples' positions times scale."""
        return np.stack([self.x[:, -1], self.y[:, -1]], axis=1) * scale

    def stacked(self):
        return np.stack([self.x, self.y, self.theta], axis=-1)

    def started_at(self, poses, per_parent=False):
        """These local paths (L, S) (or (P, L, S), one set per pose: per_parent) started at
        each of poses (P,): (P * L, S) world paths, each pose's L in a row."""
        if poses.count == 1 and not per_parent:       # one start (E's first step): scalars
            x0, y0, t0 = float(poses.x[0]), float(poses.y[0]), float(poses.theta[0])
            c, s = math.cos(t0), math.sin(t0)
            return Paths(x0 + (c * self.x - s * self.y), y0 + (s * self.x + c * self.y),
                         t0 + self.theta, self.speed_mps, self.run_m)
        x0, y0, t0 = poses.x[:, None, None], poses.y[:, None, None], poses.theta[:, None, None]
        c, s = poses.cos[:, None, None], poses.sin[:, None, None]
        lx, ly = (self.x, self.y) if per_parent else (self.x[None], self.y[None])
        lt = self.theta if per_parent else self.theta[None]
        shape = (-1, self.x.shape[-1])
        full = np.broadcast_shapes(np.shape(x0 + lx), np.shape(t0 + lt))
        motion = (None, None) if self.speed_mps is None else (
            np.broadcast_to(self.speed_mps if per_parent else self.speed_mps[None], full
                            ).reshape(shape),
            np.broadcast_to(self.run_m if per_parent else self.run_m[None], full).reshape(shape))
        return Paths((x0 + c * lx - s * ly).reshape(shape), (y0 + s * lx + c * ly).reshape(shape),
                     np.broadcast_to(t0 + lt, full).reshape(shape), *motion)


class Prefixes:
    """P's kept prefixes: end poses (a Paths of (P,) arrays), the speed index each commanded
    last (P,), P's speed now (before the first step), their sequence codes (P,) and values so
    far (P,)."""

    def __init__(self, poses, speed_index, speed_mps, codes, values):
        self.poses, self.speed_index, self.speed_mps = poses, speed_index, speed_mps
        self.codes, self.values = codes, values

    @classmethod
    def start(cls, speed_mps):
        """The empty prefix: P at the origin of its own frame, at speed_mps."""
        return cls(Paths.pose((0.0, 0.0, 0.0)), None, float(speed_mps),
                   np.zeros(1, dtype=np.int64), np.zeros(1))

    def children(self, n):
        """The codes of every prefix's n children."""
        return (self.codes[:, None] * n + np.arange(n)).ravel()


class Aggregate:
    """The value at one depth of P's children from their payoffs j (children, E sequences):
    the expected payoff under weights (None: equal; one row, or one per prefix) plus the
    prefix's value so far, or (minimax) E's worst path sum (j holds the sums)."""

    def __init__(self, aggregate, weights, prefix_values, n):
        self.aggregate, self.weights, self.prefix_values, self.n = (aggregate, weights,
                                                                    prefix_values, n)

    def __call__(self, j, rows):
        """Values of the children `rows` (None: all) whose payoffs are j."""
        if self.aggregate == "minimax":
            return j.min(axis=1)
        parents = (np.arange(j.shape[0]) if rows is None else rows) // self.n
        w = self.weights
        if w is None:
            values = j.mean(axis=1)
        elif w.shape[0] == 1:
            values = j @ w[0]
        else:
            values = np.einsum("an,an->a", j, w[parents])
        return values + self.prefix_values[parents]


class Frame:
    """P's frame now: the world seen from P's pose (x m, y m, theta rad)."""

    def __init__(self, pose):
        self.x, self.y, self.theta = (float(v) for v in pose[:3])
        self.c, self.s = math.cos(self.theta), math.sin(self.theta)

    def points(self, xy):
        """(N, 2) world points in the frame."""
        dx, dy = xy[:, 0] - self.x, xy[:, 1] - self.y
        return np.stack([self.c * dx + self.s * dy, self.c * dy - self.s * dx], axis=1)

    def pose(self, pose):
        """A world pose as a Paths pose in the frame."""
        return Paths.pose(self.relative(pose))

    def relative(self, pose):
        """A world pose (x m, y m, theta rad) in the frame, as three floats."""
        dx, dy = float(pose[0]) - self.x, float(pose[1]) - self.y
        return (self.c * dx + self.s * dy, self.c * dy - self.s * dx,
                float(pose[2]) - self.theta)

    def world(self, poses):
        """(x, y, theta) world arrays of poses (a Paths without samples) in the frame."""
        return (self.x + self.c * poses.x - self.s * poses.y,
                self.y + self.s * poses.x + self.c * poses.y, self.theta + poses.theta)


def children_of(pairs, n, branch):
    """A (P, E) array repeated for each P prefix's n children and each E sequence's branch
    children: (P * n, E * branch)."""
    return np.repeat(np.repeat(pairs, n, axis=0), branch, axis=1)
