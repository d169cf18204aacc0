"""Plots with matplotlib (headless, Agg): game paths on the field in the manner of the paper's
Fig. 3 (P "+", E "o"), and cumulative wins over a Table 1 chain.

A game's picture marks where it started (each robot's footprint, dotted) and where it was last
recorded (the footprints filled, at their real size from the model, and the ball, at its), so
that an end by contact shows the two bodies touching; a trajectory holds one row a control
cycle, at P's decision, so its last row is the last cycle's start. Figures of several panels
use constrained layout (titles clear of the labels above them) and one legend for the whole
figure. Pursuers get distinct colours and markers, and the lines are drawn wide to narrow, so
that equal lines stay visible one inside the other."""

import functools

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import patches  # noqa: E402

from pursuit_mj.game import capture_zone, scenario  # noqa: E402
from pursuit_mj.world import footprint, scene  # noqa: E402

# One style per pursuer in a figure: P's and E's markers, colours and sizes (the second's
# smaller, inside the first's where two games coincide: hollow cyan circles round filled green
# triangles), the ball's line, and the end footprints' edges and fills.
_GAME_STYLES = (
    {"p": ("+", "tab:purple", 8), "e": ("o", "tab:cyan", 6), "ball": ("-", "0.2"),
     "edge": "-", "end_fill": 0.35},
    {"p": ("x", "tab:orange", 4.5), "e": ("^", "tab:green", 3.5), "ball": ("--", "0.45"),
     "edge": "--", "end_fill": 0.0},
)
BALL_COLOUR = "gold"
# Cumulative wins: wide pale lines under narrow dark ones, with staggered markers.
_LINE_STYLES = (
    {"color": "tab:blue", "lw": 4.0, "alpha": 0.55, "marker": "o", "ms": 7, "mfc": "none"},
    {"color": "tab:orange", "lw": 1.6, "marker": "x", "ms": 6},
    {"color": "black", "lw": 0.9, "ls": "--", "marker": "+", "ms": 6},
    {"color": "tab:green", "lw": 0.9, "ls": ":", "marker": "^", "ms": 4},
)


def draw_field(ax, labels=True):
    """The field's lines, E's goal and (if `labels`) the axes' names in metres."""
    length, width = scenario.FIELD_LENGTH_M, scenario.FIELD_WIDTH_M
    ax.plot([0, length, length, 0, 0], [0, 0, width, width, 0], color="0.3", lw=1)
    ax.plot([length / 2] * 2, [0, width], color="0.6", lw=0.8)
    low, high = scenario.GOAL_MOUTH_Y_M
    ax.plot([length, length + 0.6, length + 0.6, length], [low, low, high, high], color="k", lw=2)
    ax.set_xlim(-0.3, length + 0.9)
    ax.set_ylim(-0.3, width + 0.3)
    ax.set_aspect("equal")
    if labels:
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")


@functools.lru_cache(maxsize=None)
def ball_radius_m():
    """The ball's radius (m), read from the compiled scene."""
    return float(scene.scene_model().geom("ball").size[0])


def footprint_corners(name, x, y, heading):
    """(4, 2) corners (m) of robot `name`'s footprint ('pursuer' or 'evader', its real size from
    the model) centred at (x, y) m, heading `heading` rad, going round from the front left."""
    size = footprint.footprint(name)
    along = size.half_length_m * np.array([1.0, -1.0, -1.0, 1.0])
    across = size.half_width_m * np.array([1.0, 1.0, -1.0, -1.0])
    c, s = np.cos(heading), np.sin(heading)
    return np.column_stack([x + along * c - across * s, y + along * s + across * c])


def _draw_robot(ax, name, pose, colour, edge, fill_alpha, label, zorder):
    """Robot `name`'s footprint at `pose` (x m, y m, heading rad) with a line from its centre to
    its front face: edged `edge` ('-', '--'; ':' for the start) and filled with `fill_alpha`."""
    x, y, heading = (float(v) for v in pose)
    width = 0.8 if edge == ":" else 1.3
    ax.add_patch(patches.Polygon(
        footprint_corners(name, x, y, heading), closed=True, label=label, zorder=zorder,
        facecolor=matplotlib.colors.to_rgba(colour, fill_alpha), edgecolor=colour, lw=width,
        ls=edge))
    front = footprint.footprint(name).half_length_m
    ax.plot([x, x + front * np.cos(heading)], [y, y + front * np.sin(heading)], color=colour,
            lw=width, ls=edge, zorder=zorder)


def _end_zone(trajectory, zone):
    """The capture zone at the last row, as the judge places it: ahead of a dribbling E's front
    face, or from a shot ball's centre along its velocity; its (4, 2) corners (m)."""
    has_ball = trajectory.get("evader_has_ball")
    dribbling = has_ball is None or bool(np.ravel(has_ball)[-1])
    return zone.corners(*zone.placement(dribbling, np.asarray(trajectory["evader_pose"])[-1],
                                        np.asarray(trajectory["ball"])[-1]))


def draw_game(ax, trajectory, every=3, label_suffix="", style=0, zone=None, start=True):
    """P's path as '+', E's as 'o' (in `style` 0; 'x' and '^' in style 1), the ball's path,
    E's capture zone at the last row (`zone`, a `CaptureZone`; None for the scenario's), both
    robots' footprints and the ball at the last row, and (if `start`) the footprints at the
    start, dotted."""
    p = np.asarray(trajectory["pursuer_pose"])
    e = np.asarray(trajectory["evader_pose"])
    ball = np.asarray(trajectory["ball"])
    look = _GAME_STYLES[style % len(_GAME_STYLES)]
    (p_marker, p_colour, p_size), (e_marker, e_colour, e_size) = look["p"], look["e"]
    ax.plot(p[::every, 0], p[::every, 1], p_marker, color=p_colour, ms=p_size,
            label="P" + label_suffix)
    ax.plot(e[::every, 0], e[::every, 1], e_marker, color=e_colour, ms=e_size,
            mfc="none" if style % 2 == 0 else e_colour, label="E" + label_suffix)
    ax.plot(ball[:, 0], ball[:, 1], look["ball"][0], color=look["ball"][1], lw=0.6,
            label="ball" + label_suffix)
    zone = capture_zone.default() if zone is None else zone
    corners = _end_zone(trajectory, zone)
    corners = np.vstack([corners, corners[:1]])
    ax.plot(corners[:, 0], corners[:, 1], look["ball"][0], color="tab:red", lw=0.8,
            label="capture zone (end)" + label_suffix)
    if start:
        for name, poses, colour in (("pursuer", p, p_colour), ("evader", e, e_colour)):
            _draw_robot(ax, name, poses[0], colour, ":", 0.0, "_start", 3)
    for name, poses, colour, letter in (("pursuer", p, p_colour, "P"),
                                        ("evader", e, e_colour, "E")):
        # The second style's ends are outlines, so that the first's fill shows where both end.
        _draw_robot(ax, name, poses[-1], colour, look["edge"], look["end_fill"],
                    f"{letter} at the end{label_suffix}", 4 + style)
    ax.add_patch(patches.Circle(ball[-1, :2], ball_radius_m(), facecolor=BALL_COLOUR,
                                edgecolor="k", lw=0.6, zorder=6 + style,
                                label=f"ball at the end{label_suffix}"))


# A team game's pursuers: P0 and P1 in the first style's shape, told apart by colour.
_TEAM_PURSUERS = (("+", "tab:purple", 8), ("x", "tab:orange", 6.5))


def draw_team_game(ax, trajectory, every=3, zone=None):
    """A team game (`pursuer_poses` (T, n, 3)): each pursuer's path and footprints (P0 '+',
    P1 'x', ...), E's path as 'o', the ball's, E's capture zone at the last row and every
    robot's footprints at the start (dotted) and at the last row, with the ball there."""
    poses = np.asarray(trajectory["pursuer_poses"])
    e = np.asarray(trajectory["evader_pose"])
    ball = np.asarray(trajectory["ball"])
    e_marker, e_colour, e_size = _GAME_STYLES[0]["e"]
    for k in range(poses.shape[1]):
        marker, colour, size = _TEAM_PURSUERS[k % len(_TEAM_PURSUERS)]
        ax.plot(poses[::every, k, 0], poses[::every, k, 1], marker, color=colour, ms=size,
                label=f"P{k}")
        _draw_robot(ax, "pursuer", poses[0, k], colour, ":", 0.0, "_start", 3)
        _draw_robot(ax, "pursuer", poses[-1, k], colour, "-", 0.35, f"P{k} at the end", 4)
    ax.plot(e[::every, 0], e[::every, 1], e_marker, color=e_colour, ms=e_size, mfc="none",
            label="E")
    ax.plot(ball[:, 0], ball[:, 1], "-", color="0.2", lw=0.6, label="ball")
    corners = _end_zone(trajectory, capture_zone.default() if zone is None else zone)
    corners = np.vstack([corners, corners[:1]])
    ax.plot(corners[:, 0], corners[:, 1], "-", color="tab:red", lw=0.8,
            label="capture zone (end)")
    _draw_robot(ax, "evader", e[0], e_colour, ":", 0.0, "_start", 3)
    _draw_robot(ax, "evader", e[-1], e_colour, "-", 0.35, "E at the end", 4)
    ax.add_patch(patches.Circle(ball[-1, :2], ball_radius_m(), facecolor=BALL_COLOUR,
                                edgecolor="k", lw=0.6, zorder=6, label="ball at the end"))


def _start_handle():
    """A legend entry for the start's dotted footprints."""
    return patches.Patch(facecolor="none", edgecolor="0.3", ls=":", lw=0.8, label="start")


def plot_game(trajectory, path, title=""):
    """One game on the field, in the manner of the paper's Fig. 3, to `path` (PNG): the paths,
    the start, and the end (the footprints and the ball at the last row; a caption below says
    when that was and whether the bodies touched). A team game's trajectory (with
    `pursuer_poses`) draws every pursuer (`draw_team_game`)."""
    fig, ax = plt.subplots(figsize=(9, 4), layout="constrained")
    draw_field(ax)
    if "pursuer_poses" in trajectory:
        draw_team_game(ax, trajectory)
    else:
        draw_game(ax, trajectory)
    ax.set_title(title, fontsize=9)
    handles, _ = ax.get_legend_handles_labels()
    ax.legend(handles=handles + [_start_handle()], loc="center left", bbox_to_anchor=(1.01, 0.5),
              fontsize=7)
    ax.text(0.0, -0.16, end_text(trajectory), transform=ax.transAxes, fontsize=7.5,
            va="top")
    fig.savefig(path, format="png", dpi=120)
    plt.close(fig)


def end_text(trajectory):
    """What the end marks show: 'the end drawn at t = 1.2 s (the last control cycle's start);
    P's and E's bodies touching at the end' (the touch where the trajectory records it)."""
    times = np.ravel(trajectory.get("time", ()))
    text = ("the end drawn at the last recorded control cycle" if not len(times) else
            f"the end drawn at t = {float(times[-1]):.1f} s, the last control cycle's start")
    contact = trajectory.get("contact")
    if contact is not None and len(np.ravel(contact)):
        touching = bool(np.ravel(contact)[-1])
        # A team game names no pursuer here: any one of them may be the one touching E.
        touch, apart = (("a pursuer's and E's bodies", "the pursuers' and E's bodies")
                        if "pursuer_poses" in trajectory else ("P's and E's bodies",) * 2)
        text += (f"; {touch} touch at the game's end" if touching else
                 f"; {apart} apart at the game's end")
    return text


def _panels(n, width_in, height_in, **kwargs):
    """A figure with one panel per start angle, at most five a row, the spare ones hidden;
    constrained layout keeps each title clear of the axis labels above it."""
    cols = min(n, 5)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(width_in * cols, height_in * rows + 0.5),
                             squeeze=False, layout="constrained", **kwargs)
    for ax in axes.flat[n:]:
        ax.axis("off")
    return fig, axes


def _figure_legend(fig, ax, columns):
    """One legend for the figure, above the panels, from `ax`'s labelled lines."""
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside upper center", ncols=min(columns, len(labels)),
               fontsize=8, frameon=False)


def cumulative_wins(config, rows, file):
    """One panel per start angle: P's cumulative wins over the chain, one line per pursuer."""
    fig, axes = _panels(len(config.angles), 3, 2.4, sharey=True)
    every = max(1, config.games // 10)
    for ax, angle in zip(axes.flat, config.angles):
        for i, name in enumerate(config.pursuers):
            won = [r["pursuer_won"] for r in rows if r["angle_rad"] == angle
                   and r["pursuer"] == name]
            style = _LINE_STYLES[i % len(_LINE_STYLES)]
            # Markers on every `every`-th game, staggered so equal lines show both kinds.
            start = (i * every) // max(1, len(config.pursuers)) % every
            ax.plot(np.arange(1, len(won) + 1), np.cumsum(won), label=name, zorder=2 + i,
                    markevery=(start, every), **style)
        ax.plot([0, config.games], [0, config.games], ":", color="0.6", lw=0.8, zorder=1,
                label="every game won")
        ax.set_title(f"start angle {angle:g} rad", fontsize=9)
    fig.supxlabel("game", fontsize=9)
    fig.supylabel("P's wins so far", fontsize=9)
    _figure_legend(fig, axes[0, 0], len(config.pursuers) + 1)
    fig.savefig(file, format="png", dpi=100)
    plt.close(fig)


def table1_paths(config, trajectories, file):
    """The first game at each start angle, one panel per angle, the first two pursuers' paths
    in two styles (E: hollow cyan circles, filled green triangles), each game's end marked."""
    fig, axes = _panels(len(config.angles), 4, 2.3)
    for ax, angle in zip(axes.flat, config.angles):
        draw_field(ax, labels=False)
        for style, name in enumerate(config.pursuers[:2]):
            prefix = f"{angle:g}/{name}/1/"
            trajectory = {key[len(prefix):]: value for key, value in trajectories.items()
                          if key.startswith(prefix)}
            if trajectory:
                # Both pursuers start the same: the start is drawn once.
                draw_game(ax, trajectory, label_suffix=f" ({name})", style=style,
                          start=style == 0)
        ax.set_title(f"start angle {angle:g} rad, game 1", fontsize=9)
    # The field's fixed aspect shrinks each box after the layout: a wider gap between rows
    # keeps the titles clear of the tick labels above them.
    fig.get_layout_engine().set(hspace=0.15)
    fig.supxlabel("x (m)", fontsize=9)
    fig.supylabel("y (m)", fontsize=9)
    drawn = [name for name in config.pursuers[:2] if f"P ({name})" in
             axes.flat[0].get_legend_handles_labels()[1]]
    _style_rows_legend(fig, axes.flat[0], drawn)
    fig.savefig(file, format="png", dpi=90)
    plt.close(fig)


# A legend column's width (in), to know whether a row per style fits across the figure.
_LEGEND_COLUMN_IN = 2.6


def _style_rows_legend(fig, ax, names):
    """One legend above the panels for the pursuers `names` (in their styles' order): each
    pursuer's P, E and ball (each path's marker with its end mark) and its capture zone, a row
    for each pursuer where the figure is wide enough (else a column each), then the start."""
    from matplotlib.legend_handler import HandlerTuple

    by_label = dict(zip(*reversed(ax.get_legend_handles_labels())))
    groups = []
    for name in names:
        suffix = f" ({name})"
        groups.append([((by_label[f"{what}{suffix}"], by_label[f"{what} at the end{suffix}"]),
                        f"{what}{suffix}") for what in ("P", "E", "ball")]
                      + [(by_label[f"capture zone (end){suffix}"],
                          f"capture zone (end){suffix}")])
    if not groups:
        return                  # no game 1 was kept (--plot-games without 1): nothing drawn
    start = _start_handle()
    per_group = len(groups[0])
    if fig.get_figwidth() >= per_group * _LEGEND_COLUMN_IN:
        # matplotlib fills a legend's columns first, the first columns one longer where the
        # entries do not divide evenly: column c is the c-th entry of each row.
        rows = groups + [[(start, "start")]]
        ordered = [row[c] for c in range(per_group) for row in rows if c < len(row)]
        columns = per_group
    else:
        ordered = [entry for group in groups for entry in group]
        ordered[per_group:per_group] = [(start, "start")]
        columns = len(groups)
        # A figure of one or two panels is widened to its legend's columns, not cut.
        fig.set_figwidth(max(fig.get_figwidth(), columns * _LEGEND_COLUMN_IN))
    handles, labels = zip(*ordered)
    fig.legend(handles, labels, loc="outside upper center", ncols=columns, fontsize=8,
               frameon=False, handler_map={tuple: HandlerTuple(ndivide=None)})
