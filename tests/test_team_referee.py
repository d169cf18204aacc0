"""The referee in a team game, with scripted robots on the team scene (two pursuers and E): each
pursuer captures and fouls on its own, E fouls on either, teammates' contact is physics only."""

import math

import pytest

from pursuit_mj.game import capture_zone, referee, scenario
from pursuit_mj.game.game_state import BallState, GameState, RobotState
from pursuit_mj.world.physics import Physics

# Physics steps per control cycle, as the task steps them (0.1 s of 5 ms steps).
CYCLE_STEPS = 20
FAR_P0 = (9.0, 4.0, math.pi)          # pursuer_0 standing far from the play


def standing(time_s):
    return 0.0, 0.0


def true_state(physics):
    """The team's GameState as the physics holds it now (the task's reading)."""
    return GameState.of_team(
        physics.time(), [RobotState(*physics.robot_state(n)) for n in physics.pursuer_names],
        RobotState(*physics.robot_state("evader")), BallState(*physics.ball_state()),
        physics.dribbling)


def play_scripted(poses, drives, cycles=20, **referee_kwargs):
    """(referee, rows) of a team game with E dribbling: robot `name` starts at `poses[name]`
    (x m, y m, theta rad) and drives at `drives[name](time)` = (v m/s, omega rad/s), standing
    where it has none; rows of (time s, outcome, pursuers touching each other) after each cycle,
    until the referee ends the game or `cycles` have passed."""
    physics = Physics.load(pursuers=2)
    for name, pose in poses.items():
        physics.set_pose(name, *pose)
    physics.start_dribble()
    judge = referee.Referee(**referee_kwargs)
    judge.start(physics, physics.ball_state()[:2])
    assert physics.watch_robot_contact == judge.judges_contact
    rows = []
    while len(rows) < cycles:
        for name in physics.robot_names:
            v, omega = drives.get(name, standing)(physics.time())
            physics.set_wheel_speeds(name, physics.geometry(name).wheel_speeds(v, omega))
        physics.step(CYCLE_STEPS)
        state = true_state(physics)
        outcome = judge.judge(state, physics)
        rows.append((state.time, outcome, physics.pair_touching("pursuer_0", "pursuer_1")))
        if outcome is not None:
            break
    return judge, physics, rows


def test_a_push_by_pursuer_1_on_e_is_pursuer_1s_foul_while_pursuer_0_is_far():
    judge, _, rows = play_scripted(
        {"pursuer_0": FAR_P0, "pursuer_1": (4.9, 1.2, math.pi / 2), "evader": (5.0, 2.5, 0.0)},
        {"pursuer_1": lambda t: (1.5, 0.0)})
    call = judge.call
    assert rows[-1][1] == "pursuer_foul" and call.outcome == "pursuer_foul"
    assert call.pursuer == "pursuer_1" and call.reason == "holding"
    assert call.contact.duration_s == pytest.approx(0.3, abs=0.006)
    assert call.contact.pursuer_closing_mps > 0.5 > 0.0 > call.contact.evader_closing_mps
    # The contact is pursuer_1's with E; pursuer_0 (and `contacts`, its record) had none.
    assert judge.pair_contacts["pursuer_1", "evader"] == [call.contact]
    assert judge.pair_contacts["pursuer_0", "evader"] == [] and judge.contacts == []


def test_e_driving_into_a_standing_pursuer_0_is_es_foul_naming_pursuer_0():
    judge, _, rows = play_scripted(
        {"pursuer_0": (5.7, 2.95, math.pi / 2), "pursuer_1": (1.0, 4.5, 0.0),
         "evader": (5.0, 2.5, 0.0)},
        {"evader": lambda t: (1.5, 0.5)})
    call = judge.call
    assert rows[-1][1] == "evader_foul" and call.reason == "holding"
    assert call.pursuer == "pursuer_0" and judge.contacts == [call.contact]
    assert call.contact.evader_closing_mps > 0.3 and call.contact.pursuer_closing_mps < 0.0
    assert judge.pair_contacts["pursuer_1", "evader"] == []


def test_teammates_colliding_is_play_on_however_long():
    """pursuer_1 drives into a standing pursuer_0 as it drove into E above: no foul, no
    capture, for a contact far longer than foul_contact_s."""
    judge, physics, rows = play_scripted(
        {"pursuer_0": (5.0, 2.5, 0.0), "pursuer_1": (4.9, 1.2, math.pi / 2),
         "evader": (2.0, 4.0, math.pi)},
        {"pursuer_1": lambda t: (1.5, 0.0)}, cycles=20)
    touching = [time_s for time_s, _, touch in rows if touch]
    assert len(rows) == 20 and all(outcome is None for _, outcome, _ in rows)
    assert len(touching) >= 10 and touching[-1] - touching[0] > 3 * judge.foul_contact_s
    assert judge.call is None and judge.captured_by is None
    assert all(contacts == [] for contacts in judge.pair_contacts.values())
    # The physics records the teammates' steps with contact; the referee drops them each cycle.
    teammates = physics.pair_contacts["pursuer_0", "pursuer_1"]
    physics.step(CYCLE_STEPS)
    assert physics.pair_touching("pursuer_0", "pursuer_1") and len(teammates) > 0
    assert judge.judge(true_state(physics), physics) is None and teammates == []


@pytest.mark.parametrize("zone, outcome", [(capture_zone.CaptureZone(1.5, 1.0), "capture"),
                                           (capture_zone.CaptureZone(), None)])
def test_pursuer_1s_centre_in_es_zone_is_a_capture_though_pursuer_0_is_far(zone, outcome):
    # pursuer_1 1.2 m ahead of E's front face, 0.4 m off its heading: inside the 1.5 m by
    # 1.0 m zone, outside the default 0.5 m by 0.6 m.
    judge, _, rows = play_scripted(
        {"pursuer_0": FAR_P0, "pursuer_1": (5.0 + 0.25 + 1.2, 2.9, math.pi),
         "evader": (5.0, 2.5, 0.0)}, {}, cycles=1, capture_zone=zone)
    assert rows[-1][1] == outcome
    assert judge.captured_by == ("pursuer_1" if outcome else None)


def test_a_state_without_the_physics_team_names_the_argument():
    physics = Physics.load(pursuers=2)
    physics.start_dribble()
    judge = referee.Referee()
    judge.start(physics, physics.ball_state()[:2])
    robot = RobotState(*physics.robot_state("pursuer_0"))
    state = GameState(0.0, robot, RobotState(*physics.robot_state("evader")),
                      BallState(*physics.ball_state()), True)
    with pytest.raises(ValueError, match=r"state must hold the 2 pursuers \('pursuer_0', "
                                         r"'pursuer_1'\) .* got 1"):
        judge.judge(state, physics)


# Two pairs' calls in one cycle, by hand ----------------------------------------------------

class _TeamPhysics:
    """What `Referee.start` and `judge` read of a two-pursuer physics, with each pair's contact
    steps (time s, first's and second's closing speed m/s) put in by hand."""

    pursuer_names = ("pursuer_0", "pursuer_1")
    watch_robot_contact = False

    def __init__(self):
        self.pair_contacts = {("pursuer_0", "evader"): [], ("pursuer_1", "evader"): [],
                              ("pursuer_0", "pursuer_1"): []}
        self.robot_contacts = self.pair_contacts["pursuer_0", "evader"]

    def geometry(self, name):
        from pursuit_mj.world import robot
        return robot.default_geometry(name)

    def touching_ball(self, name):
        return False


def _judged(steps, ball=(5.0, 2.5, 0.0, 0.0), has_ball=True):
    """The referee and its outcome after one cycle at 1 s that held `steps` {pair: steps}."""
    judge, physics = referee.Referee(), _TeamPhysics()
    judge.start(physics, (5.0, 2.5))
    for pair, pair_steps in steps.items():
        physics.pair_contacts[pair].extend(pair_steps)
    far = RobotState(1.0, 1.0, 0.0, 0.0, 0.0)
    state = GameState.of_team(1.0, (far, far), RobotState(5.0, 2.5, 0.0, 0.0, 0.0),
                              BallState(*ball), has_ball)
    return judge, judge.judge(state, physics)


def _held(start_s, p_closing, e_closing, count=70):
    return [(start_s + 0.005 * i, p_closing, e_closing) for i in range(count)]


def test_of_two_holding_calls_in_one_cycle_the_earlier_stands():
    # E holds pursuer_0 from 0.1 s (called at 0.4 s), pursuer_1 pushes E from 0.05 s (0.35 s).
    judge, outcome = _judged({("pursuer_0", "evader"): _held(0.1, 0.0, 0.5),
                              ("pursuer_1", "evader"): _held(0.05, 0.5, 0.0)})
    assert outcome == "pursuer_foul" and judge.call.pursuer == "pursuer_1"
    assert judge.call.time_s == pytest.approx(0.35)
    # Both pairs' contacts are kept, each in its own record.
    assert len(judge.pair_contacts["pursuer_0", "evader"]) == 1 == len(judge.contacts)
    judge, outcome = _judged({("pursuer_0", "evader"): _held(0.05, 0.0, 0.5),
                              ("pursuer_1", "evader"): _held(0.1, 0.5, 0.0)})
    assert outcome == "evader_foul" and judge.call.pursuer == "pursuer_0"


def test_a_ball_pushed_out_is_called_on_the_pair_whose_contact_ended_last():
    # Two short contacts (no holding), the ball over the side line this cycle: pursuer_0's
    # (its fault) ended at 0.85 s, pursuer_1's (E's fault) at 0.9 s.
    out = (5.0, scenario.FIELD_WIDTH_M + 0.2, 0.0, 1.0)
    judge, outcome = _judged({("pursuer_0", "evader"): _held(0.8, 0.5, 0.0, count=11),
                              ("pursuer_1", "evader"): _held(0.85, 0.0, 0.5, count=11)},
                             ball=out, has_ball=False)
    assert outcome == "evader_foul" and judge.call.reason == "pushed_out"
    assert judge.call.pursuer == "pursuer_1"
    # A teammates' contact is no pair the rule judges: alone, the ball out is a ball out.
    judge, outcome = _judged({("pursuer_0", "pursuer_1"): _held(0.8, 0.5, 0.0, count=11)},
                             ball=out, has_ball=False)
    assert outcome == "ball_out" and judge.call is None
