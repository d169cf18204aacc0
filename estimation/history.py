"""What every filter here shares: the reset / update(z) / Estimate shape, late measurements,
dropouts, and recovery from a covariance that stops being positive definite.

Time is counted in control cycles since `reset`. Each `update` call is one cycle: "now" moves
on by one. A measurement `delay_cycles` old belongs to cycle now - delay. The filter keeps its
own state at the time of the newest measurement it has used, and each estimate it gives is that
state predicted forward to now (so a 2-cycle latency costs two extra predictions a cycle, and a
dropout is a prediction one cycle further). A measurement older than the filter's state (the
latency grew, or frames came out of order) is not ignored: the filter keeps the last
`history_cycles` measurements with the state before each, goes back to the state before the
late one, and re-runs the measurements from there in time order. Only a measurement older than
that history is dropped (counted in `stale_measurements`).

If a prediction or update leaves the covariance not positive definite, or anything non-finite,
the filter warns (FilterDivergedWarning), counts it in `divergences`, keeps giving its last good
estimate (with `diverged=True`), and re-initialises from the next measurement.
"""

import collections
import dataclasses
import math
import warnings

import numpy as np

from estimation import noise
from estimation.linalg import is_positive_definite


@dataclasses.dataclass(frozen=True)
class Estimate:
    """A filter's estimate for the current cycle.

    mean (n,), cov (n, n): the state (CTRV: x m, y m, theta rad, v m/s, omega rad/s; ball:
    x m, y m, vx m/s, vy m/s) and its covariance. innovation (3,) or (2,) and innovation_cov: the
    residual of the measurement used this cycle and its predicted covariance (None when no
    measurement was used). diverged: True while the filter waits to re-initialise.
    """
    mean: np.ndarray
    cov: np.ndarray
    innovation: np.ndarray = None
    innovation_cov: np.ndarray = None
    diverged: bool = False


class FilterDivergedWarning(RuntimeWarning):
    """A filter's covariance stopped being positive definite; it re-initialises."""


_Entry = collections.namedtuple("_Entry", "t z before t_before")


def check_delay(delay_cycles):
    """Gives delay_cycles as an int; raises ValueError unless it is an integer >= 0."""
    if type(delay_cycles) is int and delay_cycles >= 0:      # the usual call, every cycle
        return delay_cycles
    if isinstance(delay_cycles, bool) or int(delay_cycles) != delay_cycles or delay_cycles < 0:
        raise ValueError(f"delay_cycles must be an integer >= 0, got {delay_cycles}")
    return int(delay_cycles)


def _check_z(z, dim):
    # noise.check_pose("z", z, dim), with a quick path for the float array of the usual call.
    if type(z) is np.ndarray and z.dtype == np.float64 and z.shape == (dim,):
        if all(map(math.isfinite, z.tolist())):
            return z
    return noise.check_pose("z", z, dim)


class HistoryFilter:
    """Base of the filters. Subclasses give the model through these hooks:
    `_init(z)`, `_predict()` (one cycle), `_update(z) -> (innovation, innovation_cov)`,
    `_prepare_same_time_update()`, `_snapshot()`, `_restore(snapshot)`, `_mean_cov()`."""

    dim_z = 3

    def __init__(self, dt, history_cycles=10):
        self.dt = noise.check_sigma("dt", dt)
        if self.dt <= 0:
            raise ValueError(f"dt must be > 0, got {dt}")
        self.history_cycles = check_delay(history_cycles)
        self.divergences = 0
        self.stale_measurements = 0
        self._started = False

    # -- public ---------------------------------------------------------------------------
    def reset(self, z0=None, delay_cycles=0):
        """Starts a track at cycle 0 from the measurement z0 (delay_cycles old), or, with
        z0=None, from the first measurement `update` gets (it gives None until then)."""
        self._started = True
        self._t_now = 0
        self._t_int = None          # cycle of the filter's own state; None: not initialised
        self._history = collections.deque(maxlen=max(self.history_cycles, 1))
        self._needs_reset = False
        self._ahead = None          # cached forward prediction: (snapshot, cycles ahead)
        self._last = None
        if z0 is None:
            return None
        if isinstance(z0, noise.Measurement):
            z0, delay_cycles = z0.z[:self.dim_z], z0.delay_cycles
        z0 = noise.check_pose("z0", z0, self.dim_z)
        self._initialise(z0, -check_delay(delay_cycles))
        return self._output(None, None)

    def update(self, z, delay_cycles=0):
        """Runs one control cycle: predicts dt, then uses z (dim_z,) measured delay_cycles ago, or
        only predicts when z is None (a dropout). z may also be a noise.Measurement, which carries
        its own delay (a ball filter keeps its z[:2]). Gives the Estimate for now, or None before
        the first measurement."""
        if not self._started:
            raise RuntimeError("call reset(z0) before update")
        if isinstance(z, noise.Measurement):
            if delay_cycles:
                raise ValueError("a Measurement carries its own delay; do not give delay_cycles")
            # The ball is measured as a pose (x, y, 0): keep what this filter measures.
            z, delay_cycles = z.z[:self.dim_z], z.delay_cycles
        delay_cycles = check_delay(delay_cycles)
        if z is not None:
            z = _check_z(z, self.dim_z)
        self._t_now += 1
        innovation = innovation_cov = None
        if z is not None:
            t_m = self._t_now - delay_cycles
            if self._t_int is None or self._needs_reset:
                self._initialise(z, t_m)
            else:
                innovation, innovation_cov = self._process(t_m, z)
        return self._output(innovation, innovation_cov)

    @property
    def estimate(self):
        """The last Estimate given (None before the first measurement)."""
        return self._last

    # -- the timeline ----------------------------------------------------------------------
    def _initialise(self, z, t_m):
        self._init(z)
        self._t_int = t_m
        self._history.clear()
        self._needs_reset = False
        self._ahead = None
        mean, cov = self._mean_cov()
        # What the filter falls back on should it diverge before giving any estimate.
        self._last = Estimate(np.array(mean, dtype=float).ravel(), np.array(cov, dtype=float))

    def _process(self, t_m, z):
        if t_m >= self._t_int:
            return self._advance_and_update(t_m, z)
        # Older than our state: go back to the state before the first later measurement.
        h = self._history
        i = next((k for k, e in enumerate(h) if e.t > t_m), len(h))
        if i == len(h) or h[i].t_before > t_m:
            self.stale_measurements += 1
            return None, None
        later = [(e.t, e.z) for e in list(h)[i:]]
        self._restore(h[i].before)
        self._t_int = h[i].t_before
        for _ in range(len(h) - i):
            h.pop()
        result = self._advance_and_update(t_m, z)
        for t, zz in later:
            if self._needs_reset:
                break
            self._advance_and_update(t, zz)
        return result

    def _advance_and_update(self, t_m, z):
        before, t_before = self._snapshot(), self._t_int
        self._ahead = None
        try:
            if t_m == self._t_int:
                self._prepare_same_time_update()
            for _ in range(t_m - self._t_int):
                self._predict()
            innovation, innovation_cov = self._update(z)
        except (np.linalg.LinAlgError, FloatingPointError, ValueError) as err:
            self._diverge(f"{err}")
            return None, None
        mean, cov = self._mean_cov()
        if not (np.isfinite(mean).all() and is_positive_definite(cov)):
            self._diverge("covariance not positive definite after an update")
            return None, None
        self._t_int = t_m
        self._history.append(_Entry(t_m, z, before, t_before))
        return innovation, innovation_cov

    def _output(self, innovation, innovation_cov):
        if self._t_int is None:
            return None
        if self._needs_reset:
            return dataclasses.replace(self._last, innovation=None, innovation_cov=None,
                                       diverged=True)
        ahead = self._t_now - self._t_int
        if ahead == 0:
            mean, cov = self._mean_cov()
        else:
            mean, cov = self._predict_ahead(ahead)
            if mean is None:
                return self._output(None, None)
        self._last = Estimate(np.array(mean, dtype=float).ravel(), np.array(cov, dtype=float),
                              innovation, innovation_cov)
        return self._last

    def _predict_ahead(self, ahead):
        own = self._snapshot()
        try:
            # Continue from last cycle's forward prediction where it still applies.
            if self._ahead is not None and self._ahead[1] == ahead - 1:
                self._restore(self._ahead[0])
                steps = 1
            else:
                steps = ahead
            for _ in range(steps):
                self._predict()
            mean, cov = self._mean_cov()
            mean, cov = np.array(mean, dtype=float), np.array(cov, dtype=float)
            ok = np.isfinite(mean).all() and is_positive_definite(cov)
            self._ahead = (self._snapshot(), ahead) if ok else None
        except (np.linalg.LinAlgError, FloatingPointError, ValueError):
            ok = False
        finally:
            self._restore(own)
        if not ok:
            self._diverge("covariance not positive definite in a prediction")
            return None, None
        return mean, cov

    def _diverge(self, why):
        self.divergences += 1
        self._needs_reset = True
        self._ahead = None
        warnings.warn(f"{type(self).__name__}: {why}; re-initialising from the next measurement",
                      FilterDivergedWarning, stacklevel=4)
