"""Filters for E's pose (CTRV UKF, EKF, IMM, the finite-difference baseline) and the ball.

    f = make("ctrv_ukf", dt=0.1, measurement_noise=noise.GaussianPose(0.05, 0.05))
    f.reset(z0); est = f.update(z)            # est.mean (5,): x, y, theta, v, omega; est.cov (5, 5)
    b = make("ball", dt=0.1, measurement_noise=..., deceleration_mps2=2.0)   # (x, y, vx, vy)

The filtering itself is filterpy's (UnscentedKalmanFilter, ExtendedKalmanFilter, IMMEstimator,
KalmanFilter), fed the model functions of `estimation.ctrv` and `estimation.ball`; the classes
here only set them up and add the shared timeline of `estimation.history` (latency, dropouts,
recovery). `measurement_noise` is what the filter assumes, apart from what the task applies: a
noise model (its `covariance()` is used; a zero variance, as from `noise.Exact()`, is raised to
`min_measurement_sigma`, 1e-4 m or rad, to keep the covariances positive definite) or a
covariance matrix, which must be positive definite.
"""

import copy

import numpy as np
from filterpy.kalman import (ExtendedKalmanFilter, IMMEstimator, KalmanFilter,
                             MerweScaledSigmaPoints, UnscentedKalmanFilter)

from estimation import ball, ctrv, linalg, noise
from estimation.history import Estimate, FilterDivergedWarning, HistoryFilter, is_positive_definite

__all__ = ["make", "NAMES", "Estimate", "FilterDivergedWarning", "CtrvUKF", "CtrvEKF", "CtrvIMM",
           "FiniteDifference", "BallFilter", "measurement_covariance"]


def measurement_covariance(measurement_noise, dim=3, min_measurement_sigma=1e-4):
    """Gives the measurement covariance R (dim, dim) a filter assumes (m², rad²) from a noise
    model or a covariance matrix; raises ValueError naming measurement_noise if it is not
    positive definite."""
    if isinstance(measurement_noise, noise.NoiseModel):
        floor = noise.check_sigma("min_measurement_sigma", min_measurement_sigma) ** 2
        R = np.diag(np.maximum(np.diag(measurement_noise.covariance())[:dim], floor))
    else:
        R = np.array(measurement_noise, dtype=float)
        if dim == 2 and R.shape == (3, 3):
            R = R[:2, :2]
        if R.shape != (dim, dim):
            raise ValueError(f"measurement_noise must be a noise model or a ({dim}, {dim}) "
                             f"covariance, got shape {R.shape}")
    if not (np.allclose(R, R.T) and is_positive_definite(R)):
        raise ValueError(f"measurement_noise covariance is not positive definite: {R.tolist()}")
    return R


def _check_cov(name, cov, dim):
    cov = np.array(cov, dtype=float)
    if cov.shape != (dim, dim) or not (np.allclose(cov, cov.T) and is_positive_definite(cov)):
        raise ValueError(f"{name} must be a positive definite ({dim}, {dim}) covariance")
    return cov


class _CtrvSigmaPoints(MerweScaledSigmaPoints):
    """filterpy's scaled sigma points with `ctrv.residual_x` as the subtraction, built in whole
    arrays: x - (-U[k]) and x - U[k] for every row k at once, then each heading wrapped as
    residual_x wraps it (the same numbers as filterpy's loop)."""

    def __init__(self, n, alpha, beta, kappa):
        super().__init__(n, alpha=alpha, beta=beta, kappa=kappa, sqrt_method=ctrv.upper_cholesky,
                         subtract=ctrv.residual_x)
        self._lambda_plus_n = (alpha ** 2 * (n + kappa) - n) + n

    def sigma_points(self, x, P):
        n = self.n
        if type(x) is not np.ndarray or x.shape != (n,) or type(P) is not np.ndarray:
            return super().sigma_points(x, P)
        U = self.sqrt(self._lambda_plus_n * P)
        sigmas = np.empty((2 * n + 1, n))
        sigmas[0] = x
        np.subtract(x, -U, out=sigmas[1:n + 1])
        np.subtract(x, U, out=sigmas[n + 1:])
        wrap = ctrv.wrap_scalar
        sigmas[1:, ctrv.THETA] = [wrap(a) for a in sigmas[1:, ctrv.THETA].tolist()]
        return sigmas


class _CtrvUKF(UnscentedKalmanFilter):
    """filterpy's UKF, with the CTRV process noise worked out from the state before each predict
    (it turns with the heading), the angle-aware unscented transform of `ctrv` in its
    vectorised form, and, for the pose measurement, which is linear, the unscented update in
    closed form (the sigma points' moments of a linear measurement are the state's own)."""

    def __init__(self, process_noise_fn, **kwargs):
        super().__init__(**kwargs)
        self.process_noise_fn = process_noise_fn

    def predict(self, dt=None, UT=ctrv.unscented_transform, fx=None, **fx_args):
        # filterpy's predict: sigma points through fx, then the unscented transform. filterpy
        # then draws sigma points again about the prior for its update; the pose update below
        # needs none, and an update of another kind draws them itself.
        dt = self._dt if dt is None else dt
        self.Q = self.process_noise_fn(self.x, dt)
        self.compute_process_sigmas(dt, fx, **fx_args)
        self.x, self.P = UT(self.sigmas_f, self.Wm, self.Wc, self.Q, self.x_mean,
                            self.residual_x)
        self.P = 0.5 * (self.P + self.P.T)     # round-off would otherwise make P drift asymmetric
        self.x_prior, self.P_prior = self.x.copy(), self.P.copy()

    def compute_process_sigmas(self, dt, fx=None, **fx_args):
        if fx_args or (fx if fx is not None else self.fx) is not ctrv.fx:
            return super().compute_process_sigmas(dt, fx, **fx_args)
        # filterpy's loop of fx over the sigma points, on plain floats (ctrv.fx's arithmetic).
        sigmas = self.points_fn.sigma_points(self.x, self.P)
        step = ctrv.fx_list
        self.sigmas_f[:] = [step(s, dt) for s in sigmas.tolist()]

    def update(self, z, R=None, UT=ctrv.unscented_transform, hx=None, **hx_args):
        if (z is None or hx_args or (hx if hx is not None else self.hx) is not ctrv.hx
                or (R is not None and np.isscalar(R))):
            self.sigmas_f = self.points_fn.sigma_points(self.x, self.P)    # filterpy's, about x
            return super().update(z, R=R, UT=UT, hx=hx, **hx_args)
        # filterpy's update step by step. The pose measurement is linear (ctrv.hx takes x, y
        # and theta), so the sigma points' predicted measurement, its covariance and the cross
        # covariance are x[:3], P[:3, :3] + R and P[:, :3] exactly: filterpy's update with
        # those moments in closed form, the unscented update of a linear measurement.
        if R is None:
            R = self.R
        m = ctrv.MEASUREMENT_DIM
        zp = self.x[:m]
        self.S = self.P[:m, :m] + R
        self.SI = self.inv(self.S)
        self.K = np.dot(self.P[:, :m], self.SI)
        self.y = self.residual_z(z, zp)
        self.x = self.state_add(self.x, np.dot(self.K, self.y))
        self.P = self.P - np.dot(self.K, np.dot(self.S, self.K.T))
        self.z = z.copy() if type(z) is np.ndarray else copy.deepcopy(z)
        self.x_post = self.x.copy()
        self.P_post = self.P.copy()
        self._log_likelihood = None
        self._likelihood = None
        self._mahalanobis = None

    def cross_variance(self, x, z, sigmas_f, sigmas_h):
        # filterpy loops over the sigma points here; the vectorised form is most of our speed.
        return ctrv.cross_covariance(x, z, sigmas_f, sigmas_h, self.Wc)


class _CtrvEKF(ExtendedKalmanFilter):
    """filterpy's EKF, moving the mean through the CTRV arc itself (not its linearisation)."""

    def __init__(self, fx, jacobian_fx, process_noise_fn, dt):
        super().__init__(dim_x=ctrv.STATE_DIM, dim_z=ctrv.MEASUREMENT_DIM)
        self.fx, self.jacobian_fx, self.process_noise_fn, self.dt = fx, jacobian_fx, process_noise_fn, dt

    def predict_x(self, u=0):
        self.x = self.fx(self.x.ravel(), self.dt)[:, None]

    def predict(self, u=0):
        x = self.x.ravel()
        self.F = self.jacobian_fx(x, self.dt)
        self.Q = self.process_noise_fn(x, self.dt)
        super().predict(u)


def _gaussian_log_density(y, S):
    # log N(y; 0, S) through a Cholesky factor: what filterpy's log_likelihood gives, without
    # the cost of building a scipy distribution every cycle.
    L = linalg.cholesky(S)
    w = np.linalg.solve(L, y)
    return -0.5 * (w @ w + y.size * np.log(2.0 * np.pi)) - np.sum(np.log(np.diag(L)))


class _LogLikelihoodIMM(IMMEstimator):
    """filterpy's IMMEstimator, weighing the models by their log-likelihoods: with precise
    measurements filterpy's likelihoods underflow to the same tiny floor for every model at a
    manoeuvre, and the mode probabilities then stop responding."""

    def update(self, z):
        for f in self.filters:
            f.update(z)
        log_l = np.array([_gaussian_log_density(f.y, f.S) for f in self.filters])
        self.likelihood = np.exp(log_l - log_l.max())      # relative likelihoods, largest 1
        self.mu = self.cbar * self.likelihood
        self.mu /= np.sum(self.mu)
        self._compute_mixing_probabilities()
        self._compute_state_estimate()
        self.x_post, self.P_post = self.x.copy(), self.P.copy()


class _OneKalman:
    """The history hooks of a filter that wraps one filterpy filter as `self.kf` (its x and P
    are the whole state), to be mixed in before HistoryFilter."""

    def _prepare_same_time_update(self):
        pass

    def _snapshot(self):
        return self.kf.x.copy(), self.kf.P.copy()

    def _restore(self, snapshot):
        self.kf.x, self.kf.P = snapshot[0].copy(), snapshot[1].copy()

    def _mean_cov(self):
        return self.kf.x.ravel(), self.kf.P


class _Ctrv(HistoryFilter):
    """What the CTRV filters share: assumed noise, process noise and the initial state."""

    def __init__(self, dt, measurement_noise, sigma_accel_mps2=0.5, sigma_turn_accel_rad_s2=0.3,
                 initial_speed_mps=0.0, initial_speed_sigma_mps=2.0,
                 initial_omega_sigma_rad_s=1.0, history_cycles=10, min_measurement_sigma=1e-4):
        super().__init__(dt, history_cycles)
        self.R = measurement_covariance(measurement_noise, 3, min_measurement_sigma)
        self.sigma_accel_mps2 = noise.check_sigma("sigma_accel_mps2", sigma_accel_mps2)
        self.sigma_turn_accel_rad_s2 = self._check_turn_noise(sigma_turn_accel_rad_s2)
        self.initial_speed_mps = float(initial_speed_mps)
        if not np.isfinite(self.initial_speed_mps):
            raise ValueError(f"initial_speed_mps must be finite, got {initial_speed_mps}")
        self.initial_speed_sigma_mps = noise.check_sigma("initial_speed_sigma_mps",
                                                         initial_speed_sigma_mps)
        self.initial_omega_sigma_rad_s = noise.check_sigma("initial_omega_sigma_rad_s",
                                                           initial_omega_sigma_rad_s)
        # The first measurement gives the pose (as uncertain as it is); speed and turn rate
        # start from the prior.
        cov = np.zeros((ctrv.STATE_DIM, ctrv.STATE_DIM))
        cov[:3, :3] = self.R
        cov[3, 3], cov[4, 4] = self.initial_speed_sigma_mps ** 2, self.initial_omega_sigma_rad_s ** 2
        self.initial_cov = _check_cov("initial covariance", cov, ctrv.STATE_DIM)

    def _check_turn_noise(self, value):
        return noise.check_sigma("sigma_turn_accel_rad_s2", value)

    def _initial_mean(self, z):
        return np.array([z[0], z[1], ctrv.wrap_angle(z[2]), self.initial_speed_mps, 0.0])

    def _process_noise_fn(self, sigma_turn_accel_rad_s2):
        sa = self.sigma_accel_mps2
        return lambda x, dt: ctrv.process_noise(x, dt, sa, sigma_turn_accel_rad_s2)

    def _make_ukf(self, sigma_turn_accel_rad_s2, alpha=0.1):
        # alpha 0.1 keeps the sigma points near the mean, where the heading's circular mean is
        # well conditioned; beta 2 is optimal for Gaussians; kappa 0 as usual for n > 3.
        points = _CtrvSigmaPoints(ctrv.STATE_DIM, alpha=alpha, beta=2.0, kappa=0.0)
        kf = _CtrvUKF(self._process_noise_fn(sigma_turn_accel_rad_s2),
                      dim_x=ctrv.STATE_DIM, dim_z=ctrv.MEASUREMENT_DIM, dt=self.dt,
                      hx=ctrv.hx, fx=ctrv.fx, points=points,
                      x_mean_fn=ctrv.state_mean, z_mean_fn=ctrv.measurement_mean,
                      residual_x=ctrv.residual_x, residual_z=ctrv.residual_z,
                      state_add=ctrv.state_add)
        kf.R = self.R.copy()
        kf.inv = linalg.inv        # np.linalg.inv's numbers, without its wrapper
        return kf


class CtrvUKF(_OneKalman, _Ctrv):
    """Unscented Kalman filter on the CTRV model, state (x m, y m, theta rad, v m/s, omega rad/s).

    Process noise (`ctrv.process_noise`, continuous white noise): sigma_accel_mps2, linear
    acceleration along the heading (default 0.5 (m/s²)/sqrt(Hz)); sigma_turn_accel_rad_s2, turn
    acceleration (default 0.3 (rad/s²)/sqrt(Hz): over one 0.1 s cycle the turn rate may wander
    about 0.1 rad/s). Before any velocity is seen: speed initial_speed_mps ± initial_speed_sigma_mps
    (default 0 ± 2 m/s), turn rate 0 ± initial_omega_sigma_rad_s (default 1 rad/s).
    """

    def __init__(self, dt, measurement_noise, **kwargs):
        super().__init__(dt, measurement_noise, **kwargs)
        self.kf = self._make_ukf(self.sigma_turn_accel_rad_s2)

    def _init(self, z):
        self.kf.x, self.kf.P = self._initial_mean(z), self.initial_cov.copy()

    def _predict(self):
        self.kf.predict()

    def _update(self, z):
        self.kf.update(z)
        self.kf.P = 0.5 * (self.kf.P + self.kf.P.T)
        return self.kf.y.copy(), self.kf.S.copy()


class CtrvEKF(_OneKalman, _Ctrv):
    """Extended Kalman filter on the CTRV model; same state and parameters as CtrvUKF."""

    def __init__(self, dt, measurement_noise, **kwargs):
        super().__init__(dt, measurement_noise, **kwargs)
        self.kf = _CtrvEKF(ctrv.fx, ctrv.jacobian_fx,
                           self._process_noise_fn(self.sigma_turn_accel_rad_s2), self.dt)
        self.kf.R = self.R.copy()

    def _init(self, z):
        self.kf.x, self.kf.P = self._initial_mean(z)[:, None], self.initial_cov.copy()

    def _predict(self):
        self.kf.predict()

    def _update(self, z):
        self.kf.update(z[:, None], HJacobian=ctrv.jacobian_hx, Hx=ctrv.hx,
                       residual=ctrv.residual_z)
        self.kf.x[ctrv.THETA, 0] = ctrv.wrap_angle(self.kf.x[ctrv.THETA, 0])
        return self.kf.y.ravel().copy(), self.kf.S.copy()


class CtrvIMM(_Ctrv):
    """Interacting multiple model filter (filterpy's IMMEstimator) over CTRV UKFs that differ in
    their turn acceleration noise: sigma_turn_accel_rad_s2 is a sequence, default (0.03, 2.0)
    (rad/s²)/sqrt(Hz): a model of steady turning and one of a turn rate that jumps.
    transition_matrix[i][j]: chance per cycle of going from model i to model j, default
    ((0.98, 0.02), (0.4, 0.6)): a jump is rare and short (E holds a turn rate for 1-2 s);
    give one of the right size with other models. initial_mode_probabilities default equal.
    `mode_probabilities` gives the current ones.

    filterpy mixes states as plain vectors, so before each mixing the models' headings are put
    within pi of the first model's, and the mixed heading is wrapped again.
    """

    def __init__(self, dt, measurement_noise, sigma_turn_accel_rad_s2=(0.03, 2.0),
                 transition_matrix=((0.98, 0.02), (0.4, 0.6)), initial_mode_probabilities=None,
                 **kwargs):
        super().__init__(dt, measurement_noise, sigma_turn_accel_rad_s2=sigma_turn_accel_rad_s2,
                         **kwargs)
        n = len(self.sigma_turn_accel_rad_s2)
        self.M = np.array(transition_matrix, dtype=float)
        if (self.M.shape != (n, n) or np.any(~np.isfinite(self.M)) or np.any(self.M < 0)
                or not np.allclose(self.M.sum(axis=1), 1.0)):
            raise ValueError(f"transition_matrix must be ({n}, {n}), one row per model in "
                             "sigma_turn_accel_rad_s2, of probabilities summing to 1")
        mu0 = np.full(n, 1.0 / n) if initial_mode_probabilities is None else np.asarray(
            initial_mode_probabilities, dtype=float)
        if mu0.shape != (n,) or np.any(~np.isfinite(mu0)) or np.any(mu0 < 0) or mu0.sum() <= 0:
            raise ValueError(f"initial_mode_probabilities must be {n} non-negative numbers")
        self.mu0 = mu0 / mu0.sum()
        self.models = [self._make_ukf(s) for s in self.sigma_turn_accel_rad_s2]
        self.imm = _LogLikelihoodIMM(self.models, self.mu0.copy(), self.M)

    def _check_turn_noise(self, value):
        values = tuple(noise.check_sigma("sigma_turn_accel_rad_s2", s) for s in np.ravel(value))
        if len(values) < 2:
            raise ValueError("sigma_turn_accel_rad_s2 needs two or more values for an IMM")
        return values

    @property
    def mode_probabilities(self):
        """Probability of each model (same order as sigma_turn_accel_rad_s2)."""
        return self.imm.mu.copy()

    def _align_headings(self):
        ref = self.models[0].x[ctrv.THETA]
        for f in self.models[1:]:
            f.x[ctrv.THETA] = ref + ctrv.wrap_angle(f.x[ctrv.THETA] - ref)

    def _mix(self):
        self._align_headings()
        self.imm._compute_state_estimate()
        self.imm.x[ctrv.THETA] = ctrv.wrap_angle(self.imm.x[ctrv.THETA])
        for f in self.models:
            f.x[ctrv.THETA] = ctrv.wrap_angle(f.x[ctrv.THETA])

    def _init(self, z):
        for f in self.models:
            f.x, f.P = self._initial_mean(z), self.initial_cov.copy()
        self.imm.mu = self.mu0.copy()
        self.imm._compute_mixing_probabilities()
        self._mix()

    def _predict(self):
        self.imm._compute_mixing_probabilities()     # from the current mode probabilities
        self._align_headings()
        self.imm.predict()
        # Without a measurement the mode probabilities move through the Markov chain: filterpy
        # leaves them at the last posterior, and mixes its prior with those.
        self.imm.mu = self.imm.cbar.copy()
        self._mix()

    def _update(self, z):
        cbar = self.imm.cbar.copy()
        self.imm.update(z)
        for f in self.models:
            f.P = 0.5 * (f.P + f.P.T)
        self._mix()
        # Innovation of the mixture: the models' innovations weighted by the prior mode probabilities.
        ys = np.array([f.y for f in self.models])
        y = cbar @ ys
        S = sum(c * (f.S + np.outer(yi - y, yi - y)) for c, f, yi in zip(cbar, self.models, ys))
        return y, S

    def _prepare_same_time_update(self):
        self.imm.cbar = self.imm.mu.copy()       # no time passes: no Markov step

    def _snapshot(self):
        return ([(f.x.copy(), f.P.copy()) for f in self.models], self.imm.mu.copy(),
                self.imm.x.copy(), self.imm.P.copy())

    def _restore(self, snapshot):
        models, mu, x, P = snapshot
        for f, (fx_, fP) in zip(self.models, models):
            f.x, f.P = fx_.copy(), fP.copy()
        self.imm.mu = mu.copy()
        self.imm._compute_mixing_probabilities()
        self.imm.x, self.imm.P = x.copy(), P.copy()

    def _mean_cov(self):
        return self.imm.x, self.imm.P


class FiniteDifference(_Ctrv):
    """The naive baseline: pose as measured, v and omega from the last two measurements
    (v m/s along the mean heading, omega rad/s from the wrapped heading change). Between
    measurements it coasts on the CTRV arc. Its covariance is the measurement noise carried
    through the differences."""

    def __init__(self, dt, measurement_noise, **kwargs):
        super().__init__(dt, measurement_noise, **kwargs)

    def _init(self, z):
        self._mean, self._cov = self._initial_mean(z), self.initial_cov.copy()
        self._z_last, self._gap = self._mean[:3].copy(), 0

    def _predict(self):
        F = ctrv.jacobian_fx(self._mean, self.dt)
        self._mean = ctrv.fx(self._mean, self.dt)
        self._cov = F @ self._cov @ F.T
        self._gap += 1

    def _update(self, z):
        y = ctrv.residual_z(z, self._mean[:3])
        S = self._cov[:3, :3] + self.R
        if self._gap == 0:        # a second measurement of the same cycle: keep the rates
            self._mean[:3], self._z_last = z, z.copy()
            return y, S
        T = self._gap * self.dt
        dtheta = ctrv.wrap_angle(z[2] - self._z_last[2])
        heading = self._z_last[2] + 0.5 * dtheta
        d = z[:2] - self._z_last[:2]
        v = (d[0] * np.cos(heading) + d[1] * np.sin(heading)) / T
        self._mean = np.array([z[0], z[1], z[2], v, dtheta / T])
        self._cov = np.diag(np.r_[np.diag(self.R), 2 * self.R[0, 0] / T ** 2,
                                  2 * self.R[2, 2] / T ** 2])
        self._z_last, self._gap = z.copy(), 0
        return y, S

    def _prepare_same_time_update(self):
        pass

    def _snapshot(self):
        return self._mean.copy(), self._cov.copy(), self._z_last.copy(), self._gap

    def _restore(self, snapshot):
        m, c, zl, g = snapshot
        self._mean, self._cov, self._z_last, self._gap = m.copy(), c.copy(), zl.copy(), g

    def _mean_cov(self):
        return self._mean, self._cov


class BallFilter(_OneKalman, HistoryFilter):
    """Kalman filter (filterpy's KalmanFilter) for the rolling ball, state (x m, y m, vx m/s,
    vy m/s), measuring (x, y). The rolling deceleration deceleration_mps2 (required: the game's
    number) enters as a known input worked out from the estimate each cycle, so the filter's
    mean follows `ball.fx` (slowing, then at rest). sigma_accel_mps2: white acceleration noise
    for what the model misses (default 0.5 m/s²). The initial velocity is 0 ± initial_speed_sigma_mps
    (default 5 m/s), or as given to `reset(z0, velocity_mps=...)`."""

    dim_z = 2

    def __init__(self, dt, measurement_noise, deceleration_mps2, sigma_accel_mps2=0.5,
                 initial_speed_sigma_mps=5.0, history_cycles=10, min_measurement_sigma=1e-4):
        super().__init__(dt, history_cycles)
        self.R = measurement_covariance(measurement_noise, 2, min_measurement_sigma)
        self.deceleration_mps2 = noise.check_sigma("deceleration_mps2", deceleration_mps2)
        self.sigma_accel_mps2 = noise.check_sigma("sigma_accel_mps2", sigma_accel_mps2)
        self.initial_speed_sigma_mps = noise.check_sigma("initial_speed_sigma_mps",
                                                         initial_speed_sigma_mps)
        self.kf = KalmanFilter(dim_x=4, dim_z=2)
        self.kf.F, self.kf.H, self.kf.B = ball.transition(self.dt), ball.H, np.eye(4)
        self.kf.R, self.kf.Q = self.R.copy(), ball.process_noise(self.dt, self.sigma_accel_mps2)
        self._velocity0 = np.zeros(2)

    def reset(self, z0=None, delay_cycles=0, velocity_mps=None):
        """As HistoryFilter.reset; velocity_mps (2,) gives a known initial velocity (m/s)."""
        self._velocity0 = (np.zeros(2) if velocity_mps is None
                           else noise.check_pose("velocity_mps", velocity_mps, 2))
        return super().reset(z0, delay_cycles)

    def _init(self, z):
        self.kf.x = np.r_[z, self._velocity0][:, None]
        self.kf.P = np.diag(np.r_[np.diag(self.R), [self.initial_speed_sigma_mps ** 2] * 2])

    def _predict(self):
        x = self.kf.x.ravel()
        # The deceleration as an input: what the exact motion does beyond constant velocity.
        u = ball.fx(x, self.dt, self.deceleration_mps2) - self.kf.F @ x
        self.kf.predict(u=u[:, None])

    def _update(self, z):
        self.kf.update(z[:, None])
        return self.kf.y.ravel().copy(), self.kf.S.copy()


_CLASSES = {"ctrv_ukf": CtrvUKF, "ctrv_ekf": CtrvEKF, "ctrv_imm": CtrvIMM,
            "finite_difference": FiniteDifference, "ball": BallFilter}
NAMES = tuple(_CLASSES)


def make(name, **kwargs):
    """Gives a new filter by name (one of NAMES), built with the keyword arguments given
    (dt s and measurement_noise always; see each class for the rest)."""
    if name not in _CLASSES:
        raise ValueError(f"unknown filter {name!r}; valid names: {', '.join(NAMES)}")
    return _CLASSES[name](**kwargs)
