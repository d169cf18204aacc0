"""In-game identification (measures.identification): P's observed action judged against E's true
mean turn rate over the cycle the measurement shows, with E's command beside it."""

import numpy as np
import pytest

from pursuit_mj import pursuers, suite
from pursuit_mj.experiments.study import measures
from pursuit_mj.game import play, scenario

V = scenario.EVADER_VIRTUAL_ACTIONS_RAD_S
INDEX = {round(float(w), 1): i for i, w in enumerate(V)}


def synthetic():
    """Seven rows 0.1 s apart. E turns at 1.0, 1.0, 0.4, 0.4, -1.0, -1.0 rad/s over the cycles
    ending at rows 1..6, across the heading's wrap at pi; its command in row 3's cycle was 0.6
    (its body turned at 0.4: pushed, say); P and E touch at the end of row 2's cycle."""
    rates = [1.0, 1.0, 0.4, 0.4, -1.0, -1.0]
    theta = 3.04 + np.r_[0.0, np.cumsum(rates) * 0.1]
    theta = (theta + np.pi) % (2 * np.pi) - np.pi
    return {"time": np.arange(7) * 0.1,
            "evader_pose": np.column_stack([np.zeros(7), np.zeros(7), theta]),
            "evader_omega": np.array([1.0, 1.0, 0.4, 0.6, -1.0, -1.0, np.nan]),
            "observed_action": np.array([-1, INDEX[1.0], INDEX[0.8], INDEX[0.4], INDEX[0.6],
                                         INDEX[-1.0], INDEX[-0.8]]),
            "contact": np.array([False, False, True, False, False, False, False])}


def test_identification_against_true_motion_by_hand():
    t = synthetic()
    # Observed 1.0, 0.8, 0.4, 0.6, -1.0, -0.8 against motion 1.0, 1.0, 0.4, 0.4, -1.0, -1.0.
    assert measures.identification(t, after_s=None) == (6, 3)
    # ... and against the command 1.0, 1.0, 0.4, 0.6, -1.0, -1.0.
    assert measures.identification(t, after_s=None, truth="command") == (6, 4)
    # From 0.25 s of game time on: rows 3 to 6.
    assert measures.identification(t, after_s=0.25) == (4, 2)
    assert measures.identification(t, after_s=0.25, truth="command") == (4, 3)
    # The contact at the end of row 2's cycle drops the cycles ending at rows 3 and 4 (that
    # cycle, and the one after it, whose cycle before had contact).
    assert measures.identification(t, after_s=None, contact_free=True) == (4, 2)
    # E's body showed its command except in row 3's cycle.
    assert measures.identification(t, after_s=None, truth="command", guess="motion") == (6, 5)
    assert measures.identification(t, after_s=None, guess="motion") == (6, 6)


def test_identification_with_latency_judges_the_cycle_shown():
    t = synthetic()
    # One cycle of latency: row i's measurement shows row i - 1, so the same observations one
    # row later are judged against the same motion (the last cycle is not yet seen).
    late = dict(t, observed_action=np.r_[-1, t["observed_action"][:-1]])
    assert measures.identification(late, after_s=None, latency_cycles=1) == (5, 3)
    assert measures.identification(late, after_s=None, latency_cycles=1, truth="command") == (5, 4)
    # Read without the latency, the commands of rows 1..5 are judged against those of 2..6.
    assert measures.identification(late, after_s=None, truth="command") == (5, 2)


def test_identification_bad_arguments_raise_naming_them():
    t = synthetic()
    with pytest.raises(ValueError, match="truth"):
        measures.identification(t, truth="oracle")
    with pytest.raises(ValueError, match="guess"):
        measures.identification(t, guess="body")
    with pytest.raises(ValueError, match="latency_cycles"):
        measures.identification(t, latency_cycles=-1)
    assert measures.identification({"observed_action": np.array([-1]), "evader_pose":
                                np.zeros((1, 3)), "time": np.zeros(1)}) == (0, 0)


def test_identification_on_a_real_game():
    env = suite.load("intercept", "dribble", task_kwargs={"start_angle": 0.0, "random": 0})
    t = play.run_game(env, pursuers.make("self_adaptive")).trajectory
    cycles, correct = measures.identification(t)
    free_cycles, free_correct = measures.identification(t, contact_free=True)
    command_cycles, command_correct = measures.identification(t, truth="command")
    assert cycles > 0 and command_cycles == cycles and free_cycles <= cycles
    # The truth is the heading's change over the cycle shown, by hand from the poses.
    observed, theta = t["observed_action"], t["evader_pose"][:, 2]
    rows = np.flatnonzero((observed >= 0) & (t["time"] >= 1.0 - 1e-9))
    rows = rows[rows >= 1]
    rate = np.angle(np.exp(1j * (theta[rows] - theta[rows - 1]))) / scenario.CONTROL_PERIOD_S
    truth = np.argmin(np.abs(rate[:, None] - V), axis=1)
    assert (cycles, correct) == (rows.size, int(np.sum(observed[rows] == truth)))
    # P's filter follows E's body, which a push or a turn being reached keeps from its command:
    # it names E's motion in most cycles (35 of 51 here), the command in fewer (14).
    assert correct >= 0.5 * cycles and correct >= command_correct
    print(f"identified {correct}/{cycles}, contact-free {free_correct}/{free_cycles}, "
          f"E's command {command_correct}/{cycles}")


def _bound_example():
    """examples/identification_bound.py as a module."""
    import importlib.util
    import pathlib

    path = pathlib.Path(__file__).resolve().parent.parent / "examples" / "identification_bound.py"
    spec = importlib.util.spec_from_file_location("identification_bound", path)
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    return example


def test_the_identification_bound_example_ranks_vision_and_the_smoother():
    """examples/identification_bound.py on one game per start angle: replayed on the games'
    true poses, the IMM names more of E's actions with 2.5 mm vision than with the default
    2 cm, on the same cycles; the whole-game smoother of the measured heading counts the same
    cycles and names some but not all of them."""
    example = _bound_example()
    trajectories = example.play_games(1, seed=1)
    assert len(trajectories) == len(scenario.TABLE1_START_ANGLES_RAD)
    own = example.scored(trajectories, [t["observed_action"] for t in trajectories])
    assert own == tuple(map(sum, zip(*(measures.identification(t, contact_free=True)
                                      for t in trajectories))))
    rng = np.random.default_rng(0)
    coarse = example.scored(trajectories, example.imm_named(trajectories, 0.02, rng))
    fine = example.scored(trajectories, example.imm_named(trajectories, 0.0025, rng))
    assert coarse[0] == fine[0] == own[0] > 0
    assert fine[1] > coarse[1], (coarse, fine)
    smoothed = example.scored(trajectories, example.smoothed_named(trajectories, 2, 10.0))
    assert smoothed[0] == own[0] and 0 < smoothed[1] < smoothed[0]


# The smoother the example's sweep picks on its 500 games (constant turn rate, white noise
# 10 rad^2 s^-3 on it): fixed here, so that a few games do not pick the luckiest of ten.
BOUND_SMOOTHER = (2, 10.0)
BOUND_TOLERANCE_PERCENT = 3.0


@pytest.mark.slow
def test_the_in_game_imm_identifies_within_3_points_of_the_whole_game_smoother():
    """The in-game IMM names E's action within 3 percentage points of what the whole-game
    smoother of the measured heading (`BOUND_SMOOTHER`) names from the same games' own
    measurements, on the same contact-free cycles after 1 s: the causal filter is held at the
    bound no filter of P's view beats, from either side.

    25 games per Table 1 start angle (250 games, about 1,100 cycles; some 20 s) on the example's
    seed 1 give the IMM 70.9 % (774 of 1,091) and the smoother 70.0 % (764): 0.9 points apart.
    The few-games figure is noisy: on seeds 2 and 3 at this size the gap was -0.6 and -2.6
    points, so the tolerance of 3 points is held on this fixed seed and guards the gap against
    a regression of a point or two; it is not a statement that every 250 games keep within it."""
    example = _bound_example()
    trajectories = example.play_games(25, seed=1)
    in_game = example.scored(trajectories, [np.asarray(t["observed_action"])
                                            for t in trajectories])
    smoothed = example.scored(trajectories, example.smoothed_named(trajectories,
                                                                   *BOUND_SMOOTHER))
    assert in_game[0] == smoothed[0] > 900                  # the same cycles, enough of them
    gap_percent = 100.0 * (in_game[1] - smoothed[1]) / in_game[0]
    assert abs(gap_percent) <= BOUND_TOLERANCE_PERCENT, (in_game, smoothed, gap_percent)
