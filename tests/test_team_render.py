"""`pursuit-mj render --team`: a team game of two pursuers against E to video, its caption
naming each pursuer in its own colour and who decided the game, the play camera keeping all
three robots in frame, and the flags that do not go with a team refused before the game."""

import imageio.v3 as iio
import numpy as np
import pytest
from cli_calls import one_error_line, status
from play_frames import play_keeping_every_robot_in_frame

from pursuit_mj import cli

TEAM = ["render", "--team", "self_adaptive", "--width", "160", "--height", "120", "--fps",
        "10", "--no-progress"]


def _team_game(task="dribble", team="self_adaptive", **kwargs):
    """A team game of `task` (E's start angle 1.0 rad unless given), set up and not played:
    (env, the team's policy)."""
    from pursuit_mj import pursuers, suite

    kwargs = {"random": 0, "pursuers": 2, **kwargs}
    if task != "random":
        kwargs.setdefault("start_angle", 1.0)
    return suite.load("intercept", task, task_kwargs=kwargs), pursuers.make_team(team)


def _played(env, team):
    """Plays the team game unrecorded: (outcome, its deciding pursuer, time s, qpos)."""
    from pursuit_mj.experiments import render

    team.reset()
    timestep = env.reset()
    team.use_referee(env.task.referee)
    while not timestep.last():
        timestep = env.step(team(timestep))
    outcome = env.task.outcome or "timeout"
    return (outcome, render.deciding_pursuer(env.task.referee, outcome), env.physics.time(),
            env.physics.data.qpos.copy())


def test_a_short_team_game_renders_and_says_who_decided_it(tmp_path, capsys):
    path = tmp_path / "team.mp4"
    assert cli.main(TEAM + ["--out", str(path)]) == 0
    frames = iio.imread(path, index=None)
    assert frames.shape[1:3] == (120, 160)
    out = capsys.readouterr().out
    outcome, by, time_s, _ = _played(*_team_game())
    assert outcome == "capture" and by == "pursuer_1"       # P1 takes the ball in this game
    assert out.startswith(f"dribble game of the self_adaptive team at start angle 1.00 rad: "
                          f"capture by P1: pursuers win after {time_s:.1f} s; ")
    assert len(frames) == int(out.split(" frames ->")[0].rsplit(" ", 1)[1]) >= 15
    assert not all(np.array_equal(frames[0], f) for f in frames[1:])
    assert not list(tmp_path.glob(".*"))


def test_a_recorded_team_game_is_the_game_unrecorded():
    from pursuit_mj.experiments import render

    plain = _played(*_team_game("shot", start_angle=0.5))
    env, team = _team_game("shot", start_angle=0.5)
    recorder = render.FrameRecorder(env.physics, "play", 64, 48, 10)
    outcome = render.record_game(env, team, recorder)
    assert (outcome, render.deciding_pursuer(env.task.referee, outcome),
            env.physics.time()) == plain[:3]
    np.testing.assert_array_equal(env.physics.data.qpos, plain[3])
    assert set(recorder.start_poses) == {"pursuer_0", "pursuer_1", "evader"}


def _colour_pixels(pixels, rgb):
    return int(np.all(pixels == np.asarray(rgb, dtype=np.uint8), axis=-1).sum())


def test_the_caption_names_each_pursuer_in_its_colour_the_team_and_the_decider():
    from pursuit_mj.experiments import render

    env, team = _team_game()
    caption = render.Caption.of_team("self_adaptive", "rule_based", "dribble")
    recorder = render.FrameRecorder(env.physics, "overview", 320, 240, 10, caption=caption)
    outcome = render.record_game(env, team, recorder)
    rgba = env.physics.named.model.mat_rgba
    names = ("pursuer_0", "pursuer_1", "evader")
    colours = {name: np.round(255 * rgba[f"{name}_marker"][:3]) for name in names}
    assert len({tuple(c) for c in colours.values()}) == 3      # three colours, told apart
    painter = recorder.paint_caption
    first, second = painter.line_segments(1.9, outcome, "pursuer_1")
    assert [(text, rgb) for text, rgb, _ in first if text.startswith("\u25cf")] == [
        ("\u25cf P0", painter.colours["pursuer_0"]), ("\u25cf P1", painter.colours["pursuer_1"]),
        ("\u25cf E rule_based, dribble start", painter.colours["evader"])]
    assert "self_adaptive team" in "".join(text for text, _, _ in first)
    assert second[-1][:2] == ("capture by P1: pursuers win", painter.colours["pursuer_1"])
    band = render.caption_height(240)
    line = band // 2
    last_game_frame, shown = recorder.frames[-recorder.fps - 1], recorder.frames[-1]
    for name in names:                            # each robot's label, in its marker's colour
        assert _colour_pixels(shown[:line], colours[name]) > 20, name
    assert _colour_pixels(last_game_frame[line:band], colours["pursuer_1"]) == 0
    assert _colour_pixels(shown[line:band], colours["pursuer_1"]) > 40  # P1 captured


@pytest.mark.parametrize("outcome, by, says", [
    ("capture", "pursuer_0", "capture by P0: pursuers win"),
    ("pursuer_foul", "pursuer_1", "P1's foul: E wins"),
    ("evader_foul", "pursuer_1", "E's foul on P1: pursuers win"),
    ("ball_out", None, "ball out: pursuers win"),
    ("goal", None, "goal: E wins"),
    ("timeout", None, "timeout: no winner"),
])
def test_a_team_outcome_says_which_pursuer_decided_it(outcome, by, says):
    from pursuit_mj.experiments import render

    assert render.outcome_text(outcome, by, team=True) == says
    assert render.outcome_text(outcome) == render.outcome_text(outcome, None, team=False)
    assert "pursuers" not in render.outcome_text(outcome)         # the 1-v-1's: P wins


def test_the_deciding_pursuer_is_the_referees_capturer_or_the_fouls():
    from pursuit_mj.experiments import render
    from pursuit_mj.game import referee

    judge = referee.Referee()
    assert render.deciding_pursuer(judge, "timeout") is None
    judge.captured_by = "pursuer_1"
    assert render.deciding_pursuer(judge, "capture") == "pursuer_1"
    judge.call = referee.Call("pursuer_foul", 2.0, "holding", None, "pursuer_0")
    assert render.deciding_pursuer(judge, "pursuer_foul") == "pursuer_0"
    assert render.deciding_pursuer(judge, "goal") is None
    assert render.deciding_pursuer(None, "capture") is None
    assert [render.robot_label(n) for n in ("pursuer", "pursuer_0", "pursuer_1", "evader")] == [
        "P", "P0", "P1", "E"]
    with pytest.raises(ValueError, match="robot_label: name must be 'pursuer', 'pursuer_<k>'"):
        render.robot_label("ball")


@pytest.mark.parametrize("task, kwargs", [("dribble", {}), ("shot", {"start_angle": 0.5}),
                                          ("random", {"random": 3})])
def test_the_play_camera_keeps_all_three_robots_and_the_ball_below_the_caption(task, kwargs):
    """Every cycle of a team game, each robot's footprint corners at the floor and at its top,
    and the ball, project inside the frame below the caption."""
    from dm_control.mujoco import engine

    from pursuit_mj.experiments import render

    width, height = 320, 240
    env, team = _team_game(task, **kwargs)
    team.reset()
    timestep = env.reset()
    team.use_referee(env.task.referee)
    physics = env.physics
    robots = physics.robot_names
    assert robots == ("pursuer_0", "pursuer_1", "evader")
    assert render.play_points(physics).shape == (4, 2)
    framing = render.PlayFraming(width, height, physics.model.vis.global_.fovy)
    camera = engine.MovableCamera(physics, height, width)
    assert play_keeping_every_robot_in_frame(env, timestep, team, camera, framing, width,
                                             height) >= 5


def test_a_random_team_game_says_every_start_it_drew(tmp_path, capsys):
    assert cli.main(TEAM + ["--task", "random", "--seed", "3",
                            "--out", str(tmp_path / "r.mp4")]) == 0
    out = capsys.readouterr().out
    env, _ = _team_game("random", random=3)
    env.reset()
    (ex, ey, eh), (ax, ay, ah), (bx, by, bh) = (
        env.physics.pose(n) for n in ("evader", "pursuer_0", "pursuer_1"))
    assert out.startswith(
        f"random game of the self_adaptive team (drawn from --seed 3: E at ({ex:.2f}, {ey:.2f}) "
        f"m heading {eh:.2f} rad, P0 at ({ax:.2f}, {ay:.2f}) m heading {ah:.2f} rad, P1 at "
        f"({bx:.2f}, {by:.2f}) m heading {bh:.2f} rad): ")


@pytest.mark.parametrize("extra, says", [
    (["--pursuer", "minimax"], "--pursuer is the 1-v-1 game's; --team self_adaptive names the "
                               "team's two pursuers (P0, P1) and their settings itself: give "
                               "--team or --pursuer, not both"),
    (["--pursuer", "self_adaptive"], "give --team or --pursuer, not both"),
    (["--horizon", "1"], "--horizon is the 1-v-1 game's; --team self_adaptive names"),
])
def test_flags_of_the_one_pursuer_game_are_refused_with_a_team_before_the_game(
        tmp_path, no_game, capsys, extra, says):
    assert status(TEAM + extra + ["--out", str(tmp_path / "x.mp4")]) == 2
    line = one_error_line(capsys)
    assert line.startswith("pursuit-mj render: error: ") and says in line


def test_an_unknown_team_is_one_line_naming_the_flag_and_the_teams(tmp_path, capsys):
    from pursuit_mj import pursuers

    assert status(["render", "--team", "trio", "--out", str(tmp_path / "x.mp4")]) == 2
    line = one_error_line(capsys)
    assert "argument --team: invalid choice: 'trio'" in line
    assert all(name in line for name in pursuers.TEAM_NAMES)


def test_without_pursuer_or_team_render_plays_the_one_pursuer_self_adaptive_game(
        tmp_path, monkeypatch, capsys):
    from pursuit_mj.experiments import render

    seen = {}

    def record(env, pursuer, recorder, progress=False):
        seen["robots"] = env.physics.robot_names
        seen["caption"] = recorder.paint_caption.caption
        raise KeyboardInterrupt                  # the game itself is not needed

    monkeypatch.setattr(render, "record_game", record)
    assert cli.main(["render", "--out", str(tmp_path / "x.mp4")]) == 130
    assert seen["robots"] == ("pursuer", "evader")
    assert seen["caption"].pursuer == "self_adaptive, k = 1"
