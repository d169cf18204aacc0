"""The bounds each observed quantity has in a game: those of the task's observation spec (so that
a Gymnasium wrapper such as Shimmy's gets finite Boxes) and of the learners' spaces in
`pursuit_mj.multiagent`, worked out in this one place.

What the game allows: a robot stays within the field grown by the farthest either robot drives
in the time limit (the faster speed limit x the time limit, + 1 m); the ball within the field
grown by one control cycle at its top speed (+ 0.5 m), as the game ends when it leaves; speeds
and turn rates within every robot's wheel-driven top speed added (a push adds the others' to a
robot's own); delays within the noise model's latency (at least 1); time within the time limit.
"""

import math

import numpy as np

from estimation import noise
from pursuit_mj.game import scenario

ROBOT_MARGIN_M = 1.0
BALL_MARGIN_M = 0.5
# The kinds of entry, matched against the end of an observation key in this order.
KINDS = ("fresh", "delay", "ball_position", "pose", "velocity", "evader_has_ball", "time")


def by_kind(task, physics, cycle_s):
    """{kind: (low, high)} (lists, one number per entry of that kind) for a game of `task` (an
    `intercept.Intercept`) on `physics`, with control cycles of `cycle_s` seconds."""
    reach = max(task.pursuer_speed_mps, task.evader_speed_mps) * task.time_limit_s \
        + ROBOT_MARGIN_M
    ball_reach = max(task.shot_speed_mps, task.pursuer_speed_mps, task.evader_speed_mps) \
        * cycle_s + BALL_MARGIN_M
    # Every robot's top speed added: the most a push (or a team's pushes) can add to a robot's.
    geometry = [physics.geometry(name) for name in physics.robot_names]
    top_speed = sum(g.max_wheel_speed_rad_s * g.wheel_radius_m for g in geometry)
    top_rate = sum(2.0 * g.max_wheel_speed_rad_s * g.wheel_radius_m / g.track_m
                   for g in geometry)
    delay = max_delay_cycles(task.observation_noise, task.time_limit_s / cycle_s)
    length, width = scenario.FIELD_LENGTH_M, scenario.FIELD_WIDTH_M
    return {
        "pose": ([-reach, -reach, -math.pi], [length + reach, width + reach, math.pi]),
        "velocity": ([-top_speed, -top_rate], [top_speed, top_rate]),
        "ball_position": ([-ball_reach, -ball_reach], [length + ball_reach, width + ball_reach]),
        # At least 1: a bound equal to its low would say the entry carries nothing.
        "fresh": ([0.0], [1.0]), "delay": ([0.0], [float(max(delay, 1))]),
        "evader_has_ball": ([0.0], [1.0]), "time": ([0.0], [task.time_limit_s]),
        # The ball's velocity (a learner's state, not an observation): a shot or a robot's speed.
        "ball_velocity": ([-max(task.shot_speed_mps, top_speed)] * 2,
                          [max(task.shot_speed_mps, top_speed)] * 2),
    }


def of_entry(bounds, key, size):
    """(low, high) arrays of the observation entry `key` of `size` numbers, from `by_kind`'s
    `bounds`; ValueError where its kind is unknown or has another size."""
    kind = next((kind for kind in KINDS if key.endswith(kind)), None)
    if kind is None or len(bounds[kind][0]) != size:
        raise ValueError(f"no bounds known for the observation entry {key!r} ({size} numbers)")
    return np.array(bounds[kind][0], dtype=float), np.array(bounds[kind][1], dtype=float)


def box(bounds, sizes):
    """(low, high) arrays of the observation `sizes` ({key: size}, in order) laid end to end."""
    parts = [of_entry(bounds, key, size) for key, size in sizes.items()]
    return np.concatenate([low for low, _ in parts]), np.concatenate([high for _, high in parts])


def max_delay_cycles(model, game_cycles):
    """The largest delay in control cycles that noise `model` can report: its latency for the
    estimation package's models, the game's length in cycles for a stage of any other kind."""
    if isinstance(model, noise.Composed):
        return sum(max_delay_cycles(stage, game_cycles) for stage in model.stages)
    if isinstance(model, noise.Latency):
        return model.n_cycles
    if type(model) in (noise.Exact, noise.GaussianPose, noise.Dropout, noise.Outliers):
        return 0
    return int(math.ceil(game_cycles))
