"""The public surface as users and outside checks write it: its snippets, run as written."""

import numpy as np
import pytest

from estimation import filters, noise
from pursuit_mj import EvaderCommand, GameState, RuleBasedEvader, pursuers, run_game, suite
from pursuit_mj.game.game_state import BallState, RobotState


def test_tasks_dm_control_style(tmp_path):
    env = suite.load("intercept", "dribble",
                     task_kwargs={"start_angle": 1.0, "random": 0,
                                  "evader": None, "observation_noise": None},
                     environment_kwargs={})
    assert {("intercept", "dribble"), ("intercept", "shot"), ("intercept", "random")} <= set(
        suite.ALL_TASKS)
    spec = env.action_spec()
    assert spec.shape == (2,)
    env.reset()
    assert env.task.outcome is None
    pixels = env.physics.render(480, 640, camera_id="overview")
    assert pixels.shape == (480, 640, 3)
    assert len(env.physics.pose("pursuer")) == 3 and len(env.physics.pose("evader")) == 3
    assert len(env.physics.body_velocity("evader")) == 2
    assert len(env.physics.ball_state()) == 4
    left, right = env.physics.wheel_speeds(1.5, 2.0, robot="pursuer")
    assert right > left


def test_the_evader_is_pluggable():
    class MyEvader:
        def reset(self, random_state):
            self.random_state = random_state

        def __call__(self, state: GameState) -> EvaderCommand:
            assert state.evader_has_ball in (True, False)
            assert {"x", "y", "theta", "v", "omega"} <= set(state.pursuer._fields)
            assert {"x", "y", "vx", "vy"} <= set(state.ball._fields)
            return EvaderCommand(state.evader.v + 1.5, 0.3, shoot=False)

    env = suite.load("intercept", "dribble", task_kwargs={"evader": MyEvader(), "random": 0})
    env.reset()
    env.step(np.zeros(2))
    assert env.task.evader_command == EvaderCommand(1.5, 0.3, False)


def test_the_rule_based_evader_is_the_default_and_plays_by_its_rules():
    """RuleBasedEvader, imported from the package's face, is E when none is named: each cycle
    the task carries out what it gives on that cycle's state; on its own it shoots with a clear
    shot in range, turns away from P close ahead, and steers to the goal's centre otherwise."""
    env = suite.load("intercept", "dribble", task_kwargs={"start_angle": 1.0, "random": 0})
    reference = RuleBasedEvader()
    reference.reset(np.random.RandomState(0))
    env.reset()
    for _ in range(5):
        expected = reference(env.task.state)
        env.step(np.zeros(2))
        assert env.task.evader_command == expected
    assert expected.v == 1.5 and expected.omega < 0.0     # heading 1 rad: back toward the goal

    def state(e, p):
        ball = BallState(e[0] + 0.3645 * np.cos(e[2]), e[1] + 0.3645 * np.sin(e[2]), 0.0, 0.0)
        return GameState(0.0, RobotState(*p, 0.0, 0.0), RobotState(*e, 1.5, 0.0), ball, True)

    evader = RuleBasedEvader()
    assert evader(state((8.0, 2.5, 0.0), (1.0, 0.5, 0.0))).shoot
    assert not evader(state((8.0, 2.5, 0.0), (9.0, 2.5, np.pi))).shoot    # P on the line
    assert evader(state((5.0, 2.5, 0.0), (6.0, 2.8, np.pi))).omega < 0.0  # P ahead, left
    assert evader(state((5.0, 2.5, 0.0), (6.0, 2.2, np.pi))).omega > 0.0  # P ahead, right
    far = evader(state((5.0, 3.5, 0.0), (0.5, 0.5, 0.0)))
    assert not far.shoot and far.omega == pytest.approx(2.0 * np.arctan2(-1.0, 5.0))


def test_pursuers_and_run_game(tmp_path):
    p = pursuers.make("self_adaptive", horizon=1)
    for name in ("equal_preference", "pure_pursuit", "proportional_navigation"):
        pursuers.make(name)
    env = suite.load("intercept", "dribble", task_kwargs={"start_angle": 1.0, "random": 0})
    p.reset()
    timestep = env.reset()
    action = p(timestep)
    assert isinstance(action, np.ndarray) and action.shape == (2,)
    result = run_game(env, p)
    assert result.outcome in ("capture", "ball_out", "ball_stopped", "goal", "timeout",
                              "pursuer_foul", "evader_foul")
    assert env.task.contact == "foul"
    assert isinstance(result.pursuer_won, bool) and result.duration > 0
    assert all(isinstance(v, np.ndarray) for v in result.trajectory.values())
    path = tmp_path / "preferences.json"
    p.preferences.save(path)
    p.preferences = pursuers.PreferenceTable.load(path)
    counts = p.preferences.counts
    assert isinstance(counts, np.ndarray) and counts.shape[1] == 11
    probabilities = p.preferences.probabilities()
    assert probabilities.shape == counts.shape
    np.testing.assert_allclose(probabilities.sum(axis=1), 1.0)


def test_estimation():
    noise.GaussianPose(sigma_xy=0.05, sigma_theta=0.05)
    for name in ("ctrv_ukf", "ctrv_ekf", "ctrv_imm", "finite_difference"):
        f = filters.make(name, dt=0.1, measurement_noise=noise.GaussianPose(0.05, 0.05))
        f.reset(np.array([1.0, 2.0, 0.0]))
        f.update(np.array([1.15, 2.0, 0.0]))
        est = f.update(None)
        assert est.mean.shape == (5,) and est.cov.shape == (5, 5)


def test_the_evader_names_the_contract_lists_are_registered():
    from pursuit_mj import evaders

    assert {"rule_based", "potential_field", "stochastic", "learned"} <= set(evaders.NAMES)
    assert type(evaders.make("stochastic", preferences=[[1.0 / 11] * 11] * 108)) is type(
        evaders.make("stochastic_preference", preferences=[[1.0 / 11] * 11] * 108))


def test_the_team_intercept_as_the_contract_writes_it():
    from pursuit_mj import multiagent

    env = suite.load("intercept", "dribble", task_kwargs={"pursuers": 2, "start_angle": 1.0})
    assert env.physics.pose("pursuer_0") == pytest.approx((7.5, 2.5, np.pi))
    assert env.physics.pose("pursuer_1") == pytest.approx((9.0, 2.5, np.pi))
    assert len(env.physics.pose("evader")) == 3
    team = pursuers.make_team("self_adaptive", legal=True)
    pursuers.make_team("equal_preference", legal=True)
    result = run_game(env, team)
    assert result.outcome in ("capture", "goal", "ball_out", "ball_stopped", "timeout",
                              "pursuer_foul", "evader_foul")
    assert multiagent.parallel_env(pursuers=2).possible_agents == ["pursuer_0", "pursuer_1",
                                                                   "evader"]
