"""Where a study's units of work run: `local` (a process pool over the cores, the default) or
`ray` (a Ray cluster: joined at an address, or started on this machine).

    for unit, rows, timings, kept in backend.run(units):   # in the order the units finish
        store.write_unit(rows, timings, run_id, kept)       # the parent is the only writer

Each unit is played whole by one worker, which sends its rows back; the results do not depend
on the backend, the number of workers, the order of play or the lockstep. A worker takes a
group of units and plays them in lockstep (`games.play_units`: up to `lockstep_rows` games at a
time, their physics in one batch call a cycle); lockstep_rows=1 plays one game at a time. A worker
process that dies (a crash in native code, the out-of-memory killer) fails only the chain it
was playing: that chain's games are stored as failed with the reason and the rest go on.

`run(units, code_digest=...)` has each worker check, before it plays, that its own code
(`provenance.code_digest()`, worked out where it runs: on a cluster, each node's installed
copy) is the code the study's games were played by. A worker with other code plays nothing and
the run stops with OtherCodeError: the chains finished by then are kept, the rest are left to
a resumed run, and no game of other code is ever stored beside the study's.
"""

import concurrent.futures
import multiprocessing
import os
from concurrent.futures.process import BrokenProcessPool

from pursuit_mj.experiments.study import games as games_mod

NAMES = ("local", "ray")          # command.BACKENDS repeats them
LOCKSTEP_ROWS = 16                # games a worker plays in lockstep, by default
_DIED = ("the worker process died while playing this chain (a crash in native code or a "
         "signal); replayed alone, it died again")


class OtherCodeError(RuntimeError):
    """A worker runs other code than the study's (another digest); nothing it would play is
    stored."""


def _play(unit, games, code_digest=None):
    return _play_group([unit], games, code_digest, 1)[0]


def _play_group(units, games, code_digest=None, lockstep_rows=1):
    """Each unit's (rows, timings, kept), in the units' order."""
    if code_digest is not None:
        from pursuit_mj.experiments.study import provenance

        own = provenance.code_digest()
        if own != code_digest:
            raise OtherCodeError(
                f"a worker (pid {os.getpid()}) runs code {own}, the study's games are played by "
                f"code {code_digest}: install the same pursuit-mj sources, models and library "
                "versions on every node, then run the study again to play what is missing")
    return games_mod.play_units(units, games, rows=lockstep_rows)


def _groups(units, workers, lockstep_rows):
    """The units in groups of at most `lockstep_rows`, and at least two groups a worker where
    there are units enough (a worker waits for no one, and a group that fails takes little
    with it)."""
    size = max(1, min(lockstep_rows, -(-len(units) // (2 * workers))))
    return [units[i:i + size] for i in range(0, len(units), size)]


def _check_rows(lockstep_rows):
    from pursuit_mj.game import lockstep
    return lockstep.check_rows(lockstep_rows, "lockstep_rows")


def _failed(unit, error):
    """(rows, timings, kept) marking every game of the unit as failed with `error`."""
    rows = games_mod.failed_rows(unit, error)
    return rows, [{"cell_id": r["cell_id"], "chain": r["chain"], "game": r["game"],
                   "wall_s": 0.0} for r in rows], None


def _warm(_):
    """Imports what a game needs, so that a timed run does not count the workers' start-up."""
    from pursuit_mj import pursuers, suite  # noqa: F401
    from pursuit_mj.game import play  # noqa: F401
    return os.getpid()


def make(name, workers, address=None, games=None, lockstep_rows=None):
    """The backend called `name` (one of NAMES) with `workers` worker processes (for ray, the
    CPUs of a local cluster; a joined cluster uses its own); games: what plays a unit
    (games.Games() by default); lockstep_rows: games a worker plays in lockstep
    (LOCKSTEP_ROWS where None)."""
    lockstep_rows = LOCKSTEP_ROWS if lockstep_rows is None else lockstep_rows
    if name == "local":
        return LocalBackend(workers, games, lockstep_rows)
    if name == "ray":
        return RayBackend(workers, address, games, lockstep_rows)
    raise ValueError(f"unknown backend {name!r}; choose one of {', '.join(NAMES)}")


class LocalBackend:
    """A pool of `workers` processes from the forkserver context (MuJoCo and fork do not mix
    well). At most 2 x `workers` groups of units are in flight (one running and one waiting per
    worker, so that no worker waits for the parent), so that when a worker dies the suspects
    are few: their units are replayed one by one in a pool of their own to find the one that
    kills its worker."""

    name = "local"

    def __init__(self, workers, games=None, lockstep_rows=LOCKSTEP_ROWS):
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise ValueError(f"workers must be a whole number >= 1, got {workers!r}")
        self.workers = workers
        self.games = games_mod.Games() if games is None else games
        self.lockstep_rows = _check_rows(lockstep_rows)
        self._context = multiprocessing.get_context("forkserver")
        self._pool = None

    def _new_pool(self, workers):
        return concurrent.futures.ProcessPoolExecutor(workers, mp_context=self._context)

    def start(self):
        """Starts the pool and has every worker import the game (idempotent)."""
        if self._pool is None:
            self._pool = self._new_pool(self.workers)
            list(self._pool.map(_warm, range(self.workers)))
        return self

    def close(self):
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def run(self, units, code_digest=None):
        """Yields (unit, rows, timings, kept) for each unit, as they finish. A pool started before
        (`start`) stays up for the next run until `close`; one started here closes at the end.
        code_digest: the code the units must be played by (see the module's text)."""
        owned = self._pool is None
        pending = list(reversed(_groups(list(units), self.workers, self.lockstep_rows)))
        try:
            while pending:
                self.start()
                in_flight = {}
                try:
                    while pending or in_flight:
                        while pending and len(in_flight) < 2 * self.workers:
                            group = pending.pop()
                            in_flight[self._pool.submit(_play_group, group, self.games,
                                                        code_digest, self.lockstep_rows)] = group
                        done, _ = concurrent.futures.wait(
                            in_flight, return_when=concurrent.futures.FIRST_COMPLETED)
                        for future in done:
                            group = in_flight[future]
                            try:
                                results = future.result()
                            except (BrokenProcessPool, OtherCodeError):
                                raise
                            except Exception as error:  # noqa: BLE001 - e.g. unpicklable
                                results = [_failed(unit, f"{type(error).__name__}: {error}")
                                           for unit in group]
                            del in_flight[future]
                            for unit, result in zip(group, results):
                                yield (unit, *result)
                except BrokenProcessPool:
                    suspects = [unit for group in in_flight.values() for unit in group]
                    self._pool.shutdown(wait=True, cancel_futures=True)
                    self._pool = None
                    for unit in suspects:
                        yield (unit, *self._alone(unit, code_digest))
        finally:
            if owned:
                self.close()

    def _alone(self, unit, code_digest=None):
        """Plays one unit in a pool of its own; gives (rows, timings, kept), or failed rows if
        it kills its worker again."""
        pool = self._new_pool(1)
        try:
            return pool.submit(_play, unit, self.games, code_digest).result()
        except BrokenProcessPool:
            return _failed(unit, _DIED)
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


class RayBackend:
    """Ray tasks, one per group of units (num_cpus=1, no retries: a retry would replay the
    same chains).
    address (or the RAY_ADDRESS environment variable) joins an existing cluster; without one a
    local cluster of `workers` CPUs is started and shut down again. Needs the `cluster` extra
    (pip install .[cluster])."""

    name = "ray"

    def __init__(self, workers, address=None, games=None, lockstep_rows=LOCKSTEP_ROWS):
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise ValueError(f"workers must be a whole number >= 1, got {workers!r}")
        self.workers = workers
        self.lockstep_rows = _check_rows(lockstep_rows)
        self.address = address or os.environ.get("RAY_ADDRESS") or None
        self.games = games_mod.Games() if games is None else games
        self._started = False

    def start(self):
        try:
            import ray
        except ImportError:
            raise RuntimeError("the ray backend needs Ray: pip install '.[cluster]' (or "
                               "pip install ray); --backend local needs nothing more") from None
        if not ray.is_initialized():
            if self.address:
                ray.init(address=self.address, log_to_driver=False)
            else:
                ray.init(num_cpus=self.workers, include_dashboard=False, log_to_driver=False)
                self._started = True
        return self

    def close(self):
        if self._started:
            import ray
            ray.shutdown()
            self._started = False

    def run(self, units, code_digest=None):
        """Yields (unit, rows, timings, kept) for each unit, as they finish; code_digest: as
        LocalBackend.run's (each Ray worker checks its own node's code). A local cluster
        started before (`start`) stays up for the next run until `close`; one started here
        is shut down at the end."""
        import ray

        owned = not self._started
        self.start()
        try:
            task = ray.remote(num_cpus=1, max_retries=0)(_play_group)
            games = ray.put(self.games)
            workers = max(1, int(ray.cluster_resources().get("CPU", self.workers)))
            refs = {task.remote(group, games, code_digest, self.lockstep_rows): group
                    for group in _groups(list(units), workers, self.lockstep_rows)}
            while refs:
                done, _ = ray.wait(list(refs), num_returns=1)
                for ref in done:
                    group = refs.pop(ref)
                    try:
                        results = ray.get(ref)
                    except OtherCodeError as error:     # Ray raises the task's own class
                        for other in refs:
                            ray.cancel(other)
                        cause = getattr(error, "cause", None) or error      # without Ray's trace
                        raise OtherCodeError(str(cause).splitlines()[0]) from None
                    except ray.exceptions.RayError as error:
                        first = str(error).splitlines()[0] if str(error) else ""
                        results = [_failed(unit, f"the Ray task died: {type(error).__name__}: "
                                                 f"{first}") for unit in group]
                    for unit, result in zip(group, results):
                        yield (unit, *result)
        finally:
            if owned:
                self.close()
