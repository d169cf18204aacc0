"""The Ray backend on a local Ray (2 CPUs) gives the same rows as the local process pool."""

import pathlib

import pytest

from pursuit_mj.experiments.study import command, config, store

ray = pytest.importorskip("ray", reason="the ray backend needs the cluster extra")

SMALL = pathlib.Path(__file__).resolve().parent.parent / "examples" / "small-study.toml"


def _rows(out):
    with store.Store(out / store.FILENAME) as database:
        return database.rows()


@pytest.mark.slow
def test_ray_and_local_give_the_same_rows(tmp_path, monkeypatch):
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    study = config.load(SMALL)
    local, on_ray = tmp_path / "local", tmp_path / "ray"
    command.run_study(study, local, workers=2, backend="local", progress=False)
    result = command.run_study(study, on_ray, workers=2, backend="ray", progress=False)
    assert result.played == study.total_games and result.failed == 0
    assert not ray.is_initialized()          # the local cluster it started is shut down
    assert _rows(on_ray) == _rows(local)
    with store.Store(on_ray / store.FILENAME) as database:
        assert [(r["backend"], r["workers"]) for r in database.runs()] == [("ray", 2)]


@pytest.mark.slow
def test_a_ray_worker_with_other_code_plays_nothing(tmp_path, monkeypatch):
    """Ray raises a task's own error class: a worker whose code digest is not the study's
    stops the run with the one-line OtherCodeError, and nothing is stored."""
    from pursuit_mj.experiments.study import backends, provenance

    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    monkeypatch.setattr(provenance, "code_digest", lambda: "feedfacefeedface")
    with pytest.raises(backends.OtherCodeError) as raised:
        command.run_study(config.load(SMALL), tmp_path, workers=2, backend="ray",
                          progress=False)
    assert "feedfacefeedface" in str(raised.value) and "\n" not in str(raised.value)
    assert not ray.is_initialized()
    with store.Store(tmp_path / store.FILENAME) as database:
        assert database.count() == 0


@pytest.mark.slow
def test_table1_on_ray_gives_the_rows_of_the_process_pool(tmp_path, monkeypatch):
    from pursuit_mj import cli

    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    args = ["table1", "--angles", "0,0.2", "--games", "2", "--workers", "2", "--no-progress"]
    assert cli.main(args + ["--out", str(tmp_path / "local")]) == 0
    assert cli.main(args + ["--backend", "ray", "--out", str(tmp_path / "ray")]) == 0
    assert not ray.is_initialized()
    assert (tmp_path / "ray" / "games.csv").read_text() == (
        tmp_path / "local" / "games.csv").read_text()
    with store.Store(tmp_path / "ray" / store.FILENAME) as database:
        assert [r["backend"] for r in database.runs()] == ["ray"]
