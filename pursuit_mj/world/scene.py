"""Loading the MJCF models, with errors that name the file and what is wrong, and the scene for
any number of pursuers.

The models live in the source tree's top-level `models/` folder and ship inside the package as
`pursuit_mj.models` (`pyproject.toml` maps one to the other), so an editable install, a wheel
and a Ray node's install all find them the same way.

The team scene (`load_model(pursuers=n)`, n from 2 to `MAX_PURSUERS`) is `models/scene.xml`
edited with MuJoCo's model editing API (`mujoco.MjSpec`): its one pursuer is replaced by `n`
robots `pursuer_0` ... `pursuer_{n-1}`, each `models/msl_robot/robot.xml` attached below a body
that carries the free joint and the team marker, with the prefix `pursuer_{i}_`, and each with
copies of the scene's pursuer sensors (contact with the ball and with E, centre position and
velocity histories) plus one contact sensor per pair of pursuers:

    pursuer_{i}_ball_contact, pursuer_{i}_evader_contact, pursuer_{i}_pursuer_{j}_contact (i < j),
    pursuer_{i}_centre, pursuer_{i}_centre_velocity.

`pursuer_0` starts where the 1-v-1 scene puts P, the others at `TEAM_START_POSES`; the keyframe
"home" holds these starts, with the ball and E where the 1-v-1 keyframe has them.
"""

import functools
import importlib.resources
import math
import os
import pathlib

import mujoco
import numpy as np

MODELS_DIR = pathlib.Path(str(importlib.resources.files("pursuit_mj.models")))
SCENE_XML = MODELS_DIR / "scene.xml"
ROBOT_XML = MODELS_DIR / "msl_robot" / "robot.xml"
ROBOT_NAMES = ("pursuer", "evader")     # the 1-v-1 scene's robots
EVADER = "evader"
MAX_PURSUERS = 4
# Where pursuer_1, pursuer_2, pursuer_3 start (x m, y m, heading rad), all facing the play:
# pursuer_1 on the goal's axis 1 m in front of the goal line, the next two on the lines of the
# goal posts (y = 1.5 and 3.5), halfway between pursuer_0 and pursuer_1.
TEAM_START_POSES = ((9.0, 2.5, math.pi), (8.25, 1.5, math.pi), (8.25, 3.5, math.pi))
# Each pursuer's marker: P's magenta mixed with white (> 0) or black (< 0) by this fraction, so
# that pursuer_0 wears P's own colour and its team-mates lighter and darker shades of it.
MARKER_SHADES = (0.0, 0.5, -0.45, 0.75)
# The scene's pursuer sensors and the attributes a team pursuer's copies keep.
_SENSOR_FIELDS = ("type", "objtype", "reftype", "intprm", "nsample", "interval", "delay",
                  "interp", "cutoff", "noise", "datatype", "needstage", "dim")


class ModelError(ValueError):
    """A model file is missing or malformed; the message names the file and what is wrong."""


def check_pursuers(pursuers, owner="load_model"):
    """`pursuers` as an int if it is a whole number from 1 to MAX_PURSUERS, else ValueError
    naming `owner` and `pursuers` and saying what is allowed."""
    if (isinstance(pursuers, bool) or not isinstance(pursuers, (int, np.integer))
            or not 1 <= pursuers <= MAX_PURSUERS):
        raise ValueError(f"{owner}: pursuers must be a whole number from 1 to {MAX_PURSUERS}, "
                         f"got {pursuers!r}")
    return int(pursuers)


def robot_entry(table, name, names):
    """table[name] for robot `name` of a scene whose robots are `names`; ValueError naming the
    robot and listing the scene's robots where it is not one of them."""
    try:
        return table[name]
    except (KeyError, TypeError):
        raise ValueError(f"robot must be one of this scene's robots {names}, got {name!r}") \
            from None


def pursuer_names(pursuers=1):
    """The pursuers' names in the scene with `pursuers` pursuers: ('pursuer',) for the 1-v-1,
    else ('pursuer_0', ..., 'pursuer_{n-1}')."""
    pursuers = check_pursuers(pursuers, "pursuer_names")
    return ROBOT_NAMES[:1] if pursuers == 1 else tuple(f"pursuer_{i}" for i in range(pursuers))


def robot_names(model):
    """The robots of a compiled scene `model`, read from it: the pursuers in body order, then
    E. A robot is a body on the world with the wheel actuator `{name}_left_wheel`."""
    names = [model.body(b).name for b in range(1, model.nbody) if model.body_parentid[b] == 0]
    actuators = {model.actuator(a).name for a in range(model.nu)}
    robots = [name for name in names if f"{name}_left_wheel" in actuators]
    return tuple(name for name in robots if name != EVADER) + (EVADER,) * (EVADER in robots)


def load_model(path=SCENE_XML, pursuers=1):
    """The compiled `mujoco.MjModel` of the MJCF file at `path` (the intercept scene by
    default). With `pursuers` = 1 (the default) the file as it is; with 2 to MAX_PURSUERS the
    scene's pursuer replaced by that many (the module's docstring), which needs a scene with
    the 1-v-1's `pursuer` and `evader`. ModelError names a missing or malformed file; ValueError
    a `pursuers` that is not a whole number from 1 to MAX_PURSUERS."""
    pursuers = check_pursuers(pursuers)
    path = pathlib.Path(os.fspath(path))
    if not path.is_file():
        raise ModelError(f"model file {path} does not exist")
    try:
        if pursuers == 1:
            return mujoco.MjModel.from_xml_path(str(path))
        return _team_spec(path, pursuers).compile()
    except ValueError as error:  # MuJoCo's parse and compile errors arrive as ValueError.
        raise ModelError(f"model file {path} is malformed: {error}") from error


@functools.lru_cache(maxsize=None)
def scene_model(pursuers=1):
    """The intercept scene with `pursuers` pursuers, compiled once per process (read-only use:
    geometry and limits)."""
    return load_model(SCENE_XML, pursuers)


def _team_spec(path, pursuers):
    """The MjSpec of the scene at `path` with its pursuer replaced by `pursuers` pursuers."""
    spec = mujoco.MjSpec.from_file(str(path))
    one = ROBOT_NAMES[0]
    start = _pursuer_start(mujoco.MjModel.from_xml_path(str(path)), one)
    body, marker = spec.body(one), spec.geom(f"{one}_marker")
    if body is None or marker is None or spec.body(EVADER) is None:
        raise ValueError(f"a team scene needs the bodies {ROBOT_NAMES} and the geom "
                         f"'{one}_marker'")
    marker_fields = {field: getattr(marker, field) for field in (
        "type", "size", "pos", "contype", "conaffinity", "group", "mass")}
    colour = np.array(spec.material(f"{one}_marker").rgba)
    # The scene's sensors of P, as templates: deleting P's body deletes them with it.
    templates = [(sensor.name, {field: getattr(sensor, field) for field in _SENSOR_FIELDS},
                  sensor.objname, sensor.refname) for sensor in spec.sensors
                 if one in (sensor.objname, sensor.refname)]
    spec.delete(body)
    for material in [m for m in spec.materials if m.name.startswith(f"{one}_")]:
        spec.delete(material)   # P's marker and its robot's own, now unused
    names = pursuer_names(pursuers)
    poses = (start,) + tuple((x, y, 0.0, *_yaw_quaternion(theta))
                             for x, y, theta in TEAM_START_POSES)
    for index, (name, pose) in enumerate(zip(names, poses)):
        shade = MARKER_SHADES[index]
        mix = (1.0, 1.0, 1.0) if shade > 0.0 else (0.0, 0.0, 0.0)
        rgba = np.append(colour[:3] + abs(shade) * (np.array(mix) - colour[:3]), colour[3])
        spec.add_material(name=f"{name}_marker", rgba=rgba)
        player = spec.worldbody.add_body(name=name, pos=pose[:3], quat=pose[3:])
        player.add_freejoint(name=f"{name}_root")
        player.add_geom(name=f"{name}_marker", material=f"{name}_marker", **marker_fields)
        robot = mujoco.MjSpec.from_file(str(ROBOT_XML))  # attaching moves the robot's body
        player.add_frame().attach_body(robot.body("chassis"), f"{name}_", "")
    for name in names:
        for sensor, fields, objname, refname in templates:
            spec.add_sensor(name=sensor.replace(one, name, 1), objname=_rename(objname, name),
                            refname=_rename(refname, name), **fields)
    contact = next(t for t in templates if t[0] == f"{one}_{EVADER}_contact")
    for i, first in enumerate(names):
        for second in names[i + 1:]:
            spec.add_sensor(name=f"{first}_{second}_contact", objname=first, refname=second,
                            **contact[1])
    for key in spec.keys:
        key.qpos = []   # MuJoCo then holds qpos0, each free body's pose as placed above
    return spec


def _pursuer_start(model, name):
    """The 7 qpos values (position m, quaternion) of robot `name` in `model`'s first keyframe,
    or its body's pose where the model has none."""
    if model.nkey == 0:
        body = model.body(name)
        return (*body.pos, *body.quat)
    address = int(model.jnt_qposadr[model.joint(f"{name}_root").id])
    return tuple(model.key_qpos[0, address:address + 7].tolist())


def _rename(objname, name):
    return name if objname == ROBOT_NAMES[0] else objname


def _yaw_quaternion(theta):
    """The quaternion (w, x, y, z) of heading theta rad about the vertical; rounded, so that
    cos(pi / 2) is 0 as in the 1-v-1 keyframe's P rather than 6e-17."""
    return tuple(np.round((math.cos(theta / 2), 0.0, 0.0, math.sin(theta / 2)), 12).tolist())
