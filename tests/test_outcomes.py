"""Scenario tests: set up a position, play, and check how the game ends (docs/scenario.md)."""

import numpy as np
import pytest
from dm_env import StepType

from estimation import noise
from pursuit_mj import EvaderCommand, suite


class Standing:
    """An evader that stands still (and never shoots)."""

    def reset(self, random_state):
        pass

    def __call__(self, state):
        return EvaderCommand(0.0, 0.0)


FAR = (9.5, 4.7, 0.0)  # P out of the way


def _play(task, steps=400, **task_kwargs):
    task_kwargs.setdefault("observation_noise", noise.Exact())
    env = suite.load("intercept", task, task_kwargs={"random": 0, **task_kwargs})
    timestep = env.reset()
    count = 0
    while not timestep.last() and count < steps:
        timestep = env.step(np.zeros(2))
        count += 1
    return env, timestep, count


def test_p_parked_in_the_capture_zone_captures_on_the_first_step():
    env, timestep, steps = _play("dribble", pursuer_start=(5.7, 2.5, np.pi), start_angle=0.0)
    assert (env.task.outcome, steps, timestep.discount) == ("capture", 1, 0.0)


def test_p_in_front_of_a_shot_ball_captures():
    env, _, steps = _play("shot", pursuer_start=(6.0, 2.5, np.pi), evader_start=(4.0, 2.5),
                          start_angle=0.0, evader=Standing())
    assert env.task.outcome == "capture" and steps <= 3


def test_a_ball_over_the_side_line_is_out():
    env, timestep, _ = _play("shot", evader_start=(5.0, 4.0), start_angle=np.pi / 2,
                             pursuer_start=FAR, evader=Standing())
    assert env.task.outcome == "ball_out" and timestep.discount == 0.0
    assert env.physics.ball_state()[1] > 5.0


def test_a_ball_into_the_mouth_is_a_goal():
    env, timestep, _ = _play("shot", evader_start=(8.0, 2.5), start_angle=0.0,
                             pursuer_start=(5.0, 0.5, 0.0), evader=Standing())
    assert env.task.outcome == "goal" and timestep.discount == 0.0


def test_a_ball_across_the_goal_line_beside_the_post_is_out():
    env, _, _ = _play("shot", evader_start=(8.0, 1.2), start_angle=0.0,
                      pursuer_start=(5.0, 4.5, 0.0), evader=Standing())
    assert env.task.outcome == "ball_out"


def test_a_weak_shot_that_stops_inside_gives_ball_stopped():
    env, _, steps = _play("shot", evader_start=(3.0, 2.5), start_angle=0.0, shot_speed_mps=1.0,
                          pursuer_start=FAR, evader=Standing())
    assert env.task.outcome == "ball_stopped"
    assert steps == pytest.approx(5, abs=1)  # 1 m/s at 2 m/s^2 stops in 0.5 s


def test_an_idle_game_times_out_at_30_s():
    env, timestep, steps = _play("dribble", pursuer_start=FAR, evader=Standing())
    assert (env.task.outcome, steps) == ("timeout", 300)
    assert timestep.step_type == StepType.LAST and timestep.discount == 1.0
    assert timestep.observation["time"][0] == pytest.approx(30.0)


def test_a_capture_before_a_foul_is_called_stands():
    """P drives head-on into a standing E under the default foul rules: it reaches the ball in
    front of E before any contact could last 0.3 s, and the capture stands."""
    env = suite.load("intercept", "dribble", task_kwargs={
        "random": 0, "observation_noise": noise.Exact(), "evader": Standing(),
        "pursuer_start": (7.0, 2.5, np.pi), "start_angle": 0.0})
    wheels = np.array(env.physics.geometry("pursuer").wheel_speeds(1.5, 0.0))
    timestep = env.reset()
    while not timestep.last():
        timestep = env.step(wheels)
    assert env.task.contact == "foul"
    assert env.task.outcome == "capture" and env.task.referee.call is None


@pytest.mark.parametrize("contact", ["foul", "play_on", "pass_through"])
def test_every_contact_rule_keeps_the_ball_rules(contact):
    env, _, _ = _play("shot", evader_start=(8.0, 2.5), start_angle=0.0, contact=contact,
                      pursuer_start=(5.0, 0.5, 0.0), evader=Standing())
    assert env.task.outcome == "goal"


def test_p_wins_are_its_interceptions_and_e_fouls():
    """The vocabulary every results table splits P's wins by: the interceptions (P's own
    doing) and E's foul, apart, together P's wins; the tables' helper counts them so."""
    from pursuit_mj.experiments.study import outcomes
    from pursuit_mj.game import referee

    assert referee.INTERCEPTIONS == ("capture", "ball_out", "ball_stopped")
    assert set(referee.PURSUER_WINS) == {*referee.INTERCEPTIONS, outcomes.EVADER_FOUL}
    assert outcomes.EVADER_FOUL in referee.FOULS and outcomes.EVADER_FOUL in referee.OUTCOMES
    assert outcomes.INTERCEPTIONS is referee.INTERCEPTIONS
    played = ["capture", "goal", "evader_foul", "ball_out", "pursuer_foul", "ball_stopped",
              "timeout", "evader_foul"]
    assert outcomes.wins_by_kind(played) == (3, 2)
    assert outcomes.wins_by_kind(iter(played)) == (3, 2)
