"""The team task: `suite.load("intercept", task, task_kwargs={"pursuers": 2})` hosts two pursuers
against E, with the team starts, one (2, 2) action, each pursuer's own state in the observation
beside the shared view of E and the ball, and the team's J (each distance by the nearer
pursuer). The 1-v-1 task is unchanged (Table 1's pinned rows, tests/test_table1.py)."""

import math

import numpy as np
import pytest

from estimation import noise
from pursuit_mj import pursuers, suite
from pursuit_mj.game import features, intercept


def _team(task="dribble", **kwargs):
    return suite.load("intercept", task, task_kwargs={
        "pursuers": 2, "random": 0, "observation_noise": noise.Exact(), **kwargs})


def test_two_pursuers_start_where_the_team_rules_put_them():
    env = _team(start_angle=1.0)
    timestep = env.reset()
    observation = timestep.observation
    assert list(observation)[:4] == ["pursuer_0_pose", "pursuer_0_velocity", "pursuer_1_pose",
                                     "pursuer_1_velocity"]
    assert list(observation) == list(intercept.observation_sizes(2))
    assert np.allclose(observation["pursuer_0_pose"], (7.5, 2.5, math.pi))
    assert np.allclose(observation["pursuer_1_pose"], (9.0, 2.5, math.pi))
    assert env.action_spec().shape == (2, 2)
    state = env.task.state
    assert len(state.pursuers) == 2 and state.pursuer == state.pursuers[0]


def test_each_pursuer_drives_by_its_own_row_of_the_action():
    env = _team(start_angle=1.0)
    env.reset()
    forward = env.action_spec().maximum[0, 0] * 0.5
    for _ in range(5):
        env.step(np.array([[forward, forward], [0.0, 0.0]]))
    p0, p1 = env.task.state.pursuers
    assert p0.x < 7.4 and abs(p1.x - 9.0) < 1e-3     # P0 drove ahead (facing -x), P1 stood
    with pytest.raises(ValueError, match=r"action must be \(2, 2\)"):
        env.step(np.zeros(2))


def test_the_team_reward_takes_each_distance_by_the_nearer_pursuer():
    env = _team(start_angle=1.0)
    env.reset()
    timestep = env.step(np.zeros((2, 2)))
    state = env.task.state
    zone = env.task.referee.capture_zone
    placed = zone.placement(state.evader_has_ball, state.evader, state.ball)
    d1 = min(features.d1_intercept(p.x, p.y, *placed, zone) for p in state.pursuers)
    d2 = min(features.d2_shooting_line(p.x, p.y, state.ball.x, state.ball.y)
             for p in state.pursuers)
    assert timestep.reward == pytest.approx(float(features.single_payoff(d1, d2)), abs=0)
    # P1 stands on the shooting line, so d2 is P1's, not P0's.
    assert d2 < features.d2_shooting_line(state.pursuer.x, state.pursuer.y, state.ball.x,
                                          state.ball.y)


def test_the_random_team_task_draws_each_pursuer_apart():
    env = _team("random")
    for _ in range(20):
        env.reset()
        p0, p1 = env.task.state.pursuers
        e = env.task.state.evader
        assert math.dist(p0[:2], p1[:2]) >= 1.0
        assert min(math.dist(p[:2], e[:2]) for p in (p0, p1)) >= 1.5


@pytest.mark.parametrize("kwargs, says", [
    ({"pursuers": 5}, "pursuers must be a whole number from 1 to 4"),
    ({"pursuers": 0}, "pursuers must be a whole number from 1 to 4"),
    ({"pursuers": 2, "pursuer_start": [(7.5, 2.5, 3.1)]}, "pursuer_start must hold 2 poses"),
    ({"pursuers": 2, "pursuer_start": [(7.5, 2.5, 3.1), (30.0, 2.5, 3.1)]},
     r"pursuer_start\[1\].*outside the field"),
])
def test_bad_team_arguments_are_refused_by_name(kwargs, says):
    with pytest.raises(ValueError, match=says):
        suite.load("intercept", "dribble", task_kwargs=kwargs)


def test_a_team_planner_refuses_a_solo_task():
    env = suite.load("intercept", "dribble", task_kwargs={"random": 0})
    with pytest.raises(KeyError, match="pursuer_0_pose.*task_kwargs=.'pursuers': 2"):
        pursuers.make_team("self_adaptive", legal=True)(env.reset())


def test_a_lone_pursuer_refuses_a_team_task_and_says_so():
    env = _team()
    with pytest.raises(KeyError, match="team task's observation.*make_team"):
        pursuers.make("self_adaptive", legal=True)(env.reset())
