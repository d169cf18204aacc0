"""BatchWorld: each row is the 1-v-1's Physics to the last bit, and bad arguments are refused."""

import math

import numpy as np
import pytest

from pursuit_mj.world import batch, physics

CYCLES = 30
SHOT_CYCLE = 3


def _wheels(row, cycle):
    """(P's, E's) wheel commands in rad/s of `row` at control cycle `cycle`."""
    if row == 3:                                  # P drives straight into E, who stands
        return (25.0, 25.0), (0.0, 0.0)
    turn = 8.0 * math.sin(0.3 * cycle + row)
    return (15.0 - turn, 15.0 + turn), (10.0 + 0.5 * turn + row, 10.0 - 0.5 * turn)


def _start(row, reset, set_pose, start_dribble):
    """The row's start: home; E dribbles in rows 1 to 3; P out of the shot's way in row 2, close
    in front of E in row 3."""
    reset()
    if row == 2:
        set_pose("pursuer", 7.5, 4.5, math.pi / 2)
    if row == 3:
        set_pose("pursuer", 5.45, 2.5, math.pi)
    if row >= 1:
        start_dribble()


def _reference(row):
    """(qpos, qvel) of the single Physics after each cycle of `row`'s commands, and whether
    the ball rolled, E dribbled and P touched E in each cycle."""
    single = physics.Physics.load()
    home = single.model.name2id("home", "key")
    _start(row, lambda: single.reset(keyframe_id=home), single.set_pose, single.start_dribble)
    states, seen = [], []
    for cycle in range(CYCLES):
        if row == 2 and cycle == SHOT_CYCLE:
            single.shoot()
        p, e = _wheels(row, cycle)
        single.set_wheel_speeds("pursuer", p)
        single.set_wheel_speeds("evader", e)
        single.step(batch.CYCLE_STEPS)
        states.append((single.data.qpos.copy(), single.data.qvel.copy()))
        seen.append((single.dribbling, single.robots_touching(), single.ball_state()))
    return states, seen


def test_each_row_is_the_single_physics_to_the_last_bit():
    rows = 4
    world = batch.BatchWorld(rows)
    for row in range(rows):
        _start(row, lambda: world.reset_row(row), lambda *pose: world.set_pose(row, *pose),
               lambda: world.start_dribble(row))
    references = [_reference(row) for row in range(rows)]
    qpos, qvel = world._qpos, world._qvel
    for cycle in range(CYCLES):
        if cycle == SHOT_CYCLE:
            world.shoot(2)
        commands = [_wheels(row, cycle) for row in range(rows)]
        world.set_wheel_speeds("pursuer", np.array([p for p, _ in commands]))
        world.set_wheel_speeds("evader", np.array([e for _, e in commands]))
        world.step_cycle()
        for row, (states, _) in enumerate(references):
            np.testing.assert_array_equal(qpos[row], states[cycle][0], f"row {row} {cycle}")
            np.testing.assert_array_equal(qvel[row], states[cycle][1], f"row {row} {cycle}")
    # The rows did what they are there for: E dribbled throughout in row 1, the shot rolled
    # free to a stop in row 2, P pushed E in row 3.
    seen = [s for _, s in references]
    assert all(dribbling for dribbling, _, _ in seen[1])
    assert not any(dribbling for dribbling, _, _ in seen[2][SHOT_CYCLE:])
    assert math.hypot(*seen[2][SHOT_CYCLE + 5][2][2:]) > 1.0   # rolling free, force held
    assert math.hypot(*seen[2][-1][2][2:]) < 0.01                 # and stopped: every step
    assert any(touching for _, touching, _ in seen[3])
    np.testing.assert_array_equal(world.dribbling(), [False, True, False, True])


def test_read_outs_are_the_single_physics_read_outs():
    world = batch.BatchWorld(2)
    single = physics.Physics.load()
    single.reset(keyframe_id=single.model.name2id("home", "key"))
    for row in range(2):
        world.reset_row(row)
    world.start_dribble(1)
    single.start_dribble()
    world.set_wheel_speeds("evader", [[5.0, 12.0], [5.0, 12.0]])
    single.set_wheel_speeds("evader", (5.0, 12.0))
    for _ in range(5):
        world.step_cycle()
        single.step(batch.CYCLE_STEPS)
    np.testing.assert_allclose(world.poses("evader")[1], single.pose("evader"), rtol=0, atol=1e-12)
    np.testing.assert_allclose(world.body_velocities("evader")[1], single.body_velocity("evader"),
                               rtol=0, atol=1e-12)
    np.testing.assert_array_equal(world.ball_states()[1], single.ball_state())
    np.testing.assert_array_equal(world.times_s(), [single.data.time] * 2)
    assert world.poses("pursuer").shape == (2, 3) and world.ball_states().shape == (2, 4)


def test_wheel_commands_are_clipped_to_the_ctrlrange():
    world = batch.BatchWorld(2)
    world.set_wheel_speeds("pursuer", [[1e6, -1e6], [3.0, -4.0]])
    high = world.model.actuator("pursuer_left_wheel").ctrlrange[1]
    low = world.model.actuator("pursuer_right_wheel").ctrlrange[0]
    np.testing.assert_array_equal(world._ctrl[:, world._robots["pursuer"].actuators],
                                  [[high, low], [3.0, -4.0]])


@pytest.mark.parametrize("n", [0, -1, 2.0, True, "4"])
def test_a_bad_row_count_is_refused_by_name(n):
    with pytest.raises(ValueError, match=r"^n must be an int >= 1"):
        batch.BatchWorld(n)


def test_bad_robots_wheels_and_rows_are_refused_by_name():
    world = batch.BatchWorld(3)
    with pytest.raises(ValueError, match=r"robot must be one of .*'pursuer', 'evader'.*'goalie'"):
        world.set_wheel_speeds("goalie", np.zeros((3, 2)))
    with pytest.raises(ValueError, match=r"robot must be one of"):
        world.poses("goalie")
    with pytest.raises(ValueError, match=r"wheels for 'evader' must have shape \(3, 2\).*\(2,\)"):
        world.set_wheel_speeds("evader", np.zeros(2))
    with pytest.raises(ValueError, match=r"wheels for 'evader' must have shape \(3, 2\)"):
        world.set_wheel_speeds("evader", np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r"wheels for 'pursuer' must be finite"):
        world.set_wheel_speeds("pursuer", [[0.0, 1.0], [math.nan, 0.0], [0.0, 0.0]])
    with pytest.raises(ValueError, match=r"row must be an int from 0 to 2, got 3"):
        world.shoot(3)
    with pytest.raises(ValueError, match=r"row must be an int from 0 to 2, got -1"):
        world.reset_row(-1)
