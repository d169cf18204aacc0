"""The Gymnasium ids registered by `pursuit_mj.gym`: each passes check_env without a warning,
and the game's ends and outcome come through."""

import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import pursuit_mj.gym as registered
from estimation import noise

EXPECTED = [f"pursuit_mj/{side}{task}-v0" for task in ("Dribble", "Shot", "Random")
            for side in ("Intercept", "Evade")]


def test_importing_registers_p_s_and_e_s_side_of_each_task():
    assert sorted(registered.IDS) == sorted(EXPECTED)
    for env_id in EXPECTED:
        assert gymnasium.spec(env_id).entry_point.startswith("pursuit_mj.gym:")
    registered.register()       # again: a no-op, no warning about overriding
    assert sorted(registered.IDS) == sorted(EXPECTED)


@pytest.mark.parametrize("env_id", EXPECTED)
def test_check_env_passes_without_a_warning(env_id):
    env = gymnasium.make(env_id)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    assert [str(w.message) for w in caught] == []
    assert env.action_space.low.min() == -1.0 and env.action_space.high.max() == 1.0
    assert np.all(np.isfinite(env.observation_space.low))
    assert np.all(np.isfinite(env.observation_space.high))


def test_the_pursuer_and_evader_are_make_kwargs():
    env = gymnasium.make("pursuit_mj/EvadeDribble-v0", pursuer="equal_preference")
    assert type(env.unwrapped.game.pursuer_policy).__name__ == "EqualPreferencePursuer"
    env = gymnasium.make("pursuit_mj/InterceptRandom-v0", evader="line_runner",
                         evader_kwargs={"side": "right"})
    assert env.unwrapped.game.evader_policy.side == "right"
    with pytest.raises(ValueError, match="unknown pursuer 'wall'; valid: self_adaptive"):
        gymnasium.make("pursuit_mj/EvadeShot-v0", pursuer="wall")
    with pytest.raises(ValueError, match="evader= must name one"):
        gymnasium.make("pursuit_mj/InterceptShot-v0", evader=None)


def test_a_capture_arrives_as_terminated_with_the_outcome_in_info():
    env = gymnasium.make("pursuit_mj/InterceptDribble-v0", task_kwargs={
        "pursuer_start": (5.7, 2.5, np.pi), "observation_noise": noise.Exact()})
    env.reset(seed=0)
    _, reward, terminated, truncated, info = env.step(np.zeros(2, dtype=np.float32))
    assert (terminated, truncated) == (True, False)
    assert info == {"outcome": "capture", "winner": "pursuer"}
    assert reward > 1.0


def test_a_goal_arrives_as_terminated_for_e_with_e_the_winner():
    env = gymnasium.make("pursuit_mj/EvadeDribble-v0", pursuer="pure_pursuit", task_kwargs={
        "evader_start": (8.0, 2.5), "pursuer_start": (1.0, 0.5, 0.0)})
    env.reset(seed=0)
    terminated = truncated = False
    while not (terminated or truncated):
        _, reward, terminated, truncated, info = env.step(np.ones(3, dtype=np.float32))
    assert (terminated, truncated) == (True, False)
    assert info == {"outcome": "goal", "winner": "evader"}
    assert reward > 0.0


def test_the_time_limit_arrives_as_truncated():
    env = gymnasium.make("pursuit_mj/InterceptDribble-v0", task_kwargs={
        "pursuer_start": (9.5, 4.7, 0.0), "time_limit_s": 1.0, "start_angle": np.pi})
    env.reset(seed=0)
    for _ in range(10):
        _, _, terminated, truncated, info = env.step(np.zeros(2, dtype=np.float32))
    assert (terminated, truncated) == (False, True)
    assert info == {"outcome": "timeout", "winner": None}


def test_seeded_resets_repeat_and_unseeded_ones_follow_the_seed():
    env = gymnasium.make("pursuit_mj/EvadeRandom-v0")
    first = [env.reset(seed=4)[0], env.reset()[0]]
    second = [env.reset(seed=4)[0], env.reset()[0]]
    assert all(np.array_equal(a, b) for a, b in zip(first, second))
    assert not np.array_equal(first[0], first[1])


def test_each_id_carries_the_games_time_limit_as_max_episode_steps():
    """30 s of 0.1 s cycles: each id's TimeLimit counts to 300, the step the game itself ends
    on at its time limit; a game played to its end takes at most 300 steps, and a truncation
    comes at step 300 and no other."""
    for env_id in EXPECTED:
        assert gymnasium.spec(env_id).max_episode_steps == registered.MAX_EPISODE_STEPS == 300
    env = gymnasium.make("pursuit_mj/InterceptDribble-v0")
    assert isinstance(env, gymnasium.wrappers.TimeLimit) or any(
        isinstance(w, gymnasium.wrappers.TimeLimit) for w in _wrappers(env))
    env.reset(seed=0)
    steps, done = 0, False
    while not done:
        _, _, terminated, truncated, info = env.step(np.zeros(2))
        steps += 1
        done = terminated or truncated
    assert steps <= 300 and (not truncated or steps == 300), (steps, info)


def _wrappers(env):
    while hasattr(env, "env"):
        yield env
        env = env.env
