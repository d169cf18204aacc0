"""A study killed part-way (SIGKILL to its whole process group) resumes by playing only what is
missing, and ends with exactly the rows of an uninterrupted run, value for value."""

import os
import pathlib
import signal
import sqlite3
import subprocess
import sys
import time

import pytest

from pursuit_mj.experiments.study import command, config, store

ROOT = pathlib.Path(__file__).resolve().parent.parent
SMALL = ROOT / "examples" / "small-study.toml"


def _count(path):
    """Games stored so far (0 while the database does not exist yet)."""
    if not path.exists():
        return 0
    connection = sqlite3.connect(path, timeout=5)
    try:
        return connection.execute("SELECT COUNT(*) FROM games").fetchone()[0]
    except sqlite3.OperationalError:      # created but its schema not yet visible
        return 0
    finally:
        connection.close()


def _rows(out):
    with store.Store(out / store.FILENAME) as database:
        return database.rows()


@pytest.mark.slow
def test_a_killed_study_resumes_to_the_rows_of_an_uninterrupted_run(tmp_path):
    study_file = tmp_path / "kill-study.toml"
    study_file.write_text(SMALL.read_text().replace("chains_per_cell = 1", "chains_per_cell = 3"))
    study = config.load(study_file)
    killed, whole = tmp_path / "killed", tmp_path / "whole"
    database = killed / store.FILENAME

    process = subprocess.Popen(
        [sys.executable, "-m", "pursuit_mj.cli", "noise-study", str(study_file),
         "--out", str(killed), "--workers", "2", "--no-progress"], cwd=ROOT,
        start_new_session=True,
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 120
        while _count(database) < 20:
            assert process.poll() is None, process.stderr.read().decode()
            assert time.monotonic() < deadline, "the study stored nothing in 120 s"
            time.sleep(0.05)
    finally:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
    at_kill = _count(database)
    assert 20 <= at_kill < study.total_games, at_kill
    assert at_kill % study.games_per_chain == 0          # whole chains only

    resumed = command.run_study(study, killed, workers=2, progress=False)
    assert resumed.played == study.total_games - at_kill
    command.run_study(study, whole, workers=2, progress=False)
    assert _rows(killed) == _rows(whole)
    assert len(_rows(whole)) == study.total_games
    with sqlite3.connect(database) as connection:
        runs = connection.execute("SELECT games FROM runs ORDER BY run_id").fetchall()
    assert runs[-1] == (study.total_games - at_kill,)
