"""The play camera's promise, checked cycle by cycle: every robot's footprint corners at the
floor and at its top, and the ball, project inside the frame below the caption."""

import numpy as np

from pursuit_mj.experiments import render
from pursuit_mj.world import footprint


def _corners(physics, name, top_m):
    x, y, heading = physics.pose(name)
    size = footprint.footprint(name)
    points = []
    for along, across in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
        dx, dy = along * size.half_length_m, across * size.half_width_m
        corner = (x + dx * np.cos(heading) - dy * np.sin(heading),
                  y + dx * np.sin(heading) + dy * np.cos(heading))
        points += [(*corner, 0.0), (*corner, top_m)]
    return points


def play_keeping_every_robot_in_frame(env, timestep, policy, camera, framing, width, height):
    """Plays `env` from `timestep` with `policy` to the game's end, posing `camera` (a dm_control
    MovableCamera) as the play camera every cycle and asserting that what the module's text says
    lies in the frame; returns the cycles played."""
    physics = env.physics
    top_m = {name: physics.named.data.geom_xpos[f"{name}_shell"][2]
             + physics.named.model.geom_size[f"{name}_shell"][2] for name in physics.robot_names}
    cycles = 0
    while not timestep.last():
        lookat, distance_m = framing(render.play_points(physics), physics.time())
        camera.set_pose(lookat, distance_m, framing.AZIMUTH_DEG, framing.ELEVATION_DEG)
        points = [physics.named.data.geom_xpos["ball"]]
        for name in physics.robot_names:
            points += _corners(physics, name, top_m[name])
        pixels, depth = render.project(camera, points)
        assert np.all(depth > 0)
        assert np.all((pixels[:, 0] >= 0) & (pixels[:, 0] <= width - 1)), physics.time()
        assert np.all((pixels[:, 1] >= render.caption_height(height))
                      & (pixels[:, 1] <= height - 1)), physics.time()
        timestep = env.step(policy(timestep))
        cycles += 1
    return cycles
