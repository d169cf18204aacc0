"""The command line as a newcomer meets it: every option's default and choices in --help, one
vocabulary of flags across the sub-commands, and a pursuer built by name (the oracle too)."""

import argparse

import pytest

from pursuit_mj import cli
from pursuit_mj.experiments.study import command

SUB_COMMANDS = ("table1", "noise-study", "bench", "render")


def _sub_parsers():
    parser = cli._build()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return action.choices


@pytest.mark.parametrize("name", SUB_COMMANDS)
def test_help_shows_every_default_and_every_choice(name, capsys):
    with pytest.raises(SystemExit) as exit_:
        cli.main([name, "--help"])
    assert exit_.value.code == 0
    out = capsys.readouterr().out
    text = " ".join(out.split())
    entries, current = {}, None          # option -> its help entry, as --help prints it
    for line in out[out.index("options:"):].splitlines()[1:]:
        if line.startswith("  -"):
            current = line.split()[0].rstrip(",")
            entries[current] = line
        elif current:
            entries[current] += " " + line.strip()
    for action in _sub_parsers()[name]._actions:
        if action.help == argparse.SUPPRESS or action.nargs == 0 or action.default is None:
            continue
        option = action.option_strings[0]
        assert "default" in entries[option], (name, option, entries[option])
        for choice in action.choices or ():
            assert str(choice) in text, (name, option, choice)


def test_one_flag_vocabulary_across_sub_commands():
    parsers = _sub_parsers()
    for name in ("table1", "noise-study", "bench"):
        options = {o for a in parsers[name]._actions for o in a.option_strings}
        assert "--no-progress" in options and "--quiet" not in {
            o for a in parsers[name]._actions if a.help != argparse.SUPPRESS
            for o in a.option_strings}, name
    table1, study = (parsers[n].parse_args(
        ["--out", "x"] + (["s.toml"] if n == "noise-study" else [])) for n in
        ("table1", "noise-study"))
    assert table1.workers is None and study.workers is None      # the same default: per core
    assert table1.progress is True and study.progress is True
    assert parsers["table1"].parse_args(["--no-progress"]).progress is False
    assert parsers["table1"].parse_args(["--quiet"]).progress is False   # the old name works
    assert command.default_workers() >= 1


def test_the_oracle_is_built_with_the_environment_it_plays_in():
    from pursuit_mj import suite
    from pursuit_mj.experiments.study import games
    from pursuit_mj.game import play

    env = suite.load("intercept", "dribble", task_kwargs={"start_angle": 1.0, "random": 0})
    pursuer = games.make_pursuer("oracle", env=env, horizon=1)
    assert pursuer.env is env
    assert play.run_game(env, pursuer).outcome
    with pytest.raises(ValueError, match="give make_pursuer its env"):
        games.make_pursuer("oracle")
    assert games.make_pursuer("pure_pursuit", horizon=3) is not None     # no horizon for it


def test_an_unknown_render_pursuer_is_refused_before_anything_runs(capsys):
    with pytest.raises(SystemExit) as exit_:
        cli.main(["render", "--pursuer", "hunter"])
    assert exit_.value.code == 2
    assert "invalid choice: 'hunter'" in capsys.readouterr().err


@pytest.mark.parametrize("argv, message", [
    (["table1", "--seed", "-5"], "argument --seed: --seed must be a whole number from 0 to"),
    (["render", "--seed", "-1"], "argument --seed: --seed must be a whole number from 0 to "
                                 "4294967295, got -1"),
    (["table1", "--noise", "-0.1,0.02"], "argument --noise: noise must be SIGMA_XY,SIGMA_THETA"),
    (["league", "--evaders", "stochastic_preference"],
     "--evaders: 'stochastic_preference' needs arguments of its own and cannot play a league; "
     "allowed: rule_based"),
])
def test_bad_seeds_noise_and_unplayable_evaders_give_one_line_naming_the_flag(argv, message,
                                                                             capsys, tmp_path):
    try:
        status = cli.main(argv + ["--out", str(tmp_path / "out")])
    except SystemExit as exit_:
        status = exit_.code
    assert status == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 or err[0].startswith("usage:"), err
    assert message in err[-1], err


@pytest.mark.parametrize("name", ("table1", "noise-study", "league", "train-evader"))
def test_every_run_command_shares_the_run_vocabulary(name):
    """The commands that play many games each take --workers, --backend, --address, --out,
    --force and --no-progress (the README's shared vocabulary), --force off by default."""
    parser = _sub_parsers()[name]
    options = {o for a in parser._actions for o in a.option_strings}
    assert {"--workers", "--backend", "--address", "--out", "--force",
            "--no-progress"} <= options, name
    args = parser.parse_args(["--out", "x"] + (["s.toml"] if name == "noise-study" else []))
    assert args.force is False and parser.parse_args(
        ["--force"] + (["--out", "x", "s.toml"] if name == "noise-study" else [])).force is True
