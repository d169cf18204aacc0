"""The team intercept's planner (`pursuers.team`): its k = 1 values against a plain loop over
the joint actions and E's actions, the team payoff on hand-worked geometry, the decentralized
contrast, and bad input."""

import math

import numpy as np
import pytest
from paths_by_hand import e_path, p_path
from test_brake_prediction import loop_outcome

from pursuit_mj.game import features, scenario, situations
from pursuit_mj.pursuers import contact, legal, team
from pursuit_mj.world import robot

SQUARE = contact.Footprint(0.25, 0.25)
# Tolerance of the vectorized values against the loop: both are float64, the same formulas in
# another order and in other frames (each pursuer's own against the world's).
TOLERANCE = 1e-9
WEIGHT = team.DEFAULT_TEAMMATE_WEIGHT


def _loop_peak(p_pose, e_pose, v0, v, omega, omega_e, front):
    """The held form's contact feature of one pair: the largest overlap before a capture."""
    peak = 0.0
    for (px, py, pt), (ex, ey, et) in zip(p_path(p_pose, v0, v, omega),
                                          e_path(e_pose, 1.5, omega_e)):
        along = (px - ex) * math.cos(et) + (py - ey) * math.sin(et) - front
        across = -(px - ex) * math.sin(et) + (py - ey) * math.cos(et)
        if 0.0 <= along <= 0.5 and abs(across) <= 0.3:
            break
        peak = max(peak, float(contact.overlap_depth(ex - px, ey - py, pt, et, SQUARE, SQUARE)))
    return peak


def loop_values(poses, e_pose, speeds_now, table, prediction="brake", contact_weight=4.0,
                teammate_weight=WEIGHT):
    """(33, 33) expected payoffs of the joint actions, one pair of paths at a time; and the
    kinds of outcome and the largest teammates' overlap seen."""
    geometry = robot.default_geometry("evader")
    front, offset = geometry.front_face_m, geometry.dribbler_offset_m
    speeds, omegas = legal.action_table()
    omegas_e = [float(w) for w in scenario.EVADER_VIRTUAL_ACTIONS_RAD_S]
    gaps = [math.hypot(p[0] - e_pose[0], p[1] - e_pose[1]) for p in poses]
    nearest = 0 if gaps[0] <= gaps[1] else 1
    row = table[situations.situation_of(situations.PaperPartition(), poses[nearest], e_pose)]
    # Each pursuer's pairs with E: (d1, d2, kind, contact term) per (action, E action).
    pairs, kinds = [], set()
    for pose, v0 in zip(poses, speeds_now):
        mine = {}
        for a in range(33):
            for j, omega_e in enumerate(omegas_e):
                ex, ey, et = e_path(e_pose, 1.5, omega_e)[-1]
                if prediction == "brake":
                    kind, (px, py, _) = loop_outcome(pose, e_pose, v0, speeds[a], omegas[a],
                                                     omega_e)
                    term = 0.0
                else:
                    kind, (px, py, _) = "clear", p_path(pose, v0, speeds[a], omegas[a])[-1]
                    term = contact_weight * _loop_peak(pose, e_pose, v0, speeds[a], omegas[a],
                                                       omega_e, front)
                kinds.add(kind)
                d1 = features.d1_intercept(px, py, ex, ey, et, front)
                d2 = features.d2_shooting_line(px, py, ex + offset * math.cos(et),
                                               ey + offset * math.sin(et))
                mine[a, j] = (d1, d2, kind, term)
        pairs.append(mine)
    paths = [[p_path(pose, v0, speeds[a], omegas[a]) for a in range(33)]
             for pose, v0 in zip(poses, speeds_now)]
    values = np.zeros((33, 33))
    largest = 0.0
    for a0 in range(33):
        for a1 in range(33):
            overlap = max(float(contact.overlap_depth(q[0] - p[0], q[1] - p[1], p[2], q[2],
                                                      SQUARE, SQUARE))
                          for p, q in zip(paths[0][a0], paths[1][a1]))
            largest = max(largest, overlap)
            for j in range(11):
                (d1_0, d2_0, kind_0, term_0) = pairs[0][a0, j]
                (d1_1, d2_1, kind_1, term_1) = pairs[1][a1, j]
                if "pursuer_fault" in (kind_0, kind_1):
                    single = 0.0
                elif "capture" in (kind_0, kind_1):
                    single = 1.0
                else:
                    single = features.single_payoff(min(d1_0, d1_1), min(d2_0, d2_1))
                single -= term_0 + term_1 + teammate_weight * overlap
                values[a0, a1] += row[j] * single
    return values, kinds, largest


STATES = [
    # P0 drives into E's flank, P1 head-on a metre beside it: contacts and teammates' overlaps.
    (((5.4, 3.1, -math.pi / 2), (6.3, 2.5, math.pi)), (5.0, 2.5, 0.0), (1.5, 1.5)),
    # The benchmark's state, P0 at rest and nearer E, P1 behind it.
    (((7.4, 3.1, 3.5), (8.2, 2.2, 3.0)), (5.6, 2.3, 0.35), (0.0, 1.0)),
    # Across E's path and to E's side, the nearer one P1.
    (((5.9, 2.0, 2.6), (5.6, 3.0, -2.0)), (5.0, 2.5, 0.6), (1.0, 0.4)),
    # Too far apart to touch E or each other in a step.
    (((9.0, 4.5, 3.5), (9.0, 0.5, 2.8)), (5.0, 2.3, 0.35), (1.5, 1.5)),
]


@pytest.fixture(scope="module")
def table():
    """A preference table whose rows differ, so that the situation matters."""
    return np.random.default_rng(11).dirichlet(np.ones(11), size=108)


@pytest.mark.parametrize("poses, e_pose, speeds_now", STATES)
def test_k1_joint_values_equal_a_plain_loop_over_joint_and_evader_actions(poses, e_pose,
                                                                            speeds_now, table):
    planner = team.TeamPlanner()
    values = planner.joint_values(np.array(poses), np.array(e_pose), table,
                                  pursuer_speeds_mps=speeds_now)
    expected, _, _ = loop_values(poses, e_pose, speeds_now, table)
    np.testing.assert_allclose(values, expected, rtol=0, atol=TOLERANCE)
    plan = planner.plan(np.array(poses), np.array(e_pose), table, pursuer_speeds_mps=speeds_now)
    best = np.flatnonzero(expected.ravel() >= expected.max() - 1e-6)[0]
    assert plan.actions == divmod(int(best), 33)
    assert plan.value == pytest.approx(expected.max(), abs=TOLERANCE)
    speeds, omegas = legal.action_table()
    assert plan.speeds_mps == (speeds[plan.actions[0]], speeds[plan.actions[1]])
    assert plan.omegas_rad_s == (omegas[plan.actions[0]], omegas[plan.actions[1]])


@pytest.mark.parametrize("poses, e_pose, speeds_now", STATES[:3:2])
def test_k1_held_form_equals_the_plain_loop_with_each_pursuers_contact_term(poses, e_pose,
                                                                            speeds_now, table):
    planner = team.TeamPlanner(prediction="hold", contact_weight=2.5, teammate_weight=1.5)
    values = planner.joint_values(np.array(poses), np.array(e_pose), table,
                                  pursuer_speeds_mps=speeds_now)
    expected, _, _ = loop_values(poses, e_pose, speeds_now, table, prediction="hold",
                                 contact_weight=2.5, teammate_weight=1.5)
    np.testing.assert_allclose(values, expected, rtol=0, atol=TOLERANCE)


def test_the_loop_states_see_faults_captures_and_teammates_overlapping(table):
    kinds, largest = set(), 0.0
    for poses, e_pose, speeds_now in STATES:
        _, seen, overlap = loop_values(poses, e_pose, speeds_now, table)
        kinds |= seen
        largest = max(largest, overlap)
    assert {"clear", "capture", "pursuer_fault"} <= kinds
    assert largest > 0.1
    overlap = team.TeamPlanner().teammate_overlap(np.array(STATES[0][0]), STATES[0][2])
    assert overlap.max() == pytest.approx(largest, abs=1e-12)
    assert not team.TeamPlanner().teammate_overlap(np.array(STATES[3][0])).any()


def test_equal_preference_weighs_every_evader_action_alike():
    poses, e_pose, speeds_now = STATES[1]
    planner = team.TeamPlanner()
    values = planner.joint_values(np.array(poses), np.array(e_pose), None,
                                  pursuer_speeds_mps=speeds_now)
    single = planner.single_payoffs(np.array(poses), np.array(e_pose), speeds_now)
    assert single.shape == (33, 33, 11)
    np.testing.assert_allclose(values, single.mean(axis=2), rtol=0, atol=1e-15)
    flat = np.full((108, 11), 1 / 11)
    expected, _, _ = loop_values(poses, e_pose, speeds_now, flat)
    np.testing.assert_allclose(values, expected, rtol=0, atol=TOLERANCE)


def test_the_situation_is_the_nearest_pursuers():
    poses = np.array([[8.0, 1.0, 3.0], [6.0, 3.0, -2.0]])
    evader = np.array([5.0, 2.5, 0.3])
    assert team.nearest_pursuer(poses, evader) == 1
    assert team.situation_of(situations.PaperPartition(), poses, evader) == (
        situations.situation_of(situations.PaperPartition(), poses[1], evader))
    assert team.nearest_pursuer(poses[::-1], evader) == 0


# The team payoff on hand-worked geometry ------------------------------------------------------

def test_one_on_the_intercept_point_and_one_on_the_shooting_line_beats_both_on_either():
    # E at (5, 2.5) heading +y: its capture zone's centre I = (5, 2.5 + 0.25 + 0.25) and its
    # ball B = (5, 2.5 + 0.3645); the shooting line runs from B to the goal's centre (10, 2.5).
    geometry = robot.default_geometry("evader")
    assert (geometry.front_face_m, geometry.dribbler_offset_m) == (0.25, 0.3645)
    intercept = (5.0, 3.0)
    line = (7.5, 2.5 + 0.3645 / 2)          # the shooting line's midpoint
    j = team.TeamPlanner().team_payoff([intercept, line], [intercept, line],
                                       (5.0, 2.5, math.pi / 2))
    # Split: d1 = 0 (P0 at I) and d2 = 0 (P1 on the line): J = 1.
    assert j[0, 1] == pytest.approx(1.0, abs=1e-12)
    assert j[1, 0] == pytest.approx(1.0, abs=1e-12)
    # Both at I: d1 = 0; I lies behind the line's start B (I - B = (0, 0.1355) points away
    # from the goal), so d2 = |I - B| = 0.1355.
    assert j[0, 0] == pytest.approx(0.5 + 0.5 * math.exp(-0.1355 / 10), abs=1e-12)
    # Both on the line: d2 = 0, d1 = |L - I| = hypot(2.5, 0.5 - 0.18225).
    assert j[1, 1] == pytest.approx(0.5 + 0.5 * math.exp(-math.hypot(2.5, 0.31775) / 10),
                                    abs=1e-12)
    assert j[0, 1] > j[0, 0] and j[0, 1] > j[1, 1]


# The decentralized contrast -------------------------------------------------------------------

@pytest.mark.parametrize("poses, e_pose, speeds_now", STATES[:3])
def test_best_responses_are_the_best_rows_of_the_joint_values(poses, e_pose, speeds_now, table):
    planner = team.TeamPlanner()
    values = planner.joint_values(np.array(poses), np.array(e_pose), table,
                                  pursuer_speeds_mps=speeds_now)
    predicted = (14, 27)                        # P0's, as P1 predicts it; P1's, as P0 does
    plan = planner.best_responses(np.array(poses), np.array(e_pose), predicted, table,
                                  pursuer_speeds_mps=speeds_now)
    assert values[plan.actions[0], 27] == pytest.approx(values[:, 27].max(), abs=1e-12)
    assert values[14, plan.actions[1]] == pytest.approx(values[14].max(), abs=1e-12)
    assert plan.value == pytest.approx(values[:, 27].max() + values[14].max(), abs=1e-12)
    joint = planner.plan(np.array(poses), np.array(e_pose), table, pursuer_speeds_mps=speeds_now)
    assert joint.value >= values[plan.actions] - 1e-12


def test_the_decentralized_team_predicts_its_teammate_by_its_last_action():
    decentralized = team.DecentralizedPlanner()
    # Nobody has decided yet: straight on (turn rate 0, index 5) at the nearest legal speed.
    assert decentralized.predicted_actions((1.2, 0.1)) == (2 * 11 + 5, 0 * 11 + 5)
    poses, e_pose, speeds_now = STATES[1]
    first = decentralized.plan(np.array(poses), np.array(e_pose), None, speeds_now)
    assert decentralized.predicted_actions(speeds_now) == first.actions
    expected = decentralized.team.best_responses(np.array(poses), np.array(e_pose),
                                                 first.actions, None, speeds_now)
    assert decentralized.plan(np.array(poses), np.array(e_pose), None, speeds_now) == expected
    decentralized.reset()
    assert decentralized.last_actions is None


# Bad input -------------------------------------------------------------------------------------

@pytest.mark.parametrize("weight", [-1.0, math.nan, "4", True])
def test_a_bad_teammate_weight_is_refused_naming_it(weight):
    with pytest.raises(ValueError, match="TeamPlanner: teammate_weight must be a finite number"):
        team.TeamPlanner(teammate_weight=weight)


@pytest.mark.parametrize("call, name", [
    (lambda p: p.plan(np.zeros((3, 3)), (5.0, 2.5, 0.0)), "pursuer_poses"),
    (lambda p: p.plan([[7.0, 2.0, 0.0], [8.0, 2.0, math.nan]], (5.0, 2.5, 0.0)),
     "pursuer_poses"),
    (lambda p: p.plan(np.zeros((2, 3)), (5.0, math.inf, 0.0)), "evader_pose"),
    (lambda p: p.plan(np.zeros((2, 3)), (5.0, 2.5, 0.0), pursuer_speeds_mps=(1.5,)),
     "pursuer_speeds_mps"),
    (lambda p: p.plan(np.zeros((2, 3)), (5.0, 2.5, 0.0), np.ones((3, 11))), "probabilities"),
    (lambda p: p.best_responses(np.zeros((2, 3)), (5.0, 2.5, 0.0), (33, 0)),
     "teammate_actions"),
    (lambda p: p.best_responses(np.zeros((2, 3)), (5.0, 2.5, 0.0), (1.0, 2.0)),
     "teammate_actions"),
    (lambda p: p.team_payoff([[5.0]], [[5.0, 2.0]], (5.0, 2.5, 0.0)), "first_xy"),
])
def test_bad_input_is_refused_naming_the_argument(call, name):
    with pytest.raises(ValueError, match=name):
        call(team.TeamPlanner())


def test_bad_settings_are_refused_naming_them():
    with pytest.raises(ValueError, match="horizon must be 1"):
        team.TeamPlanner(horizon=2)
    with pytest.raises(ValueError, match="legal_prediction must be one of"):
        team.TeamPlanner(prediction="swerve")
    with pytest.raises(ValueError, match="team must be a TeamPlanner"):
        team.DecentralizedPlanner(team="joint")


# The team policies on hand-made timesteps ------------------------------------------------------

E_OMEGA_RAD_S = 0.4         # E's turn rate: virtual action 7 (j = 2, 0.2 rad/s apart)
P_POSES = ((7.4, 3.1, 3.5), (8.6, 1.9, 3.0))


def _timesteps(cycles, has_ball=True, speeds=(1.2, 0.6)):
    """dm_env TimeSteps of E on an arc at 1.5 m/s and E_OMEGA_RAD_S, the pursuers standing
    still at P_POSES (moving at `speeds` by their velocity entries), each 0.1 s."""
    import dm_env

    from pursuit_mj.pursuers import prediction

    offset = robot.default_geometry("evader").dribbler_offset_m
    out = []
    for i in range(cycles):
        ex, ey, et = prediction.unicycle(5.0, 2.5, 0.2, 1.5, E_OMEGA_RAD_S, 0.1 * i)
        observation = {"evader_pose": np.array([ex, ey, et]),
                       "ball_position": np.array([ex + offset * math.cos(et),
                                                  ey + offset * math.sin(et)]),
                       "evader_has_ball": np.array([1.0 if has_ball else 0.0]),
                       "time": np.array([0.1 * i])}
        for key in ("evader_pose", "ball_position"):
            observation[f"{key}_fresh"], observation[f"{key}_delay"] = np.ones(1), np.zeros(1)
        for k, (pose, speed) in enumerate(zip(P_POSES, speeds)):
            observation[f"pursuer_{k}_pose"] = np.array(pose)
            observation[f"pursuer_{k}_velocity"] = np.array([speed, 0.0])
        out.append(dm_env.restart(observation) if i == 0 else
                   dm_env.transition(0.0, observation))
    return out


def _exact_team(name):
    from exact_views import exact_ball_filter, exact_filter

    from pursuit_mj import pursuers
    return pursuers.make_team(name, legal=True, evader_filter=exact_filter,
                              ball_filter=exact_ball_filter)


def test_the_self_adaptive_team_learns_es_action_and_drives_the_joint_plan():
    policy = _exact_team("self_adaptive")
    policy.reset()
    before = policy.preferences.counts.copy()
    timesteps = _timesteps(3)
    situations_seen = []
    for timestep in timesteps:
        wheels = policy(timestep)
        situations_seen.append(policy.last_decision.situation)
    assert wheels.shape == (2, 2)
    learned = policy.preferences.counts - before
    # The 2nd and 3rd cycles each show E's turn over the cycle before, counted in its situation.
    assert learned.sum() == pytest.approx(2 * policy.preferences.c)
    assert learned[:, 7].sum() == pytest.approx(2 * policy.preferences.c)
    assert learned[situations_seen[0], 7] > 0
    observation = timesteps[-1].observation
    evader = policy.observer.evader_estimate.mean             # the view the plan used
    plan = policy.planner.plan(np.array(P_POSES), evader[:3], policy.preferences, (1.2, 0.6),
                               float(evader[3]))
    assert policy.last_decision.actions == plan.actions
    expected = np.stack([policy.wheels(w, v) for w, v in zip(plan.omegas_rad_s,
                                                            plan.speeds_mps)])
    np.testing.assert_allclose(wheels, expected, rtol=0, atol=1e-12)
    assert policy.last_decision.situation == team.situation_of(
        policy.partition, np.array(P_POSES), observation["evader_pose"])


def test_the_equal_preference_team_learns_nothing_and_plans_with_equal_weights():
    policy = _exact_team("equal_preference")
    before = policy.preferences.counts.copy()
    for timestep in _timesteps(3):
        policy(timestep)
    np.testing.assert_array_equal(policy.preferences.counts, before)
    evader = policy.observer.evader_estimate.mean
    plan = policy.planner.plan(np.array(P_POSES), evader[:3], None, (1.2, 0.6), float(evader[3]))
    assert policy.last_decision.actions == plan.actions


def test_the_decentralized_team_best_responds_to_its_teammates_last_action():
    policy = _exact_team("decentralized")
    decided = []
    for timestep in _timesteps(3):
        policy(timestep)
        decided.append(policy.last_decision.actions)
    assert policy.responses.last_actions == decided[-1]
    policy.reset()
    policy(_timesteps(1)[0])
    # A new game: the teammates are predicted straight on at their speeds' nearest levels.
    evader = policy.observer.evader_estimate.mean
    expected = policy.planner.best_responses(np.array(P_POSES), evader[:3], (27, 16),
                                             policy.preferences, (1.2, 0.6), float(evader[3]))
    assert policy.last_decision.actions == expected.actions


def test_after_a_shot_each_pursuer_plays_the_legal_forms_ball_plan():
    policy = _exact_team("self_adaptive")
    wheels = policy(_timesteps(1, has_ball=False)[0])
    assert wheels.shape == (2, 2)
    assert policy.last_decision.situation == -1 and math.isnan(policy.last_decision.value)
    view_ball, evader = policy.observer._ball_mean, policy.observer._evader_mean
    for k, pose in enumerate(P_POSES):
        plan = policy.planner.solo.plan_ball(np.array(pose), view_ball,
                                             pursuer_speed_mps=(1.2, 0.6)[k],
                                             evader_pose=evader[:3],
                                             evader_speed_mps=float(evader[3]))
        assert policy.last_decision.actions[k] == plan.action


def test_make_team_refuses_bad_names_settings_and_observations():
    from pursuit_mj import pursuers
    with pytest.raises(ValueError, match="unknown team 'solo'; valid names: self_adaptive"):
        pursuers.make_team("solo")
    with pytest.raises(ValueError, match="legal must be True"):
        pursuers.make_team("self_adaptive", legal=False)
    with pytest.raises(ValueError, match="horizon is not a team setting"):
        pursuers.make_team("self_adaptive", horizon=2)
    with pytest.raises(ValueError, match="teammate_weight must be a finite number >= 0"):
        pursuers.make_team("equal_preference", teammate_weight=-1.0)
    timestep = _timesteps(1)[0]
    del timestep.observation["pursuer_1_pose"]
    with pytest.raises(KeyError, match="pursuer_1_pose"):
        _exact_team("self_adaptive")(timestep)


def _classic_timestep(poses, has_ball=True):
    """The first of `_timesteps` with the pursuers placed at `poses` instead, each moving at
    1.2 m/s by its velocity entry."""
    timestep = _timesteps(1, has_ball=has_ball)[0]
    for k, pose in enumerate(poses):
        timestep.observation[f"pursuer_{k}_pose"] = np.array(pose, dtype=float)
        timestep.observation[f"pursuer_{k}_velocity"] = np.array([1.2, 0.0])
    return timestep


def test_the_classic_team_steers_p0_at_the_intercept_point_and_p1_at_the_shooting_line():
    from exact_views import exact_ball_filter, exact_filter

    from pursuit_mj import pursuers
    # E at (5, 2.5) heading 0.2 dribbles toward the goal; P0 faces +y with E on its left; P1
    # stands on the shooting line below the guard point (9, 2.5), facing it.
    poses = ((7.0, 2.6, 0.5 * math.pi), (9.0, 2.0, 0.5 * math.pi))
    wheels = _exact_team("classic")(_classic_timestep(poses))
    assert wheels.shape == (2, 2)
    assert wheels[0, 1] > wheels[0, 0] + 1.0            # P0 turns left, toward E's front
    assert wheels[1, 0] == pytest.approx(wheels[1, 1], abs=1e-9)   # P1: the guard dead ahead
    # P0's wheels are the solo pure pursuit's, in P0's place.
    solo = pursuers.make("pure_pursuit", evader_filter=exact_filter, ball_filter=exact_ball_filter)
    timestep = _classic_timestep(poses)
    observation = {**timestep.observation, "pursuer_pose": timestep.observation["pursuer_0_pose"],
                   "pursuer_velocity": timestep.observation["pursuer_0_velocity"]}
    np.testing.assert_allclose(wheels[0], solo(timestep._replace(observation=observation)))
    # Swapped places, each still steers at its own target: P1 now turns toward the guard.
    swapped = _exact_team("classic")(_classic_timestep(poses[::-1]))
    assert swapped[0, 1] > swapped[0, 0] + 1.0          # E lies to P0's left
    assert swapped[1, 0] > swapped[1, 1] + 1.0          # the guard point lies to P1's right


def test_the_classic_guard_point_lies_on_the_segment_from_the_ball_to_the_goal():
    from pursuit_mj.pursuers import classic, observer

    classic_team = _exact_team("classic")

    def guard(has_ball, evader_xy, ball_xy):
        view = observer.View(np.array([*evader_xy, 0.0, 1.5, 0.0]),
                             np.array([*ball_xy, 3.0, 0.0]), None, 0, has_ball)
        return classic_team.targets(view)[1]

    assert guard(False, (1.0, 1.0), (6.0, 2.5)) == ((9.0, 2.5), (0.0, 0.0))   # the ball's line
    assert guard(True, (7.0, 6.5), (0.0, 0.0))[0] == pytest.approx((9.4, 3.3))  # E's, 1 m out
    assert guard(False, (1.0, 1.0), (9.6, 2.5))[0] == pytest.approx((9.8, 2.5))  # half way
    assert classic_team.guard_m == classic.DEFAULT_GUARD_M


def test_make_team_builds_the_classic_team_and_refuses_a_bad_guard():
    from pursuit_mj import pursuers

    assert "classic" in pursuers.TEAM_NAMES
    assert pursuers.make_team("classic").name == "team_classic"
    with pytest.raises(ValueError, match="guard_m"):
        pursuers.make_team("classic", guard_m=-1.0)
