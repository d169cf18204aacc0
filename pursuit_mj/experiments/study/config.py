"""A noise study read from a TOML file: its reading and validation, and the one place every
name of a study's data comes from.

    study = config.load("examples/small-study.toml")
    study.cells()        # every combination of the grid, in a fixed order
    study.units()        # the units of work: (cell, chain), each a chain of learning games

The file (every table and key is listed in `schema.SCHEMA`; units in the key names' comments):

    [study]   name, description, seed
    [games]   task ("dribble", "shot", "random"), start_angles (rad; not with "random"),
              games_per_chain, chains_per_cell, time_limit_s, seeding ("start": a game's
              seed from its start condition, the default; "angle_index": from the start
              angle's place in start_angles, as Table 1 seeds its games; "held_out": as
              "start", in the half of the seed space training never draws from, and never
              one of Table 1's seeds: `seeds.held_out_seed`)
    [task_kwargs]  any further keyword arguments of the task (pursuit_mj.game.intercept's
              Intercept), e.g. contact = "play_on"
    [pursuer_kwargs]  keyword arguments given to every pursuer of the grid, and in a
              sub-table [pursuer_kwargs.NAME] to that pursuer alone (its keys win)
    [noise]   vary ("stage.parameter" or a list of them; none: no grid, one level),
              levels (the values they take; only with vary),
              filter_assumes ("actual": the filter is told the noise it gets; "nominal": the
              stages' values as written, whatever the level), and one sub-table per stage,
              applied in the order written: [noise.gaussian_pose] sigma_xy (m), sigma_theta
              (rad); [noise.dropout] p; [noise.latency] n_cycles; [noise.outliers] p,
              jump_xy (m), jump_theta (rad). No stage at all: exact views.
    [grid]    filters ("default": the pursuer's own), pursuers, horizons, evaders (names
              from pursuit_mj.evaders.NAMES; default ["rule_based"], the paper's E)
    [evader_kwargs]  keyword arguments given to every evader of the grid, and in a sub-table
              [evader_kwargs.NAME] to that evader alone (its keys win)
    [measure] identification, filter (booleans: which measures beyond the outcome)

A bad file raises StudyError (a ValueError) naming, for every mistake in it at once, the
file, the line (`lines.locate`), the key and what is allowed.

The study's data live in modules of their own, and every name of them is importable from here
as well: `schema` (SCHEMA, Field, NOISE_STAGES, the names keys take), `grid` (Study, Cell,
Unit, digest), `seeds` (game_seed, training_seed, held_out_seed, ...), `keywords` (the checks
of the task's, pursuers' and evaders' keyword arguments) and `lines` (locate).
"""

import math
import pathlib
import tomllib

from pursuit_mj.experiments.study.grid import Cell, Study, Unit, digest, merged_kwargs
from pursuit_mj.experiments.study.keywords import (STUDY_TASK_KWARGS, check_evader_kwargs,
                                                   check_pursuer_kwargs, check_task_kwargs)
from pursuit_mj.experiments.study.lines import locate
from pursuit_mj.experiments.study.schema import (DEFAULT_EVADER, DEFAULT_FILTER,
                                                 FILTER_ASSUMES, FREE_TABLES,
                                                 NOISE_STAGES, OPTIONAL_STAGE_PARAMS,
                                                 REQUIRED_TABLES, SCHEMA, SEEDINGS, TASKS, Field)
from pursuit_mj.experiments.study.seeds import (HELD_OUT_SEED_MIN, game_seed, held_out_seed,
                                                seed_entropy, table1_seeds, training_seed)
from pursuit_mj.game import scenario

__all__ = ["Cell", "DEFAULT_EVADER", "DEFAULT_FILTER", "FILTER_ASSUMES", "Field",
           "HELD_OUT_SEED_MIN", "NOISE_STAGES", "SCHEMA", "SEEDINGS", "STUDY_TASK_KWARGS",
           "Study", "StudyError", "TASKS", "Unit", "check_evader_kwargs",
           "check_pursuer_kwargs", "check_task_kwargs", "digest", "game_seed", "held_out_seed",
           "load", "locate", "merged_kwargs", "parse", "seed_entropy", "table1_seeds",
           "training_seed"]


class StudyError(ValueError):
    """A study file that cannot be run: the message names the file, line, key and what is
    allowed, one line per mistake (all of them: `errors`)."""

    def __init__(self, errors):
        self.errors = [errors] if isinstance(errors, str) else list(errors)
        super().__init__("\n".join(self.errors))


class _Mistake(Exception):
    """One mistake found and recorded; the reader goes on with the next key."""


class _Reader:
    """Reads a study's tables, recording every mistake (`errors`, in the file's line order
    when reported) and going on with the next key."""

    def __init__(self, path, text):
        self.path, self.text = path, text
        self.errors = []

    def fail(self, table, key, message, line=None):
        line = locate(self.text, table, key) if line is None else line
        where = f"{self.path}:{line}" if line else str(self.path)
        name = (f"[{table}] {key}" if table else key) if key else (f"[{table}]" if table else
                                                                   "top level")
        self.errors.append((line or 0, len(self.errors), f"{where}: {name}: {message}"))
        raise _Mistake()

    def check(self, function, *args):
        """function(*args), or None where it records a mistake."""
        try:
            return function(*args)
        except _Mistake:
            return None

    def raise_errors(self):
        if self.errors:
            raise StudyError([text for _, _, text in sorted(self.errors)])

    def table(self, data, table, required=True):
        value = data.get(table)
        if value is None:
            if required:
                self.check(self.fail, "", None, f"missing table [{table}]")
            return {}
        if not isinstance(value, dict):
            self.check(self.fail, "", table, f"must be a table [{table}], got "
                                             f"{_type_name(value)}")
            return {}
        return value

    def fields(self, table, data, schema):
        """The table's values by key; a key with a mistake is left out (and recorded)."""
        for key in data:
            if key not in schema:
                self.check(self.fail, table, key,
                           f"unknown key; allowed keys: {', '.join(schema)}")
        out = {}
        for key, field in schema.items():
            if key not in data:
                if field.required:
                    self.check(self.fail, table, key, "missing (required)",
                               locate(self.text, table))
                    continue
                out[key] = field.default
                continue
            try:
                out[key] = self.value(table, key, data[key], field)
            except _Mistake:
                pass
        return out

    def value(self, table, key, value, field):
        if field.type is list:
            if not isinstance(value, list):
                self.fail(table, key, f"must be a list of {_type_word(field.element)}, "
                                      f"got {_type_name(value)}")
            if field.nonempty and not value:
                self.fail(table, key, "must not be empty")
            items = [self.scalar(table, key, item, field.element, field, index)
                     for index, item in enumerate(value)]
            if len(set(map(repr, items))) != len(items):
                self.fail(table, key, f"holds a value twice: {value!r}")
            return items
        return self.scalar(table, key, value, field.type, field)

    def scalar(self, table, key, value, kind, field, index=None):
        what = "" if index is None else f"{key}[{index}] "
        ok = (isinstance(value, bool) if kind is bool else
              isinstance(value, (int, float)) and not isinstance(value, bool) if kind is float else
              isinstance(value, int) and not isinstance(value, bool) if kind is int else
              isinstance(value, kind))
        if not ok:
            self.fail(table, key, f"{what}must be {_type_word(kind)}, got {_type_name(value)} "
                                  f"{value!r}")
        if kind is float:
            value = float(value)
            if not math.isfinite(value):
                self.fail(table, key, f"{what}must be finite, got {value!r}")
        if field.choices is not None and value not in field.choices:
            self.fail(table, key, f"{what}must be one of {', '.join(field.choices)}; "
                                  f"got {value!r}")
        if kind in (int, float) and not _in_range(value, field.low, field.high):
            self.fail(table, key, f"{what}must lie in [{field.low}, {field.high}], got "
                                  f"{value!r}")
        return value


def _in_range(value, low, high):
    return (low is None or value >= low) and (high is None or value <= high)


def _type_word(kind):
    return {float: "a number", int: "a whole number", str: "a string", bool: "true or false",
            list: "a list"}.get(kind, kind.__name__)


def _type_name(value):
    return {bool: "a boolean", int: "a whole number", float: "a number", str: "a string",
            list: "a list", dict: "a table"}.get(type(value), type(value).__name__)


def load(path):
    """Reads and validates the study file at `path`; gives a Study or raises StudyError."""
    path = pathlib.Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise StudyError(f"{path}: cannot read the study file: {error.strerror or error}") from None
    except UnicodeDecodeError:
        raise StudyError(f"{path}: not a UTF-8 text file") from None
    return parse(text, str(path))


def parse(text, path="<study>"):
    """Validates the TOML text of a study (path names it in messages); gives a Study, or
    raises StudyError naming every mistake found (one line each)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise StudyError(f"{path}: not valid TOML: {error}") from None
    reader = _Reader(path, text)
    for table in data:
        if table not in SCHEMA:
            if isinstance(data[table], dict):
                reader.check(reader.fail, table, None,
                             f"unknown table; allowed tables: {', '.join(SCHEMA)}")
            else:
                reader.check(reader.fail, "", table,
                             f"unknown key; allowed tables: {', '.join(SCHEMA)}")
    tables = {name: reader.table(data, name, required=name in REQUIRED_TABLES) for name in SCHEMA}
    noise_data = dict(tables["noise"])
    if isinstance(noise_data.get("vary"), str):        # one parameter, written without a list
        noise_data["vary"] = [noise_data["vary"]]
    stage_tables = {k: v for k, v in noise_data.items() if isinstance(v, dict)}
    for k in stage_tables:
        del noise_data[k]
    values = {name: reader.fields(name, noise_data if name == "noise" else tables[name],
                                  SCHEMA[name]) for name in SCHEMA if name not in FREE_TABLES}
    games, noise, grid = values["games"], values["noise"], values["grid"]

    angles = ()
    if games.get("task") == scenario.RANDOM_TASK:
        if "start_angles" in tables["games"]:
            reader.check(reader.fail, "games", "start_angles", "not allowed with task = "
                         "\"random\": the random task draws its start poses")
    elif games.get("start_angles", None) is None and "start_angles" not in tables["games"]:
        if "task" in games:
            reader.check(reader.fail, "games", "start_angles", "missing (required for task = "
                         f"{games['task']!r})", locate(text, "games"))
    else:
        angles = tuple(games.get("start_angles") or ())
    if games.get("seeding") == "angle_index" and games.get("chains_per_cell", 1) != 1:
        reader.check(reader.fail, "games", "seeding", "\"angle_index\" seeds one chain a cell; "
                     "set chains_per_cell = 1 or seeding = \"start\"")

    stages = reader.check(_stages, reader, stage_tables) or ()
    vary = reader.check(_vary, reader, noise.get("vary", []), stages) or ()
    levels = reader.check(_levels, reader, noise, vary, "levels" in noise_data) or (0.0,)
    reader.check(_check_names, reader, grid)
    task_kwargs = reader.check(_task_kwargs, reader, tables["task_kwargs"]) or ()
    pursuer_kwargs = reader.check(_pursuer_kwargs, reader, tables["pursuer_kwargs"],
                                  grid.get("pursuers") or ()) or ()
    evader_kwargs = reader.check(_evader_kwargs, reader, tables["evader_kwargs"],
                                 grid.get("evaders") or ()) or ()
    reader.raise_errors()
    return Study(path=path, name=values["study"]["name"],
                 description=values["study"]["description"], seed=values["study"]["seed"],
                 task=games["task"], start_angles=angles,
                 games_per_chain=games["games_per_chain"],
                 chains_per_cell=games["chains_per_cell"], time_limit_s=games["time_limit_s"],
                 noise_stages=stages, vary=vary, levels=levels,
                 filter_assumes=noise["filter_assumes"], filters=tuple(grid["filters"]),
                 pursuers=tuple(grid["pursuers"]), horizons=tuple(grid["horizons"]),
                 identification=values["measure"]["identification"],
                 filter_measures=values["measure"]["filter"], seeding=games["seeding"],
                 task_kwargs=task_kwargs, pursuer_kwargs=pursuer_kwargs,
                 evaders=tuple(grid["evaders"]), evader_kwargs=evader_kwargs)



def _stages(reader, stage_tables):
    stages = []
    for stage, params in stage_tables.items():
        table = f"noise.{stage}"
        if stage not in NOISE_STAGES:
            reader.check(reader.fail, table, None, f"unknown noise stage {stage!r}; allowed "
                         f"stages: {', '.join(NOISE_STAGES)}")
            continue
        spec = NOISE_STAGES[stage]
        schema = {name: Field(kind, required=(stage, name) not in OPTIONAL_STAGE_PARAMS,
                              default=OPTIONAL_STAGE_PARAMS.get((stage, name)), low=low, high=high)
                  for name, (kind, low, high, _) in spec.items()}
        values = reader.fields(table, params, schema)
        if set(values) == set(schema):
            stages.append((stage, tuple(sorted(values.items()))))
    return tuple(stages)


def _vary(reader, vary, stages):
    present = {stage for stage, _ in stages}
    out = []
    for name in vary:
        stage, _, param = name.partition(".")
        if stage not in NOISE_STAGES or param not in NOISE_STAGES[stage]:
            allowed = ", ".join(f"{s}.{p}" for s, ps in NOISE_STAGES.items() for p in ps)
            reader.fail("noise", "vary", f"unknown parameter {name!r}; allowed: {allowed}")
        if stage not in present:
            reader.fail("noise", "vary", f"{name!r} varies stage {stage!r}, which has no table "
                                         f"[noise.{stage}]")
        out.append((stage, param))
    return tuple(out)


def _levels(reader, noise, vary, written):
    """The levels; without a varied parameter, one level (0.0, written as '-'), no grid.
    written: whether the file writes levels (a bad value is reported where it is read)."""
    levels = noise.get("levels")
    if written and levels is None:
        return None
    if not vary:
        if levels is not None and not noise.get("vary"):
            reader.fail("noise", "levels", "levels need vary, the parameters they set (without "
                                           "vary the study has one level, no noise grid)")
        return None if noise.get("vary") else (0.0,)
    if levels is None:
        reader.fail("noise", "levels", "missing (required with vary)", locate(reader.text,
                                                                                "noise"))
    if not levels:
        reader.fail("noise", "levels", "must not be empty")
    for level in levels:
        for stage, param in vary:
            kind, low, high, unit = NOISE_STAGES[stage][param]
            if kind is int and not float(level).is_integer():
                reader.fail("noise", "levels", f"{stage}.{param} takes whole numbers "
                                               f"({unit}), got {level!r}")
            if not low <= level <= high:
                reader.fail("noise", "levels", f"level {level!r} is out of range for "
                                               f"{stage}.{param}: [{low}, {high}] {unit}")
    return tuple(float(level) for level in levels)


def _check_names(reader, grid):
    from estimation import filters
    from pursuit_mj import pursuers

    allowed_filters = tuple(name for name in filters.NAMES if name != "ball") + (DEFAULT_FILTER,)
    for name in grid.get("filters") or ():
        if name not in allowed_filters:
            reader.check(reader.fail, "grid", "filters", f"unknown filter {name!r}; allowed: "
                         f"{', '.join(allowed_filters)}")
    for name in grid.get("pursuers") or ():
        if name not in pursuers.NAMES:
            reader.check(reader.fail, "grid", "pursuers", f"unknown pursuer {name!r}; allowed: "
                         f"{', '.join(pursuers.NAMES) or '(none installed)'}")
    from pursuit_mj import evaders
    for name in grid.get("evaders") or ():
        if name not in evaders.NAMES:
            reader.check(reader.fail, "grid", "evaders", f"unknown evader {name!r}; allowed: "
                         f"{', '.join(evaders.NAMES)}")


def _task_kwargs(reader, table):
    try:
        check_task_kwargs(table)
    except ValueError as error:
        reader.fail("task_kwargs", next(iter(table), None), str(error))
    return tuple(sorted(table.items()))


def _split_kwargs(reader, table, key, grid, what):
    """(common, own) of a `[key]` table: the keyword arguments for every name of the grid, and
    the sub-tables `[key.NAME]` for one of them; a sub-table for a name outside the grid is a
    mistake (`what`: "pursuer" or "evader")."""
    common = {k: v for k, v in table.items() if not isinstance(v, dict)}
    own = {k: v for k, v in table.items() if isinstance(v, dict)}
    for name in own:
        if name not in grid:
            reader.check(reader.fail, f"{key}.{name}", None,
                         f"{name!r} is not {'an' if what[0] in 'aeiou' else 'a'} {what} of the "
                         f"grid ({', '.join(grid)})")
    return common, own


def _kwargs_items(common, own):
    """The kwargs as stored in a cell's identity: (("", common items), (name, own items), ...)."""
    return ((("", tuple(sorted(common.items()))),) if common else ()) + tuple(
        (name, tuple(sorted(items.items()))) for name, items in own.items())


def _pursuer_kwargs(reader, table, grid_pursuers):
    from pursuit_mj import pursuers

    common, own = _split_kwargs(reader, table, "pursuer_kwargs", grid_pursuers, "pursuer")
    for name in grid_pursuers:
        if name not in pursuers.NAMES:
            continue
        kwargs = {**common, **own.get(name, {})}
        try:
            check_pursuer_kwargs(name, kwargs)
        except ValueError as error:
            table_name = f"pursuer_kwargs.{name}" if name in own else "pursuer_kwargs"
            reader.check(reader.fail, table_name, None, str(error))
    return _kwargs_items(common, own)


def _evader_kwargs(reader, table, grid_evaders):
    from pursuit_mj import evaders

    common, own = _split_kwargs(reader, table, "evader_kwargs", grid_evaders, "evader")
    for name in grid_evaders:
        if name not in evaders.NAMES or not (common or name in own):
            continue
        try:
            check_evader_kwargs(name, {**common, **own.get(name, {})})
        except ValueError as error:
            table_name = f"evader_kwargs.{name}" if name in own else "evader_kwargs"
            reader.check(reader.fail, table_name, None, str(error))
    return _kwargs_items(common, own)
