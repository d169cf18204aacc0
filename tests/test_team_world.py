"""The world for any number of pursuers: the team scene built from the robot's MJCF, its
read-outs for every robot and its per-pair contact sensors, measured in the simulator."""

import colorsys
import itertools
import math

import mujoco
import numpy as np
import pytest
from dm_control import mujoco as dm_mujoco

from pursuit_mj.world import footprint, robot, scene
from pursuit_mj.world.physics import Physics

TEAMS = (2, 3, 4)


@pytest.fixture(scope="module", params=TEAMS)
def team(request):
    return Physics.load(pursuers=request.param)


@pytest.fixture(scope="module")
def two():
    return Physics.load(pursuers=2)


def _park_all(physics):
    """Every robot at rest in its own corner, well apart, and the ball out of the way."""
    physics.reset()
    physics.set_robots_collide(True)
    for index, name in enumerate(physics.robot_names):
        physics.set_pose(name, 1.0 + 2.0 * index, 0.5, math.pi / 2)
        physics.set_wheel_speeds(name, (0.0, 0.0))
    physics.set_ball(9.0, 4.5)


def _drive_into(physics, first, second, collide=True):
    """Robot `first` drives at 1 m/s into robot `second`, parked 1 m ahead (0.5 m gap), with
    every other robot parked away; 1.5 s watched. Gives the per-pair contacts recorded."""
    _park_all(physics)
    physics.set_robots_collide(collide)
    physics.set_pose(first, 3.0, 3.0, 0.0)
    physics.set_pose(second, 4.0, 3.0, 0.0)
    physics.set_wheel_speeds(first, physics.wheel_speeds(1.0, 0.0, robot=first))
    for contacts in physics.pair_contacts.values():
        contacts.clear()
    physics.watch_robot_contact = True
    try:
        for _ in range(15):         # 15 control cycles of 20 physics steps
            physics.step(20)
    finally:
        physics.watch_robot_contact = False
    return {pair: list(contacts) for pair, contacts in physics.pair_contacts.items()}


# The scene -------------------------------------------------------------------------------------


def test_the_one_pursuer_scene_is_todays_scene_bit_for_bit():
    """Today's scene.xml, compiled by MuJoCo, and the pursuers=1 scene, stepped with the same
    random wheel commands and a watched P-E push: the same qpos, bit for bit, and the same
    contacts."""
    todays = Physics.from_model(dm_mujoco.wrapper.MjModel(
        mujoco.MjModel.from_xml_path(str(scene.SCENE_XML))))
    todays.set_ball_deceleration(todays.ball_deceleration_mps2)
    ones = Physics.load(pursuers=1)
    assert ones.robot_names == ("pursuer", "evader") and ones.pursuer_names == ("pursuer",)
    assert ones.robot_pairs == (("pursuer", "evader"),)
    rng = np.random.default_rng(7)
    low, high = ones.model.actuator_ctrlrange.T
    for physics in (todays, ones):
        physics.reset()
        physics.set_pose("pursuer", 4.0, 2.5, 0.0)
        physics.set_pose("evader", 5.0, 2.5, 0.0)
        physics.watch_robot_contact = True
    push = np.zeros((15, low.size))
    push[:, [ones.model.actuator(f"pursuer_{side}_wheel").id for side in ("left", "right")]] = 15
    commands = np.concatenate([push, rng.uniform(low, high, size=(25, low.size))])
    for command in commands:
        for physics in (todays, ones):
            physics.data.ctrl[:] = command
            physics.step(20)
    assert todays.data.qpos.tobytes() == ones.data.qpos.tobytes()
    assert todays.data.qvel.tobytes() == ones.data.qvel.tobytes()
    assert ones.robot_contacts == todays.robot_contacts and ones.robot_contacts   # a push
    assert ones.pair_contacts == {("pursuer", "evader"): ones.robot_contacts}


@pytest.mark.parametrize("pursuers", TEAMS)
def test_a_team_scene_compiles_and_steps_under_random_wheel_commands_without_warnings(pursuers):
    model = scene.load_model(pursuers=pursuers)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    rng = np.random.default_rng(pursuers)
    low, high = model.actuator_ctrlrange.T
    assert model.nu == 2 * (pursuers + 1)
    for step in range(int(3.0 / model.opt.timestep)):
        if step % 20 == 0:
            data.ctrl[:] = rng.uniform(low, high)
        mujoco.mj_step(model, data)
    assert [warning.number for warning in data.warning] == [0] * len(data.warning)
    assert np.isfinite(data.qpos).all()


@pytest.mark.parametrize("pursuers", TEAMS)
def test_a_team_scene_has_the_pursuers_and_the_evader_by_name(pursuers):
    names = tuple(f"pursuer_{i}" for i in range(pursuers))
    model = scene.load_model(pursuers=pursuers)
    assert scene.pursuer_names(pursuers) == names
    assert scene.robot_names(model) == names + ("evader",)
    for name in names + ("evader",):
        for element in (model.body(name), model.joint(f"{name}_root"), model.geom(f"{name}_shell"),
                        model.actuator(f"{name}_left_wheel"), model.site(f"{name}_dribbler"),
                        model.sensor(f"{name}_centre"), model.sensor(f"{name}_centre_velocity")):
            assert element.name.startswith(name)
    with pytest.raises(KeyError):
        model.body("pursuer")
    assert model.equality("dribble").id == 0       # E's dribbler is the 1-v-1's


@pytest.mark.parametrize("pursuers", TEAMS)
def test_each_team_robot_is_the_one_v_one_robot(pursuers):
    """Every pursuer attached in code, and E, have the 1-v-1 robot's masses, inertias, shapes,
    frictions, contact masks, joints and actuators."""
    ones, model = scene.scene_model(), scene.load_model(pursuers=pursuers)

    def robot_arrays(m, name):
        body = m.body(name).id
        bodies = np.flatnonzero(m.body_rootid == body)
        geoms = np.flatnonzero(np.isin(m.geom_bodyid, bodies))
        joints = np.flatnonzero(np.isin(m.jnt_bodyid, bodies))
        actuators = [m.actuator(f"{name}_{side}_wheel").id for side in ("left", "right")]
        return [m.body_mass[bodies], m.body_inertia[bodies], m.body_pos[bodies[1:]],
                m.geom_size[geoms], m.geom_pos[geoms], m.geom_friction[geoms],
                m.geom_contype[geoms], m.geom_conaffinity[geoms], m.geom_condim[geoms],
                m.geom_priority[geoms], m.jnt_type[joints], m.dof_damping[m.jnt_dofadr[joints]],
                m.dof_armature[m.jnt_dofadr[joints]], m.actuator_gainprm[actuators],
                m.actuator_biasprm[actuators], m.actuator_ctrlrange[actuators],
                m.actuator_forcerange[actuators]]

    reference = robot_arrays(ones, "pursuer")
    for name in scene.robot_names(model):
        for mine, theirs in zip(robot_arrays(model, name), reference):
            np.testing.assert_array_equal(mine, theirs)
        assert robot.RobotGeometry.from_model(model, name) == robot.default_geometry("pursuer")


@pytest.mark.parametrize("pursuers", TEAMS)
def test_the_home_keyframe_holds_the_team_starts(pursuers):
    """P's start for pursuer_0, the documented places for the others, E and the ball where the
    1-v-1 keyframe has them."""
    physics = Physics.load(pursuers=pursuers)
    model, data = physics.model.ptr, physics.data.ptr
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    starts = [(7.5, 2.5, math.pi), *scene.TEAM_START_POSES][:pursuers]
    assert starts[:2] == [(7.5, 2.5, math.pi), (9.0, 2.5, math.pi)][:pursuers]
    for name, start in zip(physics.pursuer_names, starts):
        assert physics.pose(name) == pytest.approx(start, abs=1e-12)
    assert physics.pose("evader") == pytest.approx((5.0, 2.5, 0.0), abs=1e-12)
    x, y, _, _ = physics.ball_state()
    assert (x, y) == pytest.approx(physics.dribble_point(), abs=1e-12)
    np.testing.assert_array_equal(model.key_qpos[0], model.qpos0)   # the bodies' own poses
    mujoco.mj_forward(model, data)
    assert data.ncon == 2 * (pursuers + 1) + 1      # only wheels and the ball on the floor
    assert not any(physics.pair_touching(*pair) for pair in physics.robot_pairs)


@pytest.mark.parametrize("pursuers", TEAMS)
def test_each_pursuer_wears_its_own_shade_of_the_pursuers_magenta(pursuers):
    ones, model = scene.scene_model(), scene.load_model(pursuers=pursuers)
    magenta = ones.mat_rgba[ones.material("pursuer_marker").id]
    colours = [model.mat_rgba[model.geom_matid[model.geom(f"{name}_marker").id]]
               for name in scene.pursuer_names(pursuers)]
    np.testing.assert_array_equal(colours[0], magenta)
    assert len({tuple(colour) for colour in colours}) == pursuers
    hue = colorsys.rgb_to_hsv(*magenta[:3])[0]
    for colour in colours:
        assert colorsys.rgb_to_hsv(*colour[:3])[0] == pytest.approx(hue, abs=0.01)


@pytest.mark.parametrize("bad", [0, 5, -1, 2.0, True, "2", None])
def test_a_bad_number_of_pursuers_is_refused_by_name(bad):
    with pytest.raises(ValueError, match=r"pursuers must be a whole number from 1 to 4, got"):
        scene.load_model(pursuers=bad)
    with pytest.raises(ValueError, match=r"pursuers must be a whole number from 1 to 4, got"):
        Physics.load(pursuers=bad)


# Read-outs for every robot -----------------------------------------------------------------------


def test_every_robot_drives_and_reads_out_by_its_own_name(team):
    """Each robot in turn, driven at (1.2 m/s, 0.5 rad/s) for 1.5 s while the others are
    commanded to stand: it tracks the command and only it moves."""
    for name in team.robot_names:
        _park_all(team)
        team.set_pose(name, 5.0, 2.5, 0.3)
        assert team.pose(name) == pytest.approx((5.0, 2.5, 0.3))
        wheels = team.wheel_speeds(1.2, 0.5, robot=name)
        team.set_wheel_speeds(name, wheels)
        ctrl = [team.data.ctrl[team.model.actuator(f"{name}_{side}_wheel").id]
                for side in ("left", "right")]
        assert tuple(ctrl) == wheels
        team.step(300)
        v, omega = team.body_velocity(name)
        assert (v, omega) == pytest.approx((1.2, 0.5), rel=0.03, abs=0.01)
        assert team.robot_state(name)[3:] == pytest.approx((v, omega))
        assert team.robot_state(name)[:3] == pytest.approx(team.pose(name))
        assert team.tilt(name) < math.radians(5.0)
        assert team.geometry(name) == robot.default_geometry(name)
        for other in team.robot_names:
            if other != name:
                assert team.body_velocity(other) == pytest.approx((0.0, 0.0), abs=1e-3)
                assert not team.touching_ball(other)


def test_a_robot_not_in_the_scene_is_refused_by_name_with_the_scenes_robots(team):
    listed = r"robot must be one of this scene's robots \('pursuer_0', 'pursuer_1'.*'evader'\)"
    for read_out in (team.pose, team.body_velocity, team.robot_state, team.geometry, team.tilt,
                     team.touching_ball, lambda name: team.set_pose(name, 1.0, 1.0, 0.0),
                     lambda name: team.set_wheel_speeds(name, (0.0, 0.0)),
                     lambda name: team.wheel_speeds(0.0, 0.0, robot=name)):
        with pytest.raises(ValueError, match=listed + r", got 'pursuer_7'"):
            read_out("pursuer_7")
    with pytest.raises(ValueError, match=r"robots \('pursuer', 'evader'\), got 'pursuer_0'"):
        Physics.load().pose("pursuer_0")
    with pytest.raises(ValueError, match="got 'pursuer'"):
        team.pose("pursuer")


def test_robot_names_are_tuples_read_from_the_model(team):
    count = len(team.pursuer_names)
    assert team.pursuer_names == tuple(f"pursuer_{i}" for i in range(count))
    assert team.robot_names == team.pursuer_names + ("evader",)
    assert team.robot_pairs == tuple((name, "evader") for name in team.pursuer_names) + tuple(
        itertools.combinations(team.pursuer_names, 2))
    for name in team.robot_names:
        assert footprint.footprint(name) == footprint.footprint("pursuer")


# Contact ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("pursuers", (2, 4))
def test_each_pairs_contact_is_seen_by_its_own_sensor(pursuers):
    """Each pair in turn, the first driven into the second: only that pair's history records
    the push, with the first closing at about its speed and the parked second not at all."""
    physics = Physics.load(pursuers=pursuers)
    for pair in physics.robot_pairs:
        contacts = _drive_into(physics, *pair)
        assert contacts[pair], f"{pair} pushed, but its sensor saw nothing"
        assert {other: found for other, found in contacts.items() if found} == {
            pair: contacts[pair]}
        time_s, first_closing, second_closing = contacts[pair][0]
        assert 0.4 < time_s < 0.8                   # 0.5 m gap at up to 1 m/s
        assert first_closing == pytest.approx(1.0, abs=0.1)
        assert second_closing == pytest.approx(0.0, abs=0.05)
        assert physics.pair_touching(*pair) == physics.pair_touching(*reversed(pair))
        assert physics.robot_closing_speeds(*pair)[0] == pytest.approx(
            physics.body_velocity(pair[0])[0], abs=0.2)
    assert physics.robot_contacts is physics.pair_contacts[physics.pursuer_names[0], "evader"]


def test_robots_touching_is_any_pursuer_against_the_evader(two):
    """A push between the team-mates is not a push on E; a push by pursuer_1 on E is."""
    _park_all(two)
    two.set_pose("pursuer_0", 4.0, 3.0, 0.0)
    two.set_pose("pursuer_1", 4.5, 3.0, 0.0)        # face to back: touching
    two.step(5)
    assert two.pair_touching("pursuer_0", "pursuer_1") and not two.robots_touching()
    _park_all(two)
    two.set_pose("pursuer_1", 4.0, 3.0, 0.0)
    two.set_pose("evader", 4.5, 3.0, 0.0)
    two.step(5)
    assert two.robots_touching() and two.pair_touching("evader", "pursuer_1")
    assert not two.pair_touching("pursuer_0", "evader")


def test_a_pair_without_a_sensor_is_refused_by_name(two):
    with pytest.raises(ValueError, match=r"'evader' and 'evader' are not a pair.*the pairs are"):
        two.pair_touching("evader", "evader")
    with pytest.raises(ValueError, match="got 'pursuer_9'"):
        two.pair_touching("pursuer_0", "pursuer_9")


def test_each_pursuers_ball_contact_is_its_own(two):
    for name in two.pursuer_names:
        _park_all(two)
        two.set_pose(name, 5.0, 2.5, 0.0)
        two.set_ball(5.6, 2.5)
        two.set_wheel_speeds(name, two.wheel_speeds(1.0, 0.0, robot=name))
        touched = {other: False for other in two.robot_names}
        for _ in range(100):
            two.step()
            for other in two.robot_names:
                touched[other] |= bool(two.touching_ball(other))
        assert touched == {other: other == name for other in two.robot_names}


def test_every_robot_passes_through_the_others_only_when_told(two):
    model = two.model.ptr
    own = (model.geom_contype.copy(), model.geom_conaffinity.copy())
    for pair in two.robot_pairs:
        assert not any(_drive_into(two, *pair, collide=False).values())
        x, y, _ = two.pose(pair[1])
        assert (x, y) == pytest.approx((4.0, 3.0), abs=1e-3)     # left where it stood
        assert two.pose(pair[0])[0] > 4.0                          # and driven through
    two.set_robots_collide(True)
    np.testing.assert_array_equal(model.geom_contype, own[0])
    np.testing.assert_array_equal(model.geom_conaffinity, own[1])
    assert _drive_into(two, "pursuer_1", "evader")[("pursuer_1", "evader")]
