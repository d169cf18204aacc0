"""The league: every pursuer against every evader, with P's win rate and its interval.

    pursuit-mj league --pursuers self_adaptive,equal_preference --evaders rule_based,learned \\
        --games 50 --out results/league --workers 2 [--evader-weights results/evader/learned.npz]

A league is two studies of the study runner (`pursuit_mj.experiments.study`), the evader a
dimension of their grid, each stored game by game in its own SQLite database (so a stopped
league resumes where it was, and it runs on a process pool or Ray):

- `table1_starts/`: Table 1's starts and seeds: the `dribble` task at each start angle, one
  chain of `games` games per (pursuer, evader, angle), seeded as Table 1 seeds its games (for the
  rule-based evader these are Table 1's games);
- `held_out/`: the `random` task, `random_chains` chains of `games` games per (pursuer,
  evader), on held-out seeds (`study.seeds.held_out_seed`: from the half of the seed space that
  training never draws from, and never one of Table 1's).

The learned evader plays the shipped weights, or those of `evader_weights` (a file that
`pursuit-mj train-evader` writes): its parameters go into the cells, so that a league played
with other weights is another study, refused in the same OUT (as another grid or seed is), and
the file's SHA-256 is recorded in summary.json and league.md.

A chain is played by one pursuer object, so what a learning pursuer learns carries from game to
game, as in Table 1 (and an evader object, so that the switcher switches part-way through).
Every cell of a start plays the same seeds, whatever its pursuer or evader (common random
numbers), so pursuers are compared on the same games.

The team league (`team`: `pursuit-mj league --team`) plays the teams of two pursuers
(`pursuers.make_team`, names from `pursuers.TEAM_NAMES`; by default all four, as the team
Table 1 plays them) against the same evaders in the team task (two pursuers against one evader),
with the same starts, chains and seeds; `team_table1.TeamGames` plays its games, a team's cells
named as the team Table 1 names them (`team_table1.cell_name`), so that a team league is another
study than the solo one. The teams play their legal form only, at Table 1's horizon. The learned
evader plays its 1-v-1 weights and sees P0. Its report reads as the solo one's, with E's fouls
and the team's own fouls split by the pursuer they concern (P0 / P1).

The report in OUT (each file written atomically):
- league.md: per start set and pursuer x evader, P's wins, win rate with the Wilson 95 %
  interval, its interceptions (capture, ball out, ball stopped) and E's fouls, the interception
  rate with its Wilson interval, and the outcomes; and for each evader the paired difference
  self_adaptive - equal_preference in P's win rate on the same seeds, with a 95 % paired t
  interval over chains (the chains are the independent units: the games of a chain share a
  learning pursuer);
- win_rates.png: the heat map of P's win rates, one panel per start set;
- summary.json: the same figures for programs.
"""

import dataclasses
import hashlib
import json
import math
import pathlib

import numpy as np

from pursuit_mj import atomic
from pursuit_mj.experiments import protocol, team_table1
from pursuit_mj.experiments.study import keywords, outcomes, schema
from pursuit_mj.experiments.study import report as study_report
from pursuit_mj.experiments.study.grid import Study
from pursuit_mj.game import scenario

FILES = ("league.md", "win_rates.png", "summary.json")
STARTS = ("table1_starts", "held_out")
STARTS_TITLES = {"table1_starts": "Table 1's starts", "held_out": "held-out random starts"}
# The evader whose weights `evader_weights` gives.
LEARNED = "learned"
# A cell's figures in summary.json (`study.report.aggregate`): P's wins, and of them its
# interceptions and E's fouls (`study.outcomes`), the rates with their Wilson 95 % intervals.
CELL_FIGURES = ("games", "ok", "failed", "wins", "win_rate", "win_low", "win_high",
                "interceptions", "interception_rate", "interception_low", "interception_high",
                "evader_fouls", "outcomes")
# A team league's outcomes split by the pursuer they concern (P0 / P1): E's fouls, the team's
# own fouls (lost) and the captures.
BY_PURSUER = ("evader_foul", "pursuer_foul", "capture")
# The rate tables of league.md: (the cells' figure, its low and high bounds, the table's text).
RATE_TABLES = (("win_rate", "win_low", "win_high",
                "P's win rate over finished games with the Wilson 95 % interval:"),
               ("interception_rate", "interception_low", "interception_high",
                "P's interception rate (capture, ball out, ball stopped: P's own doing; its "
                "wins less E's fouls) over the same games with the Wilson 95 % interval:"))


@dataclasses.dataclass(frozen=True)
class LeagueConfig:
    """A league (the module's text): pursuers x evaders x (angles + random_chains) chains of
    `games` games (`total_games`). legal: the predictive pursuers in their legal form, with
    legal_prediction "brake" (the default) or "hold" and evader_speed None (the legal form's
    default), "estimated" or "constant" (docs/scenario.md, The legal pursuer);
    contact: the task's contact rule (None: the task's default, foul); evader_weights: the
    learned evader's weights file (None: the shipped weights), its SHA-256 then
    evader_weights_sha256; team: the team league (the module's text): pursuers are then team
    names (None: all of TEAM_NAMES; solo, None: protocol.PAIRED), and legal, legal_prediction,
    evader_speed and horizon keep their defaults (the teams' own form)."""

    pursuers: tuple = None
    evaders: tuple = (protocol.EVADER, LEARNED)
    games: int = scenario.TABLE1_GAMES
    angles: tuple = scenario.TABLE1_START_ANGLES_RAD
    random_chains: int = 5
    legal: bool = protocol.LEGAL
    legal_prediction: str = "brake"
    evader_speed: str = None
    contact: str = None
    seed: int = 0
    horizon: int = protocol.HORIZON
    evader_weights: str = None
    team: bool = False
    evader_weights_sha256: str = dataclasses.field(init=False, default=None)
    # The learned evader's keyword arguments from evader_weights: its parameters themselves, so
    # that they decide the cells (and reach a Ray worker without the file).
    _learned_kwargs: tuple = dataclasses.field(init=False, default=(), repr=False, compare=False)

    def __post_init__(self):
        from pursuit_mj import evaders, pursuers
        from pursuit_mj.game import referee

        if not isinstance(self.team, bool):
            raise ValueError(f"team must be True or False, got {self.team!r}")
        if self.pursuers is None:
            object.__setattr__(self, "pursuers",
                               pursuers.TEAM_NAMES if self.team else protocol.PAIRED)
        object.__setattr__(self, "pursuers", tuple(self.pursuers))
        object.__setattr__(self, "evaders", tuple(self.evaders))
        object.__setattr__(self, "angles", tuple(float(a) for a in self.angles))
        if self.team:
            for name, default in (("legal", protocol.LEGAL), ("legal_prediction", "brake"),
                                  ("evader_speed", None), ("horizon", protocol.HORIZON)):
                if getattr(self, name) != default:
                    raise ValueError(f"--{name.replace('_', '-')} is the solo league's; the "
                                     "team league plays the teams' own legal form at k = "
                                     f"{protocol.HORIZON}")
        playable = pursuers.TEAM_NAMES if self.team else pursuers.NAMES
        for what, names, allowed in (("--pursuers", self.pursuers, playable),
                                     ("--evaders", self.evaders, evaders.PLAYABLE_BY_NAME)):
            if not names:
                raise ValueError(f"{what} must name at least one")
            for name in names:
                if name not in allowed:
                    said = (f"{name!r} needs arguments of its own and cannot play a league"
                            if what == "--evaders" and name in evaders.NAMES
                            else f"unknown name {name!r}")
                    raise ValueError(f"{what}: {said}; allowed: {', '.join(allowed)}")
            twice = sorted({n for n in names if names.count(n) > 1})
            if twice:
                raise ValueError(f"{what} names {', '.join(twice)} twice; name each once")
        for name, low in (("games", 1), ("random_chains", 0), ("seed", 0), ("horizon", 1)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ValueError(f"--{name.replace('_', '-')} must be a whole number >= {low}, "
                                 f"got {value!r}")
        if self.horizon not in protocol.HORIZONS:
            raise ValueError(f"--horizon must be {protocol.HORIZONS[0]} to "
                             f"{protocol.HORIZONS[-1]}, got {self.horizon}")
        if not self.angles and not self.random_chains:
            raise ValueError("a league needs starts: --angles or --random-chains >= 1")
        if self.contact is not None and self.contact not in referee.CONTACT_RULES:
            raise ValueError(f"--contact {self.contact!r}: choose one of "
                             f"{', '.join(referee.CONTACT_RULES)}")
        if self.legal_prediction not in scenario.LEGAL_PREDICTIONS:
            raise ValueError(f"--legal-prediction {self.legal_prediction!r}: choose one of "
                             f"{', '.join(scenario.LEGAL_PREDICTIONS)}")
        if (self.evader_speed is not None
                and self.evader_speed not in scenario.LEGAL_EVADER_SPEEDS):
            raise ValueError(f"--evader-speed {self.evader_speed!r}: choose one of "
                             f"{', '.join(scenario.LEGAL_EVADER_SPEEDS)}")
        if self.evader_weights is not None:
            if LEARNED not in self.evaders:
                raise ValueError(f"--evader-weights gives the {LEARNED} evader's weights, but "
                                 f"--evaders ({', '.join(self.evaders)}) does not name "
                                 f"{LEARNED}: add it, or leave the weights out")
            object.__setattr__(self, "evader_weights", str(self.evader_weights))
            parameters, hidden_units, sha256 = learned_weights(self.evader_weights)
            object.__setattr__(self, "evader_weights_sha256", sha256)
            object.__setattr__(self, "_learned_kwargs", (("hidden_units", hidden_units),
                                                         ("parameters", parameters)))
        own = dict(self._evader_kwargs())
        for name in self.evaders:      # a missing weights file is named before anything plays
            keywords.check_evader_kwargs(name, dict(own.get(name, ())))

    def _evader_kwargs(self):
        """The studies' evader keyword arguments: ((evader, ((name, value), ...)),)."""
        return ((LEARNED, self._learned_kwargs),) if self._learned_kwargs else ()

    def _pursuer_kwargs(self):
        from pursuit_mj import pursuers

        if not self.legal or self.team:
            return ()
        legal = protocol.LEGAL_KWARGS + ((("legal_prediction", self.legal_prediction),)
                                      if self.legal_prediction != "brake" else ()) + (
            (("evader_speed", self.evader_speed),) if self.evader_speed is not None else ())
        return tuple((name, legal) for name in self.pursuers if name in pursuers.PREDICTIVE)

    def cell_name(self, pursuer):
        """The studies' pursuer name of `pursuer` (a team's as the team Table 1 names it)."""
        return team_table1.cell_name(pursuer) if self.team else pursuer

    def studies(self):
        """{start set: the study that plays it} (a start set without starts is left out)."""
        team = "team-" if self.team else ""
        common = dict(
            description=("A team league: every team against every evader." if self.team else
                         "A league: every pursuer against every evader."), seed=self.seed,
            games_per_chain=self.games, time_limit_s=scenario.TIME_LIMIT_S,
            noise_stages=protocol.NOISE, vary=(), levels=(0.0,), filter_assumes="actual",
            filters=(schema.DEFAULT_FILTER,),
            pursuers=tuple(self.cell_name(p) for p in self.pursuers),
            horizons=(self.horizon,), identification=True, filter_measures=False,
            task_kwargs=(("contact", self.contact),) if self.contact else (),
            pursuer_kwargs=self._pursuer_kwargs(), evaders=self.evaders,
            evader_kwargs=self._evader_kwargs())
        studies = {}
        if self.angles:
            studies["table1_starts"] = Study(
                path="league", name=f"league-{team}table1-starts", task=scenario.TABLE1_TASK,
                start_angles=self.angles, chains_per_cell=1, seeding="angle_index", **common)
        if self.random_chains:
            studies["held_out"] = Study(
                path="league", name=f"league-{team}held-out", task=scenario.RANDOM_TASK,
                start_angles=(), chains_per_cell=self.random_chains, seeding="held_out",
                **common)
        return studies

    @property
    def total_games(self):
        return sum(study.total_games for study in self.studies().values())

    def to_dict(self):
        """The configuration as JSON-able values (the weights' file and digest only where
        given, so that a league without them reads as it always did)."""
        out = {key: list(value) if isinstance(value, tuple) else value
               for key, value in dataclasses.asdict(self).items() if key != "_learned_kwargs"}
        if self.evader_weights is None:
            del out["evader_weights"], out["evader_weights_sha256"]
        if not self.team:
            del out["team"]
        return out


def learned_weights(path):
    """(parameters, hidden units, SHA-256 hex digest of the file) of the learned evader's
    weights file at `path` (`learned.load_weights`); a ValueError naming --evader-weights and
    the file where it cannot be used."""
    from pursuit_mj.evaders import learned

    try:
        arrays, _, _ = learned.load_weights(path)
        sha256 = hashlib.sha256(pathlib.Path(path).read_bytes()).hexdigest()
    except learned.WeightsError as error:
        raise ValueError(f"--evader-weights: {error}") from None
    except OSError as error:
        raise ValueError(f"--evader-weights {path}: cannot be read "
                         f"({error.strerror or error})") from None
    return (tuple(float(x) for x in learned.flatten(arrays)), int(arrays["b1"].size), sha256)


def run(config, out, workers=None, backend="local", address=None, force=False, progress=True,
        games=None, lockstep_rows=None):
    """Plays what OUT's databases lack of the league and writes its report; gives a
    StudyRun of both start sets (summary: summary.json's figures). games: what plays a unit (the
    study runner's real game by default; for a team league `team_table1.TeamGames`)."""
    import time

    from pursuit_mj.experiments.study import backends, command

    out = pathlib.Path(out)
    started = time.perf_counter()
    played = stored = failed = 0
    notes, rows = [], {}
    workers = command._check_workers(workers)
    if backend not in command.BACKENDS:
        raise ValueError(f"--backend {backend!r}: choose one of {', '.join(command.BACKENDS)}")
    if games is None and config.team:
        games = team_table1.TeamGames()
    # One pool for both start sets, started when the first game is to be played.
    runner = backends.make(backend, workers, address=address, games=games,
                           lockstep_rows=lockstep_rows)
    try:
        for starts, study in config.studies().items():
            result = command.run_study(
                study, out / starts, force=force, progress=progress,
                label=f"league ({starts})", report=_rows_report, runner=_Lazy(runner))
            played, stored = played + result.played, stored + result.stored
            failed += result.failed
            notes += result.notes
            rows[starts] = (study, result.summary["rows"])
    finally:
        runner.close()
    summary = summarise(config, rows)
    write_report(config, summary, out)
    return command.StudyRun(played, stored, failed, time.perf_counter() - started, summary,
                            notes)


class _Lazy:
    """A backend that starts on its first run and stays up for the next study's."""

    def __init__(self, backend):
        self.backend = backend
        self.name, self.workers = backend.name, backend.workers

    def run(self, units, code_digest=None):
        self.backend.start()
        return self.backend.run(units, code_digest=code_digest)


def _rows_report(study, store, out):
    """The study runner's report hook: the stored rows, for the league's own report, each with
    "concerns": the pursuer its foul or capture concerns in a team game ('' where none, and in
    the 1-v-1 game)."""
    del study, out
    stored = store.rows()
    concerns = {}
    for r in stored:
        key = (r["cell_id"], r["chain"])
        if key not in concerns:
            concerns[key] = store.concerns(*key)
        r["concerns"] = concerns[key].get(r["game"], "")
    return {"rows": stored, "failed": [r for r in stored if r["status"] != "ok"]}


def _chain_rates(rows):
    """{(start angle, chain): P's win rate over the chain's finished games}."""
    chains = {}
    for r in rows:
        if r["status"] == "ok":
            chains.setdefault((r["start_angle_rad"], r["chain"]), []).append(r["pursuer_won"])
    return {key: float(np.mean(values)) for key, values in chains.items()}


def paired_difference(first_rows, second_rows, confidence=0.95):
    """The paired difference in P's win rate, first - second, over the chains both played (the
    same seeds): {"chains", "difference", "low", "high", "games_first_only",
    "games_second_only"}, the interval a paired t over the chains' differences (NaN with fewer
    than 2 chains, or where every chain differs alike: a zero-width t interval would claim
    certainty that a few chains cannot give); the games_* count the seeds one pursuer won and
    the other lost."""
    first, second = _chain_rates(first_rows), _chain_rates(second_rows)
    keys = sorted(set(first) & set(second), key=lambda k: (k[0] is None, k[0] or 0.0, k[1]))
    differences = np.array([first[k] - second[k] for k in keys])
    mean, low, high = study_report.mean_interval(differences, confidence, low=-1.0, high=1.0) \
        if keys else (math.nan, math.nan, math.nan)
    if keys and np.ptp(differences) == 0:
        low = high = math.nan       # no spread over the chains: a t interval says nothing
    won = {}
    for which, rows in (("first", first_rows), ("second", second_rows)):
        for r in rows:
            if r["status"] == "ok":
                won.setdefault((r["seed"], r["start_angle_rad"], r["chain"], r["game"]),
                               {})[which] = bool(r["pursuer_won"])
    both = [v for v in won.values() if len(v) == 2]
    return {"chains": len(keys), "difference": mean, "low": low, "high": high,
            "games_first_only": sum(v["first"] and not v["second"] for v in both),
            "games_second_only": sum(v["second"] and not v["first"] for v in both)}


def by_pursuer(rows, team_size=team_table1.TEAM_SIZE):
    """{outcome: [games of that outcome concerning P0, P1, ...]} for each of BY_PURSUER over the
    finished team games `rows` (their "concerns": "pursuer_<k>")."""
    return {outcome: [sum(r["status"] == "ok" and r["outcome"] == outcome
                          and r.get("concerns") == f"pursuer_{k}" for r in rows)
                      for k in range(team_size)] for outcome in BY_PURSUER}


def summarise(config, rows_by_starts):
    """The league's figures from {start set: (study, rows)}: a JSON-able dict (a team league's
    cells also "by_pursuer", `by_pursuer`)."""
    summary = {"league": config.to_dict(), "starts": {}}
    for starts, (study, rows) in rows_by_starts.items():
        names = {config.cell_name(p): p for p in config.pursuers}
        cells = []
        for pursuer in config.pursuers:
            for evader in config.evaders:
                group = [r for r in rows if r["pursuer"] == config.cell_name(pursuer)
                         and r["evader"] == evader]
                figures = study_report.aggregate(group)
                cells.append({"pursuer": pursuer, "evader": evader,
                              **{k: figures[k] for k in CELL_FIGURES}})
                if config.team:
                    cells[-1]["by_pursuer"] = by_pursuer(group)
        paired = {}
        if all(name in config.pursuers for name in protocol.PAIRED):
            for evader in config.evaders:
                first, second = ([r for r in rows if r["pursuer"] == config.cell_name(name)
                                  and r["evader"] == evader] for name in protocol.PAIRED)
                paired[evader] = paired_difference(first, second)
        failed = [{k: names.get(r[k], r[k]) if k == "pursuer" else r[k]
                   for k in ("pursuer", "evader", "start_angle_rad", "chain", "game", "seed",
                             "error")} for r in rows if r["status"] != "ok"]
        summary["starts"][starts] = {"task": study.task, "chains_per_cell": len(
            study.start_angles) if study.task != scenario.RANDOM_TASK else study.chains_per_cell,
            "games_per_chain": study.games_per_chain, "cells": cells, "paired": paired,
            "failed": failed}
    return summary


def _rate(value, low=None, high=None, signed=False):
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    text = f"{value:+.3f}" if signed else f"{value:.3f}"
    if low is not None and not (isinstance(low, float) and math.isnan(low)):
        text += f" [{low:+.3f}, {high:+.3f}]" if signed else f" [{low:.3f}, {high:.3f}]"
    return text


def _rate_table(config, cells, value, low, high, text):
    """[line]: `text` and the pursuers x evaders table of the cells' `value` with its interval
    [`low`, `high`]."""
    by = {(c["pursuer"], c["evader"]): c for c in cells}
    who = "team" if config.team else "pursuer"
    lines = [text, "", f"| {who} | " + " | ".join(config.evaders) + " |",
             "|---|" + "---|" * len(config.evaders)]
    for pursuer in config.pursuers:
        lines.append(f"| {pursuer} | " + " | ".join(
            _rate(by[(pursuer, e)][value], by[(pursuer, e)][low], by[(pursuer, e)][high])
            for e in config.evaders) + " |")
    return lines


def _split(counts):
    """A team cell's count split by pursuer: "3 (2 / 1)"."""
    return f"{sum(counts)} ({' / '.join(map(str, counts))})"


def markdown(config, summary):
    """league.md's text."""
    pursuers_text = ", ".join(config.pursuers)
    form = "the predictive ones in their legal form" if config.legal else "the paper's form"
    if config.team:
        lines = ["# Team league", "",
                 f"- teams of two pursuers (P0, P1) {pursuers_text} (their legal form, k = "
                 f"{config.horizon}) in the team task, against one evader; evaders "
                 f"{', '.join(config.evaders)}"]
    else:
        lines = ["# League", "",
                 f"- pursuers {pursuers_text} ({form}, k = {config.horizon}); evaders "
                 f"{', '.join(config.evaders)}"]
    if LEARNED in config.evaders:
        lines.append(f"- the {LEARNED} evader's weights: " + (
            f"{config.evader_weights} (SHA-256 {config.evader_weights_sha256})"
            if config.evader_weights is not None else "the shipped ones")
            + ("; trained in the 1-v-1 game, it sees P0" if config.team else ""))
    lines += [f"- chains of {config.games} games (one {'team' if config.team else 'pursuer'} "
              "and one evader object a chain: what P learns carries on); contact rule "
              f"{config.contact or 'the task default (foul)'}; seed {config.seed}", ""]
    for starts, part in summary["starts"].items():
        where = (f"the `dribble` task at Table 1's {len(config.angles)} start angles, one chain "
                 "an angle, Table 1's seeds" if starts == "table1_starts" else
                 f"the `random` task, {config.random_chains} chain(s) on held-out seeds (never "
                 "used by training or Table 1)")
        lines += [f"## {STARTS_TITLES[starts]}", "", f"{where}.", ""]
        for table in RATE_TABLES:
            lines += _rate_table(config, part["cells"], *table) + [""]
        if config.team:
            lines += ["The team's wins, E's fouls and the team's own fouls (lost) split by the "
                      "pursuer they concern (P0 / P1):", "",
                      "| team | evader | games | P's wins | interceptions | E's fouls (P0 / P1) "
                      "| own fouls (P0 / P1) | win rate [95 % Wilson] | outcomes |",
                      "|---|---|---|---|---|---|---|---|---|"]
        else:
            lines += ["| pursuer | evader | games | P's wins | interceptions | E's fouls | "
                      "win rate [95 % Wilson] | outcomes |", "|---|---|---|---|---|---|---|---|"]
        for c in part["cells"]:
            counts = " ".join(f"{n}{outcomes.letter(o)}" for o, n in
                              ((o, c["outcomes"][o]) for o in outcomes.order(c["outcomes"])))
            games = f"{c['ok']} (+{c['failed']} failed)" if c["failed"] else f"{c['ok']}"
            fouls = (f"{_split(c['by_pursuer']['evader_foul'])} | "
                     f"{_split(c['by_pursuer']['pursuer_foul'])}" if config.team
                     else f"{c['evader_fouls']}")
            lines.append(f"| {c['pursuer']} | {c['evader']} | {games} | {c['wins']} | "
                         f"{c['interceptions']} | {fouls} | "
                         f"{_rate(c['win_rate'], c['win_low'], c['win_high'])} | {counts} |")
        if part["paired"]:
            of = " team" if config.team else ""
            lines += ["", f"Learning's worth: P's win rate of self_adaptive{of} minus that of "
                      f"equal_preference{of} on the same seeds, mean over chains with a 95 % "
                      "paired t interval over the chains (the independent units: a chain's games "
                      "share one learning pursuer; none where every chain differs alike); the "
                      "games one of them won and the other lost beside it.", "",
                      "| evader | chains | self_adaptive - equal_preference [95 %] | "
                      "won by self_adaptive only | won by equal_preference only |",
                      "|---|---|---|---|---|"]
            for evader, d in part["paired"].items():
                lines.append(f"| {evader} | {d['chains']} | "
                             f"{_rate(d['difference'], d['low'], d['high'], signed=True)} | "
                             f"{d['games_first_only']} | {d['games_second_only']} |")
        if part["failed"]:
            lines += ["", f"{len(part['failed'])} game(s) failed; first: "
                      f"{part['failed'][0]['error']}"]
        lines.append("")
    lines += [f"Outcomes: {outcomes.legend()}.", "", "![P's win rates](win_rates.png)", ""]
    return "\n".join(lines)


def plot(config, summary, file):
    """The heat map of P's win rates (pursuers x evaders), one panel per start set, each cell
    annotated with the rate and its Wilson interval; PNG into `file`."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    parts = list(summary["starts"].items())
    width = max(4.5, 1.35 * len(config.evaders) + 2.2)
    height = max(2.6, 0.62 * len(config.pursuers) + 1.7)
    fig, axes = plt.subplots(1, len(parts), figsize=(width * len(parts), height),
                             squeeze=False, constrained_layout=True)
    image = None
    for ax, (starts, part) in zip(axes[0], parts):
        by = {(c["pursuer"], c["evader"]): c for c in part["cells"]}
        rates = np.array([[by[(p, e)]["win_rate"] for e in config.evaders]
                          for p in config.pursuers], dtype=float)
        image = ax.imshow(rates, vmin=0.0, vmax=1.0, cmap="viridis", aspect="auto")
        for i, p in enumerate(config.pursuers):
            for j, e in enumerate(config.evaders):
                c = by[(p, e)]
                text = ("-" if math.isnan(rates[i, j]) else
                        f"{rates[i, j]:.2f}\n[{c['win_low']:.2f}, {c['win_high']:.2f}]")
                ax.text(j, i, text, ha="center", va="center", fontsize=8,
                        color="black" if rates[i, j] > 0.6 else "white")
        ax.set_xticks(range(len(config.evaders)), config.evaders, rotation=30, ha="right")
        ax.set_yticks(range(len(config.pursuers)), config.pursuers)
        ax.set_xlabel("evader")
        chains = ("start angles" if starts == "table1_starts" else "chains")
        games = part["games_per_chain"]
        ax.set_title(f"{STARTS_TITLES[starts]} ({games} game{'s' * (games != 1)} x "
                     f"{part['chains_per_cell']} {chains} a cell)", fontsize=9)
    axes[0][0].set_ylabel("team" if config.team else "pursuer")
    fig.colorbar(image, ax=axes[0].tolist(), label="P's win rate", shrink=0.9)
    fig.suptitle(f"{'Team league' if config.team else 'League'}: P's win rate, Wilson 95 % "
                 "interval", fontsize=10)
    fig.savefig(file, format="png", dpi=110)
    plt.close(fig)


def _json_safe(value):
    if isinstance(value, float) and math.isnan(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value


def write_report(config, summary, out):
    """Writes league.md, win_rates.png and summary.json to `out`."""
    out = pathlib.Path(out)
    atomic.write_text(out / "league.md", markdown(config, summary))
    atomic.save(out / "win_rates.png", lambda file: plot(config, summary, file))
    atomic.write_text(out / "summary.json", json.dumps(_json_safe(summary), indent=1) + "\n")

