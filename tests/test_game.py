"""run_game and the two evaders to learn against."""

import math

import numpy as np
import pytest

from estimation import filters, noise
from pursuit_mj import evaders, pursuers, suite
from pursuit_mj.evaders.potential_field import PotentialFieldEvader
from pursuit_mj.evaders.stochastic import StochasticPreferenceEvader
from pursuit_mj.game import intercept, play, scenario, situations
from pursuit_mj.game.game_state import BallState, GameState, RobotState


def exact_filter():
    return filters.make("finite_difference", dt=0.1, measurement_noise=noise.Exact())


def test_run_game_gives_outcome_duration_and_aligned_trajectory():
    env = suite.load("intercept", "dribble", task_kwargs={"start_angle": 0.4, "random": 0})
    result = play.run_game(env, pursuers.make("self_adaptive"))
    assert result.outcome in intercept.OUTCOMES
    assert result.pursuer_won == (result.outcome in intercept.PURSUER_WINS)
    t = result.trajectory
    assert set(t) == set(play.TRAJECTORY_KEYS)
    n = len(t["time"])
    assert n > 5 and all(len(v) == n for v in t.values())
    assert t["pursuer_pose"].shape == (n, 3) and t["ball"].shape == (n, 4)
    assert t["time"][0] == 0.0 and np.allclose(np.diff(t["time"]), scenario.CONTROL_PERIOD_S)
    assert result.duration == pytest.approx(n * scenario.CONTROL_PERIOD_S)
    # While E dribbles P sorts a situation every cycle and observes E from the second on.
    dribbling = t["evader_has_ball"]
    assert np.all(t["situation"][dribbling] >= 0) and np.all(t["situation"][~dribbling] == -1)
    assert t["observed_action"][0] == -1 and np.all(t["observed_action"][1:][dribbling[1:]
                                                                             & dribbling[:-1]] >= 0)
    assert np.all(np.abs(t["omega"]) <= scenario.PURSUER_MAX_OMEGA_RAD_S)


def test_a_shot_game_and_a_classic_pursuer():
    env = suite.load("intercept", "shot", task_kwargs={"start_angle": 0.0, "random": 1})
    result = play.run_game(env, pursuers.make("pure_pursuit"))
    assert result.outcome in intercept.OUTCOMES
    assert np.all(result.trajectory["action"] == -1)
    assert np.all(result.trajectory["situation"] == -1)


def test_learning_carries_from_game_to_game():
    pursuer = pursuers.make("self_adaptive")
    totals = []
    for seed in range(2):
        env = suite.load("intercept", "dribble", task_kwargs={"start_angle": 1.0, "random": seed})
        play.run_game(env, pursuer)
        totals.append(int(pursuer.preferences.observations.sum()))
    assert 0 < totals[0] < totals[1]


def state(e=(5.0, 2.5, 0.0), p=(9.0, 4.5, math.pi), has_ball=True):
    ball = (e[0] + 0.3645 * math.cos(e[2]), e[1] + 0.3645 * math.sin(e[2]), 0.0, 0.0)
    return GameState(0.0, RobotState(*p, 1.5, 0.0), RobotState(*e, 1.5, 0.0), BallState(*ball),
                     has_ball)


def test_stochastic_evader_draws_from_its_situations_distribution():
    rng = np.random.default_rng(0)
    truth = rng.dirichlet(np.ones(11), size=108)
    evader = StochasticPreferenceEvader(truth, shoot_range_m=None)
    evader.reset(np.random.RandomState(4))
    s = state()
    m = situations.situation_of(situations.PaperPartition(), (9.0, 4.5, math.pi), (5, 2.5, 0))
    draws = np.array([evader(s).omega for _ in range(20000)])
    assert evader.last_situation == m
    index = np.rint((draws + 1.0) / 0.2).astype(int)
    frequency = np.bincount(index, minlength=11) / draws.size
    assert 0.5 * np.abs(frequency - truth[m]).sum() < 0.02
    # The same seed gives the same draws.
    evader.reset(np.random.RandomState(4))
    assert evader(s).omega == draws[0]


def test_stochastic_evader_refuses_bad_preferences_and_is_registered():
    with pytest.raises(ValueError, match="shape"):
        StochasticPreferenceEvader(np.ones((5, 11)) / 11)
    with pytest.raises(ValueError, match="summing to 1"):
        StochasticPreferenceEvader(np.ones(11))
    made = evaders.make("stochastic_preference", preferences=np.full(11, 1 / 11))
    assert isinstance(made, StochasticPreferenceEvader)


def test_stochastic_evader_shoots_by_the_rule_when_asked():
    evader = StochasticPreferenceEvader(np.full(11, 1 / 11))
    evader.reset(np.random.RandomState(0))
    # E at (8, 2.5) heading the goal, P far away: a clear shot within 3.5 m.
    assert evader(state(e=(8.0, 2.5, 0.0), p=(1.0, 0.5, 0.0))).shoot
    assert not StochasticPreferenceEvader(np.full(11, 1 / 11), shoot_range_m=None)(
        state(e=(8.0, 2.5, 0.0), p=(1.0, 0.5, 0.0))).shoot


def test_potential_field_evader_by_hand():
    evader = PotentialFieldEvader()
    evader.reset(np.random.RandomState(0))
    # P far away, E mid-field heading 0 at (5, 3.5): attraction only, toward the goal's
    # centre (10, 2.5): direction atan2(-1, 5) = -0.1974 rad -> omega = 2 * -0.1974.
    far = state(e=(5.0, 3.5, 0.0), p=(0.5, 0.5, 0.0))
    assert evader.force(far) == pytest.approx((5 / math.hypot(5, 1), -1 / math.hypot(5, 1)))
    assert evader(far).omega == pytest.approx(2.0 * math.atan2(-1.0, 5.0))
    # P 1 m straight ahead on the goal line: repulsion (1/1 - 1/2.5) / 1 = 0.6 pushes back,
    # attraction 1 pulls on: net 0.4 along +x.
    ahead = state(e=(5.0, 2.5, 0.0), p=(6.0, 2.5, math.pi))
    assert evader.force(ahead) == pytest.approx((0.4, 0.0))
    # P ahead and a little to the left: E turns right, away from it.
    assert evader(state(e=(5.0, 2.5, 0.0), p=(5.8, 2.8, math.pi))).omega < 0.0
    # Near the bottom line, heading along it, the line pushes E up (away from it).
    assert evader(state(e=(3.0, 0.3, 0.0), p=(0.5, 4.5, 0.0))).omega > 0.0
    # In range with a clear shot, it shoots.
    assert evader(state(e=(8.0, 2.5, 0.0), p=(1.0, 0.5, 0.0))).shoot


def test_potential_field_evader_plays_a_game_by_name():
    """The name 'potential_field' puts the field's E on the pitch: every cycle the task carries
    out the command a PotentialFieldEvader gives on that cycle's state, and the rule-based E
    would have steered otherwise on some of those states (P close: repulsion, not rule 2)."""
    env = suite.load("intercept", "dribble", task_kwargs={"start_angle": 0.6, "random": 0,
                                                          "evader": "potential_field"})
    pursuer = pursuers.make("equal_preference", evader_filter=exact_filter)
    field, rules = PotentialFieldEvader(), evaders.RuleBasedEvader()
    timestep, cycles, differ = env.reset(), 0, 0
    while not timestep.last():
        state = env.task.state
        expected, rule = field(state), rules(state)
        timestep = env.step(pursuer(timestep))
        command = env.task.evader_command
        assert command.omega == pytest.approx(expected.omega, abs=1e-12)
        assert (command.v, command.shoot) == (pytest.approx(expected.v), expected.shoot)
        cycles += 1
        differ += abs(rule.omega - expected.omega) > 0.05 or rule.shoot != expected.shoot
    assert env.task.outcome in intercept.OUTCOMES
    assert cycles >= 5 and differ >= 3, (cycles, differ)
    with pytest.raises(ValueError, match="repulsion_gain"):
        PotentialFieldEvader(repulsion_gain=-1.0)


def test_the_no_body_contact_example_plays_both_ways():
    """examples/no_body_contact.py on one game per angle: with the bodies passing through
    each other E's motion over a cycle rounds to its command in most counted cycles (not in
    all: the body takes part of a cycle to reach a new turn rate); colliding, in far fewer."""
    import importlib.util
    import pathlib

    path = pathlib.Path(__file__).resolve().parent.parent / "examples" / "no_body_contact.py"
    spec = importlib.util.spec_from_file_location("no_body_contact", path)
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    cycles, _, free, _, body, _, _, games = example.play_chain(1, collide=False,
                                                               exact_vision=False)
    assert games == 10 and cycles > 0 and free == cycles and body >= 0.5 * cycles
    passing = body / cycles
    cycles, _, free, _, body, _, _, _ = example.play_chain(1, collide=True, exact_vision=False)
    assert free < cycles and body / cycles < 0.5 * passing


def test_a_foul_ends_the_game_with_the_referees_call_and_the_contact_recorded():
    """The paper's P charges E at 0.6 rad: under the default foul rules the game ends in P's
    foul, and the result carries the call; under play_on the same start has no call."""
    env = suite.load("intercept", "dribble", task_kwargs={"start_angle": 0.6, "random": 0})
    assert env.task.contact == "foul"
    result = play.run_game(env, pursuers.make("self_adaptive"))
    assert result.outcome == "pursuer_foul" and not result.pursuer_won
    call = result.call
    assert call.outcome == result.outcome and call.reason == "holding"
    assert call.contact.duration_s >= 0.3 - 1e-9
    assert result.duration - call.time_s <= scenario.CONTROL_PERIOD_S + 1e-9
    assert result.trajectory["contact"][-4:].any()
    env = suite.load("intercept", "dribble", task_kwargs={"start_angle": 0.6, "random": 0,
                                                          "contact": "play_on"})
    result = play.run_game(env, pursuers.make("self_adaptive"))
    assert result.call is None and result.outcome in intercept.OUTCOMES
