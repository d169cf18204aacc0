"""The paper's rule-based evader inside the game."""

import math

import numpy as np
import pytest

from estimation import noise
from pursuit_mj import EvaderCommand, GameState, RuleBasedEvader, suite
from pursuit_mj.game.game_state import BallState, RobotState


def _env(**task_kwargs):
    env = suite.load("intercept", "dribble", task_kwargs={
        "random": 0, "observation_noise": noise.Exact(), **task_kwargs})
    env.reset()
    return env


def test_with_p_far_away_e_turns_toward_the_goal_within_its_limits():
    env = _env(start_angle=1.0, pursuer_start=(0.5, 0.5, 0.0))
    omegas, speeds = [], []
    for _ in range(15):
        env.step(np.zeros(2))
        v, omega = env.physics.body_velocity("evader")
        omegas.append(omega)
        speeds.append(v)
        assert env.task.evader.last_rule == "dribble"
    assert max(abs(w) for w in omegas) <= 1.0 * 1.03
    assert omegas[5] < -0.9  # heading 1 rad left of the goal: full rate to the right
    assert speeds[-1] == pytest.approx(1.5, rel=0.02)
    _, _, heading = env.physics.pose("evader")
    assert abs(heading) < 0.5


def test_p_ahead_to_the_left_makes_e_turn_right_at_full_rate():
    env = _env(evader_start=(3.0, 2.5), start_angle=0.0, pursuer_start=(4.4, 3.04, np.pi))
    env.step(np.zeros(2))
    assert env.task.evader.last_rule == "avoid"
    assert env.task.evader_command.omega == -1.0
    for _ in range(4):
        env.step(np.zeros(2))
    assert env.physics.body_velocity("evader")[1] == pytest.approx(-1.0, rel=0.05)


def test_avoiding_toward_the_side_line_turns_toward_the_goal_instead():
    evader = RuleBasedEvader()
    # E near the far side line heading along it; P ahead to the right: "away" is left, off field.
    state = GameState(0.0, RobotState(4.3, 4.3, -0.3, 0, 0), RobotState(3.0, 4.6, 0.0, 1.5, 0),
                      BallState(3.36, 4.6, 1.5, 0), True)
    command = evader(state)
    assert evader.last_rule == "avoid" and command.omega == -1.0


def test_in_range_with_a_clear_line_e_shoots_and_the_ball_leaves_at_5_mps():
    env = _env(evader_start=(7.5, 2.5), start_angle=0.0, pursuer_start=(2.0, 4.0, 0.0))
    env.step(np.zeros(2))
    assert env.task.evader.last_rule == "shoot"
    assert not env.physics.dribbling
    _, _, vx, vy = env.physics.ball_state()
    assert math.hypot(vx, vy) == pytest.approx(5.0 - 0.2, rel=0.03)  # 0.1 s after the kick


def test_p_on_the_shooting_line_blocks_the_shot():
    env = _env(evader_start=(7.5, 2.5), start_angle=0.0, pursuer_start=(9.3, 2.5, np.pi))
    env.step(np.zeros(2))
    assert env.task.evader.last_rule != "shoot"


def test_a_user_written_evader_drives_e():
    class Circler:
        def reset(self, random_state):
            self.calls = 0

        def __call__(self, state):
            self.calls += 1
            return EvaderCommand(1.0, 0.5)

    circler = Circler()
    env = _env(evader=circler, pursuer_start=(9.5, 0.5, 0.0))
    for _ in range(20):
        env.step(np.zeros(2))
    v, omega = env.physics.body_velocity("evader")
    assert circler.calls == 20
    assert v == pytest.approx(1.0, rel=0.02) and omega == pytest.approx(0.5, rel=0.03)


def test_e_commands_are_clipped_to_e_limits():
    class Greedy:
        def reset(self, random_state):
            pass

        def __call__(self, state):
            return EvaderCommand(9.0, -7.0)

    env = _env(evader=Greedy(), pursuer_start=(9.5, 0.5, 0.0))
    env.step(np.zeros(2))
    assert env.task.evader_command == EvaderCommand(1.5, -1.0)


@pytest.mark.parametrize("name", ["shoot_range_m", "steer_gain"])
def test_bad_thresholds_are_named(name):
    with pytest.raises(ValueError, match=name):
        RuleBasedEvader(**{name: -1.0})
