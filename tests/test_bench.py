"""The benchmarks run in CI at a reduced size, as a smoke test: every figure is measured and the
JSON is valid. No time is asserted here: the targets are the benchmark's (`make bench`)."""

import json

import pytest

from pursuit_mj import cli
from pursuit_mj.experiments import bench
from pursuit_mj.pursuers import timing

KEYS = {"physics_rtf", "env_step_ratio", "closed_loop_rtf", "closed_loop_fraction",
        "decision_ms", "filter_update_ms", "render_fps", "table1_s", "study_scaling", "notes",
        "cruising_physics_rtf", "env_step_ratio_total", "closed_loop_fraction_total",
        "filter_update_between_us", "team_decision_ms", "default_closed_loop_fraction",
        "lockstep_fraction", "lockstep_speedup", "serial_games_per_s", "lockstep_games_per_s",
        "vector_env_ratio", "vector_env_ratio_evade"}


@pytest.fixture(scope="module")
def quick_json():
    return bench.to_json(bench.run(quick=True))


@pytest.mark.slow
def test_every_figure_is_measured_and_the_json_is_valid(quick_json):
    results = json.loads(quick_json)
    assert KEYS <= set(results)
    assert results["notes"] == {}, results["notes"]
    for key in KEYS - {"notes", "decision_ms", "filter_update_between_us"}:
        assert isinstance(results[key], float) and results[key] > 0, key
    assert set(results["decision_ms"]) == {"1", "2", "3", "4"}
    assert results["lockstep_rows"] == 4           # the quick run's lockstep of 4 games
    between = results["filter_update_between_us"]
    assert set(between) == {"alone", "after_mj_step", "after_env_step"}
    assert all(isinstance(v, float) and v > 0 for v in between.values())
    parts = results["cycle_breakdown_us"]
    assert set(parts) == {"physics", "task", "E filter", "observer", "decision", "other", "total"}
    assert all(parts[p] > 0 for p in ("physics", "task", "E filter", "decision", "total"))
    assert abs(sum(v for k, v in parts.items() if k != "total") - parts["total"]) < 1e-6


def test_a_figure_that_cannot_be_measured_is_null_with_a_reason(monkeypatch):
    def broken(quick=False):
        raise RuntimeError("no EGL here")

    monkeypatch.setitem(bench.MEASUREMENTS, "render_fps", broken)
    results = json.loads(bench.to_json(bench.run(quick=True, only=["render_fps"])))
    assert results["render_fps"] is None
    assert "no EGL here" in results["notes"]["render_fps"]


def test_the_command_prints_a_table_and_json(capsys):
    assert cli.main(["bench", "--quick", "--only", "filter_update_ms", "--json"]) == 0
    assert "filter_update_ms" in json.loads(capsys.readouterr().out)
    assert cli.main(["bench", "--quick", "--only", "filter_update_ms"]) == 0
    out = capsys.readouterr().out
    assert "filter_update_ms" in out and "<= 0.3" not in out and " met" not in out
    assert "no target is checked" in out


def test_a_full_run_prints_each_figure_beside_its_target():
    text = bench.table({"filter_update_ms": 0.2, "table1_s": 70.0, "quick": False})
    assert "<= 0.3" in text and "yes" in text and "NO" in text


def test_only_takes_the_json_keys_and_the_measurement_names(capsys):
    assert bench.measurements_for(["physics_rtf", "closed_loop_fraction", "decision_ms.1",
                                   "env_step_ratio", "table1_s"]) == (
        "closed_loop", "decision_ms", "env_step", "table1_s")
    with pytest.raises(ValueError, match="unknown figure"):
        bench.measurements_for(["physics"])
    assert cli.main(["bench", "--quick", "--only", "physics", "--json"]) == 2
    assert "unknown figure(s) physics; valid: " in capsys.readouterr().err


def test_the_team_decision_figure_is_measured_beside_the_legal_forms():
    # A smoke test of team_decision_ms: no time is asserted here (its target is the bench's).
    results = json.loads(bench.to_json(bench.run(quick=True, only=["team_decision_ms"])))
    assert isinstance(results["team_decision_ms"], float) and results["team_decision_ms"] > 0
    assert results["notes"] == {}
    assert bench.measurements_for(["team_decision_ms"]) == ("team_decision_ms",)
    assert ("team_decision_ms", 10.0, "<=") in bench.TARGETS


@pytest.mark.slow
def test_the_pruned_k4_search_agrees_with_the_exhaustive_one():
    """The benchmark's figure is on 200 sampled states (README); CI checks 12."""
    assert timing.pruned_agreement(samples=12) >= 11 / 12


def test_the_physics_limit_steps_each_cycle_of_the_game_bit_for_bit():
    """The limit's replay (`_PhysicsReplay`) steps, from each recorded state, exactly what a
    copy of the whole MjData at that cycle steps, and records every cycle of the game."""
    import copy

    import mujoco
    import numpy as np

    from pursuit_mj import pursuers, suite
    from pursuit_mj.game import play

    class Copies:
        def __init__(self, pursuer, data):
            self.pursuer, self.data, self.copies = pursuer, data, []

        def reset(self):
            self.pursuer.reset()

        def __call__(self, timestep):
            self.copies.append(copy.copy(self.data))
            return self.pursuer(timestep)

    env = suite.load("intercept", "dribble", task_kwargs={"random": 3, "start_angle": 0.6})
    copies = Copies(pursuers.make("pure_pursuit"), env.physics.data.ptr)
    replay = bench._PhysicsReplay(copies, env)
    result = play.run_game(env, replay)
    assert replay.recorded == len(result.trajectory["time"]) == len(copies.copies) > 10
    assert replay.bare_s() > 0.0
    model, scratch = env.physics.model.ptr, mujoco.MjData(env.physics.model.ptr)
    for state, whole in zip(replay.states[:replay.recorded], copies.copies):
        mujoco.mj_setState(model, scratch, state, replay._STATE)
        mujoco.mj_step(model, scratch, replay.substeps)
        mujoco.mj_step(model, whole, replay.substeps)
        assert np.array_equal(scratch.qpos, whole.qpos) and np.array_equal(scratch.qvel, whole.qvel)
