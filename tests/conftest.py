import os

# Headless rendering on a CPU-only machine; set before anything imports mujoco.
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import pytest  # noqa: E402
from hypothesis import settings  # noqa: E402

# The property tests draw their cases from a fixed seed, so the suite is the same on every run
# and in CI; HYPOTHESIS_PROFILE=explore draws fresh cases to hunt for new counterexamples.
settings.register_profile("deterministic", derandomize=True, database=None)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "deterministic"))


@pytest.fixture
def no_game(monkeypatch):
    """Fails the test if a game is loaded or played: errors must come before both."""
    from pursuit_mj import suite
    from pursuit_mj.experiments import render

    def played(*args, **kwargs):
        raise AssertionError("a game was set up or played before the error")

    monkeypatch.setattr(suite, "load", played)
    monkeypatch.setattr(render, "record_game", played)
