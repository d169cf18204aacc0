"""The single payoff J in all its forms held to one reference, the features' numpy form
(`Payoff.single`): the task's reward (plain floats, one state a cycle), `Payoff.outer` (one
small matrix product: the planner's k >= 2 and minimax) and `Payoff.pairwise_scaled` (whole-array
broadcasts: the planner's k = 1), and the planner's k = 1 path against its general search.
P anywhere on the field and beyond, E's ball on the goal's centre (a point segment), P on
the intercepting point, on the shooting line, at the posts, and headings through pi."""

import math

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st

from parity_strategies import angles, parity, xs, ys
from pursuit_mj import suite
from pursuit_mj.game import scenario
# Each function once, so that a rename is one line here.
from pursuit_mj.game.features import d1_intercept, d2_shooting_line, single_payoff
from pursuit_mj.game.pitch import wrap_angle
from pursuit_mj.pursuers.decision import Planner
from pursuit_mj.pursuers.payoff import Payoff, Targets, ball_targets, evader_targets
from pursuit_mj.pursuers.prediction import Tree, ball_path
from pursuit_mj.world.robot import default_geometry

FRONT_M, DRIBBLER_M = 0.25, 0.3645      # the evader model's front face and dribbler offset
FRONT, DRIBBLER = (lambda g: (g.front_face_m, g.dribbler_offset_m))(default_geometry("evader"))
GOAL = np.asarray(scenario.GOAL_CENTRE_XY_M)
PAYOFF = Payoff()

points = st.tuples(xs, ys)
poses = st.tuples(xs, ys, angles)
# E placed so that its ball sits on the goal's centre: the shooting line is a point.
ball_on_goal = st.builds(lambda t: (GOAL[0] - DRIBBLER_M * math.cos(t),
                                    GOAL[1] - DRIBBLER_M * math.sin(t), t), angles)
evader_poses = st.one_of(poses, ball_on_goal)


def reference(p, targets):
    """J from the features' numpy form, (A, N) for P's points (A, 2) and N targets."""
    p = np.asarray(p, dtype=float)
    return PAYOFF.single(p[:, 0:1], p[:, 1:2], Targets(targets.intercept_xy[None],
                                                       targets.ball_xy[None]))


def reward(p, e, has_ball):
    """J as the task's reward works it out: plain floats, one state (intercept.get_reward)."""
    px, py = float(p[0]), float(p[1])
    ex, ey, et = (float(v) for v in e)
    if has_ball:
        d1 = d1_intercept(px, py, ex, ey, et, FRONT_M)
        bx, by = ex + DRIBBLER_M * math.cos(et), ey + DRIBBLER_M * math.sin(et)
    else:
        d1 = d1_intercept(px, py, ex, ey, et, 0.0)
        bx, by = ex, ey
    return single_payoff(d1, d2_shooting_line(px, py, bx, by))


@settings(max_examples=25, deadline=None)       # each case loads a game
@given(st.sampled_from(("dribble", "shot", "random")), st.integers(0, 2**31 - 1),
       st.floats(-math.pi, math.pi))
def test_the_tasks_own_reward_equals_the_features_numpy_form(task, seed, start_angle):
    """`Intercept.get_reward` itself, on the true states of a few cycles of a game (E dribbling,
    a shot ball, the ball at rest), against the features' J of the same state."""
    env = suite.load("intercept", task, task_kwargs={"random": seed, "start_angle": start_angle})
    act = np.random.RandomState(seed).uniform(-20.0, 20.0, (8, 2))
    env.reset()
    for action in act:
        timestep = env.step(action)
        s = env.task.state
        if s.evader_has_ball:
            e = (s.evader.x, s.evader.y, s.evader.theta)
            targets = evader_targets(np.array([e]), FRONT, DRIBBLER)
            targets = Targets(targets.intercept_xy, np.array([[s.ball.x, s.ball.y]]))
        else:
            heading = math.atan2(s.ball.vy, s.ball.vx)
            targets = ball_targets(np.array([[s.ball.x, s.ball.y, heading]]))
        expected = float(reference([(s.pursuer.x, s.pursuer.y)], targets)[0, 0])
        assert math.isclose(timestep.reward, expected, rel_tol=1e-13, abs_tol=1e-15)
        if timestep.last():
            break


def targets_of(e, has_ball):
    states = np.asarray([e], dtype=float)
    return evader_targets(states, FRONT_M, DRIBBLER_M) if has_ball else ball_targets(states)


@parity
@given(points, evader_poses, st.booleans())
@example((5.5, 2.5), (5.0, 2.5, 0.0), True)             # P on the intercepting point
@example((7.5, 2.5), (5.0, 2.5, 0.0), True)             # P on the shooting line
@example((10.0, 1.5), (8.0, 2.5, math.pi), False)       # P on the low post, the ball going away
@example((0.0, 0.0), (10.0, 2.5, 0.0), False)           # the ball on the goal's centre
def test_the_tasks_reward_equals_the_features_numpy_form(p, e, has_ball):
    fast = reward(p, e, has_ball)
    assert type(fast) is float
    assert math.isclose(fast, float(reference([p], targets_of(e, has_ball))[0, 0]),
                        rel_tol=1e-13, abs_tol=1e-15)


@parity
@given(st.lists(points, min_size=1, max_size=12), st.lists(evader_poses, min_size=1,
                                                           max_size=12), st.booleans())
@example([(5.5, 2.5), (5.5, 2.5)], [(5.0, 2.5, 0.0), (GOAL[0] - DRIBBLER_M, 2.5, 0.0)], True)
def test_the_outer_and_pairwise_forms_equal_the_features(p, e, has_ball):
    p = np.asarray(p, dtype=float)
    targets = targets_of(e[0], has_ball)
    targets = Targets(*(np.concatenate([getattr(targets_of(x, has_ball), f) for x in e])
                        for f in Targets._fields))
    slow = reference(p, targets)
    origin, inv = p[0], 1.0 / PAYOFF.scale_m
    # The outer form works d1^2 out as |p|^2 - 2 p.i + |i|^2 about P's first point: its
    # round-off, eps |x|^2, is the error of d1^2, so up to its square root in d1 where P sits on
    # an intercepting point: a few 1e-9 in J in float64, a few 1e-4 in float32 (the planner's
    # default at k >= 2) at 8 m, the reach of k = 4.
    reach2 = max(np.max(np.sum(((a - origin) * inv) ** 2, axis=1))
                 for a in (p, targets.intercept_xy, targets.ball_xy))
    for dtype in (np.float64, np.float32):
        tol = 2.0 * math.sqrt(float(np.finfo(dtype).eps) * (1.0 + reach2))
        assert np.abs(PAYOFF.outer(p, targets, dtype) - slow).max() < tol, dtype
    pairwise = PAYOFF.pairwise_scaled((p - origin) * inv, (targets.intercept_xy - origin) * inv,
                                      (targets.ball_xy - origin) * inv, (GOAL - origin) * inv)
    assert pairwise.shape == slow.shape
    assert np.abs(pairwise - slow).max() < 1e-12


PLANNER = Planner(1, dtype=np.float64, evader_front_face_m=FRONT_M,
                  evader_dribbler_offset_m=DRIBBLER_M)
P_TREE = Tree(scenario.PURSUER_SPEED_MPS, [scenario.PURSUER_ACTIONS_RAD_S], 1.0)
E_TREE = Tree(scenario.EVADER_SPEED_MPS, [scenario.EVADER_VIRTUAL_ACTIONS_RAD_S], 1.0)


@parity
@given(poses, evader_poses, st.integers(0, 2**32 - 1))
@example((9.0, 4.5, math.pi), (5.0, 2.5, 0.0), 0)       # the paper's start
@example((5.0, 2.5, math.pi), (5.0, 2.5, -math.pi), 1)  # P on E, headings at +-pi
def test_the_planners_one_step_path_equals_the_expected_payoff_of_its_trees(p0, e0, seed):
    """k = 1 (`pairwise_scaled`, one row of the preference): V_i = sum_j p(j) J(P_1(i), E_1(j))
    from the predicted states' own payoff (the features)."""
    probabilities = np.random.default_rng(seed).dirichlet(np.full(11, 0.7), size=108)
    m0 = PLANNER.partition(*p0, *e0)
    p_states, e_states = P_TREE.at(p0)[0], E_TREE.at(e0)[0]
    expected = reference(p_states[:, :2], evader_targets(e_states, FRONT_M, DRIBBLER_M)) @ (
        probabilities[int(m0)])
    values = PLANNER.sequence_values(p0, e0, probabilities)
    assert np.abs(values - expected).max() < 1e-12


@parity
@given(poses, evader_poses, angles)
def test_the_one_step_expectation_equals_the_general_search_on_one_branch(p0, e0, omega):
    """With E's first yaw rate known there is one E branch: the k = 1 expectation
    (`pairwise_scaled`) and the minimax (the general search, `outer_parts`) are the same J."""
    omega = float(wrap_angle(omega))
    fast = PLANNER.sequence_values(p0, e0, evader_first_omega=omega)
    general = PLANNER.sequence_values(p0, e0, evader_first_omega=omega, aggregate="minimax")
    assert np.abs(fast - general).max() < 1e-12


@parity
@given(poses, st.tuples(xs, ys, st.floats(-6.0, 6.0), st.floats(-6.0, 6.0)))
@example((9.0, 4.5, math.pi), (8.0, 2.5, 0.0, 0.0))    # a ball at rest
def test_the_ball_plan_equals_the_features_on_the_balls_path(p0, ball):
    """After a shot (k = 1): one target, the ball's predicted state, J from the features."""
    path = ball_path(np.asarray(ball, dtype=float), np.array([1.0]))
    expected = reference(P_TREE.at(p0)[0][:, :2], ball_targets(path))[:, 0]
    plan = PLANNER.plan_ball(p0, ball)
    # Values within the planner's tie tolerance of the best are tied and the first wins, so the
    # plan's value is its own action's, which is within that tolerance of the best.
    assert math.isclose(plan.value, float(expected[plan.action]), rel_tol=1e-12, abs_tol=1e-12)
    assert expected[plan.action] >= expected.max() - 1e-6 * max(expected.max(), 1.0)

