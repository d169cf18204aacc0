"""The league: a tiny one (2 pursuers x 2 evaders x 2 games) on the study runner, its report,
its seeds (Table 1's on Table 1's starts, held-out ones elsewhere, the same for every pursuer and
evader), its resume after a kill between chains, and its bad input."""

import json
import sqlite3

import numpy as np
import pytest

from pursuit_mj import cli
from pursuit_mj.experiments import league, table1
from pursuit_mj.experiments.study import config as study_config
from pursuit_mj.experiments.study import report, store

TINY = league.LeagueConfig(pursuers=("self_adaptive", "equal_preference"),
                           evaders=("rule_based", "learned"), games=2, angles=(0.4, 1.0),
                           random_chains=2)


def _rows(out):
    rows = {}
    for starts in league.STARTS:
        with store.Store(out / starts / store.FILENAME) as database:
            rows[starts] = database.rows()
    return rows


@pytest.fixture(scope="module")
def played(tmp_path_factory):
    out = tmp_path_factory.mktemp("league")
    result = league.run(TINY, out, workers=2, progress=False)
    return out, result


def test_a_tiny_league_plays_every_pursuer_against_every_evader(played):
    out, result = played
    assert result.played == result.stored == TINY.total_games == 2 * 2 * 2 * (2 + 2)
    assert result.failed == 0
    rows = _rows(out)
    for starts, expected_task in (("table1_starts", "dribble"), ("held_out", "random")):
        cells = {(r["pursuer"], r["evader"]) for r in rows[starts]}
        assert cells == {(p, e) for p in TINY.pursuers for e in TINY.evaders}
        assert {r["task"] for r in rows[starts]} == {expected_task}
    summary = json.loads((out / "summary.json").read_text())
    for starts in league.STARTS:
        for cell in summary["starts"][starts]["cells"]:
            group = [r for r in rows[starts] if (r["pursuer"], r["evader"]) ==
                     (cell["pursuer"], cell["evader"])]
            wins = sum(r["pursuer_won"] for r in group)
            assert cell["wins"] == wins and cell["ok"] == len(group) == 4
            low, high = report.wilson(wins, len(group))
            assert (cell["win_low"], cell["win_high"]) == pytest.approx((low, high))
    text = (out / "league.md").read_text()
    assert "## Table 1's starts" in text and "## held-out random starts" in text
    assert "| self_adaptive | learned |" in text and "Wilson" in text and "paired t" in text
    assert (out / "win_rates.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_p_wins_are_split_into_interceptions_and_e_fouls(played):
    """summary.json's cells count P's interceptions (capture, ball out, ball stopped) and E's
    fouls among the stored games, with the interception rate's Wilson interval; league.md gives
    that rate in a second pursuers x evaders table and the two counts beside the wins."""
    from pursuit_mj.game import referee

    out, _ = played
    rows = _rows(out)
    summary = json.loads((out / "summary.json").read_text())
    text = (out / "league.md").read_text()
    assert "P's interception rate (capture, ball out, ball stopped" in text
    assert "| pursuer | evader | games | P's wins | interceptions | E's fouls |" in text
    kinds = set()
    for starts in league.STARTS:
        part = text.split(f"## {league.STARTS_TITLES[starts]}")[1].split("\n## ")[0]
        for cell in summary["starts"][starts]["cells"]:
            group = [r for r in rows[starts] if (r["pursuer"], r["evader"]) ==
                     (cell["pursuer"], cell["evader"])]
            caught = sum(r["outcome"] in referee.INTERCEPTIONS for r in group)
            fouled = sum(r["outcome"] == "evader_foul" for r in group)
            kinds |= {r["outcome"] for r in group}
            assert (cell["interceptions"], cell["evader_fouls"]) == (caught, fouled)
            assert cell["wins"] == caught + fouled
            assert cell["interception_rate"] == pytest.approx(caught / len(group))
            low, high = report.wilson(caught, len(group))
            assert (cell["interception_low"], cell["interception_high"]) == pytest.approx(
                (low, high))
            assert (f"| {cell['pursuer']} | {cell['evader']} | {len(group)} | {cell['wins']} | "
                    f"{caught} | {fouled} | ") in part
        by = {(c["pursuer"], c["evader"]): c for c in summary["starts"][starts]["cells"]}
        rates = part.split("P's interception rate")[1]
        for pursuer in TINY.pursuers:
            cells = [by[(pursuer, e)] for e in TINY.evaders]
            assert f"| {pursuer} | " + " | ".join(
                f"{c['interception_rate']:.3f} [{c['interception_low']:.3f}, "
                f"{c['interception_high']:.3f}]" for c in cells) + " |" in rates
    assert kinds & set(referee.INTERCEPTIONS), kinds     # the split is exercised


def test_the_paired_difference_is_over_the_same_seeds_chain_by_chain(played):
    out, _ = played
    rows = _rows(out)
    summary = json.loads((out / "summary.json").read_text())
    for starts in league.STARTS:
        for evader in TINY.evaders:
            chains = {}
            for r in rows[starts]:
                if r["evader"] == evader:
                    chains.setdefault((r["start_angle_rad"], r["chain"]), {}).setdefault(
                        r["pursuer"], []).append((r["seed"], r["pursuer_won"]))
            differences = []
            for games in chains.values():
                sa, ep = games["self_adaptive"], games["equal_preference"]
                assert [s for s, _ in sa] == [s for s, _ in ep]        # the same seeds
                differences.append(np.mean([w for _, w in sa]) - np.mean([w for _, w in ep]))
            mean, low, high = report.mean_interval(differences, low=-1.0, high=1.0)
            paired = summary["starts"][starts]["paired"][evader]
            assert paired["chains"] == 2 and paired["difference"] == pytest.approx(mean)
            if np.std(differences) > 0:
                assert (paired["low"], paired["high"]) == pytest.approx((low, high))
            else:                                  # no spread: no interval, not [d, d]
                assert paired["low"] is None and paired["high"] is None


def test_the_league_plays_table1s_seeds_on_its_starts_and_held_out_seeds_elsewhere(played):
    out, _ = played
    rows = _rows(out)
    for r in rows["table1_starts"]:
        index = TINY.angles.index(r["start_angle_rad"])
        assert r["seed"] == table1.game_seed(0, index, r["game"])
    held_out = [r["seed"] for r in rows["held_out"]]
    assert min(held_out) >= study_config.HELD_OUT_SEED_MIN
    assert not set(held_out) & study_config.table1_seeds()
    # Every pursuer and evader plays the same held-out games (common random numbers).
    by_cell = {}
    for r in rows["held_out"]:
        by_cell.setdefault((r["pursuer"], r["evader"]), []).append((r["chain"], r["game"],
                                                                   r["seed"]))
    assert len({tuple(sorted(v)) for v in by_cell.values()}) == 1
    # Training never draws from the held-out half.
    seeds = [study_config.training_seed(0, 1, generation, game) for generation in range(3)
             for game in range(64)]
    assert max(seeds) < study_config.HELD_OUT_SEED_MIN


def test_a_killed_league_resumes_to_the_same_rows(played, tmp_path):
    out, _ = played
    for starts in league.STARTS:
        (tmp_path / starts).mkdir()
        (tmp_path / starts / store.FILENAME).write_bytes(
            (out / starts / store.FILENAME).read_bytes())
    # Killed part-way: chains are stored whole, so the missing ones are whole chains.
    database = tmp_path / "held_out" / store.FILENAME
    with sqlite3.connect(database) as connection:
        connection.execute("DELETE FROM games WHERE chain = 1 AND evader = 'learned'")
        connection.execute("DELETE FROM timings WHERE chain = 1")
    connection.close()
    resumed = league.run(TINY, tmp_path, workers=1, progress=False)
    assert resumed.played == 2 * 2 and resumed.stored == TINY.total_games
    ours, theirs = _rows(tmp_path), _rows(out)
    assert ours == theirs
    again = league.run(TINY, tmp_path, workers=1, progress=False)
    assert again.played == 0
    assert (tmp_path / "league.md").read_text() == (out / "league.md").read_text()


def test_the_evader_is_a_grid_dimension_that_keeps_the_old_cells_ids():
    rule = study_config.Cell("dribble", 1.0, 0.0, (), (), "default", "self_adaptive", 1, 30.0)
    assert "evader" not in rule.key()
    other = study_config.Cell("dribble", 1.0, 0.0, (), (), "default", "self_adaptive", 1, 30.0,
                              evader="feint")
    assert other.key()["evader"] == "feint" and other.cell_id != rule.cell_id
    study = study_config.parse("""
        [study]
        name = "zoo"
        seed = 1
        [games]
        task = "random"
        games_per_chain = 1
        [noise]
        [grid]
        filters = ["default"]
        pursuers = ["equal_preference"]
        evaders = ["rule_based", "feint"]
        [evader_kwargs.feint]
        show_side = "right"
        """)
    assert [(c.evader, c.evader_kwargs) for c in study.cells()] == [
        ("rule_based", ()), ("feint", (("show_side", "right"),))]
    with pytest.raises(study_config.StudyError, match="unknown evader 'nope'; allowed: "
                                                      "rule_based"):
        study_config.parse("""
            [study]
            name = "zoo"
            seed = 1
            [games]
            task = "random"
            games_per_chain = 1
            [noise]
            [grid]
            filters = ["default"]
            pursuers = ["equal_preference"]
            evaders = ["nope"]
            """)


def test_bad_league_input_is_named(capsys, tmp_path):
    with pytest.raises(ValueError, match="--evaders: unknown name 'nope'; allowed: rule_based"):
        league.LeagueConfig(evaders=("nope",))
    with pytest.raises(ValueError, match="--pursuers names equal_preference twice"):
        league.LeagueConfig(pursuers=("equal_preference", "equal_preference"))
    status = cli.main(["league", "--evaders", "rule_based,nope", "--out", str(tmp_path / "x"),
                       "--no-progress"])
    assert status == 2
    assert "--evaders: unknown name 'nope'" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_league_help_shows_the_defaults(capsys):
    with pytest.raises(SystemExit):
        cli.main(["league", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for flag in ("--pursuers", "--evaders", "--games", "--out", "--workers", "--backend",
                 "--legal, --no-legal", "--contact", "--no-progress", "--random-chains"):
        assert flag in text
    assert "(default: 50)" in text and "(default: rule_based,learned)" in text


@pytest.mark.slow
def test_a_league_and_a_training_on_ray_give_what_the_process_pool_gives(played, tmp_path,
                                                                          monkeypatch):
    ray = pytest.importorskip("ray", reason="the ray backend needs the cluster extra")
    from pursuit_mj.experiments import training

    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    out, _ = played
    result = league.run(TINY, tmp_path / "league", workers=2, backend="ray", progress=False)
    assert result.played == TINY.total_games and not ray.is_initialized()
    assert _rows(tmp_path / "league") == _rows(out)
    config = training.TrainingConfig(generations=2, games_per_candidate=2, population=4,
                                     validation_games=2, seed=5)
    local = training.train(config, tmp_path / "local", workers=2, progress=False)
    on_ray = training.train(config, tmp_path / "ray", workers=2, backend="ray", progress=False)
    assert not ray.is_initialized()
    np.testing.assert_array_equal(on_ray.parameters, local.parameters)


def test_a_noise_study_over_evaders_reports_each_evader(tmp_path):
    from pursuit_mj.experiments.study import command

    study = study_config.parse("""
        [study]
        name = "zoo"
        seed = 1
        [games]
        task = "dribble"
        start_angles = [1.0]
        games_per_chain = 1
        [noise]
        [grid]
        filters = ["default"]
        pursuers = ["equal_preference"]
        evaders = ["rule_based", "line_runner"]
        """)
    result = command.run_study(study, tmp_path, workers=1, progress=False)
    assert result.played == 2 and result.failed == 0
    with store.Store(tmp_path / store.FILENAME) as database:
        assert [r["evader"] for r in database.rows()] == ["line_runner", "rule_based"]
    text = (tmp_path / "report.md").read_text()
    assert "| noise level | filter | pursuer | evader | k |" in text
    assert "| - | default | equal_preference | line_runner | 1 | 1 |" in text
