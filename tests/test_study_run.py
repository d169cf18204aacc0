"""Running a study: the small example with 2 workers (database, export, plots), a study file
that changed, a corrupt database, games that fail, and the scaling benchmark's smoke test."""

import csv
import json
import os
import pathlib
import shutil
import sqlite3

import pytest

import pursuit_mj.pursuers
from pursuit_mj.experiments.study import bench, command, config, games, provenance, store

EXAMPLES = pathlib.Path(__file__).resolve().parent.parent / "examples"
SMALL = EXAMPLES / "small-study.toml"


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """The small study, run once with 2 workers: (study, out, exit status)."""
    out = tmp_path_factory.mktemp("small")
    status = command.main(SMALL, out, workers=2, export="csv", progress=False)
    return config.load(SMALL), out, status


def _rows(out):
    with store.Store(out / store.FILENAME) as database:
        return database.rows()


def test_the_small_study_stores_one_row_per_game(small):
    study, out, status = small
    assert status == 0
    rows = _rows(out)
    assert len(rows) == 2 * 2 * 10 == study.total_games
    assert {(r["noise_level"], r["filter"]) for r in rows} == {
        (0.02, "ctrv_ukf"), (0.02, "finite_difference"), (0.2, "ctrv_ukf"),
        (0.2, "finite_difference")}
    assert all(r["status"] == "ok" and r["error"] is None for r in rows)
    assert all(r["outcome"] in ("capture", "ball_out", "ball_stopped", "goal", "timeout",
                                "pursuer_foul", "evader_foul") for r in rows)
    assert all(r["pursuer_won"] == (r["outcome"] in ("capture", "ball_out", "ball_stopped",
                                                     "evader_foul")) for r in rows)
    assert all(r["ident_cycles"] > 0 and 0 <= r["ident_correct"] <= r["ident_cycles"]
               for r in rows)
    assert all(r["est_cycles"] == r["cycles"] and r["sq_err_xy"] > 0 for r in rows)
    # the same unit played again, here in this process, gives the same rows
    unit = study.units()[0]
    again, _, _ = games.play_unit(unit)
    assert again == [r for r in rows if r["cell_id"] == unit.cell.cell_id]
    # noisier vision, larger position error, for each filter
    rmse = {(r["noise_level"], r["filter"]): 0.0 for r in rows}
    for r in rows:
        rmse[r["noise_level"], r["filter"]] += r["sq_err_xy"]
    assert all(rmse[0.2, f] > rmse[0.02, f] for f in ("ctrv_ukf", "finite_difference"))
    with sqlite3.connect(out / store.FILENAME) as connection:
        assert connection.execute("SELECT COUNT(*) FROM timings").fetchone()[0] == len(rows)
        assert connection.execute("SELECT games, workers FROM runs").fetchall() == [(40, 2)]


def test_the_export_holds_the_database_value_for_value(small):
    _, out, _ = small
    rows = _rows(out)
    with open(out / "games.csv", newline="") as file:
        exported = list(csv.DictReader(file))
    assert len(exported) == len(rows)
    assert list(exported[0]) == list(store.COLUMN_NAMES)
    for row, line in zip(rows, exported):
        for key, value in row.items():
            if value is None:
                assert line[key] == ""
            elif isinstance(value, float):
                assert float(line[key]) == value
            else:
                assert line[key] == str(value)


def test_the_report_has_its_plots_and_figures(small):
    study, out, _ = small
    for name in ("report.md", "summary.json", "win_rate.png", "identification.png",
                 "filter.png"):
        assert (out / name).stat().st_size > 0
    for name in ("win_rate.png", "identification.png", "filter.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    summary = json.loads((out / "summary.json").read_text())
    assert len(summary["cells"]) == 4 and len(summary["lines"]) == 2
    for cell in summary["cells"]:
        assert cell["games"] == 10
        assert cell["win_low"] <= cell["win_rate"] <= cell["win_high"]
        assert 0 <= cell["ident_accuracy"] <= 1
    text = (out / "report.md").read_text()
    assert "![win rate](win_rate.png)" in text
    row = next(line for line in text.splitlines()
               if line.startswith("| 0.2 | finite_difference | self_adaptive | 1 | 1 | 10 |"))
    assert row.count("|") == 24, row                 # every column of the cell's row
    assert not list(out.glob(".*"))          # no temporary file left behind


SPLIT_STUDY = """
[study]
name = "split"
seed = 0
[games]
task = "dribble"
start_angles = [0.0, 0.2]
games_per_chain = 2
seeding = "angle_index"
[noise]
[grid]
filters = ["default"]
pursuers = ["self_adaptive"]
[pursuer_kwargs]
legal = true
"""


def test_the_report_splits_p_wins_into_interceptions_and_e_fouls(tmp_path):
    """The first two legal games at 0 and 0.2 rad (exact views), where P wins both ways: each
    cell's wins, interceptions (capture, ball out, ball stopped), E's fouls and the interception
    rate with its Wilson interval, in summary.json and report.md, are those of its stored
    games."""
    from pursuit_mj.experiments.study import report
    from pursuit_mj.game import referee

    result = command.run_study(config.parse(SPLIT_STUDY), tmp_path, workers=1, progress=False)
    assert result.played == 4 and result.failed == 0
    rows = _rows(tmp_path)
    outcomes = {r["outcome"] for r in rows}
    assert outcomes & set(referee.INTERCEPTIONS) and "evader_foul" in outcomes, outcomes
    summary = json.loads((tmp_path / "summary.json").read_text())
    text = (tmp_path / "report.md").read_text()
    assert "| wins | interceptions | E's fouls | win rate [95 %] | interception rate [95 %] |" \
        in text
    for cell in summary["cells"]:
        games = [r for r in rows if r["cell_id"] == cell["cell_id"]]
        caught = sum(r["outcome"] in referee.INTERCEPTIONS for r in games)
        fouled = sum(r["outcome"] == "evader_foul" for r in games)
        assert (cell["wins"], cell["interceptions"], cell["evader_fouls"]) == (
            caught + fouled, caught, fouled)
        low, high = report.wilson(caught, len(games))
        row = next(line for line in text.splitlines() if line.startswith(
            f"| - | default | self_adaptive | 1 | {cell['start_angle_rad']:g} | "))
        assert row.startswith(
            f"| - | default | self_adaptive | 1 | {cell['start_angle_rad']:g} | {len(games)} | "
            f"{caught + fouled} | {caught} | {fouled} | "), row
        rate = f"{100 * caught / len(games):.1f} % [{100 * low:.1f}, {100 * high:.1f}]"
        assert f" | {rate} | " in row, row


def test_a_finished_study_runs_nothing_again(small, tmp_path):
    _, out, _ = small
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    before = _rows(copy)
    result = command.run_study(config.load(SMALL), copy, workers=2, progress=False)
    assert result.played == 0 and result.stored == 40 and _rows(copy) == before


def test_another_study_in_the_same_directory_is_refused_unless_forced(small, tmp_path):
    _, out, _ = small
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    before = _rows(copy)
    other = tmp_path / "other.toml"
    other.write_text(SMALL.read_text().replace("games_per_chain = 10", "games_per_chain = 2"))
    with pytest.raises(store.StoreError, match="holds the results of another study"):
        command.main(other, copy, workers=1, progress=False)
    assert _rows(copy) == before
    assert command.main(other, copy, workers=2, force=True, progress=False) == 0
    assert len(_rows(copy)) == 2 * 2 * 2
    aside = list(copy.glob("study.sqlite.replaced-*"))
    assert len(aside) == 1
    with store.Store(aside[0]) as database:
        assert database.rows() == before


def test_a_corrupt_database_is_refused_and_left_alone(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    path = out / store.FILENAME
    for content in (b"not a database at all" * 50, b""):
        path.write_bytes(content)
        with pytest.raises(store.StoreError, match="corrupt|not an SQLite"):
            command.main(SMALL, out, workers=1, force=True, progress=False)
        assert path.read_bytes() == content
    # a real SQLite file that is not a study's
    path.unlink()
    with sqlite3.connect(path) as connection:
        connection.execute("CREATE TABLE other (x)")
    size = path.stat().st_size
    with pytest.raises(store.StoreError, match="not a pursuit-mj study database"):
        command.main(SMALL, out, workers=1, progress=False)
    assert path.stat().st_size == size


class FailingGames(games.Games):
    """The real game, except that game 3 of every chain raises and, on the cell named
    `die_cell`, game 5 kills its worker process outright."""

    def __init__(self, die_cell=None):
        self.die_cell = die_cell

    def play(self, cell, seed, pursuer, env):
        game = next(g for u in _UNITS for g in range(u.games)
                    if u.cell.cell_id == cell.cell_id and u.seed(g) == seed)
        if game == 3:
            raise RuntimeError(f"deliberate failure on seed {seed}")
        if game == 5 and cell.cell_id == self.die_cell:
            os._exit(3)
        return super().play(cell, seed, pursuer, env)


_UNITS = config.load(SMALL).units()


@pytest.mark.slow
def test_failed_games_are_recorded_and_the_rest_go_on(tmp_path):
    study = config.load(SMALL)
    dying = study.units()[1].cell.cell_id
    result = command.run_study(study, tmp_path, workers=2, progress=False,
                               games=FailingGames(die_cell=dying))
    rows = _rows(tmp_path)
    assert len(rows) == 40 and result.played == 40
    failed = [r for r in rows if r["status"] == "failed"]
    # game 3 of the three other chains; the whole chain whose worker died
    assert {(r["cell_id"], r["game"]) for r in failed} == (
        {(u.cell.cell_id, 3) for u in study.units() if u.cell.cell_id != dying}
        | {(dying, g) for g in range(10)})
    assert all("deliberate failure" in r["error"] for r in failed if r["cell_id"] != dying)
    assert all("worker process died" in r["error"] for r in failed if r["cell_id"] == dying)
    assert all(r["outcome"] is None for r in failed)
    assert result.failed == 3 + 10
    assert "## Failed games" in (tmp_path / "report.md").read_text()
    ok = [r for r in rows if r["status"] == "ok"]
    assert len(ok) == 27 and all(r["outcome"] for r in ok)


@pytest.mark.slow
def test_main_reports_failures_with_exit_status_1(tmp_path, capsys):
    study = config.load(SMALL)
    command.run_study(study, tmp_path, workers=1, progress=False, games=FailingGames())
    assert command.main(SMALL, tmp_path, workers=1, progress=False) == 1
    assert "4 game(s) failed" in capsys.readouterr().err


def test_parquet_export_works_where_pyarrow_is_installed_and_says_so_where_not(small, tmp_path):
    _, out, _ = small
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    try:
        import pyarrow.parquet as pq
    except ImportError:
        with pytest.raises(store.StoreError, match="needs pyarrow, which is not installed"):
            command.write_exports(copy, ("parquet",))
        before = (copy / store.FILENAME).read_bytes()
        with pytest.raises(store.StoreError, match="needs pyarrow, which is not installed"):
            command.main(SMALL, copy, export="csv,parquet", progress=False)
        assert (copy / store.FILENAME).read_bytes() == before
        assert not (copy / "games.parquet").exists()
        return
    command.write_exports(copy, ("parquet",))
    table = pq.read_table(copy / "games.parquet")
    assert table.num_rows == 40 and table.column_names == list(store.COLUMN_NAMES)


def test_bad_arguments_are_refused_before_anything_runs(tmp_path):
    with pytest.raises(ValueError, match="--export 'xlsx'"):
        command.main(SMALL, tmp_path, export="xlsx")
    with pytest.raises(ValueError, match="--backend 'slurm'"):
        command.main(SMALL, tmp_path, backend="slurm")
    with pytest.raises(ValueError, match="--workers"):
        command.main(SMALL, tmp_path, workers=0)
    assert not (tmp_path / store.FILENAME).exists()


def test_the_scaling_benchmark_gives_a_ratio():
    ratio = bench.study_scaling(quick=True)
    assert 0.3 < ratio < 3.0


def test_one_run_at_a_time_per_directory(tmp_path):
    with store.lock(tmp_path):
        with pytest.raises(store.StoreError, match="in use by another run"):
            command.main(SMALL, tmp_path, workers=1, progress=False)
    assert not (tmp_path / store.FILENAME).exists()


def test_a_finished_study_leaves_no_lock_file_behind(small):
    _, out, _ = small
    assert (out / store.FILENAME).exists()
    assert not (out / store.LOCK_FILENAME).exists()


def test_the_lock_is_taken_again_after_a_run_removed_its_file(tmp_path):
    with store.lock(tmp_path):
        assert (tmp_path / store.LOCK_FILENAME).exists()
    assert not (tmp_path / store.LOCK_FILENAME).exists()
    with store.lock(tmp_path):
        with pytest.raises(store.StoreError, match="in use by another run"):
            with store.lock(tmp_path):
                pass


def test_durations_are_rounded_to_the_physics_step(small):
    _, out, _ = small
    command.write_exports(out, ("csv",))
    durations = [line.split(",")[store.COLUMN_NAMES.index("duration_s")]
                 for line in (out / "games.csv").read_text().splitlines()[1:]]
    assert durations and all(len(d.partition(".")[2]) <= 3 for d in durations), durations
    assert games.duration_resolution(0.002) == 3 and games.duration_resolution(0.01) == 2


def test_the_report_and_database_name_the_library_versions(small):
    from pursuit_mj.experiments.study import provenance

    _, out, _ = small
    text = (out / "report.md").read_text()
    versions = provenance.library_versions()
    assert set(versions) >= {"python", "mujoco", "dm-control", "numpy", "scipy", "filterpy"}
    assert f"- libraries: {provenance.libraries_text()}" in text
    assert f"mujoco {versions['mujoco']}" in text
    with store.Store(out / store.FILENAME) as database:
        assert database.libraries() == versions
        assert database.meta()["libraries"] == provenance.libraries_text()


def _delete_last_chain(path):
    connection = sqlite3.connect(path)
    with connection:
        cell, chain = connection.execute("SELECT cell_id, chain FROM games LIMIT 1").fetchone()
        connection.execute("DELETE FROM games WHERE cell_id = ? AND chain = ?", (cell, chain))
        connection.execute("DELETE FROM timings WHERE cell_id = ? AND chain = ?", (cell, chain))
    connection.close()


@pytest.mark.slow
def test_a_study_is_not_resumed_by_other_code_unless_forced(small, tmp_path):
    """The database records the digest of the code that played its games. With games left to
    play, other code is refused (nothing touched) unless --force moves the games aside; with
    nothing to play the report is written from the stored games, with a note."""
    study, out, _ = small
    with store.Store(out / store.FILENAME) as database:
        assert database.code_digest() == provenance.code_digest()
    assert f"`{provenance.code_digest()}`" in (out / "report.md").read_text()
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    # The stored games as if played by other code (the workers check their own code, so the
    # code itself cannot be faked here: the database's record is).
    connection = sqlite3.connect(copy / store.FILENAME)
    with connection:
        connection.execute("UPDATE meta SET value = '0123456789abcdef' WHERE key = 'code_digest'")
    connection.close()
    finished = command.run_study(study, copy, workers=1, progress=False)
    assert finished.played == 0 and any("0123456789abcdef" in n for n in finished.notes)
    _delete_last_chain(copy / store.FILENAME)
    before = _rows(copy)
    with pytest.raises(store.StoreError, match="played by other code"):
        command.run_study(study, copy, workers=1, progress=False)
    assert _rows(copy) == before
    forced = command.run_study(study, copy, workers=2, force=True, progress=False)
    assert forced.played == study.total_games and len(list(copy.glob("study.sqlite.replaced-*")))
    with store.Store(copy / store.FILENAME) as database:
        assert database.code_digest() == provenance.code_digest()


def test_the_code_digest_reads_the_game_files_and_library_versions(monkeypatch, tmp_path):
    listed = {name for name, _ in provenance.game_files()}
    assert {"pursuit_mj.game/intercept.py", "pursuit_mj.models/scene.xml",
            "pursuit_mj.models/msl_robot/robot.xml", "estimation/filters.py"} <= listed
    # Whole packages: every Python file of a game package is read, and nothing that only
    # presents results is.
    pursuers_dir = pathlib.Path(pursuit_mj.pursuers.__file__).parent
    assert {f"pursuit_mj.pursuers/{path.name}" for path in pursuers_dir.glob("*.py")} <= listed
    assert not any(name.startswith(("pursuit_mj/cli", "pursuit_mj.experiments/"))
                   for name in listed)
    source = tmp_path / "a.py"
    source.write_text("x = 1\n")
    monkeypatch.setattr(provenance, "game_files", lambda: [("a.py", source)])
    digests = []
    for change in (lambda: None, lambda: source.write_text("x = 2\n"),
                   lambda: monkeypatch.setattr(provenance, "library_versions",
                                               lambda: {"numpy": "0.0"})):
        change()
        provenance.code_digest.cache_clear()
        digests.append(provenance.code_digest())
    provenance.code_digest.cache_clear()
    assert len(set(digests)) == 3


@pytest.mark.slow
def test_workers_with_other_code_play_nothing_and_the_run_stops(tmp_path, monkeypatch):
    """Each worker checks its own code digest against the study's before it plays: here the
    parent claims another digest (as a cluster node with other sources would differ), so no
    worker plays, nothing is stored, and the error names both digests; a later run with the
    right code plays the study whole."""
    from pursuit_mj.experiments.study import backends, provenance

    with pytest.raises(backends.OtherCodeError, match=r"runs code [0-9a-f]{16}.*feedfacefeedface"):
        backends._play(None, None, code_digest="feedfacefeedface")
    monkeypatch.setattr(provenance, "code_digest", lambda: "feedfacefeedface")
    with pytest.raises(RuntimeError, match="feedfacefeedface.*same pursuit-mj sources"):
        command.run_study(config.load(SMALL), tmp_path, workers=2, progress=False)
    with store.Store(tmp_path / store.FILENAME) as database:
        assert database.count() == 0
    monkeypatch.undo()
    result = command.run_study(config.load(SMALL), tmp_path, workers=2, force=True,
                               progress=False)
    assert result.played == result.stored == config.load(SMALL).total_games


@pytest.mark.slow
def test_a_database_of_another_schema_is_refused_unless_forced(small, tmp_path):
    _, out, _ = small
    copy = tmp_path / "old"
    copy.mkdir()
    (copy / store.FILENAME).write_bytes((out / store.FILENAME).read_bytes())
    with sqlite3.connect(copy / store.FILENAME) as connection:
        connection.execute("UPDATE meta SET value = '1' WHERE key = 'schema_version'")
    connection.close()
    with pytest.raises(store.StoreError,
                       match=f"schema 1, this code writes schema {store.SCHEMA_VERSION}"):
        command.run_study(config.load(SMALL), copy, workers=1, progress=False)
    result = command.run_study(config.load(SMALL), copy, workers=2, force=True, progress=False)
    assert result.played == 40 and any("moved the database" in n for n in result.notes)
    assert list(copy.glob(f"{store.FILENAME}.replaced-*"))


KWARGS_STUDY = """
[study]
name = "kwargs"
seed = 1
[games]
task = "dribble"
start_angles = [1.0]
games_per_chain = 1
[task_kwargs]
contact = "play_on"
[noise]
[grid]
filters = ["default"]
pursuers = ["equal_preference", "self_adaptive"]
[pursuer_kwargs]
legal = true
[pursuer_kwargs.self_adaptive]
c0 = 2.0
"""


def test_the_report_writes_keyword_arguments_as_a_study_file_gives_them(tmp_path):
    """report.md names the task's and the pursuers' keyword arguments as `name = value`, per
    pursuer where a pursuer has its own (never as the tuples the cells hold), and a long
    sequence (a learned evader's parameters) by its length."""
    from pursuit_mj.experiments.study import report

    result = command.run_study(config.parse(KWARGS_STUDY), tmp_path, workers=1, progress=False)
    assert result.played == 2 and result.failed == 0
    lines = (tmp_path / "report.md").read_text().splitlines()
    assert "- the task's keyword arguments: contact = 'play_on'" in lines
    assert ("- the pursuers' keyword arguments: every pursuer: legal = True; self_adaptive: "
            "c0 = 2.0") in lines
    assert not [line for line in lines if "keyword arguments" in line and "((" in line]
    assert report.per_name_text((("", (("legal", True),)),), "pursuer") == "legal = True"
    assert report.kwargs_text((("hidden_units", 16), ("parameters", (0.0,) * 322))) == (
        "hidden_units = 16, parameters = (322 values)")
