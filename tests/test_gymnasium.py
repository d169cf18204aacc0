"""Gymnasium users reach the tasks through Shimmy's DmControlCompatibilityV0: with
normalised_actions=True Gymnasium's check_env passes without a warning (finite observation bounds,
actions in [-1, 1])."""

import warnings

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from shimmy import DmControlCompatibilityV0

from estimation import noise
from pursuit_mj import suite


@pytest.mark.parametrize("task", suite.ALL_TASKS, ids=lambda t: "/".join(t))
def test_shimmy_wraps_each_task_and_check_env_passes_without_a_warning(task):
    env = DmControlCompatibilityV0(suite.load(*task, task_kwargs={
        "random": 0, "normalised_actions": True}))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=True)
    observation, _ = env.reset(seed=1)
    assert set(observation) == set(suite.load(*task).observation_spec())
    assert all(np.isfinite(space.low).all() and np.isfinite(space.high).all()
               for space in env.observation_space.values())
    assert (env.action_space.low.tolist(), env.action_space.high.tolist()) == ([-1, -1], [1, 1])


def test_normalised_actions_drive_the_wheels_at_their_fraction_of_the_range():
    plain = suite.load("intercept", "dribble", task_kwargs={"random": 0})
    normalised = suite.load("intercept", "dribble", task_kwargs={
        "random": 0, "normalised_actions": True})
    high = plain.action_spec().maximum
    for env, action in ((plain, 0.5 * high), (normalised, np.array([0.5, 0.5]))):
        env.reset()
        env.step(action)
    assert np.array_equal(plain.physics.data.qpos, normalised.physics.data.qpos)
    with pytest.raises(ValueError, match="normalised_actions must be True or False"):
        suite.load("intercept", "dribble", task_kwargs={"normalised_actions": "yes"})


def test_the_observation_spec_bounds_hold_what_the_task_observes():
    env = suite.load("intercept", "random", task_kwargs={"random": 3})
    spec = env.observation_spec()
    timestep = env.reset()
    while not timestep.last():
        for key, value in timestep.observation.items():
            spec[key].validate(value)
        timestep = env.step(env.action_spec().maximum * np.array([1.0, 0.6]))


def _gym(**task_kwargs):
    return DmControlCompatibilityV0(suite.load("intercept", "dribble", task_kwargs={
        "random": 0, "observation_noise": noise.Exact(), **task_kwargs}))


def test_a_capture_comes_out_as_terminated():
    env = _gym(pursuer_start=(5.7, 2.5, np.pi))
    env.reset(seed=0)
    _, _, terminated, truncated, _ = env.step(np.zeros(2))
    assert (terminated, truncated) == (True, False)


def test_the_time_limit_comes_out_as_truncated():
    env = _gym(pursuer_start=(9.5, 4.7, 0.0), time_limit_s=1.0, start_angle=np.pi)
    env.reset(seed=0)
    for _ in range(10):
        _, _, terminated, truncated, _ = env.step(np.zeros(2))
    assert (terminated, truncated) == (False, True)
