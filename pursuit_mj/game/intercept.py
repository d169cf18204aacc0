"""The `intercept` domain: the paper's one-versus-one game as dm_control tasks.

E dribbles toward the goal at x = 10 and shoots; P intercepts. P wins on a capture or when the
ball leaves the field (or stops after a shot); E wins on a goal; under the default foul rules a
foul gives the game to the other side (docs/scenario.md, "How a game ends" and "Body contact"). The
task's `referee` judges every game (`pursuit_mj.game.referee`).
Tasks: `dribble` (the paper's game: E starts with the ball at its feet, heading `start_angle`),
`shot` (the game begins with E's shot along `start_angle`, so E is the ball from the first step)
and `random` (start poses drawn from the task's `random`, for training and studies).

The task takes E as an object (`evader=`: anything with `reset(random_state)` and
`__call__(state) -> EvaderCommand`) and knows no evader by name: the evaders sit above the game,
so the lookup by name and the default (the rule-based evader) are `pursuit_mj.suite.load`'s. The
task factories here want the object; an `Intercept` built without one is only a check of its
other arguments and plays no episode.
"""

import collections
import copy
import inspect
import math

import numpy as np
from dm_control.rl import control
from dm_control.suite import base
from dm_control.utils import containers
from dm_env import specs

from pursuit_mj import finite_number
from pursuit_mj.game import (capture_zone, features, observation_bounds, pitch, referee,
                             scenario)
from pursuit_mj.game.game_state import (BallState, EvaderCommand, GameState, RobotState,
                                        check_command)
from pursuit_mj.world import robot, scene
from pursuit_mj.world.physics import Physics

_DEFAULT_TIME_LIMIT_S = scenario.TIME_LIMIT_S
_CONTROL_TIMESTEP_S = scenario.CONTROL_PERIOD_S
OUTCOMES = referee.OUTCOMES
PURSUER_WINS = referee.PURSUER_WINS
EVADER_WINS = referee.EVADER_WINS
CONTACT_RULES = referee.CONTACT_RULES
# Where the `random` task may start E and P, and how far apart at least (m).
_RANDOM_MARGIN_M = 0.5
_RANDOM_EVADER_MAX_X_M = 8.0
_RANDOM_MIN_SEPARATION_M = 1.5

# P's observation: key -> length (documented in the README).
OBSERVATION_SIZES = collections.OrderedDict([
    ("pursuer_pose", 3), ("pursuer_velocity", 2), ("evader_pose", 3), ("evader_pose_fresh", 1),
    ("evader_pose_delay", 1), ("ball_position", 2), ("ball_position_fresh", 1),
    ("ball_position_delay", 1), ("evader_has_ball", 1), ("time", 1)])

# The random team task draws each pursuer like the first, this far at least from the others (m).
_RANDOM_TEAMMATE_SEPARATION_M = 1.0


def observation_sizes(pursuers=1):
    """The observation's key -> length for a game with `pursuers` pursuers: OBSERVATION_SIZES
    for the 1-v-1; in a team game each pursuer's own pose and velocity (`pursuer_{i}_pose`,
    `pursuer_{i}_velocity`) take the place of P's, and the view of E and the ball, shared by
    the team, follows."""
    names = scene.pursuer_names(pursuers)
    if len(names) == 1:
        return OBSERVATION_SIZES
    own = [(f"{name}_{key}", size) for name in names for key, size in (("pose", 3),
                                                                       ("velocity", 2))]
    shared = [(key, size) for key, size in OBSERVATION_SIZES.items()
              if not key.startswith("pursuer_")]
    return collections.OrderedDict(own + shared)


SUITE = containers.TaggedTasks()


def _environment(task, environment_kwargs):
    _check_seated(task.evader, f"the {task.start!r} task")
    environment_kwargs = dict(environment_kwargs or {})
    environment_kwargs.setdefault("control_timestep", _CONTROL_TIMESTEP_S)
    task.control_timestep_s = float(environment_kwargs["control_timestep"])
    physics = Physics.load(ball_deceleration_mps2=task.ball_deceleration_mps2,
                           pursuers=task.pursuers)
    return control.Environment(physics, task, time_limit=task.time_limit_s, **environment_kwargs)


@SUITE.add("benchmarking", "paper")
def dribble(environment_kwargs=None, **task_kwargs):
    """The paper's game: E at (5, 2.5) heading `start_angle` with the ball at its dribbler.
    task_kwargs must hold `evader=`, an evader object (`pursuit_mj.suite.load` takes names)."""
    return _environment(Intercept(start="dribble", **task_kwargs), environment_kwargs)


@SUITE.add("benchmarking")
def shot(environment_kwargs=None, **task_kwargs):
    """The game from E's shot along `start_angle`: E is the ball from the first step.
    task_kwargs must hold `evader=`, an evader object (`pursuit_mj.suite.load` takes names)."""
    return _environment(Intercept(start="shot", **task_kwargs), environment_kwargs)


@SUITE.add("training")
def random(environment_kwargs=None, **task_kwargs):
    """Start poses drawn from the task's `random`: E (with the ball) and P inside the field.
    task_kwargs must hold `evader=`, an evader object (`pursuit_mj.suite.load` takes names)."""
    return _environment(Intercept(start="random", **task_kwargs), environment_kwargs)


class Intercept(base.Task):
    """The intercept game. Keyword arguments default to the paper's and docs/scenario.md's values.

    P's action is its two wheel angular velocities (left, right) in rad/s, bounded by the
    actuators' ctrlrange; with normalised_actions=True it is the same two as fractions in
    [-1, 1] of that range (-1 its low, 1 its high), as the Gymnasium ids and Stable-Baselines3
    expect of a Box, for a wrapper such as Shimmy's `DmControlCompatibilityV0`. The game limits
    P as the paper does: the command is mapped to (v, omega), clipped to `pursuer_speed_mps` and
    `pursuer_max_omega_rad_s`, and mapped back to the wheels. E's command is clipped the same way
    to E's limits.

    rules: the rules as one object, a `referee.Referee` (its contact rule, foul parameters and
    capture zone); the task judges its games by a referee of its own with those settings and
    the task's time limit. Without it, the same settings come from the shorthand keyword
    arguments: contact, the contact rule, "foul" (the default), "play_on" or "pass_through",
    with the foul rules' foul_contact_s, contact_gap_s, pushed_out_s and fault_margin_mps, and
    capture_zone_depth_m and capture_zone_width_m, the size of the capture zone that the judge,
    the reward and (through run_game) P's planner use (`referee.capture_zone`). Giving rules
    and any of those shorthands away from its default is a ValueError.
    evader: the object that plays E (`reset(random_state)`, `__call__(state) -> EvaderCommand`);
    None leaves E's seat empty, for a check of the other arguments: such a task plays no episode.

    Reward: the paper's single payoff J of the true current state (features.py), in [0, 1].
    """

    def __init__(self, start="dribble", start_angle=0.0,
                 pursuer_start=scenario.PURSUER_START_POSE,
                 evader_start=scenario.EVADER_START_XY_M,
                 pursuer_speed_mps=scenario.PURSUER_SPEED_MPS,
                 pursuer_max_omega_rad_s=scenario.PURSUER_MAX_OMEGA_RAD_S,
                 evader_speed_mps=scenario.EVADER_SPEED_MPS,
                 evader_max_omega_rad_s=scenario.EVADER_MAX_OMEGA_RAD_S,
                 capture_zone_depth_m=scenario.CAPTURE_ZONE_DEPTH_M,
                 capture_zone_width_m=scenario.CAPTURE_ZONE_WIDTH_M,
                 time_limit_s=_DEFAULT_TIME_LIMIT_S,
                 ball_deceleration_mps2=scenario.BALL_DECELERATION_MPS2,
                 shot_speed_mps=scenario.SHOT_SPEED_MPS,
                 evader=None, observation_noise=None, random=None, contact="foul",
                 foul_contact_s=referee.FOUL_DEFAULTS["foul_contact_s"],
                 contact_gap_s=referee.FOUL_DEFAULTS["contact_gap_s"],
                 pushed_out_s=referee.FOUL_DEFAULTS["pushed_out_s"],
                 fault_margin_mps=referee.FOUL_DEFAULTS["fault_margin_mps"],
                 normalised_actions=False, rules=None, pursuers=1):
        if not isinstance(normalised_actions, bool):
            raise ValueError(f"normalised_actions must be True or False, got "
                             f"{normalised_actions!r}")
        self.normalised_actions = normalised_actions
        if start not in scenario.TASKS:
            raise ValueError(f"start must be one of {', '.join(scenario.TASKS)}, got {start!r}")
        finite_number.check("Intercept", "start_angle", start_angle)
        self.pursuers = scene.check_pursuers(pursuers, "Intercept")
        self.pursuer_names = scene.pursuer_names(self.pursuers)
        if self.pursuers == 1:
            self.pursuer_start = _check_pose("pursuer_start", pursuer_start, 3)
            self.pursuer_starts = (self.pursuer_start,)
        else:
            self.pursuer_starts = _team_starts(pursuer_start, self.pursuers)
            self.pursuer_start = self.pursuer_starts[0]
        self.evader_start = _check_pose("evader_start", evader_start, 2)
        for name, value in dict(pursuer_speed_mps=pursuer_speed_mps,
                                pursuer_max_omega_rad_s=pursuer_max_omega_rad_s,
                                evader_speed_mps=evader_speed_mps,
                                evader_max_omega_rad_s=evader_max_omega_rad_s,
                                capture_zone_depth_m=capture_zone_depth_m,
                                capture_zone_width_m=capture_zone_width_m,
                                ball_deceleration_mps2=ball_deceleration_mps2,
                                shot_speed_mps=shot_speed_mps).items():
            finite_number.check("Intercept", name, value, ">= 0")
        finite_number.check("Intercept", "time_limit_s", time_limit_s, "> 0")
        if evader is not None:
            _check_seated(evader, "Intercept")
        self.start = start
        self.start_angle = float(start_angle)
        self.pursuer_speed_mps = float(pursuer_speed_mps)
        self.pursuer_max_omega_rad_s = float(pursuer_max_omega_rad_s)
        self.evader_speed_mps = float(evader_speed_mps)
        self.evader_max_omega_rad_s = float(evader_max_omega_rad_s)
        self.time_limit_s = float(time_limit_s)
        shorthands = dict(contact=contact, foul_contact_s=foul_contact_s,
                          contact_gap_s=contact_gap_s, pushed_out_s=pushed_out_s,
                          fault_margin_mps=fault_margin_mps,
                          capture_zone_depth_m=capture_zone_depth_m,
                          capture_zone_width_m=capture_zone_width_m)
        # The rules of every game of this task: the judge, the reward and P's planner read it.
        if rules is None:
            self.referee = referee.Referee(
                contact, foul_contact_s=foul_contact_s, contact_gap_s=contact_gap_s,
                pushed_out_s=pushed_out_s, fault_margin_mps=fault_margin_mps,
                capture_zone=capture_zone.CaptureZone(float(capture_zone_depth_m),
                                                      float(capture_zone_width_m)),
                time_limit_s=self.time_limit_s)
        elif not isinstance(rules, referee.Referee):
            raise TypeError(f"rules must be a referee.Referee or None, got {rules!r}")
        else:
            given = [name for name, value in shorthands.items()
                     if value != _SHORTHAND_DEFAULTS[name]]
            if given:
                raise ValueError(f"give the rules as rules= or as {', '.join(given)}, not both "
                                 f"(rules is {rules!r})")
            self.referee = rules.with_time_limit(self.time_limit_s)
        self.ball_deceleration_mps2 = float(ball_deceleration_mps2)
        self.shot_speed_mps = float(shot_speed_mps)
        self.evader = evader
        if observation_noise is None:
            from estimation import noise
            observation_noise = noise.GaussianPose(scenario.OBSERVATION_SIGMA_XY_M,
                                                   scenario.OBSERVATION_SIGMA_THETA_RAD)
        self.observation_noise = observation_noise
        # The environment's control cycle (set by the task factories), for the spec's bounds.
        self.control_timestep_s = _CONTROL_TIMESTEP_S
        self._observation_bounds = None
        self.outcome = None
        self.evader_command = None
        super().__init__(random=random)

    # Episode --------------------------------------------------------------------------------

    def seed(self, random):
        """Reseeds the task (a seed or a numpy RandomState), as a new task with that `random`
        would be: the next episode's start, noise and evader draws follow from it alone. Lets one
        environment (one compiled model) play a chain of games with seeds of their own."""
        if isinstance(random, np.random.RandomState):
            self._random = random
        elif random is not None and getattr(self, "_own_random", None) is self._random:
            self._random.seed(random)      # as RandomState(random), for a fiftieth of the cost
        else:
            self._random = self._own_random = np.random.RandomState(random)

    def initialize_episode(self, physics):
        _check_seated(self.evader, "Intercept")
        evader_seed, evader_noise_seed, ball_noise_seed = self.random.randint(2**31 - 1, size=3)
        if self.start == "random":
            pursuer_poses, evader_pose = self._random_start()
        else:
            pursuer_poses = self.pursuer_starts
            evader_pose = (*self.evader_start, self.start_angle)
        for name, pose in zip(self.pursuer_names, pursuer_poses):
            physics.set_pose(name, *pose)
        physics.set_pose("evader", *evader_pose)
        physics.start_dribble()
        if self.start == "shot":
            physics.shoot(self.shot_speed_mps)
        evader_random, evader_noise_random, ball_noise_random = self._episode_randoms(
            evader_seed, evader_noise_seed, ball_noise_seed)
        self.evader.reset(evader_random)
        self._evader_noise = copy.deepcopy(self.observation_noise)
        self._ball_noise = copy.deepcopy(self.observation_noise)
        self._evader_noise.reset(evader_noise_random)
        self._ball_noise.reset(ball_noise_random)
        self._evader_seen = Channel(np.array(evader_pose, dtype=float))
        x, y, _, _ = physics.ball_state()
        self._ball_seen = Channel(np.array([x, y, 0.0]))
        self.referee.start(physics, (x, y))
        # Each pursuer's geometry and wheel range, read once a game: the cycle uses them.
        self._pursuer_geometries = tuple(physics.geometry(name) for name in self.pursuer_names)
        self._wheel_ranges = tuple(self._wheel_range(physics, name)
                                   for name in self.pursuer_names)
        self._evader_geometry = physics.geometry("evader")
        self.outcome = None
        self.evader_command = None
        self._refresh(physics)

    def _episode_randoms(self, *seeds):
        """One RandomState per seed, as RandomState(seed) would give: the task's own three,
        reseeded each episode (a new RandomState costs about 100 us, a reseed 2 us). The last
        episode's evader and noise models, which held them, are reset with them too."""
        randoms = getattr(self, "_randoms", None)
        if randoms is None:
            randoms = self._randoms = tuple(np.random.RandomState(s) for s in seeds)
        else:
            for random, seed in zip(randoms, seeds):
                random.seed(seed)
        return randoms

    @property
    def contact(self):
        """The contact rule: "foul", "play_on" or "pass_through" (the referee's)."""
        return self.referee.contact

    @property
    def state(self):
        """The true `GameState` as read at the end of the last control cycle (or at the
        episode's start): what the evader decides on next. Read once per cycle, not per call."""
        return self._state

    def _refresh(self, physics):
        """Reads the true state once per control cycle; the evader, the judge, the observation
        and the reward all use this one reading."""
        self._state = self.game_state(physics)
    def _random_start(self):
        rng, margin = self.random, _RANDOM_MARGIN_M
        evader = (rng.uniform(1.0, _RANDOM_EVADER_MAX_X_M),
                  rng.uniform(margin, scenario.FIELD_WIDTH_M - margin),
                  rng.uniform(-0.5 * math.pi, 0.5 * math.pi))
        team = []
        while len(team) < self.pursuers:
            pursuer = (rng.uniform(margin, scenario.FIELD_LENGTH_M - margin),
                       rng.uniform(margin, scenario.FIELD_WIDTH_M - margin),
                       rng.uniform(-math.pi, math.pi))
            # Each drawn like the first, and (a team) apart from the teammates drawn before it.
            if (math.dist(pursuer[:2], evader[:2]) >= _RANDOM_MIN_SEPARATION_M
                    and all(math.dist(pursuer[:2], other[:2]) >= _RANDOM_TEAMMATE_SEPARATION_M
                            for other in team)):
                team.append(pursuer)
        return tuple(team), evader

    # Control cycle --------------------------------------------------------------------------

    def before_step(self, action, physics):
        if self.pursuers == 1:
            self._drive(physics, 0, action, "action")
        else:
            rows = np.asarray(action, dtype=float)
            if rows.shape != (self.pursuers, 2):
                raise ValueError(f"action must be ({self.pursuers}, 2): each pursuer's wheel "
                                 f"speeds (left, right), got shape {rows.shape}")
            for k in range(self.pursuers):
                self._drive(physics, k, rows[k], f"action[{k}]")

        command = check_command(self.evader(self._state))
        command = EvaderCommand(_clip(command.v, self.evader_speed_mps),
                                _clip(command.omega, self.evader_max_omega_rad_s), command.shoot)
        if command.shoot and physics.dribbling:
            physics.shoot(self.shot_speed_mps)
        physics.set_wheel_speeds("evader", self._evader_geometry.wheel_speeds(
            command.v, command.omega))
        self.evader_command = command

    def _drive(self, physics, k, wheels, what):
        """Sets the k-th pursuer's wheels from its command, limited as the paper limits P."""
        left, right = robot.wheel_pair(wheels, what)
        if self.normalised_actions:
            low, high = self._wheel_ranges[k]
            left, right = low + (np.clip((left, right), -1.0, 1.0) + 1.0) * 0.5 * (high - low)
        geometry = self._pursuer_geometries[k]
        v, omega = geometry.body_velocity(left, right)
        physics.set_wheel_speeds(self.pursuer_names[k], geometry.wheel_speeds(
            _clip(v, self.pursuer_speed_mps), _clip(omega, self.pursuer_max_omega_rad_s)))

    def after_step(self, physics):
        self._refresh(physics)
        if self.outcome is None:
            self.outcome = self._judge(physics)

    def _judge(self, physics):
        """The outcome after this cycle, or None while the game goes on: the referee's."""
        return self.referee.judge(self._state, physics)

    def get_termination(self, physics):
        """0 (a true end) on any outcome but a timeout (capture, ball out, ball stopped, goal, a
        foul); None otherwise: the time limit is the environment's and ends with discount 1."""
        if self.outcome is not None and self.outcome != "timeout":
            return 0.0
        return None

    # What P sees ----------------------------------------------------------------------------

    def game_state(self, physics):
        """The true `GameState` (for evaders and evaluation, not for P)."""
        ball = BallState(*physics.ball_state())
        if self.pursuers == 1:
            return GameState(
                time=physics.time(),
                pursuer=RobotState(*physics.robot_state("pursuer")),
                evader=RobotState(*physics.robot_state("evader")),
                ball=ball, evader_has_ball=physics.dribbling)
        return GameState.of_team(
            physics.time(), [RobotState(*physics.robot_state(name))
                             for name in self.pursuer_names],
            RobotState(*physics.robot_state("evader")), ball, physics.dribbling)

    def get_observation(self, physics):
        """P's observation, documented key by key in the README; new arrays every call."""
        state = self._state
        p, e, ball = state.pursuer, state.evader, state.ball
        evader_fresh = self._evader_seen.receive(self._evader_noise(e[:3]))
        ball_fresh = self._ball_seen.receive(self._ball_noise((ball.x, ball.y, 0.0)))
        obs = collections.OrderedDict()
        if self.pursuers == 1:
            obs["pursuer_pose"] = np.array(p[:3])
            obs["pursuer_velocity"] = np.array(p[3:])
        else:
            for name, own in zip(self.pursuer_names, state.pursuers):
                obs[f"{name}_pose"] = np.array(own[:3])
                obs[f"{name}_velocity"] = np.array(own[3:])
        obs["evader_pose"] = self._evader_seen.z.copy()
        obs["evader_pose_fresh"] = np.array([float(evader_fresh)])
        obs["evader_pose_delay"] = np.array([float(self._evader_seen.delay_cycles)])
        obs["ball_position"] = self._ball_seen.z[:2].copy()
        obs["ball_position_fresh"] = np.array([float(ball_fresh)])
        obs["ball_position_delay"] = np.array([float(self._ball_seen.delay_cycles)])
        obs["evader_has_ball"] = np.array([float(state.evader_has_ball)])
        obs["time"] = np.array([state.time])
        # Only a measurement's noise at a bound could cross it; the spec promises the bounds.
        for key, (low, high) in self._bounds(physics).items():
            np.clip(obs[key], low, high, out=obs[key])
        return obs

    def _bounds(self, physics):
        if self._observation_bounds is None:
            bounds = observation_bounds.by_kind(self, physics, self.control_timestep_s)
            self._observation_bounds = {key: observation_bounds.of_entry(bounds, key, size)
                                        for key, size in observation_sizes(self.pursuers).items()}
        return self._observation_bounds

    def get_reward(self, physics):
        """The paper's single payoff J (Eq. 11) of the true current state, in [0, 1]."""
        del physics
        state = self._state
        zone = self.referee.capture_zone
        placed = zone.placement(state.evader_has_ball, state.evader, state.ball)
        # A team's J takes each distance by the nearer pursuer (docs/scenario.md).
        d1 = min(features.d1_intercept(p.x, p.y, *placed, zone) for p in state.pursuers)
        d2 = min(features.d2_shooting_line(p.x, p.y, state.ball.x, state.ball.y)
                 for p in state.pursuers)
        return float(features.single_payoff(d1, d2))

    def observation_spec(self, physics):
        """P's observation (all float64) with the bounds the game allows each entry
        (`observation_bounds`), without stepping the game."""
        return collections.OrderedDict(
            (key, specs.BoundedArray((size,), np.float64, low, high, name=key))
            for (key, size), (low, high) in zip(observation_sizes(self.pursuers).items(),
                                                self._bounds(physics).values()))

    def action_spec(self, physics):
        """P's wheel angular velocities (left, right) in rad/s, bounded by its actuators, or
        with normalised_actions those as fractions in [-1, 1] of the actuators' range."""
        shape = (2,) if self.pursuers == 1 else (self.pursuers, 2)
        if self.normalised_actions:
            return specs.BoundedArray(shape, float, -np.ones(shape), np.ones(shape),
                                      name="pursuer_wheel_speeds_normalised")
        ranges = [self._wheel_range(physics, name) for name in self.pursuer_names]
        low, high = (np.reshape([r[i] for r in ranges], shape) for i in (0, 1))
        return specs.BoundedArray(shape, float, low, high, name="pursuer_wheel_speeds_rad_s")

    @staticmethod
    def _wheel_range(physics, name="pursuer"):
        """(low, high) arrays of pursuer `name`'s (left, right) wheel commands, rad/s: the
        actuators' ctrlrange."""
        model = physics.model
        ids = [model.actuator(f"{name}_{side}_wheel").id for side in ("left", "right")]
        low, high = model.actuator_ctrlrange[ids].T
        return low.copy(), high.copy()


# The rules' shorthand keyword arguments of Intercept and their defaults (checked against rules=).
_SHORTHAND_DEFAULTS = {
    name: parameter.default
    for name, parameter in inspect.signature(Intercept.__init__).parameters.items()
    if name in ("contact", "foul_contact_s", "contact_gap_s", "pushed_out_s", "fault_margin_mps",
                "capture_zone_depth_m", "capture_zone_width_m")}


class Channel:
    """The last measurement delivered on one vision channel (P's view of E or of the ball, and
    in `pursuit_mj.multiagent` E's view of P): a dropout keeps the last one."""

    def __init__(self, z0):
        self.z = z0
        self.delay_cycles = 0

    def receive(self, measurement):
        """Keeps `measurement` if one arrived; returns whether one did."""
        if measurement is None:
            return False
        self.z = np.asarray(measurement.z, dtype=float)
        self.delay_cycles = int(measurement.delay_cycles)
        return True


def _clip(value, limit):
    """value clipped to [-limit, limit], as a float."""
    return float(min(max(value, -limit), limit))


def _check_seated(evader, owner):
    """Raises TypeError, naming `owner`, unless `evader` is an object that can play E."""
    if not (callable(evader) and callable(getattr(evader, "reset", None))):
        raise TypeError(f"{owner}: evader must be an object with reset(random_state) and "
                        f"__call__(state) -> EvaderCommand, got {evader!r} (pursuit_mj.suite.load"
                        f" takes a name from pursuit_mj.evaders.NAMES, or None for the rule-based"
                        f" evader)")


def _team_starts(poses, pursuers):
    """The team's start poses: the scenario's (P's start for pursuer_0, the scene's team starts
    for the others) where `poses` is the 1-v-1 default, else `poses` checked, one per pursuer."""
    if tuple(poses) == tuple(scenario.PURSUER_START_POSE):
        return (tuple(map(float, scenario.PURSUER_START_POSE)),
                *scene.TEAM_START_POSES[:pursuers - 1])
    try:
        poses = [tuple(pose) for pose in poses]
    except TypeError:
        poses = []
    if len(poses) != pursuers:
        raise ValueError(f"pursuer_start must hold {pursuers} poses (x, y, theta), one per "
                         f"pursuer, got {poses!r}")
    return tuple(_check_pose(f"pursuer_start[{k}]", pose, 3) for k, pose in enumerate(poses))


def _check_pose(name, pose, size):
    pose = tuple(pose)
    if len(pose) != size:
        raise ValueError(f"{name} must have {size} numbers, got {pose!r}")
    for value in pose:
        finite_number.check("Intercept", name, value)
    if not pitch.in_field(pose[0], pose[1]):
        raise ValueError(f"{name} {pose!r} lies outside the field x in [0, "
                         f"{scenario.FIELD_LENGTH_M}], y in [0, {scenario.FIELD_WIDTH_M}] m")
    return tuple(float(v) for v in pose)
