"""The evader zoo: each scripted evader's habit, shown on the true state of real games."""

import numpy as np
import pytest

from estimation import noise
from pursuit_mj import evaders, suite
from pursuit_mj.game import play, scenario


def _play(evader, seconds, **task_kwargs):
    """Plays `seconds` s (or to the end) with P standing still; the true states, one a cycle."""
    env = suite.load("intercept", "dribble", task_kwargs={
        "random": 0, "observation_noise": noise.Exact(), "evader": evader, **task_kwargs})
    timestep, states, phases = env.reset(), [], []
    while not timestep.last() and env.task.state.time < seconds - 1e-9:
        timestep = env.step(np.zeros(2))
        states.append(env.task.state)
        phases.append(getattr(env.task.evader, "last_phase", None))
    return env, states, phases


def _heading_at(states, t):
    return next(s.evader.theta for s in states if s.time >= t - 1e-9)


def test_the_zoo_is_registered_beside_the_first_three():
    for name in ("rule_based", "stochastic_preference", "potential_field", "feint",
                 "line_runner", "switcher", "foul_aware"):
        assert name in evaders.NAMES
    for name in ("feint", "line_runner", "switcher", "foul_aware"):
        evader = evaders.make(name)
        assert callable(evader) and callable(evader.reset)


def test_the_registry_is_one_table_of_modules_and_classes():
    import importlib
    import re

    for name in evaders.NAMES:
        cls = evaders.evader_class(name)
        assert cls.__module__.startswith("pursuit_mj.evaders.")
        assert getattr(importlib.import_module(cls.__module__), cls.__name__) is cls
    assert evaders.evader_class("stochastic") is evaders.evader_class("stochastic_preference")
    assert evaders.PLAYABLE_BY_NAME == tuple(n for n in evaders.NAMES
                                             if n not in ("stochastic", "stochastic_preference"))
    assert type(evaders.make("line_runner", side="left")).__name__ == "LineRunnerEvader"
    for bad in ("nobody", None, ["feint"]):
        with pytest.raises(ValueError, match=re.escape(f"unknown evader {bad!r}; valid names: "
                                                      "rule_based, stochastic_preference, "
                                                      "stochastic, potential_field, feint")):
            evaders.make(bad)


# P ahead of E, within the feint's trigger range and far enough that they never touch.
_FEINT_START = dict(pursuer_start=(8.5, 2.5, np.pi))


@pytest.mark.parametrize("side, sign", [("left", 1.0), ("right", -1.0)])
def test_the_feint_shows_one_side_then_breaks_to_the_other(side, sign):
    feint = evaders.make("feint", show_side=side, trigger_range_m=3.6)
    _, states, phases = _play(feint, 2.3, **_FEINT_START)
    show = [s for s, phase in zip(states, phases) if phase == "show"]
    breaking = [s for s, phase in zip(states, phases) if phase == "break"]
    assert len(show) == 8 and len(breaking) == 14      # 0.8 s, then 1.4 s, from the first cycle
    # First turn: E's true yaw rate reaches the full rate toward the shown side ...
    assert sign * show[-1].evader.omega > 0.9
    shown_heading = sign * show[-1].evader.theta
    assert shown_heading > 0.35
    # ... second turn: the full rate the other way, until E heads to the other side.
    assert sign * breaking[3].evader.omega < -0.9
    assert sign * breaking[-1].evader.theta < -0.6
    assert phases[-1] == "dribble"


def test_the_feint_does_not_start_with_p_far_away_or_behind():
    feint = evaders.make("feint")
    _, states, phases = _play(feint, 1.5, evader_start=(3.0, 2.5),
                              pursuer_start=(1.0, 0.5, 0.0))
    assert set(phases) == {"dribble"}
    assert all(s.evader.omega <= 0.05 for s in states)      # heading 0: straight to the goal


def test_a_random_feint_draws_its_side_from_the_game_and_repeats_with_the_seed():
    signs = []
    for seed in range(6):
        feint = evaders.make("feint", show_side="random", trigger_range_m=3.6)
        _, states, phases = _play(feint, 0.8, random=seed, **_FEINT_START)
        signs.append(np.sign(states[-1].evader.omega))
        _, again, _ = _play(evaders.make("feint", show_side="random", trigger_range_m=3.6), 0.8,
                            random=seed, **_FEINT_START)
        assert again[-1] == states[-1]
    assert set(signs) == {1.0, -1.0}


def test_the_line_runner_runs_along_the_side_line_then_cuts_in():
    runner = evaders.make("line_runner", side="left")
    line_y = scenario.FIELD_WIDTH_M - runner.line_offset_m
    _, states, phases = _play(runner, 6.0, evader_start=(2.0, 2.5), pursuer_start=(1.0, 0.5, 0.0))
    on_line = [s for s, phase in zip(states, phases) if phase == "line" and s.evader.x >= 5.5]
    assert len(on_line) >= 10
    for s in on_line:           # along the line: close to it, heading along it
        assert abs(s.evader.y - line_y) < 0.2
        assert abs(s.evader.theta) < 0.2
    cut = [s for s, phase in zip(states, phases) if phase == "cut"]
    assert cut and cut[0].evader.x >= runner.cut_x_m
    later = [s for s in cut if s.time >= cut[0].time + 0.4]
    assert later and later[0].evader.theta < -0.3          # turned in, toward the goal
    assert later[-1].evader.y < cut[0].evader.y - 0.2


def test_the_line_runner_takes_the_nearer_line():
    runner = evaders.make("line_runner")
    _, states, _ = _play(runner, 3.0, evader_start=(2.0, 1.5), pursuer_start=(1.0, 4.5, 0.0))
    assert runner.line_y_m == pytest.approx(runner.line_offset_m)
    assert states[-1].evader.y < 1.0


def test_the_switcher_changes_habit_part_way_through_a_chain():
    switcher = evaders.make("switcher", switch_after_games=2,
                            first_kwargs={"show_side": "left", "trigger_range_m": 3.6},
                            second_kwargs={"show_side": "right", "trigger_range_m": 3.6})
    env = suite.load("intercept", "dribble", task_kwargs={
        "random": 0, "observation_noise": noise.Exact(), "evader": switcher, **_FEINT_START})
    first_turns = []
    for game in range(4):
        env.reset()
        for _ in range(8):      # the show's 0.8 s
            env.step(np.zeros(2))
        first_turns.append(np.sign(env.task.state.evader.omega))
        assert switcher.switched == (game >= 2)
    assert first_turns == [1.0, 1.0, -1.0, -1.0]
    assert switcher.games_started == 4


@pytest.mark.parametrize("name, kwargs, word", [
    ("feint", {"show_side": "up"}, "show_side"),
    ("feint", {"break_s": -1.0}, "break_s"),
    ("feint", {"trigger_range_m": float("nan")}, "trigger_range_m"),
    ("line_runner", {"side": "middle"}, "side"),
    ("line_runner", {"line_offset_m": 3.0}, "line_offset_m"),
    ("switcher", {"switch_after_games": -1}, "switch_after_games"),
    ("switcher", {"first": "nobody"}, "first"),
])
def test_bad_gains_are_refused_by_name(name, kwargs, word):
    with pytest.raises(ValueError, match=word):
        evaders.make(name, **kwargs)


def _state(evader, pursuer, has_ball=True):
    """A GameState with E at `evader` and P at `pursuer` (x, y, theta, v, omega each), the ball
    at E's dribbler."""
    from pursuit_mj.game.game_state import BallState, GameState, RobotState

    e = RobotState(*map(float, evader))
    ball = BallState(e.x + 0.4 * np.cos(e.theta), e.y + 0.4 * np.sin(e.theta), 0.0, 0.0)
    return GameState(0.0, RobotState(*map(float, pursuer)), e, ball, has_ball)


def _clears(state, command, evader):
    """Whether E driving `command` from `state` keeps its footprint, grown by the evader's gap,
    off P's (P holding its motion) at every 0.1 s sample of the evader's horizon: worked out
    here from the world's unicycle and footprints, not the evader's own check."""
    from pursuit_mj.world import footprint, robot

    own = footprint.footprint("evader")
    grown = footprint.Footprint(own.half_length_m + evader.gap_m, own.half_width_m + evader.gap_m)
    e, p = state.evader, state.pursuer
    for t in np.arange(1, 6) * 0.1:
        ex, ey, et = robot.unicycle(e.x, e.y, e.theta, command.v, command.omega, t)
        px, py, pt = robot.unicycle(p.x, p.y, p.theta, p.v, p.omega, t)
        if footprint.overlap_depth(px - ex, py - ey, et, pt, grown,
                                   footprint.footprint("pursuer")) > 0.0:
            return False
    return True


def test_the_foul_aware_evader_yields_rather_than_run_into_a_standing_p():
    """P stands 0.9 m ahead of E, its flank to E: the rules turn E toward the goal's side at
    full speed, which in 0.5 s would put E's front into P's flank. The foul-aware E takes
    another command, one that keeps clear of P; far from P it plays the rules unchanged."""
    from pursuit_mj.evaders.foul_aware import FoulAwareEvader
    from pursuit_mj.evaders.rule_based import RuleBasedEvader

    evader, rules = FoulAwareEvader(), RuleBasedEvader()
    state = _state((5.0, 2.5, 0.0, 1.5, 0.0), (5.9, 2.5, np.pi / 2, 0.0, 0.0))
    intended = rules(state)
    assert rules.last_rule == "avoid" and intended.v == 1.5 and intended.omega == 1.0
    assert not _clears(state, intended, evader)
    command = evader(state)
    assert evader.yielded and evader.last_rule == "avoid"
    assert command != intended and not command.shoot
    assert _clears(state, command, evader)
    # Far from P: the rules' own command, a shot included.
    for far in (_state((5.0, 2.5, 0.0, 1.5, 0.0), (1.0, 0.5, 0.0, 0.0, 0.0)),
                _state((8.0, 2.5, 0.0, 1.5, 0.0), (1.0, 0.5, 0.0, 0.0, 0.0))):
        assert evader(far) == rules(far) and not evader.yielded
    assert rules.last_rule == "shoot"


def test_the_foul_aware_evader_stops_where_nothing_keeps_clear():
    """P drives head-on at E from 0.6 m: every command of E closes on P within its horizon, so
    E stops, and a contact P then makes is P's."""
    from pursuit_mj.evaders.foul_aware import FoulAwareEvader

    evader = FoulAwareEvader()
    command = evader(_state((5.0, 2.5, 0.0, 1.5, 0.0), (5.6, 2.5, np.pi, 1.5, 0.0)))
    assert evader.yielded and command == (0.0, 0.0, False)


def test_the_foul_aware_evader_takes_away_the_fouls_the_rule_based_one_gives_p():
    """At 0.6 rad the legal self-adaptive pursuer wins its first games by E's fouls: the
    rule-based E runs into it. The foul-aware E, in the same games, commits none."""
    from pursuit_mj import pursuers

    outcomes = {}
    for name in ("rule_based", "foul_aware"):
        env = suite.load("intercept", "dribble", task_kwargs={"start_angle": 0.6, "random": 0,
                                                              "evader": name})
        pursuer = pursuers.make("self_adaptive", legal=True)
        outcomes[name] = []
        for seed in range(2):
            env.task.seed(seed)
            outcomes[name].append(play.run_game(env, pursuer).outcome)
    assert outcomes["rule_based"] == ["evader_foul", "evader_foul"]
    assert "evader_foul" not in outcomes["foul_aware"], outcomes


@pytest.mark.parametrize("kwargs, word", [({"horizon_s": -1.0}, "horizon_s"),
                                          ({"gap_m": float("inf")}, "gap_m"),
                                          ({"sample_s": 0.6}, "sample_s"),
                                          ({"steer_gain": -1.0}, "steer_gain")])
def test_the_foul_aware_evader_refuses_bad_arguments_by_name(kwargs, word):
    with pytest.raises(ValueError, match=word):
        evaders.make("foul_aware", **kwargs)
