"""E's rules against several pursuers (docs/scenario.md, "E's rules"), on scripted states: E
avoids the nearest pursuer within 2.0 m and +-60 deg of its heading, and shoots only where every
pursuer's footprint is farther than 0.3 m from the shot's segment. With one pursuer the
commands are the 1-v-1 game's."""

import math

import numpy as np
import pytest

from pursuit_mj import evaders
from pursuit_mj.evaders import rule_based
from pursuit_mj.evaders.body_aware import BodyAwareEvader
from pursuit_mj.evaders.foul_aware import FoulAwareEvader
from pursuit_mj.evaders.potential_field import PotentialFieldEvader
from pursuit_mj.evaders.rule_based import RuleBasedEvader
from pursuit_mj.game import pitch, scenario
from pursuit_mj.game.game_state import BallState, EvaderCommand, GameState, RobotState

# E in midfield facing the goal's centre (bearing 0 to it), the ball 0.4 m ahead: 5.6 m from
# the goal's centre, beyond the 3.5 m shooting range, so rule 1 never fires here.
MIDFIELD_E = (4.0, 2.5, 0.0, 1.5, 0.0)
# E 2.5 m from the goal's centre facing it: the ball at (7.9, 2.5), 2.1 m from the goal's
# centre, and the shot's segment runs along y = 2.5 from x = 7.9 to the goal line at x = 10.
SHOOTING_E = (7.5, 2.5, 0.0, 1.5, 0.0)
FAR = (1.0, 0.5, 0.0, 0.0, 0.0)     # a pursuer far behind E, out of every rule's way


def _team(evader, *pursuers, has_ball=True):
    """A GameState with E at `evader` and the pursuers (x, y, theta, v, omega each, P0 first),
    the ball 0.4 m ahead of E."""
    e = RobotState(*map(float, evader))
    ball = BallState(e.x + 0.4 * math.cos(e.theta), e.y + 0.4 * math.sin(e.theta), 0.0, 0.0)
    return GameState.of_team(0.0, [RobotState(*map(float, p)) for p in pursuers], e, ball,
                             has_ball)


def _at(x, y, distance_m, bearing_deg):
    """A standing pursuer `distance_m` from (x, y) at `bearing_deg` from the +x axis."""
    angle = math.radians(bearing_deg)
    return (x + distance_m * math.cos(angle), y + distance_m * math.sin(angle), math.pi, 0.0, 0.0)


# The state ------------------------------------------------------------------------------------

def test_the_five_field_state_is_the_one_pursuer_game():
    p, e = RobotState(1.0, 2.0, 0.0, 0.0, 0.0), RobotState(4.0, 2.5, 0.0, 1.5, 0.0)
    ball = BallState(4.4, 2.5, 0.0, 0.0)
    state = GameState(0.0, p, e, ball, True)
    assert state.pursuers == (state.pursuer,) == (p,)
    assert state.other_pursuers == ()
    assert GameState.of_team(0.0, [p], e, ball, True) == state


def test_a_team_state_lists_p0_first_and_keeps_p0_as_the_pursuer():
    p0, p1 = RobotState(1.0, 2.0, 0.0, 0.0, 0.0), RobotState(6.0, 1.0, 1.0, 0.5, 0.0)
    state = GameState.of_team(3.0, (p0, p1), RobotState(4.0, 2.5, 0.0, 1.5, 0.0),
                              BallState(4.4, 2.5, 0.0, 0.0), False)
    assert state.pursuers == (p0, p1) and state.pursuer == p0
    assert state.other_pursuers == (p1,) and state.time == 3.0
    with pytest.raises(AttributeError):
        state.pursuer = p1      # read-only, as every GameState


@pytest.mark.parametrize("pursuers, error, words", [
    ((), ValueError, "pursuers must hold at least one RobotState"),
    (((1.0, 2.0, 0.0, 0.0, 0.0),), TypeError, r"pursuers\[0\] must be a RobotState"),
    (3, TypeError, "pursuers must be a sequence of RobotState"),
])
def test_a_team_state_refuses_a_bad_team_by_name(pursuers, error, words):
    e = RobotState(4.0, 2.5, 0.0, 1.5, 0.0)
    with pytest.raises(error, match=words):
        GameState.of_team(0.0, pursuers, e, BallState(4.4, 2.5, 0.0, 0.0), True)


# Rule 2: avoid the nearest pursuer in reach and cone -------------------------------------------

def test_e_avoids_the_nearer_of_two_pursuers_in_its_cone():
    """E at (4, 2.5) facing the goal. P0 at (5.5, 2.0): 1.58 m away, 18.4 deg to the right; P1
    at (5.0, 3.0): 1.12 m away, 26.6 deg to the left. Both lie within 2.0 m and +-60 deg; P1 is
    nearer, so E turns right, away from P1, at the full 1 rad/s (the point 1 m ahead along
    E's heading turned 0.5 rad right, (4.88, 2.02), lies well inside the field)."""
    p0, p1 = (5.5, 2.0, math.pi, 0.0, 0.0), (5.0, 3.0, math.pi, 0.0, 0.0)
    assert math.hypot(1.5, 0.5) == pytest.approx(1.581, abs=1e-3)
    assert math.hypot(1.0, 0.5) == pytest.approx(1.118, abs=1e-3)
    evader = RuleBasedEvader()
    command = evader(_team(MIDFIELD_E, p0, p1))
    assert evader.last_rule == "avoid" and evader.last_avoided == 1
    assert command == EvaderCommand(1.5, -1.0)
    # Alone, P0 (to the right) would turn E left: the team's answer is P1's.
    assert evader(_team(MIDFIELD_E, p0)) == EvaderCommand(1.5, 1.0)
    # Nearness decides, not the order: with the two swapped E still turns away from (5, 3).
    assert evader(_team(MIDFIELD_E, p1, p0)) == EvaderCommand(1.5, -1.0)
    assert evader.last_avoided == 0


def test_e_ignores_a_nearer_pursuer_outside_its_cone():
    """P1 1.0 m from E but 65 deg to its left, outside the +-60 deg cone; P0 at (5.5, 2.0),
    1.58 m away 18.4 deg to the right: E avoids P0 and turns left."""
    p0, p1 = (5.5, 2.0, math.pi, 0.0, 0.0), _at(4.0, 2.5, 1.0, 65.0)
    evader = RuleBasedEvader()
    assert evader(_team(MIDFIELD_E, p0, p1)) == EvaderCommand(1.5, 1.0)
    assert evader.last_rule == "avoid" and evader.last_avoided == 0


def test_e_ignores_pursuers_beyond_reach_or_outside_the_cone():
    """P0 0.8 m to E's left (90 deg, outside the cone); P1 2.1 m dead ahead (beyond 2.0 m): E
    avoids neither and dribbles on toward the goal's centre, dead ahead (omega 0). P1 brought
    to 2.0 m dead ahead is in reach: E turns toward the goal's side, here the left (the goal's
    centre lies straight ahead, at bearing 0)."""
    p0 = _at(4.0, 2.5, 0.8, 90.0)
    evader = RuleBasedEvader()
    assert evader(_team(MIDFIELD_E, p0, (6.1, 2.5, math.pi, 0.0, 0.0))) == EvaderCommand(1.5, 0.0)
    assert evader.last_rule == "dribble" and evader.last_avoided is None
    assert evader(_team(MIDFIELD_E, p0, (6.0, 2.5, math.pi, 0.0, 0.0))) == EvaderCommand(1.5, 1.0)
    assert evader.last_rule == "avoid" and evader.last_avoided == 1


# Rule 1: shoot only past every pursuer ---------------------------------------------------------

# P's footprint is 0.5 m square (0.25 m half-extents), facing along x: a P centred at y = 3.0
# has its near face at y = 2.75, 0.25 m from the shot's segment along y = 2.5 (within 0.3 m);
# one at y = 1.9 or y = 3.1 has its near face 0.35 m from it (clear).
BLOCKING_P = (9.0, 3.0, 0.0, 0.0, 0.0)
CLEAR_BELOW = (9.0, 1.9, 0.0, 0.0, 0.0)
CLEAR_ABOVE = (9.0, 3.1, 0.0, 0.0, 0.0)


def test_e_shoots_only_past_both_pursuers():
    evader = RuleBasedEvader()
    # A clear line past P0 alone: E shoots.
    assert evader(_team(SHOOTING_E, CLEAR_BELOW)).shoot and evader.last_rule == "shoot"
    # Clear past P0, but P1's footprint lies 0.25 m from the segment: no shot.
    assert not evader.clear_shot(_team(SHOOTING_E, CLEAR_BELOW, BLOCKING_P))
    assert not evader(_team(SHOOTING_E, CLEAR_BELOW, BLOCKING_P)).shoot
    assert evader.last_rule != "shoot"
    # Either of the two blocks it.
    assert not evader(_team(SHOOTING_E, BLOCKING_P, CLEAR_BELOW)).shoot
    # Both clear by 0.35 m: E shoots, straight on at its speed.
    command = evader(_team(SHOOTING_E, CLEAR_BELOW, CLEAR_ABOVE))
    assert command == EvaderCommand(1.5, 0.0, shoot=True) and evader.last_rule == "shoot"


@pytest.mark.parametrize("name", ["potential_field", "feint", "line_runner", "foul_aware",
                                  "body_aware", "learned"])
def test_the_zoo_shoots_by_the_same_team_rule(name):
    """Every evader that shoots by E's rule 1 holds its shot for P1's footprint."""
    clear, blocked = (_team(SHOOTING_E, CLEAR_BELOW, CLEAR_ABOVE),
                      _team(SHOOTING_E, CLEAR_BELOW, BLOCKING_P))
    evader = evaders.make(name)
    evader.reset(np.random.RandomState(0))
    assert evader(clear).shoot
    assert not evader(blocked).shoot


# The zoo's other rules against a team ----------------------------------------------------------

def test_the_potential_field_adds_every_pursuers_repulsion():
    """E at (5, 2.5) facing the goal, 2.5 m from both side lines and 5 m from the back line
    (all beyond the lines' 0.8 m reach). P0 1 m to E's left: its push is
    1 * (1/1 - 1/2.5) / 1^2 = 0.6 toward the right, so the force is (1, -0.6). P1 1 m to E's
    right pushes 0.6 back to the left: the force is the goal's pull alone, (1, 0)."""
    e = (5.0, 2.5, 0.0, 1.5, 0.0)
    p0, p1 = (5.0, 3.5, 0.0, 0.0, 0.0), (5.0, 1.5, 0.0, 0.0, 0.0)
    evader = PotentialFieldEvader()
    assert evader.force(_team(e, p0)) == pytest.approx((1.0, -0.6), abs=1e-12)
    assert evader.force(_team(e, p0, p1)) == pytest.approx((1.0, 0.0), abs=1e-12)
    assert evader(_team(e, p0, p1)) == EvaderCommand(1.5, 0.0)


def test_the_foul_aware_evader_yields_to_p1():
    """P1 stands 0.9 m ahead of E, its flank to E (the zoo's yielding case); P0 is far away.
    The rules turn E at full speed into P1's flank, so E yields; with P1 gone it does not."""
    e, p1 = (5.0, 2.5, 0.0, 1.5, 0.0), (5.9, 2.5, math.pi / 2, 0.0, 0.0)
    evader = FoulAwareEvader()
    assert evader(_team(e, FAR, p1)) != RuleBasedEvader()(_team(e, FAR, p1))
    assert evader.yielded
    assert evader(_team(e, FAR)) == EvaderCommand(1.5, 0.0) and not evader.yielded


def test_the_body_aware_evader_gives_way_to_p1():
    """E at rest at (5, 2.5) facing the goal, P1 stopped 0.8 m ahead, its flank to E (the
    body-aware tests' hand-worked case): E turns in place toward the rules' side, as it does
    for P alone; P0 far away changes nothing."""
    e, p1 = (5.0, 2.5, 0.0, 0.0, 0.0), (5.8, 2.5, math.pi / 2, 0.0, 0.0)
    evader = BodyAwareEvader()
    assert evader(_team(e, FAR, p1)) == EvaderCommand(0.0, 1.0)
    assert evader.yielded and evader.last_choice == "give_way"
    evader.reset(None)
    assert evader(_team(e, FAR)) == EvaderCommand(1.5, 0.0) and not evader.yielded


def test_the_feint_starts_on_p1():
    """P0 far away, P1 1.5 m ahead of E (within the feint's 2.5 m and +-60 deg): the feint
    starts, showing left first."""
    evader = evaders.make("feint")
    evader.reset(np.random.RandomState(0))
    assert evader(_team(MIDFIELD_E, FAR, (5.5, 2.5, math.pi, 0.0, 0.0))) == EvaderCommand(1.5, 1.0)
    assert evader.last_phase == "show"


@pytest.mark.parametrize("name", ["rule_based", "foul_aware", "body_aware", "feint"])
def test_a_second_pursuer_on_p0s_spot_changes_nothing(name):
    """The rules ask about the nearest pursuer or every one: a P1 on P0's very spot adds
    nothing to them, on states sampled from a seeded random state."""
    single, double = evaders.make(name), evaders.make(name)
    single.reset(np.random.RandomState(0))
    double.reset(np.random.RandomState(0))
    for state in _sampled_states(np.random.RandomState(5), 200):
        assert single(state) == double(state._replace(other_pursuers=(state.pursuer,)))


# The 1-v-1 game's commands are the rules' before the team ------------------------------------

def _one_pursuer_rules(evader, state):
    """The rule-based evader's command as its rules read before a team: rule 1 against P's
    footprint, rule 2 on P alone, then rule 3 (the evader's own thresholds and helpers)."""
    e, b, p = state.evader, state.ball, state.pursuer
    gx, gy = scenario.GOAL_CENTRE_XY_M
    if state.evader_has_ball and math.hypot(b.x - gx, b.y - gy) <= evader.shoot_range_m:
        hits, y_cross = pitch.ray_hits_mouth(b.x, b.y, e.theta)
        if hits and rule_based._segment_to_rectangle(
                b.x, b.y, scenario.GOAL_LINE_X_M, float(y_cross), p.x, p.y, p.theta,
                evader._pursuer_half_extents_m) > evader.shoot_clearance_m:
            return EvaderCommand(evader.speed_mps, 0.0, shoot=True)
    bearing_to_p = rule_based._bearing(e, p.x, p.y)
    if (math.hypot(p.x - e.x, p.y - e.y) <= evader.avoid_range_m
            and abs(bearing_to_p) <= evader.avoid_half_angle_rad):
        return EvaderCommand(evader.speed_mps, evader._avoid_turn(e, bearing_to_p))
    error = rule_based._bearing(e, gx, gy)
    omega = min(max(evader.steer_gain * error, -evader.max_omega_rad_s), evader.max_omega_rad_s)
    return EvaderCommand(evader.speed_mps, omega)


def _sampled_states(random_state, count):
    """`count` one-pursuer states: E anywhere on the field with the ball 0.4 m ahead, P within
    3 m of E at any bearing (so every rule comes up)."""
    states = []
    for k in range(count):
        ex, ey = random_state.uniform(0.3, 9.7), random_state.uniform(0.3, 4.7)
        theta = random_state.uniform(-math.pi, math.pi)
        distance_m, bearing = random_state.uniform(0.3, 3.0), random_state.uniform(-3.2, 3.2)
        pursuer = (ex + distance_m * math.cos(bearing), ey + distance_m * math.sin(bearing),
                   random_state.uniform(-math.pi, math.pi), random_state.uniform(0.0, 2.0),
                   random_state.uniform(-2.0, 2.0))
        state = _team((ex, ey, theta, 1.5, 0.0), pursuer, has_ball=random_state.rand() < 0.8)
        states.append(state._replace(time=0.1 * k))
    return states


def test_the_one_pursuer_commands_are_the_rules_before_the_team():
    """On the scripted states above and 400 sampled ones, E's command with one pursuer equals,
    to the bit, the one-pursuer rules' (and every rule comes up)."""
    evader = RuleBasedEvader()
    states = [_team(MIDFIELD_E, (5.5, 2.0, math.pi, 0.0, 0.0)),
              _team(SHOOTING_E, CLEAR_BELOW), _team(SHOOTING_E, BLOCKING_P),
              _team(MIDFIELD_E, (6.0, 2.5, math.pi, 0.0, 0.0)), _team(MIDFIELD_E, FAR)]
    rules_seen = set()
    for state in states + _sampled_states(np.random.RandomState(0), 400):
        assert state.pursuers == (state.pursuer,)
        command = evader(state)
        expected = _one_pursuer_rules(evader, state)
        assert command == expected
        assert type(command.v) is type(expected.v) and type(command.omega) is type(expected.omega)
        rules_seen.add(evader.last_rule)
    assert rules_seen == {"shoot", "avoid", "dribble"}
