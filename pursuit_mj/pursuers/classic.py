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

    def steps(self, timestep):
        """This cycle as steps (`pursuers.steps`), giving P's wheel angular velocities (2,)
        rad/s."""
        view, pose = yield from self.observe_steps(timestep)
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


# Not tuned: a metre out from the goal's centre lies on every shot at the 2 m mouth and well
# inside the field, so the guard blocks the line without standing on the goal line.
DEFAULT_GUARD_M = 1.0


class ClassicTeam(observer.ObservingPursuer):
    """The classic team contrast (`pursuers.make_team("classic")`): two pure-pursuit pursuers
    on one shared view, P0 on E's intercepting point (`PurePursuit.target`) and P1 on the
    shooting line, at the point guard_m (m) from the goal's centre on the segment from the
    ball (E's position while E dribbles) to that centre (half way along where the ball is
    nearer). Both steer by pure pursuit (gain_per_s, 1/s) at P's constant speed; (2, 2) wheel
    speeds, P0's then P1's. No legal form: the laws know no brake rule. Raises ValueError
    naming a bad argument."""

    name = "team_classic"
    learns = False

    def __init__(self, gain_per_s=4.0, guard_m=DEFAULT_GUARD_M, **kwargs):
        finite_number.check("ClassicTeam", "guard_m", guard_m, ">= 0", "m")
        super().__init__(**kwargs)
        law_kwargs = {key: kwargs[key] for key in ("speed_mps", "max_omega_rad_s")
                      if key in kwargs}
        self.law = PurePursuit(gain_per_s=gain_per_s, **law_kwargs)
        self.guard_m = float(guard_m)

    def _use_capture_zone(self, zone):
        self.law._use_capture_zone(zone)

    def targets(self, view):
        """((x, y) m, (vx, vy) m/s) of P0's target, E's intercepting point, and of P1's, the
        guard point on the shooting line (taken at rest)."""
        from pursuit_mj.game import scenario

        gx, gy = scenario.GOAL_CENTRE_XY_M
        bx, by = (float(view.evader[0]), float(view.evader[1])) if view.has_ball else (
            float(view.ball[0]), float(view.ball[1]))
        length = math.hypot(bx - gx, by - gy)
        out = min(self.guard_m, 0.5 * length)
        guard = ((gx + out * (bx - gx) / length, gy + out * (by - gy) / length) if length > 0
                 else (gx, gy))
        return self.law.target(view), (guard, (0.0, 0.0))

    def steps(self, timestep):
        """This cycle as steps (`pursuers.steps`), giving the (2, 2) wheel angular velocities
        (rad/s): P0's (left, right), then P1's."""
        from pursuit_mj.pursuers import team_pursuer

        observation = timestep.observation
        observer.check_observation(observation, team_pursuer.OBSERVATION_KEYS,
                                   who=f"the {self.name} team")
        first = bool(timestep.first())
        view = yield from self.observer.steps(
            {**observation, "pursuer_pose": observation["pursuer_0_pose"]}, first)
        wheels = []
        for i, (target_xy, target_velocity) in enumerate(self.targets(view)):
            pose = np.asarray(observation[f"pursuer_{i}_pose"], dtype=float)[:3]
            speed = float(observation[f"pursuer_{i}_velocity"][0])
            omega = self.law.steer(pose, speed, target_xy, target_velocity)
            wheels.append(self.wheels(omega))
        self.last_decision = team_pursuer.TeamDecision((-1, -1), -1, -1, float("nan"))
        return np.stack(wheels)
