"""The CTRV model functions (estimation.ctrv) and the package's independence from the game."""

import math
import subprocess
import sys

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from estimation import ctrv

DT = 0.1


def test_fx_follows_the_arc_and_the_straight_line():
    x = np.array([1.0, 2.0, 0.3, 1.5, 0.0])
    np.testing.assert_allclose(ctrv.fx(x, DT), [1 + 0.15 * math.cos(0.3), 2 + 0.15 * math.sin(0.3),
                                                0.3, 1.5, 0.0])
    # A full circle at 1 rad/s comes back to the start.
    x = np.array([0.0, 0.0, 0.0, 1.0, 1.0])
    np.testing.assert_allclose(ctrv.fx(x, 2 * math.pi)[:3], [0.0, 0.0, 0.0], atol=1e-12)
    # No jump between a tiny turn rate and none.
    a, b = ctrv.fx(np.array([0, 0, 1.0, 1.5, 1e-7]), DT), ctrv.fx(np.array([0, 0, 1.0, 1.5, 0.0]), DT)
    np.testing.assert_allclose(a[:2], b[:2], atol=1e-8)


@settings(max_examples=50, deadline=None)
@given(st.floats(-math.pi, math.pi), st.floats(-3.0, 3.0), st.floats(-2.0, 2.0))
def test_the_ekf_jacobian_is_the_derivative_of_fx(theta, v, omega):
    h = 1e-6
    # A central difference that straddles the switch to the straight-line formula measures the
    # switch (O(w^2 dt^3)), not the derivative.
    assume(abs(abs(omega) - ctrv._STRAIGHT_OMEGA_RAD_S) > 10 * h)
    x = np.array([0.5, -0.5, theta, v, omega])
    F = ctrv.jacobian_fx(x, DT)
    for j in range(5):
        d = np.zeros(5)
        d[j] = h
        numeric = ctrv.residual_x(ctrv.fx(x + d, DT), ctrv.fx(x - d, DT)) / (2 * h)
        np.testing.assert_allclose(F[:, j], numeric, atol=1e-5)


def test_process_noise_is_continuous_white_noise():
    x = np.array([0.0, 0.0, 0.7, 1.5, 0.2])
    Q = ctrv.process_noise(x, DT, 0.5, 0.3)
    assert np.allclose(Q, Q.T) and np.all(np.linalg.eigvalsh(Q) > -1e-15)
    np.testing.assert_allclose(Q[np.ix_([2, 4], [2, 4])],
                               0.09 * np.array([[DT ** 3 / 3, DT ** 2 / 2], [DT ** 2 / 2, DT]]))
    np.testing.assert_allclose(Q[3, 3], 0.25 * DT)
    L = ctrv.process_noise_factor(x, DT, 0.5, 0.3)
    np.testing.assert_allclose(L @ L.T, Q)


def test_means_and_residuals_are_angle_aware():
    sigmas = np.array([[0, 0, math.pi - 0.1, 1, 0], [0, 0, -math.pi + 0.1, 1, 0]], dtype=float)
    m = ctrv.state_mean(sigmas, np.array([0.5, 0.5]))
    assert abs(abs(m[2]) - math.pi) < 1e-12              # points backwards, not forwards
    r = ctrv.residual_x(sigmas[1], sigmas[0])
    assert r[2] == np.float64(0.2) or abs(r[2] - 0.2) < 1e-12
    assert abs(ctrv.residual_z(np.array([0, 0, -3.1]), np.array([0, 0, 3.1]))[2]
               - (2 * math.pi - 6.2)) < 1e-12
    s = ctrv.state_add(np.array([0, 0, 3.0, 0, 0]), np.array([0, 0, 0.5, 0, 0]))
    assert -math.pi <= s[2] < math.pi
    mean, P = ctrv.unscented_transform(sigmas, np.array([0.5, 0.5]), np.array([0.5, 0.5]))
    np.testing.assert_allclose(P[2, 2], 0.01, rtol=1e-9)


def test_estimation_does_not_import_the_simulation():
    code = ("import sys, estimation, estimation.filters; "
            "bad = [m for m in sys.modules if m.split('.')[0] in ('mujoco', 'dm_control', 'pursuit_mj')]; "
            "assert not bad, bad")
    subprocess.run([sys.executable, "-c", code], check=True)
