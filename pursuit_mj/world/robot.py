"""The differential-drive robot's geometry, read from the compiled model, and (v, omega) <-> wheels.

One source of truth: the wheel radius, the track and the front face are what `models/` defines.
Body velocity (v m/s forward, omega rad/s yaw, counter-clockwise positive) and wheel angular
velocities (left, right) in rad/s relate through

    left = (v - omega * track / 2) / radius,   right = (v + omega * track / 2) / radius.
"""

import dataclasses
import functools
import math

import numpy as np

from pursuit_mj.world import scene


@dataclasses.dataclass(frozen=True)
class RobotGeometry:
    """What the game needs of one robot's model, in metres and rad/s."""

    wheel_radius_m: float
    track_m: float                  # distance between the two wheel contact points
    front_face_m: float             # from the robot's centre to its front face, along its heading
    half_width_m: float             # half the footprint's width
    dribbler_offset_m: float        # from the centre to a held ball's centre, along the heading
    max_wheel_speed_rad_s: float    # the actuators' ctrlrange

    @classmethod
    def from_model(cls, model, robot="pursuer"):
        """Reads the geometry of `robot` (one of `scene.robot_names(model)`) from a compiled
        scene model."""
        names = scene.robot_names(model)
        if robot not in names:
            raise ValueError(f"robot must be one of this scene's robots {names}, got {robot!r}")
        left = model.body(f"{robot}_left_wheel")
        right = model.body(f"{robot}_right_wheel")
        shell = model.geom(f"{robot}_shell")
        ctrl = model.actuator(f"{robot}_left_wheel").ctrlrange
        return cls(
            wheel_radius_m=float(model.geom(f"{robot}_left_wheel").size[0]),
            track_m=float(abs(left.pos[1] - right.pos[1])),
            front_face_m=float(shell.pos[0] + shell.size[0]),
            half_width_m=float(shell.size[1]),
            dribbler_offset_m=float(model.site(f"{robot}_dribbler").pos[0]),
            max_wheel_speed_rad_s=float(min(abs(ctrl[0]), abs(ctrl[1]))),
        )

    def wheel_speeds(self, v, omega):
        """(left, right) wheel angular velocities in rad/s for forward speed v m/s and yaw rate
        omega rad/s. Works elementwise on arrays."""
        half = 0.5 * self.track_m * omega
        return (v - half) / self.wheel_radius_m, (v + half) / self.wheel_radius_m

    def body_velocity(self, left, right):
        """(v m/s, omega rad/s) for wheel angular velocities (left, right) in rad/s."""
        v = 0.5 * self.wheel_radius_m * (left + right)
        omega = self.wheel_radius_m * (right - left) / self.track_m
        return v, omega


def wheel_pair(wheels, what):
    """(left, right) as floats from a wheel command of shape (2,); raises ValueError naming
    `what` if the shape is wrong or a value is NaN or infinite."""
    if type(wheels) is np.ndarray and wheels.shape == (2,) or type(wheels) is tuple and len(
            wheels) == 2:     # the usual calls, every control cycle
        left, right = float(wheels[0]), float(wheels[1])
        if math.isfinite(left) and math.isfinite(right):
            return left, right
    shape = np.shape(wheels)
    if shape != (2,):
        raise ValueError(f"{what} must have shape (2,): (left, right) wheel angular velocities "
                         f"in rad/s; got shape {shape}: {wheels!r}")
    left, right = float(wheels[0]), float(wheels[1])
    if not (math.isfinite(left) and math.isfinite(right)):
        raise ValueError(f"{what} must be finite, got {wheels!r}")
    return left, right


@functools.lru_cache(maxsize=None)
def default_geometry(robot="pursuer"):
    """The geometry of `robot` in the intercept scene (`models/scene.xml`): 'pursuer' and
    'evader' of the 1-v-1, or any robot of the largest team scene ('pursuer_0' ...)."""
    pursuers = 1 if robot in scene.ROBOT_NAMES else scene.MAX_PURSUERS
    return RobotGeometry.from_model(scene.scene_model(pursuers), robot)


def unicycle(x, y, theta, speed_mps, omega_rad_s, duration_s):
    """(x m, y m, theta rad) after driving at speed_mps with yaw rate omega_rad_s for duration_s
    from (x, y, theta): the exact arc, straight where omega = 0. Broadcasts; theta is not
    wrapped (theta + omega * duration)."""
    half = 0.5 * np.asarray(omega_rad_s) * duration_s
    # Chord of the arc: v t sin(w t / 2) / (w t / 2), along the mean heading (np.sinc is
    # sin(pi u) / (pi u), so it is exact and finite at omega = 0).
    chord = speed_mps * duration_s * np.sinc(half / np.pi)
    mid = theta + half
    return x + chord * np.cos(mid), y + chord * np.sin(mid), theta + 2.0 * half
