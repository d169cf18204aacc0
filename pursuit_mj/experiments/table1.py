"""The paper's Table 1 protocol on the physical game, beside the paper's own rows.

For each start angle and pursuer, a chain of `games` games in a row against the rule-based
evader, one pursuer object throughout so that learned preferences carry from game to game. Each
game's seed is a function of (seed, angle index, game index) alone: the same for every pursuer (a
paired comparison) and whatever the number of workers, so the results do not depend on how the
chains are spread over processes.

Table 1 is a study (`Table1Config.study()`: the start angles x the pursuers x one chain, one
noise level, no noise grid) played by the study runner (`pursuit_mj.experiments.study`): its
games are stored chain by chain in OUT/study.sqlite, so a run stopped at any point resumes where
it was; it runs on a process pool or a Ray cluster; and it records the code's digest and the
library versions. This module adds Table 1's report: table1.md, games.csv, the plots, the
learned preferences and provenance.json.
"""

import csv
import dataclasses
import io
import json
import math
import os
import pathlib
import tempfile

import numpy as np

from pursuit_mj import atomic
from pursuit_mj.experiments import protocol
from pursuit_mj.experiments.study import keywords, outcomes, schema, seeds
from pursuit_mj.experiments.study.grid import Study
from pursuit_mj.game import scenario

FILES = ("config.json", "table1.md", "games.csv", "cumulative_wins.png", "paths.png",
         "trajectories.npz", "provenance.json", "study.sqlite")
CSV_COLUMNS = ("angle_rad", "pursuer", "game", "outcome", "pursuer_won", "duration_s", "seed",
               "cycles", "contact_cycles", "identified_cycles", "identified_correct",
               "free_identified_cycles", "free_identified_correct",
               "command_identified_correct", "free_command_identified_correct",
               "body_as_commanded")
# games.csv's names of the study store's identification columns (`study.measures`).
_FROM_STORE = {"identified_cycles": "ident_cycles", "identified_correct": "ident_correct",
               "free_identified_cycles": "ident_free_cycles",
               "free_identified_correct": "ident_free_correct",
               "command_identified_correct": "ident_command_correct",
               "free_command_identified_correct": "ident_free_command_correct"}
# Folders of per-chain files: what a run does not write there is an older run's and removed.
_FOLDERS = ("paths", "preferences")

# The paper's Table 1: the games P won, out of 50, for each start angle.
_ALL = tuple(range(1, 51))
PAPER_WINS = {
    "self_adaptive": {0.0: _ALL, 0.2: _ALL, 0.4: _ALL, 0.6: (1, 2), 0.8: (1, 2, 4),
                      0.9: (1, 2, 3, 4, 5, 6, 8, 9, 10), 1.0: _ALL, 1.05: _ALL,
                      1.15: tuple(range(1, 19)), 1.25: tuple(range(2, 8)) + tuple(range(15, 51))},
    "equal_preference": {0.0: _ALL, 0.2: _ALL, 0.4: _ALL, 0.6: _ALL, 0.8: _ALL, 0.9: _ALL,
                         1.0: (), 1.05: (), 1.15: (), 1.25: ()},
}


def _items(value, what):
    """A dict (or items) of keyword arguments as sorted ((name, value), ...)."""
    try:
        items = dict(value or {})
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a dict of keyword arguments, got {value!r}") from None
    return tuple(sorted(items.items()))


@dataclasses.dataclass(frozen=True)
class Table1Config:
    """What a Table 1 run is; `out/config.json` records it. evader: E's name (`evaders.NAMES`;
    the rule-based evader by default); task_kwargs: further keyword arguments of the task (e.g.
    {"contact": "play_on"}); pursuer_kwargs: of every pursuer. All decide the games, and so the
    configuration's identity."""

    angles: tuple = scenario.TABLE1_START_ANGLES_RAD
    games: int = scenario.TABLE1_GAMES
    pursuers: tuple = protocol.PAIRED
    horizon: int = protocol.HORIZON
    sigma_xy_m: float = scenario.OBSERVATION_SIGMA_XY_M
    sigma_theta_rad: float = scenario.OBSERVATION_SIGMA_THETA_RAD
    seed: int = 0
    task_kwargs: tuple = ()
    pursuer_kwargs: tuple = ()
    evader: str = protocol.EVADER

    def __post_init__(self):
        from pursuit_mj import pursuers

        object.__setattr__(self, "angles", tuple(float(a) for a in self.angles))
        object.__setattr__(self, "pursuers", tuple(self.pursuers))
        object.__setattr__(self, "task_kwargs", _items(self.task_kwargs, "task_kwargs"))
        object.__setattr__(self, "pursuer_kwargs", _items(self.pursuer_kwargs,
                                                          "pursuer_kwargs"))
        if self.games <= 0:
            raise ValueError(f"games must be > 0, got {self.games}")
        if not self.angles:
            raise ValueError("angles must name at least one start angle")
        if not all(np.isfinite(a) for a in self.angles):
            raise ValueError(f"angles must be finite, got {self.angles}")
        twice = sorted({f"{a:g}" for a in self.angles if self.angles.count(a) > 1})
        if twice:
            raise ValueError(f"angles name {', '.join(twice)} twice; each start angle is one "
                             "chain of games, name it once")
        for name in self.pursuers:
            if name not in pursuers.NAMES:
                raise ValueError(f"unknown pursuer {name!r}; valid pursuers: "
                                 f"{', '.join(pursuers.NAMES)}")
        if not self.pursuers:
            raise ValueError("pursuers must name at least one pursuer")
        doubled = sorted({n for n in self.pursuers if self.pursuers.count(n) > 1})
        if doubled:
            raise ValueError(f"pursuers name {', '.join(doubled)} twice; name each once")
        if self.horizon not in protocol.HORIZONS:
            raise ValueError(f"horizon must be {protocol.HORIZONS[0]} to "
                             f"{protocol.HORIZONS[-1]}, got {self.horizon}")
        if min(self.sigma_xy_m, self.sigma_theta_rad) < 0:
            raise ValueError("noise sigmas must be >= 0")
        from pursuit_mj import evaders

        if self.evader not in evaders.NAMES:
            raise ValueError(f"unknown evader {self.evader!r}; valid evaders: "
                             f"{', '.join(evaders.NAMES)}")
        keywords.check_evader_kwargs(self.evader, {})
        keywords.check_task_kwargs(dict(self.task_kwargs))
        for name in self.pursuers:
            keywords.check_pursuer_kwargs(name, dict(self.pursuer_kwargs))

    def warnings(self):
        """What looks like a mistake but is allowed: an angle beyond a full turn (degrees?)."""
        return angle_warnings(self.angles)

    def to_dict(self):
        """The configuration as JSON-able values (keyword arguments only where given, so that
        a configuration without them reads as it always did)."""
        out = {key: list(value) if isinstance(value, tuple) else value
               for key, value in dataclasses.asdict(self).items()
               if key not in ("task_kwargs", "pursuer_kwargs", "evader")}
        if self.evader != protocol.EVADER:
            out["evader"] = self.evader
        for key in ("task_kwargs", "pursuer_kwargs"):
            if getattr(self, key):
                out[key] = dict(getattr(self, key))
        return out

    def noise_stages(self):
        """The observation noise as a study's stages: none for exact views."""
        return protocol.pose_noise(self.sigma_xy_m, self.sigma_theta_rad)

    def study(self, plot_games=None):
        """Table 1 as a study: the start angles x the pursuers, one chain of `games` games a
        cell, one noise level, the pursuers' own filters, Table 1's seeds (`game_seed`). The
        games of `plot_games` (numbered from 1; default the first and the last) keep their
        trajectories, and each chain its learned preferences."""
        keep = tuple(sorted(set(plot_games or (1, self.games))))
        if not all(1 <= g <= self.games for g in keep):
            raise ValueError(f"plot games must be between 1 and {self.games}, got {keep}")
        return Study(
            path="table1", name="table1", description="The paper's Table 1 protocol.",
            seed=self.seed, task=scenario.TABLE1_TASK, start_angles=self.angles,
            games_per_chain=self.games, chains_per_cell=1, time_limit_s=scenario.TIME_LIMIT_S,
            noise_stages=self.noise_stages(), vary=(), levels=(0.0,), filter_assumes="actual",
            filters=(schema.DEFAULT_FILTER,), pursuers=self.pursuers,
            horizons=(self.horizon,), identification=True, filter_measures=False,
            seeding="angle_index", task_kwargs=self.task_kwargs,
            pursuer_kwargs=(("", self.pursuer_kwargs),) if self.pursuer_kwargs else (),
            evaders=(self.evader,),
            keep_games=tuple(g - 1 for g in keep), keep_preferences=True)


def angle_warnings(angles_rad):
    """[text] for start angles beyond a full turn, which are allowed but look like degrees."""
    far = [a for a in angles_rad if abs(a) > 2 * math.pi]
    if not far:
        return []
    return [f"start angle(s) {', '.join(f'{a:g}' for a in far)} exceed a full turn (2 pi = "
            f"6.28 rad): angles are in radians (degrees? {far[0]:g} degrees is "
            f"{math.radians(far[0]):.4g} rad)"]


def game_seed(seed, angle_index, game_index):
    """The seed of one game, independent of the pursuer and of the worker that plays it (the
    study runner's seed function with Table 1's seeding)."""
    return seeds.game_seed(seed, angle_index, game_index)


def play(config, out, workers=None, force=False, progress=True, plot_games=None,
         backend="local", address=None, lockstep_rows=None):
    """Plays what OUT's database lacks of Table 1 (all of it the first time; after a stop, the
    missing chains) on `workers` processes (local) or a Ray cluster (backend "ray", joined at
    `address`), and writes the results to `out`; gives the study runner's StudyRun: the games
    played now and those stored in all, the failed ones, the wall time in s, the summary
    ({"rows": games.csv's rows, "failed"}) and notes. Refuses an `out` that holds another
    configuration's results unless `force`. The games numbered in `plot_games` (default: the
    first and the last of each chain) are drawn in `out/paths/`, their trajectories kept in
    trajectories.npz. lockstep_rows: as `command.run_study`'s."""
    from pursuit_mj.experiments.study import command

    out = pathlib.Path(out)
    study = config.study(plot_games)
    prepare_out(out, config, force)
    return command.run_study(study, out, workers=workers, backend=backend, force=force,
                             address=address, progress=progress, label="table1",
                             lockstep_rows=lockstep_rows,
                             report=lambda s, store, o: write_report(config, s, store, o))


def run(config, out, workers=None, force=False, progress=True, plot_games=None,
        backend="local", address=None, lockstep_rows=None):
    """`play`'s run, given as (the rows as in games.csv, the wall time in s)."""
    result = play(config, out, workers=workers, force=force, progress=progress,
                  plot_games=plot_games, backend=backend, address=address,
                  lockstep_rows=lockstep_rows)
    return result.summary["rows"], result.wall_s


def prepare_out(out, config, force):
    """Creates `out` and checks it can be written and holds no other configuration."""
    try:
        out.mkdir(parents=True, exist_ok=True)
        handle, probe = tempfile.mkstemp(prefix=".probe.", dir=out)
        os.close(handle)
        os.remove(probe)
    except OSError as error:
        raise OSError(f"cannot write the output folder {out}: {error.strerror or error}") from None
    recorded = out / "config.json"
    if recorded.exists() and not force:
        try:
            previous = json.loads(recorded.read_text())
        except (OSError, json.JSONDecodeError):
            previous = None
        if previous != config.to_dict():
            raise ValueError(f"{out} holds results of another configuration ({recorded}); "
                             "choose another --out or pass --force to replace them")


def csv_rows(config, stored):
    """The games.csv rows (dicts of CSV_COLUMNS, games numbered from 1) of the study's stored
    rows, in Table 1's order: angle, pursuer, game."""
    rows = []
    for r in stored:
        row = {"angle_rad": r["start_angle_rad"], "pursuer": r["pursuer"], "game": r["game"] + 1,
               "outcome": r["outcome"] if r["status"] == "ok" else "failed",
               "pursuer_won": r["pursuer_won"], "duration_s": r["duration_s"],
               "seed": r["seed"]}
        row.update({key: r[_FROM_STORE.get(key, key)] for key in CSV_COLUMNS if key not in row})
        rows.append(row)
    rows.sort(key=lambda r: (config.angles.index(r["angle_rad"]),
                             config.pursuers.index(r["pursuer"]), r["game"]))
    return rows


def write_report(config, study, store, out):
    """Writes Table 1's report from the study's database to `out`; gives {"rows": games.csv's
    rows, "failed": the failed games}. Files in paths/ and preferences/ that this report does
    not write (an older run's) are removed."""
    from pursuit_mj.experiments import plots, render
    from pursuit_mj.experiments.study import games, provenance

    out = pathlib.Path(out)
    rows = csv_rows(config, store.rows())
    ok = [r for r in rows if r["outcome"] != "failed"]
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=CSV_COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    atomic.write_text(out / "games.csv", buffer.getvalue())
    libraries = store.libraries()
    digest = store.code_digest()
    atomic.write_text(out / "table1.md", markdown(config, ok) + (
        f"\nGames played by code `{digest}` with {provenance.libraries_text(libraries)}.\n"))
    atomic.write_text(out / "provenance.json", json.dumps(
        {"code_digest": digest, "libraries": libraries, "study_digest": study.digest()},
        indent=2) + "\n")
    written = set()
    index = {(c.start_angle_rad, c.pursuer): c.cell_id for c in study.cells()}
    trajectories, kept = {}, {}
    for angle in config.angles:
        for name in config.pursuers:
            cell_id = index[(angle, name)]
            table = store.kept(cell_id, 0, -1, "preferences")
            if table:
                path = out / "preferences" / f"{name}_angle_{angle:g}.json"
                atomic.write_text(path, table)
                written.add(path)
            for game in study.keep_games:
                data = store.kept(cell_id, 0, game, "trajectory")
                if data is not None:
                    arrays = games.trajectory_arrays(data)
                    kept[(angle, name, game + 1)] = arrays
                    trajectories.update({f"{angle:g}/{name}/{game + 1}/{key}": value
                                         for key, value in arrays.items()})
    atomic.save(out / "trajectories.npz", lambda f: np.savez_compressed(f, **trajectories))
    atomic.save(out / "cumulative_wins.png", lambda f: plots.cumulative_wins(config, ok, f))
    atomic.save(out / "paths.png", lambda f: plots.table1_paths(config, trajectories, f))
    by_game = {(r["angle_rad"], r["pursuer"], r["game"]): r for r in rows}
    for (angle, name, game_number), arrays in kept.items():
        row = by_game[(angle, name, game_number)]
        title = (f"{name}, start angle {angle:g} rad, game {game_number}: "
                 f"{render.outcome_words(row['outcome'])} "
                 f"after {row['duration_s']:.1f} s")
        path = out / "paths" / f"angle_{angle:g}_{name}_game_{game_number}.png"
        atomic.save(path, lambda f, a=arrays, t=title: plots.plot_game(a, f, t))
        written.add(path)
    for folder in _FOLDERS:
        for path in (out / folder).glob("*") if (out / folder).is_dir() else ():
            if path.is_file() and path not in written:
                path.unlink()
    atomic.write_text(out / "config.json", json.dumps(config.to_dict(), indent=2) + "\n")
    failed = [r for r in rows if r["outcome"] == "failed"]
    return {"rows": rows, "failed": failed}


def won_games(rows, angle, pursuer):
    return tuple(r["game"] for r in rows
                 if r["angle_rad"] == angle and r["pursuer"] == pursuer and r["pursuer_won"])


def describe(games, total):
    """'all 50', 'none', or 'games 1-6, 8, 10' as the paper words its rows."""
    if len(games) == total:
        return f"all {total}"
    if not games:
        return "none"
    spans, start = [], games[0]
    for previous, current in zip(games, games[1:] + (None,)):
        if current != previous + 1:
            spans.append(f"{start}" if start == previous else f"{start}-{previous}")
            start = current
    return "games " + ", ".join(spans)


def markdown(config, rows):
    lines = ["| start angle (rad) | " + " | ".join(
        f"{name} (paper) | {name} (ours)" if name in PAPER_WINS else f"{name} (ours)"
        for name in config.pursuers) + " |"]
    lines.append("|" + "---|" * (1 + sum(2 if n in PAPER_WINS else 1 for n in config.pursuers)))
    totals = {name: 0 for name in config.pursuers}
    for angle in config.angles:
        cells = []
        for name in config.pursuers:
            won = won_games(rows, angle, name)
            totals[name] += len(won)
            if name in PAPER_WINS:
                paper = PAPER_WINS[name].get(round(angle, 2))
                cells.append("-" if paper is None else
                             f"{len(paper)}/50: {describe(paper, 50)}")
            counts = _outcome_counts(rows, angle, name)
            played = len(_cell(rows, angle, name))
            cells.append(f"{len(won)}/{config.games} {_wilson_text(len(won), played)}: "
                         f"{describe(won, config.games)} ({counts})")
        lines.append(f"| {angle:g} | " + " | ".join(cells) + " |")
    paper_total = {n: sum(len(PAPER_WINS[n].get(round(a, 2), ())) for a in config.angles)
                   for n in config.pursuers if n in PAPER_WINS}
    lines.append("| total | " + " | ".join(
        (f"{paper_total[n]} | {totals[n]}" if n in PAPER_WINS else f"{totals[n]}")
        for n in config.pursuers) + " |")
    lines += ["", "Wins with their Wilson 95 % interval (in %), the games won, and the outcomes "
              "in brackets."]
    lines += _wins_by_kind_lines(config, rows)
    lines += _outcome_mix_lines(config, rows)
    lines += _learning_effect_lines(config, rows)
    lines += ["", "What the games show (all games of each chain): mean duration; share of control "
              "cycles in which P and E touch; the virtual action P's filter "
              "names after the first second, judged against the one nearest E's true mean turn "
              "rate over the cycle its measurement shows, in all cycles and in those without "
              "contact in that cycle or the one before; E's command identified in the same "
              "cycles; and, in the first, E's motion rounded as its command is (how often E's "
              "body does what E commands).", "",
              "| start angle (rad) | pursuer | mean duration (s) | P-E contact | identified | "
              "identified, no contact | E's command identified | command, no contact | "
              "E's body as commanded |",
              "|---|---|---|---|---|---|---|---|---|"]
    groups = [(f"{angle:g}", name, [r for r in rows if r["angle_rad"] == angle
                                    and r["pursuer"] == name])
              for angle in config.angles for name in config.pursuers]
    for angle, name, mine in groups + [("all", "all", list(rows))]:
        lines.append(
            f"| {angle} | {name} | {np.mean([r['duration_s'] for r in mine]):.1f} | "
            f"{_share(mine, 'contact_cycles', 'cycles')} | "
            f"{_share(mine, 'identified_correct', 'identified_cycles')} | "
            f"{_share(mine, 'free_identified_correct', 'free_identified_cycles')} | "
            f"{_share(mine, 'command_identified_correct', 'identified_cycles')} | "
            f"{_share(mine, 'free_command_identified_correct', 'free_identified_cycles')} | "
            f"{_share(mine, 'body_as_commanded', 'identified_cycles')} |")
    extra = "".join(f", {what} {', '.join(f'{k} = {v!r}' for k, v in items)}"
                    for what, items in (("task", config.task_kwargs),
                                        ("pursuers", config.pursuer_kwargs)) if items)
    if config.evader != protocol.EVADER:
        extra += f", evader {config.evader}"
    note = (f"\n{config.games} games per angle, horizon k = {config.horizon}, observation noise "
            f"sigma_xy = {config.sigma_xy_m} m, sigma_theta = {config.sigma_theta_rad} rad, "
            f"seed {config.seed}{extra}. Outcomes in brackets: {outcomes.legend()}.\n")
    return "\n".join(lines) + "\n" + note


def _cell(rows, angle, name):
    return [r for r in rows if r["angle_rad"] == angle and r["pursuer"] == name
            and r["outcome"] != "failed"]


def _wilson_text(wins, games):
    from pursuit_mj.experiments.study import report

    if games == 0:
        return "[-]"
    low, high = report.wilson(wins, games)
    return f"[{100 * low:.0f}-{100 * high:.0f} %]"


def _wins_by_kind_lines(config, rows):
    """The table of P's wins by kind: per start angle and in total, for each pursuer, its wins,
    its interceptions with their Wilson 95 % interval, and E's fouls."""
    lines = ["", f"P's wins split into its {outcomes.KINDS_TEXT}, per start angle and in all; "
             "the interceptions with their Wilson 95 % interval (in %):", "",
             "| start angle (rad) | " + " | ".join(
                 f"{name} wins | interceptions | E's fouls" for name in config.pursuers) + " |",
             "|---|" + "---|---|---|" * len(config.pursuers)]
    for angle in list(config.angles) + [None]:
        cells = []
        for name in config.pursuers:
            mine = [r for a in (config.angles if angle is None else (angle,))
                    for r in _cell(rows, a, name)]
            wins = sum(int(r["pursuer_won"]) for r in mine)
            caught, fouled = outcomes.wins_by_kind(r["outcome"] for r in mine)
            cells.append(f"{wins}/{len(mine)} | {caught} {_wilson_text(caught, len(mine))} | "
                         f"{fouled}")
        lines.append(f"| {'total' if angle is None else f'{angle:g}'} | "
                     + " | ".join(cells) + " |")
    return lines


def _outcome_mix_lines(config, rows):
    """The outcome mix of each pursuer over all angles, fouls split by side, and its median
    game duration."""
    names = outcomes.order({r["outcome"] for r in rows if r["outcome"] != "failed"}
                           | set(outcomes.NAMES))
    lines = ["", "Outcomes of all games per pursuer (P's fouls: pursuer_foul, E wins; E's fouls: "
             "evader_foul, P wins) and the median game duration:", "",
             "| pursuer | wins [95 %] | " + " | ".join(n.replace("_", " ") for n in names)
             + " | median game (s) |", "|" + "---|" * (3 + len(names))]
    for name in config.pursuers:
        mine = [r for r in rows if r["pursuer"] == name and r["outcome"] != "failed"]
        wins = sum(int(r["pursuer_won"]) for r in mine)
        tally = [sum(r["outcome"] == n for r in mine) for n in names]
        median = np.median([r["duration_s"] for r in mine]) if mine else math.nan
        lines.append(f"| {name} | {wins}/{len(mine)} {_wilson_text(wins, len(mine))} | "
                     + " | ".join(str(k) for k in tally) + f" | {median:.1f} |")
    return lines


def learning_effect(rows, angle, learner=protocol.PAIRED[0], contrast=protocol.PAIRED[1]):
    """(difference, low, high): the learner's wins minus the contrast's at `angle` (None: every
    angle), over the games both finished, with a 95 % interval from the paired differences of
    the same games (game g of both chains shares its seed): difference +- t(0.975, n - 1) s /
    sqrt(n), scaled to the n games. None where either chain is missing."""
    from scipy import stats

    won = {}
    angles = sorted({r["angle_rad"] for r in rows}) if angle is None else [angle]
    for name in (learner, contrast):
        won[name] = {(a, r["game"]): int(r["pursuer_won"])
                     for a in angles for r in _cell(rows, a, name)}
    games = sorted(set(won[learner]) & set(won[contrast]))
    if not games:
        return None
    d = np.array([won[learner][g] - won[contrast][g] for g in games], dtype=float)
    n = d.size
    half = (stats.t.ppf(0.975, n - 1) * d.std(ddof=1) / math.sqrt(n)) if n > 1 else math.nan
    return float(d.sum()), float(n * (d.mean() - half)), float(n * (d.mean() + half))


def _learning_effect_lines(config, rows):
    if not set(protocol.PAIRED) <= set(config.pursuers):
        return []
    lines = ["", "The learning effect per start angle: self_adaptive's wins minus "
             "equal_preference's on the same seeds, with a 95 % interval from the games' paired "
             "differences (t over the chain's games):", "",
             "| start angle (rad) | self_adaptive - equal_preference [95 %] |", "|---|---|"]
    for angle in list(config.angles) + [None]:
        label = "all" if angle is None else f"{angle:g}"
        effect = learning_effect(rows, angle)
        if effect is None:
            lines.append(f"| {label} | - |")
            continue
        difference, low, high = effect
        interval = "" if math.isnan(low) else f" [{low:+.1f}, {high:+.1f}]"
        lines.append(f"| {label} | {difference:+.0f}{interval} |")
    return lines


def _share(rows, part, whole):
    """'42 % of 1234' pooled over rows, or '-' where there is nothing to count."""
    total = sum(r[whole] for r in rows)
    if total == 0:
        return "-"
    return f"{100.0 * sum(r[part] for r in rows) / total:.0f} % of {total}"


def _outcome_counts(rows, angle, name):
    return outcomes.counts(r["outcome"] for r in rows
                           if r["angle_rad"] == angle and r["pursuer"] == name)
