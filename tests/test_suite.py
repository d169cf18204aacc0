"""What every task of the suite owes, in the manner of dm_control's suite_test.py: one test file
parameterized over ALL_TASKS, so that a new task inherits every check."""

import mujoco
import numpy as np
import pytest
from dm_env import StepType

from pursuit_mj import suite

STEPS = 60  # 6 s of game: long enough to leave the start


def _policy(action_spec, seed):
    rng = np.random.RandomState(seed)
    return lambda: rng.uniform(action_spec.minimum, action_spec.maximum)


def _run(env, seed=0, steps=STEPS):
    """Rolls out random actions; returns the time steps."""
    act = _policy(env.action_spec(), seed)
    timesteps = [env.reset()]
    while not timesteps[-1].last() and len(timesteps) <= steps:
        timesteps.append(env.step(act()))
    return timesteps


@pytest.fixture(params=suite.ALL_TASKS, ids=lambda t: "/".join(t))
def task(request):
    return request.param


def _load(task, seed=0, **kwargs):
    return suite.load(*task, task_kwargs={"random": seed, "start_angle": 0.6, **kwargs})


def test_observations_match_their_spec_and_are_finite(task):
    env = _load(task)
    spec = env.observation_spec()
    for timestep in _run(env):
        assert list(timestep.observation) == list(spec)
        for key, value in timestep.observation.items():
            spec[key].validate(value)
            assert np.all(np.isfinite(value)), key


def test_rewards_are_in_the_unit_interval(task):
    for timestep in _run(_load(task))[1:]:
        assert 0.0 <= timestep.reward <= 1.0


def test_discount_is_zero_only_on_a_real_end(task):
    env = _load(task)
    timesteps = _run(env, steps=400)
    for timestep in timesteps[1:-1]:
        assert timestep.discount == 1.0
    last = timesteps[-1]
    assert last.step_type == StepType.LAST
    assert env.task.outcome is not None
    assert last.discount == (1.0 if env.task.outcome == "timeout" else 0.0)


def test_the_same_seed_gives_the_same_trajectory_to_the_last_bit(task):
    def trajectory(seed):
        env = _load(task, seed=seed)
        rows = []
        for timestep in _run(env, seed=3):
            rows.append(np.concatenate(list(timestep.observation.values())))
            rows[-1] = np.concatenate([rows[-1], env.physics.data.qpos])
        return np.array(rows)

    np.testing.assert_array_equal(trajectory(7), trajectory(7))
    assert not np.array_equal(trajectory(7), trajectory(8))  # noise, and for `random` the start


def test_random_starts_vary_with_the_seed():
    starts = set()
    for seed in range(5):
        env = suite.load("intercept", "random", task_kwargs={"random": seed})
        env.reset()
        starts.add(env.physics.pose("evader") + env.physics.pose("pursuer"))
    assert len(starts) == 5


def test_every_model_element_is_named_and_there_are_two_cameras(task):
    model = _load(task).physics.model.ptr
    kinds = [(mujoco.mjtObj.mjOBJ_BODY, model.nbody), (mujoco.mjtObj.mjOBJ_GEOM, model.ngeom),
             (mujoco.mjtObj.mjOBJ_JOINT, model.njnt), (mujoco.mjtObj.mjOBJ_ACTUATOR, model.nu),
             (mujoco.mjtObj.mjOBJ_SENSOR, model.nsensor), (mujoco.mjtObj.mjOBJ_CAMERA, model.ncam)]
    for obj, count in kinds:
        for index in range(1 if obj == mujoco.mjtObj.mjOBJ_BODY else 0, count):
            assert mujoco.mj_id2name(model, obj, index)
    assert model.ncam >= 2


def test_the_action_spec_is_bounded_by_the_actuators(task):
    env = _load(task)
    spec = env.action_spec()
    model = env.physics.model
    ranges = np.array([model.actuator(f"pursuer_{s}_wheel").ctrlrange for s in ("left", "right")])
    assert spec.shape == (2,)
    np.testing.assert_array_equal(spec.minimum, ranges[:, 0])
    np.testing.assert_array_equal(spec.maximum, ranges[:, 1])


def test_the_control_cycle_is_a_tenth_of_a_second(task):
    env = _load(task)
    env.reset()
    assert env.control_timestep() == pytest.approx(0.1)
    timestep = env.step(np.zeros(2))
    assert timestep.observation["time"][0] == pytest.approx(0.1)


class TestBadInput:
    def test_unknown_domain_lists_the_valid_ones(self):
        with pytest.raises(ValueError, match="valid domains: intercept"):
            suite.load("soccer", "dribble")

    def test_unknown_task_lists_the_valid_ones(self):
        with pytest.raises(ValueError, match="valid tasks: dribble, random, shot"):
            suite.load("intercept", "penalty")

    def test_unknown_task_kwarg(self):
        with pytest.raises(ValueError, match="colour"):
            suite.load("intercept", "dribble", task_kwargs={"colour": "red"})

    @pytest.mark.parametrize("action", [np.zeros(3), np.array([np.nan, 0.0]),
                                        np.array([0.0, np.inf])])
    def test_bad_actions_are_named(self, action):
        env = suite.load("intercept", "dribble", task_kwargs={"random": 0})
        env.reset()
        with pytest.raises(ValueError, match="action must"):
            env.step(action)

    @pytest.mark.parametrize("kwargs, match", [
        ({"pursuer_start": (11.0, 2.5, 0.0)}, "pursuer_start.*outside the field"),
        ({"evader_start": (5.0, -1.0)}, "evader_start.*outside the field"),
        ({"evader_speed_mps": -1.0}, "Intercept: evader_speed_mps must be a finite number >= 0"),
        ({"time_limit_s": 0.0}, "Intercept: time_limit_s must be a finite number > 0"),
        ({"start_angle": float("nan")}, "start_angle must be a finite number"),
        ({"evader": "teleporting"}, "unknown evader 'teleporting'; valid names"),
        ({"evader": 42}, "evader must be None"),
    ])
    def test_bad_task_arguments_are_named(self, kwargs, match):
        with pytest.raises((ValueError, TypeError), match=match):
            suite.load("intercept", "dribble", task_kwargs=kwargs)

    @pytest.mark.parametrize("returned, match", [
        ((1.5, 0.0), "must return an EvaderCommand"),
        ("nan", "EvaderCommand.omega must be a finite number"),
    ])
    def test_an_evader_returning_garbage_is_named(self, returned, match):
        from pursuit_mj import EvaderCommand

        class Broken:
            def reset(self, random_state):
                pass

            def __call__(self, state):
                return EvaderCommand(1.5, float("nan")) if returned == "nan" else returned

        env = suite.load("intercept", "dribble", task_kwargs={"evader": Broken(), "random": 0})
        env.reset()
        with pytest.raises((TypeError, ValueError), match=match):
            env.step(np.zeros(2))


def test_the_suite_looks_evaders_up_and_the_task_takes_the_object():
    from pursuit_mj import evaders
    from pursuit_mj.evaders.body_aware import BodyAwareEvader
    from pursuit_mj.game import intercept

    assert type(suite.load("intercept", "dribble").task.evader) is evaders.RuleBasedEvader
    assert type(suite.load("intercept", "dribble", task_kwargs={"evader": None}).task.evader) \
        is evaders.RuleBasedEvader
    named = suite.load("intercept", "dribble", task_kwargs={"evader": "body_aware"})
    assert type(named.task.evader) is BodyAwareEvader
    mine = evaders.make("feint")
    assert suite.load("intercept", "shot", task_kwargs={"evader": mine}).task.evader is mine
    # Below the suite a name means nothing: the task and its factories want the object.
    with pytest.raises(TypeError, match=r"the 'dribble' task: evader must be an object with "
                                        r"reset\(random_state\).*suite.load takes a name"):
        intercept.dribble()
    with pytest.raises(TypeError, match="Intercept: evader must be an object.*got 'body_aware'"):
        intercept.dribble(evader="body_aware")
    # Without an evader the task only checks its arguments; it plays no episode.
    seatless = intercept.Intercept(start_angle=0.3)
    with pytest.raises(TypeError, match="Intercept: evader must be an object"):
        seatless.initialize_episode(suite.load("intercept", "dribble").physics)
    with pytest.raises(ValueError, match="Intercept: shot_speed_mps must be a finite number >= 0"):
        intercept.Intercept(shot_speed_mps=-5.0)


def test_reseeding_an_environment_replays_a_fresh_one_to_the_last_bit():
    def play(env):
        timestep, rows = env.reset(), []
        act = _policy(env.action_spec(), 5)
        while not timestep.last():
            timestep = env.step(act())
            rows.append(np.concatenate([np.concatenate(list(timestep.observation.values())),
                                        env.physics.data.qpos]))
        return np.array(rows)

    fresh = play(suite.load("intercept", "random", task_kwargs={"random": 11}))
    reused = suite.load("intercept", "random", task_kwargs={"random": 3})
    play(reused)  # another game first
    reused.task.seed(11)
    np.testing.assert_array_equal(play(reused), fresh)
