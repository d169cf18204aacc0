"""The benchmarks run in CI at a reduced size, as a smoke test: every figure is measured and the
JSON is valid. No time is asserted here: the targets are the benchmark's (`make bench`)."""

import json

import pytest

from pursuit_mj import bench, cli
from pursuit_mj.pursuers import timing

KEYS = {"physics_rtf", "env_step_ratio", "closed_loop_rtf", "closed_loop_fraction",
        "decision_ms", "filter_update_ms", "render_fps", "table1_s", "study_scaling", "notes",
        "cruising_physics_rtf", "env_step_ratio_total", "closed_loop_fraction_total"}


@pytest.fixture(scope="module")
def quick_json():
    return bench.to_json(bench.run(quick=True))


def test_every_figure_is_measured_and_the_json_is_valid(quick_json):
    results = json.loads(quick_json)
    assert KEYS <= set(results)
    assert results["notes"] == {}, results["notes"]
    for key in KEYS - {"notes", "decision_ms"}:
        assert isinstance(results[key], float) and results[key] > 0, key
    assert set(results["decision_ms"]) == {"1", "2", "3", "4"}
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
    assert "<= 0.3" in capsys.readouterr().out


def test_the_pruned_k4_search_agrees_with_the_exhaustive_one():
    """The benchmark's figure is on 200 sampled states (README); CI checks 12."""
    assert timing.pruned_agreement(samples=12) >= 11 / 12
