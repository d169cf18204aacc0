"""Seeded numpy tracks for tests and studies (no MuJoCo): CTRV tracks drawn from a filter's own
motion model, and manoeuvring tracks like the rule-based evader's; plus measuring a track
through a noise model and running a filter along it.

A track's states are (x m, y m, theta rad, v m/s, omega rad/s) at cycles 0..n.
"""

import dataclasses

import numpy as np

from estimation import ctrv, noise


def ctrv_track(random_state, n_cycles, dt, x0, sigma_accel_mps2, sigma_turn_accel_rad_s2):
    """Gives states (n_cycles + 1, 5) from x0 by the CTRV model with its process noise: each
    cycle x <- fx(x, dt) + w, w ~ N(0, ctrv.process_noise(x, dt, ...)), exactly what the CTRV
    filters assume."""
    rng = noise.as_generator(random_state)
    x = np.array(x0, dtype=float)
    states = [x]
    for _ in range(n_cycles):
        L = ctrv.process_noise_factor(x, dt, sigma_accel_mps2, sigma_turn_accel_rad_s2)
        x = ctrv.state_add(ctrv.fx(x, dt), L @ rng.standard_normal(4))
        states.append(x)
    return np.array(states)


@dataclasses.dataclass(frozen=True)
class Track:
    """A manoeuvring track. states (n+1, 5): omega is the turn rate that brought E to each pose
    (what a yaw-rate sensor would read then); command_index (n+1,): that turn rate's index in the
    turn rates given; since_switch_s (n+1,): how long it has been held, s."""
    states: np.ndarray
    command_index: np.ndarray
    since_switch_s: np.ndarray


def manoeuvring_track(random_state, n_cycles, dt, speed_mps, turn_rates_rad_s,
                      segment_s=(1.0, 2.0), x0_pose=(0.0, 0.0, 0.0)):
    """Gives a Track at constant speed_mps whose turn rate jumps, at a control cycle, to another
    of turn_rates_rad_s (drawn uniformly) after segments lasting uniformly segment_s (s)."""
    rng = noise.as_generator(random_state)
    rates = np.asarray(turn_rates_rad_s, dtype=float)
    lo, hi = (int(round(s / dt)) for s in segment_s)
    # Commands for the intervals (k, k+1].
    command = np.empty(n_cycles + 1, dtype=int)
    start = np.empty(n_cycles + 1, dtype=int)
    k, j = 0, int(rng.integers(len(rates)))
    while k <= n_cycles:
        length = int(rng.integers(lo, hi + 1))
        command[k:k + length], start[k:k + length] = j, k
        k += length
        j = (j + 1 + int(rng.integers(len(rates) - 1))) % len(rates)   # a different rate
    states = np.empty((n_cycles + 1, 5))
    pose = np.array(x0_pose, dtype=float)
    index = np.empty(n_cycles + 1, dtype=int)
    since = np.empty(n_cycles + 1)
    for k in range(n_cycles + 1):
        c = command[max(k - 1, 0)]
        states[k] = (*pose, speed_mps, rates[c])
        index[k] = c
        since[k] = 0.0 if k == 0 else (k - start[k - 1]) * dt
        pose = ctrv.fx(np.array([*pose, speed_mps, rates[command[k]]]), dt)[:3]
    return Track(states, index, since)


def measure(states, model, random_state):
    """Gives the list of what `model` delivers (noise.Measurement or None) for each state's pose,
    after resetting it with random_state."""
    model.reset(random_state)
    return [model(s[:3]) for s in np.asarray(states)]


@dataclasses.dataclass(frozen=True)
class FilterRun:
    """A filter's output along a track: means (n, d) and covs (n, d, d), NaN before its first
    estimate; innovations (n, m) and innovation_covs (n, m, m), NaN where none was used."""
    means: np.ndarray
    covs: np.ndarray
    innovations: np.ndarray
    innovation_covs: np.ndarray


def run_filter(f, measurements):
    """Gives the FilterRun of filter f reset with measurements[0] and updated with each later one."""
    n, d, m = len(measurements), None, f.dim_z
    est = [f.reset(measurements[0])] + [f.update(z) for z in measurements[1:]]
    d = next(e.mean.size for e in est if e is not None)
    means, covs = np.full((n, d), np.nan), np.full((n, d, d), np.nan)
    ys, Ss = np.full((n, m), np.nan), np.full((n, m, m), np.nan)
    for k, e in enumerate(est):
        if e is None:
            continue
        means[k], covs[k] = e.mean, e.cov
        if e.innovation is not None:
            ys[k], Ss[k] = e.innovation, e.innovation_cov
    return FilterRun(means, covs, ys, Ss)
