"""Table 1's figures: equal lines both stay visible, one legend names every line, titles clear of
the labels above them."""

import types

import numpy as np
import pytest
from PIL import Image

from pursuit_mj.experiments import plots

ANGLES = (0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.25)
PURSUERS = ("self_adaptive", "equal_preference")


@pytest.fixture
def figures(monkeypatch):
    """The figures the plot functions close, kept open for the test to inspect."""
    kept, close = [], plots.plt.close
    monkeypatch.setattr(plots.plt, "close", kept.append)
    yield kept
    for fig in kept:
        close(fig)


def _config(games=20):
    return types.SimpleNamespace(angles=ANGLES, games=games, pursuers=PURSUERS)


def _equal_rows(games=20):
    """Both pursuers win the same games at every angle: the lines coincide everywhere."""
    rng = np.random.default_rng(3)
    rows = []
    for angle in ANGLES:
        won = rng.random(games) < 0.5
        rows += [{"angle_rad": angle, "pursuer": name, "game": g + 1, "pursuer_won": int(w)}
                 for name in PURSUERS for g, w in enumerate(won)]
    return rows


def _near(pixels, rgb, tolerance=8):
    return int((np.abs(pixels[..., :3].astype(int) - rgb).max(axis=-1) <= tolerance).sum())


def _panels(fig, path):
    """Each start angle's panel of the saved figure as an H x W x 3 array."""
    pixels = np.asarray(Image.open(path).convert("RGB"))
    scale = pixels.shape[0] / (fig.get_figheight() * fig.dpi)
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes[:len(ANGLES)]:
        box = ax.get_window_extent(renderer)
        top, bottom = pixels.shape[0] - int(box.y1 * scale), pixels.shape[0] - int(box.y0 * scale)
        yield ax, pixels[top:bottom, int(box.x0 * scale):int(box.x1 * scale)]


def _rgb(colour, alpha=1.0):
    """`colour` as drawn with `alpha` over a white panel, 0-255."""
    return 255 - alpha * (255 - 255 * np.array(plots.matplotlib.colors.to_rgb(colour)))


def test_equal_cumulative_wins_show_both_lines_in_every_panel(tmp_path, figures):
    path = tmp_path / "cumulative_wins.png"
    plots.cumulative_wins(_config(), _equal_rows(), path)
    (fig,) = figures
    below, on_top = plots._LINE_STYLES[:2]
    for ax, panel in _panels(fig, path):
        assert _near(panel, _rgb(below["color"], below["alpha"])) > 50, ax.get_title()
        assert _near(panel, _rgb(on_top["color"])) > 50, ax.get_title()


def test_cumulative_wins_has_one_legend_naming_every_pursuer(tmp_path, figures):
    plots.cumulative_wins(_config(), _equal_rows(), tmp_path / "c.png")
    (fig,) = figures
    (legend,) = fig.legends
    assert {t.get_text() for t in legend.get_texts()} >= set(PURSUERS)
    assert all(ax.get_legend() is None for ax in fig.axes)


def _trajectories():
    """The same game for both pursuers at every angle (as game 1 often is in Table 1)."""
    t = np.linspace(0, 1, 30)
    arrays = {"pursuer_pose": np.column_stack([7.5 - 2 * t, 2.5 + t, np.full_like(t, 3.1)]),
              "evader_pose": np.column_stack([5 + 2 * t, 2.5 + t, np.full_like(t, 0.5)]),
              "ball": np.column_stack([5.3 + 2 * t, 2.5 + t, t, t])}
    return {f"{angle:g}/{name}/1/{key}": value for angle in ANGLES for name in PURSUERS
            for key, value in arrays.items()}


def test_path_titles_clear_the_tick_labels_above_them(tmp_path, figures):
    plots.table1_paths(_config(), _trajectories(), tmp_path / "paths.png")
    (fig,) = figures
    renderer = fig.canvas.get_renderer()
    panels = fig.axes[:len(ANGLES)]
    for above, below in zip(panels, panels[5:]):
        title = below.title.get_window_extent(renderer)
        ticks = above.xaxis.get_tightbbox(renderer)
        assert title.y1 < ticks.y0, below.get_title()
    (legend,) = fig.legends
    names = " ".join(t.get_text() for t in legend.get_texts())
    assert all(f"P ({name})" in names and f"E ({name})" in names for name in PURSUERS)


def test_coinciding_paths_show_both_pursuers_markers(tmp_path, figures):
    path = tmp_path / "paths.png"
    plots.table1_paths(_config(), _trajectories(), path)
    (fig,) = figures
    first, second = plots._GAME_STYLES[:2]
    for ax, panel in _panels(fig, path):
        for style in (first, second):
            assert _near(panel, _rgb(style["p"][1]), 30) > 20, (ax.get_title(), style["p"])
            assert _near(panel, _rgb(style["e"][1]), 30) > 20, (ax.get_title(), style["e"])


def _game(contact_at_end=True):
    """A short game's trajectory as run_game records it: E dribbling into P's path."""
    t = np.linspace(0, 1.2, 13)
    return {"time": t,
            "pursuer_pose": np.column_stack([7.5 - 0.8 * t, 2.5 + 0.2 * t, np.full_like(t, 2.0)]),
            "evader_pose": np.column_stack([5 + t, 2.5 + 0.5 * t, np.full_like(t, 0.3)]),
            "ball": np.column_stack([5.3 + t, 2.6 + 0.5 * t, np.ones_like(t), 0.5 * t]),
            "evader_has_ball": np.ones_like(t, dtype=bool),
            "contact": np.r_[np.zeros(12, dtype=bool), contact_at_end]}


def _polygons(ax):
    return [p for p in ax.patches if isinstance(p, plots.patches.Polygon)]


def test_a_games_picture_marks_the_start_and_the_end_at_the_bodies_real_size(tmp_path,
                                                                                figures):
    from pursuit_mj import suite

    physics = suite.load("intercept", "dribble").physics
    trajectory = _game()
    plots.plot_game(trajectory, tmp_path / "game.png", title="a game")
    (fig,) = figures
    ax = fig.axes[0]
    ends = {p.get_label(): p for p in _polygons(ax) if p.get_label().endswith("at the end")}
    assert set(ends) == {"P at the end", "E at the end"}
    starts = [p for p in _polygons(ax) if p.get_linestyle() == ":"]
    assert len(starts) == 2
    for letter, name in (("P", "pursuer"), ("E", "evader")):
        geometry = physics.geometry(name)        # the robot's shell, from the compiled model
        x, y, heading = trajectory[f"{name}_pose"][-1]
        corners = ends[f"{letter} at the end"].get_xy()[:4]
        np.testing.assert_allclose(corners.mean(axis=0), (x, y), atol=1e-9)
        sides = np.linalg.norm(np.diff(np.vstack([corners, corners[:1]]), axis=0), axis=1)
        np.testing.assert_allclose(sorted(sides), sorted([2 * geometry.front_face_m] * 2
                                                         + [2 * geometry.half_width_m] * 2))
        front = corners[[0, 3]].mean(axis=0) - (x, y)      # the front face's middle
        np.testing.assert_allclose(np.arctan2(front[1], front[0]), heading, atol=1e-9)
        x0, y0, _ = trajectory[f"{name}_pose"][0]
        assert any(np.allclose(s.get_xy()[:4].mean(axis=0), (x0, y0)) for s in starts), name
    (ball,) = [p for p in ax.patches if isinstance(p, plots.patches.Circle)]
    np.testing.assert_allclose(ball.center, trajectory["ball"][-1, :2])
    assert ball.get_radius() == pytest.approx(physics.ball_radius_m)
    words = " ".join(t.get_text() for t in ax.texts)
    assert "t = 1.2 s" in words and "bodies touch at the game's end" in words
    assert "apart at the game's end" in plots.end_text(_game(contact_at_end=False))


def _hue_deg(colour):
    import colorsys

    return 360 * colorsys.rgb_to_hsv(*plots.matplotlib.colors.to_rgb(colour))[0]


def test_paths_tell_the_two_pursuers_evaders_apart_and_name_them(tmp_path, figures):
    first, second = (style["e"] for style in plots._GAME_STYLES[:2])
    assert first[0] != second[0]                              # marker shapes
    hue = abs(_hue_deg(first[1]) - _hue_deg(second[1]))
    assert min(hue, 360 - hue) >= 45, (first[1], second[1])   # cyan and blue were 20 apart
    plots.table1_paths(_config(), _trajectories(), tmp_path / "paths.png")
    (fig,) = figures
    lines = {line.get_label(): line for line in fig.axes[0].get_lines()}
    e1, e2 = (lines[f"E ({name})"] for name in PURSUERS)
    assert e1.get_marker() != e2.get_marker()
    assert (e1.get_markerfacecolor() == "none") != (e2.get_markerfacecolor() == "none")
    (legend,) = fig.legends
    names = [t.get_text() for t in legend.get_texts()]
    assert {f"E ({name})" for name in PURSUERS} <= set(names) and "start" in names


def test_a_table1_games_title_says_its_outcome_in_plain_words(tmp_path, figures):
    import csv

    from pursuit_mj import cli
    from pursuit_mj.experiments import render

    assert cli.main(["table1", "--legal", "--games", "2", "--angles", "0.2", "--pursuers",
                     "self_adaptive", "--plot-games", "2", "--workers", "1", "--no-progress",
                     "--out", str(tmp_path)]) == 0
    with open(tmp_path / "games.csv") as file:
        (outcome,) = [r["outcome"] for r in csv.DictReader(file) if r["game"] == "2"]
    titles = [ax.get_title() for fig in figures for ax in fig.axes if "game 2" in ax.get_title()]
    assert titles == [f"self_adaptive, start angle 0.2 rad, game 2: "
                      f"{render.outcome_words(outcome)} after {titles[0].rsplit(' ', 2)[1]} s"]
    assert "_" not in titles[0].split(": ", 1)[1]      # evader_foul is written E's foul
