"""The legal form's brake rule (`pursuers.braking`): its k = 1 values against a plain loop over
P's and E's actions, what a scripted stop in E's path is predicted to give against what the
referee then calls, the search at k = 2, and bad input."""

import math

import numpy as np
import pytest
from exact_views import exact_ball_filter, exact_filter
from paths_by_hand import e_path, p_path, speed, travelled

from pursuit_mj import RuleBasedEvader, pursuers, run_game
from pursuit_mj.game import features, intercept, scenario
from pursuit_mj.game.game_state import EvaderCommand
from pursuit_mj.pursuers import braking, contact, legal
from pursuit_mj.world import robot

FAST = dict(evader_filter=exact_filter, ball_filter=exact_ball_filter)
SQUARE = contact.Footprint(0.25, 0.25)
# Tolerance of the vectorized values against the loop: both are float64, the same formulas in
# another order.
TOLERANCE = 1e-12


def _in_zone(p, e, front):
    along = (p[0] - e[0]) * math.cos(e[2]) + (p[1] - e[1]) * math.sin(e[2]) - front
    across = -(p[0] - e[0]) * math.sin(e[2]) + (p[1] - e[1]) * math.cos(e[2])
    return 0.0 <= along <= 0.5 and abs(across) <= 0.3


def _depth(p, e):
    return float(contact.overlap_depth(e[0] - p[0], e[1] - p[1], p[2], e[2], SQUARE, SQUARE))


def _closing(velocity, frm, to):
    dx, dy = to[0] - frm[0], to[1] - frm[1]
    return (velocity[0] * dx + velocity[1] * dy) / math.hypot(dx, dy)


def loop_outcome(p_pose, e_pose, v0, v, omega, omega_e, margin=0.1, h=0.1, n=10, e_speed=1.5):
    """(kind, P's end pose) of one pair by the brake rule, one sample at a time."""
    front = robot.default_geometry("evader").front_face_m
    ps, es = p_path(p_pose, v0, v, omega), e_path(e_pose, e_speed, omega_e)
    for i, (p, e) in enumerate(zip(ps, es)):
        if _in_zone(p, e, front):
            return "capture", p
        if _depth(p, e) > 0.0:
            break
    else:
        return "clear", ps[-1]
    last = ps[i - 1] if i else tuple(p_pose)
    run = travelled(i * h, v0, v) if i else 0.0
    if run >= v0 * v0 / 8.0 + 0.1 * v0:          # P brakes for it and stands at `last`
        for e in es[i:]:
            if _in_zone(last, e, front):
                return "capture", last
            if _depth(last, e) > 0.0:
                e_close = _closing((e_speed * math.cos(e[2]), e_speed * math.sin(e[2])), e, last)
                return ("evader_fault" if e_close > margin else "stopped"), last
        return "stopped", last
    p, e, s = ps[i], es[i], speed((i + 1) * h, v0, v)
    p_close = _closing((s * math.cos(p[2]), s * math.sin(p[2])), p, e)
    e_close = _closing((e_speed * math.cos(e[2]), e_speed * math.sin(e[2])), e, p)
    if p_close > e_close + margin:
        return "pursuer_fault", last
    return ("evader_fault" if e_close > p_close + margin else "play_on"), last


def loop_values(p_pose, e_pose, v0, probabilities, e_speed=1.5):
    """V of P's 33 actions at k = 1 by the brake rule (E at e_speed m/s), and the kinds seen."""
    geometry = robot.default_geometry("evader")
    front, offset = geometry.front_face_m, geometry.dribbler_offset_m
    speeds, omegas = legal.action_table()
    values, kinds = [], set()
    for a in range(33):
        value = 0.0
        for j, omega_e in enumerate(scenario.EVADER_VIRTUAL_ACTIONS_RAD_S):
            kind, (px, py, *_) = loop_outcome(p_pose, e_pose, v0, speeds[a], omegas[a],
                                              float(omega_e), e_speed=e_speed)
            kinds.add(kind)
            ex, ey, et = e_path(e_pose, e_speed, float(omega_e))[-1]
            d1 = features.d1_intercept(px, py, ex, ey, et, front)
            d2 = features.d2_shooting_line(px, py, ex + offset * math.cos(et),
                                           ey + offset * math.sin(et))
            j_pair = {"capture": 1.0, "pursuer_fault": 0.0}.get(
                kind, features.single_payoff(d1, d2))
            value += probabilities[j] * j_pair
        values.append(value)
    return np.array(values), kinds


STATES = [
    ((5.4, 3.1, -math.pi / 2), (5.0, 2.5, 0.0), 1.5),  # P drives into E's flank
    ((5.6, 3.0, -2.0), (5.0, 2.5, 0.6), 0.4),          # to E's side
    ((7.4, 3.1, 3.5), (5.6, 2.3, 0.35), 0.0),          # the benchmark's state, P at rest
    ((6.3, 2.5, math.pi), (5.0, 2.5, 0.0), 1.5),       # head-on, fast
    ((5.9, 2.0, 2.6), (5.0, 2.5, 0.2), 1.0),           # across E's path
    ((9.0, 4.5, 3.5), (5.0, 2.3, 0.35), 1.5),          # too far apart to touch in a step
]


@pytest.mark.parametrize("p_pose, e_pose, v0", STATES)
def test_k1_values_equal_a_plain_loop_with_the_brake_rule(p_pose, e_pose, v0):
    probabilities = np.random.default_rng(5).dirichlet(np.ones(11))
    planner = legal.LegalPlanner(1)
    assert planner.prediction == "brake"
    values = planner.sequence_values(np.array(p_pose), np.array(e_pose),
                                     np.tile(probabilities, (108, 1)), pursuer_speed_mps=v0)
    expected, _ = loop_values(p_pose, e_pose, v0, probabilities)
    np.testing.assert_allclose(values, expected, rtol=0, atol=TOLERANCE)


@pytest.mark.parametrize("given, used", [(0.6, 0.6), (0.0, 0.0), (3.0, 1.5), (-0.4, 0.0)])
def test_e_predicted_at_its_estimated_speed_equals_the_plain_loop_at_that_speed(given, used):
    p_pose, e_pose, v0 = STATES[0]
    probabilities = np.full(11, 1 / 11)
    values = legal.LegalPlanner(1).sequence_values(np.array(p_pose), np.array(e_pose),
                                                   pursuer_speed_mps=v0, evader_speed_mps=given)
    expected, _ = loop_values(p_pose, e_pose, v0, probabilities, e_speed=used)
    np.testing.assert_allclose(values, expected, rtol=0, atol=TOLERANCE)


def test_the_pursuer_passes_es_estimated_speed_only_where_asked():
    estimated = pursuers.make("equal_preference", legal=True, **FAST)   # the legal default
    constant = pursuers.make("equal_preference", legal=True, evader_speed="constant", **FAST)
    assert estimated.evader_speed == legal.DEFAULT_EVADER_SPEED == "estimated"
    assert pursuers.make("equal_preference", **FAST).evader_speed == "constant"
    env = intercept.dribble(evader=RuleBasedEvader(), start_angle=0.4, random=0)
    for pursuer in (estimated, constant):
        run_game(env, pursuer)
    assert "evader_speed_mps" in estimated._own and "evader_speed_mps" not in constant._own
    with pytest.raises(ValueError, match=r"evader_speed must be one of 'constant', 'estimated'"):
        pursuers.make("self_adaptive", legal=True, evader_speed="fast")
    with pytest.raises(ValueError, match="evader_speed='estimated' is an option of the legal"):
        pursuers.make("self_adaptive", evader_speed="estimated")


def test_the_plain_loop_states_see_every_kind_of_outcome():
    seen = set()
    for p_pose, e_pose, v0 in STATES:
        seen |= loop_values(p_pose, e_pose, v0, np.full(11, 1 / 11))[1]
    assert {"clear", "capture", "pursuer_fault", "stopped", "evader_fault"} <= seen


# A scripted stop in E's path: the prediction against the referee ---------------------------

class Straight:
    """E drives straight on at full speed and never shoots."""

    def reset(self, random_state):
        del random_state

    def __call__(self, state):
        return EvaderCommand(scenario.EVADER_SPEED_MPS, 0.0)


class Standing:
    """P stands still (wheels at rest); `use_referee` so run_game hands it over."""

    def reset(self):
        pass

    def __call__(self, timestep):
        return np.zeros(2)


def _predicted(p_pose, e_pose):
    """The brake rule's kind for P standing (speed 0, no turn) against E straight on, over
    the steps until the pair's event."""
    planner = legal.LegalPlanner(1)
    steps = planner._step_samples(0.0)
    stand = 5                                   # speed 0, omega 0
    paths = legal.Paths(steps.x[stand:stand + 1], steps.y[stand:stand + 1],
                        steps.theta[stand:stand + 1], steps.speed_mps[stand:stand + 1],
                        steps.run_m[stand:stand + 1])
    frame = legal.Frame(p_pose)
    e_start = frame.pose(e_pose)
    for step in range(3):                       # E runs on up to 3 s against the standing P
        e_paths = planner._evader_paths(e_start)[0].take(np.array([5]))   # omega 0
        p = braking.PursuerSteps(paths.x, paths.y, paths.cos, paths.sin, paths.speed_mps,
                                 paths.run_m, np.zeros(1), np.zeros(1), np.ones(1), np.zeros(1),
                                 np.zeros(1))
        e = braking.EvaderSteps(e_paths.x, e_paths.y, e_paths.cos, e_paths.sin, 1.5)
        kind = int(braking.outcomes(planner.brake_rule, planner.bodies, p, e).kind[0, 0])
        if kind != braking.CLEAR:
            return braking.KINDS[kind]
        e_start = e_paths.ends()
    return "clear"


@pytest.mark.parametrize("offset_m, called", [(0.0, "capture"), (0.45, "evader_foul")])
def test_a_scripted_stop_in_es_path_is_predicted_as_the_referee_calls_it(offset_m, called):
    # P stands 2.5 m ahead of E across its path: head-on E runs onto P with the ball (its zone
    # reaches P's centre first); 0.45 m to the side E's body meets P's flank (E at fault).
    e_pose = (3.0, 2.5, 0.0)
    p_pose = (5.5, 2.5 + offset_m, math.pi / 2)
    expected = {"capture": "capture", "evader_foul": "evader_fault"}[called]
    assert _predicted(p_pose, e_pose) == expected
    env = intercept.dribble(start_angle=0.0, random=0, evader=Straight(),
                            pursuer_start=p_pose, evader_start=e_pose[:2])
    assert run_game(env, Standing()).outcome == called


# Bad input ----------------------------------------------------------------------------------

@pytest.mark.parametrize("value", ["stop", "", None, 1])
def test_an_unknown_legal_prediction_is_refused_naming_it(value):
    with pytest.raises(ValueError, match=r"legal_prediction must be one of 'brake', 'hold'"):
        pursuers.make("self_adaptive", legal=True, legal_prediction=value, **FAST)
    with pytest.raises(ValueError, match="legal_prediction"):
        legal.LegalPlanner(1, prediction=value)


@pytest.mark.parametrize("name, value", [("braking_mps2", -4.0), ("braking_mps2", 0.0),
                                         ("braking_mps2", math.inf), ("braking_mps2", math.nan),
                                         ("reaction_s", -0.1), ("reaction_s", math.inf),
                                         ("fault_margin_mps", -1.0)])
def test_a_bad_braking_limit_or_reaction_time_is_refused_naming_it(name, value):
    with pytest.raises(ValueError, match=rf"{name} must be a finite number"):
        legal.LegalPlanner(1, **{name: value})


def test_the_planner_asks_the_referees_fault_margin():
    pursuer = pursuers.make("equal_preference", legal=True, **FAST)
    env = intercept.dribble(evader=RuleBasedEvader(), start_angle=0.4, random=0,
                            fault_margin_mps=0.3)
    run_game(env, pursuer)
    assert pursuer.planner.brake_rule.fault_margin_mps == 0.3
