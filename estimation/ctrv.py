"""The CTRV model (constant turn rate and velocity) as plain functions any filter can take.

State x = (x m, y m, theta rad, v m/s, omega rad/s); measurement z = (x m, y m, theta rad).
theta is kept wrapped to [-pi, pi). Following filterpy's habit, the model stays apart from the
filter: `fx` and `hx` are handed to a filter, and so are the angle-aware `residual_x`,
`residual_z`, `state_add`, `state_mean` and `measurement_mean`.

Process noise: continuous white linear acceleration along the heading (sigma_accel_mps2) and
continuous white turn acceleration (sigma_turn_accel_rad_s2), integrated over each step
(`process_noise`).
"""

import math

import numpy as np

from estimation import linalg

STATE_DIM = 5
MEASUREMENT_DIM = 3
THETA = 2           # index of the heading in both state and measurement
_TWO_PI = 2.0 * math.pi
_STRAIGHT_OMEGA_RAD_S = 1e-4     # below this turn rate the arc formula loses precision

# The pose measurement picks x, y, theta out of the state.
H = np.hstack([np.eye(MEASUREMENT_DIM), np.zeros((MEASUREMENT_DIM, 2))])


def wrap_angle(angle_rad):
    """Gives the angle(s) wrapped to [-pi, pi), in rad (scalar or array, same shape)."""
    if np.ndim(angle_rad) == 0:
        return wrap_scalar(float(angle_rad))
    wrapped = _wrap_array(np.asarray(angle_rad, dtype=float))
    return wrapped if wrapped.ndim else float(wrapped)


def _wrap_array(a):
    # wrap_angle's arithmetic for a float array (the unscented transforms' hot path).
    wrapped = np.mod(a + math.pi, _TWO_PI) - math.pi
    # mod can round up to exactly 2 pi for tiny negative inputs; keep the interval half-open.
    return np.where(wrapped >= math.pi, wrapped - _TWO_PI, wrapped)


def wrap_scalar(a):
    """wrap_angle for one float, in plain arithmetic (the hot paths call it every cycle)."""
    a = (a + math.pi) % _TWO_PI - math.pi
    return a - _TWO_PI if a >= math.pi else a


def upper_cholesky(P):
    """Gives U with U' U = P (filterpy's sigma points take the rows of U): numpy's Cholesky
    (`estimation.linalg`), which costs a fraction of scipy's for a 5 x 5 matrix."""
    return linalg.cholesky(P).T


def fx(x, dt):
    """Gives the CTRV state after dt seconds from state x (5,): exact arc, v and omega held."""
    return np.array(fx_list(x.tolist(), dt))


def fx_list(state, dt):
    """fx on a state given as a sequence of five floats, giving a list: the arithmetic of `fx`
    itself (a UKF moves every sigma point through it, in one loop)."""
    px, py, th, v, w = state
    if abs(w) > _STRAIGHT_OMEGA_RAD_S:
        th1 = th + w * dt
        px += v / w * (math.sin(th1) - math.sin(th))
        py += v / w * (math.cos(th) - math.cos(th1))
    else:
        # Nearly straight: the chord at the mid heading, which agrees with the arc to O(w² dt³).
        th1 = th + w * dt
        mid = th + 0.5 * w * dt
        px += v * dt * math.cos(mid)
        py += v * dt * math.sin(mid)
    th1 = (th1 + math.pi) % _TWO_PI - math.pi       # wrap_scalar, inline
    return [px, py, th1 - _TWO_PI if th1 >= math.pi else th1, v, w]


def jacobian_fx(x, dt):
    """Gives d fx / d x (5, 5) at state x, for the EKF."""
    _, _, th, v, w = np.ravel(x).tolist()
    F = np.eye(STATE_DIM)
    th1 = th + w * dt
    s0, c0, s1, c1 = math.sin(th), math.cos(th), math.sin(th1), math.cos(th1)
    if abs(w) > _STRAIGHT_OMEGA_RAD_S:
        F[0, 2] = v / w * (c1 - c0)
        F[0, 3] = (s1 - s0) / w
        F[0, 4] = v * dt * c1 / w - v * (s1 - s0) / (w * w)
        F[1, 2] = v / w * (s1 - s0)
        F[1, 3] = (c0 - c1) / w
        F[1, 4] = v * dt * s1 / w - v * (c0 - c1) / (w * w)
    else:
        sm, cm = math.sin(th + 0.5 * w * dt), math.cos(th + 0.5 * w * dt)
        F[0, 2] = -v * dt * sm
        F[0, 3] = dt * cm
        F[0, 4] = -0.5 * v * dt * dt * sm
        F[1, 2] = v * dt * cm
        F[1, 3] = dt * sm
        F[1, 4] = 0.5 * v * dt * dt * cm
    F[2, 4] = dt
    return F


def hx(x):
    """Gives the pose measurement (x m, y m, theta rad) of state x."""
    return np.asarray(x)[:MEASUREMENT_DIM].copy()


def jacobian_hx(x):
    """Gives d hx / d x (3, 5), constant."""
    return H


def process_noise_factor(x, dt, sigma_accel_mps2, sigma_turn_accel_rad_s2):
    """Gives L (5, 4) with Q = L L' for one step of dt seconds at state x (see `process_noise`);
    L @ w with w ~ N(0, I4) draws the process noise."""
    th = float(np.ravel(x)[THETA])
    # Continuous white noise of spectral density sigma² integrated over dt: for a (position,
    # rate) pair the covariance is sigma² [[dt³/3, dt²/2], [dt²/2, dt]]; this is its Cholesky
    # factor, per unit sigma.
    a, b, c = math.sqrt(dt ** 3 / 3.0), math.sqrt(3.0 * dt) / 2.0, math.sqrt(dt) / 2.0
    sa, st = sigma_accel_mps2, sigma_turn_accel_rad_s2
    cs, sn = math.cos(th), math.sin(th)
    L = np.zeros((STATE_DIM, 4))
    L[0, 0], L[1, 0], L[3, 0], L[3, 1] = sa * a * cs, sa * a * sn, sa * b, sa * c
    L[2, 2], L[4, 2], L[4, 3] = st * a, st * b, st * c
    return L


def process_noise(x, dt, sigma_accel_mps2, sigma_turn_accel_rad_s2):
    """Gives the process noise covariance Q (5, 5) for one step of dt seconds at state x:
    continuous white linear acceleration along the heading (sigma_accel_mps2, m/s² per sqrt(Hz))
    and continuous white turn acceleration (sigma_turn_accel_rad_s2, rad/s² per sqrt(Hz)).

    The continuous form, not the piecewise-constant one (G G' with one acceleration per step):
    that one ties heading and turn-rate noise fully together, and with precise measurements its
    turn-rate estimate rings after every manoeuvre, alternating above and below the truth."""
    L = process_noise_factor(x, dt, sigma_accel_mps2, sigma_turn_accel_rad_s2)
    return L @ L.T


def _wrap_heading_in_place(v):
    if v.ndim == 1:
        v[THETA] = wrap_scalar(float(v[THETA]))   # the fast path: filters call this per sigma point
    else:
        v[THETA] = wrap_angle(v[THETA])


def residual_x(a, b):
    """Gives the state difference a - b (any shape with the state first), heading wrapped."""
    d = np.subtract(a, b)
    _wrap_heading_in_place(d)
    return d


def residual_z(a, b):
    """Gives the measurement difference a - b, heading wrapped."""
    d = np.subtract(a, b)
    _wrap_heading_in_place(d)
    return d


def state_add(x, dx):
    """Gives x + dx with the heading wrapped."""
    s = np.add(x, dx)
    _wrap_heading_in_place(s)
    return s


def _weighted_mean_with_angle(sigmas, Wm):
    # Headings are averaged on the circle: a plain mean of 3.1 and -3.1 would point backwards.
    m = Wm @ sigmas
    m[THETA] = math.atan2(Wm @ np.sin(sigmas[:, THETA]), Wm @ np.cos(sigmas[:, THETA]))
    return m


def state_mean(sigmas, Wm):
    """Gives the weighted mean (5,) of state sigma points (2n+1, 5), heading on the circle."""
    return _weighted_mean_with_angle(sigmas, Wm)


def measurement_mean(sigmas, Wm):
    """Gives the weighted mean (3,) of measurement sigma points (2n+1, 3), heading on the circle."""
    return _weighted_mean_with_angle(sigmas, Wm)


def unscented_transform(sigmas, Wm, Wc, noise_cov=None, mean_fn=None, residual_fn=None):
    """Gives (mean, covariance) of sigma points (2n+1, d) whose column THETA is a heading: the
    angle-aware unscented transform, vectorised over the sigma points. Same signature as
    filterpy's `unscented_transform`, so a filterpy UKF takes it as UT; the mean comes from
    mean_fn (default `state_mean`), the residuals are the heading-wrapped differences."""
    x = (mean_fn or state_mean)(sigmas, Wm)
    y = sigmas - x
    y[:, THETA] = _wrap_array(y[:, THETA])
    P = (y.T * Wc) @ y
    if noise_cov is not None:
        P += noise_cov
    return x, P


def cross_covariance(x, z, sigmas_x, sigmas_z, Wc):
    """Gives the cross covariance (dim_x, dim_z) of state and measurement sigma points about
    their means x and z, headings wrapped."""
    dx = sigmas_x - x
    dx[:, THETA] = _wrap_array(dx[:, THETA])
    dz = sigmas_z - z
    dz[:, THETA] = _wrap_array(dz[:, THETA])
    return (dx.T * Wc) @ dz
