"""N copies of the 1-v-1 intercept scene stepped in lockstep: `mujoco.batch.Batch` over
`scene.load_model()`, one MjData per row, stepped on a C++ thread pool with the GIL released.

Each row is the game's physics as `physics.Physics` has it, to the last bit: the same wheel
commands, the same ball rolling resistance on the same schedule (`ball.RollingResistance`), the
same dribble and shot. The read-outs are (N, ...) arrays computed with numpy over the batch's live
views; the rare operations (reset, placing, dribble, shot) act on one row. Units: m, s, rad,
rad/s for wheels.
"""

import math
import numbers
import time

import mujoco
import mujoco.batch
import numpy as np

from pursuit_mj.world import ball, scene

# Physics steps in one control cycle of the game: 0.1 s at the scene's 5 ms timestep.
CYCLE_STEPS = 20


class BatchWorld:
    """`n` rows of the 1-v-1 intercept scene, each a game's physics, stepped together.

    `robot_names` is ('pursuer', 'evader'); `nthread` threads step the rows (0: all CPUs; the
    results do not depend on it). A row starts at the model's defaults: `reset_row` puts it at
    the scene's start (keyframe "home")."""

    def __init__(self, n, ball_deceleration_mps2=ball.DECELERATION_MPS2, nthread=0):
        _check_count("n", n, 1)
        _check_count("nthread", nthread, 0)
        self.model = model = scene.load_model()
        self.n = int(n)
        self.robot_names = scene.robot_names(model)
        self._batch = batch = mujoco.batch.Batch(model, self.n, int(nthread), persistent=True)
        self._resistance = ball.RollingResistance(model, ball_deceleration_mps2)
        self._hold_margin_mps = self._resistance.hold_margin_mps(model.opt.timestep)
        # Live (n, ...) views; sensordata and site_xpos are bound now, before any call, so that
        # the batch copies them out after each one.
        self._time = batch.bind("time")
        self._qpos, self._qvel = batch.bind("qpos"), batch.bind("qvel")
        self._ctrl = batch.bind("ctrl")
        self._xfrc = batch.bind("xfrc_applied")
        self._eq_active = batch.bind("eq_active")
        self._sensordata = batch.bind("sensordata")
        self._site_xpos = batch.bind("site_xpos")
        self._robots = {name: _RobotIndex(model, name) for name in self.robot_names}
        root = model.joint("ball_root").id
        self._ball_qpos, self._ball_dof = int(model.jnt_qposadr[root]), int(model.jnt_dofadr[root])
        self._ball_radius_m = float(model.geom("ball").size[0])
        self._ball_touch_sensor = int(model.sensor_adr[model.sensor("ball_contact").id])
        self._views = _StepViews(batch, self._ball_touch_sensor)
        self._dribble_eq = model.equality("dribble").id
        self._dribbler_site = model.site("evader_dribbler").id
        self._dribbler_offset_m = float(model.site("evader_dribbler").pos[0])
        self._home = model.key("home").id
        self._all_rows = np.arange(self.n)

    # Read-outs: (n, ...) arrays ---------------------------------------------------------------

    def times_s(self):
        """Each row's simulation time in s, (n,)."""
        return self._time.copy()

    def poses(self, name):
        """(x m, y m, theta rad) of robot `name` in each row, (n, 3); theta is the yaw, from the
        free joint's quaternion as `Physics.pose` reads it."""
        q = self._robot(name).qpos
        x, y, _, w, qx, qy, qz = self._qpos[:, q:q + 7].T
        theta = np.arctan2(2.0 * (w * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        return np.stack((x, y, theta), axis=1)

    def body_velocities(self, name):
        """(v m/s, omega rad/s) of robot `name` in each row, (n, 2): speed along its heading
        (world-frame linear velocity) and yaw rate (body-frame angular velocity)."""
        index = self._robot(name)
        theta = self.poses(name)[:, 2]
        vx, vy, _, _, _, wz = self._qvel[:, index.dof:index.dof + 6].T
        return np.stack((vx * np.cos(theta) + vy * np.sin(theta), wz), axis=1)

    def ball_states(self):
        """(x m, y m, vx m/s, vy m/s) of the ball's centre in each row, (n, 4)."""
        q, d = self._ball_qpos, self._ball_dof
        return np.concatenate((self._qpos[:, q:q + 2], self._qvel[:, d:d + 2]), axis=1)

    def dribbling(self):
        """Whether E's dribbler holds the ball in each row, (n,) bool."""
        return self._eq_active[:, self._dribble_eq] != 0.0

    # Commands -----------------------------------------------------------------------------

    def set_wheel_speeds(self, name, wheels):
        """Commands robot `name`'s wheels in every row: `wheels` (n, 2) of (left, right) rad/s.
        A finite command beyond the actuators' ctrlrange is clipped to it, as MuJoCo clips
        controls; a wrong shape, NaN or infinity raises ValueError."""
        index = self._robot(name)
        wheels = np.asarray(wheels, dtype=float)
        if wheels.shape != (self.n, 2):
            raise ValueError(f"wheels for {name!r} must have shape ({self.n}, 2): (left, right) "
                             f"wheel angular velocities in rad/s for each row; got shape "
                             f"{wheels.shape}")
        if not np.isfinite(wheels).all():
            raise ValueError(f"wheels for {name!r} must be finite, got {wheels!r}")
        self._ctrl[:, index.actuators] = np.clip(wheels, index.low, index.high)

    # Stepping -----------------------------------------------------------------------------

    def step_cycle(self):
        """One control cycle, CYCLE_STEPS physics steps, in every row (`step`)."""
        self.step(CYCLE_STEPS)

    def step(self, nstep):
        """Advances every row `nstep` physics steps. Each row's free ball gets its rolling
        resistance set again on `Physics.step`'s schedule (`ball.RollingResistance.hold_steps`:
        every few steps while it rolls free, every step near the stop or in contact), a held
        ball none; the rows step together up to the next row's update of its force."""
        _check_count("nstep", nstep, 1)
        rows = self._all_rows
        touching = self._sensordata[:, self._ball_touch_sensor] > 1.0
        step_rows(self._batch, self._views, rows, self.dribbling(), touching,
                  [(self._resistance, rows)], np.full(self.n, self._hold_margin_mps), nstep)

    # Row operations ------------------------------------------------------------------------

    def reset_row(self, row):
        """Puts row `row` at the scene's start (keyframe "home"), at rest, its wheels idle."""
        row = self._row(row)
        # MuJoCo's forward at rest with idle wheels: what dm_control's reset with actuation
        # off computes, as the velocity actuators' forces are zero there.
        self._batch.reset(ids=[row], keyframe=self._home)

    def set_pose(self, row, name, x, y, theta):
        """Places robot `name` of row `row` at rest at (x m, y m) with heading theta rad, wheels
        on the floor (as `Physics.set_pose`)."""
        row, index = self._row(row), self._robot(name)
        qpos, qvel = self._qpos[row], self._qvel[row]
        qpos[index.qpos:index.qpos + 7] = (x, y, 0.0, math.cos(theta / 2), 0.0, 0.0,
                                           math.sin(theta / 2))
        qvel[index.dof:index.dof + 6] = 0.0
        qvel[index.wheel_dofs] = 0.0

    def start_dribble(self, row):
        """Puts row `row`'s ball at E's dribbler, moving with E, and holds it there."""
        row = self._row(row)
        self._batch.forward(ids=[row])
        data = self._batch.get_data(row)
        point = data.site_xpos[self._dribbler_site]
        site_vel = np.zeros(6)
        mujoco.mj_objectVelocity(self.model, data, mujoco.mjtObj.mjOBJ_SITE,
                                 self._dribbler_site, site_vel, 0)
        self._set_ball(row, point[0], point[1], site_vel[3], site_vel[4])
        self._eq_active[row, self._dribble_eq] = 1.0
        self._batch.forward(ids=[row])

    def shoot(self, row, speed_mps=ball.SHOT_SPEED_MPS):
        """E's shot in row `row`: releases the ball, which leaves at `speed_mps` along E's
        heading, rolling."""
        row = self._row(row)
        q = self._robots[scene.EVADER].qpos
        _, _, _, w, qx, qy, qz = self._qpos[row, q:q + 7]
        # math.atan2 and math.cos as `Physics.shoot`: numpy's may differ in the last bit.
        theta = math.atan2(2.0 * (w * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        self._eq_active[row, self._dribble_eq] = 0.0
        x, y = self._qpos[row, self._ball_qpos:self._ball_qpos + 2]
        self._set_ball(row, x, y, speed_mps * math.cos(theta), speed_mps * math.sin(theta))
        self._batch.forward(ids=[row])

    def _set_ball(self, row, x, y, vx, vy):
        """Places row `row`'s ball on the floor at (x, y) m, rolling without slip at (vx, vy)."""
        q, d = self._ball_qpos, self._ball_dof
        qpos, qvel = self._qpos[row], self._qvel[row]
        qpos[q:q + 3] = (x, y, self._ball_radius_m)
        qpos[q + 3:q + 7] = (1.0, 0.0, 0.0, 0.0)
        qvel[d:d + 3] = (vx, vy, 0.0)
        qvel[d + 3:d + 6] = ball.rolling_spin(self.model, (vx, vy, 0.0), qpos[q + 3:q + 7])

    # ----------------------------------------------------------------------------------------

    def _robot(self, name):
        return scene.robot_entry(self._robots, name, self.robot_names)

    def _row(self, row):
        if not (isinstance(row, numbers.Integral) and not isinstance(row, bool)
                and 0 <= row < self.n):
            raise ValueError(f"row must be an int from 0 to {self.n - 1}, got {row!r}")
        return int(row)


class Lockstep:
    """Many `physics.Physics` (a game's each, 1-v-1 or team) stepped together through one
    `mujoco.batch.Batch`: `step(nstep, indices)` does for each listed physics what its
    `physics.step(nstep)` does, to the last bit, with one batch call for all of them.

    Each physics keeps its own MjData, on which its task reads and writes as ever; a step copies
    each listed physics's integration state (`mjSTATE_INTEGRATION`: time, qpos, qvel, warm
    start, controls, applied forces, equality flags, sensor histories) into its row, steps the
    rows, and copies each row's whole MjData back (`Batch.get_data`, about 9 us a row), then
    records the robots' contacts where the physics watches them. Each row runs its physics's
    own model (`Batch.set_models`, set again on every step, as the contact rules change a
    model's masks) and its own ball resistance. The physics must share one layout (the same
    number of pursuers); a `substep_observer` (video frames between cycles) is not stepped
    here: `step` refuses it. `nthread` threads step the rows (0: all CPUs; the results do not
    depend on it)."""

    _FIELDS = ("time", "qpos", "qvel", "act", "qacc_warmstart", "ctrl", "qfrc_applied",
               "xfrc_applied", "eq_active", "mocap_pos", "mocap_quat", "userdata",
               "plugin_state", "history")

    def __init__(self, physics_list, nthread=1):
        physics_list = list(physics_list)
        if not physics_list:
            raise ValueError("physics_list must hold one or more Physics, got none")
        _check_count("nthread", nthread, 0)
        first = physics_list[0]
        self.physics = physics_list
        self._layout = layout(first.model.ptr)
        for index, other in enumerate(physics_list):
            self._check_layout(other, f"physics_list[{index}]")
        self.n = len(physics_list)
        self._batch = batch = mujoco.batch.Batch(first.model.ptr, self.n, int(nthread),
                                                 persistent=True)
        self._fields = [(batch.bind(name), name) for name in self._FIELDS]
        self._touch_sensor = first._ball_touch_sensor
        self._views = _StepViews(batch, self._touch_sensor)
        self._margins = np.array([p._resistance.hold_margin_mps(p.model.ptr.opt.timestep)
                                  for p in physics_list])
        self._history_steps = first._history_steps

    def assign(self, row, physics):
        """Row `row` steps `physics` from now on (a game of another chain); it must have the
        batch's layout."""
        if not (isinstance(row, numbers.Integral) and 0 <= row < self.n):
            raise ValueError(f"row must be an int from 0 to {self.n - 1}, got {row!r}")
        self._check_layout(physics, f"the physics for row {row}")
        self.physics[row] = physics
        self._margins[row] = physics._resistance.hold_margin_mps(physics.model.ptr.opt.timestep)

    def _check_layout(self, physics, what):
        if layout(physics.model.ptr) != self._layout:
            raise ValueError(
                f"{what} has another layout than the batch's (robots {physics.robot_names} "
                f"against {self.physics[0].robot_names}): a lockstep batch holds games of one "
                f"scene, as many pursuers in each")

    def step(self, nstep, indices=None):
        """Advances the physics listed by `indices` (all where None) `nstep` physics steps,
        each as its own `step(nstep)` would. Gives {index: error} for the physics whose state
        turned invalid (dm_control's PhysicsError, which their own `step` raises); the others
        are stepped all the same."""
        _check_count("nstep", nstep, 1)
        rows = self._indices(indices)
        if rows.size == 0:
            return {}
        listed = [self.physics[row] for row in rows.tolist()]
        for row, physics in zip(rows.tolist(), listed):
            if physics.substep_observer is not None:
                raise ValueError(f"physics {row} has a substep_observer (frames between "
                                 f"cycles): step it alone, with its own step()")
        watched = any(p.watch_robot_contact for p in listed)
        if watched and nstep > self._history_steps:    # as Physics.step: within the histories
            failed = {}
            for start in range(0, nstep, self._history_steps):
                failed.update(self.step(min(self._history_steps, nstep - start),
                                        [row for row in rows.tolist() if row not in failed]))
            return failed
        self._batch.set_models([p.model.ptr for p in self.physics])
        held = np.empty(rows.size, dtype=bool)
        touching = np.empty(rows.size, dtype=bool)
        groups = {}
        for i, (row, physics) in enumerate(zip(rows.tolist(), listed)):
            data = physics.data.ptr
            for view, name in self._fields:
                view[row] = getattr(data, name)
            held[i] = physics.dribbling
            touching[i] = physics._sensordata[self._touch_sensor] > 1.0
            resistance = physics._resistance     # alike resistances act as one
            key = (resistance.force_n, resistance.fade_speed_mps, resistance.body_id,
                   resistance.dof)
            groups.setdefault(key, (resistance, []))[1].append(row)
        resistances = [(resistance, np.array(members)) for resistance, members in groups.values()]
        step_rows(self._batch, self._views, rows, held, touching, resistances, self._margins,
                  nstep)
        failed = {}
        for row, physics in zip(rows.tolist(), listed):
            try:
                with physics.check_invalid_state():
                    self._batch.get_data(row, physics.data.ptr)
            except Exception as error:      # noqa: BLE001 - the other rows go on
                self._batch.reset(ids=[row])    # the row's warnings start again at 0
                failed[row] = error
                continue
            if physics.watch_robot_contact:
                physics._record_robot_contacts(nstep)
        return failed

    def _indices(self, indices):
        if indices is None:
            return np.arange(self.n)
        rows = np.asarray(indices)
        if rows.ndim != 1 or (rows.size and (rows.dtype.kind not in "iu" or rows.min() < 0
                                             or rows.max() >= self.n)):
            raise ValueError(f"indices must be a sequence of ints from 0 to {self.n - 1}, got "
                             f"{indices!r}")
        return rows.astype(int)


def layout(model):
    """The sizes of an MjModel that the rows of one batch must share (a tuple)."""
    return (model.nq, model.nv, model.nu, model.nbody, model.nsensordata, model.nhistory,
            model.neq)


class _StepViews:
    """The batch's views that `step_rows` reads and writes."""

    def __init__(self, batch, touch_sensor):
        self.qvel = batch.bind("qvel")
        self.xfrc = batch.bind("xfrc_applied")
        self.sensordata = batch.bind("sensordata")
        self.touch_sensor = touch_sensor


def step_rows(batch, views, rows, held, touching, resistances, margins_mps, nstep):
    """Advances the batch's `rows` (int array) `nstep` physics steps on `Physics.step`'s
    schedule of the ball's rolling resistance: a held ball (`held`, per row) gets no force; a
    free one gets its force set again every few steps (`ball.HOLD_STEPS`), every step while it
    touches something (`touching` at the start, the ball's sensor after) or rolls slower than
    its row's margin (`margins_mps`, by batch row). `resistances`: (RollingResistance, its
    batch rows) pairs. The rows step together up to the next row's update of its force."""
    qvel, xfrc = views.qvel, views.xfrc
    alone = len(resistances) == 1       # the usual batch: one resistance for every row
    for resistance, members in resistances:
        members_held = rows[held] if alone else members[np.isin(members, rows[held])]
        if members_held.size:
            resistance.clear_rows(xfrc, members_held)
    free = ~held
    hold = np.zeros(rows.size, dtype=int)
    first = True
    remaining = int(nstep)
    ids = rows.tolist()
    while remaining > 0:
        hold[held] = remaining
        due = np.flatnonzero(free & (hold == 0))
        if due.size:
            due_rows = rows[due]
            speed = np.empty(due.size)
            for resistance, members in resistances:
                if alone:
                    speed[:] = resistance.apply_rows(qvel, xfrc, due_rows)
                    continue
                mine = np.isin(due_rows, members)
                if mine.any():
                    speed[mine] = resistance.apply_rows(qvel, xfrc, due_rows[mine])
            contact = (touching[due] if first else
                       views.sensordata[due_rows, views.touch_sensor] > 1.0)
            hold[due] = np.where(contact | (speed < margins_mps[due_rows]), 1,
                                 min(remaining, ball.HOLD_STEPS))
        steps = int(hold.min())
        batch.step(ids=ids, nstep=steps)
        first = False
        remaining -= steps
        hold -= steps


def step_rate(n, cycles=20, dribble=True, nthread=0):
    """(batch, single) physics steps per second per game: a BatchWorld of `n` rows, all from
    the scene's start with P driving into E, stepping `cycles` control cycles, against bare
    `mujoco.mj_step` on a copy of one row's MjData on one thread. With `dribble` E holds the
    ball (each cycle one batch call of CYCLE_STEPS steps); without, E pushes the loose ball,
    whose resistance is set every step (CYCLE_STEPS batch calls a cycle)."""
    _check_count("cycles", cycles, 1)
    world = BatchWorld(n, nthread=nthread)
    for row in range(n):
        world.reset_row(row)
        if dribble:
            world.start_dribble(row)
    world.set_wheel_speeds("pursuer", np.full((n, 2), 20.0))
    world.set_wheel_speeds("evader", np.full((n, 2), 10.0))
    data = world._batch.get_data(0)
    steps = cycles * CYCLE_STEPS
    start = time.perf_counter()
    for _ in range(cycles):
        world.step_cycle()
    batch_s = time.perf_counter() - start
    start = time.perf_counter()
    mujoco.mj_step(world.model, data, steps)
    single_s = time.perf_counter() - start
    return steps / batch_s, steps / single_s


def _check_count(what, value, low):
    if not (isinstance(value, numbers.Integral) and not isinstance(value, bool) and value >= low):
        raise ValueError(f"{what} must be an int >= {low}, got {value!r}")


class _RobotIndex:
    """Addresses of one robot's elements in the compiled model."""

    def __init__(self, model, name):
        root = model.joint(f"{name}_root").id
        self.qpos, self.dof = int(model.jnt_qposadr[root]), int(model.jnt_dofadr[root])
        self.wheel_dofs = [int(model.jnt_dofadr[model.joint(f"{name}_{side}_wheel").id])
                           for side in ("left", "right")]
        self.actuators = [model.actuator(f"{name}_{side}_wheel").id for side in ("left", "right")]
        ranges = model.actuator_ctrlrange[self.actuators]
        self.low, self.high = ranges[:, 0].copy(), ranges[:, 1].copy()
