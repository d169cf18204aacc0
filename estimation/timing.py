"""How long one filter cycle takes: the timing behind `pursuit-mj bench`'s filter_update_ms
and filter_update_between_us."""

import statistics
import time

import numpy as np

from estimation import filters, noise

_DT_S = 0.1


def _track(name, cycles, **kwargs):
    """A filter and the noisy poses of a target turning at 1.5 m/s and 0.6 rad/s, measured
    with the noise the filter assumes: (filter, poses (cycles + 1, 3))."""
    f = filters.make(name, dt=_DT_S, measurement_noise=noise.GaussianPose(0.05, 0.05), **kwargs)
    rng = np.random.default_rng(0)
    t = np.arange(cycles + 1) * _DT_S
    omega, speed = 0.6, 1.5
    poses = np.stack([speed / omega * np.sin(omega * t), speed / omega * (1 - np.cos(omega * t)),
                      omega * t], axis=1)
    poses += rng.normal(0.0, 0.05, poses.shape)
    return f, poses


def _update_ms(name, repeats, warmup, **kwargs):
    f, poses = _track(name, repeats + warmup, **kwargs)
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


def ukf_update_us_between(betweens, blocks=10, block=100, settle=10):
    """Gives {key: median us of one CTRV UKF predict+update} with `betweens[key]` (a callable,
    or None for nothing) called, untimed, before each update: other work that shares the
    caches with the filter, as a control loop's does. The keys take turns in blocks of `block`
    updates along one track, `blocks` blocks each; the first `settle` updates of a block are
    not counted (the caches change hands), and a burst of load falls on every key alike."""
    if blocks < 1 or not 0 <= settle < block:
        raise ValueError(f"need blocks >= 1 and 0 <= settle < block, got blocks={blocks}, "
                         f"block={block}, settle={settle}")
    f, poses = _track("ctrv_ukf", blocks * block * len(betweens))
    f.reset(poses[0])
    times = {key: [] for key in betweens}
    measurements = iter(poses[1:])
    for _ in range(blocks):
        for key, between in betweens.items():
            for k in range(block):
                z = next(measurements)
                if between is not None:
                    between()
                start = time.perf_counter()
                f.update(z)
                if k >= settle:
                    times[key].append(time.perf_counter() - start)
    return {key: 1e6 * statistics.median(samples) for key, samples in times.items()}


def filter_update_ms(name, repeats=1000, warmup=100):
    """Gives the median time in ms of one update(z) of the named filter (see filters.NAMES;
    not "ball", which measures (x, y))."""
    return _update_ms(name, repeats, warmup)
