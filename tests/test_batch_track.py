"""The default filters as batch tracks (`estimation.batch_filters.BatchTrack`): a game filtered
by them is the game filtered by filterpy's single-track filters, to the last bit, with and
without latency in P's view, alone and in lockstep."""

import numpy as np
import pytest
from game_chains import Chain

from estimation import batch_filters, filters, noise
from pursuit_mj import pursuers, suite
from pursuit_mj.game import lockstep, play, scenario

SIGMAS = (scenario.OBSERVATION_SIGMA_XY_M, scenario.OBSERVATION_SIGMA_THETA_RAD)


def _filterpy_factories():
    measured = noise.GaussianPose(*SIGMAS)
    return {"evader_filter": lambda: filters.make("ctrv_imm", dt=scenario.CONTROL_PERIOD_S,
                                                  measurement_noise=measured),
            "ball_filter": lambda: filters.make(
                "ball", dt=scenario.CONTROL_PERIOD_S, measurement_noise=measured,
                deceleration_mps2=scenario.BALL_DECELERATION_MPS2)}


def _view(latency):
    """The default vision noise, with 10 % dropouts and a latency of `latency` cycles if any."""
    view = noise.GaussianPose(*SIGMAS)
    if latency:
        view = noise.Composed(view, noise.Dropout(0.1), noise.Latency(latency))
    return view


def _env(task="dribble", latency=0, seed=0, angle=0.9):
    return suite.load("intercept", task, task_kwargs={
        "start_angle": angle, "random": seed, "observation_noise": _view(latency),
        "time_limit_s": 8.0})


def _assert_same(first, second):
    assert first.outcome == second.outcome and first.duration == second.duration
    for key, value in first.trajectory.items():
        np.testing.assert_array_equal(value, second.trajectory[key], key)


@pytest.mark.parametrize("task, latency", [("dribble", 0), ("shot", 0), ("random", 2),
                                           ("dribble", 1)])
def test_a_game_on_batch_tracks_is_the_game_on_filterpy(task, latency):
    tracked = pursuers.make("self_adaptive", legal=True)
    reference = pursuers.make("self_adaptive", legal=True, **_filterpy_factories())
    for seed in (1, 2):
        first = play.run_game(_env(task, latency, seed), tracked)
        second = play.run_game(_env(task, latency, seed), reference)
        _assert_same(first, second)
    assert tracked.observer._evader.late == bool(latency)     # a late view: handed over


def test_games_with_and_without_latency_in_lockstep_equal_them_alone():
    def chains():
        return [Chain("random", seeds, "self_adaptive", {"legal": True},
                      observation_noise=_view(latency), time_limit_s=8.0)
                for latency, seeds in ((0, [0, 1]), (2, [2, 3]), (0, [4]), (1, [5, 6]))]

    alone = [chain.play_alone() for chain in chains()]
    together = chains()
    lockstep.play_chains(together, rows=3)
    for a, b in zip(alone, together):
        for first, second in zip(a.results, b.results):
            _assert_same(first, second)
    # Afterwards every track is a batch of its own again.
    assert all(c.pursuer.observer._evader.kernel is c.pursuer.observer._evader._own
               for c in together)


def test_a_track_binds_only_to_a_batch_of_its_config():
    track = batch_filters.BatchTrack("ctrv_imm", dt=0.1, measurement_noise=noise.GaussianPose(
        *SIGMAS))
    other = batch_filters.make_batch("ctrv_imm", 4, dt=0.1,
                                     measurement_noise=noise.GaussianPose(0.5, 0.5))
    with pytest.raises(ValueError, match="kernel must be a batch filter of this track's config"):
        track.bind(other, 0)
    same = batch_filters.make_batch("ctrv_imm", 4, dt=0.1,
                                    measurement_noise=noise.GaussianPose(*SIGMAS))
    with pytest.raises(ValueError, match="rows must lie in"):
        track.bind(same, 4)
    track.bind(same, 2)
    estimate = track.reset(np.array([1.0, 2.0, 0.5]))
    np.testing.assert_array_equal(estimate.mean, same.mean[2])
