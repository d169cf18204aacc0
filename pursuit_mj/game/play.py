"""One game of a pursuer against the task's evader: `run_game(env, pursuer) -> GameResult`."""

import dataclasses
import typing

import numpy as np

from pursuit_mj.game import intercept, referee

_NAN5 = np.full(5, np.nan)
_NAN55 = np.full((5, 5), np.nan)
# Trajectory keys, one row per control cycle (at P's decision).
TRAJECTORY_KEYS = ("time", "pursuer_pose", "evader_pose", "evader_velocity", "ball",
                   "evader_has_ball", "evader_measured", "filter_mean", "filter_cov", "wheels",
                   "action", "omega", "observed_action", "situation", "evader_omega",
                   "evader_shoot", "contact")
# What a team game records beside them: every pursuer's pose and action, P0 first.
TEAM_TRAJECTORY_KEYS = ("pursuer_poses", "actions")


@dataclasses.dataclass
class GameResult:
    """How a game ended and what happened in it.

    outcome: one of `intercept.OUTCOMES` ('capture', 'ball_out', 'ball_stopped', 'goal',
    'timeout', 'pursuer_foul', 'evader_foul'); pursuer_won: True for those of
    `intercept.PURSUER_WINS`; duration: game time in s; call: the referee's `Call` where a foul
    ended the game (who, when, why, the contact's closing speeds), else None; trajectory: dict
    of numpy arrays, one row per control cycle at P's decision:
      time (s); pursuer_pose, evader_pose (true x m, y m, theta rad); evader_velocity (true
      v m/s, omega rad/s); ball (true x, y m,
      vx, vy m/s); evader_has_ball (bool); evader_measured (E's pose as P received it);
      wheels (P's command, rad/s); action (index of P's action, -1 for a steering law);
      omega (P's chosen yaw rate, rad/s); observed_action (virtual action P observed, -1 if
      none); situation (P's situation, -1 if none); evader_omega, evader_shoot (the command E
      executed in that cycle); filter_mean (5,) and filter_cov (5, 5), P's estimate of E's
      x, y, theta, v, omega (NaN for a pursuer without a filter); contact (P's and E's bodies
      touch at the end of that cycle: E is being pushed).
    In a team game pursuer_pose, action and situation are P0's or the team's, wheels is
    (T, n, 2), omega NaN, and it records pursuer_poses (T, n, 3), every pursuer's true pose,
    and actions (T, n), every pursuer's action (-1 where none), P0 first; contact is any
    pursuer's with E.
    pursuer: the pursuer a foul or capture concerns ('pursuer' in the 1-v-1, 'pursuer_k' in a
    team game), else None.
    An observation reflects the cycle before it: observed_action[i + 1] is what P made of the
    command evader_omega[i].
    """

    outcome: str
    pursuer_won: bool
    duration: float
    trajectory: dict
    call: typing.Optional[referee.Call] = None
    pursuer: typing.Optional[str] = None


def run_game(env, pursuer, reset_pursuer=True):
    """Plays one game of `pursuer` (callable on a TimeStep) in `env` (an intercept environment)
    from env.reset() to the end; pursuer.reset() first unless reset_pursuer is False.

    After env.reset() the task's referee is handed to the pursuer, where it has a
    `use_referee(referee)` method (the shipped pursuers do): P plans on the capture zone that
    the task judges, whatever the task's capture_zone_* arguments."""
    game = Game(env, pursuer, reset_pursuer)
    while not game.over:
        game.stepped(env.step(game.command()))
    return game.result()


class Game:
    """One game in progress, cycle by cycle: what `run_game` loops over, and what
    `pursuit_mj.game.lockstep` steps many of at once.

        game = Game(env, pursuer)             # env.reset(), the referee handed over
        while not game.over:
            game.stepped(env.step(game.command()))
        result = game.result()

    `command()` asks the pursuer for this cycle's wheels and records the cycle's row (the true
    state, P's view and decision); `stepped(timestep)` takes the env's step that followed and
    records what E did and whether the bodies touched."""

    def __init__(self, env, pursuer, reset_pursuer=True):
        if reset_pursuer and callable(getattr(pursuer, "reset", None)):
            pursuer.reset()
        self.env, self.pursuer = env, pursuer
        self.rows = rows = {key: [] for key in TRAJECTORY_KEYS}
        self.timestep = env.reset()
        physics, task = env.physics, env.task
        self._referee = game_referee = getattr(task, "referee", None)
        if game_referee is not None and callable(getattr(pursuer, "use_referee", None)):
            pursuer.use_referee(game_referee)
        # The lists and read-outs bound once: these run every control cycle.
        self._lists = tuple(rows[key] for key in TRAJECTORY_KEYS)
        self._robots_touching = physics.robots_touching
        # The task reads the true state once per cycle (its `state`); the record reuses it.
        self._read_state = ((lambda: task.state) if hasattr(type(task), "state") else
                            (lambda: task.game_state(physics)))
        self._observer = getattr(pursuer, "observer", None)
        # A team game's extra rows; the 1-v-1 only tests this flag.
        self._team = getattr(task, "pursuers", 1) > 1
        if self._team:
            rows.update({key: [] for key in TEAM_TRAJECTORY_KEYS})

    @property
    def over(self):
        """True once the env has given its last TimeStep."""
        return self.timestep.last()

    def command(self, wheels=None):
        """This cycle's wheel command of the pursuer (an array), its row recorded; `wheels`:
        the command the pursuer has given already this cycle (lockstep), else it is asked."""
        timestep = self.timestep
        (time_, pursuer_pose, evader_pose, evader_velocity, ball, evader_has_ball,
         evader_measured, filter_mean, filter_cov, wheels_, action, omega, observed_action,
         situation, _, _, _) = self._lists
        observation = timestep.observation
        if wheels is None:
            wheels = self.pursuer(timestep)
        wheels = np.asarray(wheels, dtype=float)
        decision = getattr(self.pursuer, "last_decision", None)
        state = self._read_state()
        p, e = state.pursuer, state.evader
        time_.append(state.time)
        pursuer_pose.append((p.x, p.y, p.theta))
        evader_pose.append((e.x, e.y, e.theta))
        evader_velocity.append((e.v, e.omega))
        ball.append(state.ball)
        evader_has_ball.append(bool(observation["evader_has_ball"][0] > 0.5))
        evader_measured.append(np.asarray(observation["evader_pose"], dtype=float))
        estimate = getattr(self._observer, "evader_estimate", None)
        if estimate is None:
            filter_mean.append(_NAN5)
            filter_cov.append(_NAN55)
        else:
            filter_mean.append(np.ravel(estimate.mean))
            filter_cov.append(np.asarray(estimate.cov))
        wheels_.append(wheels)
        if self._team:
            self.rows["pursuer_poses"].append([(q.x, q.y, q.theta) for q in state.pursuers])
            team_actions = getattr(decision, "actions", None) or (-1,) * len(state.pursuers)
            self.rows["actions"].append(team_actions)
            action.append(team_actions[0])
            omega.append(np.nan)
            observed_action.append(getattr(decision, "observed_action", -1))
            situation.append(getattr(decision, "situation", -1))
        elif decision:
            action.append(decision.action)
            omega.append(decision.omega_rad_s)
            observed_action.append(decision.observed_action)
            situation.append(decision.situation)
        else:
            action.append(-1)
            omega.append(np.nan)
            observed_action.append(-1)
            situation.append(-1)
        return wheels

    def stepped(self, timestep):
        """Takes the TimeStep of the env's step after `command()`: E's command and the contact
        of that cycle are recorded."""
        self.timestep = timestep
        evader_omega, evader_shoot, contact = self._lists[-3:]
        command = self.env.task.evader_command
        if command is not None:
            evader_omega.append(command.omega)
            evader_shoot.append(bool(command.shoot))
        else:
            evader_omega.append(np.nan)
            evader_shoot.append(False)
        contact.append(self._robots_touching())

    def result(self):
        """The GameResult of the game, once it is over."""
        task, game_referee = self.env.task, self._referee
        outcome = task.outcome or "timeout"
        trajectory = {key: _array(key, values) for key, values in self.rows.items()}
        call = getattr(game_referee, "call", None)
        return GameResult(outcome, outcome in intercept.PURSUER_WINS,
                          float(self.env.physics.data.time), trajectory, call,
                          _concerned(outcome, call, game_referee))


def _concerned(outcome, call, game_referee):
    """The pursuer a foul (the call's) or a capture (the referee's captured_by) concerns."""
    if call is not None:
        return call.pursuer
    if outcome == "capture":
        return getattr(game_referee, "captured_by", None)
    return None


def _array(key, values):
    if key == "pursuer_poses":
        return np.asarray(values, dtype=float).reshape(len(values), -1, 3)
    if key == "actions":
        return np.asarray(values, dtype=np.int64).reshape(len(values), -1)
    if key == "wheels" and values and np.ndim(values[0]) == 2:    # a team's (n, 2) a cycle
        return np.asarray(values, dtype=float)
    if key in ("action", "observed_action", "situation"):
        return np.asarray(values, dtype=np.int64)
    if key in ("evader_has_ball", "evader_shoot", "contact"):
        return np.asarray(values, dtype=bool)
    width = {"pursuer_pose": 3, "evader_pose": 3, "evader_velocity": 2, "evader_measured": 3,
             "ball": 4, "wheels": 2, "filter_mean": 5}
    if key == "filter_cov":
        return np.asarray(values, dtype=float).reshape(-1, 5, 5)
    if key in width:
        return np.asarray(values, dtype=float).reshape(-1, width[key])
    return np.asarray(values, dtype=float)
