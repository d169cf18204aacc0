"""One game rendered headless to a video (MP4 through imageio's bundled ffmpeg, or GIF).

Frames are taken between control cycles at the video's frame rate (a physics-step observer), from
the `play` camera (computed here: it looks straight down and follows every robot and the ball,
framing them with a margin, so that the robots are large enough to read) or any camera of the
scene (`overview`: the whole field from above; `broadcast`: from the side). Each frame carries a
caption band along its top, in matplotlib's bundled DejaVu Sans: the players in their marker
colours (read from the scene's materials) with the CLI's names, E's start heading as read from
the game after its reset (the `random` task draws it), the game time and, at the end, the
outcome in plain words (`outcome_words`, which the path plots use too). A team game's caption
names each pursuer (P0, P1, ...) in its own shade of P's colour and the team, and its outcome
says which pursuer captured or was in the foul's contact. The ball is ringed wherever it
projects, so that it stays visible under a robot. Files are written under a temporary name and
renamed when complete.
"""

import dataclasses
import functools
import math
import os
import pathlib

import numpy as np

from pursuit_mj import atomic
from pursuit_mj.world import scene

FORMATS = ("mp4", "gif")
# A GIF's frame delay is a whole number of hundredths of a second, and players show delays under
# 2/100 s as 10/100 s: 50 frames a second is the most a GIF plays as written.
GIF_MAX_FPS = 50
BALL_RING_RGB = (255, 214, 0)
_PLAYERS = (("pursuer", "P"), ("evader", "E"))
_EGL_HELP = ("headless rendering failed with MUJOCO_GL={gl!r}: {error}. On Debian or Ubuntu "
             "install libegl1 and libgl1-mesa-dri (Mesa's EGL, which renders on the CPU), or try "
             "MUJOCO_GL=osmesa (needs libosmesa6), or MUJOCO_GL=glfw with a display.")


# The camera computed here, which follows the play (`PlayFraming`); the scene's own come after.
PLAY_CAMERA = "play"
# Plain words for the game's outcomes (referee.OUTCOMES), for captions, titles and messages.
OUTCOME_WORDS = {"capture": "capture", "ball_out": "ball out", "ball_stopped": "ball stopped",
                 "goal": "goal", "timeout": "timeout", "pursuer_foul": "P's foul",
                 "evader_foul": "E's foul"}


class RenderError(RuntimeError):
    """Rendering could not be done; the message says what to install or try."""


def camera_names(physics):
    """The names of the scene's own cameras (those its model defines), in its order."""
    model = physics.model
    return tuple(model.camera(i).name for i in range(model.ncam))


def cameras():
    """Every camera a video can be taken from: the computed `play` camera, then the scene's own
    (read from the compiled scene, no physics or GL needed)."""
    model = scene.scene_model()
    return (PLAY_CAMERA, *(model.camera(i).name for i in range(model.ncam)))


def check_out_folder(out):
    """Refuses a video file `out` whose folder does not exist (ValueError naming --out): the
    video's folder is not created for it, so that a mistyped path is not made silently."""
    folder = pathlib.Path(out).parent
    if not folder.is_dir():
        what = "is not a folder" if folder.exists() else "does not exist"
        raise ValueError(f"--out {str(out)!r}: the folder {str(folder)!r} {what}; create it "
                         f"first or name a video file in an existing folder")


def video_format(out, fmt=None):
    """The video format ('mp4' or 'gif') for the file `out`: `fmt` if given, else its suffix."""
    out = pathlib.Path(out)
    if out.is_dir():
        raise ValueError(f"--out {str(out)!r} is a directory: name a video file in it, e.g. "
                         f"{str(out / 'game.mp4')!r} (allowed suffixes: .mp4, .gif)")
    if fmt is None:
        fmt = out.suffix.lstrip(".").lower()
        if not fmt:
            raise ValueError(f"--out {str(out)!r} has no suffix: name a file ending in .mp4 or "
                             f".gif, or give --format ({', '.join(FORMATS)})")
        if fmt not in FORMATS:
            raise ValueError(f"--out {str(out)!r}: unknown video suffix .{fmt}; allowed: .mp4 "
                             f"(H.264) or .gif, or give --format ({', '.join(FORMATS)})")
    if fmt not in FORMATS:
        raise ValueError(f"--format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    return fmt


def gif_delay_cs(fps):
    """A GIF frame's delay for `fps` frames a second, in whole hundredths of a second."""
    return max(1, round(100 / fps))


def check_video(fmt, width, height, fps):
    """Refuses settings the encoder cannot write (ValueError naming the option and what is
    allowed); returns a list of warnings for settings it writes inexactly."""
    for name, value in (("width", width), ("height", height), ("fps", fps)):
        if not isinstance(value, (int, np.integer)) or value <= 0:
            raise ValueError(f"--{name} must be a positive whole number, got {value!r}")
    if fmt == "mp4" and (width % 2 or height % 2):
        raise ValueError(f"MP4 (H.264, yuv420p) needs an even --width and --height, got "
                         f"{width}x{height}: try {width + width % 2}x{height + height % 2}")
    warnings = []
    if fmt == "gif":
        if fps > GIF_MAX_FPS:
            raise ValueError(f"--fps {fps} is too fast for a GIF: its frame delays are whole "
                             f"hundredths of a second and players slow delays under 2/100 s, so "
                             f"at most {GIF_MAX_FPS}; 10, 20, 25 or 50 play exactly (or write "
                             f"an .mp4)")
        delay = gif_delay_cs(fps)
        if delay * fps != 100:
            warnings.append(f"a GIF's frame delays are whole hundredths of a second: --fps {fps} "
                            f"is written as {delay}/100 s a frame and plays at "
                            f"{100 / delay:.1f} fps; 10, 20, 25 or 50 play exactly")
    return warnings


def robot_names(physics):
    """The robots of `physics`: its pursuers (the 1-v-1's 'pursuer', a team's 'pursuer_0', ...)
    in order, then 'evader'."""
    return tuple(getattr(physics, "robot_names", None) or (name for name, _ in _PLAYERS))


def player_colours(physics):
    """{robot: (r, g, b)} for every robot of `physics` ({'pursuer': ..., 'evader': ...} in the
    1-v-1, {'pursuer_0': ..., 'pursuer_1': ..., 'evader': ...} in a team game): the robots'
    marker colours, 0-255, read from the scene's materials."""
    rgba = physics.named.model.mat_rgba
    return {name: tuple(int(round(255 * c)) for c in rgba[f"{name}_marker"][:3])
            for name in robot_names(physics)}


def robot_label(name):
    """The caption's letter for robot `name`: 'P' (the 1-v-1's pursuer), 'P0', 'P1', ... (a
    team's pursuer_0, pursuer_1, ...) or 'E'."""
    if name in dict(_PLAYERS):
        return dict(_PLAYERS)[name]
    prefix, _, index = name.rpartition("_")
    if prefix != "pursuer" or not index.isdigit():
        raise ValueError(f"robot_label: name must be 'pursuer', 'pursuer_<k>' or 'evader', got "
                         f"{name!r}")
    return f"P{index}"


def deciding_pursuer(referee, outcome):
    """The pursuer (a robot name) that decided `outcome` by the `referee`'s judgement: the one
    that captured, or the one in the called foul's contact with E; None for another outcome or
    no referee."""
    if referee is None:
        return None
    if outcome == "capture":
        return getattr(referee, "captured_by", None)
    call = getattr(referee, "call", None)
    return call.pursuer if call is not None and call.outcome == outcome else None


def winner(outcome):
    """'pursuer' or 'evader': who wins the intercept task's `outcome`; None for a timeout
    (neither wins)."""
    from pursuit_mj.game import referee

    if outcome in referee.PURSUER_WINS:
        return "pursuer"
    return "evader" if outcome in referee.EVADER_WINS else None


def outcome_words(outcome, by=None):
    """The outcome in plain words: 'capture', 'ball out', "E's foul", 'goal', ... (an unknown
    name with its underscores as spaces); with `by` (the team's pursuer that captured or was in
    the foul's contact, e.g. 'pursuer_1') 'capture by P1', "P1's foul" or "E's foul on P1"."""
    if by is not None:
        who = robot_label(by)
        if outcome == "capture":
            return f"capture by {who}"
        if outcome == "pursuer_foul":
            return f"{who}'s foul"
        if outcome == "evader_foul":
            return f"E's foul on {who}"
    return OUTCOME_WORDS.get(outcome, str(outcome).replace("_", " "))


def outcome_text(outcome, by=None, team=False):
    """'capture: P wins', "E's foul: P wins", 'goal: E wins', 'timeout: no winner', ... for an
    outcome of the intercept task; a `team` game's (`by` as `outcome_words`'s) 'capture by P1:
    pursuers win', "P0's foul: E wins", 'goal: E wins', ..."""
    side = winner(outcome)
    wins = {"pursuer": "pursuers win" if team else "P wins", "evader": "E wins"}
    return f"{outcome_words(outcome, by)}: " + (wins[side] if side else "no winner")


@dataclasses.dataclass(frozen=True)
class Caption:
    """What the caption names: the pursuer (e.g. 'self_adaptive, k = 1'), the evader (e.g.
    'rule_based, dribble start'), E's start heading (rad; None: read from the game after its
    reset, see `FrameRecorder.begin`) after `start_label`, and the rules (e.g. 'contact
    play_on'; empty: the task's)."""

    pursuer: str = ""
    evader: str = ""
    angle_rad: float | None = None
    start_label: str = "start angle"
    rules: str = ""

    @classmethod
    def of_team(cls, team, evader, task, weights=None, contact=None):
        """The caption of a team game as the CLI names it: the `team` (one of
        pursuers.TEAM_NAMES, e.g. 'self_adaptive team'), the rest as `of_game`'s."""
        game = cls.of_game("", evader, task, weights=weights, contact=contact)
        return dataclasses.replace(game, pursuer=f"{team} team")

    @classmethod
    def of_game(cls, pursuer, evader, task, legal=False, horizon=1, weights=None,
                contact=None):
        """The caption of a game as the CLI names it: `pursuer` (one of pursuers.NAMES, its
        legal form and horizon k where it is predictive), `evader` (one of evaders.NAMES, with
        its weights file's name where given), the `task` ('dribble', 'shot' or 'random': a
        drawn start says so) and the `contact` rule where one is given (None: the task's)."""
        from pursuit_mj import pursuers

        if pursuer in pursuers.PREDICTIVE:
            pursuer = f"{pursuer}{' (legal)' if legal else ''}, k = {horizon}"
        weights = f" ({pathlib.Path(weights).name})" if weights else ""
        return cls(pursuer=pursuer, evader=f"{evader}{weights}, {task} start",
                   start_label="random start: E heading" if task == "random" else
                   "start angle", rules=f"contact {contact}" if contact else "")


@functools.lru_cache(maxsize=16)
def _font(size_px, bold=False):
    """matplotlib's bundled DejaVu Sans at `size_px` pixels, for Pillow."""
    import matplotlib
    from PIL import ImageFont

    name = "DejaVuSans-Bold.ttf" if bold else "DejaVuSans.ttf"
    return ImageFont.truetype(os.path.join(matplotlib.get_data_path(), "fonts", "ttf", name),
                              size_px)


def caption_height(height):
    """The caption band's height in pixels for a frame `height` pixels high: two lines."""
    return 2 * _line_px(height) + 6


def _line_px(height):
    return max(8, round(height / 22))


class CaptionPainter:
    """Draws the two-line caption band on frames: the players, then angle, time and outcome.
    In a team game the first line names each pursuer in its own colour, then the team (the
    caption's `pursuer`), then E."""

    def __init__(self, physics, caption=None):
        self.caption = caption or Caption()
        self.colours = player_colours(physics)
        self.pursuers = tuple(name for name in self.colours if name != "evader")
        self.team = len(self.pursuers) > 1

    def line_segments(self, time_s, outcome=None, by=None):
        """The caption's two lines, each a list of (text, rgb, bold) segments; `by` names the
        team's pursuer that decided the `outcome` (`deciding_pursuer`)."""
        caption, white = self.caption, (255, 255, 255)
        first = []
        if self.team:
            for name in self.pursuers:
                first += [(f"\u25cf {robot_label(name)}", self.colours[name], True),
                          ("  ", white, False)]
            if caption.pursuer:
                first[-1] = (f" {caption.pursuer}", white, True)
            first.append(("   ", white, False))
        else:
            label = "\u25cf P" + (f" {caption.pursuer}" if caption.pursuer else "")
            first += [(label, self.colours["pursuer"], True), ("   ", white, False)]
        label = "\u25cf E" + (f" {caption.evader}" if caption.evader else "")
        first += [(label, self.colours["evader"], True), ("   ", white, False)]
        second = []
        if caption.angle_rad is not None:
            second.append((f"{caption.start_label} {caption.angle_rad:.2f} rad   ", white,
                           False))
        if caption.rules:
            second.append((f"{caption.rules}   ", white, False))
        second.append((f"t = {time_s:4.1f} s", white, False))
        if outcome is not None:
            side = winner(outcome)
            if side == "pursuer":           # a team's: the pursuer that decided it, else P0's
                side = by if by in self.pursuers else self.pursuers[0]
            second += [("   ", white, False),
                       (outcome_text(outcome, by if self.team else None, self.team),
                        self.colours[side] if side else white, True)]
        return first[:-1], second

    def __call__(self, pixels, time_s, outcome=None, by=None):
        """`pixels` (H x W x 3 uint8) with the caption band drawn along its top."""
        from PIL import Image, ImageDraw

        image = Image.fromarray(pixels)
        draw = ImageDraw.Draw(image)
        line = _line_px(image.height)
        draw.rectangle((0, 0, image.width, caption_height(image.height) - 1), fill=(0, 0, 0))
        for row, segments in enumerate(self.line_segments(time_s, outcome, by)):
            size = self._fitting_size(draw, segments, line, image.width - 8)
            x, y = 4, 3 + row * line + (line - size) // 2
            for text, colour, bold in segments:
                font = _font(size, bold)
                draw.text((x, y), text, fill=colour, font=font)
                x += draw.textlength(text, font=font)
        return np.asarray(image)

    @staticmethod
    def _fitting_size(draw, segments, line_px, width_px):
        """The largest font size up to the line's that fits the segments into `width_px`."""
        size = max(6, line_px - 3)
        while size > 6 and sum(draw.textlength(t, font=_font(size, b))
                               for t, _, b in segments) > width_px:
            size -= 1
        return size


def project(camera, points):
    """The pixel coordinates (column, row; from the image's top left) of world `points` (N x 3,
    m) in `camera`'s image (a dm_control `Camera`), and their depth in front of it (m)."""
    points = np.atleast_2d(np.asarray(points, dtype=float))
    homogeneous = np.column_stack([points, np.ones(len(points))]) @ camera.matrix.T
    # dm_control's camera looks along its -z: the third coordinate is minus the depth
    return homogeneous[:, :2] / homogeneous[:, 2:], -homogeneous[:, 2]


def ball_ring(physics, camera):
    """Where the ball is seen: its centre (column, row) in the image of `camera` (a dm_control
    `Camera`, of the scene's or the play camera) and its radius there (pixels), from the ball's
    geom and the camera's pose and fovy."""
    centre = physics.named.data.geom_xpos["ball"]
    radius_m = physics.named.model.geom_size["ball"][0]
    up = camera.matrices().rotation[1, :3]       # the camera's up, in the world's axes
    pixels, _ = project(camera, np.array([centre, centre + radius_m * up]))
    return pixels[0], float(np.linalg.norm(pixels[1] - pixels[0]))


def draw_ball_ring(pixels, centre_px, radius_px):
    """`pixels` with a ring just outside the ball's outline, drawn over whatever covers it."""
    from PIL import Image, ImageDraw

    image = Image.fromarray(pixels)
    thickness = max(3, round(radius_px / 2))
    r = radius_px + thickness + 2
    (x, y) = centre_px
    ImageDraw.Draw(image).ellipse((x - r, y - r, x + r, y + r), outline=BALL_RING_RGB,
                                  width=thickness)
    return np.asarray(image)


def play_points(physics):
    """The ground positions (x, y m) the play camera frames: every robot's centre (P's and E's;
    a team's pursuers', then E's) and the ball's, one row each."""
    return np.array([*(physics.pose(name)[:2] for name in robot_names(physics)),
                     physics.ball_state()[:2]])


class PlayFraming:
    """Where the `play` camera looks: straight down (image up is the field's +y, as in
    `overview`) on a part of the field that holds every robot (P and E, or a team's pursuers and
    E) and the ball with MARGIN_M round them,
    at least MIN_HEIGHT_M of the field high below the caption band, and the frame's aspect.

    The view eases towards that over LAG_S s of game time, so that the picture does not jump,
    but it always keeps KEEP_M round them all in view (it widens or moves at once where
    easing would lose one)."""

    MARGIN_M = 1.3
    KEEP_M = 0.8            # more than a robot's half diagonal (0.35 m) and its height's reach
    MIN_HEIGHT_M = 4.0      # a robot (0.5 m) is then about an eighth of the picture's height
    LAG_S = 0.6
    AZIMUTH_DEG, ELEVATION_DEG = 90.0, -90.0

    def __init__(self, width, height, fovy_deg):
        self.caption_fraction = caption_height(height) / height
        # The part of the frame below the caption: its width over its height.
        self.aspect = width / (height * (1.0 - self.caption_fraction))
        self.tan_half_fovy = math.tan(math.radians(fovy_deg) / 2)
        self.reset()

    def reset(self):
        """A new game: the next view is the target itself, not eased from the last game's."""
        self.view = None            # (x m, y m, half height m) of the part below the caption
        self._time_s = None

    def _fit(self, points_xy, margin_m, least_half_height_m=0.0):
        """(x, y, half height) of the least view holding `points_xy` with `margin_m` round."""
        low, high = points_xy.min(axis=0) - margin_m, points_xy.max(axis=0) + margin_m
        centre, half = (low + high) / 2, (high - low) / 2
        return np.array([*centre, max(least_half_height_m, half[1], half[0] / self.aspect)])

    def __call__(self, points_xy, time_s):
        """(lookat (x, y, z) m, distance m) of the camera at `time_s` s, the view eased from the
        last call's towards one framing `points_xy` (N x 2, m)."""
        points_xy = np.asarray(points_xy, dtype=float)
        target = self._fit(points_xy, self.MARGIN_M, self.MIN_HEIGHT_M / 2)
        if self.view is None:
            view = target
        else:
            ease = 1.0 - math.exp(-max(0.0, time_s - self._time_s) / self.LAG_S)
            view = self.view + ease * (target - self.view)
        half_height = max(view[2], self._fit(points_xy, self.KEEP_M)[2])
        half = np.array([half_height * self.aspect, half_height])
        # The centre moves no further than it must to keep the points' box (KEEP_M round) in.
        centre = np.clip(view[:2], points_xy.max(axis=0) + self.KEEP_M - half,
                         points_xy.min(axis=0) - self.KEEP_M + half)
        self.view, self._time_s = np.array([*centre, half_height]), time_s
        # The whole frame's half height on the ground; the caption covers its top.
        frame_half_m = half_height / (1.0 - self.caption_fraction)
        lookat = np.array([centre[0], centre[1] + frame_half_m * self.caption_fraction, 0.0])
        return lookat, frame_half_m / self.tan_half_fovy


class FrameRecorder:
    """Collects `width` x `height` frames from `camera` (the computed `play` camera or one of
    the scene's) every 1/`fps` s of simulated time, each with the ball ringed and the `caption`
    (a `Caption`) drawn on it."""

    def __init__(self, physics, camera=PLAY_CAMERA, width=640, height=480, fps=30,
                 caption=None):
        names = (PLAY_CAMERA, *camera_names(physics))
        if camera not in names:
            raise ValueError(f"unknown camera {camera!r}; valid cameras: {', '.join(names)}")
        check_video(None, width, height, fps)
        limit_w, limit_h = physics.model.vis.global_.offwidth, physics.model.vis.global_.offheight
        if width > limit_w or height > limit_h:
            raise ValueError(f"frame {width}x{height} is larger than the scene's offscreen buffer "
                             f"{limit_w}x{limit_h} (models/scene.xml <visual><global>)")
        self.camera, self.width, self.height, self.fps = camera, width, height, fps
        self.paint_caption = CaptionPainter(physics, caption)
        self.framing = (PlayFraming(width, height, physics.model.vis.global_.fovy)
                        if camera == PLAY_CAMERA else None)
        self.frames = []
        self.start_poses = None
        self._view = None
        self._next_time_s = physics.time()

    def begin(self, physics):
        """The game's start, right after its reset: reads every robot's start pose into
        `start_poses` ({'pursuer': (x m, y m, heading rad), 'evader': ...}; a team's
        'pursuer_0', 'pursuer_1', ...), gives the caption E's start heading where it has none,
        and starts the play camera on the players."""
        self.start_poses = {name: physics.pose(name) for name in robot_names(physics)}
        caption = self.paint_caption.caption
        if caption.angle_rad is None:
            self.paint_caption.caption = dataclasses.replace(
                caption, angle_rad=self.start_poses["evader"][2])
        if self.framing is not None:
            self.framing.reset()
        self._next_time_s = physics.time()

    def __call__(self, physics):
        while physics.time() + 1e-9 >= self._next_time_s:
            self.capture(physics)
            self._next_time_s += 1.0 / self.fps

    def capture(self, physics, outcome=None, by=None):
        """Appends the frame of now, its caption showing `outcome` if given (`by`: the team's
        pursuer that decided it)."""
        try:
            if self._view is None:
                from dm_control.mujoco import engine

                self._view = (engine.MovableCamera(physics, self.height, self.width)
                              if self.framing is not None else
                              engine.Camera(physics, self.height, self.width, self.camera))
            if self.framing is not None:
                lookat, distance_m = self.framing(play_points(physics), physics.time())
                self._view.set_pose(lookat, distance_m, PlayFraming.AZIMUTH_DEG,
                                    PlayFraming.ELEVATION_DEG)
            pixels = self._view.render()
        except Exception as error:  # noqa: BLE001 - any GL failure gets the same advice
            raise RenderError(_EGL_HELP.format(gl=os.environ.get("MUJOCO_GL"), error=error)) \
                from error
        pixels = draw_ball_ring(pixels, *ball_ring(physics, self._view))
        self.frames.append(self.paint_caption(pixels, physics.time(), outcome, by))


def record_game(env, pursuer, recorder, progress=False):
    """Plays one game of `env` with `pursuer` (a team's policy in a team game) as `run_game`
    does (the task's referee handed to P after the reset), recording frames (a bar of game
    seconds on stderr if `progress`); returns the outcome (`deciding_pursuer` of the task's
    referee names the team's pursuer that decided it)."""
    from tqdm import tqdm

    if callable(getattr(pursuer, "reset", None)):
        pursuer.reset()
    timestep = env.reset()
    physics = env.physics
    referee = getattr(env.task, "referee", None)
    if referee is not None and callable(getattr(pursuer, "use_referee", None)):
        pursuer.use_referee(referee)
    recorder.begin(physics)
    recorder(physics)  # the first frame, at the start
    physics.substep_observer = recorder
    bar = tqdm(total=env.task.time_limit_s, unit="game s", desc="render", disable=not progress,
               bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} game s [{elapsed}<{remaining}]")
    try:
        while not timestep.last():
            timestep = env.step(pursuer(timestep))
            bar.update(physics.time() - bar.n)
    finally:
        physics.substep_observer = None
        bar.total = max(bar.n, 1e-9)  # an early end fills the bar
        bar.close()
    outcome = env.task.outcome or "timeout"
    by = deciding_pursuer(referee, outcome)
    for _ in range(recorder.fps):  # hold the last frame for a second, with the outcome
        recorder.capture(physics, outcome=outcome, by=by)
    return outcome


def write_video(frames, path, fps, fmt=None):
    """Writes `frames` (a list of HxWx3 uint8 arrays) to `path` as MP4 or GIF, atomically; a GIF's
    frame delay is 1/`fps` s in whole hundredths (see `check_video`)."""
    import imageio.v2 as imageio

    path = pathlib.Path(path)
    fmt = video_format(path, fmt)
    check_video(fmt, frames[0].shape[1], frames[0].shape[0], fps)
    with atomic.replacing(path, suffix=f".{fmt}") as temporary:
        if fmt == "mp4":
            with imageio.get_writer(temporary, format="FFMPEG", fps=fps, codec="libx264",
                                    pixelformat="yuv420p", macro_block_size=1) as writer:
                for frame in frames:
                    writer.append_data(frame)
        else:
            imageio.mimsave(temporary, frames, format="GIF", duration=10 * gif_delay_cs(fps),
                            loop=0)
    return path
