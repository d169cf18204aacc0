"""`pursuit-mj table1 --team` end to end on a tiny run (2 games at 1.0 rad): the files, the
rows and their seeds, who a foul or capture concerns, the report's figures against the CSV, the
solo rows as the solo Table 1 gives them; and the team game's record and picture."""

import csv

import numpy as np
import pytest

from pursuit_mj import cli
from pursuit_mj.experiments import table1, team_table1

ARGS = ["table1", "--team", "--games", "2", "--angles", "1.0", "--no-progress"]


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    out = tmp_path_factory.mktemp("team")
    assert cli.main(ARGS + ["--workers", "2", "--out", str(out)]) == 0
    with open(out / "games.csv") as file:
        rows = list(csv.DictReader(file))
    return out, rows


def test_every_file_is_written_and_a_lost_picture_only_where_a_game_was_lost(tiny):
    out, rows = tiny
    lost = any(r["team"] == "self_adaptive" and r["pursuer_won"] == "0" for r in rows)
    for name in team_table1.FILES:
        assert (out / name).exists() == (name != "team_lost.png" or lost), name


def test_every_team_and_the_solo_pursuer_play_table1s_seeds(tiny):
    _, rows = tiny
    assert [r["team"] for r in rows] == [t for t in (*team_table1.TEAMS,
                                                     team_table1.SOLO_LABEL) for _ in (1, 2)]
    for r in rows:
        assert int(r["seed"]) == table1.game_seed(0, 0, int(r["game"]) - 1)
        assert r["angle_rad"] == "1.0"


def test_each_foul_or_capture_names_its_pursuer(tiny):
    _, rows = tiny
    for r in rows:
        named = r["outcome"] in ("capture", "pursuer_foul", "evader_foul")
        allowed = ({"pursuer"} if r["team"] == team_table1.SOLO_LABEL
                   else {"pursuer_0", "pursuer_1"})
        assert (r["concerns"] in allowed) if named else r["concerns"] == "", r


def test_the_report_gives_the_wins_and_what_the_team_adds_as_the_csv_counts_them(tiny):
    out, rows = tiny
    text = (out / "table1.md").read_text()
    wins = {t: sum(int(r["pursuer_won"]) for r in rows if r["team"] == t)
            for t in (*team_table1.TEAMS, team_table1.SOLO_LABEL)}
    for team, won in wins.items():
        assert f"| {team} | {won}/2 {table1._wilson_text(won, 2)} |" in text
    adds = wins["self_adaptive"] - wins[team_table1.SOLO_LABEL]
    effect = wins["self_adaptive"] - wins["equal_preference"]
    row = next(line for line in text.splitlines() if line.startswith("| all |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[1].split()[0] == f"{effect:+d}" and cells[2].split()[0] == f"{adds:+d}"
    assert "what the team adds" in text and "(P0 / P1)" in text


def test_the_solo_rows_are_the_solo_legal_table1s(tiny, tmp_path):
    _, rows = tiny
    assert cli.main(["table1", "--legal", "--pursuers", "self_adaptive", "--games", "2",
                     "--angles", "1.0", "--no-progress", "--workers", "1",
                     "--out", str(tmp_path)]) == 0
    with open(tmp_path / "games.csv") as file:
        solo = [(r["seed"], r["outcome"], r["duration_s"]) for r in csv.DictReader(file)]
    assert solo == [(r["seed"], r["outcome"], r["duration_s"]) for r in rows
                    if r["team"] == team_table1.SOLO_LABEL]


@pytest.mark.parametrize("flag", [["--pursuers", "self_adaptive"], ["--legal"],
                                  ["--horizon", "2"], ["--plot-games", "1"]])
def test_solo_only_flags_are_refused_with_team_in_one_line(flag, capsys, tmp_path):
    assert cli.main(ARGS + flag + ["--out", str(tmp_path / "out")]) == 2
    error = capsys.readouterr().err.strip()
    assert len(error.splitlines()) == 1 and flag[0] in error and "--team" in error
    assert not (tmp_path / "out").exists()


def _team_game(name="self_adaptive", angle=1.0, seed=0):
    from pursuit_mj import pursuers, suite
    from pursuit_mj.game import play

    env = suite.load("intercept", "dribble", task_kwargs={"pursuers": 2, "start_angle": angle,
                                                          "evader": "rule_based"})
    env.task.seed(seed)
    return env, play.run_game(env, pursuers.make_team(name, legal=True))


def test_a_team_game_records_every_pursuers_pose_and_who_it_concerns():
    env, result = _team_game()
    trajectory = result.trajectory
    cycles = len(trajectory["time"])
    assert trajectory["pursuer_poses"].shape == (cycles, 2, 3)
    assert trajectory["actions"].shape == (cycles, 2)
    assert trajectory["wheels"].shape == (cycles, 2, 2)
    np.testing.assert_array_equal(trajectory["pursuer_pose"], trajectory["pursuer_poses"][:, 0])
    assert not np.allclose(trajectory["pursuer_poses"][:, 0], trajectory["pursuer_poses"][:, 1])
    referee = env.task.referee
    expected = (referee.call.pursuer if referee.call is not None else
                referee.captured_by if result.outcome == "capture" else None)
    assert result.pursuer == expected and result.pursuer is not None


def test_a_solo_game_keeps_its_record():
    from pursuit_mj import pursuers, suite
    from pursuit_mj.game import play

    env = suite.load("intercept", "dribble", task_kwargs={"start_angle": 0.2})
    env.task.seed(0)
    result = play.run_game(env, pursuers.make("pure_pursuit"))
    assert set(result.trajectory) == set(play.TRAJECTORY_KEYS)
    assert result.trajectory["wheels"].shape == (len(result.trajectory["time"]), 2)
    assert result.pursuer == ("pursuer" if result.outcome in ("capture", "pursuer_foul",
                                                               "evader_foul") else None)


def test_the_team_picture_draws_every_pursuer(tmp_path):
    import matplotlib.pyplot as plt

    from pursuit_mj.experiments import plots

    _, result = _team_game()
    fig, ax = plt.subplots()
    plots.draw_team_game(ax, result.trajectory)
    labels = {line.get_label() for line in ax.lines} | {p.get_label() for p in ax.patches}
    plt.close(fig)
    assert {"P0", "P1", "E", "ball", "P0 at the end", "P1 at the end", "E at the end",
            "capture zone (end)"} <= labels
    plots.plot_game(result.trajectory, tmp_path / "team.png", "team")
    assert (tmp_path / "team.png").stat().st_size > 10_000
