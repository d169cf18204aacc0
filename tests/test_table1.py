"""`pursuit-mj table1` end to end: every file and column, the rows as they have always come out,
resume, and the worker count changes nothing."""

import csv
import math
import json
import sqlite3

import numpy as np
import pytest

from pursuit_mj import cli
from pursuit_mj.experiments import table1

ARGS = ["table1", "--angles", "0,0.2", "--games", "5", "--no-progress", "--contact", "play_on"]
# (angle, pursuer, game): (seed, outcome, duration_s) of Table 1 with body contact as physics and
# nothing more (the first five games of its first two chains): the rows must stay as they are.
PINNED = {
    ("0.0", "self_adaptive", 1): (2968811710, "goal", 6.7),
    ("0.0", "self_adaptive", 2): (3831201730, "goal", 2.1),
    ("0.0", "self_adaptive", 3): (2926792190, "goal", 9.0),
    ("0.0", "self_adaptive", 4): (198478470, "capture", 0.9),
    ("0.0", "self_adaptive", 5): (53917133, "goal", 2.1),
    ("0.0", "equal_preference", 1): (2968811710, "goal", 6.7),
    ("0.0", "equal_preference", 2): (3831201730, "goal", 9.0),
    ("0.0", "equal_preference", 3): (2926792190, "goal", 6.7),
    ("0.0", "equal_preference", 4): (198478470, "goal", 6.7),
    ("0.0", "equal_preference", 5): (53917133, "goal", 11.2),
    ("0.2", "self_adaptive", 1): (3964924996, "capture", 0.9),
    ("0.2", "equal_preference", 5): (1735430462, "capture", 0.9),
}


@pytest.fixture(scope="module")
def two_workers(tmp_path_factory):
    out = tmp_path_factory.mktemp("two")
    assert cli.main(ARGS + ["--workers", "2", "--out", str(out)]) == 0
    return out


@pytest.mark.slow
def test_every_file_is_written(two_workers):
    for name in table1.FILES:
        assert (two_workers / name).stat().st_size > 0, name
    paths = sorted(p.name for p in (two_workers / "paths").iterdir())
    assert len(paths) == 2 * 2 * 2 and "angle_0.2_self_adaptive_game_5.png" in paths
    tables = sorted(p.name for p in (two_workers / "preferences").iterdir())
    assert tables == ["self_adaptive_angle_0.2.json", "self_adaptive_angle_0.json"]
    assert not list(two_workers.rglob(".*"))  # no temporary file left behind


def test_the_csv_has_one_row_per_game_with_every_column(two_workers):
    with open(two_workers / "games.csv") as f:
        rows = list(csv.DictReader(f))
    assert tuple(rows[0]) == table1.CSV_COLUMNS
    assert len(rows) == 2 * 2 * 5
    assert {(r["angle_rad"], r["pursuer"]) for r in rows} == {
        (a, p) for a in ("0.0", "0.2") for p in ("self_adaptive", "equal_preference")}
    for r in rows:
        assert r["outcome"] in ("capture", "ball_out", "ball_stopped", "goal", "timeout",
                                "pursuer_foul", "evader_foul")
        assert r["pursuer_won"] == str(int(r["outcome"] in ("capture", "ball_out",
                                                            "ball_stopped", "evader_foul")))
        assert 0.0 < float(r["duration_s"]) <= 30.0 + 1e-6
        assert int(r["seed"]) >= 0
    # paired: the same seed for both pursuers at the same angle and game
    seeds = {(r["angle_rad"], r["game"], r["pursuer"]): r["seed"] for r in rows}
    assert all(seeds[(a, g, "self_adaptive")] == seeds[(a, g, "equal_preference")]
               for a, g, _ in seeds)


def test_the_markdown_sets_the_paper_beside_ours(two_workers):
    text = (two_workers / "table1.md").read_text()
    assert "self_adaptive (paper)" in text and "equal_preference (ours)" in text
    assert "| 0 | 50/50: all 50 |" in text and "| 0.2 | 50/50: all 50 |" in text
    assert "/5 [" in text and "%]: " in text


def test_the_config_and_trajectories_are_recorded(two_workers):
    config = json.loads((two_workers / "config.json").read_text())
    assert config["angles"] == [0.0, 0.2] and config["games"] == 5
    with np.load(two_workers / "trajectories.npz") as data:
        assert "0.2/self_adaptive/1/pursuer_pose" in data.files
        assert data["0.2/self_adaptive/1/pursuer_pose"].shape[1] == 3


@pytest.mark.slow
def test_one_worker_gives_the_same_csv(two_workers, tmp_path):
    assert cli.main(ARGS + ["--workers", "1", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "games.csv").read_text() == (two_workers / "games.csv").read_text()


def test_another_configuration_in_out_is_refused_and_kept(two_workers, capsys):
    before = (two_workers / "games.csv").read_text()
    assert cli.main(["table1", "--angles", "0.2", "--games", "1", "--no-progress",
                     "--out", str(two_workers)]) == 2
    assert "holds results of another configuration" in capsys.readouterr().err
    assert (two_workers / "games.csv").read_text() == before


@pytest.mark.parametrize("args, message", [
    (["--angles", "0,abc"], "angles must be comma-separated"),
    (["--games", "0"], "expected a number > 0"),
    (["--pursuers", "hunter"], "unknown pursuer 'hunter'; valid pursuers"),
    (["--angles", "1.0,1.0"], "angle(s) 1 given twice"),
    (["--horizon", "5"], "the horizon k is 1 to 4"),
    (["--plot-games", "7"], "plot games must be between 1 and 1"),
    (["--backend", "slurm"], "invalid choice: 'slurm'"),
    (["--out", "/proc/forbidden"], "cannot write the output folder"),
    (["--plot-games", "0"], "game numbers start at 1"),
])
def test_bad_arguments_give_one_line_and_exit_2(args, message, capsys):
    code = None
    try:
        code = cli.main(["table1", "--games", "1", "--no-progress"] + args)
    except SystemExit as exit_:  # argparse's own errors
        code = exit_.code
    err = capsys.readouterr().err
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1


def test_the_rows_stay_as_they_are(two_workers):
    with open(two_workers / "games.csv") as f:
        rows = {(r["angle_rad"], r["pursuer"], int(r["game"])): r for r in csv.DictReader(f)}
    for key, (seed, outcome, duration) in PINNED.items():
        row = rows[key]
        assert (int(row["seed"]), row["outcome"], row["duration_s"]) == (
            seed, outcome, repr(duration)), key
        assert table1.game_seed(0, ("0.0", "0.2").index(key[0]), key[2] - 1) == seed


def test_provenance_names_the_code_and_the_library_versions(two_workers):
    from pursuit_mj.experiments.study import provenance

    record = json.loads((two_workers / "provenance.json").read_text())
    assert record["code_digest"] == provenance.code_digest()
    assert record["libraries"] == provenance.library_versions()
    assert set(record["libraries"]) >= {"python", "mujoco", "dm-control", "numpy", "scipy",
                                        "filterpy"}
    assert provenance.libraries_text() in (two_workers / "table1.md").read_text()


@pytest.mark.slow
def test_a_stopped_run_resumes_with_the_missing_chains_only(two_workers, tmp_path):
    out = tmp_path / "resumed"
    out.mkdir()
    for name in ("study.sqlite", "config.json"):
        (out / name).write_bytes((two_workers / name).read_bytes())
    with sqlite3.connect(out / "study.sqlite") as connection:
        cell, = connection.execute("SELECT cell_id FROM games WHERE pursuer = 'self_adaptive' "
                                   "AND start_angle_rad = 0.2 LIMIT 1").fetchone()
        for table in ("games", "timings", "kept"):
            connection.execute(f"DELETE FROM {table} WHERE cell_id = ?", (cell,))
    connection.close()
    config = table1.Table1Config(angles=(0.0, 0.2), games=5,
                                 task_kwargs={"contact": "play_on"})
    rows, _ = table1.run(config, out, workers=1, progress=False)
    with sqlite3.connect(out / "study.sqlite") as connection:
        runs = connection.execute("SELECT games FROM runs ORDER BY run_id").fetchall()
    connection.close()
    assert runs[-1] == (5,)                           # one chain played again, no more
    assert (out / "games.csv").read_text() == (two_workers / "games.csv").read_text()
    assert (out / "preferences" / "self_adaptive_angle_0.2.json").read_text() == (
        two_workers / "preferences" / "self_adaptive_angle_0.2.json").read_text()
    assert not (out / "study.lock").exists()


def test_force_leaves_nothing_of_the_old_run_behind(two_workers, tmp_path):
    out = tmp_path / "forced"
    out.mkdir()
    for path in two_workers.rglob("*"):
        if path.is_file():
            target = out / path.relative_to(two_workers)
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(path.read_bytes())
    assert cli.main(["table1", "--angles", "0.6", "--games", "1", "--pursuers", "self_adaptive",
                     "--no-progress", "--force", "--out", str(out)]) == 0
    assert sorted(p.name for p in (out / "paths").iterdir()) == [
        "angle_0.6_self_adaptive_game_1.png"]
    assert sorted(p.name for p in (out / "preferences").iterdir()) == [
        "self_adaptive_angle_0.6.json"]
    with open(out / "games.csv") as f:
        assert len(list(csv.DictReader(f))) == 1


def test_the_oracle_gets_its_environment(tmp_path):
    assert cli.main(["table1", "--angles", "1.0", "--games", "1", "--pursuers", "oracle",
                     "--no-progress", "--out", str(tmp_path)]) == 0
    with open(tmp_path / "games.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 1 and rows[0]["pursuer"] == "oracle" and rows[0]["outcome"]


def test_an_angle_beyond_a_full_turn_is_warned_of(capsys):
    config = table1.Table1Config(angles=(57.0, 1.0), games=1)
    assert "57 degrees is 0.9948 rad" in config.warnings()[0]
    assert table1.Table1Config(angles=(6.0, -6.2), games=1).warnings() == []
    assert cli.main(["table1", "--angles", "57", "--games", "1", "--no-progress",
                     "--out", "/proc/forbidden"]) == 2
    err = capsys.readouterr().err
    assert "warning: start angle(s) 57 exceed a full turn" in err


def test_task_and_pursuer_keyword_arguments_are_checked_and_recorded():
    plain = table1.Table1Config(angles=(1.0,), games=1)
    shot = table1.Table1Config(angles=(1.0,), games=1, task_kwargs={"shot_speed_mps": 4.0},
                               pursuer_kwargs={"step_s": 0.5})
    assert plain.study().digest() != shot.study().digest()
    assert "task_kwargs" not in plain.to_dict()
    assert shot.to_dict()["task_kwargs"] == {"shot_speed_mps": 4.0}
    cell = shot.study().cells()[0]
    assert dict(cell.task_kwargs) == {"shot_speed_mps": 4.0}
    assert dict(cell.pursuer_kwargs) == {"step_s": 0.5}
    with pytest.raises(ValueError, match="unknown task keyword"):
        table1.Table1Config(angles=(1.0,), task_kwargs={"no_such": 1})
    with pytest.raises(ValueError, match="takes no keyword argument"):
        table1.Table1Config(angles=(1.0,), pursuers=("pure_pursuit",),
                            pursuer_kwargs={"step_s": 0.5})


def test_the_learning_effect_is_the_paired_difference_with_its_t_interval():
    """Hand-worked: at one angle the learner wins games 1-3 and 5, the contrast games 1 and 4
    (paired differences 0, 1, 1, -1, 1: sum 2, mean 0.4, s = sqrt(0.8)); the interval is
    5 * (0.4 +- t(0.975, 4) * sqrt(0.8) / sqrt(5))."""
    wins = {"self_adaptive": (1, 1, 1, 0, 1), "equal_preference": (1, 0, 0, 1, 0)}
    rows = [{"angle_rad": 0.4, "pursuer": name, "game": g + 1, "outcome": "capture" if w else
             "goal", "pursuer_won": w} for name, ws in wins.items() for g, w in enumerate(ws)]
    difference, low, high = table1.learning_effect(rows, 0.4)
    half = 2.7764451051977987 * math.sqrt(0.8) / math.sqrt(5)
    assert difference == 2
    assert math.isclose(low, 5 * (0.4 - half)) and math.isclose(high, 5 * (0.4 + half))
    assert table1.learning_effect(rows, 0.8) is None


def test_the_table_gives_wilson_intervals_the_outcome_mix_and_the_learning_effect(two_workers):
    text = (two_workers / "table1.md").read_text()
    # 5 captures of 5 at 0.2 rad: Wilson's 95 % interval is [56.6, 100] %.
    assert "5/5 [57-100 %]" in text
    assert "| pursuer | wins [95 %] | capture | ball out | ball stopped | goal | timeout | " \
           "pursuer foul | evader foul | median game (s) |" in text
    assert "| start angle (rad) | self_adaptive - equal_preference [95 %] |" in text


def _wins_by_kind_table(text):
    """{(start angle text, pursuer): (wins, interceptions, E's fouls)} read from table1.md's
    table of P's wins by kind."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines)
                 if line.startswith("| start angle (rad) |") and "| E's fouls |" in line)
    pursuers = [cell.removesuffix(" wins") for cell in lines[start].strip("|").split(" | ")[1::3]]
    table = {}
    for line in lines[start + 2:]:
        if not line.startswith("|"):
            break
        cells = line.strip("| ").split(" | ")
        for index, name in enumerate(pursuers):
            wins, caught, fouled = cells[1 + 3 * index: 4 + 3 * index]
            table[(cells[0], name)] = (int(wins.partition("/")[0]), int(caught.split()[0]),
                                       int(fouled))
    return table


@pytest.mark.slow
def test_wins_split_into_interceptions_and_e_fouls_as_the_csv_counts_them(tmp_path):
    """Two legal games at 0.2 and 0.6 rad under the foul rules, where P wins both ways: the
    table of P's wins by kind counts, per angle and in total, the interceptions (capture, ball
    out, ball stopped) and E's fouls (evader_foul) of games.csv, and they add up to the wins."""
    from pursuit_mj.game import referee

    assert cli.main(["table1", "--legal", "--games", "2", "--angles", "0.2,0.6", "--workers",
                     "1", "--no-progress", "--out", str(tmp_path)]) == 0
    with open(tmp_path / "games.csv") as f:
        rows = list(csv.DictReader(f))
    assert tuple(rows[0]) == table1.CSV_COLUMNS
    outcomes = {r["outcome"] for r in rows}
    assert outcomes & set(referee.INTERCEPTIONS) and "evader_foul" in outcomes, outcomes
    table = _wins_by_kind_table((tmp_path / "table1.md").read_text())
    for angle in ("0.2", "0.6", "total"):
        for name in ("self_adaptive", "equal_preference"):
            mine = [r for r in rows if r["pursuer"] == name and angle in (r["angle_rad"],
                                                                          "total")]
            expected = (sum(int(r["pursuer_won"]) for r in mine),
                        sum(r["outcome"] in referee.INTERCEPTIONS for r in mine),
                        sum(r["outcome"] == "evader_foul" for r in mine))
            assert table[(angle, name)] == expected, (angle, name)
            assert expected[0] == expected[1] + expected[2]


def test_the_wins_by_kind_table_reads_as_the_games_went():
    """Hand-made games: at 0.4 rad self_adaptive captures, puts the ball out and wins on E's
    foul, then concedes a goal; the table gives 3/4 wins, 2 interceptions with their Wilson
    interval, 1 E's foul, and a pursuer foul is no win of either kind."""
    config = table1.Table1Config(angles=(0.4,), games=4, pursuers=("self_adaptive",))
    played = ("capture", "ball_out", "evader_foul", "goal")
    rows = [{"angle_rad": 0.4, "pursuer": "self_adaptive", "game": g + 1, "outcome": o,
             "pursuer_won": int(o != "goal")} for g, o in enumerate(played)]
    lines = table1._wins_by_kind_lines(config, rows)
    assert "| start angle (rad) | self_adaptive wins | interceptions | E's fouls |" in lines
    assert "| 0.4 | 3/4 | 2 [15-85 %] | 1 |" in lines
    assert "| total | 3/4 | 2 [15-85 %] | 1 |" in lines
    rows[3].update(outcome="pursuer_foul")
    assert "| 0.4 | 3/4 | 2 [15-85 %] | 1 |" in table1._wins_by_kind_lines(config, rows)


@pytest.mark.slow
def test_table1_plays_the_evader_it_is_given(tmp_path):
    """`--evader` reaches the games: the body-aware evader's chains differ from the rule-based
    one's on the same seeds, the table says which E played, and a default configuration's
    record does not name one (so results written before it still resume)."""
    assert "evader" not in table1.Table1Config().to_dict()
    with pytest.raises(ValueError, match="unknown evader 'nobody'"):
        table1.Table1Config(evader="nobody")
    outs = {}
    for name in ("rule_based", "body_aware"):
        out = tmp_path / name
        assert cli.main(["table1", "--legal", "--evader", name, "--games", "2", "--angles", "0.6",
                         "--pursuers", "equal_preference", "--workers", "1", "--no-progress",
                         "--out", str(out)]) == 0
        outs[name] = (out / "games.csv").read_text()
    assert outs["rule_based"] != outs["body_aware"]
    assert "evader body_aware" in (tmp_path / "body_aware" / "table1.md").read_text()
