"""The batch filters (estimation.batch_filters): every row gives the numbers of the single-track
filter of estimation.filters (filterpy's) on seeded tracks of E and of the ball, a batch of one
gives those of the same row among sixteen, divergence is per row, and bad input is refused."""

import math
import warnings

import numpy as np
import pytest

from estimation import ball, batch_filters, ctrv, filters, noise
from estimation.filters import FilterDivergedWarning

DT = 0.1
TOLERANCE = 1e-9
ASSUMED = noise.GaussianPose(0.04, 0.04)
DECELERATION_MPS2 = 2.0      # the game's rolling deceleration
ROWS, CYCLES = 16, 150
# Ten rows start at once, six late; row 3 starts a new track mid-way.
START_CYCLE = [0] * 10 + [5, 20, 37, 60, 90, 120]
RESET_AGAIN = {3: 75}


def _kwargs(name, **extra):
    kwargs = dict(dt=DT, measurement_noise=ASSUMED, **extra)
    if name == "ball":
        kwargs.setdefault("deceleration_mps2", DECELERATION_MPS2)
    return kwargs


def _e_track(rng, cycles):
    """E-like poses (cycles, 3) and measurements (cycles, 3): about 1 m/s, a turn rate in
    [-1.4, 1.4] rad/s held 1-2 s, starting near the +-pi seam; pose noise of 0.03-0.05 m, rad."""
    sigma_xy, sigma_theta = rng.uniform(0.03, 0.05, 2)
    pose = np.array([*rng.uniform(-3.0, 3.0, 2), rng.choice([-1, 1]) * rng.uniform(2.6, math.pi)])
    speed = rng.uniform(0.8, 1.2)
    truth, z = np.empty((cycles, 3)), np.empty((cycles, 3))
    held = 0
    for t in range(cycles):
        if held == 0:
            omega, held = rng.uniform(-1.4, 1.4), int(rng.integers(10, 21))
        held -= 1
        truth[t] = pose
        z[t, :2] = pose[:2] + sigma_xy * rng.standard_normal(2)
        z[t, 2] = ctrv.wrap_angle(pose[2] + sigma_theta * rng.standard_normal())
        pose = ctrv.fx(np.array([*pose, speed, omega]), DT)[:3]
    return truth, z


def _ball_track(rng, cycles):
    """A ball rolled at 1-5 m/s that slows at the game's deceleration and stops: measured
    positions (cycles, 2) with noise of 0.03-0.05 m, and the true velocities (cycles, 2)."""
    sigma = rng.uniform(0.03, 0.05)
    heading, speed = rng.uniform(-math.pi, math.pi), rng.uniform(1.0, 5.0)
    state = np.array([*rng.uniform(-3.0, 3.0, 2), speed * math.cos(heading),
                      speed * math.sin(heading)])
    z, v = np.empty((cycles, 2)), np.empty((cycles, 2))
    for t in range(cycles):
        z[t], v[t] = state[:2] + sigma * rng.standard_normal(2), state[2:]
        state = ball.fx(state, DT, DECELERATION_MPS2)
    return z, v


def _measurements(name, seed, rows=ROWS, cycles=CYCLES):
    """z (cycles, rows, dim_z), fresh (cycles, rows) with about 10 % dropouts, and for the ball
    the true velocities (cycles, rows, 2) (else None)."""
    rng = np.random.default_rng(seed)
    if name == "ball":
        tracks = [_ball_track(rng, cycles) for _ in range(rows)]
        velocity = np.stack([t[1] for t in tracks], axis=1)
    else:
        tracks = [_e_track(rng, cycles) for _ in range(rows)]
        velocity = None
    z = np.stack([t[1] for t in tracks], axis=1)
    fresh = rng.random((cycles, rows)) > 0.1
    return z, fresh, velocity


def _starts(t, rows=ROWS):
    return [k for k in range(rows) if START_CYCLE[k] == t or RESET_AGAIN.get(k) == t]


def _differences(name, batch, k, single, estimate):
    """Largest absolute differences of row k from the single filter: mean (heading wrapped),
    cov and, for the IMM, mode probabilities."""
    d = batch.mean[k] - estimate.mean
    if name != "ball":
        d[ctrv.THETA] = ctrv.wrap_angle(d[ctrv.THETA])
    out = [np.abs(d).max(), np.abs(batch.cov[k] - estimate.cov).max()]
    if name == "ctrv_imm":
        out.append(np.abs(batch.mode_probabilities[k] - single.mode_probabilities).max())
    return out


def _side_by_side(name, seed, prior_rows=(), **extra):
    """Runs a batch of ROWS and one single filter per row over the same measurements; gives the
    largest differences seen, over every tracking row and cycle."""
    z, fresh, velocity = _measurements(name, seed)
    batch = batch_filters.make_batch(name, ROWS, **_kwargs(name, **extra))
    singles = [filters.make(name, **_kwargs(name, **extra)) for _ in range(ROWS)]
    estimates = [None] * ROWS
    worst = np.zeros(3)
    for t in range(CYCLES):
        batch.update(z[t], fresh[t])
        starting = _starts(t)
        for k in range(ROWS):
            if k in starting:
                known = {"velocity_mps": velocity[t, k]} if k in prior_rows else {}
                estimates[k] = singles[k].reset(z[t, k], **known)
            elif estimates[k] is not None:
                estimates[k] = singles[k].update(z[t, k] if fresh[t, k] else None)
        with_prior = [k for k in starting if k in prior_rows]
        without = [k for k in starting if k not in prior_rows]
        if with_prior:
            means = batch.reset_rows(with_prior, z[t, with_prior],
                                     velocity_mps=velocity[t, with_prior])
            np.testing.assert_array_equal(means, [estimates[k].mean for k in with_prior])
        if without:
            means = batch.reset_rows(without, z[t, without])
            np.testing.assert_array_equal(means, [estimates[k].mean for k in without])
        for k in range(ROWS):
            if estimates[k] is None:       # not started: left alone
                assert not batch.tracking[k] and np.isnan(batch.mean[k]).all()
                continue
            assert batch.tracking[k] and not batch.diverged[k]
            d = _differences(name, batch, k, singles[k], estimates[k])
            worst[:len(d)] = np.maximum(worst[:len(d)], d)
    return worst


def test_the_tracks_are_as_described():
    rng = np.random.default_rng(11)
    truth = np.stack([_e_track(rng, CYCLES)[0] for _ in range(ROWS)])
    jumps = np.abs(np.diff(truth[:, :, 2], axis=1)) > math.pi
    assert jumps.any(axis=1).sum() >= 4          # headings cross the +-pi seam
    _, fresh, _ = _measurements("ctrv_imm", 11)
    assert 0.07 < 1.0 - fresh.mean() < 0.13      # about 10 % dropouts
    z, _, v = _measurements("ball", 12)
    assert (np.abs(v[-1]) == 0).all() and (np.hypot(v[0, :, 0], v[0, :, 1]) > 1).all()


@pytest.mark.parametrize("name", ["ctrv_ukf", "ctrv_imm"])
def test_each_row_is_the_single_filter(name):
    worst = _side_by_side(name, 11)
    assert (worst <= TOLERANCE).all(), worst


def test_each_row_is_the_single_ball_filter_with_and_without_a_velocity_prior():
    worst = _side_by_side("ball", 12, prior_rows=range(0, ROWS, 2))
    assert (worst <= TOLERANCE).all(), worst


def test_other_parameters_and_three_models_are_the_single_filters():
    imm = dict(sigma_turn_accel_rad_s2=(0.03, 0.5, 2.0), initial_mode_probabilities=(0.5, 0.3, 0.2),
               transition_matrix=((0.96, 0.02, 0.02), (0.1, 0.8, 0.1), (0.3, 0.1, 0.6)),
               sigma_accel_mps2=0.8, initial_speed_mps=1.0)
    z, fresh, _ = _measurements("ctrv_imm", 17, rows=4, cycles=60)
    for name, extra in (("ctrv_imm", imm), ("ctrv_ukf", dict(sigma_turn_accel_rad_s2=1.0))):
        batch = batch_filters.make_batch(name, 4, **_kwargs(name, **extra))
        singles = [filters.make(name, **_kwargs(name, **extra)) for _ in range(4)]
        batch.reset_rows([0, 1, 2, 3], z[0])
        estimates = [f.reset(z[0, k]) for k, f in enumerate(singles)]
        for t in range(1, 60):
            batch.update(z[t], fresh[t])
            for k, f in enumerate(singles):
                estimates[k] = f.update(z[t, k] if fresh[t, k] else None)
                assert max(_differences(name, batch, k, f, estimates[k])) <= TOLERANCE
    assert batch_filters.make_batch("ctrv_imm", 2, **_kwargs("ctrv_imm", **imm)).n_models == 3


@pytest.mark.parametrize("name", batch_filters.BATCH_NAMES)
def test_a_batch_of_one_is_bit_for_bit_the_same_row_of_sixteen(name):
    z, fresh, velocity = _measurements(name, 21, cycles=60)
    k = 6
    many = batch_filters.make_batch(name, ROWS, **_kwargs(name))
    one = batch_filters.make_batch(name, 1, **_kwargs(name))
    known = {} if velocity is None else {"velocity_mps": velocity[0]}
    many.reset_rows(np.arange(ROWS), z[0], **known)
    one.reset_rows([0], z[0, [k]], **{key: v[[k]] for key, v in known.items()})
    for t in range(1, 60):
        many.update(z[t], fresh[t])
        one.update(z[t, [k]], fresh[t, [k]])
        np.testing.assert_array_equal(one.mean[0], many.mean[k])
        np.testing.assert_array_equal(one.cov[0], many.cov[k])
        if name == "ctrv_imm":
            np.testing.assert_array_equal(one.mode_probabilities[0], many.mode_probabilities[k])


@pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")   # the single's
@pytest.mark.parametrize("name", batch_filters.BATCH_NAMES)
def test_a_row_that_diverges_is_the_single_filter_that_diverges(name):
    z, fresh, _ = _measurements(name, 23, rows=4, cycles=40)
    fresh[:] = True
    fresh[21, 2] = False                       # the broken row waits out a dropout first
    batch = batch_filters.make_batch(name, 4, **_kwargs(name))
    single = filters.make(name, **_kwargs(name))
    batch.reset_rows(range(4), z[0])
    single.reset(z[0, 2])
    for t in range(1, 40):
        if t == 20:                            # break row 2: P not positive definite
            batch._state["P"][2] = -np.eye(batch.dim_x)
            for kf in single.models if name == "ctrv_imm" else [single.kf]:
                kf.P = -np.eye(batch.dim_x)
            before = batch.mean
            with pytest.warns(FilterDivergedWarning, match=r"rows \[2\] diverged"):
                batch.update(z[t], fresh[t])
            with pytest.warns(FilterDivergedWarning):
                estimate = single.update(z[t, 2])
            assert estimate.diverged and batch.diverged.tolist() == [False, False, True, False]
            np.testing.assert_array_equal(batch.mean[2], before[2])   # its last good estimate
            assert batch.divergences.tolist() == [0, 0, 1, 0]
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            batch.update(z[t], fresh[t])
            estimate = single.update(z[t, 2] if fresh[t, 2] else None)
        assert batch.diverged[2] == estimate.diverged == (t == 21)
        assert max(_differences(name, batch, 2, single, estimate)) <= TOLERANCE
    assert np.isfinite(batch.mean).all() and not batch.diverged.any()


def test_the_fast_wrap_is_ctrv_s_to_the_bit():
    rng = np.random.default_rng(5)
    a = rng.uniform(-20.0, 20.0, 2000) * rng.choice([1.0, 1e-12, 1e6], 2000)
    seam = [math.pi, -math.pi, math.nextafter(math.pi, 0), -math.nextafter(math.pi, 0), 0.0,
            -0.0, -1e-17, 1e-300, 3 * math.pi, -3 * math.pi, 2 * math.pi]
    a = np.r_[a, seam]
    np.testing.assert_array_equal(batch_filters._wrap(a), ctrv.wrap_angle(a))
    np.testing.assert_array_equal(batch_filters._wrap(a.reshape(-1, 1)[::2]),
                                  ctrv.wrap_angle(a[::2]).reshape(-1, 1))


def test_make_batch_knows_its_names_and_refuses_others():
    assert batch_filters.BATCH_NAMES == ("ctrv_ukf", "ctrv_imm", "ball")
    with pytest.raises(ValueError, match="unknown filter 'kalman9000'; valid names: ctrv_ukf"):
        batch_filters.make_batch("kalman9000", 4, dt=DT, measurement_noise=ASSUMED)
    with pytest.raises(ValueError, match="single-track filter: filters.make"):
        batch_filters.make_batch("ctrv_ekf", 4, dt=DT, measurement_noise=ASSUMED)
    # The single filter's checks of its parameters are the batch's.
    with pytest.raises(ValueError, match="sigma_accel_mps2"):
        batch_filters.make_batch("ctrv_imm", 4, dt=DT, measurement_noise=ASSUMED,
                                 sigma_accel_mps2=-1.0)
    with pytest.raises(TypeError):
        batch_filters.make_batch("ball", 4, dt=DT, measurement_noise=ASSUMED)


@pytest.mark.parametrize("n", [0, -3, 2.0, True, "4", None])
def test_n_must_be_an_int_of_one_or_more(n):
    with pytest.raises(ValueError, match="n must be an integer >= 1"):
        batch_filters.BatchCtrvUKF(n, DT, ASSUMED)


@pytest.mark.parametrize("rows, match", [
    ([4], r"rows must lie in \[0, 4\)"), ([-1], r"rows must lie in \[0, 4\)"),
    ([1, 1], "rows must be distinct"), ([0.0, 1.0], "rows must be a 1-D sequence"),
    ([[0, 1]], "rows must be a 1-D sequence"), (np.array([True, False]), "rows must be a 1-D"),
])
def test_reset_rows_refuses_bad_rows(rows, match):
    f = batch_filters.BatchCtrvIMM(4, DT, ASSUMED)
    with pytest.raises(ValueError, match=match):
        f.reset_rows(rows, np.zeros((len(np.ravel(rows)), 3)))


def test_reset_rows_refuses_bad_measurements_and_velocities():
    f = batch_filters.BatchCtrvIMM(4, DT, ASSUMED)
    with pytest.raises(ValueError, match=r"z0 must have shape \(2, 3\)"):
        f.reset_rows([0, 1], np.zeros((2, 2)))
    with pytest.raises(ValueError, match="z0 must be finite"):
        f.reset_rows([0, 1], [[0, 0, 0], [0, np.nan, 0]])
    b = batch_filters.BatchBallFilter(4, DT, ASSUMED, DECELERATION_MPS2)
    with pytest.raises(ValueError, match=r"z0 must have shape \(1, 2\)"):
        b.reset_rows([0], np.zeros((1, 3)))
    with pytest.raises(ValueError, match=r"velocity_mps must have shape \(1, 2\)"):
        b.reset_rows([0], np.zeros((1, 2)), velocity_mps=np.zeros(2))
    with pytest.raises(ValueError, match="velocity_mps must be finite"):
        b.reset_rows([0], np.zeros((1, 2)), velocity_mps=[[np.inf, 0.0]])
    assert not f.tracking.any() and not b.tracking.any()
    assert f.reset_rows([], np.zeros((0, 3))).shape == (0, 5)


def test_update_refuses_bad_measurements_and_fresh_masks():
    f = batch_filters.BatchCtrvUKF(3, DT, ASSUMED)
    f.reset_rows([0, 1], np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"z must have shape \(3, 3\)"):
        f.update(np.zeros((2, 3)), np.ones(3, dtype=bool))
    with pytest.raises(ValueError, match=r"fresh must be \(3,\) booleans"):
        f.update(np.zeros((3, 3)), np.ones(2, dtype=bool))
    with pytest.raises(ValueError, match=r"fresh must be \(3,\) booleans"):
        f.update(np.zeros((3, 3)), np.ones(3))
    z = np.zeros((3, 3))
    z[1, 0] = np.nan
    with pytest.raises(ValueError, match=r"z must be finite on the rows where fresh is True; "
                                         r"rows \[1\]"):
        f.update(z, np.ones(3, dtype=bool))
    # NaN where nothing is measured, or on a row not tracking, is no measurement: taken.
    f.update(z, np.array([True, False, True]))
    z[1, 0], z[2, 0] = 0.0, np.nan
    f.update(z, np.ones(3, dtype=bool))
    assert np.isfinite(f.mean[:2]).all() and np.isnan(f.mean[2]).all()

