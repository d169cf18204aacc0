"""Many intercept games at once for learners: a Gymnasium `VectorEnv` for every id of
`pursuit_mj.gym`, and a batched PettingZoo parallel env, each stepping the physics of all its
games through one `mujoco.batch.Batch` call a control cycle (`game.lockstep.step_environments`
over a `world.batch.Lockstep`).

    import gymnasium
    import pursuit_mj.gym                                  # registers the ids and this batch
    envs = gymnasium.make_vec("pursuit_mj/InterceptDribble-v0", num_envs=64,
                              vectorization_mode="vector_entry_point", nthread=0)
    observations, infos = envs.reset(seed=0)               # (64, 16); env i seeded 0 + i
    observations, rewards, terminations, truncations, infos = envs.step(
        envs.action_space.sample())                        # actions (64, 2)

    from pursuit_mj import vector
    games = vector.parallel_vector_env(8, task="shot")     # P and E both learners, 8 games
    observations, infos = games.reset(seed=0)              # {"pursuer": (8, 16), "evader": ...}

| what                               | ids / call                       | built on             |
|------------------------------------|----------------------------------|----------------------|
| `LockstepVectorEnv`, the ids'      | pursuit_mj/Intercept{Task}-v0,   | `gymnasium.make(id)` |
| `vector_entry_point`               | Evade{Task}-v0,                  | num_envs times       |
|                                    | TeamIntercept{Task}-v0           |                      |
| `ParallelVectorEnv`                | `parallel_vector_env(num_envs,   | `multiagent.         |
|                                    | task, **parallel_env kwargs)`    | parallel_env` N times|

`LockstepVectorEnv` is Gymnasium's `SyncVectorEnv` of the same envs (it is one, with `step`
batched): the same spaces, metadata, seeds (`reset(seed=s)` gives env i the seed s + i, a list
one seed each, None none), autoreset (`autoreset_mode`, NEXT_STEP by default: the step after an
episode's end resets that env, ignores its action, and gives reward 0 and terminated, truncated
False), infos (a dict of arrays with their `_key` masks), TimeLimit truncation at
`max_episode_steps`, `render()` (a tuple of each env's frame), `call`, `get_attr`, `close()`.
Each game is bit for bit the game its env plays alone (tests/test_vector_env.py). An env steps
alone, through its own `step`, while the batch cannot stand in for its wrappers: Gymnasium's
env checker checks each env's first two steps, and a wrapper other than `make`'s own
(TimeLimit, OrderEnforcing, PassiveEnvChecker; e.g. render_mode="rgb_array_list" adds
RenderCollection) keeps its env out of the batch for good. Make kwargs are
the env's (`pursuit_mj.gym`), with `max_episode_steps` and these of the batch: `nthread`
threads step the physics (1; 0: all CPUs; the results depend on neither) and `autoreset_mode`
(Gymnasium's `AutoresetMode` or its value; `vector_kwargs` is refused by `make_vec` for a
vector entry point).

Speed: with nthread=1 the batch does the physics work of SyncVectorEnv, plus copying each game's
state in and out of the batch; what it gains is the threads of nthread on the physics, about
half of a step (the other half is each game's task, evader and observations, in Python, one game
after another).

A failure: when one env's step raises (a bad action, the physics turning invalid), every other
env's step is finished and recorded (its wrappers' counts, the batch's observations, rewards
and autoreset flags), then the exception of the first env that failed (the lowest index) is
raised, as `SyncVectorEnv` raises it. The failed env is left as its own `step` leaves it when it
raises; `reset()` starts every game afresh. (`SyncVectorEnv` would leave the envs after the
failed one unstepped; here the physics of every env has gone one cycle already.)
"""

import copy
import numbers

import gymnasium
import numpy as np
from gymnasium import error as gymnasium_error
from gymnasium.vector import AutoresetMode, SyncVectorEnv, VectorEnv
from gymnasium.vector.utils import batch_space, concatenate, iterate
from gymnasium.wrappers import OrderEnforcing, PassiveEnvChecker, TimeLimit

from pursuit_mj import gym, multiagent
from pursuit_mj.game import lockstep
from pursuit_mj.world import batch

# The wrappers of `gymnasium.make` whose step the batch does for them, before and after the game.
_BATCHED_WRAPPERS = (TimeLimit, OrderEnforcing, PassiveEnvChecker)


class LockstepVectorEnv(SyncVectorEnv):
    """`num_envs` copies of `env_id` (one of `pursuit_mj.gym`'s ids), each as
    `gymnasium.make(env_id, **kwargs)` builds it, stepped together (module docstring).

    num_envs: a whole number >= 1; nthread: threads stepping the physics, a whole number >= 0
    (0: all CPUs); autoreset_mode: as `SyncVectorEnv`'s. `envs` are the single envs,
    `games` their dm_control environments."""

    def __init__(self, env_id, num_envs, *, nthread=1, autoreset_mode=AutoresetMode.NEXT_STEP,
                 **kwargs):
        if env_id not in gym.IDS and env_id not in gym.TEAM_IDS:
            raise ValueError(f"env_id must be one of pursuit_mj.gym's ids "
                             f"({', '.join([*gym.IDS, *gym.TEAM_IDS])}), got {env_id!r}")
        num_envs = lockstep.check_rows(num_envs, "num_envs")
        nthread = _check_nthread(nthread)
        super().__init__([lambda: gymnasium.make(env_id, **kwargs)] * num_envs,
                         autoreset_mode=autoreset_mode)
        self._links = [_Link(env) for env in self.envs]
        self.games = [link.game for link in self._links]
        self._lockstep = _Lockstep(self.games, nthread, [link.env.game for link in self._links])

    def close_extras(self, **kwargs):
        """SyncVectorEnv's, after the built-in pursuers' tracks are set free."""
        self._lockstep.close()
        super().close_extras(**kwargs)

    def step(self, actions):
        """One control cycle of every env: (observations, rewards, terminations, truncations,
        infos), as `SyncVectorEnv.step` gives them. `actions`: one action per env, an array of
        `action_space`'s shape (num_envs, *single_action_space.shape)."""
        rows = list(iterate(self.action_space, _check_batch("actions", actions,
                                                            self.action_space.shape,
                                                            "one action per env")))
        mode = self.autoreset_mode
        if mode == AutoresetMode.DISABLED and self._autoreset_envs.any():
            raise AssertionError(f"autoreset_mode is DISABLED and envs "
                                 f"{np.flatnonzero(self._autoreset_envs).tolist()} have ended: "
                                 f"reset them (options={{'reset_mask': ...}}) before a step")
        resetting = (self._autoreset_envs.copy() if mode == AutoresetMode.NEXT_STEP
                     else np.zeros(self.num_envs, dtype=bool))
        outcomes, batched = {}, []
        for index, (env, link) in enumerate(zip(self.envs, self._links)):
            if resetting[index]:
                outcomes[index] = _attempt(env.reset)
            elif link.alone():
                outcomes[index] = _attempt(env.step, rows[index])
            else:
                batched.append(index)
        outcomes.update(self._lockstep.step(
            batched, lambda index: self._links[index].begin(rows[index]),
            lambda index, timestep: self._links[index].end(timestep)))
        infos, failure = {}, None
        for index in range(self.num_envs):
            outcome = outcomes[index]
            if isinstance(outcome, Exception):
                failure = outcome if failure is None else failure
                continue
            if resetting[index]:
                self._env_obs[index], info = outcome
                self._rewards[index] = 0.0
                self._terminations[index] = False
                self._truncations[index] = False
            else:
                (self._env_obs[index], self._rewards[index], self._terminations[index],
                 self._truncations[index], info) = outcome
                if mode == AutoresetMode.SAME_STEP and (self._terminations[index]
                                                        or self._truncations[index]):
                    infos = self._add_info(infos, {"final_obs": self._env_obs[index],
                                                   "final_info": info}, index)
                    reset = _attempt(self.envs[index].reset)
                    if isinstance(reset, Exception):
                        failure = reset if failure is None else failure
                        continue
                    self._env_obs[index], info = reset
            infos = self._add_info(infos, info, index)
        if all(obs is not None for obs in self._env_obs):
            # (An env never reset has no observation to gather: its step failed.)
            self._observations = concatenate(self.single_observation_space, self._env_obs,
                                             self._observations)
        self._autoreset_envs = np.logical_or(self._terminations, self._truncations)
        if failure is not None:
            raise failure
        return (copy.deepcopy(self._observations) if self.copy else self._observations,
                np.copy(self._rewards), np.copy(self._terminations), np.copy(self._truncations),
                infos)


def intercept_vector_env(num_envs, task="dribble", **kwargs):
    """pursuit_mj/Intercept{Task}-v0's vector entry point: a `LockstepVectorEnv` of
    `num_envs` of them (task: one of `multiagent.TASKS`; kwargs as `LockstepVectorEnv`'s)."""
    return LockstepVectorEnv(_env_id("Intercept", task), num_envs, task=task, **kwargs)


def evade_vector_env(num_envs, task="dribble", **kwargs):
    """pursuit_mj/Evade{Task}-v0's vector entry point (as `intercept_vector_env`)."""
    return LockstepVectorEnv(_env_id("Evade", task), num_envs, task=task, **kwargs)


def team_intercept_vector_env(num_envs, task="dribble", **kwargs):
    """pursuit_mj/TeamIntercept{Task}-v0's vector entry point (as `intercept_vector_env`)."""
    return LockstepVectorEnv(_env_id("TeamIntercept", task), num_envs, task=task, **kwargs)


def parallel_vector_env(num_envs, task="dribble", *, nthread=1, **kwargs):
    """A `ParallelVectorEnv` of `num_envs` intercept games of task `task`; nthread as
    `LockstepVectorEnv`'s, kwargs as `multiagent.parallel_env`'s (the same for every game)."""
    return ParallelVectorEnv(num_envs, task, nthread=nthread, **kwargs)


class ParallelVectorEnv:
    """`num_envs` `multiagent.InterceptParallelEnv`s stepped together, every agent's data a
    batched array: observations {agent: (num_envs, *obs shape) float64}, rewards {agent:
    (num_envs,) float64}, terminations and truncations {agent: (num_envs,) bool}, infos
    {agent: Gymnasium's vector infos, a dict of (num_envs,) arrays with their `_key` masks}, and
    actions {agent: (num_envs, *action shape)}, every agent of `possible_agents` in each.

    This is Gymnasium's vector convention (seeds, autoreset NEXT_STEP, infos) applied per agent
    of the parallel env: the simplest a learner of either side expects, one batched array per
    agent for its own network. SuperSuit's convention (a VectorEnv over the agents, each agent
    a row) needs every agent to share one observation and one action space; P's and E's differ.
    As games restart on their own, `agents` is always `possible_agents`. Each game is bit for
    bit the game its env plays alone; a failure as the module docstring says.

    num_envs: a whole number >= 1; task and kwargs: as `multiagent.parallel_env` takes them;
    nthread as `LockstepVectorEnv`'s. `envs` are the parallel envs."""

    # Gymnasium's gathering of infos, for the infos of each agent.
    _add_info = VectorEnv._add_info

    def __init__(self, num_envs, task="dribble", *, nthread=1, **kwargs):
        self.num_envs = lockstep.check_rows(num_envs, "num_envs")
        nthread = _check_nthread(nthread)
        self.envs = [multiagent.parallel_env(task, **kwargs) for _ in range(self.num_envs)]
        first = self.envs[0]
        self.possible_agents = list(first.possible_agents)
        self.agents = list(self.possible_agents)
        self.metadata = {**first.metadata, "autoreset_mode": AutoresetMode.NEXT_STEP}
        self.render_mode = first.render_mode
        self.single_observation_spaces = {a: first.observation_space(a) for a in self.agents}
        self.single_action_spaces = {a: first.action_space(a) for a in self.agents}
        self.observation_spaces = {agent: batch_space(space, self.num_envs)
                                   for agent, space in self.single_observation_spaces.items()}
        self.action_spaces = {agent: batch_space(space, self.num_envs)
                              for agent, space in self.single_action_spaces.items()}
        self.single_state_space = first.state_space
        self.state_space = batch_space(first.state_space, self.num_envs)
        self._lockstep = _Lockstep([env.game for env in self.envs], nthread, self.envs)
        self._last = [None] * self.num_envs      # each game's latest (observations, infos)
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._started = False

    def observation_space(self, agent):
        """The batched Box of `agent`'s observations, (num_envs, *its single shape)."""
        return self.observation_spaces[self._check_agent(agent)]

    def action_space(self, agent):
        """The batched Box of `agent`'s actions, (num_envs, *its single shape), in [-1, 1]."""
        return self.action_spaces[self._check_agent(agent)]

    def reset(self, seed=None, options=None):
        """Starts a game in every env: (observations, infos) batched as the class docstring
        says. seed: None (each game's chain goes on, or fresh entropy), an int s (game i gets
        s + i) or a list of num_envs ints or Nones; options: each env's, as it takes them."""
        seeds = _seeds(seed, self.num_envs)
        self._last = [env.reset(seed=s, options=options) for env, s in zip(self.envs, seeds)]
        self._autoreset[:] = False
        self._started = True
        observations = self._batched(0)
        return observations, self._gathered([last[1] for last in self._last])

    def step(self, actions):
        """One control cycle of every game: (observations, rewards, terminations, truncations,
        infos), batched as the class docstring says. `actions`: {agent: (num_envs, *its action
        shape)} for every agent; a game that ended the step before starts afresh instead,
        ignoring its actions, with reward 0 and terminations, truncations False."""
        if not self._started:
            raise RuntimeError("no games are under way: call reset() first")
        actions = self._check_actions(actions)
        outcomes, stepping = {}, []
        for index, env in enumerate(self.envs):
            if self._autoreset[index]:
                outcomes[index] = _attempt(env.reset)
            else:
                stepping.append(index)
        outcomes.update(self._lockstep.step(
            stepping,
            lambda index: self.envs[index]._begin_step(
                {agent: actions[agent][index] for agent in self.agents}),
            lambda index, timestep: self.envs[index]._end_step(timestep)))
        shape = (self.num_envs,)
        rewards = {agent: np.zeros(shape) for agent in self.agents}
        terminations = {agent: np.zeros(shape, dtype=bool) for agent in self.agents}
        truncations = {agent: np.zeros(shape, dtype=bool) for agent in self.agents}
        infos, failure = [None] * self.num_envs, None
        for index in range(self.num_envs):
            outcome = outcomes[index]
            if isinstance(outcome, Exception):
                failure = outcome if failure is None else failure
                infos[index] = {}
                continue
            if self._autoreset[index]:
                self._last[index] = outcome
                self._autoreset[index] = False
            else:
                observation, reward, terminated, truncated, info = outcome
                self._last[index] = (observation, info)
                for agent in self.agents:
                    rewards[agent][index] = reward[agent]
                    terminations[agent][index] = terminated[agent]
                    truncations[agent][index] = truncated[agent]
                self._autoreset[index] = any(terminated.values()) or any(truncated.values())
            infos[index] = self._last[index][1]
        if failure is not None:
            raise failure
        return self._batched(0), rewards, terminations, truncations, self._gathered(infos)

    def state(self):
        """Every game's true state (`multiagent.InterceptParallelEnv.state`), (num_envs, *)."""
        return np.stack([env.state() for env in self.envs])

    def render(self):
        """Each game's frame, as its env's render() gives it: a tuple of num_envs."""
        return tuple(env.render() for env in self.envs)

    def close(self):
        """Closes every env; safe to call twice."""
        self._lockstep.close()
        for env in self.envs:
            env.close()

    def _batched(self, item):
        return {agent: np.stack([last[item][agent] for last in self._last])
                for agent in self.agents}

    def _gathered(self, infos):
        gathered = {}
        for agent in self.agents:
            out = {}
            for index, info in enumerate(infos):
                if agent in info:
                    out = self._add_info(out, info[agent], index)
            gathered[agent] = out
        return gathered

    def _check_agent(self, agent):
        if agent not in self.possible_agents:
            raise ValueError(f"unknown agent {agent!r}; valid agents: "
                             f"{', '.join(self.possible_agents)}")
        return agent

    def _check_actions(self, actions):
        if not isinstance(actions, dict) or set(actions) != set(self.agents):
            given = sorted(actions) if isinstance(actions, dict) else type(actions).__name__
            raise ValueError(f"actions must be a dict agent -> (num_envs, ...) array over every "
                             f"agent ({', '.join(self.agents)}), got {given}")
        return {agent: _check_batch(f"actions[{agent!r}]", actions[agent],
                                    self.action_spaces[agent].shape, "one action per game")
                for agent in self.agents}


class _Lockstep:
    """The dm_control environments `games` stepped together through one `world.batch.Lockstep`
    of `nthread` threads; `parallel` the parallel env of each, whose built-in pursuer (the
    Evade ids') is asked for its command together with the other games' (`lockstep.Cycles`:
    their filters and plans in shared batch calls, the numbers of each asked alone)."""

    def __init__(self, games, nthread, parallel):
        self.games, self.parallel = list(games), list(parallel)
        self.stepper = batch.Lockstep([game.physics for game in self.games], nthread=nthread)
        self.cycles = lockstep.Cycles(len(self.games))

    def step(self, indices, begin, end):
        """Steps the games listed by `indices`: `begin(index)` gives a game's action, then the
        game steps (`lockstep.step_environments`), then `end(index, timestep)` gives its result.
        Gives {index: the result, or the exception that stopped any of the three}."""
        out, actions, stepping = {}, [], []
        for index in indices:
            self.parallel[index]._defer_policy = True
            try:
                action = _attempt(begin, index)
            finally:
                self.parallel[index]._defer_policy = False
            if isinstance(action, Exception):
                out[index] = action
                continue
            actions.append(action)
            stepping.append(index)
            physics = self.games[index].physics
            if self.stepper.physics[index] is not physics:
                self.stepper.assign(index, physics)
        actions, stepping = self._policy_wheels(actions, stepping, out)
        stepped = lockstep.step_environments(self.games, actions, self.stepper, stepping)
        for index, timestep in stepped.items():
            out[index] = (timestep if isinstance(timestep, Exception)
                          else _attempt(end, index, timestep))
        return out


    def _policy_wheels(self, actions, stepping, out):
        """The actions with each deferred built-in pursuer's wheels in place (its cycle driven
        with the others' where it has steps, else called); a pursuer that raised drops its game
        from `stepping` into `out`."""
        deferred = [(index, self.parallel[index]) for index, action in zip(stepping, actions)
                    if action is multiagent.DEFERRED]
        if not deferred:
            return actions, stepping
        asked = self.cycles.commands([(index, env.pursuer_policy, env._timestep)
                                      for index, env in deferred])
        for index, env in deferred:
            if index not in asked:
                asked[index] = _attempt(env.pursuer_policy, env._timestep)
        kept_actions, kept = [], []
        for index, action in zip(stepping, actions):
            if action is multiagent.DEFERRED:
                wheels = asked[index]
                if isinstance(wheels, Exception):
                    out[index] = wheels
                    continue
                action = np.asarray(wheels, dtype=float)
            kept_actions.append(action)
            kept.append(index)
        return kept_actions, kept

    def close(self):
        """Sets the pursuers' tracks free of the shared batches."""
        self.cycles.release()


class _Link:
    """One env of `gymnasium.make`, as the batch steps it: the work of its wrappers before and
    after the game's step, around its unwrapped env's `_begin_step` and `_end_step`."""

    def __init__(self, env):
        self.wrappers = []
        while isinstance(env, gymnasium.Wrapper):
            self.wrappers.append(env)
            env = env.env
        self.env = env
        self.game = env.game.game
        self._known = all(type(wrapper) in _BATCHED_WRAPPERS for wrapper in self.wrappers)

    def alone(self):
        """Whether the env must step alone, through its own `step`: a wrapper the batch does
        not stand in for, the env checker's first two steps (it checks what they give), or
        frames recorded between cycles (a `substep_observer`, which the batch refuses)."""
        if not self._known or self.game.physics.substep_observer is not None:
            return True
        return any(type(wrapper) is PassiveEnvChecker
                   and not (wrapper.checked_step and wrapper.checked_data_reuse)
                   for wrapper in self.wrappers)

    def begin(self, action):
        """The env's step up to the game's: the wheel commands for `game.step`."""
        for wrapper in self.wrappers:
            if type(wrapper) is OrderEnforcing and not wrapper._has_reset:
                raise gymnasium_error.ResetNeeded("Cannot call env.step() before calling "
                                                  "env.reset()")
        return self.env._begin_step(action)

    def end(self, timestep):
        """The env's step after the game's: (observation, reward, terminated, truncated, info)
        as its wrapped `step` gives them."""
        observation, reward, terminated, truncated, info = self.env._end_step(timestep)
        for wrapper in reversed(self.wrappers):
            if type(wrapper) is TimeLimit:
                wrapper._elapsed_steps += 1
                if wrapper._elapsed_steps >= wrapper._max_episode_steps:
                    truncated = True
        return observation, reward, terminated, truncated, info


def _attempt(function, *args):
    """`function(*args)`, or the exception it raised (one game's failure stops only it)."""
    try:
        return function(*args)
    except Exception as error:  # noqa: BLE001 - raised after the other games' steps
        return error


def _env_id(prefix, task):
    if not isinstance(task, str) or task not in multiagent.TASKS:
        raise ValueError(f"unknown task {task!r}; valid: {', '.join(multiagent.TASKS)}")
    return f"pursuit_mj/{prefix}{task.capitalize()}-v0"


def _check_nthread(nthread):
    if isinstance(nthread, bool) or not isinstance(nthread, numbers.Integral) or nthread < 0:
        raise ValueError(f"nthread must be a whole number >= 0 (threads stepping the physics; "
                         f"0: all CPUs), got {nthread!r}")
    return int(nthread)


def _check_batch(what, value, shape, entries):
    """`value` as an array of `shape`; else ValueError naming `what` and the shape allowed."""
    try:
        array = np.asarray(value)
    except (TypeError, ValueError):
        array = None
    if array is None or array.shape != shape or array.dtype.kind not in "biuf":
        got = "no numeric array" if array is None else f"shape {array.shape} of {array.dtype}"
        raise ValueError(f"{what} must be a numeric array of shape {shape} ({entries}, each "
                         f"entry in [-1, 1]), got {got}")
    return array


def _seeds(seed, count):
    """Gymnasium's vector seeds: None -> None each; an int s -> s, s + 1, ...; a list as it is
    (of `count`)."""
    if seed is None:
        return [None] * count
    if isinstance(seed, numbers.Integral) and not isinstance(seed, bool):
        return [int(seed) + i for i in range(count)]
    if not isinstance(seed, (list, tuple)) or len(seed) != count:
        raise ValueError(f"seed must be None, a whole number, or a list of {count} seeds (one "
                         f"per env, each a whole number or None), got {seed!r}")
    return list(seed)
