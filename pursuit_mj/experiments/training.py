"""Training the learned evader (`pursuit_mj.evaders.learned`) by CMA-ES (pycma).

    pursuit-mj train-evader --against equal_preference --legal --games-per-candidate 64 \\
        --generations 24 --out results/evader --workers 2

The search is over the MLP's flat parameter vector, from zeros (exactly the rule-based evader),
with step size sigma0 and `population` candidates a generation. A candidate's fitness is E's
win rate (E's wins, `intercept.EVADER_WINS`, over all its games; a timeout is no win) in a chain
of `games_per_candidate` games of the `random` task against a fresh `against` pursuer (the legal
form where `legal`), under the task's default rules and observation noise. Every candidate of a
generation plays the same seeds (common random numbers: the candidates differ only in E), drawn
afresh each generation from the run's seed (`study.seeds.training_seed`: below 2**31, the half
of the seed space held-out studies never use). The candidates, and a fixed validation set of
`validation_games` seeds that the CMA mean plays each generation (chains of at most
games_per_candidate games), are played by the study runner's backends (a process pool or Ray).

Written to OUT, each file atomically (`pursuit_mj.atomic`), after every generation:
- checkpoint.pkl: the configuration, the generations done, the CMA-ES state (its random stream
  included) and the history; a run started again on OUT resumes from it and gives, bit for bit,
  what an uninterrupted run gives. One of another configuration is refused, naming what differs
  (more generations than the checkpoint's is a longer run of the same configuration), unless
  `force`: then it and the files beside it are moved aside (`NAME.replaced-<time>`) and the run
  starts anew. It is a pickle: resume only checkpoints of your own runs;
- learned.npz: the CMA mean's weights (`learned.save_weights`, loadable with numpy alone), with
  the configuration, the generations done and the versions that made them;
- history.csv and learning_curve.png: per generation the candidates' mean and best fitness, the
  mean candidate's validation score, sigma, the games played and their wall time.

The whole run is a pure function of its configuration: the same configuration and seed give the
same weights whatever the backend, the workers or the interruptions.
"""

import csv
import dataclasses
import datetime
import importlib.metadata
import io
import json
import math
import os
import pathlib
import pickle
import time

import numpy as np

from pursuit_mj import atomic
from pursuit_mj.evaders import learned
from pursuit_mj.experiments import protocol
from pursuit_mj.experiments.study import schema, seeds
from pursuit_mj.experiments.study.grid import Cell, Unit
from pursuit_mj.game import intercept, scenario

CHECKPOINT = "checkpoint.pkl"
WEIGHTS = "learned.npz"
HISTORY = "history.csv"
CURVE = "learning_curve.png"
FILES = (CHECKPOINT, WEIGHTS, HISTORY, CURVE)
# What a run writes in OUT: moved aside together where another run's are replaced.
_RUN_FILES = FILES + ("config.json",)
HISTORY_COLUMNS = ("generation", "mean_fitness", "best_fitness", "validation", "sigma", "games",
                   "wall_s", "games_per_s")
# What the seeds of a run's games draw on besides its seed: training games, validation games,
# and CMA-ES's own normal draws.
_TRAINING_PART, _VALIDATION_PART, _SEARCH_PART = 1, 2, 3
_CHECKPOINT_FORMAT = 1
# What a checkpoint must match to be resumed: everything but the generations (a run may go on).
_NOT_IDENTITY = ("generations", "label")


class TrainingError(ValueError):
    """A training run that cannot start or go on: bad settings, or a checkpoint that cannot be
    used (the message names the file and what differs); nothing is overwritten."""


class _OtherTraining(TrainingError):
    """A readable checkpoint of another run (another format or configuration), `reason` saying
    which: what `force` moves aside."""

    def __init__(self, message, reason):
        super().__init__(message)
        self.reason = reason


@dataclasses.dataclass(frozen=True)
class TrainingConfig:
    """A training run (the module's text): generations x (population x games_per_candidate +
    validation_games) games in all (`total_games`); E's games lengthen as it learns, so a
    generation takes longer than the first ones did. label: what the run is, written into the
    weights' configuration (e.g. "a short run"); it does not decide anything."""

    against: str = "equal_preference"
    legal: bool = protocol.LEGAL
    games_per_candidate: int = 64
    generations: int = 24
    population: int = 16
    sigma0: float = 0.15
    seed: int = 0
    validation_games: int = 128
    hidden_units: int = learned.HIDDEN_UNITS
    horizon: int = protocol.HORIZON
    label: str = ""

    def __post_init__(self):
        from pursuit_mj import pursuers

        if self.against not in pursuers.NAMES or self.against == "oracle":
            allowed = ", ".join(n for n in pursuers.NAMES if n != "oracle")
            raise TrainingError(f"--against {self.against!r}: choose one of {allowed}")
        if not isinstance(self.legal, bool):
            raise TrainingError(f"legal must be True or False, got {self.legal!r}")
        if self.legal and self.against not in pursuers.PREDICTIVE:
            raise TrainingError(f"--legal: the legal form is the predictive pursuers' "
                                f"({', '.join(pursuers.PREDICTIVE)}), not {self.against!r}'s; "
                                "pass --no-legal")
        for name, low in (("games_per_candidate", 1), ("generations", 1), ("population", 2),
                          ("validation_games", 0), ("hidden_units", 1), ("horizon", 1),
                          ("seed", 0)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise TrainingError(f"--{name.replace('_', '-')} must be a whole number >= "
                                    f"{low}, got {value!r}")
        if self.horizon not in protocol.HORIZONS:
            raise TrainingError(f"--horizon must be {protocol.HORIZONS[0]} to "
                                f"{protocol.HORIZONS[-1]}, got {self.horizon}")
        if (isinstance(self.sigma0, bool) or not isinstance(self.sigma0, (int, float))
                or not math.isfinite(self.sigma0) or self.sigma0 <= 0):
            raise TrainingError(f"--sigma0 must be a finite number > 0, got {self.sigma0!r}")
        object.__setattr__(self, "sigma0", float(self.sigma0))

    def to_dict(self):
        return dataclasses.asdict(self)

    def identity(self):
        """What a checkpoint must match to be resumed by this configuration."""
        return {k: v for k, v in self.to_dict().items() if k not in _NOT_IDENTITY}

    @property
    def games_per_generation(self):
        return self.population * self.games_per_candidate + self.validation_games

    @property
    def total_games(self):
        return self.generations * self.games_per_generation

    def training_seeds(self, generation):
        """The seeds every candidate of `generation` (0-based) plays."""
        return tuple(seeds.training_seed(self.seed, _TRAINING_PART, generation, game)
                     for game in range(self.games_per_candidate))

    def validation_seeds(self):
        """The fixed validation set the CMA mean plays each generation."""
        return tuple(seeds.training_seed(self.seed, _VALIDATION_PART, game)
                     for game in range(self.validation_games))

    def cell(self, parameters):
        """The study cell in which E plays the candidate `parameters` against P."""
        return Cell(
            task=scenario.RANDOM_TASK, start_angle_rad=None, noise_level=0.0,
            noise=protocol.NOISE, assumed_noise=protocol.NOISE, filter=schema.DEFAULT_FILTER,
            pursuer=self.against, horizon=self.horizon, time_limit_s=scenario.TIME_LIMIT_S,
            pursuer_kwargs=protocol.LEGAL_KWARGS if self.legal else (), evader="learned",
            evader_kwargs=(("hidden_units", self.hidden_units),
                           ("parameters", tuple(float(x) for x in parameters))))


class _Normal:
    """CMA-ES's source of N(0, 1) draws (pycma's `randn` option): a RandomState of the run's
    own, which travels with the pickled search, so that a resumed run draws what an
    uninterrupted one would and nothing reads numpy's global random state."""

    def __init__(self, seed):
        self.random = np.random.RandomState(seed)

    def __call__(self, *shape):
        return self.random.standard_normal(shape)


def new_search(config):
    """A fresh pycma CMAEvolutionStrategy from zeros (the rule-based evader), quiet, writing
    no files."""
    import cma

    seed = seeds.training_seed(config.seed, _SEARCH_PART)
    return cma.CMAEvolutionStrategy(
        np.zeros(learned.parameter_count(config.hidden_units)), config.sigma0,
        {"popsize": config.population, "seed": math.nan, "randn": _Normal(seed),
         "verbose": -9, "verb_disp": 0, "verb_log": 0})


def _units(config, generation, candidates, mean):
    """The generation's units of work: the validation chains of the mean first (the longest
    wait), then one chain per candidate. Chains are numbered: candidates 0 .. population - 1,
    validation chunks from population on."""
    units = []
    seeds = config.validation_seeds()
    chunk = config.games_per_candidate
    for index, start in enumerate(range(0, len(seeds), chunk)):
        part = seeds[start:start + chunk]
        units.append(Unit(config.cell(mean), config.population + index, len(part),
                          config.seed, False, False, seeds=part))
    played = config.training_seeds(generation)
    for index, candidate in enumerate(candidates):
        units.append(Unit(config.cell(candidate), index, len(played), config.seed, False, False,
                          seeds=played))
    return units


def evader_wins(rows):
    """E's wins among a chain's rows (the outcomes of `intercept.EVADER_WINS`). A failed game
    raises TrainingError with its error: a fitness must not quietly count fewer games."""
    for row in rows:
        if row["status"] != "ok":
            raise TrainingError(f"a training game failed (seed {row['seed']}): {row['error']}")
    return sum(row["outcome"] in intercept.EVADER_WINS for row in rows)


def _versions():
    from pursuit_mj.experiments.study import provenance

    versions = provenance.library_versions()
    for name in ("cma", "pursuit-mj"):
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = "absent"
    return versions


def load_checkpoint(path, config):
    """The checkpoint at `path` if it may be resumed by `config`: a dict (config, generation,
    search, history). Raises TrainingError naming the file where it cannot be read, or naming
    every setting that differs from `config`'s."""
    path = pathlib.Path(path)
    try:
        with open(path, "rb") as file:
            state = pickle.load(file)
    except (OSError, pickle.UnpicklingError, EOFError, AttributeError, ImportError,
            ValueError, TypeError) as error:
        raise TrainingError(f"checkpoint {path}: cannot be read ({type(error).__name__}: "
                            f"{error}); it is left as it is: move it away or choose another "
                            "--out") from None
    if not isinstance(state, dict) or state.get("format") != _CHECKPOINT_FORMAT:
        reason = f"not a train-evader checkpoint of format {_CHECKPOINT_FORMAT}"
        raise _OtherTraining(f"checkpoint {path}: {reason}; it is left as it is (--force moves "
                             "it aside and starts anew)", reason)
    theirs, ours = state["config"], config.identity()
    differs = [f"{key.replace('_', '-')} {theirs.get(key)!r} there, {ours.get(key)!r} here"
               for key in sorted(set(theirs) | set(ours)) if theirs.get(key) != ours.get(key)]
    if differs:
        reason = f"of another training configuration ({'; '.join(differs)})"
        raise _OtherTraining(f"checkpoint {path} is {reason}: choose another --out, run with "
                             "its settings to resume it, or pass --force to move it aside and "
                             "start anew", reason)
    return state


def move_aside(out):
    """Moves the files of the run in `out` (the checkpoint and what is written beside it) to
    NAME.replaced-<time> (a further -2, -3 where that is taken); gives the new names."""
    out = pathlib.Path(out)
    stamp = f"{datetime.datetime.now():%Y%m%d-%H%M%S}"
    present = [out / name for name in _RUN_FILES if (out / name).exists()]
    suffix, tries = f".replaced-{stamp}", 1
    while any(path.with_name(path.name + suffix).exists() for path in present):
        tries += 1
        suffix = f".replaced-{stamp}-{tries}"
    moved = []
    for path in present:
        os.replace(path, path.with_name(path.name + suffix))
        moved.append(path.name + suffix)
    return moved


@dataclasses.dataclass
class TrainingRun:
    """What a run did: generations done in all, games played now, this run's wall time (s),
    the history (one dict per generation, HISTORY_COLUMNS), the final mean's parameters, and
    notes (e.g. another run's files moved aside)."""
    generations: int
    played: int
    wall_s: float
    history: list
    parameters: np.ndarray
    notes: list = dataclasses.field(default_factory=list)


def train(config, out, workers=None, backend="local", address=None, progress=True, games=None,
          force=False, lockstep_rows=None):
    """Runs (or resumes) the training `config` into `out`; gives a TrainingRun. A checkpoint
    of another run in `out` is refused unless `force`, which moves its files aside
    (`move_aside`) and starts anew; one that cannot be read is always refused. games: what
    plays a unit (the study runner's `games.Games()`, the real game, by default)."""
    from tqdm import tqdm

    from pursuit_mj.experiments.study import backends, command

    out = pathlib.Path(out)
    workers = command._check_workers(workers)
    if backend not in command.BACKENDS:
        raise TrainingError(f"--backend {backend!r}: choose one of {', '.join(command.BACKENDS)}")
    checkpoint = out / CHECKPOINT
    state, notes = None, []
    if checkpoint.exists():
        try:
            state = load_checkpoint(checkpoint, config)
        except _OtherTraining as error:
            if not force:
                raise
            moved = move_aside(out)
            notes.append(f"{checkpoint} was {error.reason}: moved it and the files beside it "
                         f"aside ({', '.join(moved)}) and started anew")
    if state is None:
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise TrainingError(f"cannot create --out {out}: {error.strerror or error}") from None
        state = {"format": _CHECKPOINT_FORMAT, "config": config.identity(), "generation": 0,
                 "search": new_search(config), "history": []}
    search, history = state["search"], state["history"]
    started, played = time.perf_counter(), 0
    done = state["generation"]
    if done < config.generations:
        runner = backends.make(backend, workers, address=address, games=games,
                               lockstep_rows=lockstep_rows)
        bar = tqdm(total=config.total_games, initial=done * config.games_per_generation,
                   unit=" games", desc="train-evader", disable=not progress, dynamic_ncols=True,
                   smoothing=0.1)
        try:
            runner.start()
            for generation in range(done, config.generations):
                entry = _generation(config, generation, search, runner, bar)
                played += entry["games"]
                history.append(entry)
                state.update(generation=generation + 1)
                _save(out, config, state)
        finally:
            bar.close()
            runner.close()
    elif not (out / WEIGHTS).exists():
        _save(out, config, state)
    return TrainingRun(state["generation"], played, time.perf_counter() - started, history,
                       np.array(search.mean, dtype=float), notes)


def _generation(config, generation, search, runner, bar):
    """Plays one generation and tells CMA-ES its fitnesses; gives its history entry."""
    started = time.perf_counter()
    mean = np.array(search.mean, dtype=float)
    candidates = search.ask()
    units = _units(config, generation, candidates, mean)
    wins = {}
    for unit, rows, _, _ in runner.run(units):
        wins[unit.chain] = evader_wins(rows)
        bar.update(len(rows))
    fitness = [wins[index] / config.games_per_candidate for index in range(config.population)]
    # pycma minimises: the loss is minus E's win rate.
    search.tell(candidates, [-f for f in fitness])
    validation = (sum(wins[c] for c in wins if c >= config.population) / config.validation_games
                  if config.validation_games else math.nan)
    wall_s = time.perf_counter() - started
    games = config.games_per_generation
    return {"generation": generation + 1, "mean_fitness": float(np.mean(fitness)),
            "best_fitness": float(np.max(fitness)), "validation": float(validation),
            "sigma": float(search.sigma), "games": games, "wall_s": wall_s,
            "games_per_s": games / wall_s if wall_s > 0 else math.nan}


def _save(out, config, state):
    """Writes the checkpoint, the mean's weights, the history and the curve, each atomically;
    the checkpoint last, so that every file beside it is at least as new."""
    search, history = state["search"], state["history"]
    mean = np.array(search.mean, dtype=float)
    last = history[-1] if history else {}
    training = {**config.to_dict(), "generations_done": state["generation"],
                "weights": "the CMA-ES mean after the generations done",
                "fitness": (f"E's win rate in games_per_candidate `random` games against the "
                            f"{'legal ' if config.legal else ''}{config.against}, the task's "
                            "default rules"),
                "last_mean_fitness": last.get("mean_fitness"),
                "last_validation": last.get("validation")}
    learned.save_weights(out / WEIGHTS, learned.unflatten(mean, config.hidden_units), training,
                         _versions())
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=HISTORY_COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows({key: entry[key] for key in HISTORY_COLUMNS} for entry in history)
    atomic.write_text(out / HISTORY, buffer.getvalue())
    atomic.save(out / CURVE, lambda file: plot_curve(history, config, file))
    atomic.save(out / CHECKPOINT, lambda file: pickle.dump(state, file, protocol=4))
    atomic.write_text(out / "config.json", json.dumps(config.to_dict(), indent=2) + "\n")


def read_history(path):
    """The history.csv at `path` as a list of dicts of floats (generation as int)."""
    with open(path, newline="") as file:
        return [{key: (int(value) if key in ("generation", "games") else float(value))
                 for key, value in row.items()} for row in csv.DictReader(file)]


def plot_curve(history, config, file):
    """The learning curve as PNG into `file`: per generation the candidates' mean and best E
    win rate and the CMA mean's validation score."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    generations = [entry["generation"] for entry in history]
    fig, ax = plt.subplots(figsize=(7, 4.2))
    ax.plot(generations, [e["mean_fitness"] for e in history], "o-", ms=4,
            label=f"mean of the {config.population} candidates")
    ax.plot(generations, [e["best_fitness"] for e in history], "^--", ms=4,
            label="best candidate (the top of noisy ones: optimistic)")
    if config.validation_games:
        ax.plot(generations, [e["validation"] for e in history], "s-", ms=4,
                label=f"CMA mean on {config.validation_games} fixed validation games")
    ax.set(xlabel="generation", ylabel="E's win rate",
           title=f"Learned evader vs {'legal ' if config.legal else ''}{config.against}: "
                 f"{config.games_per_candidate} games a candidate")
    ax.set_ylim(-0.02, 1.02)
    if generations:
        ax.set_xticks(generations if len(generations) <= 15 else
                      generations[::max(1, len(generations) // 10)])
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(file, format="png", dpi=110)
    plt.close(fig)
