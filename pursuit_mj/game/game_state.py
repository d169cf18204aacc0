"""The true state of a game as an evader sees it, and the command an evader gives back.

Any object with `reset(random_state)` and `__call__(state: GameState) -> EvaderCommand` can play E.
"""

import math
import numbers
import typing


class RobotState(typing.NamedTuple):
    """A robot's pose and body velocity: x, y in m; theta in rad; v in m/s; omega in rad/s."""

    x: float
    y: float
    theta: float
    v: float
    omega: float


class BallState(typing.NamedTuple):
    """The ball's centre (x, y) in m and its velocity (vx, vy) in m/s."""

    x: float
    y: float
    vx: float
    vy: float


class GameState(typing.NamedTuple):
    """The true state at game time `time` (s). Read-only: a NamedTuple of NamedTuples.

    `pursuer` is P (in a team game P0, the first pursuer); `other_pursuers` holds the team's
    others in order (P1, ...), empty in the 1-v-1 game, so that the five-field construction
    GameState(time, pursuer, evader, ball, evader_has_ball) stays the 1-v-1 state. Read every
    pursuer through `pursuers`; `GameState.of_team` builds a state from the whole team."""

    time: float
    pursuer: RobotState
    evader: RobotState
    ball: BallState
    evader_has_ball: bool
    other_pursuers: tuple[RobotState, ...] = ()

    @property
    def pursuers(self):
        """Every pursuer's RobotState, P0 first: (pursuer,) in the 1-v-1 game."""
        return (self.pursuer,) + self.other_pursuers

    @classmethod
    def of_team(cls, time, pursuers, evader, ball, evader_has_ball):
        """The GameState of a game with `pursuers` (a sequence of RobotState, P0 first, at least
        one); the other arguments as the fields. Raises ValueError or TypeError otherwise."""
        try:
            team = tuple(pursuers)
        except TypeError:
            raise TypeError(f"GameState.of_team: pursuers must be a sequence of RobotState, got "
                            f"{type(pursuers).__name__}: {pursuers!r}") from None
        if not team:
            raise ValueError("GameState.of_team: pursuers must hold at least one RobotState, "
                             "got none")
        for k, pursuer in enumerate(team):
            if not isinstance(pursuer, RobotState):
                raise TypeError(f"GameState.of_team: pursuers[{k}] must be a RobotState, got "
                                f"{type(pursuer).__name__}: {pursuer!r}")
        return cls(time, team[0], evader, ball, evader_has_ball, team[1:])


class EvaderCommand(typing.NamedTuple):
    """E's command for the next control cycle: forward speed v (m/s), yaw rate omega (rad/s) and
    whether to shoot. The task clips v and omega to E's limits."""

    v: float
    omega: float
    shoot: bool = False


def check_command(command):
    """Returns `command` if it is an EvaderCommand with finite numbers, else raises TypeError or
    ValueError saying what is wrong."""
    if not isinstance(command, EvaderCommand):
        raise TypeError(f"the evader must return an EvaderCommand, got {type(command).__name__}: "
                        f"{command!r}")
    v, omega = command.v, command.omega
    if type(v) is float and type(omega) is float and math.isfinite(v) and math.isfinite(omega):
        return command      # the usual command, every control cycle
    for field in ("v", "omega"):
        value = getattr(command, field)
        if (isinstance(value, bool) or not isinstance(value, numbers.Real)
                or not math.isfinite(value)):
            raise ValueError(f"the evader's EvaderCommand.{field} must be a finite number, "
                             f"got {value!r}")
    return command
