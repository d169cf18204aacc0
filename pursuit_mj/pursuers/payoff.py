"""Payoff evaluation (paper, section 2.1): the features, the single payoff, the expected payoff.

- d1 (`features.d1_intercept`): P to the intercepting point, the centre of E's capture zone;
- d2 (`features.d2_shooting_line`): P to E's possible shooting line, from E's ball to the goal's
  centre;
- the single payoff J = w1 exp(-d1 / k) + w2 exp(-d2 / k) (Eq. 6 and 11; the paper's w = 0.5,
  0.5 and k = 10 m), which P maximises;
- the expected payoff sum_j p(u_j) J(w_i, u_j) over E's virtual actions (Eq. 7).

The features are `pursuit_mj.game.features`' own. `Payoff.outer` works out the same J for every pair
of P's and E's predicted states at once, arranged for speed (one small matrix product gives d1^2,
the position along the shooting line and the distance across it); tests hold it to the features.
`evader_targets` and `Payoff.pairwise_scaled` (with `at_points_scaled`) also take a leading axis
of games, each game's numbers those it has alone.
"""

import typing

import numpy as np

from pursuit_mj import finite_number
from pursuit_mj.game import features, scenario


class Targets(typing.NamedTuple):
    """What P aims at in each of N predicted states of E: the intercepting point (the capture
    zone's centre) and E's ball, each (N, 2) in metres."""

    intercept_xy: np.ndarray
    ball_xy: np.ndarray


def evader_targets(states, front_face_m, dribbler_offset_m, zone=None):
    """Targets of a dribbling E at states (N, 3) (x m, y m, theta rad; or (..., N, 3), each
    (..., N, 2)): `zone` (a `CaptureZone`, None for the scenario's) starts at E's front face,
    front_face_m ahead; the ball sits dribbler_offset_m ahead of E's centre."""
    x, y, t = states[..., 0], states[..., 1], states[..., 2]
    ix, iy = features.intercept_point(x, y, t, front_face_m, zone)
    c, s = np.cos(t), np.sin(t)
    return Targets(np.stack([ix, iy], axis=-1),
                   np.stack([x + dribbler_offset_m * c, y + dribbler_offset_m * s], axis=-1))


def ball_targets(states, zone=None):
    """Targets of a shot ball at states (N, 3) (x m, y m, direction of travel rad): the zone
    (`zone`, None for the scenario's) starts at the ball's centre and reaches along its
    velocity."""
    x, y, t = states[:, 0], states[:, 1], states[:, 2]
    ix, iy = features.intercept_point(x, y, t, 0.0, zone)
    return Targets(np.stack([ix, iy], axis=1), states[:, :2].copy())


def expected_payoff(payoffs, probabilities):
    """Eq. 7: sum_j p_j J_ij over E's actions j (the last axis), for each of P's actions."""
    return np.asarray(payoffs) @ np.asarray(probabilities)


class Prepared(typing.NamedTuple):
    """Targets arranged for `Payoff.outer_parts`: K (3, 4, N) and the half lengths h (N,) of the
    shooting lines, all in units of the scale k, relative to an origin."""

    matrices: np.ndarray
    half_length: np.ndarray


class Payoff:
    """The single payoff with its weights (w1 for d1, w2 for d2) and scale k (m) as parameters."""

    def __init__(self, weights=features.PAPER_WEIGHTS, scale_m=features.PAPER_SCALE_M):
        weights = tuple(weights)
        if len(weights) != 2:
            raise ValueError(f"Payoff: weights must be two finite numbers (w1 for d1, w2 for d2), "
                             f"got {weights!r}")
        self.weights = tuple(finite_number.check("Payoff", f"weights[{i}]", w, what=f"w{i + 1}")
                             for i, w in enumerate(weights))
        self.scale_m = finite_number.check("Payoff", "scale_m", scale_m, "> 0", "m")

    def __repr__(self):
        return f"Payoff(weights={self.weights}, scale_m={self.scale_m})"

    def single(self, px, py, targets):
        """J for P at (px, py) against E's targets, elementwise (broadcasts), from the features."""
        i, b = np.asarray(targets.intercept_xy), np.asarray(targets.ball_xy)
        d1 = np.hypot(px - i[..., 0], py - i[..., 1])     # = features.d1_intercept
        d2 = features.d2_shooting_line(px, py, b[..., 0], b[..., 1])
        return features.single_payoff(d1, d2, self.weights, self.scale_m)

    def prepare(self, targets, origin, dtype=np.float64):
        """Targets arranged for `outer_parts`, relative to origin (x, y) m, in `dtype`."""
        inv = 1.0 / self.scale_m
        origin = np.asarray(origin, dtype=float)
        goal = (np.asarray(scenario.GOAL_CENTRE_XY_M) - origin) * inv
        return self.prepare_scaled((targets.intercept_xy - origin) * inv,
                                   (targets.ball_xy - origin) * inv, goal, dtype)

    @staticmethod
    def prepare_scaled(intercept, ball, goal, dtype=np.float64):
        """`prepare` from points already relative to the origin and divided by k: intercept and
        ball (N, 2), goal (2,)."""
        u, length = _shooting_lines(ball, goal)
        ux, uy = u[:, 0], u[:, 1]
        half = 0.5 * length
        ix, iy = intercept[:, 0], intercept[:, 1]
        bx, by = ball[:, 0], ball[:, 1]
        m = np.zeros((3, 4, len(ball)), dtype=dtype)
        # Rows multiply P's (x, y, x^2 + y^2, 1): d1^2, the position along the shooting line
        # from its midpoint, and the distance across it.
        m[0, :2] = -2.0 * intercept.T
        m[0, 2] = 1.0
        m[0, 3] = ix * ix + iy * iy
        m[1, :2] = u.T
        m[1, 3] = -(bx * ux + by * uy) - half
        m[2, 0] = -uy
        m[2, 1] = ux
        m[2, 3] = bx * uy - by * ux
        return Prepared(m, half.astype(dtype))

    def p_matrix(self, p_xy, origin, dtype=np.float64):
        """P's points (A, 2) m as the rows (x, y, x^2 + y^2, 1) in units of k about origin."""
        inv = 1.0 / self.scale_m
        x = (p_xy[:, 0] - origin[0]) * inv
        y = (p_xy[:, 1] - origin[1]) * inv
        return np.stack([x, y, x * x + y * y, np.ones_like(x)], axis=1).astype(dtype)

    def outer_parts(self, p_rows, prepared):
        """(2, A, N): exp(-d1 / k) and exp(-d2 / k) for P's rows (from `p_matrix`) against every
        prepared target. Overwritten in place, so a fresh array each call."""
        q = np.matmul(p_rows[None, :, :], prepared.matrices)   # (3, A, N): d1^2, along, across
        d1, along, across = q[0], q[1], q[2]
        np.abs(d1, out=d1)              # round-off can leave -0.0-ish values near d1 = 0
        # Beyond either end of the segment the excess |along| - h adds to the distance across.
        np.abs(along, out=along)
        along -= prepared.half_length
        np.maximum(along, 0.0, out=along)
        along *= along
        across *= across
        across += along
        parts = q[::2]                  # views of d1 and across: (2, A, N)
        np.sqrt(parts, out=parts)
        np.negative(parts, out=parts)
        np.exp(parts, out=parts)
        return parts

    def pairwise_scaled(self, p, intercept, ball, goal):
        """(A, N) single payoffs J, float64, for P's points p (A, 2) against the intercepting
        points and ball points (N, 2) and the goal's centre (2,), all relative to one origin
        and divided by k: `outer_parts`' payoff in whole-array broadcasts, which for one
        step of the tree (A = N = 11) costs half as many numpy calls. Leading axes (games:
        p (..., A, 2), the targets (..., N, 2), goal (..., 2)) give (..., A, N), each game's
        the numbers it has alone."""
        return self.at_points_scaled(p[..., 0:1], p[..., 1:2], intercept, ball, goal)

    def at_points_scaled(self, px, py, intercept, ball, goal):
        """(A, N) single payoffs J, float64, for P at (px, py) (each broadcast to (A, N): one
        point per P path, or one per pair) against the intercepting points and ball points
        (N, 2) and the goal's centre (2,), all relative to one origin and divided by k.
        Leading axes as `pairwise_scaled`'s: px, py broadcast to (..., A, N)."""
        near, line = self.terms_at_points_scaled(px, py, intercept, ball, goal)
        w1, w2 = self.weights
        return w1 * near + w2 * line

    def terms_at_points_scaled(self, px, py, intercept, ball, goal):
        """(exp(-d1 / k), exp(-d2 / k)), each (A, N) float64: `at_points_scaled`'s two terms
        before their weights (a team takes each from its nearer pursuer)."""
        # Each target's numbers on an axis of their own, P's along the one before it.
        d1 = np.hypot(px - intercept[..., None, :, 0], py - intercept[..., None, :, 1])
        u, length = _shooting_lines(ball, goal)
        ux, uy = u[..., None, :, 0], u[..., None, :, 1]
        qx, qy = px - ball[..., None, :, 0], py - ball[..., None, :, 1]    # P from the ball
        along = qx * ux + qy * uy
        across = qx * uy - qy * ux
        beyond = np.maximum(np.maximum(-along, along - length[..., None, :]), 0.0)
        return np.exp(-d1), np.exp(-np.hypot(beyond, across))

    def outer(self, p_xy, targets, dtype=np.float64):
        """(A, N) single payoffs J for every P point (A, 2) against every target of `targets`."""
        origin = (float(p_xy[0, 0]), float(p_xy[0, 1])) if len(p_xy) else (0.0, 0.0)
        parts = self.outer_parts(self.p_matrix(p_xy, origin, dtype),
                                 self.prepare(targets, origin, dtype))
        w1, w2 = self.weights
        return w1 * parts[0] + w2 * parts[1]


def _shooting_lines(ball, goal):
    """(u, length): the unit direction (N, 2) and the length (N,) of each shooting line, from
    the ball points (N, 2) to the goal's centre (2,) (leading axes: ball (..., N, 2), goal
    (..., 2)). A ball on the goal's centre makes the segment a point: length 0 and u = (1, 0),
    where any unit direction gives the distance to that point."""
    u = np.asarray(goal)[..., None, :] - ball
    length = np.hypot(u[..., 0], u[..., 1])
    if length.all():
        u /= length[..., None]
    else:
        zero = length == 0.0
        u[zero] = (1.0, 0.0)
        u /= np.where(zero, 1.0, length)[..., None]
    return u, length
