"""Table 1's protocol for the team intercept (`pursuit-mj table1 --team`): two pursuers against
one evader from Table 1's start angles.

For each start angle, a chain of `games` learning games in a row for each team
(`pursuers.make_team`: the self-adaptive team, its equal-preference contrast, the decentralized
team and the classic one), and, on the same seeds, the solo legal self-adaptive pursuer of
`pursuit-mj table1 --legal` (played in the same run, so that "what the team adds" compares
games of the same code). A game's seed is Table 1's (`table1.game_seed`: the seed, the angle's
place, the game's), the same for every team and the solo pursuer: every comparison is paired.

It is a study played by the study runner (OUT/study.sqlite; a stopped run resumes), as Table 1
is; `TeamGames` builds the team task and the teams. The report, OUT/table1.md, gives per angle
the wins with their Wilson intervals, the outcome mix with the fouls and captures by pursuer,
the learning effect (self-adaptive team minus equal-preference team) and what the team adds
(self-adaptive team minus the solo pursuer), each with its paired 95 % interval, and the
comparisons with the decentralized and the classic team; games.csv; a won and a lost game of
the self-adaptive team drawn with all three robots (team_won.png, team_lost.png).
"""

import csv
import dataclasses
import io
import json
import math
import pathlib

import numpy as np

from pursuit_mj import atomic
from pursuit_mj.experiments import protocol, table1
from pursuit_mj.experiments.study import games as games_mod
from pursuit_mj.experiments.study import outcomes, schema
from pursuit_mj.experiments.study.grid import Study
from pursuit_mj.game import scenario

TEAMS = ("self_adaptive", "equal_preference", "decentralized", "classic")
# A team's cells are named so; the solo legal pursuer keeps its own name.
PREFIX = "team_"
SOLO = "self_adaptive"
TEAM_SIZE = 2
FILES = ("config.json", "table1.md", "games.csv", "team_won.png", "team_lost.png",
         "provenance.json", "study.sqlite")
CSV_COLUMNS = ("angle_rad", "team", "game", "outcome", "pursuer_won", "concerns",
               "duration_s", "seed", "cycles", "contact_cycles")
# The solo pursuer's row label, beside the teams' names.
SOLO_LABEL = "solo self_adaptive"


def cell_name(team):
    """The study's pursuer name of `team` (one of TEAMS), or SOLO's own for None."""
    return SOLO if team is None else PREFIX + team


@dataclasses.dataclass(frozen=True)
class TeamTable1Config:
    """What a team Table 1 run is; `out/config.json` records it. evader: E's name
    (`evaders.NAMES`); task_kwargs: the task's further arguments (the foul rules are the
    default's unless given). Raises ValueError naming a bad argument."""

    angles: tuple = scenario.TABLE1_START_ANGLES_RAD
    games: int = scenario.TABLE1_GAMES
    sigma_xy_m: float = scenario.OBSERVATION_SIGMA_XY_M
    sigma_theta_rad: float = scenario.OBSERVATION_SIGMA_THETA_RAD
    seed: int = 0
    task_kwargs: tuple = ()
    evader: str = protocol.EVADER

    def __post_init__(self):
        # The solo checks (angles, games, noise, evader, task keywords) are Table 1's own.
        solo = table1.Table1Config(angles=self.angles, games=self.games, pursuers=(SOLO,),
                                   sigma_xy_m=self.sigma_xy_m,
                                   sigma_theta_rad=self.sigma_theta_rad, seed=self.seed,
                                   task_kwargs=self.task_kwargs, evader=self.evader,
                                   pursuer_kwargs=dict(protocol.LEGAL_KWARGS))
        object.__setattr__(self, "angles", solo.angles)
        object.__setattr__(self, "task_kwargs", solo.task_kwargs)
        if "pursuers" in dict(self.task_kwargs):
            raise ValueError("task_kwargs must not set pursuers: the team game has "
                             f"{TEAM_SIZE}, the solo game 1")

    @property
    def names(self):
        """The study's pursuer names: the teams', then the solo pursuer's."""
        return tuple(cell_name(t) for t in TEAMS) + (SOLO,)

    def warnings(self):
        return table1.angle_warnings(self.angles)

    def to_dict(self):
        out = {"team": True, "teams": list(TEAMS), "solo": SOLO, "angles": list(self.angles),
               "games": self.games, "sigma_xy_m": self.sigma_xy_m,
               "sigma_theta_rad": self.sigma_theta_rad, "seed": self.seed,
               "evader": self.evader}
        if self.task_kwargs:
            out["task_kwargs"] = dict(self.task_kwargs)
        return out

    def study(self):
        """The team Table 1 as a study: the start angles x (the teams and the solo pursuer),
        one chain a cell, Table 1's seeds; every game keeps its trajectory (a team game is a
        few seconds, so that the report can draw any)."""
        return Study(
            path="table1-team", name="table1-team",
            description="Table 1's protocol for the team intercept.",
            seed=self.seed, task=scenario.TABLE1_TASK, start_angles=self.angles,
            games_per_chain=self.games, chains_per_cell=1, time_limit_s=scenario.TIME_LIMIT_S,
            noise_stages=protocol.pose_noise(self.sigma_xy_m, self.sigma_theta_rad), vary=(),
            levels=(0.0,), filter_assumes="actual", filters=(schema.DEFAULT_FILTER,),
            pursuers=self.names, horizons=(protocol.HORIZON,), identification=True,
            filter_measures=False, seeding="angle_index", task_kwargs=self.task_kwargs,
            pursuer_kwargs=((SOLO, protocol.LEGAL_KWARGS),), evaders=(self.evader,),
            keep_games=tuple(range(self.games)), keep_preferences=False)


class TeamGames(games_mod.Games):
    """The study runner's games with teams: a cell named PREFIX + team plays the team task
    (TEAM_SIZE pursuers) with `pursuers.make_team(team)`; the others play as `Games` does."""

    def environment(self, cell):
        if cell.pursuer.startswith(PREFIX):
            cell = dataclasses.replace(cell, task_kwargs=tuple(sorted(
                {**dict(cell.task_kwargs), "pursuers": TEAM_SIZE}.items())))
        return super().environment(cell)

    def pursuer(self, cell, env):
        if not cell.pursuer.startswith(PREFIX):
            return super().pursuer(cell, env)
        from pursuit_mj import pursuers

        kwargs = dict(cell.pursuer_kwargs)
        if cell.filter != schema.DEFAULT_FILTER:
            kwargs.update(evader_filter=games_mod.FilterFactory(cell.filter, cell.assumed_noise),
                          ball_filter=games_mod.BallFilterFactory(cell.assumed_noise))
        return pursuers.make_team(cell.pursuer[len(PREFIX):], legal=True, **kwargs)


def play(config, out, workers=None, force=False, progress=True, backend="local", address=None,
         lockstep_rows=None):
    """Plays what OUT's database lacks of the team Table 1 and writes its report to `out`;
    gives the study runner's StudyRun (summary {"rows": games.csv's rows, "failed"}). Refuses
    an `out` holding another configuration's results unless `force`."""
    from pursuit_mj.experiments.study import command

    out = pathlib.Path(out)
    study = config.study()
    table1.prepare_out(out, config, force)
    return command.run_study(study, out, workers=workers, backend=backend, force=force,
                             address=address, progress=progress, games=TeamGames(),
                             lockstep_rows=lockstep_rows,
                             label="table1-team",
                             report=lambda s, store, o: write_report(config, s, store, o))


def csv_rows(config, study, store):
    """games.csv's rows (dicts of CSV_COLUMNS, games numbered from 1): angle, team (SOLO_LABEL
    for the solo pursuer), game; concerns: the pursuer a foul or capture concerns ('' where
    none; 'pursuer' for the solo one)."""
    cells = {c.cell_id: c for c in study.cells()}
    concerns = {cell_id: store.concerns(cell_id, 0) for cell_id in cells}
    labels = {cell_name(t): t for t in TEAMS} | {SOLO: SOLO_LABEL}
    order = [labels[n] for n in config.names]
    rows = []
    for r in store.rows():
        team = labels[r["pursuer"]]
        ok = r["status"] == "ok"
        who = concerns[r["cell_id"]].get(r["game"], "")
        if team == SOLO_LABEL and ok and r["outcome"] in ("capture", "pursuer_foul",
                                                          "evader_foul"):
            who = "pursuer"
        rows.append({"angle_rad": r["start_angle_rad"], "team": team, "game": r["game"] + 1,
                     "outcome": r["outcome"] if ok else "failed",
                     "pursuer_won": r["pursuer_won"], "concerns": who,
                     "duration_s": r["duration_s"], "seed": r["seed"], "cycles": r["cycles"],
                     "contact_cycles": r["contact_cycles"]})
    rows.sort(key=lambda r: (config.angles.index(r["angle_rad"]), order.index(r["team"]),
                             r["game"]))
    return rows


def write_report(config, study, store, out):
    """Writes table1.md, games.csv, the two game plots and provenance.json to `out` from the
    study's database; gives {"rows", "failed"}."""
    from pursuit_mj.experiments import plots, render
    from pursuit_mj.experiments.study import provenance

    out = pathlib.Path(out)
    rows = csv_rows(config, study, store)
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=CSV_COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    atomic.write_text(out / "games.csv", buffer.getvalue())
    ok = [r for r in rows if r["outcome"] != "failed"]
    digest = store.code_digest()
    libraries = store.libraries()
    pictures = drawn_games(config, ok)
    atomic.write_text(out / "table1.md", markdown(config, ok, pictures) + (
        f"\nGames played by code `{digest}` with {provenance.libraries_text(libraries)}.\n"))
    atomic.write_text(out / "provenance.json", json.dumps(
        {"code_digest": digest, "libraries": libraries, "study_digest": study.digest()},
        indent=2) + "\n")
    index = {c.start_angle_rad: c.cell_id for c in study.cells()
             if c.pursuer == cell_name(TEAMS[0])}
    for kind, row in pictures.items():
        path = out / f"team_{kind}.png"
        data = None if row is None else store.kept(index[row["angle_rad"]], 0, row["game"] - 1,
                                                   "trajectory")
        if data is None:
            if path.exists():
                path.unlink()
            continue
        who = f" by {row['concerns'].replace('_', ' ')}" if row["concerns"] else ""
        title = (f"{TEAMS[0]} team vs {config.evader}, start angle {row['angle_rad']:g} rad, "
                 f"game {row['game']}: {render.outcome_words(row['outcome'])}{who} after "
                 f"{row['duration_s']:.1f} s")
        arrays = games_mod.trajectory_arrays(data)
        atomic.save(path, lambda f, a=arrays, t=title: plots.plot_game(a, f, t))
    atomic.write_text(out / "config.json", json.dumps(config.to_dict(), indent=2) + "\n")
    return {"rows": rows, "failed": [r for r in rows if r["outcome"] == "failed"]}


def drawn_games(config, rows):
    """{"won": row, "lost": row} of the self-adaptive team's games the report draws: its first
    lost game (in Table 1's order of angles) and the first game it won at that angle (at the
    first angle where it lost none, if it lost none); None where there is no such game."""
    mine = [r for r in rows if r["team"] == TEAMS[0]]
    lost = next((r for r in mine if not r["pursuer_won"]), None)
    angle = lost["angle_rad"] if lost else None
    won = next((r for r in mine if r["pursuer_won"] and angle in (None, r["angle_rad"])),
               next((r for r in mine if r["pursuer_won"]), None))
    return {"won": won, "lost": lost}


def _labels():
    return list(TEAMS) + [SOLO_LABEL]


def _cell(rows, angle, team):
    return [r for r in rows if r["team"] == team and (angle is None or r["angle_rad"] == angle)]


def _paired(rows, angle, first, second):
    """(difference, low, high) of `first`'s wins minus `second`'s on the same games, with
    Table 1's paired 95 % interval, or None where either has no games."""
    renamed = [dict(r, pursuer=r["team"]) for r in rows]
    return table1.learning_effect(renamed, angle, first, second)


def _paired_text(effect):
    if effect is None:
        return "-"
    difference, low, high = effect
    return f"{difference:+.0f}" + ("" if math.isnan(low) else f" [{low:+.1f}, {high:+.1f}]")


def markdown(config, rows, pictures=None):
    """The report's text: the tables described in the module's docstring."""
    labels = _labels()
    total = config.games
    lines = [f"Team intercept: two pursuers against the {config.evader} evader, Table 1's "
             f"start angles, {total} learning games in a row per angle and team, on Table 1's "
             f"seeds; the solo legal self_adaptive pursuer played on the same seeds in this run.",
             "", "| start angle (rad) | " + " | ".join(
                 (f"{n} team" if n in TEAMS else n) for n in labels) + " |",
             "|---|" + "---|" * len(labels)]
    for angle in list(config.angles) + [None]:
        cells = []
        for name in labels:
            mine = _cell(rows, angle, name)
            won = sum(int(r["pursuer_won"]) for r in mine)
            counts = outcomes.counts(r["outcome"] for r in mine)
            cells.append(f"{won}/{len(mine)} {table1._wilson_text(won, len(mine))} ({counts})")
        label = "total" if angle is None else f"{angle:g}"
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    lines += ["", "Wins with their Wilson 95 % interval (in %) and the outcomes in brackets "
              f"({outcomes.legend()})."]
    lines += _mix_lines(rows)
    lines += _paired_lines(config, rows)
    if pictures:
        lines += ["", "Drawn: " + "; ".join(
            f"{kind}: {'none' if r is None else _game_words(r)}"
            for kind, r in pictures.items()) + " (team_won.png, team_lost.png)."]
    extra = "".join(f", task {', '.join(f'{k} = {v!r}' for k, v in config.task_kwargs)}"
                    for _ in (0,) if config.task_kwargs)
    lines += ["", f"{total} games per angle, observation noise sigma_xy = {config.sigma_xy_m} m, "
              f"sigma_theta = {config.sigma_theta_rad} rad, seed {config.seed}, evader "
              f"{config.evader}, the default foul rules{extra}."]
    return "\n".join(lines) + "\n"


def _game_words(row):
    who = f" by {row['concerns']}" if row["concerns"] else ""
    return (f"start angle {row['angle_rad']:g} rad, game {row['game']}, {row['outcome']}{who}, "
            f"{row['duration_s']:.1f} s")


def _mix_lines(rows):
    """Each team's outcomes over all angles with P0's and P1's share of the captures, E's fouls
    and the team's own fouls, and the median game."""
    names = [n for n in outcomes.order({r["outcome"] for r in rows} | set(outcomes.NAMES))]
    split = ("capture", "evader_foul", "pursuer_foul")
    lines = ["", "The outcome mix of all games, the captures and the fouls split by the pursuer "
             "they concern (P0 / P1; the team's own fouls are pursuer_foul, lost), the share of "
             "games lost to the team's own fouls, and the median game:", "",
             "| team | wins [95 %] | " + " | ".join(
                 n.replace("_", " ") + (" (P0 / P1)" if n in split else "") for n in names)
             + " | lost to own fouls | median game (s) |", "|" + "---|" * (len(names) + 4)]
    for name in _labels():
        mine = _cell(rows, None, name)
        won = sum(int(r["pursuer_won"]) for r in mine)
        cells = []
        for n in names:
            these = [r for r in mine if r["outcome"] == n]
            if n in split and name in TEAMS:
                by = [sum(r["concerns"] == f"pursuer_{k}" for r in these)
                      for k in range(TEAM_SIZE)]
                cells.append(f"{len(these)} ({' / '.join(map(str, by))})")
            else:
                cells.append(str(len(these)))
        fouls = sum(r["outcome"] == "pursuer_foul" for r in mine)
        share = f"{100 * fouls / len(mine):.1f} %" if mine else "-"
        median = np.median([r["duration_s"] for r in mine]) if mine else math.nan
        lines.append(f"| {name} | {won}/{len(mine)} {table1._wilson_text(won, len(mine))} | "
                     + " | ".join(cells) + f" | {share} | {median:.1f} |")
    return lines


def _paired_lines(config, rows):
    """Per angle, the self-adaptive team's wins minus each other's on the same seeds."""
    others = [("equal_preference", "the learning effect: - equal_preference team"),
              (SOLO_LABEL, "what the team adds: - solo self_adaptive"),
              ("decentralized", "- decentralized team"), ("classic", "- classic team")]
    lines = ["", "The self_adaptive team's wins minus another's on the same seeds, per start "
             "angle, with a 95 % interval from the games' paired differences (t over the "
             "chain's games), as the solo report's learning effect:", "",
             "| start angle (rad) | " + " | ".join(text for _, text in others) + " |",
             "|---|" + "---|" * len(others)]
    for angle in list(config.angles) + [None]:
        label = "all" if angle is None else f"{angle:g}"
        lines.append(f"| {label} | " + " | ".join(
            _paired_text(_paired(rows, angle, TEAMS[0], other)) for other, _ in others) + " |")
    return lines
