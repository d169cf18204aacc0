"""Classic steering laws to set the predictive policies beside. Both aim at the intercepting
point, the centre of the capture zone (in front of a dribbling E; ahead of a shot ball along its
velocity), from P's filtered estimates, and steer with a continuous yaw rate within P's limit
(not P's 11 discrete actions).

- pure pursuit: omega = gain * (bearing of the target - P's heading);
- proportional navigation: omega = N * (rate of turn of the line of sight), N = 3 by default;
  where the target lies more than 90 degrees off P's heading the line of sight turns the wrong
  way for PN to catch it, so P steers by pure pursuit until it faces the target again.
"""

import math

import numpy as np

from pursuit_mj import finite_number
from pursuit_mj.game import capture_zone, pitch
from pursuit_mj.pursuers import observer


class _SteeringPursuer(observer.ObservingPursuer):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._zone = capture_zone.default()

    def _use_capture_zone(self, zone):
        self._zone = zone

    def target(self, view):
        """(x, y) m and (vx, vy) m/s of the intercepting point as P estimates it."""
        zone = self._zone
        ix, iy = zone.centre(*zone.placement(view.has_ball, view.evader, view.ball))
        if view.has_ball:
            x, y, theta, v, omega = (float(a) for a in view.evader[:5])
            # The point turns with E: its velocity is E's plus omega x (point - centre).
            vx = v * math.cos(theta) - omega * (iy - y)
            vy = v * math.sin(theta) + omega * (ix - x)
            return (float(ix), float(iy)), (vx, vy)
        return (float(ix), float(iy)), (float(view.ball[2]), float(view.ball[3]))

    def __call__(self, timestep):
        """P's wheel angular velocities (2,) rad/s for this TimeStep."""
        view, pose = self.observe(timestep)
        speed = float(np.asarray(timestep.observation.get("pursuer_velocity", [self.speed_mps]))[0])
        omega = self.steer(pose, speed, *self.target(view))
        self.last_decision = observer.Decision(-1, float(np.clip(omega, -self.max_omega_rad_s,
                                                                 self.max_omega_rad_s)),
                                               -1, -1, float("nan"))
        return self.wheels(omega)

    def _bearing_error(self, pose, target_xy):
        return float(pitch.wrap_angle(math.atan2(target_xy[1] - pose[1], target_xy[0] - pose[0])
                                      - pose[2]))


class PurePursuit(_SteeringPursuer):
    """Heads for the intercepting point: omega = gain_per_s * bearing error (rad), clipped."""

    name = "pure_pursuit"

    def __init__(self, gain_per_s=4.0, **kwargs):
        finite_number.check("PurePursuit", "gain_per_s", gain_per_s, "> 0", "1/s")
        super().__init__(**kwargs)
        self.gain_per_s = float(gain_per_s)

    def steer(self, pose, speed_mps, target_xy, target_velocity):
        del speed_mps, target_velocity
        return self.gain_per_s * self._bearing_error(pose, target_xy)


class ProportionalNavigation(_SteeringPursuer):
    """omega = N * d(line-of-sight angle)/dt, from the relative position and velocity of the
    intercepting point; pure pursuit (gain_per_s) while the target is behind P."""

    name = "proportional_navigation"

    def __init__(self, navigation_constant=3.0, gain_per_s=4.0, **kwargs):
        finite_number.check("ProportionalNavigation", "navigation_constant",
                            navigation_constant, "> 0")
        finite_number.check("ProportionalNavigation", "gain_per_s", gain_per_s, "> 0", "1/s")
        super().__init__(**kwargs)
        self.navigation_constant = float(navigation_constant)
        self.gain_per_s = float(gain_per_s)

    def steer(self, pose, speed_mps, target_xy, target_velocity):
        error = self._bearing_error(pose, target_xy)
        if abs(error) > 0.5 * math.pi:
            return self.gain_per_s * error
        rx, ry = target_xy[0] - pose[0], target_xy[1] - pose[1]
        vx = target_velocity[0] - speed_mps * math.cos(pose[2])
        vy = target_velocity[1] - speed_mps * math.sin(pose[2])
        range2 = rx * rx + ry * ry
        if range2 < 1e-12:
            return 0.0
        return self.navigation_constant * (rx * vy - ry * vx) / range2
