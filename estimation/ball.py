"""The rolling ball's motion model: straight line, constant deceleration, then at rest.

State (x m, y m, vx m/s, vy m/s). The deceleration (m/s²) is the game's, so it is a required
argument here (the game package owns the number).
"""

import math

import numpy as np

# Constant-velocity transition and the position measurement; the deceleration enters as a known
# input computed from the estimate (see `fx`).
def transition(dt):
    """Gives the constant-velocity transition F (4, 4) for dt seconds."""
    F = np.eye(4)
    F[0, 2] = F[1, 3] = dt
    return F


H = np.hstack([np.eye(2), np.zeros((2, 2))])


def fx(state, dt, deceleration_mps2):
    """Gives the ball state (4,) after dt seconds: it slows at deceleration_mps2 along its
    velocity and stays where it stops."""
    x, y, vx, vy = np.ravel(state).tolist()
    speed = math.hypot(vx, vy)
    if speed == 0.0:
        return np.array([x, y, 0.0, 0.0])
    ux, uy = vx / speed, vy / speed
    t_stop = speed / deceleration_mps2 if deceleration_mps2 > 0 else math.inf
    if dt >= t_stop:
        travel, speed1 = 0.5 * speed * t_stop, 0.0
    else:
        travel, speed1 = speed * dt - 0.5 * deceleration_mps2 * dt * dt, speed - deceleration_mps2 * dt
    return np.array([x + travel * ux, y + travel * uy, speed1 * ux, speed1 * uy])


def process_noise(dt, sigma_accel_mps2):
    """Gives Q (4, 4) for white acceleration noise sigma_accel_mps2 held over dt, on each axis."""
    q = sigma_accel_mps2 ** 2
    a, b, c = dt ** 4 / 4.0, dt ** 3 / 2.0, dt ** 2
    Q = np.zeros((4, 4))
    for i in (0, 1):
        Q[i, i], Q[i, i + 2], Q[i + 2, i], Q[i + 2, i + 2] = a * q, b * q, b * q, c * q
    return Q
