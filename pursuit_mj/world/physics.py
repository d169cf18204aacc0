"""The intercept scene's physics: dm_control's `mujoco.Physics` with named read-outs of the game's
state, the wheel commands, the ball's rolling resistance, the dribble and the shot.

Physics answers questions about the state and carries out mechanical operations; the task owns
the game (who wins, when it ends, what E decides). Units: m, s, rad, rad/s for wheels.

A scene holds one evader, `evader`, and one to four pursuers (`Physics.load(pursuers=n)`):
`pursuer` in the 1-v-1 scene, `pursuer_0` ... `pursuer_{n-1}` in a team's (`scene` says where they
start). Every robot read-out and command takes any of `robot_names`; contact is watched for each
pair of `robot_pairs`: each pursuer with E, then each two pursuers.
"""

import math

import mujoco
import numpy as np
from dm_control import mujoco as dm_mujoco

from pursuit_mj.world import ball, graphics, robot, scene


class Physics(dm_mujoco.Physics):
    """Physics of `models/scene.xml`, or of its team form, built with `Physics.load()`.

    `robot_names` (pursuers, then 'evader') and `pursuer_names` are tuples read from the model;
    `robot_pairs` are the pairs (first, second) whose contact is sensed: (pursuer, 'evader') for
    each pursuer, then (pursuer_i, pursuer_j) for i < j."""

    ball_deceleration_mps2 = ball.DECELERATION_MPS2
    # Called with this physics after every physics step when set (video frames between control
    # cycles); None keeps stepping in one call.
    substep_observer = None
    # When True, `step` records each physics step with contact of each pair in `pair_contacts`
    # (the first pursuer's with E also in `robot_contacts`: the referee's foul rules), read from
    # the sensors' histories after stepping.
    watch_robot_contact = False

    @classmethod
    def load(cls, path=scene.SCENE_XML, ball_deceleration_mps2=ball.DECELERATION_MPS2,
             pursuers=1):
        """The scene at `path` with `pursuers` pursuers (1, the 1-v-1 file as it is, to
        scene.MAX_PURSUERS: `scene.load_model`), compiled; raises scene.ModelError naming a
        missing or bad file, ValueError a `pursuers` out of range."""
        model = scene.load_model(path, pursuers)
        physics = cls.from_model(dm_mujoco.wrapper.MjModel(model))
        physics.set_ball_deceleration(ball_deceleration_mps2)
        return physics

    def _make_rendering_contexts(self):
        # GL is loaded with the first frame, not on import (world.graphics says why).
        graphics.load()
        super()._make_rendering_contexts()

    def _reload_from_data(self, data):
        super()._reload_from_data(data)
        model = self.model.ptr
        self.robot_names = names = scene.robot_names(model)
        self.pursuer_names = pursuers = names[:-1]
        if not pursuers or names[-1] != scene.EVADER:
            raise scene.ModelError(f"a scene needs one or more pursuers and the robot "
                                   f"{scene.EVADER!r}; this one has the robots {names}")
        first = pursuers[0]
        self.robot_pairs = tuple((name, scene.EVADER) for name in pursuers) + tuple(
            (a, b) for i, a in enumerate(pursuers) for b in pursuers[i + 1:])
        self._geometry = {name: robot.RobotGeometry.from_model(model, name) for name in names}
        self._robots = {name: _RobotIndex(model, name) for name in names}
        self._ball_body = model.body("ball").id
        self._ball_qpos = int(model.jnt_qposadr[model.joint("ball_root").id])
        self._ball_dof = int(model.jnt_dofadr[model.joint("ball_root").id])
        self._ball_geom = model.geom("ball").id
        self._ball_radius_m = float(model.geom("ball").size[0])
        self._dribble_eq = model.equality("dribble").id
        self._dribbler_site = model.site("evader_dribbler").id
        self._resistance = ball.RollingResistance(model, self.ball_deceleration_mps2)
        # Views onto MjData's arrays (they stay valid for this data): the read-outs below run
        # several times per control cycle, and the named wrapper's attribute access is slow.
        self._qpos = data.ptr.qpos
        self._qvel = data.ptr.qvel
        self._ctrl = data.ptr.ctrl
        self._eq_active = data.ptr.eq_active
        self._sensordata = data.ptr.sensordata
        self._ball_sensors = {name: _sensor_address(model, f"{name}_ball_contact")
                              for name in pursuers}
        self._pair_sensors = {pair: _sensor_address(model, f"{pair[0]}_{pair[1]}_contact")
                              for pair in self.robot_pairs}
        # robots_touching: the one P-E sensor of the 1-v-1 (read every cycle), or all of them.
        evader_sensors = [self._pair_sensors[name, scene.EVADER] for name in pursuers]
        self._robots_sensor = evader_sensors[0] if len(pursuers) == 1 else None
        self._evader_sensors = np.array(evader_sensors)
        self._ball_touch_sensor = int(model.sensor_adr[model.sensor("ball_contact").id])
        # Each robot's colliding geoms and their contact masks as the model defines them
        # (`set_robots_collide`).
        colliding = (model.geom_contype != 0) | (model.geom_conaffinity != 0)
        self._robot_geoms = {name: index.geoms[colliding[index.geoms]]
                             for name, index in self._robots.items()}
        self._robot_masks = {name: (model.geom_contype[g].copy(), model.geom_conaffinity[g].copy())
                             for name, g in self._robot_geoms.items()}
        in_robot = np.zeros(model.ngeom, dtype=bool)
        for index in self._robots.values():
            in_robot[index.geoms] = True
        self._scene_geoms = np.flatnonzero(colliding & ~in_robot)
        # The histories MuJoCo keeps of each pair's contact sensor and of the robots' positions
        # and velocities (models/scene.xml): the last `_history_steps` physics steps of each.
        self._history = history = data.ptr.history
        centres = {name: (_SensorHistory(model, f"{name}_centre"),
                          _SensorHistory(model, f"{name}_centre_velocity")) for name in names}
        contacts = {pair: _SensorHistory(model, f"{pair[0]}_{pair[1]}_contact")
                    for pair in self.robot_pairs}
        self._history_steps = samples = contacts[first, scene.EVADER].samples
        if any(h.samples != samples for h in (*contacts.values(), *sum(centres.values(), ()))):
            raise scene.ModelError("the robots' contact sensors and their centre sensors must "
                                   "keep the same number of samples (nsample)")
        # (time s, first's closing speed, second's closing speed) of each watched step with
        # contact of each pair; robot_contacts is the first pursuer's with E.
        self.pair_contacts = {pair: [] for pair in self.robot_pairs}
        self.robot_contacts = self.pair_contacts[first, scene.EVADER]
        # For each pair, views onto the histories (valid for this data): (contact, first's and
        # second's positions, first's and second's velocities, times, cursor, the pair's list);
        # and, for each cursor, the samples in the order they were taken: the read runs every
        # control cycle.
        self._contact_watches = tuple(
            (sensor.values(history)[:, 0], centres[a][0].values(history),
             centres[b][0].values(history), centres[a][1].values(history),
             centres[b][1].values(history), sensor.times(history), sensor.cursor,
             self.pair_contacts[a, b]) for (a, b), sensor in contacts.items())
        self._contact_order = (np.arange(samples)[:, None] + 1 + np.arange(samples)) % samples
        self._pursuer_qpos, self._pursuer_dof = self._robots[first].qpos, self._robots[first].dof
        self._evader_qpos, self._evader_dof = self._robots[scene.EVADER].qpos, self._robots[
            scene.EVADER].dof

    def set_ball_deceleration(self, deceleration_mps2):
        """Sets the free ball's rolling deceleration in m/s^2 (the paper's 2 by default)."""
        self.ball_deceleration_mps2 = float(deceleration_mps2)
        self._resistance = ball.RollingResistance(self.model.ptr, self.ball_deceleration_mps2)

    def set_robots_collide(self, collide=True):
        """Whether the robots' bodies collide: True, the game (the model's own contact masks);
        False, a what-if in which they all pass through each other, so that E's body does what
        E commands however close P comes. Either way each robot collides with the floor and the
        ball: passing through, the colliding geoms of the robot at index k of `robot_names`
        carry contype 2 << k (P's 2 and E's 4 in the 1-v-1), all with conaffinity 1, which every
        other colliding geom's contype and conaffinity must contain (MuJoCo's default, 1, as in
        this scene); ValueError names a geom that does not."""
        model = self.model.ptr
        if not collide:
            others = self._scene_geoms
            bad = others[((model.geom_contype[others] & 1) == 0)
                         | ((model.geom_conaffinity[others] & 1) == 0)]
            if bad.size:
                raise ValueError(f"geom {model.geom(int(bad[0])).name!r} does not collide on "
                                 "contact bit 1: the robots could not pass through each other "
                                 "and still touch it")
        for index, name in enumerate(self.robot_names):
            bit = 2 << index
            geoms, (contype, conaffinity) = self._robot_geoms[name], self._robot_masks[name]
            model.geom_contype[geoms] = contype if collide else bit
            model.geom_conaffinity[geoms] = conaffinity if collide else 1

    # Stepping -------------------------------------------------------------------------------

    def step(self, nstep=1):
        """Advances `nstep` physics steps. A free ball's rolling resistance is set again every
        few steps (`ball.RollingResistance.hold_steps`); a `substep_observer`, if set, sees every
        step, on the same schedule, so that a recorded game is the game unrecorded. While
        `watch_robot_contact` is set, the steps with contact of each pair are added to its list
        in `pair_contacts` (the first pursuer's with E is `robot_contacts`; more than the
        sensors' history of steps at once are stepped in parts that fit it)."""
        model, data = self.model.ptr, self.data.ptr
        observer = self.substep_observer
        held = self.dribbling  # only the task's operations, between control cycles, change it
        if self.watch_robot_contact and nstep > self._history_steps:
            for start in range(0, nstep, self._history_steps):   # each within the histories
                self.step(min(self._history_steps, nstep - start))
            return
        with self.check_invalid_state():
            if held:
                self._resistance.clear(data)
            remaining, hold = nstep, 0
            while remaining > 0:
                if held:
                    hold = remaining
                elif hold == 0:
                    speed = self._resistance.apply(data)
                    hold = min(remaining, self._resistance.hold_steps(
                        speed, model.opt.timestep,
                        self._sensordata[self._ball_touch_sensor] > 1.0))
                steps = 1 if observer is not None else hold
                mujoco.mj_step(model, data, steps)
                remaining -= steps
                hold -= steps
                if observer is not None:
                    observer(self)
        if self.watch_robot_contact:
            self._record_robot_contacts(nstep)

    def _record_robot_contacts(self, nstep):
        """Appends to each pair's list in `pair_contacts` (P-E's is `robot_contacts`) each of the
        last `nstep` physics steps in which the pair touched: (time s, the first's closing
        speed, the second's closing speed), the state at the step's start, as MuJoCo's sensors
        saw it (`robot_closing_speeds` for the definition). Numpy on the sensors' histories
        (about 10 us a cycle with contact, 1 us without, per pair), nothing per step."""
        history = self._history
        for contact, p_pos, e_pos, p_vel, e_vel, times, cursor, found in self._contact_watches:
            if not contact.any():               # the usual cycle: no contact in the histories
                continue
            steps = self._contact_order[int(history[cursor])][-nstep:]
            steps = steps[contact[steps] > 0.0]
            if steps.size == 0:
                continue
            dx, dy = e_pos[:, 0] - p_pos[:, 0], e_pos[:, 1] - p_pos[:, 1]
            distance = np.hypot(dx, dy)
            distance[distance == 0.0] = np.inf  # coincident centres: no line, no closing
            p_closing = (p_vel[:, 0] * dx + p_vel[:, 1] * dy) / distance
            e_closing = -(e_vel[:, 0] * dx + e_vel[:, 1] * dy) / distance
            found.extend(zip(times[steps].tolist(), p_closing[steps].tolist(),
                             e_closing[steps].tolist()))

    # Read-outs ------------------------------------------------------------------------------

    def pose(self, name):
        """(x m, y m, theta rad) of robot `name` (one of `robot_names`); theta is the yaw.
        Read from the free joint's qpos, so it is current right after a step."""
        q = self._robot(name).qpos
        x, y, _, w, qx, qy, qz = self._qpos[q:q + 7]
        theta = math.atan2(2.0 * (w * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        return float(x), float(y), theta

    def body_velocity(self, name):
        """(v m/s, omega rad/s) of robot `name`: speed along its heading and yaw rate, from the
        free joint's velocity (linear in the world frame, angular in the body frame)."""
        index = self._robot(name)
        _, _, theta = self.pose(name)
        vx, vy, _, _, _, wz = self._qvel[index.dof:index.dof + 6]
        return float(vx * math.cos(theta) + vy * math.sin(theta)), float(wz)

    def robot_state(self, name):
        """(x, y, theta, v, omega) of robot `name` in one read: pose and body velocity."""
        index = self._robot(name)
        q, d = index.qpos, index.dof
        x, y, _, w, qx, qy, qz = self._qpos[q:q + 7].tolist()
        vx, vy, _, _, _, wz = self._qvel[d:d + 6].tolist()
        theta = math.atan2(2.0 * (w * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        return x, y, theta, vx * math.cos(theta) + vy * math.sin(theta), wz

    def ball_state(self):
        """(x m, y m, vx m/s, vy m/s) of the ball's centre."""
        q, d = self._ball_qpos, self._ball_dof
        qpos, qvel = self._qpos, self._qvel
        return float(qpos[q]), float(qpos[q + 1]), float(qvel[d]), float(qvel[d + 1])

    def ball_height(self):
        """Height of the ball's centre above the floor, m."""
        return float(self.data.qpos[self._ball_qpos + 2])

    @property
    def ball_radius_m(self):
        return self._ball_radius_m

    def geometry(self, name):
        """The `robot.RobotGeometry` of robot `name`, read from this model."""
        self._robot(name)
        return self._geometry[name]

    def tilt(self, name):
        """Angle in rad between robot `name`'s up axis and the world's vertical."""
        q = self._robot(name).qpos
        _, qx, qy, _ = self.data.qpos[q + 3:q + 7]
        zz = 1.0 - 2.0 * (qx * qx + qy * qy)
        return math.acos(max(-1.0, min(1.0, zz)))

    def touching_ball(self, name):
        """True if any geom of robot `name` is in contact with the ball."""
        sensor = self._ball_sensors.get(name)
        if sensor is not None:  # a pursuer, asked every cycle: the scene's contact sensor
            return self._sensordata[sensor] > 0.0
        data = self.data.ptr
        pairs = data.contact.geom[:data.ncon]
        with_ball = pairs[(pairs == self._ball_geom).any(axis=1)]
        return bool(np.isin(with_ball, self._robot(name).geoms).any())

    def robots_touching(self):
        """True if any geom of a pursuer is in contact with any geom of E (a push, not a
        capture); in the 1-v-1, P's contact with E."""
        if self._robots_sensor is not None:     # the 1-v-1 asks this every cycle
            return self._sensordata[self._robots_sensor] > 0.0
        return bool((self._sensordata[self._evader_sensors] > 0.0).any())

    def pair_touching(self, first, second):
        """True if any geom of robot `first` is in contact with any geom of robot `second`, from
        the pair's contact sensor (either order of a pair in `robot_pairs`)."""
        return bool(self._sensordata[self._pair_sensor(first, second)] > 0.0)

    def robot_closing_speeds(self, first=None, second=None):
        """(first's, second's) closing speed in m/s: each robot's velocity component along the
        line from its centre to the other's (positive: moving toward the other). By default
        first is the first pursuer (P in the 1-v-1) and second is E."""
        qpos, qvel = self._qpos, self._qvel
        p, e = self._pursuer_qpos, self._evader_qpos
        pd, ed = self._pursuer_dof, self._evader_dof
        if first is not None or second is not None:
            one = self._robot(self.pursuer_names[0] if first is None else first)
            other = self._robot(scene.EVADER if second is None else second)
            (p, pd), (e, ed) = (one.qpos, one.dof), (other.qpos, other.dof)
        dx, dy = float(qpos[e] - qpos[p]), float(qpos[e + 1] - qpos[p + 1])
        distance = math.hypot(dx, dy)
        if distance == 0.0:
            return 0.0, 0.0
        dx, dy = dx / distance, dy / distance
        return (float(qvel[pd] * dx + qvel[pd + 1] * dy),
                float(-qvel[ed] * dx - qvel[ed + 1] * dy))

    # Wheels ---------------------------------------------------------------------------------

    def wheel_speeds(self, v, omega, robot=None):
        """(left, right) wheel angular velocities in rad/s that drive robot `robot` (by default
        the first pursuer, P in the 1-v-1) at forward speed v m/s and yaw rate omega rad/s.
        Raises ValueError if (v, omega) is not finite or needs a wheel speed beyond the
        actuators' ctrlrange."""
        robot = self.pursuer_names[0] if robot is None else robot
        geometry = self.geometry(robot)
        if not (math.isfinite(v) and math.isfinite(omega)):
            raise ValueError(f"(v, omega) must be finite, got ({v!r}, {omega!r})")
        left, right = geometry.wheel_speeds(v, omega)
        limit = geometry.max_wheel_speed_rad_s
        if max(abs(left), abs(right)) > limit:
            raise ValueError(
                f"(v, omega) = ({v}, {omega}) needs wheel speeds ({float(left):.3f}, "
                f"{float(right):.3f}) rad/s, beyond robot {robot!r}'s wheel limit of "
                f"{limit} rad/s (|v| + |omega| * track / 2 <= {limit * geometry.wheel_radius_m:.3f}"
                f" m/s with track {geometry.track_m} m)")
        return float(left), float(right)

    def set_wheel_speeds(self, name, wheels):
        """Commands robot `name`'s wheels: `wheels` = (left, right) rad/s. A finite command beyond
        the actuators' ctrlrange is clipped to it, as MuJoCo clips controls; a command of the wrong
        shape, or with NaN or infinity, raises ValueError naming the value."""
        left, right = robot.wheel_pair(wheels, f"wheel command for {name!r}")
        (left_id, right_id), (left_low, right_low), (left_high, right_high) = self._robot(
            name).ctrl_bounds
        ctrl = self._ctrl
        ctrl[left_id] = min(max(left, left_low), left_high)
        ctrl[right_id] = min(max(right, right_low), right_high)

    # Placing --------------------------------------------------------------------------------

    def set_pose(self, name, x, y, theta):
        """Places robot `name` at rest at (x m, y m) with heading theta rad, wheels on the floor."""
        index = self._robot(name)
        qpos, qvel = self.data.qpos, self.data.qvel
        qpos[index.qpos:index.qpos + 7] = (x, y, 0.0, math.cos(theta / 2), 0.0, 0.0,
                                           math.sin(theta / 2))
        qvel[index.dof:index.dof + 6] = 0.0
        qvel[index.wheel_dofs] = 0.0

    def set_ball(self, x, y, vx=0.0, vy=0.0):
        """Places the ball on the floor at (x, y) m, rolling without slip at (vx, vy) m/s."""
        q, d = self._ball_qpos, self._ball_dof
        qpos, qvel = self.data.qpos, self.data.qvel
        qpos[q:q + 3] = (x, y, self._ball_radius_m)
        qpos[q + 3:q + 7] = (1.0, 0.0, 0.0, 0.0)
        qvel[d:d + 3] = (vx, vy, 0.0)
        qvel[d + 3:d + 6] = ball.rolling_spin(self.model.ptr, (vx, vy, 0.0), qpos[q + 3:q + 7])

    # Dribble and shot -----------------------------------------------------------------------

    @property
    def dribbling(self):
        """True while E's dribbler holds the ball."""
        return bool(self._eq_active[self._dribble_eq])

    def dribble_point(self):
        """(x, y) in m of E's dribbler, where a held ball's centre sits (from E's current pose)."""
        x, y, theta = self.pose("evader")
        offset = self._geometry["evader"].dribbler_offset_m
        return x + offset * math.cos(theta), y + offset * math.sin(theta)

    def start_dribble(self):
        """Puts the ball at E's dribbler, moving with E, and holds it there."""
        mujoco.mj_forward(self.model.ptr, self.data.ptr)
        point = self.data.site_xpos[self._dribbler_site]
        site_vel = np.zeros(6)
        mujoco.mj_objectVelocity(self.model.ptr, self.data.ptr, mujoco.mjtObj.mjOBJ_SITE,
                                 self._dribbler_site, site_vel, 0)
        self.set_ball(point[0], point[1], site_vel[3], site_vel[4])
        self.data.eq_active[self._dribble_eq] = 1
        mujoco.mj_forward(self.model.ptr, self.data.ptr)

    def release(self):
        """E's dribbler lets the ball go, as it is."""
        self.data.eq_active[self._dribble_eq] = 0

    def shoot(self, speed_mps=ball.SHOT_SPEED_MPS):
        """E's shot: releases the ball, which leaves at `speed_mps` along E's heading, rolling."""
        _, _, theta = self.pose("evader")
        self.release()
        x, y, _, _ = self.ball_state()
        self.set_ball(x, y, speed_mps * math.cos(theta), speed_mps * math.sin(theta))
        mujoco.mj_forward(self.model.ptr, self.data.ptr)

    # ----------------------------------------------------------------------------------------

    def _robot(self, name):
        return scene.robot_entry(self._robots, name, self.robot_names)

    def _pair_sensor(self, first, second):
        self._robot(first)
        self._robot(second)
        sensors = self._pair_sensors
        sensor = sensors.get((first, second), sensors.get((second, first)))
        if sensor is None:
            raise ValueError(f"robots {first!r} and {second!r} are not a pair with a contact "
                             f"sensor; the pairs are {self.robot_pairs}")
        return sensor


def _sensor_address(model, name):
    """Where sensor `name`'s value starts in MjData.sensordata."""
    return int(model.sensor_adr[model.sensor(name).id])


class _SensorHistory:
    """Where MuJoCo keeps one sensor's history in MjData.history: [user, cursor (the latest
    sample's index), `samples` times, `samples` values of the sensor's dimension]."""

    def __init__(self, model, name):
        sensor = model.sensor(name).id
        self.samples = int(model.sensor_history[sensor, 0])
        if self.samples < 1:
            raise scene.ModelError(f"sensor {name!r} keeps no history (nsample), which the "
                                   "foul rules read")
        start, dim = int(model.sensor_historyadr[sensor]), int(model.sensor_dim[sensor])
        self.cursor = start + 1
        self._times = slice(start + 2, start + 2 + self.samples)
        self._values = slice(start + 2 + self.samples, start + 2 + self.samples * (1 + dim))
        self._dim = dim

    def times(self, history):
        """View of the samples' times (s), in ring order."""
        return history[self._times]

    def values(self, history):
        """View of the samples' values, (samples, dim), in ring order."""
        return history[self._values].reshape(self.samples, self._dim)


class _RobotIndex:
    """Addresses of one robot's elements in the compiled model."""

    def __init__(self, model, name):
        self.body = model.body(name).id
        root = model.joint(f"{name}_root")
        self.qpos = int(model.jnt_qposadr[root.id])
        self.dof = int(model.jnt_dofadr[root.id])
        wheels = [model.joint(f"{name}_{side}_wheel").id for side in ("left", "right")]
        self.wheel_dofs = [int(model.jnt_dofadr[j]) for j in wheels]
        actuators = tuple(model.actuator(f"{name}_{side}_wheel").id for side in ("left", "right"))
        ranges = model.actuator_ctrlrange[list(actuators)]
        # (actuator ids, lows, highs) of (left, right) as plain ints and floats:
        # set_wheel_speeds runs twice a control cycle.
        self.ctrl_bounds = (actuators, tuple(ranges[:, 0].tolist()), tuple(ranges[:, 1].tolist()))
        # The geoms of the robot's subtree: body_rootid is each body's ancestor below the world.
        self.geoms = np.flatnonzero(model.body_rootid[model.geom_bodyid] == self.body)
