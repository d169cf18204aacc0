"""The legal form of the predictive pursuers: the contact feature's overlap depth by hand, the
action set and wheel commands, P's own acceleration (measured in the simulator), the k = 1
values against a plain loop, the beam against the exhaustive search, and bad input."""

import math

import dm_env
import numpy as np
import pytest
from exact_views import exact_ball_filter, exact_filter
from paths_by_hand import e_path as _e_path
from paths_by_hand import p_path as _p_path

from pursuit_mj import RuleBasedEvader, pursuers
from pursuit_mj.game import capture_zone, features, intercept, scenario
from pursuit_mj.pursuers import contact, decision, legal, timing
from pursuit_mj.world import robot, scene

SQUARE = contact.Footprint(0.25, 0.25)
FAST = dict(evader_filter=exact_filter, ball_filter=exact_ball_filter)


def observation(p=(7.5, 2.5, math.pi), e=(5.0, 2.5, 0.0), speed=1.5):
    one = lambda v: np.array([float(v)])       # noqa: E731
    ball = (e[0] + 0.3645 * math.cos(e[2]), e[1] + 0.3645 * math.sin(e[2]))
    return {"pursuer_pose": np.array(p, float), "pursuer_velocity": np.array([speed, 0.0]),
            "evader_pose": np.array(e, float), "evader_pose_fresh": one(1),
            "evader_pose_delay": one(0), "ball_position": np.array(ball, float),
            "ball_position_fresh": one(1), "ball_position_delay": one(0),
            "evader_has_ball": one(1), "time": one(0)}


# The contact feature -------------------------------------------------------------------------

def test_the_footprint_is_the_models_shell():
    model = scene.scene_model()
    for name in ("pursuer", "evader"):
        shell = model.geom(f"{name}_shell")
        assert shell.pos[0] == 0.0      # centred on the chassis, as contact.footprint reads it
        assert contact.footprint(name) == (pytest.approx(shell.size[0]),
                                           pytest.approx(shell.size[1]))
    assert contact.footprint("pursuer") == (0.25, 0.25)


@pytest.mark.parametrize("dx, dy, theta_a, theta_b, expected", [
    (0.4, 0.0, 0.0, 0.0, 0.1),                  # side by side, 0.1 m into each other
    (0.0, -0.45, 0.0, 0.0, 0.05),
    (0.4, 0.3, 0.0, 0.0, 0.1),                  # the smaller of 0.1 along x and 0.2 along y
    (0.6, 0.0, 0.0, 0.0, 0.0),                  # separated
    (0.5, 0.0, 0.0, 0.0, 0.0),                  # faces touching
    # b turned by 45 deg: its corner reaches 0.25 sqrt 2 along x: 0.25 + 0.35355 - 0.5.
    (0.5, 0.0, 0.0, math.pi / 4, 0.25 + 0.25 * math.sqrt(2) - 0.5),
    # Both turned alike: the same as aligned, in their own frame.
    (0.4 * math.cos(1.0), 0.4 * math.sin(1.0), 1.0, 1.0, 0.1),
    # b's corner 0.70711 away along the diagonal of a: just apart.
    (0.5, 0.5, 0.0, math.pi / 4, 0.0),
])
def test_overlap_depth_of_placed_squares_by_hand(dx, dy, theta_a, theta_b, expected):
    depth = contact.overlap_depth(dx, dy, theta_a, theta_b, SQUARE, SQUARE)
    assert float(depth) == pytest.approx(expected, abs=1e-12)
    # The same pair seen from b.
    assert float(contact.overlap_depth(-dx, -dy, theta_b, theta_a, SQUARE, SQUARE)) == \
        pytest.approx(expected, abs=1e-12)


def test_overlap_depth_of_rectangles_by_hand():
    long = contact.Footprint(0.3, 0.2)
    # b 0.4 m to a's left: a's width (0.2) and b's (0.25) overlap by 0.05.
    assert float(contact.overlap_depth(0.0, 0.4, 0.0, 0.0, long, SQUARE)) == pytest.approx(0.05)
    # b 0.5 m ahead: a's half length 0.3 and b's 0.25 overlap by 0.05.
    assert float(contact.overlap_depth(0.5, 0.0, 0.0, 0.0, long, SQUARE)) == pytest.approx(0.05)
    # a turned a quarter: its half length now lies across y, 0.3 + 0.25 - 0.5 = 0.05 along y;
    # along x its half width 0.2 + 0.25 - 0.4 = 0.05 too; b at (0.4, 0.5) keeps the smaller.
    assert float(contact.overlap_depth(0.4, 0.5, math.pi / 2, 0.0, long, SQUARE)) == \
        pytest.approx(0.05)
    assert float(contact.overlap_depth(0.42, 0.5, math.pi / 2, 0.0, long, SQUARE)) == \
        pytest.approx(0.03)


def test_masked_peak_stops_at_the_first_capture():
    depth = np.array([[0.1, 0.3, 0.2, 0.4],
                      [0.1, 0.3, 0.2, 0.4],
                      [0.0, 0.0, 0.0, 0.0]])
    captured = np.array([[False, False, True, False],
                         [False, False, False, False],
                         [False, True, False, False]])
    peak, after = contact.masked_peak(depth, captured)
    np.testing.assert_allclose(peak, [0.3, 0.4, 0.0])
    np.testing.assert_array_equal(after, [True, False, True])
    peak, after = contact.masked_peak(depth, captured, np.array([False, True, False]))
    np.testing.assert_allclose(peak, [0.3, 0.0, 0.0])
    np.testing.assert_array_equal(after, [True, True, True])


def test_the_planner_follows_the_capture_zone_it_is_given():
    # Head-on, 1 m apart: in the scenario's zone P's centre is captured at once; in a zone
    # too narrow to hold it nothing is captured, and the bodies' overlap costs.
    p, e = np.array([6.0, 2.5, math.pi]), np.array([5.0, 2.5, 0.0])
    planner = legal.LegalPlanner(1, contact_weight=5.0)
    scenario_values = planner.sequence_values(p, e, pursuer_speed_mps=1.5)
    assert planner.capture_zone == capture_zone.default()
    planner.set_capture_zone(capture_zone.CaptureZone(width_m=0.0))
    narrow = planner.sequence_values(p, e, pursuer_speed_mps=1.5)
    assert np.all(narrow <= scenario_values + 1e-12) and np.any(narrow < scenario_values - 0.1)
    pursuer = pursuers.make("equal_preference", legal=True, **FAST)
    env = intercept.dribble(evader=RuleBasedEvader(), capture_zone_depth_m=0.8)
    pursuer.use_referee(env.task.referee)
    assert pursuer.planner.capture_zone.depth_m == 0.8


# Actions, wheels, P's own motion -------------------------------------------------------------

def test_the_action_set_is_three_speeds_times_the_papers_turn_rates():
    speeds, omegas = legal.action_table()
    assert speeds.size == omegas.size == 33
    np.testing.assert_allclose(speeds[:11], 0.0)
    np.testing.assert_allclose(speeds[11:22], 0.75)
    np.testing.assert_allclose(speeds[22:], 1.5)
    np.testing.assert_allclose(omegas[:11], np.linspace(-2.0, 2.0, 11))
    np.testing.assert_allclose(omegas[22 + 7], 0.8)


@pytest.mark.parametrize("speed, omega, left, right", [
    (0.75, 0.8, (0.75 - 0.8 * 0.19) / 0.07, (0.75 + 0.8 * 0.19) / 0.07),   # 8.5429, 12.8857
    (0.0, 2.0, -0.38 / 0.07, 0.38 / 0.07),                                  # a turn in place
    (1.5, -2.0, 1.88 / 0.07, 1.12 / 0.07),                                  # 26.857, 16.0
    (0.0, 0.0, 0.0, 0.0),
])
def test_wheel_commands_by_hand(speed, omega, left, right):
    geometry = robot.default_geometry("pursuer")
    assert geometry.track_m == pytest.approx(0.38) and geometry.wheel_radius_m == 0.07
    pursuer = pursuers.make("equal_preference", legal=True, **FAST)
    np.testing.assert_allclose(pursuer.wheels(omega, speed), (left, right), rtol=1e-12)


def test_the_legal_pursuer_commands_the_speed_it_chose():
    pursuer = pursuers.make("self_adaptive", legal=True, **FAST)
    wheels = pursuer(dm_env.restart(observation(p=(6.0, 2.6, math.pi), speed=1.2)))
    decision = pursuer.last_decision
    speeds, omegas = legal.action_table()
    geometry = robot.default_geometry("pursuer")
    np.testing.assert_allclose(wheels, geometry.wheel_speeds(speeds[decision.action],
                                                             omegas[decision.action]))
    assert decision.omega_rad_s == omegas[decision.action]


def test_the_predicted_stop_from_full_speed_brakes_at_the_acceleration_limit():
    planner = legal.LegalPlanner(1)
    samples = planner.step_samples(1.5)
    stop = samples[5]                           # speed 0, omega 0: straight ahead
    # 1.5 m/s to rest at 4 m/s^2: 0.375 s and 1.5^2 / 8 = 0.28125 m, then standing.
    np.testing.assert_allclose(stop[-1], (0.28125, 0.0, 0.0), atol=1e-12)
    np.testing.assert_allclose(stop[0, 0], 1.5 * 0.1 - 2.0 * 0.01, atol=1e-12)   # 0.13 m
    cruise = samples[22 + 5]
    np.testing.assert_allclose(cruise[:, 0], 1.5 * 0.1 * np.arange(1, 11), atol=1e-12)
    # From rest to 0.75 m/s: 0.1875 s of ramp (0.0703 m), then 0.8125 s at 0.75.
    np.testing.assert_allclose(planner.step_samples(0.0)[11 + 5][-1, 0],
                               0.5 * 4.0 * 0.1875 ** 2 + 0.75 * 0.8125, atol=1e-12)


def test_the_acceleration_limit_is_what_the_simulator_does():
    env = intercept.dribble(evader=RuleBasedEvader(), start_angle=math.pi / 2)
    geometry = robot.default_geometry("pursuer")
    env.reset()
    speeds = []
    for cycle in range(12):
        v = 1.5 if cycle < 6 else 0.0
        timestep = env.step(np.array(geometry.wheel_speeds(v, 0.0)))
        speeds.append(float(timestep.observation["pursuer_velocity"][0]))
    a = legal.ACCELERATION_MPS2
    # Speeding up and braking: a * 0.1 s per cycle while the ramp lasts, within 5 %.
    assert speeds[0] == pytest.approx(a * 0.1, rel=0.05)
    assert speeds[1] == pytest.approx(a * 0.2, rel=0.05)
    assert speeds[5] == pytest.approx(1.5, abs=0.01)
    assert speeds[6] == pytest.approx(1.5 - a * 0.1, rel=0.05)
    assert speeds[9] == pytest.approx(0.0, abs=0.01)


# The k = 1 values against a plain loop -------------------------------------------------------

def _loop_values(p_pose, e_pose, v0, probabilities, weight):
    geometry = robot.default_geometry("evader")
    front, offset = geometry.front_face_m, geometry.dribbler_offset_m
    speeds, omegas = legal.action_table()
    values, peaks = [], []
    for a in range(33):
        p_path = _p_path(p_pose, v0, speeds[a], omegas[a])
        value = 0.0
        for j, omega_e in enumerate(scenario.EVADER_VIRTUAL_ACTIONS_RAD_S):
            e_path = _e_path(e_pose, 1.5, float(omega_e))
            peak = 0.0
            for (px, py, pt), (ex, ey, et) in zip(p_path, e_path):
                along = (px - ex) * math.cos(et) + (py - ey) * math.sin(et) - front
                across = -(px - ex) * math.sin(et) + (py - ey) * math.cos(et)
                if 0.0 <= along <= 0.5 and abs(across) <= 0.3:
                    break                       # a capture: nothing after it counts
                peak = max(peak, float(contact.overlap_depth(ex - px, ey - py, pt, et,
                                                             SQUARE, SQUARE)))
            (px, py, _), (ex, ey, et) = p_path[-1], e_path[-1]
            d1 = features.d1_intercept(px, py, ex, ey, et, front)
            d2 = features.d2_shooting_line(px, py, ex + offset * math.cos(et),
                                           ey + offset * math.sin(et))
            value += probabilities[j] * (features.single_payoff(d1, d2) - weight * peak)
            peaks.append(peak)
        values.append(value)
    return np.array(values), np.array(peaks)


@pytest.mark.parametrize("p_pose, e_pose, v0", [
    ((5.4, 3.1, -math.pi / 2), (5.0, 2.5, 0.0), 1.5),  # P drives into E's flank
    ((5.6, 3.0, -2.0), (5.0, 2.5, 0.6), 0.4),          # to E's side
    ((7.4, 3.1, 3.5), (5.6, 2.3, 0.35), 0.0),          # the benchmark's state, P at rest
    ((9.0, 4.5, 3.5), (5.0, 2.3, 0.35), 1.5),          # too far apart to touch in a step
])
def test_k1_values_equal_a_plain_loop_over_both_players_actions(p_pose, e_pose, v0):
    rng = np.random.default_rng(3)
    probabilities = rng.dirichlet(np.ones(11))
    table = np.tile(probabilities, (108, 1))
    weight = 2.5
    planner = legal.LegalPlanner(1, contact_weight=weight, prediction="hold")
    values = planner.sequence_values(np.array(p_pose), np.array(e_pose), table,
                                     pursuer_speed_mps=v0)
    expected, peaks = _loop_values(p_pose, e_pose, v0, probabilities, weight)
    np.testing.assert_allclose(values, expected, rtol=0, atol=1e-12)
    if p_pose[0] == 5.4:
        assert peaks.max() > 0.1                # the contact feature is at work here
    plan = planner.plan(np.array(p_pose), np.array(e_pose), table, pursuer_speed_mps=v0)
    assert plan.action == int(np.argmax(expected))
    assert plan.speed_mps == legal.action_table()[0][plan.action]


def test_without_contact_weight_the_legal_values_are_the_papers_payoff_at_full_speed():
    planner = legal.LegalPlanner(1, contact_weight=0.0, acceleration_mps2=math.inf,
                                 prediction="hold")
    paper = decision.Planner(1, dtype=np.float64)
    p, e = np.array([6.0, 2.7, math.pi]), np.array([5.0, 2.5, 0.1])
    np.testing.assert_allclose(planner.sequence_values(p, e)[22:],
                               paper.sequence_values(p, e), atol=1e-12)


# The beam against the exhaustive search ------------------------------------------------------

@pytest.mark.parametrize("aggregate", ["expected", "minimax"])
def test_the_beams_bounds_choose_as_working_out_every_child(aggregate):
    wide = legal.LegalPlanner(2, search="beam", beam_width=33, prediction="hold")
    exhaustive = legal.LegalPlanner(2, prediction="hold")
    for p, e, q in timing.sample_states(6, seed=4) + [
            (np.array([6.0, 2.7, math.pi]), np.array([5.0, 2.5, 0.1]), np.full((108, 11), 1 / 11))]:
        q = None if aggregate == "minimax" else q
        a = wide.plan(p, e, q, aggregate=aggregate, pursuer_speed_mps=0.7)
        b = exhaustive.plan(p, e, q, aggregate=aggregate, pursuer_speed_mps=0.7)
        assert a.sequence == b.sequence
        assert a.value == pytest.approx(b.value, abs=1e-12)


def test_every_predictive_pursuer_plays_its_legal_form():
    obs = dm_env.restart(observation(p=(6.2, 2.6, math.pi), speed=1.0))
    env = intercept.dribble(evader=RuleBasedEvader(), start_angle=0.4, random=0)
    env.reset()
    for name in pursuers.PREDICTIVE:
        kwargs = {"env": env} if name == "oracle" else {}
        for horizon in (1, 2):
            pursuer = pursuers.make(name, horizon=horizon, legal=True, **FAST, **kwargs)
            assert isinstance(pursuer.planner, legal.LegalPlanner)
            wheels = pursuer(obs)
            assert np.all(np.isfinite(wheels)) and 0 <= pursuer.last_decision.action < 33


def test_the_papers_form_stays_the_default():
    for name in pursuers.PREDICTIVE:
        kwargs = {"env": intercept.dribble(evader=RuleBasedEvader())} if name == "oracle" else {}
        pursuer = pursuers.make(name, **FAST, **kwargs)
        assert pursuer.legal is False and isinstance(pursuer.planner, decision.Planner)


# Bad input -----------------------------------------------------------------------------------

@pytest.mark.parametrize("value", ["yes", 1, 0, None, 1.0])
def test_legal_that_is_not_a_bool_is_refused_naming_it(value):
    with pytest.raises(ValueError, match=r"legal must be True .* or False"):
        pursuers.make("self_adaptive", legal=value, **FAST)


@pytest.mark.parametrize("value", [-0.1, float("nan"), float("inf"), "1", True, None])
def test_a_bad_contact_weight_is_refused_naming_it(value):
    with pytest.raises(ValueError, match=r"contact_weight must be a finite number >= 0"):
        pursuers.make("equal_preference", legal=True, contact_weight=value, **FAST)
    with pytest.raises(ValueError, match="contact_weight"):
        legal.LegalPlanner(1, contact_weight=value)


def test_a_capture_masks_the_contact_after_it():
    # Head-on, 1 m apart: P's centre is in E's capture zone from the first sample on, so the
    # bodies' overlap that follows is no foul to fear.
    planner = legal.LegalPlanner(1, contact_weight=5.0, prediction="hold")
    free = legal.LegalPlanner(1, contact_weight=0.0, prediction="hold")
    p, e = np.array([6.0, 2.5, math.pi]), np.array([5.0, 2.5, 0.0])
    np.testing.assert_allclose(planner.sequence_values(p, e, pursuer_speed_mps=1.5),
                               free.sequence_values(p, e, pursuer_speed_mps=1.5), atol=1e-12)
    _, peaks = _loop_values(tuple(p), tuple(e), 1.5, np.full(11, 1 / 11), 5.0)
    assert peaks.max() == 0.0


def test_the_legal_decision_benchmark_runs():
    # A smoke test of `pursuit-mj bench`'s legal_decision_ms: no time is asserted here.
    from pursuit_mj.experiments import bench
    figures = bench.legal_decision_ms(quick=True)
    assert set(figures) == {"1", "2", "hold_1", "hold_2"}
    assert all(ms > 0 for ms in figures.values())
    assert ("legal_decision_ms.2", 5.0, "<=") in bench.TARGETS


def _mean_peak(p_pose, v0, action, e_pose):
    speeds, omegas = legal.action_table()
    p_path = _p_path(p_pose, v0, speeds[action], omegas[action])
    peaks = []
    for omega_e in scenario.EVADER_VIRTUAL_ACTIONS_RAD_S:
        e_path = _e_path(e_pose, 1.5, float(omega_e))
        peaks.append(max(float(contact.overlap_depth(ex - px, ey - py, pt, et, SQUARE, SQUARE))
                         for (px, py, pt), (ex, ey, et) in zip(p_path, e_path)))
    return float(np.mean(peaks))


def test_after_a_shot_the_plan_keeps_clear_of_es_body():
    # The ball rolls away up the pitch past P; E's body is just to P's side, driving on.
    planner = legal.LegalPlanner(1, contact_weight=5.0)
    p, e = np.array([5.0, 2.9, 0.0]), np.array([5.0, 2.3, 0.5])
    ball = np.array([5.8, 2.7, 4.0, 0.3])
    blind = planner.plan_ball(p, ball, pursuer_speed_mps=1.0)
    seeing = planner.plan_ball(p, ball, pursuer_speed_mps=1.0, evader_pose=e)
    assert _mean_peak(tuple(p), 1.0, blind.action, tuple(e)) > 0.05
    assert _mean_peak(tuple(p), 1.0, seeing.action, tuple(e)) < _mean_peak(
        tuple(p), 1.0, blind.action, tuple(e))
    assert seeing.value < blind.value
