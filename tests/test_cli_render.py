"""`pursuit-mj render`'s flags: the evader, its learned weights, the contact rule, the camera,
the video's folder, and what it says of the game it played (a random start as drawn)."""

import argparse

import numpy as np
import pytest
from cli_calls import one_error_line, status

from pursuit_mj import cli

SHORT = ["render", "--task", "shot", "--angle", "0", "--pursuer", "pure_pursuit",
         "--width", "160", "--height", "120", "--fps", "10", "--no-progress"]


def _weights(path, speed_output):
    """A learned evader's weights file at `path`: zero weights (the rule-based evader) but for
    the speed output's bias `speed_output` (-10: E stands, +0: the rule-based evader's speed)."""
    from pursuit_mj.evaders import learned

    arrays = learned.unflatten(np.zeros(learned.parameter_count()))
    arrays["b2"] = np.array([0.0, speed_output])
    learned.save_weights(path, arrays, {"what": "a test's"}, {})
    return path


def _printed_game(capsys):
    """The outcome and duration render printed: 'E's foul: P wins after 1.3 s'."""
    out = capsys.readouterr().out
    return out.split(": ", 1)[1].split(";")[0]


def test_the_evader_weights_file_is_the_evader_that_plays(tmp_path, capsys):
    from pursuit_mj import evaders, pursuers, suite
    from pursuit_mj.experiments import render
    from pursuit_mj.game import play

    standing = _weights(tmp_path / "standing.npz", -10.0)
    argv = ["render", "--task", "dribble", "--pursuer", "pure_pursuit", "--width", "160",
            "--height", "120", "--fps", "5", "--no-progress", "--evader", "learned"]
    assert cli.main(argv + ["--evader-weights", str(standing),
                            "--out", str(tmp_path / "a.mp4")]) == 0
    shown = _printed_game(capsys)
    games = {}
    for name, evader in (("file", evaders.make("learned", weights=standing)),
                         ("shipped", evaders.make("learned"))):
        env = suite.load("intercept", "dribble", task_kwargs={
            "random": 0, "start_angle": 1.0, "evader": evader})
        result = play.run_game(env, pursuers.make("pure_pursuit"))
        games[name] = f"{render.outcome_text(result.outcome)} after {result.duration:.1f} s"
    assert shown == games["file"] != games["shipped"]


@pytest.mark.parametrize("extra, says", [
    (["--evader-weights", "w.npz"],
     "--evader-weights FILE is the learned evader's: give it with --evader learned, not "
     "--evader rule_based"),
    (["--evader", "body_aware", "--evader-weights", "w.npz"], "not --evader body_aware"),
    (["--evader", "learned", "--evader-weights", "missing.npz"],
     "--evader-weights: learned evader weights {tmp}/missing.npz: no such file"),
    (["--evader", "learned", "--evader-weights", "junk.npz"],
     "--evader-weights: learned evader weights {tmp}/junk.npz: not a readable .npz file"),
    (["--evader", "learned", "--evader-weights", "short.npz"],
     "--evader-weights: learned evader weights {tmp}/short.npz: lacks w1"),
])
def test_bad_evader_weights_are_one_line_naming_the_flag_before_the_game(
        tmp_path, no_game, capsys, monkeypatch, extra, says):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "w.npz").write_bytes(b"")
    (tmp_path / "junk.npz").write_text("not a zip")
    np.savez(tmp_path / "short.npz", b1=np.zeros(3))
    extra = [str(tmp_path / e) if e.endswith(".npz") else e for e in extra]
    assert status(SHORT + extra + ["--out", str(tmp_path / "x.mp4")]) == 2
    line = one_error_line(capsys)
    assert line.startswith("pursuit-mj render: error: ")
    assert says.format(tmp=tmp_path) in line


def test_evader_and_contact_take_the_choices_of_table1_and_league():
    from pursuit_mj import evaders
    from pursuit_mj.game import referee

    parsers = next(a for a in cli._build()._actions
                   if isinstance(a, argparse._SubParsersAction)).choices
    for flag, choices in (("--evader", evaders.PLAYABLE_BY_NAME),
                          ("--contact", referee.CONTACT_RULES)):
        actions = {name: next(a for a in parsers[name]._actions if flag in a.option_strings)
                   for name in ("render", "table1")}
        assert tuple(actions["render"].choices) == tuple(choices) == tuple(
            actions["table1"].choices), flag
    league = next(a for a in parsers["league"]._actions if "--contact" in a.option_strings)
    assert tuple(league.choices) == referee.CONTACT_RULES


def test_the_contact_rule_is_the_games(tmp_path, capsys):
    from pursuit_mj import pursuers, suite
    from pursuit_mj.experiments import render
    from pursuit_mj.game import play

    argv = ["render", "--task", "dribble", "--angle", "0.8", "--pursuer", "pure_pursuit",
            "--width", "160", "--height", "120", "--fps", "5", "--no-progress"]
    printed = {}
    for rule in ("foul", "play_on"):
        assert cli.main(argv + ["--contact", rule, "--out", str(tmp_path / f"{rule}.mp4")]) == 0
        out = capsys.readouterr().out
        assert out.startswith(f"dribble game at start angle 0.80 rad (contact {rule}): ")
        printed[rule] = out.split(": ", 1)[1].split(";")[0]
        env = suite.load("intercept", "dribble", task_kwargs={
            "random": 0, "start_angle": 0.8, "contact": rule})
        result = play.run_game(env, pursuers.make("pure_pursuit"))
        assert printed[rule] == f"{render.outcome_text(result.outcome)} after " \
                                f"{result.duration:.1f} s"
    assert printed["foul"] != printed["play_on"]       # P's foul, then a goal played on


def test_help_lists_the_cameras_and_both_render_and_bench_describe_themselves(capsys):
    from pursuit_mj.experiments import render

    for name in ("render", "bench"):
        with pytest.raises(SystemExit):
            cli.main([name, "--help"])
        out = capsys.readouterr().out
        usage, description = out.split("\n\n")[:2]
        assert len(description.split()) > 15 and "options:" not in description, name
    with pytest.raises(SystemExit):
        cli.main(["render", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--camera {" + ",".join(render.cameras()) + "}" in text
    assert render.cameras()[:1] == ("play",) and "(default: play)" in text


def test_an_unknown_camera_is_one_line_naming_the_flag_and_the_cameras(tmp_path, capsys):
    assert status(SHORT + ["--camera", "drone", "--out", str(tmp_path / "x.mp4")]) == 2
    line = one_error_line(capsys)
    assert "argument --camera: invalid choice: 'drone'" in line
    assert all(name in line for name in ("play", "overview", "broadcast"))


@pytest.mark.parametrize("out, says", [
    ("no_such_dir/sub/x.mp4", "the folder '{tmp}/no_such_dir/sub' does not exist"),
    ("file.txt/x.mp4", "the folder '{tmp}/file.txt' is not a folder"),
])
def test_a_video_in_a_missing_folder_is_refused_before_the_game(tmp_path, no_game, capsys, out,
                                                                 says):
    (tmp_path / "file.txt").write_text("")
    assert status(SHORT + ["--out", str(tmp_path / out)]) == 2
    line = one_error_line(capsys)
    assert line.startswith(f"pursuit-mj render: error: --out '{tmp_path / out}': ")
    assert says.format(tmp=tmp_path) in line
    assert not (tmp_path / "no_such_dir").exists()


def test_a_random_game_says_the_start_it_drew(tmp_path, capsys):
    from pursuit_mj import suite

    assert cli.main(["render", "--task", "random", "--seed", "3", "--pursuer", "pure_pursuit",
                     "--width", "160", "--height", "120", "--fps", "5", "--no-progress",
                     "--out", str(tmp_path / "r.mp4")]) == 0
    out = capsys.readouterr().out
    env = suite.load("intercept", "random", task_kwargs={"random": 3})
    env.reset()
    (ex, ey, eh), (px, py, ph) = (env.physics.pose(n) for n in ("evader", "pursuer"))
    assert out.startswith(f"random game (drawn from --seed 3: E at ({ex:.2f}, {ey:.2f}) m "
                          f"heading {eh:.2f} rad, P at ({px:.2f}, {py:.2f}) m heading "
                          f"{ph:.2f} rad): ")
    assert "angle 1.0" not in out


def test_an_angle_for_the_random_task_is_refused(tmp_path, no_game, capsys):
    assert status(["render", "--task", "random", "--angle", "0.5",
                    "--out", str(tmp_path / "x.mp4")]) == 2
    assert "--angle is E's start angle of --task dribble and shot; --task random draws" in (
        one_error_line(capsys))
