"""The body-aware evader: it yields to a P that brakes in its way, goes round a standing P,
keeps off a crossing P's flank, and shoots as the rule-based evader does; on the true state of
real games against scripted pursuers, and on hand-built states."""

import math

import numpy as np
import pytest

from estimation import noise
from pursuit_mj import evaders, pursuers, suite
from pursuit_mj.evaders.body_aware import BodyAwareEvader
from pursuit_mj.evaders.rule_based import RuleBasedEvader
from pursuit_mj.game import play
from pursuit_mj.game.game_state import BallState, EvaderCommand, GameState, RobotState
from pursuit_mj.world import footprint, robot

_PURSUER = robot.default_geometry("pursuer")


class _Scripted:
    """A pursuer that drives straight on at speed_mps until stop_s of game time, then commands
    a stop (the simulator brakes it at about 4 m/s^2)."""

    def __init__(self, speed_mps, stop_s=math.inf):
        self.speed_mps, self.stop_s = speed_mps, stop_s

    def __call__(self, timestep):
        moving = float(timestep.observation["time"][0]) < self.stop_s - 1e-9
        return np.array(_PURSUER.wheel_speeds(self.speed_mps if moving else 0.0, 0.0))


class _Recording:
    """Plays `evader` and keeps its choice each control cycle."""

    def __init__(self, evader):
        self.evader, self.choices = evader, []

    def reset(self, random_state):
        self.evader.reset(random_state)
        self.choices.clear()

    def __call__(self, state):
        command = self.evader(state)
        self.choices.append(getattr(self.evader, "last_choice", None))
        return command


def _game(evader, pursuer_start, speed_mps, stop_s=math.inf, **task_kwargs):
    """One game on the true state (exact views) from E's start (5, 2.5, 0) against the
    scripted P; the GameResult."""
    env = suite.load("intercept", "dribble", task_kwargs={
        "random": 0, "observation_noise": noise.Exact(), "evader": evader,
        "pursuer_start": pursuer_start, **task_kwargs})
    return play.run_game(env, _Scripted(speed_mps, stop_s))


def _touched(result):
    return bool(np.any(result.trajectory["contact"]))


def test_it_is_in_the_zoo_beside_the_foul_aware_evader():
    assert {"body_aware", "foul_aware"} <= set(evaders.NAMES)
    evader = evaders.make("body_aware", gap_m=0.1)
    assert isinstance(evader, BodyAwareEvader) and evader.gap_m == 0.1


def test_it_yields_to_a_p_that_stops_in_its_way():
    """P drives up across E's path at 1.5 m/s and brakes to a stop at 1.2 s, in E's way. The
    rule-based E runs into it and is called for the foul; the body-aware E yields, never
    touches P, and scores."""
    script = dict(pursuer_start=(7.5, 1.0, math.pi / 2), speed_mps=1.5, stop_s=1.2)
    assert _game("rule_based", **script).outcome == "evader_foul"
    recording = _Recording(BodyAwareEvader())
    result = _game(recording, **script)
    p_end = result.trajectory["pursuer_pose"][-1]
    assert abs(p_end[1] - 2.5) < 0.5                # P did stop across E's line to the goal
    assert "go_round" in recording.choices          # E changed course for it
    assert not _touched(result) and result.outcome == "goal"


def test_it_goes_round_a_standing_p_rather_than_wait():
    """P stands 1.5 m ahead, between E and the goal. The foul-aware E stops and waits out
    the clock; the body-aware E goes round, past P, and scores without touching it."""
    script = dict(pursuer_start=(6.5, 2.5, math.pi / 2), speed_mps=0.0, time_limit_s=10.0)
    assert _game("foul_aware", **script).outcome == "timeout"
    result = _game(BodyAwareEvader(), **script)
    assert result.outcome == "goal" and not _touched(result)
    assert result.trajectory["evader_pose"][:, 0].max() > 6.5 + 1.0


@pytest.mark.parametrize("start, speed_mps", [((7.0, 2.2, math.pi / 2), 0.5),
                                              ((7.0, 1.0, math.pi / 2), 1.5)])
def test_it_keeps_off_the_flank_of_a_p_that_crosses_its_way(start, speed_mps):
    """P drives sideways across E's path at a constant speed and never stops: the body-aware E
    never touches it (so nothing can be E's foul) and scores."""
    result = _game(BodyAwareEvader(), start, speed_mps)
    assert not _touched(result) and result.outcome == "goal"


def test_the_rule_based_evader_runs_into_the_slow_crossing_p():
    """The first crossing above, played by the rule-based E: it drives into P's flank."""
    assert _game("rule_based", (7.0, 2.2, math.pi / 2), 0.5).outcome == "evader_foul"


def _state(evader, pursuer, has_ball=True):
    """A GameState with E and P at (x, y, theta, v, omega), the ball at E's dribbler."""
    e = RobotState(*map(float, evader))
    offset = robot.default_geometry("evader").dribbler_offset_m
    ball = BallState(e.x + offset * math.cos(e.theta), e.y + offset * math.sin(e.theta), 0.0,
                     0.0)
    return GameState(0.0, RobotState(*map(float, pursuer)), e, ball, has_ball)


def _clear_of_standing_p(state, command, gap_m, horizon_s=1.0):
    """Whether E, from rest, driving `command` (speed ramping at 4 m/s^2, turn rate at once)
    keeps its footprint grown by gap_m off a standing P's for horizon_s: Euler steps of 1 ms,
    worked out here, not by the evader's own check."""
    own, theirs = footprint.footprint("evader"), footprint.footprint("pursuer")
    grown = footprint.Footprint(own.half_length_m + gap_m, own.half_width_m + gap_m)
    e, p = state.evader, state.pursuer
    x, y, theta, v, dt = e.x, e.y, e.theta, e.v, 1e-3
    for _ in range(int(round(horizon_s / dt))):
        v += float(np.clip(command.v - v, -4.0 * dt, 4.0 * dt))
        x, y, theta = x + v * dt * math.cos(theta), y + v * dt * math.sin(theta), \
            theta + command.omega * dt
        if footprint.overlap_depth(p.x - x, p.y - y, theta, p.theta, grown, theirs) > 0.0:
            return False
    return True


def test_a_p_stopped_close_ahead_is_neither_run_into_nor_waited_for():
    """Hand-worked: E at rest at (5, 2.5) facing the goal, P stopped 0.8 m straight ahead, its
    flank to E. Straight on at full speed E covers 1.5 - 1.5^2 / 8 = 1.22 m in the 1 s
    horizon, and its front face (0.25 m ahead of its centre) reaches P's back face at
    5.8 - 0.25 = 5.55 m after 0.30 m: a collision. The rules' own command, full speed turning
    at 1 rad/s, swings E only 1.5 (1 - cos 0.3) = 0.07 m aside by then: a collision too. E
    takes neither, and does not stop: it turns where it stands, clear of P."""
    state = _state((5.0, 2.5, 0.0, 0.0, 0.0), (5.8, 2.5, math.pi / 2, 0.0, 0.0))
    evader = BodyAwareEvader()
    intended = RuleBasedEvader()(state)
    assert intended == EvaderCommand(1.5, 1.0)
    assert not _clear_of_standing_p(state, intended, evader.gap_m)
    assert not _clear_of_standing_p(state, EvaderCommand(1.5, 0.0), evader.gap_m)
    command = evader(state)
    assert evader.yielded and not command.shoot
    assert command != EvaderCommand(1.5, 0.0) and command != EvaderCommand(0.0, 0.0)
    assert _clear_of_standing_p(state, command, evader.gap_m)
    # Turning in place, toward the rules' side (the goal's centre lies straight ahead).
    assert command == EvaderCommand(0.0, 1.0) and evader.last_choice == "give_way"


@pytest.mark.parametrize("pursuer", [(1.0, 0.5, 0.0, 0.0, 0.0),     # far away
                                     (8.2, 1.8, 0.0, 1.5, 0.0),     # beside E, off the line
                                     (8.6, 1.9, math.pi / 2, 1.5, 0.0)])   # about to cross
def test_it_shoots_whenever_the_rule_based_evader_does(pursuer):
    """E 2 m from the goal's centre, facing it, with the ball, P clear of the shot's line:
    the rule-based evader shoots, and so does the body-aware one, even where P is close."""
    state = _state((8.0, 2.5, 0.0, 1.5, 0.0), pursuer)
    rules, evader = RuleBasedEvader(), BodyAwareEvader()
    assert rules(state).shoot and rules.last_rule == "shoot"
    assert evader(state) == rules(state) and evader.last_choice == "rules"


def test_it_plays_the_rules_where_they_are_safe_and_draws_nothing():
    evader, rules = BodyAwareEvader(steer_gain=1.0), RuleBasedEvader(steer_gain=1.0)
    state = _state((3.0, 1.0, 0.3, 1.5, 0.0), (1.0, 4.5, 0.0, 1.5, 0.0))
    assert evader(state) == rules(state) and not evader.yielded
    random_state = np.random.RandomState(7)
    before = random_state.get_state()[1].copy()
    evader.reset(random_state)
    assert np.array_equal(random_state.get_state()[1], before)


@pytest.mark.parametrize("kwargs, word", [
    ({"horizon_s": 0.0}, "horizon_s"), ({"horizon_s": -1.0}, "horizon_s"),
    ({"horizon_s": math.inf}, "horizon_s"), ({"horizon_s": math.nan}, "horizon_s"),
    ({"sample_s": 0.0}, "sample_s"), ({"sample_s": 1.5}, "sample_s"),
    ({"sample_s": -0.1}, "sample_s"),
    ({"gap_m": -0.01}, "gap_m"), ({"gap_m": math.nan}, "gap_m"),
    ({"pursuer_braking_mps2": 0.0}, "pursuer_braking_mps2"),
    ({"pursuer_braking_mps2": -4.0}, "pursuer_braking_mps2"),
    ({"pursuer_braking_mps2": math.inf}, "pursuer_braking_mps2"),
    ({"evader_acceleration_mps2": 0.0}, "evader_acceleration_mps2"),
    ({"pursuer_max_omega_rad_s": -1.0}, "pursuer_max_omega_rad_s"),
    ({"steer_gain": -1.0}, "steer_gain"),
    ({"give_way_s": 0.0}, "give_way_s"), ({"give_way_s": math.nan}, "give_way_s"),
    ({"fault_margin_mps": -0.1}, "fault_margin_mps"),
])
def test_bad_arguments_are_refused_by_name(kwargs, word):
    with pytest.raises(ValueError, match=word):
        evaders.make("body_aware", **kwargs)


def test_a_look_ahead_of_zero_says_what_is_allowed():
    with pytest.raises(ValueError, match=r"horizon_s must be a finite number > 0"):
        BodyAwareEvader(horizon_s=0.0)


@pytest.mark.slow
def test_it_does_not_give_way_for_ever_to_a_p_that_chases_it():
    """Against the legal self-adaptive pursuer that predicts E at its estimated speed, a P
    close behind E leaves nothing clear of every future of P: an E that gave way for as long
    as that lasts (give_way_s of 60 s) lets the clock run out, the default (1 s) goes on where a
    contact could only be P's fault, and no game ends in a timeout or E's foul."""
    def outcomes(**kwargs):
        found = []
        for g in range(1, 5):
            pursuer = pursuers.make("self_adaptive", legal=True, evader_speed="estimated")
            env = suite.load("intercept", "dribble", task_kwargs={
                "start_angle": 0.1, "random": 2026122100 + g,
                "evader": BodyAwareEvader(**kwargs)})
            found.append(play.run_game(env, pursuer).outcome)
        return found

    assert "timeout" in outcomes(give_way_s=60.0)
    assert not {"timeout", "evader_foul"} & set(outcomes())
