"""OpenGL, loaded when the first frame is asked for, not when the physics is imported.

mujoco (`mujoco.GLContext`) and dm_control (`dm_control._render.Renderer`) each load the GL
library that MUJOCO_GL names as they are first imported. A process that never renders should hold
none: Mesa's EGL loaded beside PyTorch's triton kills the process with a segmentation fault as
triton loads, which is how a Stable-Baselines3 run beside this package died. So `pursuit_mj`
imports both here with MUJOCO_GL=disable and puts the user's setting back at once; `load()`,
called by `Physics` as it makes its first rendering context, then re-runs the two modules' own
choice of backend under that setting. A module someone imported before `pursuit_mj` is left as it
was loaded.
"""

import importlib
import os
import sys

_GL_SETTING = "MUJOCO_GL"
# The modules that pick and load a GL backend on import, in the order they are re-run.
_CHOOSERS = ("mujoco.rendering.classic.gl_context", "dm_control._render")
_deferred = []


def _import_without_gl():
    setting = os.environ.get(_GL_SETTING)
    pending = [name for name in _CHOOSERS if name not in sys.modules]
    os.environ[_GL_SETTING] = "disable"
    try:
        for name in pending:
            importlib.import_module(name)
    finally:
        if setting is None:
            del os.environ[_GL_SETTING]
        else:
            os.environ[_GL_SETTING] = setting
    _deferred.extend(pending)


def deferred():
    """The modules whose GL backend is still to be loaded (empty once `load()` has run)."""
    return tuple(_deferred)


def load():
    """Loads the GL backend MUJOCO_GL names, as mujoco and dm_control would have on import; does
    nothing after the first time. Raises what their import raises where the backend is missing
    (e.g. ImportError or RuntimeError), and tries again on the next call."""
    while _deferred:
        module = importlib.reload(sys.modules[_deferred[0]])
        if _deferred[0] == _CHOOSERS[0] and hasattr(module, "GLContext"):
            # mujoco's package and its Renderer bound the name when it was still missing.
            import mujoco
            from mujoco.rendering.classic import renderer
            mujoco.GLContext = renderer.GLContext = module.GLContext
        _deferred.pop(0)


_import_without_gl()
