"""How long one filter cycle takes: the timing behind `pursuit-mj bench`'s filter_update_ms."""

import statistics
import time

import numpy as np

from estimation import filters, noise


def _update_ms(name, repeats, warmup, **kwargs):
    dt = 0.1
    f = filters.make(name, dt=dt, measurement_noise=noise.GaussianPose(0.05, 0.05), **kwargs)
    rng = np.random.default_rng(0)
    # A turning target at 1.5 m/s and 0.6 rad/s, measured with the noise the filter assumes.
    t = np.arange(repeats + warmup + 1) * dt
    omega, speed = 0.6, 1.5
    poses = np.stack([speed / omega * np.sin(omega * t), speed / omega * (1 - np.cos(omega * t)),
                      omega * t], axis=1)
    poses += rng.normal(0.0, 0.05, poses.shape)
    f.reset(poses[0])
    times = []
    for k, z in enumerate(poses[1:]):
        start = time.perf_counter()
        f.update(z)
        if k >= warmup:
            times.append(time.perf_counter() - start)
    return 1e3 * statistics.median(times)


def ukf_update_ms(repeats=2000, warmup=200):
    """Gives the median time in ms of one CTRV UKF predict+update (`filters.make("ctrv_ukf")`,
    one `update(z)` call), after warmup calls."""
    return _update_ms("ctrv_ukf", repeats, warmup)


def filter_update_ms(name, repeats=1000, warmup=100):
    """Gives the median time in ms of one update(z) of the named filter (see filters.NAMES;
    not "ball", which measures (x, y))."""
    return _update_ms(name, repeats, warmup)
