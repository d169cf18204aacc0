"""The referee's contact rules with scripted robots, the capture zone that the judge, the reward and
the planner share, and today's games under contact="play_on"."""

import math

import numpy as np
import pytest

from estimation import noise
from pursuit_mj import EvaderCommand, pursuers, suite
from pursuit_mj.experiments import table1
from pursuit_mj.experiments.study import games
from pursuit_mj.game import capture_zone, features, intercept, play, referee, scenario
from pursuit_mj.pursuers import decision, payoff


class Scripted:
    """E driven by a function of the true state (it never shoots)."""

    def __init__(self, command):
        self.command = command

    def reset(self, random_state):
        pass

    def __call__(self, state):
        return self.command(state)


def standing(state):
    return EvaderCommand(0.0, 0.0)


class Driving:
    """P at `speed_mps` straight ahead; once the bodies touch, backs off for `back_cycles`
    cycles and stops (None: keeps driving)."""

    def __init__(self, speed_mps=1.5, back_cycles=None):
        self.speed_mps, self.back_cycles, self.touched_s = speed_mps, back_cycles, None

    def __call__(self, state, physics):
        if self.touched_s is None and physics.robots_touching():
            self.touched_s = state.time
        if self.back_cycles is None or self.touched_s is None:
            return self.speed_mps, 0.0
        if state.time < self.touched_s + self.back_cycles * scenario.CONTROL_PERIOD_S - 1e-9:
            return -self.speed_mps, 0.0
        return 0.0, 0.0


def play_scripted(pursuer, evader, cycles=50, **task_kwargs):
    """(env, rows): rows of (time, P's pose, E's pose, contact) after each cycle, until the
    game ends or `cycles` have passed."""
    task_kwargs.setdefault("observation_noise", noise.Exact())
    env = suite.load("intercept", "dribble", task_kwargs={"random": 0, "evader": Scripted(evader),
                                                          **task_kwargs})
    timestep, geometry, rows = env.reset(), env.physics.geometry("pursuer"), []
    while not timestep.last() and len(rows) < cycles:
        v, omega = pursuer(env.task.state, env.physics)
        timestep = env.step(np.array(geometry.wheel_speeds(v, omega)))
        s = env.task.state
        rows.append((s.time, (s.pursuer.x, s.pursuer.y), (s.evader.x, s.evader.y),
                     env.physics.robots_touching()))
    return env, rows


# Scripted robots --------------------------------------------------------------------------

def test_p_driving_into_es_flank_at_full_speed_is_a_pursuer_foul_within_0_4_s():
    env, rows = play_scripted(Driving(1.5), standing, pursuer_start=(4.9, 1.2, math.pi / 2),
                              evader_start=(5.0, 2.5), start_angle=0.0)
    call, first = env.task.referee.call, env.task.referee.contacts[0]
    assert env.task.outcome == "pursuer_foul" and call.reason == "holding"
    assert rows[-1][0] - first.start_s <= 0.4
    assert call.contact.duration_s == pytest.approx(0.3, abs=0.006)   # called at its 0.3 s
    # P closes, E (pushed) moves away.
    assert call.contact.pursuer_closing_mps > 0.5 > 0.0 > call.contact.evader_closing_mps


def test_e_turning_into_a_stationary_ps_flank_is_an_evader_foul():
    env, _ = play_scripted(lambda state, physics: (0.0, 0.0),
                           lambda state: EvaderCommand(1.5, 0.5),
                           pursuer_start=(5.7, 2.95, math.pi / 2), evader_start=(5.0, 2.5),
                           start_angle=0.0)
    call = env.task.referee.call
    assert env.task.outcome == "evader_foul" and call.reason == "holding"
    assert call.contact.evader_closing_mps > 0.3 and call.contact.pursuer_closing_mps < 0.0
    assert "evader_foul" in intercept.PURSUER_WINS


def test_a_touch_that_ends_before_0_3_s_is_play_on():
    env, rows = play_scripted(Driving(0.75, back_cycles=1), standing, cycles=40,
                              pursuer_start=(4.9, 1.7, math.pi / 2), evader_start=(5.0, 2.5),
                              start_angle=0.0)
    contacts = env.task.referee.contacts
    assert len(contacts) == 1 and 0.0 < contacts[0].duration_s < 0.3
    # P was at fault had it lasted: the rule, not a tie, lets it go.
    assert env.task.referee.at_fault(contacts[0]) == "pursuer_foul"
    assert env.task.outcome is None and env.task.referee.call is None
    assert rows[-1][0] == pytest.approx(4.0) and not any(r[3] for r in rows[-20:])


@pytest.mark.parametrize("go_s, outcome", [(0.5, "pursuer_foul"), (1.2, "ball_out")])
def test_a_ball_out_within_0_5_s_of_a_contact_is_a_foul(go_s, outcome):
    """P knocks a standing E near the side line and backs off; E drives over the line from
    go_s on: within 0.5 s of the contact's end it is P's foul, later an ordinary ball out."""
    env, rows = play_scripted(
        Driving(1.5, back_cycles=3),
        lambda state: EvaderCommand(1.5 if state.time >= go_s - 1e-9 else 0.0, 0.0),
        pursuer_start=(4.2, 4.5, 0.0), evader_start=(5.0, 4.5), start_angle=math.pi / 2)
    task = env.task
    last = task.referee.contacts[-1]
    assert task.outcome == outcome and last.duration_s < 0.3
    assert env.physics.ball_state()[1] > scenario.FIELD_WIDTH_M - 0.11
    if outcome == "pursuer_foul":
        assert task.referee.call.reason == "pushed_out"
        assert 0.0 < task.referee.call.time_s - last.end_s <= 0.5
    else:
        assert task.referee.call is None and rows[-1][0] - 0.1 - last.end_s > 0.5


def test_under_pass_through_the_bodies_overlap_and_e_drives_as_alone():
    def e_path(**kwargs):
        env, rows = play_scripted(evader=lambda state: EvaderCommand(1.5, 0.3), cycles=20,
                                  evader_start=(3.0, 2.5), start_angle=0.0, **kwargs)
        return env, rows, np.array([r[2] for r in rows])

    crossing = dict(pursuer=Driving(1.5), pursuer_start=(4.2, 1.0, math.pi / 2))
    env, rows, through = e_path(contact="pass_through", **crossing)
    _, _, alone = e_path(contact="pass_through", pursuer=lambda s, p: (0.0, 0.0),
                         pursuer_start=(9.5, 0.3, 0.0))
    assert env.task.outcome is None and len(rows) == 20
    assert min(math.dist(p, e) for _, p, e, _ in rows) < 0.35     # 0.5 m bodies overlap
    assert not any(r[3] for r in rows)
    assert np.abs(through - alone).max() <= 0.01
    # The same crossing with the bodies colliding moves E off its path.
    _, _, pushed = e_path(contact="play_on", **crossing)
    assert np.abs(pushed - alone[:len(pushed)]).max() > 0.05


def test_under_pass_through_the_ball_still_collides_with_p():
    """A shot ball that meets only P's edge (P's centre outside the ball's zone) is a capture
    by touch: the ball does not pass through P."""
    env = suite.load("intercept", "shot", task_kwargs={
        "random": 0, "contact": "pass_through", "observation_noise": noise.Exact(),
        "evader": Scripted(standing), "evader_start": (4.0, 2.5), "start_angle": 0.0,
        "pursuer_start": (6.0, 2.5 + 0.32, 0.0)})
    timestep, touched = env.reset(), False
    while not timestep.last():
        timestep = env.step(np.zeros(2))
        touched |= env.physics.touching_ball("pursuer")
    assert env.task.outcome == "capture" and touched


def test_the_contact_record_from_the_sensors_histories_is_every_step_with_contact():
    """The physics reads a cycle's contact steps from MuJoCo's sensor histories after the
    cycle: the same steps and closing speeds as the sensors show after each step one by one,
    whether the cycle is stepped in one call or step by step."""
    def play_watched(observer=None):
        env = suite.load("intercept", "dribble", task_kwargs={"start_angle": 0.8, "random": 1,
                                                              "contact": "play_on"})
        pursuer = pursuers.make("equal_preference")
        pursuer.reset()
        timestep = env.reset()
        env.physics.watch_robot_contact = True    # play_on does not watch: the record stays
        env.physics.substep_observer = observer
        while not timestep.last():
            timestep = env.step(pursuer(timestep))
        return np.array(env.physics.robot_contacts)

    seen = []

    def each_step(physics):
        # The sensors show the step's start: its time, positions and velocities.
        if physics.robots_touching():
            read = physics.named.data.sensordata
            line = read["evader_centre"][:2] - read["pursuer_centre"][:2]
            line /= np.hypot(*line)
            seen.append((physics.data.time - physics.timestep(),
                         read["pursuer_centre_velocity"][:2] @ line,
                         -read["evader_centre_velocity"][:2] @ line))

    step_by_step, in_one_call = play_watched(each_step), play_watched()
    assert len(seen) > 100 and np.array_equal(step_by_step, in_one_call)
    np.testing.assert_allclose(step_by_step, np.array(seen), rtol=0, atol=1e-12)


# The referee's rules by hand --------------------------------------------------------------

class _Physics:
    """What `Referee.judge` reads of a physics, with contact steps put in by hand."""

    def __init__(self):
        self.robot_contacts = []
        self.watch_robot_contact = False

    def geometry(self, name):
        from pursuit_mj.world import robot
        return robot.default_geometry(name)

    def touching_ball(self, name):
        return False


def _judged(steps, **kwargs):
    """The referee after judging one cycle that held `steps` (time, P's, E's closing speed)."""
    ref, physics = referee.Referee(**kwargs), _Physics()
    ref.start(physics, (5.0, 2.5))
    physics.robot_contacts.extend(steps)
    from pursuit_mj.game.game_state import BallState, GameState, RobotState
    state = GameState(1.0, RobotState(1.0, 1.0, 0.0, 0.0, 0.0), RobotState(5.0, 2.5, 0.0, 0.0, 0.0),
                      BallState(5.0, 2.5, 0.0, 0.0), True)
    return ref, ref.judge(state, physics)


def test_steps_closer_than_the_gap_make_one_contact_and_the_means_decide():
    # Steps every 5 ms from 0 to 0.1 s, a gap of 0.15 s, steps from 0.25 to 0.31 s: one contact
    # of 0.31 s (called at 0.3 s), P closing at 0.4 and E at 0.25: P at fault.
    steps = [(0.005 * i, 0.4, 0.25) for i in range(21)] + [
        (0.25 + 0.005 * i, 0.4, 0.25) for i in range(13)]
    ref, outcome = _judged(steps)
    assert outcome == "pursuer_foul" and len(ref.contacts) == 1
    assert ref.call.time_s == pytest.approx(0.3) and ref.call.contact.steps == 21 + 11
    # A gap of 0.2 s starts a new contact: two short ones, play on.
    steps = [(0.005 * i, 0.4, 0.25) for i in range(21)] + [
        (0.3 + 0.005 * i, 0.4, 0.25) for i in range(13)]
    ref, outcome = _judged(steps)
    assert outcome is None and [round(c.duration_s, 6) for c in ref.contacts] == [0.1, 0.06]


@pytest.mark.parametrize("p, e, side", [(0.4, 0.25, "pursuer_foul"), (0.25, 0.4, "evader_foul"),
                                        (0.4, 0.31, None), (0.2, 0.2, None)])
def test_the_faster_closer_is_at_fault_beyond_the_margin(p, e, side):
    ref, outcome = _judged([(0.005 * i, p, e) for i in range(70)])
    assert outcome == side and ref.at_fault(ref.contacts[0]) == side
    assert (ref.call is None) == (side is None)


def test_a_mutual_contact_is_play_on_however_long_and_zero_foul_time_calls_a_touch():
    ref, outcome = _judged([(0.005 * i, 0.3, 0.25) for i in range(200)])
    assert outcome is None and ref.contacts[0].duration_s == pytest.approx(0.995)
    ref, outcome = _judged([(0.5, 1.0, 0.0)], foul_contact_s=0.0)
    assert outcome == "pursuer_foul"


def test_outcomes_and_win_sets():
    assert set(intercept.OUTCOMES) == set(intercept.PURSUER_WINS) | set(
        intercept.EVADER_WINS) | {"timeout"}
    assert "pursuer_foul" in intercept.EVADER_WINS and "evader_foul" in intercept.PURSUER_WINS
    assert not set(intercept.PURSUER_WINS) & set(intercept.EVADER_WINS)


# Bad input ---------------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, match", [
    ({"contact": "rough"}, "contact must be one of 'foul', 'play_on', 'pass_through', "
                           "got 'rough'"),
    ({"contact": None}, "contact must be one of"),
    ({"foul_contact_s": -0.1}, "foul_contact_s must be a finite number >= 0, got -0.1"),
    ({"contact_gap_s": float("nan")}, "contact_gap_s must be a finite number >= 0, got nan"),
    ({"pushed_out_s": float("inf")}, "pushed_out_s must be a finite number >= 0, got inf"),
    ({"fault_margin_mps": -1}, "fault_margin_mps must be a finite number >= 0, got -1"),
    ({"fault_margin_mps": "0.1"}, "fault_margin_mps must be a finite number >= 0"),
])
def test_bad_contact_arguments_name_the_argument_and_what_is_allowed(kwargs, match):
    with pytest.raises(ValueError, match=match):
        suite.load("intercept", "dribble", task_kwargs=kwargs)


# One capture zone ----------------------------------------------------------------------------

DEEP = {"capture_zone_depth_m": 1.5, "capture_zone_width_m": 1.0}


def test_the_judge_and_the_reward_follow_capture_zone_arguments():
    # P 1.2 m ahead of E's front face, 0.4 m off the line: outside the default zone, inside DEEP.
    start = {"pursuer_start": (5.0 + 0.25 + 1.2, 2.9, math.pi), "start_angle": 0.0,
             "random": 0, "observation_noise": noise.Exact()}
    rewards = {}
    for name, zone in (("default", {}), ("deep", DEEP)):
        env = suite.load("intercept", "dribble", task_kwargs={**start, **zone})
        env.reset()
        timestep = env.step(np.zeros(2))
        s = env.task.state
        ref_zone = env.task.referee.capture_zone
        d1 = math.dist((s.pursuer.x, s.pursuer.y), ref_zone.centre(
            s.evader.x, s.evader.y, s.evader.theta, ref_zone.evader_front_m))
        d2 = features.d2_shooting_line(s.pursuer.x, s.pursuer.y, s.ball.x, s.ball.y)
        assert timestep.reward == pytest.approx(features.single_payoff(d1, d2), abs=1e-12)
        rewards[name] = (timestep.reward, env.task.outcome)
    assert rewards["default"][1] is None and rewards["deep"][1] == "capture"
    # d1 to the deep zone's centre, 0.5 m farther along E's heading, is not the default's.
    assert rewards["deep"][0] != pytest.approx(rewards["default"][0], abs=1e-6)


def test_the_planner_follows_the_tasks_zone_through_run_game():
    env = suite.load("intercept", "dribble", task_kwargs={"start_angle": 0.6, "random": 0,
                                                          "contact": "play_on", **DEEP})
    p = pursuers.make("equal_preference")
    play.run_game(env, p)
    zone = env.task.referee.capture_zone
    assert p.planner.capture_zone == zone and zone.depth_m == 1.5 and zone.width_m == 1.0
    # The values P plans by are the expected payoffs against the deep zone's centres.
    pose, evader = np.array([7.0, 2.0, 2.5]), np.array([5.0, 2.5, 0.3])
    values = p.planner.sequence_values(pose, evader)
    p_points = np.array([decision.prediction.unicycle(*pose, scenario.PURSUER_SPEED_MPS, w, 1.0)
                         for w in scenario.PURSUER_ACTIONS_RAD_S])
    e_points = np.array([decision.prediction.unicycle(*evader, scenario.EVADER_SPEED_MPS, w, 1.0)
                         for w in scenario.EVADER_VIRTUAL_ACTIONS_RAD_S])
    targets = payoff.evader_targets(e_points, zone.evader_front_m,
                                    p.planner.evader_dribbler_offset_m, zone)
    by_hand = payoff.Payoff().single(p_points[:, None, 0], p_points[:, None, 1], targets).mean(1)
    assert np.allclose(values, by_hand, atol=1e-5)
    default = decision.Planner(1).sequence_values(pose, evader)
    assert not np.allclose(values, default, atol=1e-3)
    # A steering law aims at the deep zone's centre too.
    steering = pursuers.make("pure_pursuit")
    steering.use_referee(env.task.referee)
    view = type("View", (), {"has_ball": True, "evader": np.r_[evader, 1.5, 0.0],
                             "ball": np.zeros(4)})()
    assert steering.target(view)[0] == pytest.approx(zone.centre(5.0, 2.5, 0.3, 0.25))


def test_the_capture_zone_is_validated_and_drawn_round():
    with pytest.raises(ValueError, match="CaptureZone: depth_m must be a finite number >= 0"):
        capture_zone.CaptureZone(depth_m=float("nan"))
    corners = capture_zone.CaptureZone(0.5, 0.6, 0.25).corners(5.0, 2.5, 0.0, 0.25)
    assert np.allclose(corners, [[5.25, 2.2], [5.75, 2.2], [5.75, 2.8], [5.25, 2.8]])


# Today's games under play_on -----------------------------------------------------------------

# Rows of Table 1 (seed 0, default noise) as the game gave them before the contact rules:
# (angle index, game index, seed, outcome, duration s).
EQUAL_PREFERENCE_ROWS = [(0, 0, 2968811710, "goal", 6.7), (0, 9, 2790678941, "capture", 0.8),
                         (2, 1, 1961547765, "ball_out", 2.1), (6, 2, 3670666263, "ball_out", 2.3),
                         (9, 0, 2214077229, "ball_out", 2.2)]
SELF_ADAPTIVE_CHAIN = [("goal", 6.7), ("goal", 2.1), ("goal", 9.0)]    # angle 0, games 1-3


def _table1_env(angle_index, **kwargs):
    return suite.load("intercept", "dribble", task_kwargs={
        "start_angle": scenario.TABLE1_START_ANGLES_RAD[angle_index],
        "observation_noise": noise.GaussianPose(0.02, 0.02), **kwargs})


@pytest.mark.parametrize("angle_index, game_index, seed, outcome, duration_s",
                         EQUAL_PREFERENCE_ROWS)
def test_play_on_gives_table1s_rows(angle_index, game_index, seed, outcome, duration_s):
    assert table1.game_seed(0, angle_index, game_index) == seed
    env = _table1_env(angle_index, contact="play_on")
    env.task.seed(table1.game_seed(0, angle_index, game_index))
    result = play.run_game(env, games.make_pursuer("equal_preference", horizon=1))
    assert (result.outcome, round(result.duration, 6)) == (outcome, duration_s)


def test_play_on_gives_table1s_learning_chain_and_foul_changes_it():
    results = {}
    for contact in ("play_on", "foul"):
        env = _table1_env(0, contact=contact)
        pursuer = games.make_pursuer("self_adaptive", horizon=1)
        results[contact] = []
        for game_index in range(len(SELF_ADAPTIVE_CHAIN)):
            env.task.seed(table1.game_seed(0, 0, game_index))
            result = play.run_game(env, pursuer)
            results[contact].append((result.outcome, round(result.duration, 6)))
    assert results["play_on"] == SELF_ADAPTIVE_CHAIN
    assert results["foul"] != results["play_on"]


def test_the_zone_is_placed_in_one_place_for_a_dribble_a_shot_and_a_ball_at_rest():
    zone = capture_zone.CaptureZone(0.5, 0.6, evader_front_m=0.3)
    assert zone.placement(True, (1.0, 2.0, 0.5), (9.0, 9.0, 1.0, 1.0)) == (1.0, 2.0, 0.5, 0.3)
    x, y, heading, offset = zone.placement(False, (1.0, 2.0, 0.5), (4.0, 3.0, 0.0, -2.0))
    assert (x, y, offset) == (4.0, 3.0, 0.0) and heading == pytest.approx(-np.pi / 2)
    assert zone.placement(False, (1.0, 2.0, 0.5), (4.0, 3.0, 0.0, 0.0))[2] == 0.0
    # The centre of the placed zone: 0.3 + 0.25 m ahead of E along its heading.
    cx, cy = zone.centre(*zone.placement(True, (1.0, 2.0, 0.0), (0, 0, 0, 0)))
    assert (cx, cy) == pytest.approx((1.55, 2.0))


def test_the_rules_arrive_as_one_object_and_the_task_judges_by_its_own_copy():
    rules = referee.Referee("play_on", capture_zone=capture_zone.CaptureZone(1.5, 1.0))
    env = suite.load("intercept", "dribble", task_kwargs={"rules": rules, "time_limit_s": 5.0})
    judge = env.task.referee
    assert judge is not rules and judge.contact == "play_on" and judge.time_limit_s == 5.0
    assert judge.capture_zone == rules.capture_zone
    shorthand = suite.load("intercept", "dribble", task_kwargs={
        "contact": "play_on", "capture_zone_depth_m": 1.5, "capture_zone_width_m": 1.0})
    assert repr(shorthand.task.referee) == repr(judge)
    with pytest.raises(ValueError, match="rules= or as contact, foul_contact_s, not both"):
        suite.load("intercept", "dribble", task_kwargs={
            "rules": rules, "contact": "pass_through", "foul_contact_s": 1.0})
    with pytest.raises(TypeError, match="rules must be a referee.Referee"):
        suite.load("intercept", "dribble", task_kwargs={"rules": "play_on"})


def test_the_one_v_one_call_and_capture_name_the_pursuer():
    ref, outcome = _judged([(0.005 * i, 0.4, 0.25) for i in range(70)])
    assert outcome == "pursuer_foul" and ref.call.pursuer == "pursuer"
    assert ref.pair_contacts == {("pursuer", "evader"): ref.contacts} and ref.captured_by is None
    env = suite.load("intercept", "dribble", task_kwargs={
        "pursuer_start": (5.0 + 0.25 + 1.2, 2.9, math.pi), "start_angle": 0.0, "random": 0,
        "observation_noise": noise.Exact(), **DEEP})
    env.reset()
    env.step(np.zeros(2))
    assert env.task.outcome == "capture" and env.task.referee.captured_by == "pursuer"
