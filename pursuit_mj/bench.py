"""`pursuit-mj bench`: the figures that make studies cheap, each a median of repeated timings
after a warm-up, on one core unless it says otherwise, measured in one run.

Keys of the JSON object (`--json`): physics_rtf, env_step_ratio, closed_loop_rtf,
closed_loop_fraction, decision_ms {"1".."4"}, filter_update_ms, render_fps, table1_s,
study_scaling, and notes (why a figure is null). `quick=True` shrinks every measurement to a
smoke test (CI), whose figures are not the benchmark's.
"""

import json
import os
import statistics
import time

import mujoco
import numpy as np

from pursuit_mj import scenario

_PHYSICS_STEPS = 2000


def _median_time(function, repeats, warmup=1):
    for _ in range(warmup):
        function()
    samples = []
    for _ in range(repeats):
        started = time.perf_counter()
        function()
        samples.append(time.perf_counter() - started)
    return statistics.median(samples)


def _cruising_env():
    """An env in mid-game: E circles with the ball, P parked, no end for a long while."""
    from pursuit_mj import EvaderCommand, suite

    class Circler:
        def reset(self, random_state):
            pass

        def __call__(self, state):
            return EvaderCommand(scenario.EVADER_SPEED_MPS, 1.0)

    env = suite.load("intercept", "dribble", task_kwargs={
        "random": 0, "evader": Circler(), "pursuer_start": (9.5, 0.5, 0.0),
        "evader_start": (3.0, 1.0), "time_limit_s": 1e4})
    env.reset()
    return env


def physics_rtf(quick=False):
    """Simulated seconds per wall second of bare mj_step on the game's scene (E dribbling)."""
    env = _cruising_env()
    model, data = env.physics.model.ptr, env.physics.data.ptr
    steps = 200 if quick else _PHYSICS_STEPS
    seconds = _median_time(lambda: mujoco.mj_step(model, data, steps), 3 if quick else 7)
    return steps * model.opt.timestep / seconds


def env_step_ratio(quick=False):
    """Time of one env.step over the bare mj_step calls it makes, measured alternately on the
    same env so that machine noise hits both alike."""
    env = _cruising_env()
    model, data = env.physics.model.ptr, env.physics.data.ptr
    substeps = int(round(env.control_timestep() / model.opt.timestep))
    action = np.zeros(2)
    n = 20 if quick else 200
    ratios = []
    for _ in range(3 if quick else 9):
        env_s = _median_time(lambda: [env.step(action) for _ in range(n)], 1)
        bare_s = _median_time(lambda: [mujoco.mj_step(model, data, substeps) for _ in range(n)], 1)
        ratios.append(env_s / bare_s)
    return statistics.median(ratios)


def render_fps(quick=False):
    """640x480 frames per second from the overview camera, headless."""
    env = _cruising_env()
    frames = 5 if quick else 60
    seconds = _median_time(lambda: [env.physics.render(480, 640, camera_id="overview")
                                    for _ in range(frames)], 3)
    return frames / seconds


def filter_update_ms(quick=False):
    """One CTRV UKF predict+update, ms."""
    from estimation import timing

    return timing.ukf_update_ms(repeats=50 if quick else 2000, warmup=10 if quick else 200)


MEASUREMENTS = {
    "physics_rtf": physics_rtf,
    "env_step_ratio": env_step_ratio,
    "filter_update_ms": filter_update_ms,
    "render_fps": render_fps,
}


def run(quick=False, only=None):
    """Every figure (or those in `only`); a figure that cannot be measured is None, with the
    reason under "notes"."""
    results, notes = {}, {}
    for key, measure in MEASUREMENTS.items():
        if only and key not in only:
            continue
        try:
            results[key] = measure(quick=quick)
        except Exception as error:  # noqa: BLE001 - a figure that fails is reported, not fatal
            results[key] = None
            notes[key] = f"{type(error).__name__}: {error}"
    if "physics_rtf" in results and "closed_loop_rtf" in results:
        if results["physics_rtf"] and results["closed_loop_rtf"]:
            results["closed_loop_fraction"] = results["closed_loop_rtf"] / results["physics_rtf"]
        else:
            results["closed_loop_fraction"] = None
            notes["closed_loop_fraction"] = "needs physics_rtf and closed_loop_rtf"
    results["notes"] = notes
    results["cpu_count"] = os.cpu_count()
    results["quick"] = quick
    return results


def to_json(results):
    return json.dumps(results, indent=2, sort_keys=True, allow_nan=False)
