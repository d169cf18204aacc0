"""The team league (`pursuit-mj league --team`): a tiny one (one team x 2 evaders x 2 games) plays
the team task with two pursuers on the team Table 1's games object, its report splits E's fouls
and the team's own fouls by pursuer, and the solo form's options are refused before any game."""

import json

import pytest

from pursuit_mj import cli, pursuers
from pursuit_mj.experiments import league, protocol, team_table1
from pursuit_mj.experiments.study import store

ARGS = ["league", "--team", "--games", "2", "--evaders", "rule_based,body_aware", "--pursuers",
        "self_adaptive", "--angles", "1.0", "--random-chains", "1", "--workers", "2",
        "--no-progress"]


def _rows(out):
    rows = {}
    for starts in league.STARTS:
        with store.Store(out / starts / store.FILENAME) as database:
            rows[starts] = [dict(r, concerns=database.concerns(r["cell_id"], r["chain"]).get(
                r["game"], "")) for r in database.rows()]
    return rows


@pytest.fixture(scope="module")
def played(tmp_path_factory):
    out = tmp_path_factory.mktemp("team-league")
    status = cli.main(ARGS + ["--out", str(out)])
    return out, status


def test_a_tiny_team_league_plays_the_team_task_with_two_pursuers(played):
    out, status = played
    assert status == 0
    rows = _rows(out)
    for starts, task in (("table1_starts", "dribble"), ("held_out", "random")):
        assert len(rows[starts]) == 2 * 2 and {r["status"] for r in rows[starts]} == {"ok"}
        assert {r["task"] for r in rows[starts]} == {task}
        # Its cells are the team Table 1's: TeamGames plays them with two pursuers.
        assert {(r["pursuer"], r["evader"]) for r in rows[starts]} == {
            (team_table1.cell_name("self_adaptive"), e) for e in ("rule_based", "body_aware")}
    concerned = {r["concerns"] for part in rows.values() for r in part
                 if r["outcome"] in league.BY_PURSUER}
    assert concerned and concerned <= {"pursuer_0", "pursuer_1"}
    summary = json.loads((out / "summary.json").read_text())
    assert summary["league"]["team"] is True
    assert summary["league"]["pursuers"] == ["self_adaptive"]
    for starts in league.STARTS:
        for cell in summary["starts"][starts]["cells"]:
            group = [r for r in rows[starts] if r["evader"] == cell["evader"]]
            assert cell["pursuer"] == "self_adaptive" and cell["ok"] == len(group) == 2
            assert cell["wins"] == sum(r["pursuer_won"] for r in group)
            for outcome in league.BY_PURSUER:
                assert cell["by_pursuer"][outcome] == [
                    sum(r["outcome"] == outcome and r["concerns"] == f"pursuer_{k}"
                        for r in group) for k in range(team_table1.TEAM_SIZE)]
            assert sum(cell["by_pursuer"]["evader_foul"]) == cell["evader_fouls"]


def test_the_team_report_reads_as_the_solo_one_with_fouls_by_pursuer(played):
    out, _ = played
    text = (out / "league.md").read_text()
    summary = json.loads((out / "summary.json").read_text())
    assert text.startswith("# Team league\n")
    assert "## Table 1's starts" in text and "## held-out random starts" in text
    assert "P's win rate over finished games with the Wilson 95 % interval" in text
    assert "| team | rule_based | body_aware |" in text
    assert ("| team | evader | games | P's wins | interceptions | E's fouls (P0 / P1) | "
            "own fouls (P0 / P1) | win rate [95 % Wilson] | outcomes |") in text
    assert "trained in the 1-v-1 game, it sees P0" not in text      # no learned evader here
    for starts in league.STARTS:
        part = text.split(f"## {league.STARTS_TITLES[starts]}")[1].split("\n## ")[0]
        for c in summary["starts"][starts]["cells"]:
            e, f = c["by_pursuer"]["evader_foul"], c["by_pursuer"]["pursuer_foul"]
            assert (f"| self_adaptive | {c['evader']} | 2 | {c['wins']} | {c['interceptions']} | "
                    f"{sum(e)} ({e[0]} / {e[1]}) | {sum(f)} ({f[0]} / {f[1]}) | ") in part
        assert "Learning's worth" not in part       # one team: nothing to pair it with
    assert (out / "win_rates.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_team_league_defaults_to_every_team_and_is_another_study():
    config = league.LeagueConfig(team=True)
    assert config.pursuers == pursuers.TEAM_NAMES
    assert league.LeagueConfig().pursuers == protocol.PAIRED
    solo = league.LeagueConfig(pursuers=("self_adaptive",), evaders=("rule_based",))
    team = league.LeagueConfig(pursuers=("self_adaptive",), evaders=("rule_based",), team=True)
    for starts, study in team.studies().items():
        assert study.digest() != solo.studies()[starts].digest()
        assert study.pursuers == (team_table1.cell_name("self_adaptive"),)
        assert study.pursuer_kwargs == ()                  # the team's own legal form


def test_the_team_league_takes_team_names_only():
    with pytest.raises(ValueError, match="--pursuers: unknown name 'minimax'; allowed: "
                                         + ", ".join(pursuers.TEAM_NAMES)):
        league.LeagueConfig(pursuers=("minimax",), team=True)
    with pytest.raises(ValueError, match="--horizon is the solo league's"):
        league.LeagueConfig(horizon=2, team=True)


@pytest.mark.parametrize("flags", [["--legal"], ["--no-legal"], ["--horizon", "2"],
                                   ["--legal-prediction", "hold"],
                                   ["--evader-speed", "constant"]])
def test_the_solo_form_is_refused_with_team_before_any_game(flags, capsys, tmp_path):
    out = tmp_path / "x"
    assert cli.main(ARGS + flags + ["--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    flag = "--legal/--no-legal" if flags[0] in ("--legal", "--no-legal") else flags[0]
    assert err[0].startswith(f"pursuit-mj league: error: {flag} is the solo league's; "
                             "--team plays the teams")
    assert not out.exists()


def test_a_solo_league_keeps_its_defaults_when_the_form_is_not_given(monkeypatch, tmp_path):
    seen = {}

    def run(config, out, **kwargs):
        seen["config"] = config
        raise RuntimeError("stop before playing")

    monkeypatch.setattr(league, "run", run)
    assert cli.main(["league", "--out", str(tmp_path / "x"), "--no-progress"]) == 2
    config = seen["config"]
    assert (config.team, config.pursuers, config.legal, config.legal_prediction,
            config.evader_speed, config.horizon) == (False, protocol.PAIRED, protocol.LEGAL,
                                                     "brake", None, protocol.HORIZON)
    assert cli.main(["league", "--no-legal", "--horizon", "2", "--out", str(tmp_path / "x"),
                     "--no-progress"]) == 2
    assert (seen["config"].legal, seen["config"].horizon) == (False, 2)
