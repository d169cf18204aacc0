"""Observation noise models (estimation.noise): statistics, wrapping, seeding, composition."""

import copy
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from estimation import ctrv, noise

POSE = np.array([3.0, 2.0, 0.5])


def _stream(model, seed, n=200, pose=POSE, kind=np.random.RandomState):
    model.reset(kind(seed))
    return [model(pose) for _ in range(n)]


def _same(a, b):
    return all((x is None and y is None) or (x is not None and y is not None
               and np.array_equal(x.z, y.z) and x.delay_cycles == y.delay_cycles)
               for x, y in zip(a, b))


def test_exact_gives_the_pose_without_delay():
    m = noise.Exact()(np.array([1.0, 2.0, 3.5]))
    assert m.delay_cycles == 0
    np.testing.assert_allclose(m.z, [1.0, 2.0, 3.5 - 2 * math.pi])


def test_gaussian_pose_has_the_stated_spread():
    model = noise.GaussianPose(sigma_xy=0.05, sigma_theta=0.02)
    z = np.array([m.z for m in _stream(model, 0, n=20000)])
    err = z - POSE
    np.testing.assert_allclose(err.mean(axis=0), 0.0, atol=3 * 0.05 / math.sqrt(20000))
    np.testing.assert_allclose(err.std(axis=0), [0.05, 0.05, 0.02], rtol=0.03)
    np.testing.assert_allclose(model.covariance(), np.diag([0.05 ** 2, 0.05 ** 2, 0.02 ** 2]))


def test_heading_noise_wraps_around_pi():
    model = noise.GaussianPose(sigma_xy=0.0, sigma_theta=0.1)
    pose = np.array([0.0, 0.0, math.pi - 0.01])
    theta = np.array([m.z[2] for m in _stream(model, 1, n=20000, pose=pose)])
    assert np.all(theta >= -math.pi) and np.all(theta < math.pi)
    assert np.mean(theta < 0) > 0.3          # many crossed to the other side ...
    err = ctrv.wrap_angle(theta - pose[2])
    assert abs(err.std() - 0.1) < 0.003      # ... yet the error on the circle is just the noise


@settings(max_examples=200, deadline=None)
@given(st.floats(-1e4, 1e4, allow_nan=False))
def test_wrap_angle_stays_in_range_and_keeps_direction(a):
    w = ctrv.wrap_angle(a)
    assert -math.pi <= w < math.pi
    assert math.isclose(math.cos(w), math.cos(a), abs_tol=1e-9)
    assert math.isclose(math.sin(w), math.sin(a), abs_tol=1e-9)
    assert ctrv.wrap_angle(np.array([a]))[0] == pytest.approx(w, abs=1e-12)


def test_dropout_loses_the_stated_fraction():
    out = _stream(noise.Dropout(0.2), 2, n=20000)
    lost = np.mean([m is None for m in out])
    assert abs(lost - 0.2) < 4 * math.sqrt(0.2 * 0.8 / 20000)


def test_latency_delivers_old_frames_with_their_age():
    model = noise.Latency(2)
    model.reset(np.random.default_rng(0))
    poses = [np.array([k, 0.0, 0.0]) for k in range(6)]
    out = [model(p) for p in poses]
    assert out[0] is None and out[1] is None
    for k in range(2, 6):
        assert out[k].delay_cycles == 2 and out[k].z[0] == k - 2
    model.reset(np.random.default_rng(0))           # reset empties the queue
    assert model(poses[5]) is None


def test_outliers_jump_by_the_given_size():
    model = noise.Outliers(0.1, jump_xy_m=1.5, jump_theta_rad=0.4)
    out = _stream(model, 3, n=20000)
    jumps = np.array([np.hypot(*(m.z[:2] - POSE[:2])) for m in out])
    moved = jumps > 1e-9
    assert abs(moved.mean() - 0.1) < 4 * math.sqrt(0.1 * 0.9 / 20000)
    np.testing.assert_allclose(jumps[moved], 1.5)
    dth = np.array([ctrv.wrap_angle(m.z[2] - POSE[2]) for m in out])[moved]
    np.testing.assert_allclose(np.abs(dth), 0.4)


def test_models_compose_left_to_right():
    model = noise.compose(noise.GaussianPose(0.05, 0.05), noise.Dropout(0.2), noise.Latency(2))
    out = _stream(model, 4, n=5000)
    assert out[0] is None and out[1] is None
    delivered = [m for m in out if m is not None]
    assert all(m.delay_cycles == 2 for m in delivered)
    assert abs(len(delivered) / 4998 - 0.8) < 0.03
    np.testing.assert_allclose(model.covariance(), noise.GaussianPose(0.05, 0.05).covariance())
    assert model.delay_cycles == 2
    # Nested compositions flatten.
    assert len(noise.compose(model, noise.Outliers(0.1, 1.0)).stages) == 4


@pytest.mark.parametrize("kind", [np.random.RandomState, np.random.default_rng])
def test_the_same_seed_gives_the_same_measurements_bit_for_bit(kind):
    def make():
        return noise.compose(noise.GaussianPose(0.05, 0.05), noise.Outliers(0.05, 1.0, 0.3),
                             noise.Dropout(0.2), noise.Latency(1))
    a, b, c = _stream(make(), 7, kind=kind), _stream(make(), 7, kind=kind), _stream(make(), 8, kind=kind)
    assert _same(a, b)
    assert not _same(a, c)


def test_a_deep_copy_is_independent():
    model = noise.compose(noise.GaussianPose(0.05, 0.05), noise.Latency(2))
    twin = copy.deepcopy(model)
    model.reset(np.random.RandomState(5))
    twin.reset(np.random.RandomState(5))
    a = [model(POSE) for _ in range(10)]
    b = [twin(POSE) for _ in range(10)]
    assert _same(a, b)
    twin.reset(np.random.RandomState(6))           # resetting one leaves the other alone
    assert model(POSE).delay_cycles == 2


def test_all_randomness_comes_from_the_given_generator():
    model = noise.GaussianPose(0.05, 0.05)
    with pytest.raises(RuntimeError, match="reset"):
        model(POSE)
    with pytest.raises(TypeError, match="random_state"):
        model.reset(None)
    np.random.seed(0)
    a = _stream(model, 9, n=5)
    np.random.seed(1)                                 # the global state plays no part
    assert _same(a, _stream(model, 9, n=5))


@pytest.mark.parametrize("build, name", [
    (lambda: noise.GaussianPose(-0.1, 0.1), "sigma_xy"),
    (lambda: noise.GaussianPose(0.1, float("nan")), "sigma_theta"),
    (lambda: noise.GaussianPose(float("inf"), 0.1), "sigma_xy"),
    (lambda: noise.Dropout(1.2), "p"),
    (lambda: noise.Dropout(float("nan")), "p"),
    (lambda: noise.Outliers(-0.1, 1.0), "p"),
    (lambda: noise.Outliers(0.1, -1.0), "jump_xy_m"),
    (lambda: noise.Latency(-1), "n_cycles"),
    (lambda: noise.Latency(1.5), "n_cycles"),
])
def test_bad_parameters_raise_naming_them(build, name):
    with pytest.raises(ValueError, match=name):
        build()


def test_a_bad_pose_raises_naming_it():
    model = noise.Exact()
    with pytest.raises(ValueError, match="true_pose"):
        model(np.array([1.0, 2.0]))
    with pytest.raises(ValueError, match="true_pose"):
        model(np.array([1.0, np.nan, 0.0]))
