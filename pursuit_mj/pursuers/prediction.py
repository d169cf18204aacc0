"""States prediction (paper, section 2.2): every player holds one action for a step of T seconds;
k steps give the states of every action sequence at T, 2T, ..., kT. Vectorized: one numpy pass
per depth, none per action or sequence.

Sequences are numbered in base n (n actions), the first action the most significant digit: at
depth d, sequence s = ((a1 * n + a2) * n + ...) + ad, so the children of s are s * n + 0..n-1.

- P predicts itself as a unicycle at its constant speed with omega = its action, integrated
  exactly along the arc (no Euler steps).
- P predicts E the same way, with E's virtual actions and the scenario's constant
  EVADER_SPEED_MPS (P does not estimate E's speed: both robots drive at a settled constant).
- After a shot E is the ball: a straight line from the ball filter's estimate, decelerating at
  BALL_DECELERATION_MPS2 until it stops.
"""

import numpy as np

from pursuit_mj.game import pitch, scenario
from pursuit_mj.world import robot


def unicycle(x, y, theta, speed_mps, omega_rad_s, duration_s):
    """(x m, y m, theta rad) after driving at speed_mps with yaw rate omega_rad_s for duration_s
    from (x, y, theta): the world's exact arc (`robot.unicycle`), theta wrapped to [-pi, pi).
    Broadcasts."""
    x, y, theta = robot.unicycle(x, y, theta, speed_mps, omega_rad_s, duration_s)
    return x, y, pitch.wrap_angle(theta)


def rollout(pose, speed_mps, actions_per_depth, step_s):
    """States after each depth for every action sequence.

    pose: start (x m, y m, theta rad); actions_per_depth: one 1-D array of yaw rates (rad/s) per
    depth (they may differ, e.g. a known first action); step_s: T. Returns a list, one (N_d, 3)
    array per depth d = 1..k, N_d the product of the first d action counts.
    """
    states = np.asarray(pose, dtype=float).reshape(1, 3)
    out = []
    for actions in actions_per_depth:   # depths, not actions: k <= 4 passes
        actions = np.asarray(actions, dtype=float).ravel()
        x, y, t = (c[:, None] for c in states.T)
        nx, ny, nt = unicycle(x, y, t, speed_mps, actions[None, :], step_s)
        states = np.stack([nx.ravel(), ny.ravel(), nt.ravel()], axis=1)
        out.append(states)
    return out


def to_world(pose, local_states):
    """States given in the frame of `pose` (x m, y m, theta rad) moved to the world frame."""
    x0, y0, t0 = (float(v) for v in pose[:3])
    c, s = np.cos(t0), np.sin(t0)
    lx, ly, lt = local_states[:, 0], local_states[:, 1], local_states[:, 2]
    return np.stack([x0 + c * lx - s * ly, y0 + s * lx + c * ly, pitch.wrap_angle(t0 + lt)],
                    axis=1)


def point_ahead(states, offset_m):
    """(N, 2) points offset_m ahead of each state (x, y, theta) along its heading."""
    return np.stack([states[:, 0] + offset_m * np.cos(states[:, 2]),
                     states[:, 1] + offset_m * np.sin(states[:, 2])], axis=1)


class Tree:
    """One player's states for every sequence, worked out once at the origin (the shape of the
    tree does not depend on where the player is) and moved to a pose each cycle."""

    def __init__(self, speed_mps, actions_per_depth, step_s):
        self.speed_mps = float(speed_mps)
        self.step_s = float(step_s)
        self.branching = tuple(int(np.size(a)) for a in actions_per_depth)
        self.local = rollout((0.0, 0.0, 0.0), speed_mps, actions_per_depth, step_s)

    @property
    def depth(self):
        return len(self.local)

    def at(self, pose):
        """The list of (N_d, 3) world states, d = 1..k, of the tree started at `pose`."""
        return [to_world(pose, s) for s in self.local]


def ball_path(ball_state, times_s, deceleration_mps2=scenario.BALL_DECELERATION_MPS2):
    """(len(times), 3) ball states (x m, y m, direction of travel rad) at times_s after
    `ball_state` (x m, y m, vx m/s, vy m/s): a straight line at constant deceleration, at rest
    from speed / deceleration on. A ball at rest keeps direction 0."""
    x, y, vx, vy = (float(v) for v in ball_state[:4])
    t = np.asarray(times_s, dtype=float)
    speed = np.hypot(vx, vy)
    heading = np.arctan2(vy, vx) if speed > 0.0 else 0.0
    if deceleration_mps2 > 0.0:
        t_stop = speed / deceleration_mps2
        tc = np.minimum(t, t_stop)
    else:
        tc = t
    travelled = speed * tc - 0.5 * deceleration_mps2 * tc * tc
    return np.stack([x + travelled * np.cos(heading), y + travelled * np.sin(heading),
                     np.full_like(t, heading)], axis=1)
