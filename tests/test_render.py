"""`pursuit-mj render`: a short game to MP4 and GIF, read back."""

import imageio.v3 as iio
import numpy as np
import pytest
from play_frames import play_keeping_every_robot_in_frame

from pursuit_mj import cli

SHORT = ["render", "--task", "shot", "--angle", "0", "--pursuer", "pure_pursuit",
         "--width", "160", "--height", "120", "--fps", "10"]


@pytest.mark.parametrize("fmt", ["mp4", "gif"])
def test_a_short_game_renders_and_reads_back(tmp_path, fmt, capsys):
    path = tmp_path / f"game.{fmt}"
    assert cli.main(SHORT + ["--out", str(path)]) == 0
    frames = iio.imread(path, index=None)
    assert frames.shape[1:3] == (120, 160)
    # the start, a frame every 0.1 s of the game, then a second (10 frames) holding the outcome:
    # Pillow's GIF writer merges identical consecutive frames into one of longer duration
    printed = capsys.readouterr().out
    game_frames = int(printed.split(" frames ->")[0].rsplit(" ", 1)[1])
    assert game_frames >= 15
    if fmt == "mp4":
        assert len(frames) == game_frames
    else:
        assert 5 <= len(frames) <= game_frames - 9
    assert not all(np.array_equal(frames[0], f) for f in frames[1:])
    assert not list(tmp_path.glob(".*"))


def test_an_unknown_camera_lists_the_names():
    from pursuit_mj.experiments import render

    physics = _scene()
    with pytest.raises(ValueError, match="unknown camera 'drone'; valid cameras: play, "
                                         "overview, broadcast"):
        render.FrameRecorder(physics, "drone", 160, 120, 10)
    assert render.cameras() == ("play", *render.camera_names(physics))


@pytest.mark.parametrize("out, extra, says", [
    ("", [], "is a directory: name a video file in it"),
    ("game", [], "has no suffix: name a file ending in .mp4 or .gif"),
    ("game.avi", [], "unknown video suffix .avi; allowed: .mp4"),
    ("game.mp4", ["--width", "161"], "needs an even --width and --height, got 161x120"),
    ("game.gif", ["--fps", "1000"], "--fps 1000 is too fast for a GIF"),
    ("game.gif", ["--fps", "51"], "at most 50"),
])
def test_bad_video_settings_are_refused_before_the_game(tmp_path, no_game, capsys, out, extra,
                                                         says):
    assert cli.main(SHORT + extra + ["--out", str(tmp_path / out)]) == 2
    assert says in capsys.readouterr().err


def test_an_inexact_gif_rate_is_warned_before_the_game(tmp_path, no_game, capsys):
    with pytest.raises(AssertionError, match="before the error"):
        cli.main(SHORT + ["--fps", "30", "--out", str(tmp_path / "x.gif")])
    assert "--fps 30 is written as 3/100 s a frame and plays at 33.3 fps" in capsys.readouterr().err


def test_an_angle_beyond_a_full_turn_is_warned_before_the_game(tmp_path, no_game, capsys):
    argv = list(SHORT)
    argv[argv.index("--angle") + 1] = "57"              # degrees, surely
    with pytest.raises(AssertionError, match="before the error"):
        cli.main(argv + ["--out", str(tmp_path / "x.mp4")])
    assert "57 degrees is 0.9948 rad" in capsys.readouterr().err


def test_an_egl_failure_says_what_to_install_or_try(monkeypatch):
    from pursuit_mj import suite
    from pursuit_mj.experiments import render

    from dm_control.mujoco import engine

    env = suite.load("intercept", "dribble", task_kwargs={"random": 0})
    env.reset()
    recorder = render.FrameRecorder(env.physics, "overview", 64, 48, 10)

    def no_gl(*args, **kwargs):
        raise RuntimeError("eglInitialize failed")

    monkeypatch.setattr(engine, "Camera", no_gl)
    with pytest.raises(render.RenderError, match="libegl1.*MUJOCO_GL=osmesa"):
        recorder.capture(env.physics)


def test_a_recorded_game_is_the_game_unrecorded():
    """Frames are taken between physics steps; the game itself must not change (a shot game, so
    that the free ball's resistance schedule is exercised)."""
    from pursuit_mj import pursuers, suite
    from pursuit_mj.experiments import render

    from pursuit_mj.game import play as game_play

    def play(camera):
        env = suite.load("intercept", "shot", task_kwargs={
            "random": 4, "start_angle": 0.3, "pursuer_start": (8.0, 0.5, 1.5)})
        pursuer = pursuers.make("self_adaptive", legal=True)
        if camera:
            recorder = render.FrameRecorder(env.physics, camera, 64, 48, 10)
            outcome = render.record_game(env, pursuer, recorder)
        else:
            outcome = game_play.run_game(env, pursuer).outcome
        return outcome, env.physics.data.time, env.physics.data.qpos.copy()

    plain = play(None)     # as run_game plays it: the task's referee handed to P
    for camera in ("play", "overview"):
        recorded = play(camera)
        assert recorded[:2] == plain[:2], camera
        np.testing.assert_array_equal(recorded[2], plain[2])


def _colour_pixels(pixels, rgb):
    return int(np.all(pixels == np.asarray(rgb, dtype=np.uint8), axis=-1).sum())


def test_the_caption_shows_the_players_in_their_colours_and_the_outcome_at_the_end():
    from pursuit_mj import pursuers, suite
    from pursuit_mj.experiments import render

    env = suite.load("intercept", "shot", task_kwargs={"random": 0, "start_angle": 0.0})
    caption = render.Caption(pursuer="pure_pursuit", evader="shot", angle_rad=0.0)
    recorder = render.FrameRecorder(env.physics, "overview", 320, 240, 10, caption=caption)
    outcome = render.record_game(env, pursuers.make("pure_pursuit"), recorder)
    rgba = env.physics.named.model.mat_rgba
    colours = {name: np.round(255 * rgba[f"{name}_marker"][:3]) for name in ("pursuer", "evader")}
    band = render.caption_height(240)
    line = band // 2
    last_game_frame, shown = recorder.frames[-recorder.fps - 1], recorder.frames[-1]
    for name in ("pursuer", "evader"):  # the players' names, each in its marker's colour
        assert _colour_pixels(shown[:line], colours[name]) > 40
    winner = render.winner(outcome)
    assert _colour_pixels(last_game_frame[line:band], colours[winner]) == 0
    assert _colour_pixels(shown[line:band], colours[winner]) > 40  # the outcome, coloured


def _scene(task="dribble"):
    from pursuit_mj import suite

    env = suite.load("intercept", task, task_kwargs={"random": 0})
    env.reset()
    return env.physics


def _play_camera(physics, height, width, framing=None):
    """A dm_control camera posed as the play camera frames `physics` now (eased from
    `framing`'s last view where given)."""
    from dm_control.mujoco import engine

    from pursuit_mj.experiments import render

    framing = framing or render.PlayFraming(width, height, physics.model.vis.global_.fovy)
    camera = engine.MovableCamera(physics, height, width)
    lookat, distance_m = framing(render.play_points(physics), physics.time())
    camera.set_pose(lookat, distance_m, framing.AZIMUTH_DEG, framing.ELEVATION_DEG)
    return camera


def _robot_pixels(physics, segments, name):
    """The (rows, cols) where robot `name`'s geoms are seen in a segmentation image."""
    model = physics.model
    root = model.name2id(name, "body")
    geoms = [g for g in range(model.ngeom) if model.body_rootid[model.geom_bodyid[g]] == root]
    return np.nonzero(np.isin(segments[..., 0], geoms) & (segments[..., 1] == 5))


def test_the_play_camera_shows_the_robots_twice_as_large_as_the_overview():
    from dm_control.mujoco import engine

    physics = _scene()
    for width, height in ((640, 480), (320, 240)):
        overview = engine.Camera(physics, height, width, "overview").render(segmentation=True)
        play = _play_camera(physics, height, width).render(segmentation=True)
        for name in ("pursuer", "evader"):
            rows, cols = _robot_pixels(physics, play, name)
            small_rows, small_cols = _robot_pixels(physics, overview, name)
            assert np.ptp(cols) >= 2 * np.ptp(small_cols), (name, width)
            assert np.ptp(rows) >= 2 * np.ptp(small_rows), (name, width)
            if width == 640:          # readable: some 50 px across, the overview's 25
                assert np.ptp(cols) >= 50, name


@pytest.mark.parametrize("task, kwargs", [("shot", {"start_angle": 0.5}), ("random", {"random": 3}),
                                          ("dribble", {"random": 1, "start_angle": 1.0})])
def test_the_play_camera_keeps_both_robots_and_the_ball_below_the_caption(task, kwargs):
    """Every cycle of a game (a shot's ball at 5 m/s too), each robot's footprint corners at
    the floor and at its top, and the ball, project inside the frame below the caption."""
    from pursuit_mj import pursuers, suite
    from pursuit_mj.experiments import render

    width, height = 320, 240
    env = suite.load("intercept", task, task_kwargs=kwargs)
    timestep, pursuer = env.reset(), pursuers.make("pure_pursuit")
    physics = env.physics
    framing = render.PlayFraming(width, height, physics.model.vis.global_.fovy)
    camera = _play_camera(physics, height, width, framing)
    assert play_keeping_every_robot_in_frame(env, timestep, pursuer, camera, framing, width,
                                             height) >= 5


def test_the_random_tasks_caption_says_the_start_it_drew():
    from pursuit_mj import pursuers, suite
    from pursuit_mj.experiments import render

    env = suite.load("intercept", "random", task_kwargs={"random": 3})
    caption = render.Caption.of_game("pure_pursuit", "rule_based", "random")
    recorder = render.FrameRecorder(env.physics, "overview", 64, 48, 10, caption=caption)
    render.record_game(env, pursuers.make("pure_pursuit"), recorder)
    fresh = suite.load("intercept", "random", task_kwargs={"random": 3})
    fresh.reset()
    drawn = {name: fresh.physics.pose(name) for name in ("pursuer", "evader")}
    for name in drawn:
        np.testing.assert_allclose(recorder.start_poses[name], drawn[name])
    assert abs(drawn["evader"][2] - 1.0) > 0.1          # not the dribble task's angle
    shown = "".join(text for text, _, _ in recorder.paint_caption.line_segments(0.0)[1])
    assert f"random start: E heading {drawn['evader'][2]:.2f} rad" in shown


def test_the_caption_names_the_players_as_the_cli_does():
    from pursuit_mj import evaders, pursuers
    from pursuit_mj.experiments import render

    caption = render.Caption.of_game("self_adaptive", "rule_based", "dribble", legal=True,
                                     horizon=2, contact="play_on")
    assert caption.pursuer == "self_adaptive (legal), k = 2"
    assert caption.evader == "rule_based, dribble start"
    assert caption.rules == "contact play_on" and caption.start_label == "start angle"
    learned = render.Caption.of_game("pure_pursuit", "learned", "shot",
                                     weights="/tmp/run/learned.npz")
    assert learned.pursuer == "pure_pursuit"
    assert learned.evader == "learned (learned.npz), shot start"
    assert caption.pursuer.split(" ")[0] in pursuers.NAMES
    assert caption.evader.split(",")[0] in evaders.NAMES


def test_every_outcome_has_plain_words_and_a_winner_or_none():
    from pursuit_mj.experiments import render
    from pursuit_mj.game import referee

    assert set(render.OUTCOME_WORDS) == set(referee.OUTCOMES)
    assert all("_" not in words for words in render.OUTCOME_WORDS.values())
    assert render.outcome_text("evader_foul") == "E's foul: P wins"
    assert render.outcome_text("pursuer_foul") == "P's foul: E wins"
    assert render.outcome_text("ball_out") == "ball out: P wins"
    assert render.outcome_text("timeout") == "timeout: no winner"


def test_the_ball_projects_where_it_is_drawn():
    """The projection from the camera's pose and fovy lands on the ball's rendered pixels."""
    from dm_control.mujoco import engine

    from pursuit_mj.experiments import render

    physics = _scene("shot")
    ball = physics.model.name2id("ball", "geom")
    for name in render.cameras():
        camera = (_play_camera(physics, 240, 320) if name == render.PLAY_CAMERA else
                  engine.Camera(physics, 240, 320, name))
        segments = camera.render(segmentation=True)
        rows, cols = np.nonzero((segments[..., 0] == ball) & (segments[..., 1] == 5))
        assert len(rows) > 4, name
        centre_px, radius_px = render.ball_ring(physics, camera)
        assert np.hypot(cols.mean() - centre_px[0], rows.mean() - centre_px[1]) < 1.5, name
        assert abs(np.sqrt(len(rows) / np.pi) - radius_px) < 1.5, name


def test_the_ball_is_ringed_when_a_robot_covers_it():
    from dm_control.mujoco import engine

    from pursuit_mj.experiments import render

    physics = _scene()
    ball_x = physics.named.model.jnt_qposadr["ball_root"]
    physics.data.qpos[ball_x:ball_x + 2] = physics.named.data.xpos["pursuer"][:2]  # inside P
    physics.forward()
    camera = engine.Camera(physics, 480, 640, "overview")
    ball = physics.model.name2id("ball", "geom")
    assert not np.any(camera.render(segmentation=True)[..., 0] == ball)  # covered by P
    recorder = render.FrameRecorder(physics, "overview", 640, 480, 10)
    recorder.capture(physics)
    (col, row), radius_px = render.ball_ring(physics, camera)
    frame = recorder.frames[0]
    for angle in np.linspace(0, 2 * np.pi, 16, endpoint=False):  # every way out crosses the ring
        out_px = np.arange(radius_px, radius_px + 3 * max(3, radius_px))
        seen = frame[np.round(row + out_px * np.sin(angle)).astype(int),
                     np.round(col + out_px * np.cos(angle)).astype(int)]
        assert np.any(np.all(seen == render.BALL_RING_RGB, axis=-1)), angle
    assert np.hypot(*np.subtract(np.nonzero(np.all(frame == render.BALL_RING_RGB, axis=-1)),
                                 [[row], [col]])).max() < 2 * radius_px + 8


def test_every_camera_frames_the_whole_field_and_the_goal_below_the_caption():
    import itertools

    from dm_control.mujoco import engine

    from pursuit_mj.experiments import render
    from pursuit_mj.game import scenario

    physics = _scene()
    length, width = scenario.FIELD_LENGTH_M, scenario.FIELD_WIDTH_M
    points = [(0, 0, 0), (length, 0, 0), (length, width, 0), (0, width, 0)]
    for geom in ("post_right", "post_left", "net_back", "net_right", "net_left", "net_top"):
        centre, size = physics.named.data.geom_xpos[geom], physics.named.model.geom_size[geom]
        half = size if geom.startswith("net") else np.array([size[0], size[0], size[1]])
        points += [centre + np.array(signs) * half
                   for signs in itertools.product((-1, 1), repeat=3)]
    for name in render.camera_names(physics):
        for w, h in ((640, 480), (320, 240)):
            pixels, depth = render.project(engine.Camera(physics, h, w, name), points)
            assert np.all(depth > 0), name
            assert np.all((pixels[:, 0] >= 0) & (pixels[:, 0] <= w - 1)), (name, w)
            assert np.all((pixels[:, 1] >= render.caption_height(h)) & (pixels[:, 1] <= h - 1)), \
                (name, h)
