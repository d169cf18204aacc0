"""Gymnasium ids for one side of the intercept game, registered when this module is imported.

    import gymnasium
    import pursuit_mj.gym                                  # registers the ids below
    env = gymnasium.make("pursuit_mj/InterceptDribble-v0")  # P's side, against the rule-based E
    env = gymnasium.make("pursuit_mj/EvadeRandom-v0", pursuer="equal_preference")   # E's side
    env = gymnasium.make("pursuit_mj/TeamInterceptShot-v0")   # both pursuers of a team of two

| id                                 | the learner | the other side (a make kwarg)                |
|------------------------------------|-------------|----------------------------------------------|
| pursuit_mj/Intercept{Task}-v0      | P           | evader= one of evaders.NAMES ("rule_based")  |
| pursuit_mj/Evade{Task}-v0          | E           | pursuer= one of multiagent.PURSUER_POLICIES  |
|                                    |             | ("self_adaptive")                            |
| pursuit_mj/TeamIntercept{Task}-v0  | the team of | evader= one of evaders.NAMES ("rule_based")  |
|                                    | pursuers    |                                              |

{Task} is Dribble, Shot or Random (the tasks of `suite`). Every other make kwarg is the parallel
environment's (`multiagent.InterceptParallelEnv`: task_kwargs, action_form, evader_shot,
pursuer_kwargs / evader_kwargs, render_mode, width, height, camera), and so are the spaces,
rewards and ends: actions in [-1, 1], observations in real units with the bounds the game
allows, the learner's side of the zero-sum reward. A real end arrives as `terminated`, the time
limit as `truncated`; `info` carries "outcome" (None while the game runs) and "winner"
("pursuer", "evader" or None). Each id's `max_episode_steps` is the game's time limit in control
cycles (30 s / 0.1 s = 300, `MAX_EPISODE_STEPS`), so Gymnasium's `TimeLimit` and the game
truncate at the same step; a task_kwargs time limit other than 30 s needs
`gymnasium.make(..., max_episode_steps=...)` to match.

The team ids (TEAM_IDS) give one learner every pursuer of a team game (`pursuers=`, 2 by
default, up to `multiagent.MAX_PURSUERS`): its action is a Box (pursuers, 2) in [-1, 1], row i
pursuer_i's action as P's (`action_form` as above); its observation the team's view, the team
task's own observation laid end to end (`intercept.observation_sizes(pursuers)`: each
pursuer's pose and velocity in seat order, then the shared view of E and the ball, float64,
shape (5 pursuers + 11,)); its reward the team's payoff J with the +-1 at the end.

Many at once: `gymnasium.make_vec(id, num_envs)` (vectorization_mode None or
"vector_entry_point") gives `pursuit_mj.vector.LockstepVectorEnv`, Gymnasium's SyncVectorEnv of
the same envs with the physics of all of them stepped in one batch call a cycle (make kwargs
`nthread`, `autoreset_mode` beside the env's); vectorization_mode="sync" gives SyncVectorEnv.

Seeds: `reset(seed=s)` seeds the environment's `np_random` and starts a new chain (a learning
pursuer is made afresh); `reset()` plays the chain's next game from `np_random`, and a learning
pursuer keeps what it learned, as in Table 1's chains.
"""

import gymnasium
import numpy as np

from pursuit_mj import multiagent
from pursuit_mj.game import scenario

# The game's time limit in control cycles: what each id's TimeLimit counts to.
MAX_EPISODE_STEPS = round(scenario.TIME_LIMIT_S / scenario.CONTROL_PERIOD_S)

IDS = {}     # id -> (side the learner plays, task)
for _task in multiagent.TASKS:
    for _side, _prefix in (("pursuer", "Intercept"), ("evader", "Evade")):
        IDS[f"pursuit_mj/{_prefix}{_task.capitalize()}-v0"] = (_side, _task)
# id -> task: the team's side, one learner playing every pursuer.
TEAM_IDS = {f"pursuit_mj/TeamIntercept{_task.capitalize()}-v0": _task
            for _task in multiagent.TASKS}
# Each entry point's batch (`pursuit_mj.vector`), what `gymnasium.make_vec` builds by default.
VECTOR_ENTRY_POINTS = {"InterceptEnv": "intercept_vector_env", "EvadeEnv": "evade_vector_env",
                       "TeamInterceptEnv": "team_intercept_vector_env"}


class _OneSideEnv(gymnasium.Env):
    """One side of an `InterceptParallelEnv`, the other a built-in policy."""

    metadata = {"render_modes": list(multiagent.RENDER_MODES),
                "render_fps": multiagent.InterceptParallelEnv.metadata["render_fps"]}
    agent = None        # "pursuer" or "evader": the side the learner plays

    def __init__(self, task="dribble", render_mode=None, **kwargs):
        self.game = multiagent.parallel_env(task, render_mode=render_mode, **kwargs)
        if self.game.possible_agents != [self.agent]:
            other = "evader" if self.agent == "pursuer" else "pursuer"
            raise ValueError(f"{type(self).__name__} plays {self.agent}'s side against a "
                             f"built-in {other}: {other}= must name one, not None")
        self.render_mode = render_mode
        self.observation_space = self.game.observation_space(self.agent)
        self.action_space = self.game.action_space(self.agent)

    def reset(self, *, seed=None, options=None):
        """Starts a game: (observation, info); module docstring for the seeds."""
        super().reset(seed=seed)
        observations, infos = _reset_game(self, seed, options)
        return observations[self.agent], infos[self.agent]

    def step(self, action):
        """One control cycle: (observation, reward, terminated, truncated, info)."""
        return self._end_step(self.game.game.step(self._begin_step(action)))

    def _begin_step(self, action):
        """The step up to the game's: the wheel commands (rad/s) for `game.game.step`
        (`multiagent.InterceptParallelEnv._begin_step`)."""
        return self.game._begin_step({self.agent: action})

    def _end_step(self, timestep):
        """The step after the game's: `timestep` as `step`'s five."""
        observations, rewards, terminations, truncations, infos = self.game._end_step(timestep)
        return (observations[self.agent], rewards[self.agent], terminations[self.agent],
                truncations[self.agent], infos[self.agent])

    def render(self):
        """As the parallel environment's render()."""
        return self.game.render()

    def close(self):
        self.game.close()


class InterceptEnv(_OneSideEnv):
    """P's side against a built-in evader (evader=, default "rule_based")."""

    agent = "pursuer"

    def __init__(self, task="dribble", evader="rule_based", render_mode=None, **kwargs):
        super().__init__(task, render_mode=render_mode, evader=evader, **kwargs)


class EvadeEnv(_OneSideEnv):
    """E's side against a built-in pursuer (pursuer=, default "self_adaptive")."""

    agent = "evader"

    def __init__(self, task="dribble", pursuer="self_adaptive", render_mode=None, **kwargs):
        super().__init__(task, render_mode=render_mode, pursuer=pursuer, **kwargs)


class TeamInterceptEnv(gymnasium.Env):
    """The team's side, one learner driving every pursuer (module docstring), against a built-in
    evader (evader=, default "rule_based"). pursuers: 2 to `multiagent.MAX_PURSUERS`."""

    metadata = _OneSideEnv.metadata

    def __init__(self, task="dribble", pursuers=2, evader="rule_based", render_mode=None,
                 **kwargs):
        if isinstance(pursuers, (int, np.integer)) and not isinstance(pursuers, bool) \
                and pursuers == 1:
            raise ValueError(f"{type(self).__name__} plays a team: pursuers must be a whole "
                             f"number from 2 to {multiagent.MAX_PURSUERS}, got 1 (a lone "
                             "pursuer is the pursuit_mj/Intercept{Task}-v0 ids)")
        if "pursuer" in kwargs:
            raise ValueError(f"{type(self).__name__} is the team's side: the learner plays "
                             f"every pursuer, so pursuer= is not taken, got "
                             f"pursuer={kwargs['pursuer']!r}")
        if evader is None:
            raise ValueError(f"{type(self).__name__} plays the team's side against a built-in "
                             f"evader: evader= must name one, not None")
        self.game = multiagent.parallel_env(task, pursuers=pursuers, evader=evader,
                                            render_mode=render_mode, **kwargs)
        self.render_mode = render_mode
        self.agents = tuple(self.game.pursuer_agents)
        # The team's view is pursuer_0's, which lists the team in seat order as the task does.
        self.observation_space = self.game.observation_space(self.agents[0])
        self.action_space = gymnasium.spaces.Box(-1.0, 1.0, (len(self.agents), 2),
                                                 dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        """Starts a game: (observation, info); module docstring for the seeds."""
        super().reset(seed=seed)
        observations, infos = _reset_game(self, seed, options)
        return observations[self.agents[0]], infos[self.agents[0]]

    def step(self, action):
        """One control cycle: (observation, reward, terminated, truncated, info); `action`
        (pursuers, 2), row i pursuer_i's."""
        return self._end_step(self.game.game.step(self._begin_step(action)))

    def _begin_step(self, action):
        """The step up to the game's: checks `action` and gives the wheel commands (rad/s) for
        `game.game.step` (`multiagent.InterceptParallelEnv._begin_step`)."""
        try:
            rows = np.asarray(action, dtype=float)
        except (TypeError, ValueError):
            rows = None
        if rows is None or rows.shape != self.action_space.shape:
            shape = None if rows is None else rows.shape
            raise ValueError(f"action must have shape {self.action_space.shape}: one row per "
                             f"pursuer ({', '.join(self.agents)}), each in [-1, 1]; got shape "
                             f"{shape}: {action!r}")
        return self.game._begin_step(dict(zip(self.agents, rows)))

    def _end_step(self, timestep):
        """The step after the game's: `timestep` as `step`'s five, pursuer_0's (the team's)."""
        observations, rewards, terminations, truncations, infos = self.game._end_step(timestep)
        first = self.agents[0]
        return (observations[first], rewards[first], terminations[first], truncations[first],
                infos[first])

    def render(self):
        """As the parallel environment's render()."""
        return self.game.render()

    def close(self):
        self.game.close()


def _reset_game(env, seed, options):
    """Resets `env`'s parallel game from `env.np_random` (already seeded by Gymnasium's reset):
    a seed starts a new chain unless options say {"new_chain": False}; without one the chain
    goes on. Returns the game's (observations, infos)."""
    new_chain = seed is not None
    if options is not None and "new_chain" in options:
        new_chain = options["new_chain"]
    game_seed = int(env.np_random.integers(2**31 - 1))
    return env.game.reset(seed=game_seed, options={"new_chain": new_chain})


def register():
    """Registers the ids of IDS and TEAM_IDS with Gymnasium (done on import; registering again
    is a no-op)."""
    entries = {env_id: ("InterceptEnv" if side == "pursuer" else "EvadeEnv", task)
               for env_id, (side, task) in IDS.items()}
    entries.update({env_id: ("TeamInterceptEnv", task) for env_id, task in TEAM_IDS.items()})
    for env_id, (entry, task) in entries.items():
        if env_id not in gymnasium.registry:
            vector = f"pursuit_mj.vector:{VECTOR_ENTRY_POINTS[entry]}"
            gymnasium.register(id=env_id, entry_point=f"pursuit_mj.gym:{entry}",
                               vector_entry_point=vector, kwargs={"task": task},
                               max_episode_steps=MAX_EPISODE_STEPS)


register()
