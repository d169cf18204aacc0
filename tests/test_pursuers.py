"""The pursuers' interface: names, bad input, the wheel commands' bounds, the observer, the
oracle and the classic steering laws."""

import math

import dm_env
import numpy as np
import pytest
from exact_views import exact_ball_filter, exact_filter  # noqa: E402
from hypothesis import given, settings
from hypothesis import strategies as st

from pursuit_mj import pursuers, suite
from pursuit_mj.evaders.stochastic import StochasticPreferenceEvader
from pursuit_mj.game import scenario
from pursuit_mj.pursuers import classic, observer, predictive, situations

DT = scenario.CONTROL_PERIOD_S




FAST = dict(evader_filter=exact_filter, ball_filter=exact_ball_filter)


def observation(p=(7.5, 2.5, math.pi), e=(5.0, 2.5, 0.0), ball=None, has_ball=1.0, fresh=1.0):
    ball = (e[0] + 0.3645 * math.cos(e[2]), e[1] + 0.3645 * math.sin(e[2])) if ball is None \
        else ball
    one = lambda v: np.array([float(v)])       # noqa: E731
    return {"pursuer_pose": np.array(p, float), "pursuer_velocity": np.array([1.5, 0.0]),
            "evader_pose": np.array(e, float), "evader_pose_fresh": one(fresh),
            "evader_pose_delay": one(0), "ball_position": np.array(ball, float),
            "ball_position_fresh": one(1), "ball_position_delay": one(0),
            "evader_has_ball": one(has_ball), "time": one(0)}


def make(name, env=None, **kwargs):
    if name == "oracle":
        kwargs["env"] = env
    return pursuers.make(name, **{**FAST, **kwargs})


@pytest.fixture(scope="module")
def env():
    return suite.load("intercept", "dribble", task_kwargs={"start_angle": 0.4, "random": 0})


def test_names_and_unknown_name_lists_them():
    assert set(pursuers.NAMES) == {"self_adaptive", "equal_preference", "oracle", "minimax",
                                   "pure_pursuit", "proportional_navigation",
                                   "dirichlet_forgetting"}
    assert set(pursuers.PREDICTIVE) <= set(pursuers.NAMES)
    with pytest.raises(ValueError, match="self_adaptive.*proportional_navigation"):
        pursuers.make("chaser")


@pytest.mark.parametrize("horizon", [0, 5, -1, 1.5, True, "2"])
def test_horizon_outside_1_to_4_is_refused(horizon):
    with pytest.raises(ValueError, match="horizon"):
        make("self_adaptive", horizon=horizon)


@pytest.mark.parametrize("kwargs, name", [(dict(c0=-1.0), "c0"), (dict(c=-2.0), "c"),
                                          (dict(weights=(float("nan"), 0.5)), "weights"),
                                          (dict(weights=(0.5, float("inf"))), "weights"),
                                          (dict(scale_m=0.0), "scale_m")])
def test_bad_parameters_are_refused_naming_them(kwargs, name):
    with pytest.raises(ValueError, match=name):
        make("self_adaptive", **kwargs)


def test_a_partition_out_of_range_raises_naming_it():
    bad = situations.FunctionPartition(4, lambda px, py, pt, ex, ey, et: np.full(np.shape(ex), 9),
                                       name="off_by_a_lot")
    pursuer = make("self_adaptive", partition=bad)
    with pytest.raises(ValueError, match="off_by_a_lot"):
        pursuer(dm_env.restart(observation()))


@pytest.mark.parametrize("name", pursuers.NAMES)
@pytest.mark.parametrize("key", observer.REQUIRED_KEYS)
def test_a_missing_observation_key_is_named(env, name, key):
    obs = observation()
    del obs[key]
    with pytest.raises(KeyError, match=key):
        make(name, env)(dm_env.restart(obs))


pose = st.tuples(st.floats(-1, 11), st.floats(-1, 6), st.floats(-10, 10))


@pytest.mark.parametrize("name", [n for n in pursuers.NAMES if n != "oracle"])
@settings(max_examples=25, deadline=None)
@given(p=pose, e=pose, has_ball=st.booleans(), first=st.booleans())
def test_wheel_speeds_lie_inside_the_action_spec(name, p, e, has_ball, first):
    spec = SPEC
    pursuer = PURSUERS[name]
    obs = observation(p, e, has_ball=float(has_ball))
    timestep = dm_env.restart(obs) if first else dm_env.transition(0.0, obs)
    if not first:
        pursuer(dm_env.restart(observation()))
    wheels = pursuer(timestep)
    assert wheels.shape == (2,) and np.all(np.isfinite(wheels))
    assert np.all(wheels >= spec.minimum) and np.all(wheels <= spec.maximum)
    # P drives at its constant speed with an omega inside its limit.
    v, omega = pursuer.geometry.body_velocity(*wheels)
    assert v == pytest.approx(scenario.PURSUER_SPEED_MPS)
    assert abs(omega) <= scenario.PURSUER_MAX_OMEGA_RAD_S + 1e-9


SPEC = suite.load("intercept", "dribble").action_spec()
PURSUERS = {name: make(name, horizon=2) if name in pursuers.PREDICTIVE else make(name)
            for name in pursuers.NAMES if name != "oracle"}


def test_observer_names_the_nearest_virtual_action():
    class Fixed:
        """A stand-in filter whose turn-rate estimate is always 0.33 rad/s."""

        def reset(self, z0, delay_cycles=0):
            return self.update(z0)

        def update(self, z, delay_cycles=0):
            return type("Estimate", (), {"mean": np.array([5.0, 2.5, 0.0, 1.5, 0.33])})()

    seen = observer.Observer(evader_filter=Fixed, ball_filter=exact_ball_filter)
    assert seen.update(observation(), first=True).observed_action is None
    assert seen.update(observation(), first=False).observed_action == 7     # 0.4 rad/s
    assert seen.update(observation(fresh=0.0), first=False).observed_action is None


def test_learning_uses_the_situation_of_the_last_cycle_and_reset_keeps_it():
    pursuer = make("self_adaptive")
    # E at (5, 2.5) heading 0, P 2.5 m ahead: situation (0*3+1)*9 + 1 + 3 = 13. E then turns
    # at 0.2 rad/s for a cycle (virtual action 6), seen exactly.
    e0 = (5.0, 2.5, 0.0)
    pursuer(dm_env.restart(observation(p=(7.5, 2.5, math.pi), e=e0)))
    assert pursuer.last_decision.situation == 13
    e1 = (5.0 + 0.15, 2.5 + 0.015, 0.02)
    pursuer(dm_env.transition(0.0, observation(p=(7.35, 2.5, math.pi), e=e1)))
    assert pursuer.last_decision.observed_action == 6
    expected = np.ones((108, 11))
    expected[13, 6] = 2.0
    assert np.array_equal(pursuer.preferences.counts, expected)
    pursuer.reset()
    assert np.array_equal(pursuer.preferences.counts, expected)
    # A fresh game starts without a last cycle: nothing is counted at its first step.
    pursuer(dm_env.restart(observation()))
    assert np.array_equal(pursuer.preferences.counts, expected)


def test_contrasts_do_not_learn_and_tables_can_be_swapped(tmp_path):
    for name in ("equal_preference", "minimax"):
        pursuer = make(name)
        pursuer(dm_env.restart(observation()))
        pursuer(dm_env.transition(0.0, observation(e=(5.15, 2.515, 0.02))))
        assert np.all(pursuer.preferences.counts == 1.0)
        assert pursuer.last_decision.observed_action == 6
    learner = make("self_adaptive")
    table = pursuers.PreferenceTable()
    table.update(3, 4)
    table.save(tmp_path / "p.json")
    learner.preferences = pursuers.PreferenceTable.load(tmp_path / "p.json")
    assert learner.preferences == table
    with pytest.raises(ValueError, match="shape"):
        learner.preferences = pursuers.PreferenceTable(9, 11)


def test_a_shot_ball_is_pursued_without_situations():
    """After the shot P sorts no situation, observes no action and learns nothing, cycle after
    cycle; the same two cycles with E dribbling sort, observe and count (so the shot's -1s
    are the shot's doing, not the first cycle's)."""
    def two_cycles(has_ball):
        pursuer = make("self_adaptive")
        first = observation(e=(6.0, 2.5, 0.0), ball=(6.5, 2.5), has_ball=has_ball)
        second = observation(e=(6.15, 2.5, 0.02), ball=(7.0, 2.5), has_ball=has_ball)
        decisions = []
        for timestep in (dm_env.restart(first), dm_env.transition(0.0, second)):
            pursuer(timestep)
            decisions.append(pursuer.last_decision)
        return decisions, pursuer.preferences

    shot, shot_table = two_cycles(0.0)
    assert [d.situation for d in shot] == [-1, -1]
    assert [d.observed_action for d in shot] == [-1, -1]
    assert np.all(shot_table.counts == 1.0) and shot_table.observations.sum() == 0
    assert all(math.isfinite(d.value) for d in shot)
    dribble, dribble_table = two_cycles(1.0)
    assert all(d.situation >= 0 for d in dribble) and dribble[1].observed_action >= 0
    assert dribble_table.observations.sum() == 1


def test_oracle_knows_the_command_and_leaves_the_evaders_draws_alone():
    truth = np.random.default_rng(0).dirichlet(np.ones(11), size=108)

    def commands(with_oracle):
        env = suite.load("intercept", "random", task_kwargs={
            "random": 3, "evader": StochasticPreferenceEvader(truth, shoot_range_m=None)})
        oracle = make("oracle", env)
        fixed = np.array(oracle.wheels(0.0))
        timestep, seen = env.reset(), []
        while not timestep.last() and len(seen) < 25:
            if with_oracle:
                oracle(timestep)
                predicted = oracle.last_command
            timestep = env.step(fixed)
            seen.append(env.task.evader_command)
            if with_oracle:
                assert predicted == env.task.evader_command
        return seen

    assert commands(True) == commands(False)


def view(e, ball=(0.0, 0.0, 0.0, 0.0), has_ball=True):
    return observer.View(np.array(e, float), np.array(ball, float), None, 0, has_ball)


def test_pure_pursuit_by_hand():
    pursuer = classic.PurePursuit(**FAST)
    # Target 0.1 rad to the left of P's heading: omega = 4 * 0.1 = 0.4 rad/s.
    assert pursuer.steer((0.0, 0.0, 0.0), 1.5, (10.0, 10.0 * math.tan(0.1)), (0, 0)) == \
        pytest.approx(0.4)
    # The intercepting point of E at (5, 2.5) heading 0 is (5.5, 2.5).
    target, velocity = pursuer.target(view([5.0, 2.5, 0.0, 1.5, 0.0]))
    assert target == pytest.approx((5.5, 2.5)) and velocity == pytest.approx((1.5, 0.0))
    # Turning at 1 rad/s, the point 0.5 m ahead moves 0.5 m/s sideways as well.
    assert pursuer.target(view([5.0, 2.5, 0.0, 1.5, 1.0]))[1] == pytest.approx((1.5, 0.5))


def test_proportional_navigation_by_hand():
    pursuer = classic.ProportionalNavigation(**FAST)
    # P at the origin heading +x at 1.5 m/s; target 5 m ahead moving +y at 1 m/s:
    # r = (5, 0), v_rel = (-1.5, 1): LOS rate = (5 * 1 - 0 * -1.5) / 25 = 0.2 rad/s; N = 3.
    assert pursuer.steer((0.0, 0.0, 0.0), 1.5, (5.0, 0.0), (0.0, 1.0)) == pytest.approx(0.6)
    # Target behind P: pure pursuit takes over (bearing pi - 0.2 to the left: full left turn).
    behind = (-5.0 * math.cos(0.2), 5.0 * math.sin(0.2))
    assert pursuer.steer((0.0, 0.0, 0.0), 1.5, behind, (0.0, 0.0)) > 2.0
    with pytest.raises(ValueError, match="navigation_constant"):
        classic.ProportionalNavigation(navigation_constant=-3.0, **FAST)


def test_default_filters_are_estimations_ctrv_imm_and_ball_filter_as_batch_tracks():
    pursuer = pursuers.make("self_adaptive")
    pursuer(dm_env.restart(observation()))
    evader, ball = pursuer.observer._evader, pursuer.observer._ball
    assert type(evader).__name__ == "BatchTrack" and evader.name == "ctrv_imm"
    assert type(evader.kernel).__name__ == "BatchCtrvIMM" and not evader.late
    assert ball.name == "ball" and type(ball.kernel).__name__ == "BatchBallFilter"
    assert isinstance(pursuer, predictive.SelfAdaptivePursuer)


def test_the_decision_benchmark_runs():
    """pursuers/timing.py measures one self_adaptive decision (the bounds, k=1 < 0.2 ms, k=2 < 3
    ms, k=3 < 30 ms, are checked by `pursuit-mj bench`, never by a timed test)."""
    from pursuit_mj.pursuers import timing

    for horizon in (1, 2, 3):
        ms = timing.decision_ms(horizon, repeats=3)
        assert 0.0 < ms < float("inf")


@pytest.mark.parametrize("name", ["equal_preference", "pure_pursuit"])
def test_filters_made_once_play_each_game_as_new_ones_would(name):
    """The observer makes its filters at the first game and restarts them with reset at each
    game after: a second game is the game a fresh pursuer plays, to the last bit (default
    filters: the CTRV IMM and the ball filter)."""
    from pursuit_mj.game import play

    env = suite.load("intercept", "dribble", task_kwargs={"start_angle": 0.9})
    made = []

    def counted(factory):
        def make_filter():
            made.append(factory)
            return factory()
        return make_filter

    played = pursuers.make(name, evader_filter=counted(observer.default_evader_filter),
                           ball_filter=counted(observer.default_ball_filter))
    env.task.seed(1)
    play.run_game(env, played)
    env.task.seed(2)
    second = play.run_game(env, played).trajectory
    assert len(made) == 2           # one E filter, one ball filter, for both games
    env.task.seed(2)
    fresh = play.run_game(env, pursuers.make(name)).trajectory
    for key, value in fresh.items():
        assert np.array_equal(second[key], value, equal_nan=True), key
