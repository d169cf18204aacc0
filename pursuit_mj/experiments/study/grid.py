"""A study's grid: the validated `Study`, each combination of its grid (`Cell`) and the units
of work (`Unit`: a chain of learning games of one cell), with the digests that name them."""

import dataclasses
import hashlib
import itertools
import json

from pursuit_mj.experiments.study.schema import DEFAULT_EVADER, NOISE_STAGES
from pursuit_mj.experiments.study.seeds import game_seed, held_out_seed, seed_entropy
from pursuit_mj.game import scenario


@dataclasses.dataclass(frozen=True)
class Cell:
    """One combination of the grid. noise: the stages at this level, ((stage, ((param, value),
    ...)), ...), applied in order; assumed_noise: what the filter is told, in the same form.
    start_angle_rad is None for the `random` task, horizon None for a steering law."""
    task: str
    start_angle_rad: float
    noise_level: float
    noise: tuple
    assumed_noise: tuple
    filter: str
    pursuer: str
    horizon: int
    time_limit_s: float
    task_kwargs: tuple = ()       # ((name, value), ...) sorted: the task's further arguments
    pursuer_kwargs: tuple = ()    # ((name, value), ...) sorted: the pursuer's further arguments
    evader: str = DEFAULT_EVADER  # E's policy, a name of pursuit_mj.evaders.NAMES
    evader_kwargs: tuple = ()     # ((name, value), ...) sorted: the evader's arguments

    def key(self):
        """A JSON-able dict of everything that decides this cell's games (the keyword
        arguments only where there are some, and the evader only where it is not the default,
        so that a cell without them keeps its id)."""
        key = {"task": self.task, "start_angle_rad": self.start_angle_rad,
               "noise_level": self.noise_level, "noise": [[s, dict(p)] for s, p in self.noise],
               "assumed_noise": [[s, dict(p)] for s, p in self.assumed_noise],
               "filter": self.filter, "pursuer": self.pursuer, "horizon": self.horizon,
               "time_limit_s": self.time_limit_s}
        if self.task_kwargs:
            key["task_kwargs"] = dict(self.task_kwargs)
        if self.pursuer_kwargs:
            key["pursuer_kwargs"] = dict(self.pursuer_kwargs)
        if self.evader != DEFAULT_EVADER:
            key["evader"] = self.evader
        if self.evader_kwargs:
            key["evader_kwargs"] = dict(self.evader_kwargs)
        return key

    @property
    def cell_id(self):
        """A short stable name of the cell: 16 hex digits of the SHA-256 of its key."""
        return digest(self.key())[:16]

    def start_key(self):
        """The start condition alone (task and angle): what a game's seed depends on."""
        return f"{self.task}:{self.start_angle_rad!r}"


@dataclasses.dataclass(frozen=True)
class Unit:
    """A unit of work: chain `chain` of `cell`, `games` games in a row with one pursuer, so that
    learned preferences carry over; seeds from `study_seed` and `entropy` (what else goes
    into them before the game's index, `seed_entropy`), or `seeds`, one per game, where given.
    keep_games: the games (0-based) whose trajectories are
    kept in the database (for a report's plots); keep_preferences: whether the chain's learned
    table is."""
    cell: Cell
    chain: int
    games: int
    study_seed: int
    identification: bool
    filter_measures: bool
    entropy: tuple = None
    keep_games: tuple = ()
    keep_preferences: bool = False
    seeds: tuple = None

    def seed(self, game):
        """The seed of game `game` (0-based) of this chain: `seeds[game]` where the unit lists
        its seeds (training draws its own), else from the study's seed and the entropy."""
        if self.seeds is not None:
            return int(self.seeds[game])
        entropy = seed_entropy(self.cell, self.chain) if self.entropy is None else self.entropy
        return game_seed(self.study_seed, *entropy, game)


def merged_kwargs(table, name):
    """((key, value), ...) sorted: the common entries of a kwargs table ((name or "" for all,
    ((key, value), ...)), ...) updated by `name`'s own."""
    merged = {}
    for owner in ("", name):
        for entry, items in table:
            if entry == owner:
                merged.update(items)
    return tuple(sorted(merged.items()))


def digest(value):
    """SHA-256 hex digest of the canonical JSON of value."""
    return hashlib.sha256(json.dumps(value, sort_keys=True, separators=(",", ":"))
                          .encode()).hexdigest()


@dataclasses.dataclass(frozen=True)
class Study:
    """A validated study. `path` is the file it came from (for messages only). task_kwargs:
    ((name, value), ...) sorted; pursuer_kwargs: ((pursuer or "" for all, ((name, value),
    ...)), ...). keep_games (0-based) and keep_preferences: what the database keeps beside the
    rows for a report (they do not decide a game)."""
    path: str
    name: str
    description: str
    seed: int
    task: str
    start_angles: tuple
    games_per_chain: int
    chains_per_cell: int
    time_limit_s: float
    noise_stages: tuple      # ((stage, {param: value}), ...) as written
    vary: tuple              # (("stage", "param"), ...)
    levels: tuple
    filter_assumes: str
    filters: tuple
    pursuers: tuple
    horizons: tuple
    identification: bool
    filter_measures: bool
    seeding: str = "start"
    task_kwargs: tuple = ()
    pursuer_kwargs: tuple = ()
    keep_games: tuple = ()
    keep_preferences: bool = False
    evaders: tuple = (DEFAULT_EVADER,)
    evader_kwargs: tuple = ()

    def pursuer_kwargs_of(self, pursuer):
        """((name, value), ...) sorted: the keyword arguments `pursuer` is built with."""
        return merged_kwargs(self.pursuer_kwargs, pursuer)

    def evader_kwargs_of(self, evader):
        """((name, value), ...) sorted: the keyword arguments `evader` is built with."""
        return merged_kwargs(self.evader_kwargs, evader)

    def cells(self):
        """Every cell, in the order noise level, filter, evader, pursuer, horizon, start
        angle."""
        from pursuit_mj import pursuers

        starts = (None,) if self.task == scenario.RANDOM_TASK else self.start_angles
        cells = []
        for level, name, evader, pursuer in itertools.product(self.levels, self.filters,
                                                              self.evaders, self.pursuers):
            # A steering law has no horizon: one cell, horizon None, whatever the grid lists.
            horizons = self.horizons if pursuer in pursuers.PREDICTIVE else (None,)
            for horizon, angle in itertools.product(horizons, starts):
                cells.append(Cell(self.task, angle, level, self.noise_at(level),
                                  self.noise_stages if self.filter_assumes == "nominal"
                                  else self.noise_at(level),
                                  name, pursuer, horizon, self.time_limit_s, self.task_kwargs,
                                  self.pursuer_kwargs_of(pursuer), evader,
                                  self.evader_kwargs_of(evader)))
        return cells

    def noise_at(self, level):
        """The noise stages with every varied parameter set to `level`."""
        stages = []
        for stage, params in self.noise_stages:
            params = dict(params)
            for s, p in self.vary:
                if s == stage:
                    params[p] = int(level) if NOISE_STAGES[s][p][0] is int else float(level)
            stages.append((stage, tuple(sorted(params.items()))))
        return tuple(stages)

    def units(self):
        """Every unit of work: each cell's chains."""
        units = []
        for cell in self.cells():
            index = (None if cell.start_angle_rad is None
                     else self.start_angles.index(cell.start_angle_rad))
            for chain in range(self.chains_per_cell):
                entropy = seed_entropy(cell, chain, self.seeding, index)
                seeds = (tuple(held_out_seed(self.seed, *entropy, game)
                               for game in range(self.games_per_chain))
                         if self.seeding == "held_out" else None)
                units.append(Unit(cell, chain, self.games_per_chain, self.seed,
                                  self.identification, self.filter_measures, entropy,
                                  self.keep_games, self.keep_preferences, seeds))
        return units

    @property
    def total_games(self):
        return len(self.cells()) * self.chains_per_cell * self.games_per_chain

    def key(self):
        """What decides the results (name and description do not): a JSON-able dict."""
        key = {"seed": self.seed, "games_per_chain": self.games_per_chain,
               "chains_per_cell": self.chains_per_cell, "identification": self.identification,
               "filter": self.filter_measures, "cells": [c.key() for c in self.cells()]}
        if self.seeding != "start":
            key["seeding"] = self.seeding
            key["start_angles"] = list(self.start_angles)    # a seed follows an angle's place
        return key

    def digest(self):
        return digest(self.key())

    def describe(self):
        """A JSON-able dict of the whole study as read, for the database and the report."""
        return {"name": self.name, "description": self.description, "seed": self.seed,
                "task": self.task, "start_angles": list(self.start_angles),
                "games_per_chain": self.games_per_chain, "chains_per_cell": self.chains_per_cell,
                "time_limit_s": self.time_limit_s, "seeding": self.seeding,
                "task_kwargs": dict(self.task_kwargs),
                "pursuer_kwargs": {name or "*": dict(items)
                                   for name, items in self.pursuer_kwargs},
                "noise": {"stages": [[s, dict(p)] for s, p in self.noise_stages],
                          "vary": [f"{s}.{p}" for s, p in self.vary],
                          "levels": list(self.levels), "filter_assumes": self.filter_assumes},
                "filters": list(self.filters), "pursuers": list(self.pursuers),
                "evaders": list(self.evaders),
                "evader_kwargs": {name or "*": dict(items)
                                  for name, items in self.evader_kwargs},
                "horizons": list(self.horizons), "identification": self.identification,
                "filter_measures": self.filter_measures}
