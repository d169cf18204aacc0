"""The filters (estimation.filters): shape of the API, dropouts and latency, recovery, bad input,
the ball filter."""

import warnings

import numpy as np
import pytest

from estimation import consistency, ctrv, filters, noise, tracks
from estimation.filters import FilterDivergedWarning

DT = 0.1
CTRV_NAMES = ("ctrv_ukf", "ctrv_ekf", "ctrv_imm", "finite_difference")
ASSUMED = noise.GaussianPose(0.05, 0.05)


def _make(name, **kwargs):
    return filters.make(name, dt=DT, measurement_noise=kwargs.pop("measurement_noise", ASSUMED),
                        **kwargs)


def _circle_poses(n, speed=1.5, omega=0.6):
    t = np.arange(n) * DT
    return np.stack([speed / omega * np.sin(omega * t), speed / omega * (1 - np.cos(omega * t)),
                     ctrv.wrap_angle(omega * t), np.full(n, speed), np.full(n, omega)], axis=1)


def _own_model_runs(name, task_noise, runs=30, n=100, assumed=ASSUMED, strip_delay=False,
                    **kwargs):
    """NEES per run and cycle (runs, n+1) of filter `name` on tracks drawn from its own model;
    strip_delay: hand the filter late measurements as if they were fresh."""
    out = []
    for r in range(runs):
        rng = np.random.default_rng(100 + r)
        f = _make(name, measurement_noise=assumed, initial_speed_mps=1.5, **kwargs)
        x0 = np.array([0.0, 0.0, rng.uniform(-np.pi, np.pi), 1.5 + 2.0 * rng.standard_normal(),
                       rng.standard_normal()])
        # An IMM's tracks turn like its liveliest model.
        turn_noise = np.max(f.sigma_turn_accel_rad_s2)
        states = tracks.ctrv_track(rng, n, DT, x0, f.sigma_accel_mps2, turn_noise)
        measured = tracks.measure(states, task_noise, rng)
        if strip_delay:
            measured = [None if m is None else m.z for m in measured]
        run = tracks.run_filter(f, measured)
        err = ctrv.residual_x(run.means.T, states.T).T
        ok = np.all(np.isfinite(err), axis=1)
        nees = np.full(n + 1, np.nan)
        nees[ok] = consistency.nees(err[ok], run.covs[ok])
        out.append(nees)
    return np.array(out)


def test_make_knows_its_names_and_refuses_others():
    assert set(CTRV_NAMES) | {"ball"} == set(filters.NAMES)
    with pytest.raises(ValueError, match="ctrv_ukf.*ctrv_imm"):
        filters.make("kalman9000", dt=DT, measurement_noise=ASSUMED)


@pytest.mark.parametrize("name", CTRV_NAMES)
def test_reset_update_gives_mean_and_cov_of_the_contract(name):
    f = _make(name)
    truth = _circle_poses(40)
    f.reset(truth[0, :3])
    for x in truth[1:]:
        est = f.update(x[:3])
    assert est.mean.shape == (5,) and est.cov.shape == (5, 5)
    assert np.all(np.isfinite(est.mean)) and np.all(np.linalg.eigvalsh(est.cov) > 0)
    # Exact measurements of a steady circle: speed and turn rate are found.
    np.testing.assert_allclose(est.mean[3:], truth[-1, 3:], atol=0.02)
    # update(None): a prediction along the arc.
    pred = f.update(None)
    np.testing.assert_allclose(pred.mean, ctrv.fx(est.mean, DT), atol=1e-3)   # UKF: sigma points
    assert np.trace(pred.cov) > np.trace(est.cov)


@pytest.mark.parametrize("name", CTRV_NAMES)
def test_a_measurement_object_carries_its_delay(name):
    truth = _circle_poses(30)
    a, b = _make(name), _make(name)
    a.reset(truth[0, :3]), b.reset(noise.Measurement(truth[0, :3], 0))
    for k in range(1, 30):
        ea = a.update(truth[k - 2, :3] if k >= 2 else None, delay_cycles=2 if k >= 2 else 0)
        eb = b.update(noise.Measurement(truth[k - 2, :3], 2) if k >= 2 else None)
    np.testing.assert_array_equal(ea.mean, eb.mean)


@pytest.mark.parametrize("name", ["ctrv_ukf", "ctrv_ekf"])
def test_dropout_and_latency_keep_the_filter_finite_and_consistent(name):
    task = noise.compose(noise.GaussianPose(0.05, 0.05), noise.Dropout(0.2), noise.Latency(2))
    nees = _own_model_runs(name, task, runs=30)
    seen = np.all(np.isfinite(nees), axis=0)
    assert seen[10:].all()                           # finite in every run once started
    mean_nees = nees[:, seen].mean(axis=0)
    # Bounded: averaged over runs it stays near the state dimension, 5, in every cycle.
    assert mean_nees.max() < 10.0
    assert 3.5 < mean_nees.mean() < 6.5


def test_dropout_and_latency_keep_the_imm_finite_and_bounded_on_manoeuvres():
    # The IMM's design case: turn rates that jump (its models do not describe a track that
    # wanders at the high noise all the time).
    task = noise.compose(noise.GaussianPose(0.03, 0.03), noise.Dropout(0.2), noise.Latency(2))
    nees = []
    for r in range(10):
        rng = np.random.default_rng(700 + r)
        track = tracks.manoeuvring_track(rng, 200, DT, 1.5, np.linspace(-1.0, 1.0, 11))
        f = _make("ctrv_imm", measurement_noise=noise.GaussianPose(0.03, 0.03))
        run = tracks.run_filter(f, tracks.measure(track.states, task, rng))
        err = ctrv.residual_x(run.means.T, track.states.T).T
        assert np.all(np.isfinite(err[5:])) and np.all(np.isfinite(run.covs[5:]))
        nees.append(consistency.nees(err[5:], run.covs[5:]))
    assert np.mean(nees) <= 2 * 5


def test_latency_is_handled_not_ignored():
    task = noise.compose(noise.GaussianPose(0.05, 0.05), noise.Latency(2))
    handled = np.nanmean(_own_model_runs("ctrv_ukf", task, runs=20))
    ignored = np.nanmean(_own_model_runs("ctrv_ukf", task, runs=20, strip_delay=True))
    assert 4.0 < handled < 6.5
    assert ignored > 3 * handled


@pytest.mark.parametrize("name", CTRV_NAMES)
def test_a_measurement_older_than_the_state_is_re_run_in_time_order(name):
    rng = np.random.default_rng(3)
    z = _circle_poses(12)[:, :3] + rng.normal(0, 0.05, (12, 3))
    in_order, shuffled = _make(name), _make(name)
    in_order.reset(z[0]), shuffled.reset(z[0])
    for k in range(1, 5):
        in_order.update(z[k]), shuffled.update(z[k])
    # Cycle 5 brings nothing, 6 brings z5 late, 7 brings z7, 8 brings z6 (older than z7).
    for k in (5, 6, 7):
        in_order.update(z[k])
    a = in_order.update(None)
    shuffled.update(None)
    shuffled.update(z[5], delay_cycles=1)
    shuffled.update(z[7])
    b = shuffled.update(z[6], delay_cycles=2)
    np.testing.assert_allclose(b.mean, a.mean, atol=1e-9)
    np.testing.assert_allclose(b.cov, a.cov, atol=1e-9)
    assert shuffled.stale_measurements == 0
    shuffled.update(z[0], delay_cycles=12)           # older than the history: dropped, counted
    assert shuffled.stale_measurements == 1


def test_reset_without_a_measurement_waits_for_the_first():
    f = _make("ctrv_ukf")
    assert f.reset() is None
    assert f.update(None) is None
    est = f.update(np.array([1.0, 2.0, 0.3]), delay_cycles=1)
    assert est is not None and np.isfinite(est.mean).all()
    with pytest.raises(RuntimeError, match="reset"):
        _make("ctrv_ukf").update(np.zeros(3))


@pytest.mark.parametrize("name", ["ctrv_ukf", "ctrv_ekf", "ctrv_imm"])
@pytest.mark.filterwarnings("ignore:invalid value encountered in cholesky:RuntimeWarning")
def test_a_covariance_that_stops_being_positive_definite_is_reported_and_reinitialised(name):
    f = _make(name)
    truth = _circle_poses(20)
    f.reset(truth[0, :3])
    for x in truth[1:10]:
        good = f.update(x[:3])
    for kf in f.models if name == "ctrv_imm" else [f.kf]:   # break it: P not positive definite
        kf.P = -np.eye(5)
    with pytest.warns(FilterDivergedWarning, match="re-initialising"):
        bad = f.update(truth[10, :3])
    assert bad.diverged and f.divergences == 1
    np.testing.assert_array_equal(bad.mean, good.mean)   # its last good estimate, not NaN
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert f.update(None).diverged                # still waiting for a measurement
        again = f.update(truth[12, :3])
        assert not again.diverged
        np.testing.assert_allclose(again.mean[:3], truth[12, :3])   # re-initialised from it
        for x in truth[13:]:
            est = f.update(x[:3])
    assert np.all(np.isfinite(est.mean)) and np.all(np.linalg.eigvalsh(est.cov) > 0)


def test_the_noise_a_filter_assumes_is_its_own():
    task = noise.GaussianPose(0.05, 0.05)
    assert np.allclose(_make("ctrv_ukf", measurement_noise=noise.GaussianPose(0.2, 0.1)).R,
                       np.diag([0.04, 0.04, 0.01]))
    right = np.nanmean(_own_model_runs("ctrv_ukf", task, runs=10, n=60))
    too_sure = np.nanmean(_own_model_runs("ctrv_ukf", task, runs=10, n=60,
                                          assumed=noise.GaussianPose(0.01, 0.01)))
    too_unsure = np.nanmean(_own_model_runs("ctrv_ukf", task, runs=10, n=60,
                                            assumed=noise.GaussianPose(0.25, 0.25)))
    assert too_unsure < 0.6 * right < right < 1.5 * right < too_sure
    # A matrix is taken as given; an exact model gets the documented floor.
    f = _make("ctrv_ekf", measurement_noise=np.diag([1e-3, 2e-3, 3e-3]))
    assert np.allclose(f.R, np.diag([1e-3, 2e-3, 3e-3]))
    assert np.allclose(_make("ctrv_ukf", measurement_noise=noise.Exact()).R, 1e-8 * np.eye(3))


@pytest.mark.parametrize("kwargs, name", [
    (dict(measurement_noise=np.diag([1.0, 1.0, -1.0])), "positive definite"),
    (dict(measurement_noise=np.ones((3, 3))), "positive definite"),
    (dict(measurement_noise=np.eye(2)), "measurement_noise"),
    (dict(sigma_accel_mps2=-1.0), "sigma_accel_mps2"),
    (dict(sigma_turn_accel_rad_s2=float("nan")), "sigma_turn_accel_rad_s2"),
    (dict(initial_speed_sigma_mps=float("inf")), "initial_speed_sigma_mps"),
    (dict(dt=-0.1), "dt"),
])
def test_bad_filter_parameters_raise_naming_them(kwargs, name):
    kwargs = {"dt": DT, "measurement_noise": ASSUMED, **kwargs}
    with pytest.raises(ValueError, match=name):
        filters.make("ctrv_ukf", **kwargs)


def test_bad_imm_parameters_raise_naming_them():
    with pytest.raises(ValueError, match="transition_matrix"):
        _make("ctrv_imm", sigma_turn_accel_rad_s2=(0.1, 1.0, 3.0))
    with pytest.raises(ValueError, match="transition_matrix"):
        _make("ctrv_imm", transition_matrix=[[0.9, 0.2], [0.5, 0.5]])
    with pytest.raises(ValueError, match="two or more"):
        _make("ctrv_imm", sigma_turn_accel_rad_s2=(0.1,))


@pytest.mark.parametrize("name", CTRV_NAMES)
def test_a_bad_measurement_raises_naming_it(name):
    f = _make(name)
    f.reset(np.zeros(3))
    with pytest.raises(ValueError, match="z must have shape"):
        f.update(np.zeros(2))
    with pytest.raises(ValueError, match="z must be finite"):
        f.update(np.array([0.0, np.nan, 0.0]))
    with pytest.raises(ValueError, match="delay_cycles"):
        f.update(np.zeros(3), delay_cycles=-1)
    with pytest.raises(ValueError, match="z0"):
        f.reset(np.array([np.inf, 0.0, 0.0]))


def _shot(n, speed=5.0, heading=0.4, decel=2.0):
    states = [np.array([1.0, 2.0, speed * np.cos(heading), speed * np.sin(heading)])]
    from estimation import ball
    for _ in range(n):
        states.append(ball.fx(states[-1], DT, decel))
    return np.array(states)


def test_ball_filter_follows_a_rolling_ball_through_dropouts_and_latency():
    truth = _shot(40)               # rolls 6.25 m in 2.5 s, then rests
    task = noise.compose(noise.GaussianPose(0.02, 0.02), noise.Dropout(0.2), noise.Latency(2))
    task.reset(np.random.default_rng(0))
    b = filters.make("ball", dt=DT, measurement_noise=task, deceleration_mps2=2.0)
    est = [b.reset()]
    for s in truth[1:]:
        est.append(b.update(task(np.array([s[0], s[1], 0.0]))))   # takes the Measurement's z[:2]
    means = np.array([np.full(4, np.nan) if e is None else e.mean for e in est])
    assert np.all(np.isfinite(means[5:]))
    # After a second of the shot the velocity is known to a few cm/s and the ball comes to rest.
    np.testing.assert_allclose(means[10:, 2:], truth[10:, 2:], atol=0.15)
    np.testing.assert_allclose(means[-1, :2], truth[-1, :2], atol=0.05)
    nees = consistency.nees(means[5:] - truth[5:], np.array([e.cov for e in est[5:]]))
    assert nees.mean() < 8.0


def test_ball_filter_with_a_known_start_velocity_predicts_the_stop():
    truth = _shot(30)
    b = filters.make("ball", dt=DT, measurement_noise=noise.GaussianPose(0.02, 0.02),
                     deceleration_mps2=2.0)
    b.reset(truth[0, :2], velocity_mps=truth[0, 2:])
    for _ in range(30):
        est = b.update(None)
    np.testing.assert_allclose(est.mean, truth[30], atol=1e-9)
    with pytest.raises(TypeError):
        filters.make("ball", dt=DT, measurement_noise=ASSUMED)        # the deceleration is required


def test_the_benchmark_function_measures_the_ukf():
    from estimation.timing import ukf_update_ms
    ms = ukf_update_ms(repeats=50, warmup=10)
    assert 0.0 < ms < 50.0


def test_the_filter_is_timed_with_other_work_between_updates_taking_turns():
    from estimation.timing import ukf_update_us_between
    calls = []
    us = ukf_update_us_between({"alone": None, "busy": lambda: calls.append(1)},
                               blocks=3, block=8, settle=2)
    assert set(us) == {"alone", "busy"} and all(v > 0.0 for v in us.values())
    assert len(calls) == 3 * 8          # before every update of its own blocks, never others'
    with pytest.raises(ValueError, match="settle"):
        ukf_update_us_between({"alone": None}, block=5, settle=5)


@pytest.mark.parametrize("heading", [0.4, np.pi - 0.01])
def test_the_closed_form_pose_update_is_filterpys_sigma_point_update(heading):
    """The pose measurement is linear, so the UKF's update in closed form (moments x[:3],
    P[:3, :3] + R, P[:, :3]) gives filterpy's sigma-point update, also with the heading next
    to the wrap at pi."""
    import copy

    from filterpy.kalman import UnscentedKalmanFilter

    rng = np.random.default_rng(4)
    poses = _circle_poses(30)
    poses[:, 2] = ctrv.wrap_angle(poses[:, 2] + heading)
    f = _make("ctrv_ukf")
    f.reset(poses[0, :3])
    for pose in poses[1:20]:
        f.update(pose[:3] + rng.normal(0.0, 0.05, 3))
    for pose in poses[20:]:
        f.kf.predict()
        theirs = copy.deepcopy(f.kf)
        z = pose[:3] + rng.normal(0.0, 0.05, 3)
        f.kf.update(z)
        theirs.sigmas_f = theirs.points_fn.sigma_points(theirs.x, theirs.P)
        UnscentedKalmanFilter.update(theirs, z, UT=ctrv.unscented_transform)
        np.testing.assert_allclose(f.kf.x, theirs.x, rtol=0, atol=1e-10)
        np.testing.assert_allclose(f.kf.P, theirs.P, rtol=0, atol=1e-12)
        np.testing.assert_allclose(f.kf.S, theirs.S, rtol=0, atol=1e-12)
