"""`pursuit-mj noise-study STUDY.toml --out DIR [--workers N] [--backend local|ray]`.

Runs what the study's database in DIR lacks (all of it the first time; after an interruption,
only the missing chains), then writes the report and any exports. `main` is what the console
script calls; `run_study` the same for programs, with a pluggable `games`.
"""

import dataclasses
import os
import pathlib
import sys
import time

from pursuit_mj.experiments.study import store

EXPORTS = ("csv", "parquet")
DESCRIPTION = ("Play a noise study: the grid of games a TOML file describes, stored game by game "
               "in DIR/study.sqlite (a run stopped at any point resumes where it was), then "
               "report it (DIR/report.md and plots).")
BACKENDS = ("local", "ray")       # backends.NAMES, kept here so that --help imports no game


@dataclasses.dataclass
class StudyRun:
    """What a run did: games played now, games stored in all, failed games stored, the wall
    time of this run (s), the report's summary, and notes (e.g. a database moved aside)."""
    played: int
    stored: int
    failed: int
    wall_s: float
    summary: dict
    notes: list


def default_workers():
    """The worker count every sub-command defaults to: one per core of this machine."""
    return os.cpu_count() or 1


def _check_workers(workers):
    if workers is None:
        return default_workers()
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"--workers must be a whole number >= 1, got {workers!r}")
    return workers


def _check_exports(export):
    if export is None:
        return ()
    formats = (export,) if isinstance(export, str) else tuple(export)
    formats = tuple(f.strip() for part in formats for f in part.split(",") if f.strip())
    for name in formats:
        if name not in EXPORTS:
            raise ValueError(f"--export {name!r}: choose from {', '.join(EXPORTS)} "
                             "(comma-separated)")
    if "parquet" in formats and not store.parquet_available():
        # Said before the study runs, not after: nothing is played for an export that fails.
        raise store.StoreError(store.NO_PYARROW)
    return formats


def _progress(total, initial, enabled, label="noise-study"):
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit=" games", desc=label,
                disable=not enabled, dynamic_ncols=True, smoothing=0.1)


def run_study(study, out, workers=None, backend="local", force=False, address=None,
              progress=True, games=None, report=None, label="noise-study", runner=None,
              lockstep_rows=None):
    """Runs the study (a config.Study) into `out` and writes its report; gives a StudyRun.
    games: what plays a unit (games.Games(), the real game, by default); report: what writes
    the report, report(study, store, out) -> summary with a "failed" list (the noise study's
    `report.write` by default); label: the progress bar's; runner: a backend started before
    (`backends.make(...).start()`), which the run uses and leaves running, so that several
    studies share one pool (then backend, workers, address and games are the runner's);
    lockstep_rows: games a worker plays in lockstep (`backends.LOCKSTEP_ROWS` where None; 1:
    one at a time; the results depend on it not at all)."""
    out = pathlib.Path(out)
    workers = _check_workers(workers)
    if backend not in BACKENDS:
        raise ValueError(f"--backend {backend!r}: choose one of {', '.join(BACKENDS)}")
    started = time.perf_counter()
    with store.lock(out):
        return _run_locked(study, out, workers, backend, force, address, progress, games,
                           started, report, label, runner, lockstep_rows)


def _run_locked(study, out, workers, backend, force, address, progress, games, started,
                write_report, label, runner=None, lockstep_rows=None):
    from pursuit_mj.experiments.study import backends, provenance, report

    database, note = store.Store.open(out, study, force=force)
    notes = [note] if note else []
    units = database.missing_units(study.units())
    played_by, code = database.code_digest(), provenance.code_digest()
    if played_by != code:
        if units and played_by is not None:
            database.close()
            if not force:
                raise store.StoreError(
                    f"{database.path} holds games played by other code (digest {played_by}; "
                    f"this code is {code}: a game's source file, a model or a library version "
                    "changed); resuming would mix the two. Choose another --out, or pass "
                    "--force to move them aside and start anew")
            database, note = store.Store.open(out, study, replace=True)
            notes.append(note)
            units = database.missing_units(study.units())
        else:
            notes.append(f"the stored games were played by code {played_by or 'of unknown digest'}"
                         f"; this code is {code}" + ("" if units else
                                                    " (nothing to play: the report is theirs)"))
    played = 0
    with database:
        if units:
            if runner is None:
                runner = backends.make(backend, workers, address=address, games=games,
                                       lockstep_rows=lockstep_rows)
            run_id = database.start_run(runner.name, runner.workers)
            bar = _progress(study.total_games, database.count(), progress, label)
            try:
                for _, rows, timings, kept in runner.run(units, code_digest=code):
                    added = database.write_unit(rows, timings, run_id, kept)
                    played += added
                    bar.update(added)
            finally:
                bar.close()
                database.finish_run(run_id, played)
        summary = (write_report or report.write)(study, database, out)
        stored = database.count()
    return StudyRun(played, stored, len(summary["failed"]), time.perf_counter() - started,
                    summary, notes)


def write_exports(out, formats):
    """Writes DIR/games.csv and/or DIR/games.parquet from the database in `out`."""
    path = pathlib.Path(out) / store.FILENAME
    store.check(path)
    with store.Store(path) as database:
        for name in formats:
            if name == "csv":
                database.export_csv(pathlib.Path(out) / "games.csv")
            else:
                database.export_parquet(pathlib.Path(out) / "games.parquet")


def main(study_path, out, workers=None, backend="local", force=False, export=None,
         address=None, progress=True, lockstep_rows=None):
    """The `noise-study` command. Gives the exit status: 0 when every game played, 1 when some
    failed (listed in the report and on stderr). Bad input raises ValueError (config.StudyError)
    or RuntimeError (store.StoreError) with a one-line message, before anything stored is
    touched."""
    from pursuit_mj.experiments.study import config

    formats = _check_exports(export)
    study = config.load(study_path)
    result = run_study(study, out, workers=workers, backend=backend, force=force,
                       address=address, progress=progress, lockstep_rows=lockstep_rows)
    for note in result.notes:
        print(f"noise-study: {note}", file=sys.stderr)
    write_exports(out, formats)
    out = pathlib.Path(out)
    print(f"noise-study {study.name}: {result.played} games played now, {result.stored} of "
          f"{study.total_games} stored in {out / store.FILENAME} ({result.wall_s:.1f} s); "
          f"report {out / 'report.md'}" + "".join(
              f"; {out / ('games.' + f)}" for f in formats))
    if result.failed:
        print(f"noise-study: {result.failed} game(s) failed; first: "
              f"{result.summary['failed'][0]['error']} (all listed in {out / 'report.md'})",
              file=sys.stderr)
        return 1
    return 0
