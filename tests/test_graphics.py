"""No GL library is loaded until a frame is asked for (world.graphics): importing the package and
its learners' interfaces, making their environments and stepping them leave the process without
EGL, OSMesa or GL, and the first frame then renders headless. Each check runs in a fresh Python,
since this test process has rendered already."""

import json
import os
import pathlib
import subprocess
import sys

import pytest

pytestmark = pytest.mark.skipif(not pathlib.Path("/proc/self/maps").exists(),
                                reason="reads the loaded libraries from Linux's /proc/self/maps")

_SCRIPT = r"""
import json, sys
import numpy as np

def gl_libraries():
    names = {line.split()[-1].rsplit("/", 1)[-1] for line in open("/proc/self/maps")
             if len(line.split()) > 5}
    return sorted(name for name in names
                  if any(part in name for part in ("libEGL", "libGL", "OSMesa", "libOpenGL")))

import pursuit_mj
from pursuit_mj import gym as _gym, multiagent, suite
import gymnasium
seen = {"imports": gl_libraries()}
env = suite.load("intercept", "dribble", task_kwargs={"start_angle": 1.0})
env.reset()
for _ in range(3):
    env.step(np.zeros(2))
learner = gymnasium.make("pursuit_mj/InterceptDribble-v0", render_mode="rgb_array")
learner.reset(seed=0)
for _ in range(3):
    learner.step(learner.action_space.sample())
game = multiagent.parallel_env("dribble")
game.reset(seed=0)
for _ in range(3):
    game.step({agent: game.action_space(agent).sample() for agent in game.agents})
seen["steps"] = gl_libraries()
frame = learner.render()
seen["frame"] = [list(frame.shape), float(frame.std())]
seen["rendered"] = gl_libraries()
print(json.dumps(seen))
"""


def _run(gl_setting):
    env = dict(os.environ)
    env.pop("MUJOCO_GL", None)
    env.pop("PYOPENGL_PLATFORM", None)
    env.pop("DISPLAY", None)
    if gl_setting is not None:
        env["MUJOCO_GL"] = gl_setting
    done = subprocess.run([sys.executable, "-c", _SCRIPT], capture_output=True, text=True,
                          env=env, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("gl_setting", [None, "egl"], ids=["default", "MUJOCO_GL=egl"])
def test_no_gl_library_until_a_frame_is_rendered(gl_setting):
    seen = _run(gl_setting)
    assert seen["imports"] == [], seen
    assert seen["steps"] == [], seen
    (height, width, channels), spread = seen["frame"]
    assert (channels, height > 0, width > 0) == (3, True, True)
    assert spread > 1.0, "the frame is blank"
    assert any("EGL" in name for name in seen["rendered"]), seen
