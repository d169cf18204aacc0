"""The intercept game for learners on both sides: a PettingZoo `ParallelEnv`.

    from pursuit_mj import multiagent
    env = multiagent.parallel_env(task="dribble", task_kwargs={"start_angle": 1.0})
    observations, infos = env.reset(seed=0)
    observations, rewards, terminations, truncations, infos = env.step(
        {agent: env.action_space(agent).sample() for agent in env.agents})

Agents "pursuer" (P) and "evader" (E). Either side may instead be a built-in policy, named by
`pursuer=` (one of PURSUER_POLICIES) or `evader=` (one of `evaders.NAMES`); then only the other
side is an agent. One control cycle (0.1 s) is one step.

Actions (Box, float32, every entry in [-1, 1]; a value outside is clipped to it, NaN or infinity
is refused), scaled to real units as below (the defaults' numbers: the wheels' limit is the
actuators' ctrlrange, the speeds and turn rates the task's limits):

| action_form | P, shape (2,)                        | E, shape (3,)                        |
|-------------|--------------------------------------|--------------------------------------|
| "wheels"    | left, right: x 30 rad/s              | left, right: x 30 rad/s; shoot       |
| "velocity"  | v: x 1.5 m/s; omega: x 2 rad/s       | v: x 1.5 m/s; omega: x 1 rad/s; shoot|

Either way the task then clips each robot's (v, omega) to its limits, as it does for every
pursuer and evader. E shoots when its shoot entry is > 0 and it has the ball; with
evader_shot="rule" E shoots by E's rule 1 (docs/scenario.md) (the rule-based evader's clear-shot test)
and its action has no shoot entry (shape (2,)).

Observations (Box, float64, shape (16,), real units). P's is the task's own observation
(`intercept.OBSERVATION_SIZES`, in that order); E's is its mirror (EVADER_OBSERVATION_SIZES):

| P's entries                         | E's entries                         | seen            |
|-------------------------------------|-------------------------------------|-----------------|
| pursuer_pose (3), pursuer_velocity  | evader_pose (3), evader_velocity    | exactly         |
| (2): x m, y m, theta rad; v m/s,    | (2)                                 |                 |
| omega rad/s                         |                                     |                 |
| evader_pose (3), _fresh, _delay     | pursuer_pose (3), _fresh, _delay    | through the     |
| ball_position (2), _fresh, _delay   | ball_position (2), _fresh, _delay   | task's noise    |
| evader_has_ball, time (s)           | evader_has_ball, time (s)           | exactly         |

E's view goes through its own copies of the task's noise model (`observation_noise`), with
draws of its own. `_fresh` is 1 when a measurement arrived this cycle (else the last one is
repeated), `_delay` its age in control cycles.

Bounds are what the game allows (`game.observation_bounds`, which also bounds the task's own
observation spec): a robot stays within the field grown by the farthest either
robot drives in the time limit (speed limit x time limit, + 1 m); the ball within the field grown
by one cycle at its top speed (+ 0.5 m), as the game ends when it leaves; speeds and turn rates
within both robots' wheel-driven top speeds added (a push adds the other's to a robot's own);
delays within the noise model's latency (at least 1); time within the time limit. An
observation is clipped to its bounds, which only a measurement's noise at a bound could cross.

Rewards, zero-sum: each step P gets the task's reward, the paper's payoff J of the true state in
[0, 1] (higher: P nearer E's intercept point and the shooting line), and E gets -J; on the step
that ends the game the winner gets +1 more and the loser -1 (`winner`: P wins on the outcomes
in `intercept.PURSUER_WINS`; E on the other real ends; nobody on the time limit).

Ends: a real end (capture, goal, ball out, ...: `game.task.outcome`) is a termination for every
agent; the time limit a truncation. Then `agents` is empty until the next `reset`. `infos[agent]`
carries "outcome" (None while the game runs) and "winner" ("pursuer", "evader" or None).

Determinism: `reset(seed=s)` starts a new chain: the built-in policy is made afresh (a learning
pursuer forgets) and the game's start, noise and evader draws follow from s alone; `reset()`
plays the chain's next game, drawn from the same stream, and a learning pursuer keeps what it
learned (as Table 1's chains do). `options={"new_chain": False}` reseeds without forgetting.

Many games at once: `pursuit_mj.vector.parallel_vector_env(num_envs, task, **kwargs)` steps
num_envs of these envs together, every agent's data a batched array, each game bit for bit this
env's.

Render modes: "rgb_array" (headless, EGL; `width` x `height` from `camera`), and "human" (MuJoCo's
viewer) where a display exists.

Team games: `pursuers=n` (2 to 4; 1, the default, is the game above) plays n pursuers against E,
as the team task does (`intercept.observation_sizes(n)`). The agents are "pursuer_0" ...
"pursuer_{n-1}" and "evader". `pursuer=` then names a built-in team (one of TEAM_POLICIES,
`pursuers.make_team`, with pursuer_kwargs), which drives every pursuer seat at once and plays
with n = 2 only (the team planner plans for two); a one-against-one pursuer is not offered for a
seat, as it plans for a lone P and reads the one-against-one task's view. The rest as above, per
robot:

| agent       | action | observation, float64, shape (5 n + 11,)                         |
|-------------|--------|-----------------------------------------------------------------|
| "pursuer_i" | P's    | pursuer_i_pose (3), pursuer_i_velocity (2), exactly; then each  |
|             |        | teammate's pose and velocity in seat order, exactly; then the   |
|             |        | team's shared view of E and the ball, as P's (evader_pose ...   |
|             |        | time, the task's own draws)                                     |
| "evader"    | E's    | evader_pose, evader_velocity, exactly; then for each pursuer j  |
|             |        | in seat order pursuer_j_pose (3), _fresh, _delay through E's    |
|             |        | own copy of the noise; then ball_position ... time as E's       |

(`pursuer_observation_sizes(i, n)` and `evader_observation_sizes(n)` give the keys in order.)
Rewards: every pursuer gets the team's payoff J (the task's: each distance by the nearer pursuer)
and its +-1, E the negative; "winner" says "pursuer" for the pursuers' side. `state()` holds
every pursuer's state in seat order (`state_sizes(n)`).
"""

import collections
import copy
import os

import numpy as np
import pettingzoo
from gymnasium import logger, spaces

from pursuit_mj import evaders, pursuers, suite
from pursuit_mj.game import intercept, observation_bounds
from pursuit_mj.game.game_state import EvaderCommand
from pursuit_mj.world import scene

AGENTS = ("pursuer", "evader")
ACTION_FORMS = ("wheels", "velocity")
EVADER_SHOTS = ("action", "rule")
TASKS = suite.TASKS_BY_DOMAIN["intercept"]
# "oracle" reads E's next command from a copy of the task's evader, which a learner has not
# given yet when P decides.
PURSUER_POLICIES = tuple(name for name in pursuers.NAMES if name != "oracle")
# A team game's built-in pursuers: a whole team (`pursuers.make_team`), for this many pursuers.
TEAM_POLICIES = pursuers.TEAM_NAMES
TEAM_POLICY_PURSUERS = 2
MAX_PURSUERS = scene.MAX_PURSUERS
HAS_DISPLAY = bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
RENDER_MODES = ("human", "rgb_array") if HAS_DISPLAY else ("rgb_array",)

PURSUER_OBSERVATION_SIZES = intercept.OBSERVATION_SIZES
EVADER_OBSERVATION_SIZES = collections.OrderedDict([
    ("evader_pose", 3), ("evader_velocity", 2), ("pursuer_pose", 3), ("pursuer_pose_fresh", 1),
    ("pursuer_pose_delay", 1), ("ball_position", 2), ("ball_position_fresh", 1),
    ("ball_position_delay", 1), ("evader_has_ball", 1), ("time", 1)])
# The true state of `state()`, for centralised critics: key -> length.
STATE_SIZES = collections.OrderedDict([
    ("pursuer", 5), ("evader", 5), ("ball", 4), ("evader_has_ball", 1), ("time", 1)])

_STOP = EvaderCommand(0.0, 0.0)


def parallel_env(task="dribble", **kwargs):
    """An `InterceptParallelEnv` of intercept task `task` (one of TASKS); kwargs as its own."""
    return InterceptParallelEnv(task, **kwargs)


def pursuer_agents(pursuers=1):
    """The pursuers' agent names in a game of `pursuers` pursuers: ("pursuer",) for the
    one-against-one, else ("pursuer_0", ..., "pursuer_{n-1}") (each its robot's name)."""
    return scene.pursuer_names(check_pursuers(pursuers))


def pursuer_observation_sizes(seat=0, pursuers=1):
    """Key -> length of the observation of pursuer `seat` (0 .. pursuers - 1) in a game of
    `pursuers` pursuers: PURSUER_OBSERVATION_SIZES for the one-against-one; in a team game its
    own pose and velocity, each teammate's in seat order, then the team's shared view."""
    names = pursuer_agents(pursuers)
    if isinstance(seat, bool) or not isinstance(seat, (int, np.integer)) \
            or not 0 <= seat < len(names):
        raise ValueError(f"seat must be a whole number from 0 to {len(names) - 1} (one per "
                         f"pursuer), got {seat!r}")
    if len(names) == 1:
        return PURSUER_OBSERVATION_SIZES
    task_sizes = intercept.observation_sizes(len(names))
    order = [names[seat]] + [name for name in names if name != names[seat]]
    own = [(f"{name}_{key}", task_sizes[f"{name}_{key}"]) for name in order
           for key in ("pose", "velocity")]
    shared = [(key, size) for key, size in task_sizes.items() if not key.startswith("pursuer")]
    return collections.OrderedDict(own + shared)


def evader_observation_sizes(pursuers=1):
    """Key -> length of E's observation in a game of `pursuers` pursuers:
    EVADER_OBSERVATION_SIZES for the one-against-one; with a team, each pursuer's pose, _fresh
    and _delay in seat order take P's place."""
    names = pursuer_agents(pursuers)
    if len(names) == 1:
        return EVADER_OBSERVATION_SIZES
    seen = [(f"{name}{suffix}", size) for name in names
            for suffix, size in (("_pose", 3), ("_pose_fresh", 1), ("_pose_delay", 1))]
    rest = list(EVADER_OBSERVATION_SIZES.items())
    return collections.OrderedDict(rest[:2] + seen + rest[5:])


def state_sizes(pursuers=1):
    """Key -> length of `state()` in a game of `pursuers` pursuers: STATE_SIZES for the
    one-against-one; with a team, each pursuer's 5 in seat order in P's place."""
    names = pursuer_agents(pursuers)
    if len(names) == 1:
        return STATE_SIZES
    return collections.OrderedDict([(name, 5) for name in names]
                                   + list(STATE_SIZES.items())[1:])


def check_pursuers(pursuers, pursuer=None):
    """`pursuers` as an int if it is a whole number from 1 to MAX_PURSUERS (and, with a built-in
    team `pursuer`, TEAM_POLICY_PURSUERS); else ValueError saying what each side allows."""
    try:
        pursuers = scene.check_pursuers(pursuers, "parallel_env")
    except ValueError:
        # The world's rule, said with what each side of this environment allows.
        raise ValueError(f"pursuers must be a whole number from 1 to {MAX_PURSUERS} (1: the "
                         f"one-against-one game; 2 to {MAX_PURSUERS}: a team of pursuer agents; "
                         f"a built-in team, pursuer=, plays with {TEAM_POLICY_PURSUERS}), got "
                         f"{pursuers!r}") from None
    if pursuer is not None and 1 < pursuers != TEAM_POLICY_PURSUERS:
        raise ValueError(f"a built-in team (pursuer={pursuer!r}) plays with pursuers="
                         f"{TEAM_POLICY_PURSUERS} only (the team planner plans for two), got "
                         f"pursuers={pursuers}; with {pursuers} pursuers every pursuer is an "
                         f"agent (pursuer=None)")
    return pursuers


def winner(outcome):
    """Who won a game that ended in `outcome`: "pursuer", "evader", or None (still running, or
    the time limit)."""
    if outcome is None or outcome == "timeout":
        return None
    if outcome in intercept.PURSUER_WINS:
        return "pursuer"
    return "evader" if outcome in intercept.EVADER_WINS else None


# What `_begin_step` gives in place of the built-in pursuers' wheels while `_defer_policy` is
# set: `vector` then asks the pursuers of all its games together (`lockstep.Cycles`).
DEFERRED = object()


class InterceptParallelEnv(pettingzoo.ParallelEnv):
    """P against E in one intercept task, as a PettingZoo parallel environment (module docstring
    for the spaces, rewards and ends).

    task: "dribble", "shot" or "random"; pursuers: how many pursuers, 1 (the one-against-one)
    to MAX_PURSUERS (a team: agents pursuer_0 ...); pursuer, evader: None (agents) or the name
    of a built-in policy (pursuer: one of PURSUER_POLICIES, or with pursuers=2 a team of
    TEAM_POLICIES that drives both seats), with pursuer_kwargs / evader_kwargs for it (at most
    one side built in); task_kwargs, environment_kwargs: as `suite.load` takes them (E and the
    number of pursuers are given here, not as task_kwargs["evader"] or ["pursuers"]);
    action_form: "wheels" or "velocity"; evader_shot: "action" or "rule";
    render_mode: None or one of RENDER_MODES, with width, height (pixels) and camera.
    `game` is the dm_control environment underneath (`game.task.outcome`, `game.physics`).
    """

    _defer_policy = False     # `vector`'s, for one `_begin_step` at a time

    metadata = {"name": "pursuit_mj_intercept_v0", "render_modes": list(RENDER_MODES),
                "render_fps": 10, "is_parallelizable": True}

    def __init__(self, task="dribble", *, pursuers=1, pursuer=None, evader=None,
                 pursuer_kwargs=None, evader_kwargs=None, task_kwargs=None,
                 environment_kwargs=None, action_form="wheels", evader_shot="action",
                 render_mode=None, width=640, height=480, camera="overview"):
        _check_choice("task", task, TASKS)
        self.pursuers = check_pursuers(pursuers, pursuer)
        _check_choice("action_form", action_form, ACTION_FORMS)
        _check_choice("evader_shot", evader_shot, EVADER_SHOTS)
        if render_mode is not None:
            if render_mode == "human" and not HAS_DISPLAY:
                raise ValueError("render_mode 'human' needs a display (DISPLAY is not set); "
                                 "valid render modes here: " + ", ".join(RENDER_MODES))
            _check_choice("render_mode", render_mode, RENDER_MODES)
        if pursuer is not None and self.pursuers == 1:
            _check_choice("pursuer", pursuer, PURSUER_POLICIES)
        elif pursuer is not None and pursuer not in TEAM_POLICIES:
            raise ValueError(f"unknown pursuer {pursuer!r} for a team of {self.pursuers} (a "
                             f"built-in team drives both seats); valid: "
                             f"{', '.join(TEAM_POLICIES)}")
        if evader is not None:
            _check_choice("evader", evader, evaders.NAMES)
        if pursuer is not None and evader is not None:
            raise ValueError("at most one side may be a built-in policy (pursuer= or evader=): "
                             f"with pursuer={pursuer!r} and evader={evader!r} nobody would act")
        for side, name, given in (("pursuer", pursuer, pursuer_kwargs),
                                  ("evader", evader, evader_kwargs)):
            if given and name is None:
                raise ValueError(f"{side}_kwargs given but {side} is an agent: name a built-in "
                                 f"{side} with {side}=")
        task_kwargs = dict(task_kwargs or {})
        if "evader" in task_kwargs:
            raise ValueError("give E with evader= (None for an agent, or one of "
                             f"{', '.join(evaders.NAMES)}), not with task_kwargs['evader']")
        if "pursuers" in task_kwargs:
            raise ValueError(f"give the number of pursuers with pursuers= (1 to "
                             f"{MAX_PURSUERS}), not with task_kwargs['pursuers']")
        if self.pursuers > 1:
            task_kwargs["pursuers"] = self.pursuers
        self.task_name = task
        self.action_form = action_form
        self.evader_shot = evader_shot
        self.render_mode = render_mode
        self.width, self.height, self.camera = width, height, camera
        self.pursuer_policy_name, self.evader_policy_name = pursuer, evader
        self._pursuer_kwargs = dict(pursuer_kwargs or {})
        self._evader_kwargs = dict(evader_kwargs or {})
        self._seat = _EvaderSeat(None if evader is None else
                                 (lambda: evaders.make(evader, **self._evader_kwargs)))
        self.game = suite.load("intercept", task, task_kwargs={**task_kwargs,
                                                                 "evader": self._seat},
                               environment_kwargs=environment_kwargs)
        self.pursuer_policy = None if pursuer is None else self._make_pursuer()
        self.pursuer_agents = pursuer_agents(self.pursuers)
        self.possible_agents = ([] if pursuer is not None else list(self.pursuer_agents)) \
            + ([] if evader is not None else ["evader"])
        self.agents = []
        self._check_render_size()
        self._spaces()
        self._shooter = evaders.make("rule_based")
        self._pursuer_noises = tuple(copy.deepcopy(self.game.task.observation_noise)
                                     for _ in self.pursuer_agents)
        self._ball_noise = copy.deepcopy(self.game.task.observation_noise)
        self._rng = None
        self._timestep = None
        self._viewer = None

    @property
    def evader_policy(self):
        """The built-in evader playing E (None when E is an agent)."""
        return self._seat.policy

    # Spaces ---------------------------------------------------------------------------------

    def observation_space(self, agent):
        """The Box of `agent`'s observation (module docstring)."""
        return self._observation_spaces[self._check_agent(agent)]

    def action_space(self, agent):
        """The Box of `agent`'s action: entries in [-1, 1] (module docstring)."""
        return self._action_spaces[self._check_agent(agent)]

    def _spaces(self):
        task = self.game.task
        bounds = observation_bounds.by_kind(task, self.game.physics, self.game.control_timestep())
        self._observation_sizes = {
            agent: pursuer_observation_sizes(seat, self.pursuers)
            for seat, agent in enumerate(self.pursuer_agents)}
        self._observation_sizes["evader"] = evader_observation_sizes(self.pursuers)
        self._bounds = {agent: observation_bounds.box(bounds, sizes)
                        for agent, sizes in self._observation_sizes.items()}
        self._observation_spaces = {agent: spaces.Box(*self._bounds[agent], dtype=np.float64)
                                    for agent in self.possible_agents}
        sizes = {agent: 2 for agent in self.pursuer_agents}
        sizes["evader"] = 3 if self.evader_shot == "action" else 2
        self._action_spaces = {agent: spaces.Box(-1.0, 1.0, (sizes[agent],), dtype=np.float32)
                               for agent in self.possible_agents}
        # PettingZoo's customary dicts, the same objects as the methods give.
        self.observation_spaces = dict(self._observation_spaces)
        self.action_spaces = dict(self._action_spaces)
        robot = [bounds["pose"][i] + bounds["velocity"][i] for i in (0, 1)]
        self._state_bounds = tuple(
            np.array(robot[i] * (self.pursuers + 1) + bounds["ball_position"][i]
                     + bounds["ball_velocity"][i] + bounds["evader_has_ball"][i]
                     + bounds["time"][i]) for i in (0, 1))
        self.state_space = spaces.Box(*self._state_bounds, dtype=np.float64)

    # Episode --------------------------------------------------------------------------------

    def reset(self, seed=None, options=None):
        """Starts a game: (observations, infos). seed: an int starting a new chain (module
        docstring), None for the chain's next game; options: {"new_chain": bool} or None (other
        keys are ignored)."""
        # Other keys are left alone: options are each environment's own, and PettingZoo's API
        # test passes one of its own.
        options = dict(options or {})
        if not isinstance(options.get("new_chain", False), bool):
            raise ValueError(f"options['new_chain'] must be True or False, got "
                             f"{options['new_chain']!r}")
        if seed is not None:
            if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
                raise ValueError(f"seed must be an integer >= 0 or None, got {seed!r}")
            self._rng = np.random.default_rng(int(seed))
        elif self._rng is None:
            self._rng = np.random.default_rng()     # unseeded: fresh entropy, as Gymnasium does
        if options.get("new_chain", seed is not None):
            self._seat.rebuild()
            if self.pursuer_policy is not None:
                self.pursuer_policy = self._make_pursuer()
        # The game's seed, one per pursuer's noise, then the ball's: the 1-v-1's three draws.
        game_seed, *pursuer_noise_seeds, ball_noise_seed = (
            int(s) for s in self._rng.integers(2**31 - 1, size=2 + self.pursuers))
        self.game.task.seed(game_seed)
        self._timestep = self.game.reset()
        if self.pursuer_policy is not None and callable(getattr(self.pursuer_policy, "reset",
                                                                None)):
            self.pursuer_policy.reset()
        for model, noise_seed in zip(self._pursuer_noises, pursuer_noise_seeds):
            model.reset(noise_seed)
        self._ball_noise.reset(ball_noise_seed)
        state = self.game.task.state
        self._pursuers_seen = tuple(intercept.Channel(np.array(p[:3], dtype=float))
                                    for p in state.pursuers)
        self._ball_seen = intercept.Channel(np.array([state.ball.x, state.ball.y, 0.0]))
        self.agents = list(self.possible_agents)
        observations = self._observations()
        if self.render_mode == "human":
            self.render()
        return observations, self._infos(None)

    def step(self, actions):
        """One control cycle: (observations, rewards, terminations, truncations, infos), each a
        dict over the agents that acted. `actions`: one action per agent in `agents`."""
        return self._end_step(self.game.step(self._begin_step(actions)))

    def _begin_step(self, actions):
        """The step up to the game's: checks `actions` (as `step` takes them), hands E's
        command to the task's evader seat and gives the pursuers' wheel commands in rad/s, (2,)
        (left, right) or (pursuers, 2), what `game.step` takes. `vector` steps many games at
        once between this and `_end_step`."""
        if not self.agents:
            raise RuntimeError("no game is under way: call reset() first (after a game ends, "
                               "agents is empty until the next reset)")
        if not isinstance(actions, dict):
            raise TypeError(f"actions must be a dict agent -> action over {self.agents}, got "
                            f"{type(actions).__name__}")
        for agent in actions:
            if agent not in self.agents:
                raise ValueError(f"unknown agent {agent!r} in actions; the agents acting: "
                                 f"{', '.join(self.agents)}")
        for agent in self.agents:
            if agent not in actions:
                raise ValueError(f"no action for agent {agent!r}; every agent in "
                                 f"{self.agents} acts each step")
        actions = {agent: self._check_action(agent, action) for agent, action in actions.items()}
        if "evader" in actions:
            self._seat.command = self._evader_command(actions["evader"])
        if self.pursuer_policy is None:
            wheels = [self._pursuer_wheels(agent, actions[agent])
                      for agent in self.pursuer_agents]
            wheels = wheels[0] if self.pursuers == 1 else np.stack(wheels)
        elif self._defer_policy:     # the batch asks every game's built-in pursuer at once
            return DEFERRED
        else:
            wheels = np.asarray(self.pursuer_policy(self._timestep), dtype=float)
        return wheels

    def _end_step(self, timestep):
        """The step after the game's: `timestep`, what `game.step` gave for `_begin_step`'s
        wheels, as `step`'s (observations, rewards, terminations, truncations, infos)."""
        self._timestep = timestep
        outcome = self.game.task.outcome
        won = winner(outcome) if timestep.last() else None
        payoff = float(timestep.reward) + (0.0 if won is None else
                                           (1.0 if won == "pursuer" else -1.0))
        terminated = timestep.last() and outcome not in (None, "timeout")
        truncated = timestep.last() and not terminated
        agents = list(self.agents)
        rewards = {agent: -payoff if agent == "evader" else payoff for agent in agents}
        observations = self._observations()
        terminations = dict.fromkeys(agents, bool(terminated))
        truncations = dict.fromkeys(agents, bool(truncated))
        infos = self._infos(outcome)
        if timestep.last():
            self.agents = []
        if self.render_mode == "human":
            self.render()
        return observations, rewards, terminations, truncations, infos

    def state(self):
        """The true state (`state_sizes(pursuers)`, float64): each pursuer's (P's) and E's x,
        y, theta, v, omega; the ball's x, y, vx, vy; evader_has_ball; time."""
        s = self.game.task.state
        team = [entry for p in s.pursuers for entry in p]
        raw = np.array([*team, *s.evader, *s.ball, float(s.evader_has_ball), s.time])
        return np.clip(raw, *self._state_bounds)

    # Rendering ------------------------------------------------------------------------------

    def render(self):
        """rgb_array: a (height, width, 3) uint8 frame from `camera`; human: the viewer updated,
        None; no render_mode: a warning, None."""
        if self.render_mode is None:
            logger.warn("render() called with no render_mode: pass render_mode= (one of "
                        f"{', '.join(RENDER_MODES)}) to parallel_env")
            return None
        physics = self.game.physics
        if self.render_mode == "rgb_array":
            return physics.render(self.height, self.width, camera_id=self.camera)
        if self._viewer is None:
            import mujoco.viewer
            self._viewer = mujoco.viewer.launch_passive(physics.model.ptr, physics.data.ptr)
        self._viewer.sync()
        return None

    def close(self):
        """Closes the human viewer if one is open; safe to call twice."""
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None

    # ----------------------------------------------------------------------------------------

    def _make_pursuer(self):
        if self.pursuers > 1:
            return pursuers.make_team(self.pursuer_policy_name, **self._pursuer_kwargs)
        return pursuers.make(self.pursuer_policy_name, **self._pursuer_kwargs)

    def _check_agent(self, agent):
        if agent not in self.possible_agents:
            raise ValueError(f"unknown agent {agent!r}; valid agents: "
                             f"{', '.join(self.possible_agents)}")
        return agent

    def _check_render_size(self):
        model = self.game.physics.model
        cameras = tuple(model.camera(i).name for i in range(model.ncam))
        _check_choice("camera", self.camera, cameras)
        for name, value in (("width", self.width), ("height", self.height)):
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value <= 0:
                raise ValueError(f"{name} must be a positive whole number of pixels, got "
                                 f"{value!r}")
        limit = (model.vis.global_.offwidth, model.vis.global_.offheight)
        if self.width > limit[0] or self.height > limit[1]:
            raise ValueError(f"frame {self.width}x{self.height} is larger than the scene's "
                             f"offscreen buffer {limit[0]}x{limit[1]}")

    def _check_action(self, agent, action):
        space = self._action_spaces[agent]
        entries = ("(left, right) wheel speeds" if self.action_form == "wheels"
                   else "(v, omega)") + (", shoot" if space.shape == (3,) else "")
        try:
            array = np.asarray(action, dtype=float)
        except (TypeError, ValueError):
            array = None
        if array is None or array.shape != space.shape:
            shape = None if array is None else array.shape
            raise ValueError(f"action for {agent!r} must have shape {space.shape}: {entries}, "
                             f"each in [-1, 1]; got shape {shape}: {action!r}")
        if not np.all(np.isfinite(array)):
            raise ValueError(f"action for {agent!r} must be finite ({entries}, each in [-1, 1]; "
                             f"values outside are clipped); got {action!r}")
        return np.clip(array, -1.0, 1.0)

    def _pursuer_wheels(self, agent, action):
        geometry = self.game.physics.geometry(agent)
        if self.action_form == "wheels":
            return action * geometry.max_wheel_speed_rad_s
        task = self.game.task
        left, right = geometry.wheel_speeds(action[0] * task.pursuer_speed_mps,
                                            action[1] * task.pursuer_max_omega_rad_s)
        return np.array([left, right])

    def _evader_command(self, action):
        task = self.game.task
        if self.action_form == "wheels":
            geometry = self.game.physics.geometry("evader")
            v, omega = geometry.body_velocity(*(action[:2] * geometry.max_wheel_speed_rad_s))
        else:
            v, omega = action[0] * task.evader_speed_mps, action[1] * task.evader_max_omega_rad_s
        if self.evader_shot == "action":
            shoot = bool(action[2] > 0.0)
        else:
            state = task.state
            shoot = bool(state.evader_has_ball and self._shooter.clear_shot(state))
        return EvaderCommand(float(v), float(omega), shoot)

    def _observations(self):
        state = self.game.task.state
        observations = {}
        seen = self._timestep.observation
        for agent in self.pursuer_agents:
            if agent in self.possible_agents:
                flat = np.concatenate([np.ravel(seen[key])
                                       for key in self._observation_sizes[agent]])
                observations[agent] = np.clip(flat, *self._bounds[agent])
        if "evader" in self.possible_agents:
            e, b = state.evader, state.ball
            team = []
            for p, channel, model in zip(state.pursuers, self._pursuers_seen,
                                         self._pursuer_noises):
                fresh = channel.receive(model((p.x, p.y, p.theta)))
                team += [*channel.z, float(fresh), float(channel.delay_cycles)]
            ball_fresh = self._ball_seen.receive(self._ball_noise((b.x, b.y, 0.0)))
            flat = np.array([
                *e, *team, *self._ball_seen.z[:2],
                float(ball_fresh), float(self._ball_seen.delay_cycles),
                float(state.evader_has_ball), state.time])
            observations["evader"] = np.clip(flat, *self._bounds["evader"])
        return {agent: observations[agent] for agent in self.agents}

    def _infos(self, outcome):
        return {agent: {"outcome": outcome, "winner": winner(outcome)} for agent in self.agents}


class _EvaderSeat:
    """The task's evader: a built-in policy, or the command the learner gave this cycle."""

    def __init__(self, build):
        self._build = build
        self.policy = None if build is None else build()
        self.command = _STOP

    def rebuild(self):
        """A fresh built-in policy (a new chain)."""
        if self._build is not None:
            self.policy = self._build()

    def reset(self, random_state):
        self.command = _STOP
        if self.policy is not None:
            self.policy.reset(random_state)

    def __call__(self, state):
        return self.command if self.policy is None else self.policy(state)


def _check_choice(name, value, allowed):
    if not isinstance(value, str) or value not in allowed:
        raise ValueError(f"unknown {name} {value!r}; valid: {', '.join(allowed)}")
