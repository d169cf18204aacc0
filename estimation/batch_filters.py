"""Filters over N tracks at once: the CTRV UKF, the CTRV IMM and the ball filter of
`estimation.filters`, one track a row, in whole numpy arrays (no Python loop over the tracks).

    f = make_batch("ctrv_imm", n=32, dt=0.1, measurement_noise=noise.GaussianPose(0.04, 0.04))
    f.reset_rows([0, 5], z0)     # z0 (2, 3): rows 0 and 5 start a track afresh
    f.update(z, fresh)           # z (32, 3), fresh (32,) bool: one control cycle for every row
    f.mean, f.cov                # (32, 5), (32, 5, 5): x m, y m, theta rad, v m/s, omega rad/s
    f.mode_probabilities         # (32, 2), the IMM's
    b = make_batch("ball", n=32, dt=0.1, measurement_noise=..., deceleration_mps2=2.0)
    b.reset_rows(rows, z0, velocity_mps=v0)      # z0, v0 (len(rows), 2); b.mean (32, 4)

Each row is one track, independent of the others, and gives the numbers of the single-track
filter that `filters.make` builds with the same arguments: `reset_rows(rows, z0)` is that
filter's `reset(z0)`, and `update(z, fresh)` its `update(z[k])` on a row k with fresh[k] True
(predict, then update) or its `update(None)` where fresh[k] is False (a dropout: predict only).
A row never reset is left alone (`tracking` False; its mean and cov are NaN). The batch
filters take the parameters, and the checks of them, of a single-track filter they build
(`single`): the same keyword arguments are taken, history_cycles included (it has no use here).

Measurements of the current cycle only: latency (delay_cycles > 0) and the history that lets a
single-track filter take a late measurement are not here. A caller with latency uses the
single-track filters of `estimation.filters`.

Divergence, as HistoryFilter handles it, per row: where a cycle leaves a row's covariance not
positive definite, or anything non-finite, the filter warns (FilterDivergedWarning, naming the
rows), counts it in `divergences` (n,), keeps that row's last good mean, cov (and mode
probabilities), marks it in `diverged` (n,), and re-initialises the row from its next fresh
measurement. The check is a Cholesky factorisation of the stacked covariances each cycle.

Agreement with filterpy, checked by tests/test_batch_filters.py to 1e-9 (absolute; headings
wrapped) every cycle on 16 E-like tracks of 150 cycles with 10 % dropouts, late starts and a
second reset, and on rolling balls with and without a velocity prior. Measured here (numpy 2.4,
OpenBLAS 0.3.31): the CTRV UKF's and the IMM's means, covs and mode probabilities are
bit-identical to the single filters' on every row and cycle (seven seeded batches), since the
arithmetic is filterpy's step by step in its order, and the stacked matrix products, Cholesky
factors, inverses and solves are the same BLAS and LAPACK calls per row as on one matrix. The
ball differs in the last bit now and then (at most 6e-17 m seen): its speed is np.hypot here,
math.hypot there. Another BLAS may sum differently; the tests ask for 1e-9 only. A batch of
one gives the numbers of the same row in a batch of sixteen bit for bit (tested).

Speed of BatchCtrvIMM.update, microseconds per track per cycle (the range of three runs of 200
cycles, best of five each; every row fresh, or 10 % dropouts: the same), measured on a loaded
2-core machine (AMD EPYC, numpy 2.4, OpenBLAS) beside filters.make("ctrv_imm", ...).update on
one track in the same runs:

    =================================  =======  ======  =====  =====
    tracks n                              1        8      32    128
    =================================  =======  ======  =====  =====
    BatchCtrvIMM.update, per track     430-510  65-110  22-25  13-14
    filters.make("ctrv_imm").update    510-580
    =================================  =======  ======  =====  =====

Most of a cycle is numpy's per-call cost on small arrays (some 150 calls a cycle), the six sines
and cosines of the sigma points, and LAPACK's 3 x 3 inverses and Cholesky factors, one per row.
"""

import math
import warnings

import numpy as np

from estimation import ctrv, filters
from estimation.history import Estimate, FilterDivergedWarning

__all__ = ["make_batch", "BATCH_NAMES", "BatchCtrvUKF", "BatchCtrvIMM", "BatchBallFilter",
           "BatchTrack"]

_THETA = ctrv.THETA
_TWO_PI = 2.0 * math.pi
_LOG_TWO_PI = np.log(2.0 * np.pi)

# A dot product over the last axis, the same BLAS dot per row as `a @ b` on two vectors.
if hasattr(np, "vecdot"):
    _dot_last = np.vecdot
else:   # pragma: no cover - numpy < 2: the same sums, perhaps not in BLAS's order
    def _dot_last(a, b):
        return np.einsum("...k,...k->...", a, b)


def _wrap(angle_rad):
    """ctrv.wrap_angle on a float array, in its arithmetic (the same numbers, tested), in
    place on a new array: every cycle wraps a dozen arrays of headings."""
    wrapped = angle_rad + math.pi
    np.mod(wrapped, _TWO_PI, out=wrapped)
    wrapped -= math.pi
    np.subtract(wrapped, _TWO_PI, out=wrapped, where=wrapped >= math.pi)
    return wrapped


def _transpose(a):
    return a.swapaxes(-1, -2)


def _stacked(fn, a, *rest):
    """fn (np.linalg.cholesky, inv, solve) on the stacked matrices a (k, d, d). numpy refuses
    the whole stack when one matrix fails (LinAlgError); then the rows that fail are found one
    by one and give NaN, which marks them diverged, and the others their own numbers."""
    try:
        return fn(a, *rest)
    except np.linalg.LinAlgError:
        pass
    bad = np.zeros(len(a), dtype=bool)
    for k in range(len(a)):      # only after a failure: which rows fail
        try:
            fn(a[k:k + 1], *(r[k:k + 1] for r in rest))
        except np.linalg.LinAlgError:
            bad[k] = True
    a = a.copy()
    a[bad] = np.eye(a.shape[-1])
    out = fn(a, *rest)
    out[bad] = np.nan
    return out


def _check_n(n):
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n must be an integer >= 1 (the number of tracks), got {n!r}")
    return int(n)


# -- the CTRV unscented Kalman filter, on stacked rows ------------------------------------------
class _CtrvUnscented:
    """The arithmetic of `filters._CtrvUKF` (filterpy's UKF with the CTRV model functions) on
    B stacked states x (B, 5) and covariances P (B, 5, 5), each row one filter. sigmas_turn:
    the turn acceleration noise of each of K models, (rad/s²)/sqrt(Hz); a stack of B = b K rows
    holds b tracks of K models each (row r has model r mod K)."""

    def __init__(self, single_ukf, dt, sigma_accel_mps2, sigmas_turn):
        points = single_ukf.points_fn
        n = points.n
        self.dt = dt
        self.Wm, self.Wc = single_ukf.Wm.copy(), single_ukf.Wc.copy()
        # _CtrvSigmaPoints' scale of P, lambda + n, in its own arithmetic.
        self.lambda_plus_n = (points.alpha ** 2 * (n + points.kappa) - n) + n
        self.R = single_ukf.R.copy()
        # ctrv.process_noise: Q = L L' with L[0, 0] = sa a cos(theta), L[1, 0] = sa a sin(theta)
        # and L[3, 0] = sa b; each entry that varies with the heading is one product of those,
        # the others are constants, taken here from ctrv itself.
        L = ctrv.process_noise_factor(np.zeros(n), dt, sigma_accel_mps2, sigmas_turn[0])
        self.sa_a, self.sa_b = float(L[0, 0]), float(L[3, 0])
        self.Q_const = np.array([ctrv.process_noise(np.zeros(n), dt, sigma_accel_mps2, s)
                                 for s in sigmas_turn])
        for i, j in ((0, 0), (0, 1), (1, 1), (0, 3), (1, 3)):
            self.Q_const[:, i, j] = self.Q_const[:, j, i] = 0.0
        self.n_models = len(sigmas_turn)

    def process_noise(self, x):
        """Q (B, 5, 5) at the states x (B, 5)."""
        B = len(x)
        Q = np.tile(self.Q_const, (B // self.n_models, 1, 1))
        theta = x[:, _THETA]
        l0, l1 = self.sa_a * np.cos(theta), self.sa_a * np.sin(theta)
        Q[:, 0, 0] = l0 * l0
        Q[:, 0, 1] = Q[:, 1, 0] = l0 * l1
        Q[:, 1, 1] = l1 * l1
        Q[:, 0, 3] = Q[:, 3, 0] = l0 * self.sa_b
        Q[:, 1, 3] = Q[:, 3, 1] = l1 * self.sa_b
        return Q

    def sigma_points(self, x, P):
        """filterpy's scaled sigma points (B, 11, 5) about x (B, 5), P (B, 5, 5), rows of the
        upper Cholesky factor of (lambda + n) P, headings wrapped."""
        n = x.shape[1]
        U = _transpose(_stacked(np.linalg.cholesky, self.lambda_plus_n * P))
        sigmas = np.empty((len(x), 2 * n + 1, n))
        sigmas[:, 0] = x
        np.add(x[:, None, :], U, out=sigmas[:, 1:n + 1])       # x - (-U[k]), as filterpy
        np.subtract(x[:, None, :], U, out=sigmas[:, n + 1:])
        sigmas[:, 1:, _THETA] = _wrap(sigmas[:, 1:, _THETA])
        return sigmas

    def fx(self, s):
        """ctrv.fx on the states s (..., 5): the arc, or the chord at the mid heading where the
        turn rate is within ctrv's straight-line threshold."""
        dt = self.dt
        px, py, th, v, w = (s[..., i] for i in range(5))
        th1 = th + w * dt
        out = np.empty_like(s)
        r = v / w
        out[..., 0] = px + r * (np.sin(th1) - np.sin(th))
        out[..., 1] = py + r * (np.cos(th) - np.cos(th1))
        straight = ~(np.abs(w) > ctrv._STRAIGHT_OMEGA_RAD_S)
        if straight.any():
            mid = th[straight] + 0.5 * w[straight] * dt
            step = v[straight] * dt
            out[..., 0][straight] = px[straight] + step * np.cos(mid)
            out[..., 1][straight] = py[straight] + step * np.sin(mid)
        out[..., 2] = _wrap(th1)
        out[..., 3] = v
        out[..., 4] = w
        return out

    def predict(self, x, P):
        """`_CtrvUKF.predict` on every row: gives the prior x (B, 5), P (B, 5, 5)."""
        Q = self.process_noise(x)
        sigmas = self.fx(self.sigma_points(x, P))
        # ctrv.unscented_transform: the mean with the heading on the circle, then the
        # covariance of the heading-wrapped residuals.
        x = np.matmul(self.Wm, sigmas)
        theta = sigmas[..., _THETA]
        x[:, _THETA] = np.arctan2(_dot_last(np.sin(theta), self.Wm),
                                  _dot_last(np.cos(theta), self.Wm))
        y = sigmas - x[:, None, :]
        y[..., _THETA] = _wrap(y[..., _THETA])
        P = np.matmul(_transpose(y * self.Wc[:, None]), y)
        P += Q
        return x, 0.5 * (P + _transpose(P))

    def update(self, x, P, z):
        """`_CtrvUKF.update` (the closed-form unscented update of the linear pose measurement)
        with z (B, 3): gives x, P (not yet symmetrised), the innovation y (B, 3) and its
        covariance S (B, 3, 3)."""
        m = ctrv.MEASUREMENT_DIM
        S = P[:, :m, :m] + self.R
        K = np.matmul(P[:, :, :m], _stacked(np.linalg.inv, S))
        y = z - x[:, :m]
        y[:, _THETA] = _wrap(y[:, _THETA])
        x = x + np.matmul(K, y[..., None])[..., 0]
        x[:, _THETA] = _wrap(x[:, _THETA])
        P = P - np.matmul(K, np.matmul(S, _transpose(K)))
        return x, P, y, S


def _log_density(y, S):
    """log N(y; 0, S) per row, y (B, d), S (B, d, d): `filters._gaussian_log_density`."""
    L = _stacked(np.linalg.cholesky, S)
    w = _stacked(np.linalg.solve, L, y[..., None])[..., 0]
    log_diag = np.log(np.diagonal(L, axis1=-2, axis2=-1)).sum(axis=-1)
    return -0.5 * (_dot_last(w, w) + y.shape[-1] * _LOG_TWO_PI) - log_diag


# -- the rows, their start, their cycle and their divergence -------------------------------------
class _BatchFilter:
    """What the batch filters share. A subclass gives `_init(rows, z)` and
    `_step(state, z, fresh)`, each giving (state, read-outs) as dicts of arrays whose first
    axis is the row; the read-outs hold "mean" and "cov" (and what else it reads out)."""

    dim_z = 3

    def __init__(self, n, single, kwargs=None):
        self.n = _check_n(n)
        self.single = single
        self.dt = single.dt
        # What makes two batches compute alike: their class, dt, assumed measurement noise and
        # keyword arguments (a track moves only between batches of one config).
        self.config = (type(self).__name__, single.dt, single.R.tobytes(),
                       repr(sorted((kwargs or {}).items())))
        self._tracking = np.zeros(self.n, dtype=bool)
        self._diverged = np.zeros(self.n, dtype=bool)
        self._divergences = np.zeros(self.n, dtype=int)

    # -- read-outs --------------------------------------------------------------------------
    @property
    def mean(self):
        """The estimates of this cycle (n, dim_x), as the single filter's Estimate.mean; NaN on
        rows never reset."""
        return self._readouts["mean"].copy()

    @property
    def cov(self):
        """Their covariances (n, dim_x, dim_x), as Estimate.cov; NaN on rows never reset."""
        return self._readouts["cov"].copy()

    @property
    def tracking(self):
        """(n,) bool: the rows that have been reset (they run every update)."""
        return self._tracking.copy()

    @property
    def diverged(self):
        """(n,) bool: the rows waiting for a fresh measurement to re-initialise."""
        return self._diverged.copy()

    @property
    def divergences(self):
        """(n,) int: how many times each row has diverged."""
        return self._divergences.copy()

    # -- public -----------------------------------------------------------------------------
    def reset_rows(self, rows, z0):
        """Starts the tracks of rows (ints in [0, n), distinct) afresh from the measurements z0
        (len(rows), dim_z), as the single filter's reset(z0) does; gives their means
        (len(rows), dim_x)."""
        rows = self._check_rows(rows)
        z0 = self._check_measurements("z0", z0, len(rows), "one measurement per row in rows")
        self._start(rows, z0)
        return self._readouts["mean"][rows].copy()

    def update(self, z, fresh):
        """Runs one control cycle on every tracking row: a row with fresh True predicts dt and
        uses its measurement z[k] (dim_z,), one with fresh False only predicts (a dropout).
        z (n, dim_z) need be finite only on fresh tracking rows. Gives the means (n, dim_x)."""
        z, fresh = self._cycle_inputs(z, fresh, self.n, "one per row")
        self._run(np.arange(self.n), z, fresh, every_row=True)
        return self._readouts["mean"].copy()

    def update_rows(self, rows, z, fresh):
        """`update` for the listed rows only (ints in [0, n), distinct), the others left as
        they are: z (len(rows), dim_z), fresh (len(rows),) bool. Gives their means
        (len(rows), dim_x)."""
        rows = self._check_rows(rows)
        z, fresh = self._cycle_inputs(z, fresh, rows.size, "one per row in rows")
        self._run(rows, z, fresh)
        return self._readouts["mean"][rows].copy()

    def _cycle_inputs(self, z, fresh, k, what):
        fresh = np.asarray(fresh)
        if fresh.dtype != bool or fresh.shape != (k,):
            raise ValueError(f"fresh must be ({k},) booleans, {what}, got {fresh.dtype} of "
                             f"shape {fresh.shape}")
        z = np.asarray(z, dtype=float)
        if z.shape != (k, self.dim_z):
            raise ValueError(f"z must have shape ({k}, {self.dim_z}), one measurement {what[4:]}, "
                             f"got {z.shape}")
        return z, fresh

    def _run(self, rows, z, fresh, every_row=False):
        """One cycle of `rows` (of which z and fresh are the rows'), as `update` says."""
        tracking = self._tracking[rows]
        used = fresh & tracking
        finite = np.isfinite(z).all(axis=1)
        if not finite[used].all():
            raise ValueError("z must be finite on the rows where fresh is True; rows "
                             f"{rows[used & ~finite].tolist()} are not")
        restart = used & self._diverged[rows]
        active = tracking & ~self._diverged[rows]
        with np.errstate(all="ignore"):     # a diverging row's NaN is caught per row
            if every_row and active.all():
                self._cycle(None, z, fresh)
            elif active.any():
                self._cycle(rows[active], z[active], fresh[active])
            if restart.any():
                self._start(rows[restart], z[restart])

    def row_estimate(self, row):
        """Row `row`'s Estimate (mean, cov copied; diverged), as the single filter's."""
        return Estimate(self._readouts["mean"][row].copy(), self._readouts["cov"][row].copy(),
                        diverged=bool(self._diverged[row]))

    # -- inside -----------------------------------------------------------------------------
    def _check_rows(self, rows):
        rows = np.asarray(rows)
        if rows.size == 0:
            return np.zeros(0, dtype=int)
        if rows.ndim != 1 or rows.dtype == bool or not np.issubdtype(rows.dtype, np.integer):
            raise ValueError(f"rows must be a 1-D sequence of row indices (ints), got "
                             f"{rows.dtype} of shape {rows.shape}")
        if rows.min() < 0 or rows.max() >= self.n:
            raise ValueError(f"rows must lie in [0, {self.n}), got {rows.tolist()}")
        if np.unique(rows).size != rows.size:
            raise ValueError(f"rows must be distinct, got {rows.tolist()}")
        return rows.astype(int)

    def _check_measurements(self, name, z, k, what):
        z = np.asarray(z, dtype=float)
        if z.shape != (k, self.dim_z):
            raise ValueError(f"{name} must have shape ({k}, {self.dim_z}), {what}, got {z.shape}")
        if not np.isfinite(z).all():
            raise ValueError(f"{name} must be finite, got {z.tolist()}")
        return z

    def _start(self, rows, z):
        state, readouts = self._init(rows, z)
        for key, value in state.items():
            self._state[key][rows] = value
        for key, value in readouts.items():
            self._readouts[key][rows] = value
        self._tracking[rows] = True
        self._diverged[rows] = False

    def _cycle(self, rows, z, fresh):
        # rows None: every row.
        if rows is None:
            state = self._state
        else:
            state = {key: value[rows] for key, value in self._state.items()}
        state, readouts = self._step(state, z, fresh)
        factor = _stacked(np.linalg.cholesky, readouts["cov"])
        good = (np.isfinite(readouts["mean"]).all(axis=1)
                & np.isfinite(factor).all(axis=(1, 2)))
        if rows is None and good.all():
            self._state, self._readouts = state, readouts
            return
        all_rows = np.arange(self.n) if rows is None else rows
        keep = all_rows[good]
        for key, value in state.items():
            self._state[key][keep] = value[good]
        for key, value in readouts.items():
            self._readouts[key][keep] = value[good]
        lost = all_rows[~good]
        if lost.size:
            self._diverged[lost] = True
            self._divergences[lost] += 1
            warnings.warn(f"{type(self).__name__}: rows {lost.tolist()} diverged (covariance not "
                          "positive definite, or not finite); they keep their last estimate and "
                          "re-initialise from their next measurement", FilterDivergedWarning,
                          stacklevel=3)

    def _empty(self, state, readouts):
        # Rows never reset: a harmless state (they are not run), NaN read-outs.
        self._state = state
        self._readouts = {key: np.full((self.n,) + shape, np.nan)
                          for key, shape in readouts.items()}


class _BatchCtrv(_BatchFilter):
    """What the batch CTRV filters share: the single filter's initial state."""

    dim_x = ctrv.STATE_DIM

    def _initial_mean(self, z):
        x = np.empty((len(z), self.dim_x))
        x[:, :2] = z[:, :2]
        x[:, _THETA] = _wrap(z[:, _THETA])
        x[:, 3] = self.single.initial_speed_mps
        x[:, 4] = 0.0
        return x


class BatchCtrvUKF(_BatchCtrv):
    """filters.CtrvUKF over n tracks: the CTRV unscented Kalman filter, state (x m, y m,
    theta rad, v m/s, omega rad/s), one track a row. dt (s), measurement_noise and the keyword
    arguments are CtrvUKF's (see there)."""

    def __init__(self, n, dt, measurement_noise, **kwargs):
        super().__init__(n, filters.CtrvUKF(dt, measurement_noise, **kwargs), kwargs)
        s = self.single
        self._ukf = _CtrvUnscented(s.kf, s.dt, s.sigma_accel_mps2, (s.sigma_turn_accel_rad_s2,))
        d = self.dim_x
        self._empty({"x": np.zeros((self.n, d)), "P": np.tile(s.initial_cov, (self.n, 1, 1))},
                    {"mean": (d,), "cov": (d, d)})

    def _init(self, rows, z):
        x = self._initial_mean(z)
        P = np.tile(self.single.initial_cov, (len(rows), 1, 1))
        return {"x": x, "P": P}, {"mean": x.copy(), "cov": P.copy()}

    def _step(self, state, z, fresh):
        x, P = self._ukf.predict(state["x"], state["P"])
        if fresh.any():
            rows = slice(None) if fresh.all() else np.flatnonzero(fresh)
            xu, Pu, _, _ = self._ukf.update(x[rows], P[rows], z[rows])
            x[rows], P[rows] = xu, 0.5 * (Pu + _transpose(Pu))
        return {"x": x, "P": P}, {"mean": x.copy(), "cov": P.copy()}


class BatchCtrvIMM(_BatchCtrv):
    """filters.CtrvIMM over n tracks: the interacting multiple model filter over CTRV UKFs (two
    by default) with filterpy's mixing, weighing the models by their log-likelihoods
    (`filters._LogLikelihoodIMM`), headings aligned before each mixing and wrapped after, and
    the Markov step of the mode probabilities on a dropout, as CtrvIMM. dt (s),
    measurement_noise and the keyword arguments are CtrvIMM's (see there).
    `mode_probabilities` (n, models) gives each row's as CtrvIMM.mode_probabilities does: those
    of the last measurement used, held over dropouts (the prediction moves on with the Markov
    chain's, as CtrvIMM's estimate does)."""

    def __init__(self, n, dt, measurement_noise, **kwargs):
        super().__init__(n, filters.CtrvIMM(dt, measurement_noise, **kwargs), kwargs)
        s = self.single
        self.n_models = len(s.models)
        self._M = s.M.copy()
        self._ukf = _CtrvUnscented(s.models[0], s.dt, s.sigma_accel_mps2,
                                   s.sigma_turn_accel_rad_s2)
        d, k = self.dim_x, self.n_models
        self._empty({"x": np.zeros((self.n, k, d)),
                     "P": np.tile(s.initial_cov, (self.n, k, 1, 1)),
                     "mu": np.tile(s.mu0, (self.n, 1)), "mu_measured": np.tile(s.mu0, (self.n, 1))},
                    {"mean": (d,), "cov": (d, d), "mode_probabilities": (k,)})

    @property
    def mode_probabilities(self):
        """(n, models): each row's model probabilities (order of sigma_turn_accel_rad_s2) after
        the last measurement it used, as CtrvIMM.mode_probabilities; NaN on rows never reset."""
        return self._readouts["mode_probabilities"].copy()

    def _init(self, rows, z):
        k = len(rows)
        xs = np.repeat(self._initial_mean(z)[:, None, :], self.n_models, axis=1)
        Ps = np.tile(self.single.initial_cov, (k, self.n_models, 1, 1))
        mu = np.tile(self.single.mu0, (k, 1))
        xs, mean, cov = self._mix(xs, Ps, mu)
        return ({"x": xs, "P": Ps, "mu": mu, "mu_measured": mu.copy()},
                {"mean": mean, "cov": cov, "mode_probabilities": mu.copy()})

    def _align_headings(self, xs):
        # CtrvIMM._align_headings: each model's heading within pi of the first model's.
        ref = xs[:, 0, None, _THETA]
        xs[:, 1:, _THETA] = ref + _wrap(xs[:, 1:, _THETA] - ref)

    def _mix(self, xs, Ps, mu, rows=slice(None)):
        """CtrvIMM._mix: gives the models' states xs (b, k, 5), headings aligned and wrapped,
        and the mixture's mean and cov with the mode probabilities mu (b, k) of the rows given
        (all by default; an index array: those only, (len(rows), 5) and (len(rows), 5, 5))."""
        xs = xs.copy()
        self._align_headings(xs)
        mean, cov = self._moments(xs[rows], Ps[rows], mu[rows])
        xs[..., _THETA] = _wrap(xs[..., _THETA])
        return xs, mean, cov

    def _moments(self, xs, Ps, mu):
        # filterpy's _compute_state_estimate, on the aligned headings; then the mean's wrapped.
        k = self.n_models
        x = xs[:, 0] * mu[:, 0, None]
        for j in range(1, k):
            x = x + xs[:, j] * mu[:, j, None]
        P = None
        for j in range(k):
            y = xs[:, j] - x
            term = mu[:, j, None, None] * (y[:, :, None] * y[:, None, :] + Ps[:, j])
            P = term if P is None else P + term
        x[:, _THETA] = _wrap(x[:, _THETA])
        return x, P

    def _predict(self, xs, Ps, mu, rows):
        """CtrvIMM._predict: filterpy's mixing, each model's predict, then the Markov step of
        the mode probabilities; gives xs, Ps, mu and the mixture's mean and cov of the rows
        given (an update replaces the others')."""
        b, k = mu.shape
        cbar = np.matmul(mu[:, None, :], self._M)[:, 0]     # filterpy's dot(mu, M), per row
        omega = (self._M * mu[:, :, None]) / cbar[:, None, :]
        xs = xs.copy()
        self._align_headings(xs)
        # Mixed initial conditions of model i: sum over j of omega[j, i] times model j's.
        x0 = xs[:, 0, None, :] * omega[:, 0, :, None]
        for j in range(1, k):
            x0 = x0 + xs[:, j, None, :] * omega[:, j, :, None]
        P0 = None
        for j in range(k):
            y = xs[:, j, None, :] - x0
            term = omega[:, j, :, None, None] * (y[..., :, None] * y[..., None, :]
                                                 + Ps[:, j, None])
            P0 = term if P0 is None else P0 + term
        x, P = self._ukf.predict(x0.reshape(b * k, -1), P0.reshape(b * k, 5, 5))
        P = P.reshape(b, k, 5, 5)
        xs, mean, cov = self._mix(x.reshape(b, k, -1), P, cbar, rows)
        return xs, P, cbar, mean, cov

    def _update(self, xs, Ps, mu, z):
        """CtrvIMM._update (filterpy's IMM update weighing by log-likelihood) with z (b, 3)."""
        b, k = mu.shape
        x, P, y, S = self._ukf.update(xs.reshape(b * k, -1), Ps.reshape(b * k, 5, 5),
                                      np.repeat(z, k, axis=0))
        log_l = _log_density(y, S).reshape(b, k)
        likelihood = np.exp(log_l - log_l.max(axis=1, keepdims=True))
        mu = mu * likelihood
        mu = mu / mu.sum(axis=1, keepdims=True)
        Ps = (0.5 * (P + _transpose(P))).reshape(b, k, 5, 5)
        xs, mean, cov = self._mix(x.reshape(b, k, -1), Ps, mu)
        return xs, Ps, mu, mean, cov

    def _step(self, state, z, fresh):
        coasting = np.flatnonzero(~fresh)      # their prediction is this cycle's estimate
        xs, Ps, mu, mean, cov = self._predict(state["x"], state["P"], state["mu"], coasting)
        measured = state["mu_measured"]
        if coasting.size < len(fresh):
            rows = slice(None) if coasting.size == 0 else np.flatnonzero(fresh)
            xs[rows], Ps[rows], mu[rows], mean_fresh, cov_fresh = self._update(
                xs[rows], Ps[rows], mu[rows], z[rows])
            if coasting.size == 0:
                mean, cov, measured = mean_fresh, cov_fresh, mu.copy()
            else:
                mean_coasting, cov_coasting = mean, cov
                b, d = len(fresh), self.dim_x
                mean, cov = np.empty((b, d)), np.empty((b, d, d))
                mean[coasting], cov[coasting] = mean_coasting, cov_coasting
                mean[rows], cov[rows] = mean_fresh, cov_fresh
                measured = np.where(fresh[:, None], mu, measured)
        return ({"x": xs, "P": Ps, "mu": mu, "mu_measured": measured},
                {"mean": mean, "cov": cov, "mode_probabilities": measured.copy()})


class BatchBallFilter(_BatchFilter):
    """filters.BallFilter over n tracks: filterpy's KalmanFilter for the rolling ball, state
    (x m, y m, vx m/s, vy m/s), measuring (x, y), the rolling deceleration deceleration_mps2
    (m/s², required) as a known input each cycle. dt (s), measurement_noise and the keyword
    arguments are BallFilter's (see there). `reset_rows(rows, z0, velocity_mps=...)` gives the
    initial velocities (len(rows), 2), m/s; None: at rest, 0 ± initial_speed_sigma_mps. A row
    that diverges re-initialises with the velocity its reset gave."""

    dim_z = 2
    dim_x = 4

    def __init__(self, n, dt, measurement_noise, deceleration_mps2, **kwargs):
        super().__init__(n, filters.BallFilter(dt, measurement_noise, deceleration_mps2,
                                               **kwargs), {**kwargs, "a": deceleration_mps2})
        s = self.single
        self._F, self._Q, self._R = s.kf.F.copy(), s.kf.Q.copy(), s.R.copy()
        self._P0 = np.diag(np.r_[np.diag(s.R), [s.initial_speed_sigma_mps ** 2] * 2])
        self._velocity0 = np.zeros((self.n, 2))
        d = self.dim_x
        self._empty({"x": np.zeros((self.n, d)), "P": np.tile(self._P0, (self.n, 1, 1))},
                    {"mean": (d,), "cov": (d, d)})

    def reset_rows(self, rows, z0, velocity_mps=None):
        """As _BatchFilter.reset_rows, with z0 (len(rows), 2) and the initial velocities
        velocity_mps (len(rows), 2) m/s, or None (at rest)."""
        rows = self._check_rows(rows)
        z0 = self._check_measurements("z0", z0, len(rows), "one position per row in rows")
        if velocity_mps is None:
            self._velocity0[rows] = 0.0
        else:
            self._velocity0[rows] = self._check_measurements(
                "velocity_mps", velocity_mps, len(rows), "one velocity per row in rows")
        self._start(rows, z0)
        return self._readouts["mean"][rows].copy()

    def _init(self, rows, z):
        x = np.concatenate([z, self._velocity0[rows]], axis=1)
        P = np.tile(self._P0, (len(rows), 1, 1))
        return {"x": x, "P": P}, {"mean": x.copy(), "cov": P.copy()}

    def _rolled(self, x):
        """ball.fx on the states x (b, 4): slowing at the deceleration along the velocity,
        then at rest."""
        dt, a = self.dt, self.single.deceleration_mps2
        # math.hypot, as ball.fx: np.hypot differs from it in the last bit for some velocities.
        speed = np.fromiter(map(math.hypot, x[:, 2].tolist(), x[:, 3].tolist()), dtype=float,
                            count=len(x))
        ux, uy = x[:, 2] / speed, x[:, 3] / speed
        t_stop = speed / a if a > 0 else np.full_like(speed, math.inf)
        stops = dt >= t_stop
        travel = np.where(stops, 0.5 * speed * t_stop, speed * dt - 0.5 * a * dt * dt)
        speed1 = np.where(stops, 0.0, speed - a * dt)
        out = np.stack([x[:, 0] + travel * ux, x[:, 1] + travel * uy, speed1 * ux, speed1 * uy],
                       axis=1)
        still = speed == 0.0
        if still.any():
            out[still, :2], out[still, 2:] = x[still, :2], 0.0
        return out

    def _step(self, state, z, fresh):
        x, P = state["x"], state["P"]
        # BallFilter._predict: the deceleration as the input u = fx(x) - F x, then filterpy's
        # predict x = F x + B u (B = I), P = F P F' + Q.
        Fx = np.matmul(self._F, x[..., None])[..., 0]
        x = Fx + (self._rolled(x) - Fx)
        P = np.matmul(np.matmul(self._F, P), self._F.T) + self._Q
        if fresh.any():
            rows = slice(None) if fresh.all() else np.flatnonzero(fresh)
            x[rows], P[rows] = self._update(x[rows], P[rows], z[rows])
        return {"x": x, "P": P}, {"mean": x.copy(), "cov": P.copy()}

    def _update(self, x, P, z):
        """filterpy's KalmanFilter.update with H = [I 0]: H x, P H' and H P H' are x[:2],
        P[:, :2] and P[:2, :2] exactly; the Joseph form of the covariance."""
        PHT = P[:, :, :2].copy()
        S = PHT[:, :2] + self._R
        K = np.matmul(PHT, _stacked(np.linalg.inv, S))
        y = z - x[:, :2]
        x = x + np.matmul(K, y[..., None])[..., 0]
        I_KH = np.broadcast_to(np.eye(4), P.shape).copy()
        I_KH[:, :, :2] -= K
        P = (np.matmul(np.matmul(I_KH, P), _transpose(I_KH))
             + np.matmul(np.matmul(K, self._R), _transpose(K)))
        return x, P


_CLASSES = {"ctrv_ukf": BatchCtrvUKF, "ctrv_imm": BatchCtrvIMM, "ball": BatchBallFilter}
BATCH_NAMES = tuple(_CLASSES)


def make_batch(name, n, **kwargs):
    """Gives a new batch filter of n tracks by name (one of BATCH_NAMES), built with the keyword
    arguments given (dt s and measurement_noise always; see each class for the rest)."""
    if name not in _CLASSES:
        others = (f" ({name!r} is a single-track filter: filters.make)"
                  if name in filters.NAMES else "")
        raise ValueError(f"unknown filter {name!r}; valid names: {', '.join(BATCH_NAMES)}"
                         f"{others}")
    return _CLASSES[name](n, **kwargs)


class BatchTrack:
    """One track of a batch filter behind the single-track filters' interface: `reset(z0,
    delay_cycles=0)` and `update(z or None, delay_cycles=0)`, each giving an Estimate (the
    ball's reset also takes velocity_mps). What a game's observer runs: alone, the track is
    the only row of a batch of its own; in lockstep (`bind`) a row of a batch that the games
    beside it share, so that one call filters them all (`reset_many`, `update_many`).

    A batch takes measurements of the current cycle only. When a late one comes (delay_cycles
    > 0: a latency in the view), the track hands its game to the single-track filter of the
    same name and arguments (`filters.make`), whose history takes late measurements: it
    replays the game's measurements so far through it (the same numbers as the batch's, which
    are filterpy's) and goes on with it to the game's end. `estimate`: the last Estimate."""

    def __init__(self, name, **kwargs):
        self.name, self._kwargs = name, kwargs
        self._own = make_batch(name, 1, **kwargs)
        self.kernel, self.row = self._own, 0
        self.config = self._own.config
        self._single = None
        self._late = False
        self._inputs = []       # this game's (z, delay_cycles) after its reset, for a hand-over
        self._start = None      # the reset's (z0, delay_cycles, velocity_mps)
        self.estimate = None

    @property
    def late(self):
        """True while this game is filtered by the single-track filter (a late view)."""
        return self._late

    def batch_of(self, n):
        """A new batch filter of n tracks of this track's config (to `bind` tracks to)."""
        return make_batch(self.name, n, **self._kwargs)

    def bind(self, kernel, row):
        """From the next reset on, the track is row `row` of `kernel`, a batch of the same
        config (ValueError otherwise)."""
        if getattr(kernel, "config", None) != self.config:
            raise ValueError(f"kernel must be a batch filter of this track's config "
                             f"({self.config[0]}, the same dt, noise and arguments)")
        kernel._check_rows([row])
        self.kernel, self.row = kernel, int(row)

    def unbind(self):
        """Back to a batch of its own, from the next reset on."""
        self.kernel, self.row = self._own, 0

    def reset(self, z0, delay_cycles=0, velocity_mps=None):
        """Starts the track from z0 measured delay_cycles ago (velocity_mps: the ball's known
        initial velocity, m/s); gives the Estimate."""
        if delay_cycles:
            self._start, self._inputs = (z0, delay_cycles, velocity_mps), []
            return self._hand_over()
        BatchTrack.reset_many([self], [z0], [velocity_mps])
        return self.estimate

    def update(self, z, delay_cycles=0):
        """One control cycle with the measurement z (None: a dropout) delay_cycles old; gives
        the Estimate."""
        if self._late:
            self.estimate = self._single.update(z, delay_cycles=delay_cycles)
            return self.estimate
        if delay_cycles and z is not None:
            self._inputs.append((z, delay_cycles))
            return self._hand_over()
        BatchTrack.update_many([self], [z])
        return self.estimate

    def _hand_over(self):
        """The game goes on in the single-track filter: its measurements replayed through it."""
        if self._single is None:
            self._single = filters.make(self.name, **self._kwargs)
        z0, delay, velocity = self._start
        kwargs = {} if velocity is None else {"velocity_mps": velocity}
        self.estimate = self._single.reset(z0, delay_cycles=delay, **kwargs)
        for z, delay in self._inputs:
            self.estimate = self._single.update(z, delay_cycles=delay)
        self._late, self._inputs = True, []
        return self.estimate

    @staticmethod
    def reset_many(tracks, z0s, velocities=None):
        """`reset(z0)` of each track with a current measurement, a call per kernel."""
        velocities = [None] * len(tracks) if velocities is None else velocities
        for kernel, members in _by_kernel(tracks):
            rows = [tracks[i].row for i in members]
            z0 = np.array([z0s[i] for i in members], dtype=float)
            if isinstance(kernel, BatchBallFilter):
                given = [velocities[i] for i in members]
                v0 = (None if all(v is None for v in given) else
                      np.array([np.zeros(2) if v is None else v for v in given], dtype=float))
                kernel.reset_rows(rows, z0, velocity_mps=v0)
            else:
                kernel.reset_rows(rows, z0)
            for i in members:
                track = tracks[i]
                track._late, track._inputs = False, []
                track._start = (np.array(z0s[i], dtype=float), 0, velocities[i])
                track.estimate = kernel.row_estimate(track.row)

    @staticmethod
    def update_many(tracks, zs):
        """`update(z)` of each track (z None: a dropout) with a current measurement, a call
        per kernel."""
        for kernel, members in _by_kernel(tracks):
            dim = kernel.dim_z
            z = np.zeros((len(members), dim))
            fresh = np.zeros(len(members), dtype=bool)
            for k, i in enumerate(members):
                if zs[i] is not None:
                    z[k] = np.asarray(zs[i], dtype=float)[:dim]
                    fresh[k] = True
            kernel.update_rows([tracks[i].row for i in members], z, fresh)
            for k, i in enumerate(members):
                track = tracks[i]
                track._inputs.append((z[k].copy() if fresh[k] else None, 0))
                track.estimate = kernel.row_estimate(track.row)


def _by_kernel(tracks):
    """(kernel, indices into tracks) for each kernel the tracks are rows of."""
    groups = {}
    for i, track in enumerate(tracks):
        groups.setdefault(id(track.kernel), (track.kernel, []))[1].append(i)
    return groups.values()
