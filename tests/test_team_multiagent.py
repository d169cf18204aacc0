"""The team game for learners: the PettingZoo parallel environment with pursuers pursuer_0 ...
and E (its API, its determinism, each agent's view, the zero-sum rewards, a built-in team in
the pursuers' seats), the Gymnasium team ids, and the refusals of a bad `pursuers=`."""

import math
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test, parallel_seed_test

import pursuit_mj.gym as registered
from estimation import noise
from pursuit_mj import multiagent

SIDES = {"all_agents": {}, "evader_built_in": {"evader": "rule_based"},
         "team_built_in": {"pursuer": "self_adaptive"}}
TEAM_IDS = [f"pursuit_mj/TeamIntercept{task}-v0" for task in ("Dribble", "Shot", "Random")]


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("side", SIDES)
@pytest.mark.parametrize("task", multiagent.TASKS)
def test_pettingzoo_api_and_seed_tests_pass_for_a_team_of_two(task, side):
    parallel_api_test(multiagent.parallel_env(task, pursuers=2, **SIDES[side]), num_cycles=300)
    parallel_seed_test(lambda: multiagent.parallel_env(task, pursuers=2, **SIDES[side]))


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("pursuers", [3, 4])
def test_pettingzoo_api_test_passes_for_larger_teams_of_agents(pursuers):
    env = multiagent.parallel_env("random", pursuers=pursuers)
    assert env.possible_agents == [f"pursuer_{i}" for i in range(pursuers)] + ["evader"]
    assert env.observation_space("pursuer_2").shape == (5 * pursuers + 11,)
    assert env.observation_space("evader").shape == (5 * pursuers + 11,)
    parallel_api_test(env, num_cycles=100)


def test_the_agents_and_their_spaces():
    env = multiagent.parallel_env("dribble", pursuers=2)
    assert env.possible_agents == ["pursuer_0", "pursuer_1", "evader"]
    for agent in env.possible_agents:
        assert env.observation_space(agent).shape == (21,)
    assert env.action_space("pursuer_1").shape == (2,)
    assert env.action_space("evader").shape == (3,)
    assert env.state_space.shape == (sum(multiagent.state_sizes(2).values()),) == (21,)
    assert multiagent.parallel_env(pursuers=2, evader="feint").possible_agents == [
        "pursuer_0", "pursuer_1"]
    assert multiagent.parallel_env(pursuers=2, pursuer="decentralized").possible_agents == [
        "evader"]
    assert list(multiagent.pursuer_observation_sizes(1, 2))[:4] == [
        "pursuer_1_pose", "pursuer_1_velocity", "pursuer_0_pose", "pursuer_0_velocity"]


def _flat(observation, keys):
    return np.concatenate([np.ravel(observation[key]) for key in keys])


def test_each_pursuer_sees_itself_first_then_its_teammate_then_the_shared_view():
    env = multiagent.parallel_env("dribble", pursuers=2, task_kwargs={"start_angle": 0.4})
    env.reset(seed=0)
    for _ in range(6):
        observations, *_ = env.step({"pursuer_0": np.array([0.4, 0.6]),
                                     "pursuer_1": np.array([-0.3, 0.2]),
                                     "evader": np.array([0.7, 0.8, -1.0])})
        state, task_view = env.game.task.state, env._timestep.observation
        p0, p1 = np.array(state.pursuers[0]), np.array(state.pursuers[1])
        assert not np.array_equal(p0, p1)
        assert np.array_equal(observations["pursuer_0"][:10], np.concatenate([p0, p1]))
        assert np.array_equal(observations["pursuer_1"][:10], np.concatenate([p1, p0]))
        # The shared view is the task's, the same numbers for both.
        assert np.array_equal(observations["pursuer_0"][10:], observations["pursuer_1"][10:])
        assert np.array_equal(observations["pursuer_0"],
                              _flat(task_view, multiagent.intercept.observation_sizes(2)))


def test_e_sees_itself_exactly_and_every_pursuer_through_its_own_noise():
    env = multiagent.parallel_env("dribble", pursuers=2)
    env.reset(seed=0)
    errors = []
    for _ in range(12):
        observations, *_ = env.step({"pursuer_0": np.array([0.3, 0.5]),
                                     "pursuer_1": np.array([0.5, 0.3]),
                                     "evader": np.array([0.8, 0.9, -1.0])})
        state, seen = env.game.task.state, observations["evader"]
        assert np.array_equal(seen[0:5], np.array(state.evader))
        for k, start in enumerate((5, 10)):
            errors.append(seen[start:start + 2] - np.array(state.pursuers[k][:2]))
            assert seen[start + 3] == 1.0 and seen[start + 4] == 0.0       # fresh, no delay
        assert np.all(np.abs(seen[15:17] - state.ball[:2]) < 0.1)
        assert seen[19] == float(state.evader_has_ball) and seen[20] == state.time
    errors = np.array(errors)
    assert np.all(errors != 0.0)
    assert np.std(errors) == pytest.approx(0.02, rel=0.5)          # the task's 2 cm
    assert not np.allclose(errors[0::2], errors[1::2])             # draws of their own
    exact = multiagent.parallel_env("dribble", pursuers=2,
                                    task_kwargs={"observation_noise": noise.Exact()})
    observations, _ = exact.reset(seed=0)
    state = exact.game.task.state
    assert np.array_equal(observations["evader"][10:12], np.array(state.pursuers[1][:2]))
    assert math.cos(observations["evader"][12] - state.pursuers[1].theta) == 1.0


def test_each_pursuer_s_action_drives_its_own_robot():
    env = multiagent.parallel_env("dribble", pursuers=2, action_form="velocity")
    env.reset(seed=0)
    for _ in range(10):
        env.step({"pursuer_0": np.array([1.0, 0.0]), "pursuer_1": np.array([0.0, 1.0]),
                  "evader": np.array([0.0, 0.0, -1.0])})
    physics = env.game.physics
    assert physics.body_velocity("pursuer_0")[0] == pytest.approx(1.5, rel=0.03)
    assert abs(physics.body_velocity("pursuer_0")[1]) < 0.05
    assert physics.body_velocity("pursuer_1")[1] == pytest.approx(2.0, rel=0.05)   # turns
    assert abs(physics.body_velocity("pursuer_1")[0]) < 0.05


def test_every_pursuer_gets_the_team_s_reward_and_e_its_negative():
    env = multiagent.parallel_env("dribble", pursuers=2)
    env.reset(seed=0)
    for _ in range(5):
        _, rewards, *_ = env.step({"pursuer_0": np.array([1.0, 0.9]),
                                   "pursuer_1": np.array([0.2, 0.1]),
                                   "evader": np.array([0.5, 0.5, -1.0])})
        assert rewards["pursuer_0"] == rewards["pursuer_1"] == -rewards["evader"]
        assert 0.0 <= rewards["pursuer_0"] <= 1.0
    assert rewards["pursuer_0"] == pytest.approx(env.game.task.get_reward(env.game.physics))


def test_a_capture_by_the_second_pursuer_ends_the_game_and_the_team_wins_one_more():
    env = multiagent.parallel_env("dribble", pursuers=2, evader="rule_based", task_kwargs={
        "pursuer_start": ((1.0, 0.5, 0.0), (5.7, 2.5, np.pi)),
        "observation_noise": noise.Exact()})
    env.reset(seed=0)
    _, rewards, terminations, truncations, infos = env.step(
        {"pursuer_0": np.zeros(2), "pursuer_1": np.zeros(2)})
    assert terminations == {"pursuer_0": True, "pursuer_1": True}
    assert truncations == {"pursuer_0": False, "pursuer_1": False}
    assert infos["pursuer_1"] == {"outcome": "capture", "winner": "pursuer"}
    payoff = env.game.task.get_reward(env.game.physics)
    assert rewards["pursuer_0"] == rewards["pursuer_1"] == pytest.approx(payoff + 1.0)
    assert env.agents == []


def _play(env, seed, policy_seed=7):
    rng = np.random.default_rng(policy_seed)
    record = [env.reset(seed=seed)[0]]
    while env.agents:
        actions = {agent: rng.uniform(-1, 1, env.action_space(agent).shape)
                   for agent in env.agents}
        if "evader" in actions:
            actions["evader"][-1] = -1.0 if rng.random() < 0.95 else 1.0
        record.append(env.step(actions))
    return record, env.game.task.outcome


def test_the_same_seed_plays_the_same_team_game_and_the_observations_stay_in_bounds():
    first, outcome = _play(multiagent.parallel_env("random", pursuers=2), seed=11)
    second, again = _play(multiagent.parallel_env("random", pursuers=2), seed=11)
    assert len(first) > 3 and outcome is not None and outcome == again
    flat = [first[0]] + [step[0] for step in first[1:]]
    assert all(np.array_equal(a[agent], b[agent]) for a, b in
               zip(flat, [second[0]] + [step[0] for step in second[1:]]) for agent in a)
    env = multiagent.parallel_env("random", pursuers=2)
    for seed in range(3):
        record, _ = _play(env, seed=seed, policy_seed=seed)
        for observations in [record[0]] + [step[0] for step in record[1:]]:
            for agent, observation in observations.items():
                assert observation in env.observation_space(agent)
        assert env.state() in env.state_space


def test_a_built_in_team_drives_both_seats_and_keeps_what_it_learned_across_a_chain():
    env = multiagent.parallel_env("dribble", pursuers=2, pursuer="self_adaptive",
                                  pursuer_kwargs={"teammate_weight": 0.3})
    assert type(env.pursuer_policy).__name__ == "SelfAdaptiveTeam"
    assert env.pursuer_policy.planner.teammate_weight == 0.3
    env.reset(seed=0)
    start = [np.array(p[:3]) for p in env.game.task.state.pursuers]
    for _ in range(5):
        env.step({"evader": np.array([0.0, 0.0, -1.0])})
    # Both robots have moved or turned: the team's (2, 2) wheels reached both seats.
    moved = [np.array(p[:3]) for p in env.game.task.state.pursuers]
    assert all(np.abs(a - b).max() > 0.1 for a, b in zip(start, moved))
    team = env.pursuer_policy
    env.reset()
    assert env.pursuer_policy is team           # the chain's next game: what it learned is kept
    env.reset(seed=0)
    assert env.pursuer_policy is not team       # a new chain: a fresh team


@pytest.mark.parametrize("kwargs, words", [
    ({"pursuers": 0}, ["pursuers", "from 1 to 4", "0"]),
    ({"pursuers": 5}, ["pursuers", "from 1 to 4", "5"]),
    ({"pursuers": 2.0}, ["pursuers", "whole number", "2.0"]),
    ({"pursuers": True}, ["pursuers", "whole number", "True"]),
    ({"pursuers": "two"}, ["pursuers", "whole number", "'two'"]),
    ({"pursuers": 3, "pursuer": "self_adaptive"}, ["pursuers=2 only", "pursuers=3", "agent"]),
    ({"pursuers": 2, "pursuer": "pure_pursuit"},
     ["pure_pursuit", "self_adaptive, equal_preference, decentralized"]),
    ({"pursuers": 1, "pursuer": "decentralized"}, ["decentralized", "pure_pursuit"]),
    ({"task_kwargs": {"pursuers": 2}}, ["pursuers=", "task_kwargs"]),
])
def test_bad_team_arguments_are_named_with_what_each_side_allows(kwargs, words):
    with pytest.raises(ValueError) as error:
        multiagent.parallel_env(**kwargs)
    for word in words:
        assert word in str(error.value)


# The Gymnasium team ids ---------------------------------------------------------------------

def test_importing_registers_the_team_s_side_of_each_task():
    assert sorted(registered.TEAM_IDS) == sorted(TEAM_IDS)
    for env_id in TEAM_IDS:
        spec = gymnasium.spec(env_id)
        assert spec.entry_point == "pursuit_mj.gym:TeamInterceptEnv"
        assert spec.max_episode_steps == registered.MAX_EPISODE_STEPS == 300


@pytest.mark.parametrize("env_id", TEAM_IDS)
def test_team_ids_pass_check_env_without_a_warning(env_id):
    env = gymnasium.make(env_id)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    assert [str(w.message) for w in caught] == []
    assert env.action_space.shape == (2, 2)
    assert env.action_space.low.min() == -1.0 and env.action_space.high.max() == 1.0
    assert env.observation_space.shape == (21,)
    assert np.all(np.isfinite(env.observation_space.low))


def test_the_team_id_plays_both_pursuers_against_the_named_evader():
    env = gymnasium.make("pursuit_mj/TeamInterceptDribble-v0", evader="feint",
                         action_form="velocity")
    assert type(env.unwrapped.game.evader_policy).__name__ == "FeintEvader"
    observation, info = env.reset(seed=0)
    assert info == {"outcome": None, "winner": None}
    for _ in range(10):
        observation, reward, *_ = env.step(np.array([[0.0, 1.0], [0.0, 0.0]], np.float32))
    state = env.unwrapped.game.game.task.state
    assert np.array_equal(observation[:10], np.concatenate([state.pursuers[0],
                                                            state.pursuers[1]]))
    assert state.pursuers[0].omega == pytest.approx(2.0, rel=0.05)     # row 0 turns pursuer_0
    assert abs(state.pursuers[1].omega) < 0.05
    game = env.unwrapped.game.game
    assert reward == pytest.approx(game.task.get_reward(game.physics))
    three = gymnasium.make("pursuit_mj/TeamInterceptRandom-v0", pursuers=3)
    assert three.action_space.shape == (3, 2) and three.observation_space.shape == (26,)


def test_the_team_id_refuses_what_it_cannot_play_by_name():
    with pytest.raises(ValueError, match="pursuers must be a whole number from 2 to 4, got 1"):
        gymnasium.make("pursuit_mj/TeamInterceptShot-v0", pursuers=1)
    with pytest.raises(ValueError, match="evader= must name one"):
        gymnasium.make("pursuit_mj/TeamInterceptShot-v0", evader=None)
    with pytest.raises(ValueError, match="pursuer= is not taken"):
        gymnasium.make("pursuit_mj/TeamInterceptShot-v0", pursuer="self_adaptive")
    env = gymnasium.make("pursuit_mj/TeamInterceptShot-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(2, 2\).*pursuer_0, pursuer_1.*\(4,\)"):
        env.step(np.zeros(4))
