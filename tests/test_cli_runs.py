"""The run commands as a user meets them: table1, league and train-evader say what they played
now beside what their folder stores; train-evader's --force moves another run aside; league's
--evader-weights plays the weights train-evader writes, refused by name where it cannot."""

import argparse
import hashlib
import json
import sqlite3

import numpy as np
import pytest

from pursuit_mj import cli
from pursuit_mj.evaders import learned
from pursuit_mj.experiments import league, protocol, table1, training

TABLE1 = ["table1", "--angles", "1.0", "--games", "1", "--workers", "1", "--no-progress"]
TRAIN = ["train-evader", "--generations", "1", "--population", "2", "--games-per-candidate", "1",
         "--validation-games", "0", "--workers", "1", "--no-progress"]
LEAGUE = ["league", "--pursuers", "equal_preference", "--angles", "1.0", "--games", "2",
          "--random-chains", "0", "--workers", "1", "--no-progress"]


def _run(argv, capsys):
    """(exit status, stdout's last line, stderr's lines) of one command."""
    try:
        status = cli.main(argv)
    except SystemExit as exit_:        # argparse's own errors
        status = exit_.code
    captured = capsys.readouterr()
    out = captured.out.strip().splitlines()
    return status, out[-1] if out else "", captured.err.strip().splitlines()


@pytest.mark.slow
def test_table1_says_what_it_played_now_and_what_is_stored(tmp_path, capsys):
    """A first run plays both chains; a second plays none; one resumed after a chain was lost
    plays that chain alone: each says so, beside the 2 of 2 games stored."""
    out = str(tmp_path / "t1")
    status, last, err = _run(TABLE1 + ["--out", out], capsys)
    assert status == 0 and last.startswith("table1: 2 games played now in "), (last, err)
    assert ", 2 of 2 stored (local); results in " in last
    status, last, _ = _run(TABLE1 + ["--out", out], capsys)
    assert status == 0 and last.startswith("table1: 0 games played now in "), last
    assert ", 2 of 2 stored (local)" in last and "games/s" not in last
    with sqlite3.connect(tmp_path / "t1" / "study.sqlite") as connection:   # a chain lost
        cell, = connection.execute("SELECT cell_id FROM games WHERE pursuer = 'self_adaptive'"
                                   ).fetchone()
        for table in ("games", "timings", "kept"):
            connection.execute(f"DELETE FROM {table} WHERE cell_id = ?", (cell,))
    connection.close()
    status, last, _ = _run(TABLE1 + ["--out", out], capsys)
    assert status == 0 and last.startswith("table1: 1 games played now in "), last
    assert ", 2 of 2 stored" in last


def test_train_evader_says_what_it_played_now_and_what_is_stored(tmp_path, capsys):
    out = str(tmp_path / "run")
    status, last, err = _run(TRAIN + ["--out", out], capsys)
    assert status == 0, (last, err)
    assert last.startswith("train-evader: 2 games played now in "), last
    assert ", 1 of 1 generations (2 of 2 games) stored; " in last
    status, last, _ = _run(TRAIN + ["--out", out], capsys)
    assert status == 0 and last.startswith("train-evader: 0 games played now in "), last
    assert ", 1 of 1 generations (2 of 2 games) stored; " in last


@pytest.mark.slow
def test_train_evader_force_moves_another_run_aside_and_starts_anew(tmp_path, capsys):
    """Another configuration's checkpoint is refused in one line naming --force; with --force
    it and the files beside it are moved aside and the run is the one a fresh folder gives,
    bit for bit. The same configuration's checkpoint is resumed, --force or not (as the
    league's and the studies' --force keep their own stored games)."""
    out = tmp_path / "run"
    assert _run(TRAIN + ["--seed", "1", "--out", str(out)], capsys)[0] == 0
    before = (out / training.CHECKPOINT).read_bytes()
    status, _, err = _run(TRAIN + ["--seed", "2", "--out", str(out)], capsys)
    assert status == 2 and len(err) == 1, err
    assert "of another training configuration (seed 1 there, 2 here)" in err[0]
    assert "--force" in err[0] and (out / training.CHECKPOINT).read_bytes() == before
    status, last, err = _run(TRAIN + ["--seed", "2", "--force", "--out", str(out)], capsys)
    assert status == 0 and last.startswith("train-evader: 2 games played now"), last
    assert len(err) == 1 and "moved it and the files beside it aside" in err[0], err
    aside = sorted(p.name.partition(".replaced-")[0] for p in out.glob("*.replaced-*"))
    assert aside == sorted(training.FILES + ("config.json",))
    assert (next(out.glob(f"{training.CHECKPOINT}.replaced-*")).read_bytes() == before)
    fresh = tmp_path / "fresh"
    assert _run(TRAIN + ["--seed", "2", "--out", str(fresh)], capsys)[0] == 0
    assert (out / training.WEIGHTS).read_bytes() == (fresh / training.WEIGHTS).read_bytes()
    status, last, err = _run(TRAIN + ["--seed", "2", "--force", "--out", str(out)], capsys)
    assert status == 0 and last.startswith("train-evader: 0 games played now"), last
    assert not err and len(list(out.glob("*.replaced-*"))) == len(aside)


def _zero_weights(path):
    """A weights file of all-zero parameters: exactly the rule-based evader."""
    learned.save_weights(path, learned.unflatten(np.zeros(learned.parameter_count())),
                         {"label": "zeros"}, {})
    return path


@pytest.mark.parametrize("args, message", [
    (["--evaders", "rule_based,learned", "--evader-weights", "MISSING"],
     "--evader-weights: learned evader weights {tmp}/none.npz: no such file"),
    (["--evaders", "rule_based,learned", "--evader-weights", "CORRUPT"],
     "--evader-weights: learned evader weights {tmp}/corrupt.npz: not a readable .npz"),
    (["--evaders", "rule_based,feint", "--evader-weights", "ZERO"],
     "--evader-weights gives the learned evader's weights, but --evaders (rule_based, feint) "
     "does not name learned"),
])
def test_bad_evader_weights_give_one_line_naming_the_flag_before_any_game(args, message,
                                                                          tmp_path, capsys):
    (tmp_path / "corrupt.npz").write_bytes(b"not an npz")
    files = {"MISSING": tmp_path / "none.npz", "CORRUPT": tmp_path / "corrupt.npz",
             "ZERO": _zero_weights(tmp_path / "zero.npz")}
    argv = LEAGUE + [str(files.get(a, a)) for a in args] + ["--out", str(tmp_path / "x")]
    status, _, err = _run(argv, capsys)
    assert status == 2 and len(err) == 1, err
    assert message.format(tmp=tmp_path) in err[0], err
    assert not (tmp_path / "x").exists()           # refused before anything was played


def test_a_league_plays_the_weights_it_is_given_and_records_them(tmp_path, capsys):
    """All-zero weights are the rule-based evader: the learned evader's games under them are
    the rule-based evader's on the same seeds. summary.json and league.md name the file and
    its SHA-256, and the same folder refuses the league with other weights (the shipped ones)
    as another study, in one line."""
    weights = _zero_weights(tmp_path / "zero.npz")
    out = tmp_path / "league"
    argv = LEAGUE + ["--evaders", "rule_based,learned", "--out", str(out)]
    status, last, err = _run(argv + ["--evader-weights", str(weights)], capsys)
    assert status == 0 and last.startswith("league: 4 games played now in "), (last, err)
    assert ", 4 of 4 stored; " in last
    summary = json.loads((out / "summary.json").read_text())
    sha256 = hashlib.sha256(weights.read_bytes()).hexdigest()
    assert summary["league"]["evader_weights"] == str(weights)
    assert summary["league"]["evader_weights_sha256"] == sha256
    assert f"- the learned evader's weights: {weights} (SHA-256 {sha256})" in (
        out / "league.md").read_text()
    cells = {c["evader"]: c for c in summary["starts"]["table1_starts"]["cells"]}
    assert cells["learned"]["outcomes"] == cells["rule_based"]["outcomes"]
    with sqlite3.connect(out / "table1_starts" / "study.sqlite") as connection:
        rows = connection.execute("SELECT evader, seed, outcome, duration_s FROM games "
                                  "ORDER BY evader, game").fetchall()
    connection.close()
    by_evader = {e: [r[1:] for r in rows if r[0] == e] for e in ("learned", "rule_based")}
    assert by_evader["learned"] == by_evader["rule_based"] and len(rows) == 4
    status, _, err = _run(argv, capsys)
    assert status == 2 and len(err) == 1 and "holds the results of another study" in err[0]


def test_the_shared_settings_have_one_home():
    """Table 1's, the league's, the training's and the command line's defaults are the
    protocol's: the paired pursuers, the horizon, the evader and the legal form."""
    parsers = next(a for a in cli._build()._actions
                   if isinstance(a, argparse._SubParsersAction))
    table1_args = parsers.choices["table1"].parse_args([])
    league_args = parsers.choices["league"].parse_args([])
    train_args = parsers.choices["train-evader"].parse_args([])
    assert table1_args.pursuers == table1.Table1Config().pursuers == protocol.PAIRED
    assert table1_args.horizon == league_args.horizon == protocol.HORIZON
    assert table1_args.evader == table1.Table1Config().evader == protocol.EVADER
    assert league_args.legal is train_args.legal is protocol.LEGAL
    assert league.LeagueConfig().pursuers == protocol.PAIRED
    assert training.TrainingConfig().horizon == league.LeagueConfig().horizon == protocol.HORIZON
    cell = training.TrainingConfig().cell(np.zeros(learned.parameter_count()))
    assert cell.noise == protocol.NOISE and cell.pursuer_kwargs == protocol.LEGAL_KWARGS
    assert all(s.noise_stages == protocol.NOISE for s in league.LeagueConfig().studies().values())
    assert table1.Table1Config().noise_stages() == protocol.NOISE
    assert not hasattr(table1, "make_pursuer")         # one way to build a pursuer by name
