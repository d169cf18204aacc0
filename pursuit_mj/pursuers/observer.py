"""P's view of E and the ball: the filters behind a small interface, and the observed action.

A filter is any object with `reset(z0)` and `update(z, delay_cycles=0) -> estimate` whose
estimate has `.mean` (E: x m, y m, theta rad, v m/s, omega rad/s; the ball: x m, y m, vx m/s,
vy m/s); `estimation.filters` gives them (`ctrv_imm` for E by default, `ball` for the ball).
The policy takes factories (callables with no arguments that give a new filter), so another
filter plugs in without changing it.

The observed action (paper, section 3) is the virtual action nearest to E's turn rate as the
filter estimates it. It is given only on a cycle with a fresh measurement of E: on a dropout P
has learned nothing new about what E did.
"""

import math
import typing

import numpy as np

from pursuit_mj.game import scenario
from pursuit_mj.pursuers.steps import FilterCall, run_steps

REQUIRED_KEYS = ("pursuer_pose", "evader_pose", "evader_pose_fresh", "evader_pose_delay",
                 "ball_position", "ball_position_fresh", "ball_position_delay",
                 "evader_has_ball")


def default_evader_filter():
    """The shipped E filter: estimation's CTRV IMM (two UKFs, low and high turn-rate noise) at
    the control period, assuming the task's default vision noise (scenario's sigmas), as a
    track of a batch filter (`estimation.batch_filters.BatchTrack`: alone a batch of one, in
    lockstep a row of the games' shared batch; the numbers of filterpy's `filters.make(
    "ctrv_imm", ...)`, which it runs where the view comes late). Of the
    filters, the IMM is the one that meets the manoeuvring targets (omega RMSE under half the
    finite difference's, identification >= 80 %, NEES <= 10 at sigma 0.03, on segments of 1.5 s
    and longer: tests/test_estimation_manoeuvring.py) and identifies more of E's actions in the
    game, at several times the single UKF's cost a cycle (the README's estimation table has the
    measured figures; `filters.make("ctrv_ukf", ...)` remains one argument away)."""
    from estimation import batch_filters, noise
    return batch_filters.BatchTrack(
        "ctrv_imm", dt=scenario.CONTROL_PERIOD_S,
        measurement_noise=noise.GaussianPose(scenario.OBSERVATION_SIGMA_XY_M,
                                             scenario.OBSERVATION_SIGMA_THETA_RAD))


def default_ball_filter():
    """The shipped ball filter: estimation's rolling-ball Kalman filter with the game's
    deceleration, as a track of a batch filter (as `default_evader_filter`)."""
    from estimation import batch_filters, noise
    return batch_filters.BatchTrack(
        "ball", dt=scenario.CONTROL_PERIOD_S,
        measurement_noise=noise.GaussianPose(scenario.OBSERVATION_SIGMA_XY_M,
                                             scenario.OBSERVATION_SIGMA_THETA_RAD),
        deceleration_mps2=scenario.BALL_DECELERATION_MPS2)


def default_identify(omega_rad_s, virtual_actions_rad_s):
    """estimation's nearest virtual action (index; ties to the lower index)."""
    from estimation import identification
    return identification.nearest_virtual_action(omega_rad_s, virtual_actions_rad_s)


def check_observation(observation, keys=REQUIRED_KEYS, who="the pursuer"):
    """Raises KeyError naming the first key of `keys` that `observation` lacks (and, where a
    lone pursuer meets a team task or a team a lone one, saying which is which)."""
    for key in keys:
        if key not in observation:
            hint = ""
            if key == "pursuer_pose" and "pursuer_0_pose" in observation:
                hint = ("; this is a team task's observation (pursuers=2): play it with "
                        "pursuers.make_team")
            elif key.startswith("pursuer_0_") and "pursuer_pose" in observation:
                hint = ("; this is a one-against-one task's observation: a team plays the "
                        "task loaded with task_kwargs={'pursuers': 2}")
            raise KeyError(f"the observation lacks {key!r}, which {who} needs; it has "
                           f"{sorted(observation)}{hint}")


class View(typing.NamedTuple):
    """P's belief this cycle: E's estimate (5,), the ball's estimate (4,), the observed virtual
    action (index) or None, the age of E's measurement (cycles), and whether E dribbles."""

    evader: np.ndarray
    ball: np.ndarray
    observed_action: typing.Optional[int]
    delay_cycles: int
    has_ball: bool


class Observer:
    """Runs P's two filters on each observation and names E's observed virtual action.

    `steps(observation, first)` is the work as a generator of the filter calls it needs
    (`pursuers.steps`), so that lockstep runs the calls of many games together, in batch calls
    of their tracks.

    The factories are called once, at the first game; every game after starts new tracks on
    the same filters with their `reset(z0)` (a filter's reset starts a track afresh: a new
    filter costs about half a millisecond, as much as a game's reset).

    After a shot (and from the first step of a game that starts with the ball shot) the ball
    filter restarts from the ball's measurement with the known shot speed along E's estimated
    heading as its initial velocity: the game's rule, better than starting at rest.
    """

    def __init__(self, evader_filter=default_evader_filter, ball_filter=default_ball_filter,
                 identify=default_identify,
                 virtual_actions_rad_s=scenario.EVADER_VIRTUAL_ACTIONS_RAD_S,
                 shot_speed_mps=scenario.SHOT_SPEED_MPS):
        for name, factory in (("evader_filter", evader_filter), ("ball_filter", ball_filter),
                              ("identify", identify)):
            if not callable(factory):
                raise TypeError(f"{name} must be callable, got {factory!r}")
        self._make_evader_filter = evader_filter
        self._make_ball_filter = ball_filter
        self._identify = identify
        self.virtual_actions_rad_s = np.asarray(virtual_actions_rad_s, dtype=float)
        self.shot_speed_mps = float(shot_speed_mps)
        self._evader = self._ball = None      # made on the first game, restarted on the next
        self._tracking = False
        self._evader_mean = self._ball_mean = None
        self._had_ball = None
        self.evader_estimate = None   # the E filter's latest Estimate (mean, cov), for evaluation
        self._actions_checked = self._action_values = None

    def reset(self):
        """Forgets the track: the next `update` must be a game's first."""
        self._tracking = False
        self._had_ball = None

    def update(self, observation, first):
        """The View after this cycle's observation (dict of arrays as the task gives);
        first: True on a game's first step (the filters restart)."""
        return run_steps(self.steps(observation, first))

    def steps(self, observation, first, keys=REQUIRED_KEYS):
        """`update`'s work as a generator: it yields each filter call it needs (a
        `steps.FilterCall`), is sent that call's result, and returns the View. `update` runs
        the calls one by one; lockstep runs those of many games together."""
        check_observation(observation, keys)
        z_e = np.asarray(observation["evader_pose"], dtype=float)
        z_b = np.asarray(observation["ball_position"], dtype=float)[:2]
        fresh_e = bool(observation["evader_pose_fresh"][0] > 0.5)
        fresh_b = bool(observation["ball_position_fresh"][0] > 0.5)
        delay_e = int(round(float(observation["evader_pose_delay"][0])))
        delay_b = int(round(float(observation["ball_position_delay"][0])))
        has_ball = bool(observation["evader_has_ball"][0] > 0.5)
        observed = None
        if first or not self._tracking:
            if self._evader is None:
                self._evader = self._make_evader_filter()
                self._ball = self._make_ball_filter()
            self._tracking = True
            self.evader_estimate = yield FilterCall(self._evader, "reset", z_e, delay_e)
            self._evader_mean = _mean(self.evader_estimate,
                                      np.r_[z_e, scenario.EVADER_SPEED_MPS, 0.0])
            self._ball_mean = _mean((yield FilterCall(self._ball, "reset", z_b, delay_b)),
                                    np.r_[z_b, 0.0, 0.0])
            if not has_ball:
                yield from self._restart_ball(z_b, delay_b)
        else:
            estimate = yield FilterCall(self._evader, "update", z_e if fresh_e else None,
                                        delay_e if fresh_e else 0)
            self.evader_estimate = estimate if estimate is not None else self.evader_estimate
            self._evader_mean = _mean(estimate, self._evader_mean)
            # While E dribbles, E's filter is P's view of the ball too, and the ball's filter
            # restarts at the shot: tracking the ball before then would be dead work.
            if self._had_ball and not has_ball:
                yield from self._restart_ball(z_b, delay_b)
            elif not has_ball:
                estimate = yield FilterCall(self._ball, "update", z_b if fresh_b else None,
                                            delay_b if fresh_b else 0)
                self._ball_mean = _mean(estimate, self._ball_mean)
            if fresh_e:
                observed = self._observed_action(float(self._evader_mean[4]))
        self._had_ball = has_ball
        return View(self._evader_mean.copy(), self._ball_mean.copy(), observed, delay_e,
                    has_ball)

    def _observed_action(self, omega):
        actions = self.virtual_actions_rad_s
        if self._identify is not default_identify or not math.isfinite(omega):
            return int(self._identify(omega, actions))
        if self._actions_checked is not actions:
            # default_identify's checks, once for these actions; invalid ones go to it (raises).
            values = np.asarray(actions, dtype=float)
            if values.ndim != 1 or values.size == 0 or not np.isfinite(values).all():
                return int(self._identify(omega, actions))
            self._actions_checked, self._action_values = actions, values.tolist()
        # np.argmin(|omega - actions|) on plain floats: the first of equal distances wins.
        best, best_distance = 0, math.inf
        for i, a in enumerate(self._action_values):
            distance = abs(omega - a)
            if distance < best_distance:
                best, best_distance = i, distance
        return best

    def _restart_ball(self, z_b, delay_b):
        """The ball filter's restart at a shot (steps of `steps`)."""
        heading = float(self._evader_mean[2])
        velocity = self.shot_speed_mps * np.array([np.cos(heading), np.sin(heading)])
        try:
            estimate = yield FilterCall(self._ball, "reset", z_b, delay_b, velocity)
        except TypeError:       # a ball filter without a velocity prior
            estimate = yield FilterCall(self._ball, "reset", z_b, delay_b)
        self._ball_mean = _mean(estimate, np.r_[z_b, velocity])


def _mean(estimate, fallback):
    """The estimate's mean as a float array, or `fallback` where the filter gave none (before
    its first measurement)."""
    if estimate is None:
        return np.asarray(fallback, dtype=float)
    mean = np.asarray(estimate.mean, dtype=float).ravel()
    if mean.size != np.size(fallback):
        raise ValueError(f"a filter gave a mean of {mean.size} numbers, expected "
                         f"{np.size(fallback)}")
    return mean


class Decision(typing.NamedTuple):
    """What a pursuer did this cycle, for the trajectory: the index of P's action (-1 for a
    continuous steering law), its omega (rad/s), the situation (-1 where none: after a shot or
    for a policy without situations), the observed virtual action (-1 where none) and the
    value of the chosen plan (NaN where none)."""

    action: int
    omega_rad_s: float
    situation: int
    observed_action: int
    value: float


class ObservingPursuer:
    """The part every pursuer shares: run the Observer on each TimeStep (restarting it on a
    game's first step) and turn a yaw rate into P's wheel angular velocities at P's constant
    speed, inside the wheels' limits."""

    name = "pursuer"

    def __init__(self, evader_filter=default_evader_filter, ball_filter=default_ball_filter,
                 identify=default_identify, speed_mps=scenario.PURSUER_SPEED_MPS,
                 max_omega_rad_s=scenario.PURSUER_MAX_OMEGA_RAD_S):
        from pursuit_mj.world import robot  # reads the model; kept out of the evaders' imports
        self.observer = Observer(evader_filter, ball_filter, identify)
        self.speed_mps = float(speed_mps)
        self.max_omega_rad_s = float(max_omega_rad_s)
        self.geometry = robot.default_geometry("pursuer")
        self.last_decision = None
        self.referee = None

    def use_referee(self, referee):
        """Plays under `referee` (a task's `Referee`, which run_game hands over after each
        env.reset()): its capture zone replaces the one P aims at. Built without one, P aims at
        the scenario's zone."""
        self.referee = referee
        self._use_capture_zone(referee.capture_zone)

    def _use_capture_zone(self, zone):
        """Hook: what a policy changes to aim at `zone` (a `CaptureZone`)."""

    def reset(self):
        """Start of a game: the filters restart; anything learned is kept."""
        self.observer.reset()
        self.last_decision = None

    def __call__(self, timestep):
        """P's wheel angular velocities (2,) rad/s for this TimeStep: the policy's
        `steps(timestep)` (this cycle's work as a generator of the calls it needs,
        `pursuers.steps`), each call made as it is asked for. A policy defines `steps`, or
        `__call__` in its place (then lockstep calls it as `run_game` does, sharing none of
        its calls)."""
        return run_steps(self.steps(timestep))

    def observe(self, timestep):
        """The View of this TimeStep, and P's pose (3,); raises KeyError naming a missing key."""
        return run_steps(self.observe_steps(timestep))

    def observe_steps(self, timestep):
        """`observe` as steps (`yield from` it in a policy's `steps`)."""
        observation = timestep.observation
        check_observation(observation, who=f"the {self.name} pursuer")
        first = bool(timestep.first())
        if first:
            self._start_game()
        view = yield from self.observer.steps(observation, first)
        return view, np.asarray(observation["pursuer_pose"], dtype=float)[:3]

    def _start_game(self):
        """Hook for what a policy clears at a game's first step."""

    def wheels(self, omega_rad_s, speed_mps=None):
        """(2,) wheel angular velocities (left, right) in rad/s for speed_mps (P's constant
        speed where None) and omega_rad_s clipped to P's limit; inside +-max wheel speed."""
        limit = self.max_omega_rad_s
        omega = min(max(float(omega_rad_s), -limit), limit)
        speed = self.speed_mps if speed_mps is None else float(speed_mps)
        left, right = self.geometry.wheel_speeds(speed, omega)
        limit = self.geometry.max_wheel_speed_rad_s
        return np.array([min(max(float(left), -limit), limit),
                         min(max(float(right), -limit), limit)])
