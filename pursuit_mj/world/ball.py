"""The ball's mechanics beyond MuJoCo's contacts: rolling resistance and the shot.

MuJoCo's rolling friction makes a sphere hop (PHYSICS-NOTES), so the ball is a condim-3 sphere and
rolling resistance is a force applied at its centre from our own step loop, opposite its
horizontal velocity, set again every physics step near the stop or in contact and every
HOLD_STEPS steps while the ball rolls freely (its direction cannot change in between). For a
ball that rolls without slipping a centre force F gives the deceleration
a = F / (m (1 + I / (m r^2))), so F = m (1 + I / (m r^2)) a, with m, I and r read from the model
(1.4 m a for the solid sphere MuJoCo makes). The force fades linearly to zero below a small speed
so that a resting ball stays at rest instead of being pushed back and forth.
"""

import math

import mujoco
import numpy as np

from pursuit_mj import finite_number

# The ball after a shot (the paper's): it leaves at SHOT_SPEED_MPS along the shooter's heading
# and decelerates at DECELERATION_MPS2 (about 6.25 m in about 2.5 s). The game's rules read
# them through `pursuit_mj.game.scenario`.
SHOT_SPEED_MPS = 5.0
DECELERATION_MPS2 = 2.0
FADE_SPEED_MPS = 0.05
# The force is recomputed every HOLD_STEPS physics steps while the ball is fast enough that its
# direction and the force's cannot change meaningfully in between (straight rolling: it does not
# change at all), and every step near the stop and in contact with anything but the floor.
HOLD_STEPS = 5


class RollingResistance:
    """A Coulomb-like resistance that slows a free, rolling ball at `deceleration_mps2`."""

    def __init__(self, model, deceleration_mps2=DECELERATION_MPS2,
                 fade_speed_mps=FADE_SPEED_MPS, body="ball"):
        finite_number.check("RollingResistance", "deceleration_mps2", deceleration_mps2, ">= 0")
        finite_number.check("RollingResistance", "fade_speed_mps", fade_speed_mps, "> 0")
        body_id = model.body(body).id
        mass = float(model.body_mass[body_id])
        radius = float(model.geom(body).size[0])
        inertia = float(model.body_inertia[body_id][0])
        self.deceleration_mps2 = float(deceleration_mps2)
        self.fade_speed_mps = float(fade_speed_mps)
        self.force_n = mass * (1.0 + inertia / (mass * radius * radius)) * self.deceleration_mps2
        self.body_id = body_id
        self.dof = int(model.jnt_dofadr[model.body_jntadr[body_id]])

    def apply(self, data):
        """Sets the ball's applied force (world frame, N) for the next physics step; returns
        the ball's horizontal speed in m/s."""
        vx = data.qvel[self.dof]
        vy = data.qvel[self.dof + 1]
        speed = math.hypot(vx, vy)
        force = data.xfrc_applied[self.body_id]
        if speed == 0.0:
            force[0] = force[1] = 0.0
            return speed
        scale = self.force_n * min(1.0, speed / self.fade_speed_mps) / speed
        force[0] = -scale * vx
        force[1] = -scale * vy
        return speed

    def apply_rows(self, qvel, xfrc_applied, rows):
        """`apply` for the balls of many simulations at once: `qvel` (n, nv) and `xfrc_applied`
        (n, nbody, 6) are their MjData fields stacked (a `mujoco.batch.Batch`'s views), `rows`
        the indices of those to set; returns their horizontal speeds in m/s, (len(rows),).
        Bit-identical to `apply` row by row."""
        velocity = qvel[rows, self.dof:self.dof + 2]
        # math.hypot, not np.hypot: the two differ in the last bit for some velocities.
        speed = np.fromiter(map(math.hypot, velocity[:, 0].tolist(), velocity[:, 1].tolist()),
                            dtype=float, count=len(rows))
        stopped = speed == 0.0
        divisor = np.where(stopped, 1.0, speed)
        scale = self.force_n * np.minimum(1.0, divisor / self.fade_speed_mps) / divisor
        force = -scale[:, None] * velocity
        force[stopped] = 0.0
        xfrc_applied[rows, self.body_id, :2] = force
        return speed

    def hold_margin_mps(self, timestep_s):
        """The speed in m/s below which the force is set again every step (`hold_steps`)."""
        return self.fade_speed_mps + 2.0 * self.deceleration_mps2 * HOLD_STEPS * timestep_s

    def hold_steps(self, speed_mps, timestep_s, touching):
        """How many physics steps the force just set may be held: HOLD_STEPS while the ball
        rolls freely well above the fade speed, else 1."""
        return 1 if touching or speed_mps < self.hold_margin_mps(timestep_s) else HOLD_STEPS

    def clear(self, data):
        """Takes the force off (a held ball needs none)."""
        force = data.xfrc_applied[self.body_id]
        if force[0] or force[1]:
            force[:] = 0.0


    def clear_rows(self, xfrc_applied, rows):
        """`clear` for the balls of many simulations at once (`apply_rows` says how)."""
        force = xfrc_applied[rows, self.body_id]
        pushed = rows[(force[:, 0] != 0.0) | (force[:, 1] != 0.0)]
        xfrc_applied[pushed, self.body_id] = 0.0


def rolling_spin(model, velocity_xyz, ball_quat, body="ball"):
    """The ball's angular velocity, in its own frame (how a free joint stores it), that makes it
    roll without slipping at linear velocity `velocity_xyz` m/s: omega = R^T (z x v) / r."""
    radius = float(model.geom(body).size[0])
    vx, vy = velocity_xyz[0], velocity_xyz[1]
    omega_world = np.array([-vy, vx, 0.0]) / radius
    rotation = np.empty(9)
    mujoco.mju_quat2Mat(rotation, np.asarray(ball_quat, dtype=float))
    return rotation.reshape(3, 3).T @ omega_world
