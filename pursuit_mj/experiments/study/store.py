"""A study's SQLite database (`DIR/study.sqlite`): one row per game, keyed by its cell and seed.

Tables:
- `meta` (key, value): schema version, the study's digest and description, and the digest of
  the code that plays its games (`provenance`: a study is never resumed by other code);
- `cells` (cell_id, key_json): what each cell is;
- `games`: one row per game (GAME_COLUMNS), primary key (cell_id, seed), unique (cell_id,
  chain, game); nothing in it depends on the machine, the backend or the clock;
- `timings` (cell_id, chain, game, wall_s, finished_unix, run_id): the wall clock, kept apart;
- `runs` (run_id, started_unix, finished_unix, backend, workers, games): each invocation;
- `kept` (cell_id, chain, game, kind, value): what a report keeps beside the rows: a game's
  trajectory (kind "trajectory", npz bytes), a chain's learned preferences (kind
  "preferences", game -1, the table as text) or, in a team game, the pursuer its foul or
  capture concerns (kind "concerns", the name as text), written in the chain's transaction.

`meta` holds the digest of the code (`code_digest`) and, in plain text, the versions of the
libraries and Python that played the games (`libraries_json`).

A chain's rows are written in one transaction (with synchronous=FULL in WAL mode), so a study
killed at any moment holds whole chains only, and a resumed run plays just the chains that are
missing. The database is created under a temporary name and renamed once its schema is in.
A file that is not this schema's SQLite database is refused and never written to. One run at a
time may use a directory (`lock`: an advisory lock on `DIR/study.lock`, which the system
releases when its process ends, however it ends); the lock file is removed when the run ends.
"""

import contextlib
import csv
import datetime
import fcntl
import io
import json
import os
import pathlib
import sqlite3
import time

from pursuit_mj.experiments.study import provenance

# 2: Table 1's measures, identification against E's motion; 3: the evader of each game.
SCHEMA_VERSION = 3
FILENAME = "study.sqlite"
LOCK_FILENAME = "study.lock"
_MAGIC = b"SQLite format 3\x00"

# (column, SQL type) of the games table, in export order.
GAME_COLUMNS = (
    ("cell_id", "TEXT NOT NULL"), ("chain", "INTEGER NOT NULL"), ("game", "INTEGER NOT NULL"),
    ("seed", "INTEGER NOT NULL"), ("task", "TEXT NOT NULL"), ("start_angle_rad", "REAL"),
    ("noise_level", "REAL NOT NULL"), ("filter", "TEXT NOT NULL"), ("pursuer", "TEXT NOT NULL"),
    ("horizon", "INTEGER"), ("evader", "TEXT NOT NULL"), ("status", "TEXT NOT NULL"),
    ("error", "TEXT"),
    ("outcome", "TEXT"), ("pursuer_won", "INTEGER"), ("duration_s", "REAL"),
    ("cycles", "INTEGER"), ("ident_cycles", "INTEGER"), ("ident_correct", "INTEGER"),
    ("ident_command_correct", "INTEGER"), ("ident_free_cycles", "INTEGER"),
    ("ident_free_correct", "INTEGER"), ("ident_free_command_correct", "INTEGER"),
    ("est_cycles", "INTEGER"), ("sq_err_xy", "REAL"), ("sq_err_theta", "REAL"),
    ("sq_err_v", "REAL"), ("sq_err_omega", "REAL"), ("nees_cycles", "INTEGER"),
    ("nees_sum", "REAL"), ("nees_inside", "INTEGER"), ("contact_cycles", "INTEGER"),
    ("body_as_commanded", "INTEGER"), ("missing_keys", "TEXT"))
COLUMN_NAMES = tuple(name for name, _ in GAME_COLUMNS)
ORDER = "noise_level, filter, evader, pursuer, horizon, start_angle_rad, chain, game"

_SCHEMA = f"""
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE cells (cell_id TEXT PRIMARY KEY, key_json TEXT NOT NULL);
CREATE TABLE games ({", ".join(f"{n} {t}" for n, t in GAME_COLUMNS)},
    PRIMARY KEY (cell_id, seed), UNIQUE (cell_id, chain, game),
    CHECK (status IN ('ok', 'failed')));
CREATE TABLE timings (cell_id TEXT NOT NULL, chain INTEGER NOT NULL, game INTEGER NOT NULL,
    wall_s REAL NOT NULL, finished_unix REAL NOT NULL, run_id INTEGER NOT NULL,
    PRIMARY KEY (cell_id, chain, game));
CREATE TABLE runs (run_id INTEGER PRIMARY KEY, started_unix REAL NOT NULL, finished_unix REAL,
    backend TEXT NOT NULL, workers INTEGER NOT NULL, games INTEGER NOT NULL DEFAULT 0);
CREATE TABLE kept (cell_id TEXT NOT NULL, chain INTEGER NOT NULL, game INTEGER NOT NULL,
    kind TEXT NOT NULL, value BLOB NOT NULL, PRIMARY KEY (cell_id, chain, game, kind));
"""
_TABLES = {"meta", "cells", "games", "timings", "runs", "kept"}



class StoreError(RuntimeError):
    """The database cannot be used: corrupt, another study's, or not writable."""


class _OtherSchema(StoreError):
    """An intact pursuit-mj study database of another schema version: --force moves it
    aside."""


@contextlib.contextmanager
def lock(out):
    """Holds the directory's run lock for the block; raises StoreError if another process
    holds it."""
    out = pathlib.Path(out)
    path = out / LOCK_FILENAME
    while True:
        try:
            out.mkdir(parents=True, exist_ok=True)
            handle = open(path, "a+")
        except OSError as error:
            raise StoreError(f"cannot use --out {out}: {error.strerror or error}") from None
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.seek(0)
            holder = handle.read().strip() or "another process"
            handle.close()
            raise StoreError(f"{out} is in use by another run ({holder}); wait for it to "
                             "finish or stop it first") from None
        # A run that just ended removed the file we opened: lock the one now at the path.
        try:
            same = os.path.samestat(os.fstat(handle.fileno()), os.stat(path))
        except FileNotFoundError:
            same = False
        if same:
            break
        handle.close()
    try:
        handle.seek(0)
        handle.truncate()
        handle.write(f"pid {os.getpid()}\n")
        handle.flush()
        yield
    finally:
        try:
            os.unlink(path)         # still locked: no other run holds this file
        except OSError:
            pass
        handle.close()


def _connect(path):
    connection = sqlite3.connect(path, isolation_level=None, timeout=30.0)
    connection.execute("PRAGMA synchronous=FULL")
    return connection


def check(path):
    """Raises StoreError unless `path` is an intact database of this schema; gives its meta."""
    path = pathlib.Path(path)
    try:
        with open(path, "rb") as file:
            magic = file.read(len(_MAGIC))
    except OSError as error:
        raise StoreError(f"{path}: cannot read the database: {error.strerror}") from None
    if magic != _MAGIC:
        raise StoreError(f"{path} is not an SQLite database (corrupt?); refusing to use or "
                         "overwrite it: move it away or choose another --out")
    try:
        connection = sqlite3.connect(path, isolation_level=None)
        try:
            verdict = connection.execute("PRAGMA quick_check").fetchone()[0]
            tables = {r[0] for r in connection.execute(
                "SELECT name FROM sqlite_master WHERE type = 'table'")}
            meta = dict(connection.execute("SELECT key, value FROM meta")) if (
                "meta" in tables) else {}
        finally:
            connection.close()
    except sqlite3.DatabaseError as error:
        raise StoreError(f"{path} is corrupt ({error}); refusing to use or overwrite it: move "
                         "it away or choose another --out") from None
    if verdict != "ok":
        raise StoreError(f"{path} is corrupt (integrity check: {verdict}); refusing to use or "
                         "overwrite it")
    if meta.get("study_digest") and meta.get("schema_version") != str(SCHEMA_VERSION):
        raise _OtherSchema(f"{path} is a study database of schema {meta.get('schema_version')}"
                           f", this code writes schema {SCHEMA_VERSION}; choose another --out, "
                           "or pass --force to move it aside and start anew")
    if not _TABLES <= tables or meta.get("schema_version") != str(SCHEMA_VERSION):
        raise StoreError(f"{path} is not a pursuit-mj study database of schema "
                         f"{SCHEMA_VERSION} (tables {sorted(tables)}); refusing to use or "
                         "overwrite it")
    return meta


def _create(path, study):
    """Creates the database at `path` for `study`: schema and meta in a temporary file, then
    renamed into place."""
    temporary = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    if temporary.exists():
        temporary.unlink()
    connection = sqlite3.connect(temporary, isolation_level=None)
    try:
        connection.executescript(_SCHEMA)
        connection.execute("BEGIN")
        connection.executemany("INSERT INTO meta VALUES (?, ?)", [
            ("schema_version", str(SCHEMA_VERSION)), ("study_digest", study.digest()),
            ("study_name", study.name), ("study_json", json.dumps(study.describe())),
            ("created_unix", repr(time.time())), ("code_digest", provenance.code_digest()),
            ("libraries_json", json.dumps(provenance.library_versions()))])
        connection.executemany("INSERT INTO meta VALUES (?, ?)", [
            ("libraries", provenance.libraries_text())])
        connection.executemany("INSERT INTO cells VALUES (?, ?)", [
            (cell.cell_id, json.dumps(cell.key(), sort_keys=True)) for cell in study.cells()])
        connection.execute("COMMIT")
    finally:
        connection.close()
    os.replace(temporary, path)


class Store:
    """The open database of one study in `out`; the parent process is its only writer."""

    def __init__(self, path):
        self.path = pathlib.Path(path)
        self.connection = _connect(self.path)
        self.connection.execute("PRAGMA journal_mode=WAL")

    @classmethod
    def open(cls, out, study, force=False, replace=False):
        """The study's database in `out`, created if absent. One holding another study is
        refused unless `force`, which moves it aside (`study.sqlite.replaced-<time>`) and starts
        anew (`replace` moves aside even one of this study); a corrupt one is always refused.
        Gives (store, note) with note saying what was done, or None."""
        out = pathlib.Path(out)
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise StoreError(f"cannot create --out {out}: {error.strerror}") from None
        if not os.access(out, os.W_OK):
            raise StoreError(f"--out {out} is not writable")
        path, note = out / FILENAME, None
        if path.exists():
            try:
                meta = check(path)
            except _OtherSchema:
                if not force:
                    raise
                meta = {"study_digest": None, "study_name": "of another schema"}
            if replace or meta.get("study_digest") != study.digest():
                if not (force or replace):
                    raise StoreError(
                        f"{path} holds the results of another study ({meta.get('study_name')!r}"
                        f", a different grid or seed); choose another --out, or pass --force to "
                        "move them aside and start anew")
                aside = path.with_name(f"{FILENAME}.replaced-"
                                       f"{datetime.datetime.now():%Y%m%d-%H%M%S}")
                _checkpoint(path)
                os.replace(path, aside)
                note = f"moved the database of study {meta.get('study_name')!r} to {aside}"
        if not path.exists():
            _create(path, study)
        return cls(path), note

    def close(self):
        self.connection.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # Reading ---------------------------------------------------------------------------------

    def meta(self):
        return dict(self.connection.execute("SELECT key, value FROM meta"))

    def code_digest(self):
        """The `provenance.code_digest` of the code that created this database (None for one
        made before the digest was recorded)."""
        return self.meta().get("code_digest")

    def chain_counts(self):
        """{(cell_id, chain): games stored}."""
        return {(c, k): n for c, k, n in self.connection.execute(
            "SELECT cell_id, chain, COUNT(*) FROM games GROUP BY cell_id, chain")}

    def libraries(self):
        """{library: version} of the libraries and Python that created this database."""
        return json.loads(self.meta().get("libraries_json", "{}"))

    def kept_keys(self):
        """{(cell_id, chain, game, kind)} of what the `kept` table holds."""
        return set(self.connection.execute("SELECT cell_id, chain, game, kind FROM kept"))

    def kept(self, cell_id, chain, game, kind):
        """A kept value (bytes or text), or None."""
        row = self.connection.execute(
            "SELECT value FROM kept WHERE cell_id = ? AND chain = ? AND game = ? AND kind = ?",
            (cell_id, chain, game, kind)).fetchone()
        return None if row is None else row[0]

    def concerns(self, cell_id, chain):
        """{game: the pursuer its foul or capture concerns} of a team chain's games."""
        return dict(self.connection.execute(
            "SELECT game, value FROM kept WHERE cell_id = ? AND chain = ? AND kind = 'concerns'",
            (cell_id, chain)))

    def missing_units(self, units):
        """The units whose chain is not wholly stored, or whose kept trajectories or
        preferences are not (a report asking for other games than a run before kept), in the
        order given. The chain's games that are stored come out the same when it is replayed."""
        counts, kept = self.chain_counts(), self.kept_keys()
        failed = {(c, k) for c, k in self.connection.execute(
            "SELECT DISTINCT cell_id, chain FROM games WHERE status != 'ok'")}

        def whole(u):
            key = (u.cell.cell_id, u.chain)
            if counts.get(key, 0) < u.games:
                return False
            if key in failed:           # what a failed game would keep is not there to keep
                return True
            return (all((*key, g, "trajectory") in kept for g in u.keep_games)
                    and (not u.keep_preferences or (*key, -1, "preferences") in kept))
        return [u for u in units if not whole(u)]

    def rows(self, where="1", params=()):
        """The games' rows as dicts, in the study's order."""
        cursor = self.connection.execute(
            f"SELECT {', '.join(COLUMN_NAMES)} FROM games WHERE {where} ORDER BY {ORDER}", params)
        return [dict(zip(COLUMN_NAMES, values)) for values in cursor]

    def count(self):
        return self.connection.execute("SELECT COUNT(*) FROM games").fetchone()[0]

    def runs(self):
        cursor = self.connection.execute("SELECT run_id, started_unix, finished_unix, backend, "
                                         "workers, games FROM runs ORDER BY run_id")
        names = ("run_id", "started_unix", "finished_unix", "backend", "workers", "games")
        return [dict(zip(names, values)) for values in cursor]

    # Writing ---------------------------------------------------------------------------------

    def start_run(self, backend, workers):
        cursor = self.connection.execute(
            "INSERT INTO runs (started_unix, backend, workers) VALUES (?, ?, ?)",
            (time.time(), backend, workers))
        return cursor.lastrowid

    def finish_run(self, run_id, games):
        self.connection.execute("UPDATE runs SET finished_unix = ?, games = ? WHERE run_id = ?",
                                (time.time(), games, run_id))

    def write_unit(self, rows, timings, run_id, kept=None):
        """Stores one chain's rows and timings, and what it keeps (games.play_unit's `kept`),
        in one transaction, leaving out games already stored (a chain found partly stored is
        replayed whole, and its games come out the same); gives how many rows were added."""
        connection = self.connection
        connection.execute("BEGIN IMMEDIATE")
        try:
            if rows and kept:
                cell_id, chain = rows[0]["cell_id"], rows[0]["chain"]
                values = [(cell_id, chain, game, "trajectory", data)
                          for game, data in kept.get("trajectories", {}).items()]
                if kept.get("preferences") is not None:
                    values.append((cell_id, chain, -1, "preferences", kept["preferences"]))
                values += [(cell_id, chain, game, "concerns", name)
                           for game, name in kept.get("concerns", {}).items()]
                connection.executemany("INSERT OR REPLACE INTO kept VALUES (?, ?, ?, ?, ?)",
                                       values)
            added = 0
            finished = time.time()
            for row, timing in zip(rows, timings):
                present = connection.execute(
                    "SELECT 1 FROM games WHERE cell_id = ? AND chain = ? AND game = ?",
                    (row["cell_id"], row["chain"], row["game"])).fetchone()
                if present:
                    continue
                connection.execute(
                    f"INSERT INTO games ({', '.join(COLUMN_NAMES)}) VALUES "
                    f"({', '.join('?' * len(COLUMN_NAMES))})",
                    [row[name] for name in COLUMN_NAMES])
                connection.execute(
                    "INSERT OR REPLACE INTO timings VALUES (?, ?, ?, ?, ?, ?)",
                    (timing["cell_id"], timing["chain"], timing["game"],
                     float(timing["wall_s"]), finished, run_id))
                added += 1
            connection.execute("COMMIT")
        except BaseException:
            connection.execute("ROLLBACK")
            raise
        return added

    # Export ----------------------------------------------------------------------------------

    def export_csv(self, path):
        """Writes the games table to `path` as CSV (header, the study's order), atomically."""
        from pursuit_mj import atomic

        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(COLUMN_NAMES)
        for row in self.rows():
            # str of a float is its shortest repr: it reads back to the same double.
            writer.writerow(["" if row[name] is None else row[name] for name in COLUMN_NAMES])
        atomic.write_text(path, buffer.getvalue())

    def export_parquet(self, path):
        """Writes the games table to `path` as Parquet; needs pyarrow (raises StoreError
        saying so where it is not installed)."""
        if not parquet_available():
            raise StoreError(NO_PYARROW)
        import pyarrow
        import pyarrow.parquet

        from pursuit_mj import atomic

        rows = self.rows()
        types = {"INTEGER": pyarrow.int64(), "REAL": pyarrow.float64(), "TEXT": pyarrow.string()}
        schema = pyarrow.schema([(name, types[sql.split()[0]]) for name, sql in GAME_COLUMNS])
        table = pyarrow.Table.from_pylist(rows, schema=schema)
        atomic.save(path, lambda file: pyarrow.parquet.write_table(table, file))


NO_PYARROW = ("--export parquet needs pyarrow, which is not installed here (pip install "
              "pyarrow); --export csv works without it")


def parquet_available():
    """Whether pyarrow (for the Parquet export) can be imported here."""
    import importlib.util

    return importlib.util.find_spec("pyarrow") is not None


def _checkpoint(path):
    """Folds the write-ahead log into the file, so that the file alone holds everything."""
    connection = sqlite3.connect(path, isolation_level=None)
    try:
        connection.execute("PRAGMA wal_checkpoint(TRUNCATE)")
    finally:
        connection.close()
