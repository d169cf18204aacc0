"""Observation noise models: what the task does to a true pose before the pursuer sees it.

A model is called once per control cycle with the true pose (x m, y m, theta rad) and gives a
`Measurement` or None (nothing delivered this cycle). Models compose left to right:

    model = compose(GaussianPose(0.05, 0.05), Dropout(0.2), Latency(2))
    model.reset(random_state)        # numpy RandomState or Generator (or an int seed)
    m = model(true_pose)             # Measurement(z, delay_cycles) or None

All randomness comes from the generator given to `reset`, never from numpy's global state, and
each stage draws the same number of numbers every call, so the same seed gives the same
measurements to the last bit. Models are plain objects: `copy.deepcopy` gives an independent one.

`covariance()` gives the Gaussian part of a model (3, 3), so that a filter can be told what to
assume; what a filter assumes is the filter's own argument (`filters.make(measurement_noise=)`),
so a study may hand it a different model from the task's on purpose.
"""

import abc
import collections
import dataclasses
import math

import numpy as np

from estimation.ctrv import wrap_scalar, wrap_angle

POSE_DIM = 3


@dataclasses.dataclass(frozen=True)
class Measurement:
    """A delivered pose measurement: z (3,) = x m, y m, theta rad in [-pi, pi); delay_cycles: how
    many control cycles old it is when delivered (0 without latency)."""
    z: np.ndarray
    delay_cycles: int = 0


def check_sigma(name, value):
    """Gives value as a float; raises ValueError naming it unless it is finite and >= 0."""
    value = float(value)
    if not math.isfinite(value) or value < 0.0:
        raise ValueError(f"{name} must be finite and >= 0, got {value}")
    return value


def check_probability(name, value):
    """Gives value as a float; raises ValueError naming it unless it lies in [0, 1]."""
    value = float(value)
    if not (0.0 <= value <= 1.0):      # also false for NaN
        raise ValueError(f"{name} must be a probability in [0, 1], got {value}")
    return value


def check_pose(name, pose, dim=POSE_DIM):
    """Gives pose as a float array (dim,); raises ValueError naming it if its shape is wrong or
    it holds NaN or infinity."""
    pose = np.asarray(pose, dtype=float)
    if pose.shape != (dim,):
        raise ValueError(f"{name} must have shape ({dim},), got {pose.shape}")
    if not np.all(np.isfinite(pose)):
        raise ValueError(f"{name} must be finite, got {pose}")
    return pose


def as_generator(random_state):
    """Gives a numpy RandomState or Generator to draw from: the one given, or a Generator seeded
    with the int given. None is refused: it would mean unseeded, irreproducible draws."""
    if isinstance(random_state, (np.random.RandomState, np.random.Generator)):
        return random_state
    if isinstance(random_state, (int, np.integer)) and not isinstance(random_state, bool):
        return np.random.default_rng(int(random_state))
    raise TypeError("random_state must be a numpy RandomState, Generator or int seed, "
                    f"got {type(random_state).__name__}")


class NoiseModel(abc.ABC):
    """Base of the noise models: `reset(random_state)`, then `model(true_pose)` each cycle."""

    _rng = None

    def reset(self, random_state):
        """Starts a new episode: draws from random_state from now on and forgets queued frames."""
        self._rng = as_generator(random_state)
        self._clear()

    def _clear(self):
        pass

    def __call__(self, true_pose):
        """Gives the Measurement delivered this cycle for true_pose (3,), or None."""
        if isinstance(true_pose, Measurement) or true_pose is None:
            return self.apply(true_pose)
        if type(true_pose) is tuple and len(true_pose) == POSE_DIM:
            x, y, theta = true_pose
            plain = type(x) is float and type(y) is float and type(theta) is float
        else:
            plain = type(true_pose) is np.ndarray and true_pose.shape == (POSE_DIM,)
            if plain:
                x, y, theta = true_pose.tolist()
        if plain:
            # The task's call, every cycle: the same checks as check_pose, on three floats.
            if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(theta)):
                raise ValueError(f"true_pose must be finite, got {true_pose}")
            pose = np.array([x, y, wrap_scalar(theta)])
        else:
            pose = check_pose("true_pose", true_pose)
            pose[2] = wrap_angle(pose[2])
        return self.apply(Measurement(pose, 0))

    @abc.abstractmethod
    def apply(self, m):
        """Gives this stage's output for the Measurement (or None) from the stage before."""

    def covariance(self):
        """Gives the Gaussian covariance (3, 3) this stage adds: m², m², rad²."""
        return np.zeros((POSE_DIM, POSE_DIM))

    def _draw(self):
        if self._rng is None:
            raise RuntimeError(f"{type(self).__name__}: call reset(random_state) before use")
        return self._rng


class Exact(NoiseModel):
    """The exact pose, delivered every cycle with no delay."""

    def apply(self, m):
        return m

    def __repr__(self):
        return "Exact()"


class GaussianPose(NoiseModel):
    """Independent Gaussian noise: sigma_xy (m) on x and on y, sigma_theta (rad) on the heading,
    which is wrapped back to [-pi, pi)."""

    def __init__(self, sigma_xy, sigma_theta):
        self.sigma_xy = check_sigma("sigma_xy", sigma_xy)
        self.sigma_theta = check_sigma("sigma_theta", sigma_theta)
        self._scale = np.array([self.sigma_xy, self.sigma_xy, self.sigma_theta])

    def apply(self, m):
        # Drawn even for a lost frame, so that later stages see the same stream either way.
        e = self._draw().standard_normal(POSE_DIM) * self._scale
        if m is None:
            return None
        z = m.z + e
        z[2] = wrap_scalar(float(z[2]))
        return Measurement(z, m.delay_cycles)

    def covariance(self):
        return np.diag(self._scale ** 2)

    def __repr__(self):
        return f"GaussianPose(sigma_xy={self.sigma_xy}, sigma_theta={self.sigma_theta})"


class Dropout(NoiseModel):
    """Each frame is lost with probability p."""

    def __init__(self, p):
        self.p = check_probability("p", p)

    def apply(self, m):
        lost = self._draw().random() < self.p
        return None if lost else m

    def __repr__(self):
        return f"Dropout(p={self.p})"


class Latency(NoiseModel):
    """Each frame arrives n_cycles control cycles late (its delay_cycles grows by n_cycles); the
    first n_cycles cycles of an episode deliver nothing."""

    def __init__(self, n_cycles):
        if isinstance(n_cycles, bool) or not float(n_cycles).is_integer() or n_cycles < 0:
            raise ValueError(f"n_cycles must be an integer >= 0, got {n_cycles}")
        self.n_cycles = int(n_cycles)
        self._queue = collections.deque()

    def reset(self, random_state):
        self._clear()          # needs no randomness, but takes the same call

    def _clear(self):
        self._queue = collections.deque([None] * self.n_cycles)

    def apply(self, m):
        if self.n_cycles == 0:
            return m
        if len(self._queue) != self.n_cycles:
            raise RuntimeError("Latency: call reset(random_state) before use")
        self._queue.append(None if m is None else Measurement(m.z, m.delay_cycles + self.n_cycles))
        return self._queue.popleft()

    def __repr__(self):
        return f"Latency(n_cycles={self.n_cycles})"


class Outliers(NoiseModel):
    """With probability p a measurement jumps: its position by jump_xy_m (m) in a uniformly random
    direction, its heading by jump_theta_rad (rad) with a random sign."""

    def __init__(self, p, jump_xy_m, jump_theta_rad=0.0):
        self.p = check_probability("p", p)
        self.jump_xy_m = check_sigma("jump_xy_m", jump_xy_m)
        self.jump_theta_rad = check_sigma("jump_theta_rad", jump_theta_rad)

    def apply(self, m):
        rng = self._draw()
        u, direction, sign = rng.random(), rng.random() * 2.0 * math.pi, rng.random()
        if m is None or u >= self.p:
            return m
        z = m.z.copy()
        z[0] += self.jump_xy_m * math.cos(direction)
        z[1] += self.jump_xy_m * math.sin(direction)
        z[2] = wrap_angle(z[2] + (self.jump_theta_rad if sign < 0.5 else -self.jump_theta_rad))
        return Measurement(z, m.delay_cycles)

    def __repr__(self):
        return f"Outliers(p={self.p}, jump_xy_m={self.jump_xy_m}, jump_theta_rad={self.jump_theta_rad})"


class Composed(NoiseModel):
    """Stages applied left to right; they share one generator, drawn from in stage order."""

    def __init__(self, *stages):
        flat = []
        for s in stages:
            if not isinstance(s, NoiseModel):
                raise TypeError(f"compose takes noise models, got {type(s).__name__}")
            flat.extend(s.stages if isinstance(s, Composed) else [s])
        self.stages = tuple(flat)

    def reset(self, random_state):
        rng = as_generator(random_state)
        for s in self.stages:
            s.reset(rng)

    def apply(self, m):
        for s in self.stages:
            m = s.apply(m)
        return m

    def covariance(self):
        return sum((s.covariance() for s in self.stages), np.zeros((POSE_DIM, POSE_DIM)))

    @property
    def delay_cycles(self):
        """Total latency of the stages, in control cycles."""
        return sum(s.n_cycles for s in self.stages if isinstance(s, Latency))

    def __repr__(self):
        return "compose(" + ", ".join(map(repr, self.stages)) + ")"


def compose(*models):
    """Gives one model applying the given ones left to right (the output of one feeds the next)."""
    return Composed(*models)
