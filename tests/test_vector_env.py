"""The batched vector envs (`pursuit_mj.vector`): each plays, step for step and bit for bit, what
Gymnasium's SyncVectorEnv of the same envs plays (or N parallel envs stepped alone), with the
physics of all of them in one batch call a cycle."""

import gymnasium
import numpy as np
import pytest
from dm_control.rl import control
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import pursuit_mj.gym as registered
from pursuit_mj import multiagent, vector

# Games of 3 s (30 cycles), so that a few hundred steps cross many episode ends.
SHORT = {"task_kwargs": {"time_limit_s": 3.0}, "max_episode_steps": 30}
STEPS = 300


def _make(env_id, num_envs, mode="vector_entry_point", **kwargs):
    return gymnasium.make_vec(env_id, num_envs, vectorization_mode=mode, **kwargs)


def _pair(env_id, num_envs, autoreset_mode=None, **kwargs):
    """(the batch, Gymnasium's SyncVectorEnv) of the same envs."""
    extra = {} if autoreset_mode is None else {"autoreset_mode": autoreset_mode}
    return (_make(env_id, num_envs, **kwargs, **extra),
            _make(env_id, num_envs, "sync", vector_kwargs=extra, **kwargs))


def _assert_same(ours, theirs, where):
    """Equal to the last bit: arrays (dtype and values), dicts (keys in order, then values)."""
    if isinstance(theirs, dict):
        assert list(ours) == list(theirs), where
        for key in theirs:
            _assert_same(ours[key], theirs[key], f"{where}[{key!r}]")
    elif isinstance(theirs, tuple):
        assert len(ours) == len(theirs), where
        for i, (a, b) in enumerate(zip(ours, theirs)):
            _assert_same(a, b, f"{where}[{i}]")
    else:
        assert type(ours) is type(theirs), where
        if isinstance(theirs, np.ndarray):
            assert ours.dtype == theirs.dtype and ours.shape == theirs.shape, where
            if theirs.dtype == object:
                assert all(_same_object(a, b, where) for a, b in zip(ours, theirs)), where
            else:
                assert np.array_equal(ours, theirs), where
        else:
            assert ours == theirs, where


def _same_object(a, b, where):
    _assert_same(a, b, where)
    return True


@pytest.fixture
def batched_steps(monkeypatch):
    """How many env steps went through the batch's one physics call (a list, filled as they
    go)."""
    counted = []
    original = vector.lockstep.step_environments

    def counting(envs, actions, stepper, indices):
        counted.append(len(indices))
        return original(envs, actions, stepper, indices)

    monkeypatch.setattr(vector.lockstep, "step_environments", counting)
    return counted


def test_make_vec_gives_the_batch_and_sync_keeps_gymnasium_s_own():
    env_id = "pursuit_mj/InterceptDribble-v0"
    ours, theirs = _pair(env_id, 3)
    assert type(ours) is vector.LockstepVectorEnv and type(theirs) is SyncVectorEnv
    assert type(_make(env_id, 2, None)) is vector.LockstepVectorEnv     # the default
    for name in ("single_observation_space", "single_action_space", "observation_space",
                 "action_space", "metadata", "render_mode", "num_envs"):
        assert getattr(ours, name) == getattr(theirs, name), name
    assert ours.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    assert ours.action_space.shape == (3, 2) and ours.observation_space.shape == (3, 16)
    # Each copy as gymnasium.make builds it, with the id's TimeLimit.
    assert repr(ours.envs[0]) == repr(theirs.envs[0])
    assert ours.envs[0]._max_episode_steps == registered.MAX_EPISODE_STEPS == 300
    assert ours.spec.id == env_id and ours.spec.kwargs["vectorization_mode"] == "vector_entry_point"
    for entry in registered.VECTOR_ENTRY_POINTS.values():
        assert callable(getattr(vector, entry))
    for env_id in [*registered.IDS, *registered.TEAM_IDS]:
        assert gymnasium.spec(env_id).vector_entry_point.startswith("pursuit_mj.vector:")


CASES = [
    # The TimeLimit ends P's games at 20 cycles, before the game's own 3 s: truncated, no outcome.
    pytest.param("pursuit_mj/InterceptDribble-v0", 3, {"max_episode_steps": 20}, "truncated",
                 id="InterceptDribble-3"),
    # E, acting at random, is soon caught or shoots wide.
    pytest.param("pursuit_mj/EvadeShot-v0", 2, {}, "terminated", id="EvadeShot-2"),
    pytest.param("pursuit_mj/TeamInterceptRandom-v0", 2, {"nthread": 0}, "truncated",
                 id="TeamInterceptRandom-2-all-cpus"),
]


@pytest.mark.parametrize(("env_id", "num_envs", "kwargs", "end"), CASES)
def test_the_batch_plays_what_sync_vector_env_plays_step_for_step(env_id, num_envs, kwargs, end,
                                                                  batched_steps):
    nthread = {"nthread": kwargs.pop("nthread")} if "nthread" in kwargs else {}
    ours = _make(env_id, num_envs, **{**SHORT, **kwargs}, **nthread)
    theirs = _make(env_id, num_envs, "sync", **{**SHORT, **kwargs})
    _assert_same(ours.reset(seed=7), theirs.reset(seed=7), "reset(seed=7)")
    ours.action_space.seed(11)
    ends = {"terminated": 0, "truncated": 0}
    for step in range(STEPS):
        if step == 100:     # the chains go on, from each env's own np_random
            _assert_same(ours.reset(), theirs.reset(), "reset()")
        if step == 200:     # a seed each, or none
            seeds = [3] + [None] * (num_envs - 2) + [40]
            _assert_same(ours.reset(seed=seeds), theirs.reset(seed=seeds), "reset(seeds)")
        actions = ours.action_space.sample()
        got = ours.step(actions)
        _assert_same(got, theirs.step(actions), f"step {step}")
        ends["terminated"] += int(got[2].sum())
        ends["truncated"] += int(got[3].sum())
        if end == "truncated" and "max_episode_steps" in kwargs and got[3].any():
            # Gymnasium's TimeLimit, not the game's: the game has no outcome yet.
            assert set(got[4]["outcome"][got[3]]) == {None}
    assert ends[end] >= 2 * num_envs, ends
    # The env checker's first two steps of each env go alone; the rest through the batch.
    assert sum(batched_steps) >= 0.8 * STEPS * num_envs - ends["terminated"] - ends["truncated"]
    ours.close()
    theirs.close()


def test_same_step_autoreset_matches_sync_vector_env_too():
    ours, theirs = _pair("pursuit_mj/InterceptShot-v0", 2, AutoresetMode.SAME_STEP, **SHORT)
    assert ours.metadata["autoreset_mode"] is AutoresetMode.SAME_STEP
    _assert_same(ours.reset(seed=1), theirs.reset(seed=1), "reset")
    ours.action_space.seed(2)
    finals = 0
    for step in range(90):
        actions = ours.action_space.sample()
        got = ours.step(actions)
        _assert_same(got, theirs.step(actions), f"step {step}")
        finals += int(got[4].get("_final_obs", np.zeros(2, bool)).sum())
    assert finals >= 2


def test_render_gives_each_env_s_frame_as_sync_vector_env_does():
    kwargs = {"render_mode": "rgb_array", "width": 64, "height": 48}
    ours, theirs = _pair("pursuit_mj/InterceptDribble-v0", 2, **kwargs)
    ours.reset(seed=0)
    theirs.reset(seed=0)
    actions = np.full((2, 2), 0.5, dtype=np.float32)
    ours.step(actions)
    theirs.step(actions)
    frames = ours.render()
    assert len(frames) == 2 and frames[0].shape == (48, 64, 3)
    _assert_same(frames, theirs.render(), "render()")


def test_close_closes_every_env_and_may_be_called_twice():
    envs = _make("pursuit_mj/EvadeDribble-v0", 2)
    closed = []
    for env in envs.envs:
        env.unwrapped.game.close = lambda: closed.append(True)
    envs.close()
    envs.close()
    assert envs.closed and closed == [True, True]


@pytest.mark.parametrize("num_envs", [0, -2, 1.5, True, "3", None])
def test_num_envs_must_be_a_whole_number_of_one_or_more(num_envs, no_game):
    with pytest.raises(ValueError, match=r"num_envs must be a whole number >= 1, got"):
        _make("pursuit_mj/InterceptDribble-v0", num_envs)
    with pytest.raises(ValueError, match=r"num_envs must be a whole number >= 1, got"):
        vector.parallel_vector_env(num_envs)


@pytest.mark.parametrize("nthread", [-1, 0.5, False, "all"])
def test_nthread_must_be_a_whole_number_of_zero_or_more(nthread, no_game):
    with pytest.raises(ValueError, match=r"nthread must be a whole number >= 0 .*0: all CPUs"):
        _make("pursuit_mj/InterceptDribble-v0", 2, nthread=nthread)
    with pytest.raises(ValueError, match=r"nthread must be a whole number >= 0"):
        vector.parallel_vector_env(2, nthread=nthread)


def test_an_unknown_vectorization_mode_is_named_with_the_valid_ones():
    with pytest.raises(ValueError, match=r"Invalid vectorization mode: 'batched', valid modes: "
                                         r"\['async', 'sync', 'vector_entry_point'\]"):
        _make("pursuit_mj/InterceptDribble-v0", 2, "batched")


def test_an_unknown_env_id_or_task_is_named_with_the_valid_ones(no_game):
    with pytest.raises(ValueError, match=r"env_id must be one of pursuit_mj.gym's ids "
                                         r"\(pursuit_mj/InterceptDribble-v0, "):
        vector.LockstepVectorEnv("CartPole-v1", 2)
    with pytest.raises(ValueError, match=r"unknown task 'kick'; valid: dribble, shot, random"):
        vector.intercept_vector_env(2, task="kick")


@pytest.mark.parametrize("actions", [np.zeros((2, 2)), np.zeros((3, 3)), np.zeros(6),
                                     [[0.0, 0.0], [0.0], [0.0, 0.0]], "left",
                                     np.full((3, 2), "a")])
def test_actions_of_the_wrong_shape_are_refused_naming_actions(actions):
    envs = _make("pursuit_mj/InterceptDribble-v0", 3)
    envs.reset(seed=0)
    with pytest.raises(ValueError, match=r"actions must be a numeric array of shape \(3, 2\) "
                                         r"\(one action per env, each entry in \[-1, 1\]\), got"):
        envs.step(actions)
    team = _make("pursuit_mj/TeamInterceptDribble-v0", 2)
    team.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(2, 2, 2\)"):
        team.step(np.zeros((2, 2)))


def test_a_step_before_reset_raises_as_sync_vector_env_does():
    ours, theirs = _pair("pursuit_mj/InterceptDribble-v0", 2)
    actions = np.zeros((2, 2), dtype=np.float32)
    for envs in (ours, theirs):
        with pytest.raises(gymnasium.error.ResetNeeded, match="before calling env.reset"):
            envs.step(actions)


def _fail_with_nan(envs, monkeypatch):
    actions = np.zeros((3, 2), dtype=np.float32)
    actions[1] = np.nan
    with pytest.raises(ValueError, match=r"action for 'pursuer' must be finite"):
        envs.step(actions)


def _fail_in_the_physics(envs, monkeypatch):
    original = vector.lockstep.step_environments
    injected = control.PhysicsError("injected: the physics of env 1 turned invalid")

    def failing(envs, actions, stepper, indices):
        out = original(envs, actions, stepper, indices)
        out[1] = injected
        return out

    monkeypatch.setattr(vector.lockstep, "step_environments", failing)
    with pytest.raises(control.PhysicsError) as raised:
        envs.step(np.zeros((3, 2), dtype=np.float32))
    assert raised.value is injected
    monkeypatch.setattr(vector.lockstep, "step_environments", original)


@pytest.mark.parametrize("fail", [_fail_with_nan, _fail_in_the_physics])
def test_a_failing_env_raises_after_the_others_have_stepped_and_reset_starts_afresh(
        fail, monkeypatch):
    ours = _make("pursuit_mj/InterceptDribble-v0", 3, **SHORT)
    ours.reset(seed=5)
    zeros = np.zeros((3, 2), dtype=np.float32)
    for _ in range(3):          # past the env checker's steps: env 1 steps in the batch
        ours.step(zeros)
    before = ours._observations.copy()
    fail(ours, monkeypatch)
    assert [env._elapsed_steps for env in ours.envs] == [4, 3, 4]
    # The others' steps are recorded; the failed env keeps its last observation.
    assert not np.array_equal(ours._observations[0], before[0])
    assert np.array_equal(ours._observations[1], before[1])
    assert not np.array_equal(ours._observations[2], before[2])
    theirs = _make("pursuit_mj/InterceptDribble-v0", 3, "sync", **SHORT)
    _assert_same(ours.reset(seed=9), theirs.reset(seed=9), "reset after the failure")
    ours.action_space.seed(4)
    for step in range(40):
        actions = ours.action_space.sample()
        _assert_same(ours.step(actions), theirs.step(actions), f"step {step}")


# PettingZoo ------------------------------------------------------------------------------------

def _play_alone(envs, actions, ended):
    """Each parallel env of `envs` stepped alone, with Gymnasium's NEXT_STEP autoreset."""
    out = []
    for i, env in enumerate(envs):
        if ended[i]:
            observations, infos = env.reset()
            zero = dict.fromkeys(env.possible_agents, 0.0)
            false = dict.fromkeys(env.possible_agents, False)
            out.append((observations, zero, false, false, infos))
        else:
            out.append(env.step({agent: actions[agent][i] for agent in env.agents}))
        ended[i] = any(out[-1][2].values()) or any(out[-1][3].values())
    return out


@pytest.mark.parametrize("kwargs", [{}, {"pursuers": 2, "action_form": "velocity"}],
                         ids=["one-against-one", "team-of-two"])
def test_the_parallel_vector_env_equals_n_parallel_envs_stepped_alone(kwargs, batched_steps):
    kwargs = {"task": "random", "task_kwargs": {"time_limit_s": 2.0}, **kwargs}
    games = vector.parallel_vector_env(3, **kwargs)
    alone = [multiagent.parallel_env(**kwargs) for _ in range(3)]
    assert games.agents == games.possible_agents == alone[0].possible_agents
    assert games.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    for agent in games.agents:
        single = alone[0].action_space(agent)
        assert games.single_action_spaces[agent] == single
        assert games.action_space(agent).shape == (3, *single.shape)
        assert games.observation_space(agent).shape == (3,
                                                        *alone[0].observation_space(agent).shape)
    observations, infos = games.reset(seed=20)
    started = [env.reset(seed=20 + i) for i, env in enumerate(alone)]
    for agent in games.agents:
        assert np.array_equal(observations[agent], np.stack([s[0][agent] for s in started]))
        assert list(infos[agent]["outcome"]) == [None] * 3
    for agent, space in games.action_spaces.items():
        space.seed(len(agent))
    ended, ends = [False] * 3, 0
    for step in range(120):
        actions = {agent: space.sample() for agent, space in games.action_spaces.items()}
        got = games.step(actions)
        expected = _play_alone(alone, actions, ended)
        for agent in games.agents:
            for item in range(4):
                want = np.stack([np.asarray(e[item][agent]) for e in expected])
                assert np.array_equal(got[item][agent], want), (step, item, agent)
            for key in ("outcome", "winner"):
                assert list(got[4][agent][key]) == [e[4][agent][key] for e in expected]
                assert got[4][agent][f"_{key}"].all()
        ends += sum(ended)
        assert np.array_equal(games.state(), np.stack([env.state() for env in alone]))
    assert ends >= 6
    assert sum(batched_steps) >= 0.9 * 120 * 3 - ends
    games.close()


def test_the_parallel_vector_env_refuses_bad_actions_naming_them():
    games = vector.parallel_vector_env(2)
    with pytest.raises(RuntimeError, match=r"call reset\(\) first"):
        games.step({"pursuer": np.zeros((2, 2)), "evader": np.zeros((2, 3))})
    games.reset(seed=0)
    with pytest.raises(ValueError, match=r"actions must be a dict agent -> \(num_envs, \.\.\.\) "
                                         r"array over every agent \(pursuer, evader\), got "
                                         r"\['pursuer'\]"):
        games.step({"pursuer": np.zeros((2, 2))})
    with pytest.raises(ValueError, match=r"actions\['evader'\] must be a numeric array of shape "
                                         r"\(2, 3\) \(one action per game"):
        games.step({"pursuer": np.zeros((2, 2)), "evader": np.zeros((2, 2))})
    with pytest.raises(ValueError, match=r"seed must be None, a whole number, or a list of 2"):
        games.reset(seed=[1])
    with pytest.raises(ValueError, match=r"unknown agent 'ball'; valid agents: pursuer, evader"):
        games.action_space("ball")


def test_the_evade_ids_built_in_pursuers_share_the_batch_filters_and_go_free_at_close():
    envs = gymnasium.make_vec("pursuit_mj/EvadeDribble-v0", num_envs=3,
                              vectorization_mode="vector_entry_point")
    envs.reset(seed=0)
    envs.action_space.seed(0)

    def tracks():
        return [env.unwrapped.game.pursuer_policy.observer._evader for env in envs.envs]

    # The env checker's first two steps go alone, so a track joins the shared batch at the
    # first game that starts inside the batch (a track moves only at a game's start).
    for _ in range(300):
        envs.step(envs.action_space.sample())
        if len({id(track.kernel) for track in tracks()}) == 1:
            break
    tracks = tracks()
    assert {id(track.kernel) for track in tracks} == {id(tracks[0].kernel)}
    assert tracks[0].kernel.n == 3 and sorted(t.row for t in tracks) == [0, 1, 2]
    envs.close()
    assert all(track.kernel is track._own for track in tracks)
