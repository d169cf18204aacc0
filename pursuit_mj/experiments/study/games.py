"""Playing one unit of work: a chain of learning games of one cell, as database rows.

A game is a pure function of its cell and its seed: the task, its noise and E all draw from the
task's `random` (the seed), the pursuer and its filters are deterministic, and nothing reads
global random state. A chain plays `unit.games` games in a row with one pursuer object, so what
it learns carries from one game to the next; a chain is therefore played whole, in order, by
one worker, and gives the same rows wherever and whenever it runs.

A game that raises is recorded as failed (its error in the row) and the chain goes on with the
next game and the same pursuer. A chain plays in one environment (one compiled model), reseeded
for each game (`Intercept.seed`: as a new task with that seed would be).

    rows, timings, kept = play_unit(unit)          # the real game (pursuit_mj.game.play.run_game)
    rows, timings, kept = play_unit(unit, games=Games())

kept: what the unit asks the database to keep beside its rows, {"trajectories": {game:
npz bytes}, "preferences": the chain's learned table as text ("" for a pursuer that learns
nothing), or None where the unit does not keep it; "concerns": {game: the pursuer a team
game's foul or capture concerns (`GameResult.pursuer`)}, empty in the 1-v-1}.

`make_pursuer` is the one way every experiment builds a pursuer by name.
"""

import dataclasses
import io
import math
import time
import traceback

import numpy as np

from pursuit_mj.experiments.study import measures, schema
from pursuit_mj.game import scenario


def noise_model(stages):
    """The estimation.noise model of the stages ((stage, ((param, value), ...)), ...), in order;
    Exact() for none."""
    from estimation import noise

    models = []
    for stage, params in stages:
        p = dict(params)
        if stage == "gaussian_pose":
            models.append(noise.GaussianPose(p["sigma_xy"], p["sigma_theta"]))
        elif stage == "dropout":
            models.append(noise.Dropout(p["p"]))
        elif stage == "latency":
            models.append(noise.Latency(p["n_cycles"]))
        elif stage == "outliers":
            models.append(noise.Outliers(p["p"], p["jump_xy"], p.get("jump_theta", 0.0)))
        else:
            raise ValueError(f"unknown noise stage {stage!r}")
    if not models:
        return noise.Exact()
    return models[0] if len(models) == 1 else noise.compose(*models)


def latency_cycles(stages):
    """The total latency of the stages, in control cycles."""
    return sum(int(dict(params)["n_cycles"]) for stage, params in stages if stage == "latency")


class FilterFactory:
    """The evader filter a cell's pursuer runs: `cell.filter`, told `cell.assumed_noise`; each
    call gives a new one (the pursuer's observer makes one a game). Picklable, unlike a
    closure, so that a pursuer can travel to a worker."""

    def __init__(self, name, assumed_noise):
        self.name, self.assumed_noise = name, assumed_noise

    def __call__(self):
        from estimation import filters

        return filters.make(self.name, dt=scenario.CONTROL_PERIOD_S,
                            measurement_noise=noise_model(self.assumed_noise))


class BallFilterFactory:
    """The ball's filter, told the same noise as E's (the task gives the ball an independent
    copy of E's noise model)."""

    def __init__(self, assumed_noise):
        self.assumed_noise = assumed_noise

    def __call__(self):
        from estimation import filters

        return filters.make("ball", dt=scenario.CONTROL_PERIOD_S,
                            measurement_noise=noise_model(self.assumed_noise),
                            deceleration_mps2=scenario.BALL_DECELERATION_MPS2)


def make_pursuer(name, env=None, horizon=None, **kwargs):
    """A new pursuer called `name` (one of pursuers.NAMES): horizon (prediction steps k) goes
    to a predictive one only (None: its default), env (the environment it plays in) to the
    `oracle`, which reads the true state from it; kwargs to the pursuer's class."""
    from pursuit_mj import pursuers

    if name in pursuers.PREDICTIVE and horizon is not None:
        kwargs["horizon"] = horizon
    if name == "oracle":
        if env is None:
            raise ValueError("the oracle pursuer reads the true state from the environment it "
                             "plays in: give make_pursuer its env")
        kwargs["env"] = env
    return pursuers.make(name, **kwargs)


def duration_resolution(timestep_s):
    """The decimals that write a multiple of the physics step `timestep_s` (s) exactly: 3 for
    0.002 s. A duration summed step by step (2.299999999999973) is rounded to them."""
    for decimals in range(12):
        if abs(round(timestep_s, decimals) - timestep_s) < 1e-12:
            return decimals
    return 12


class Games:
    """How a study plays: `environment(cell)` builds a chain's environment, `pursuer(cell,
    env)` its pursuer, `play(cell, seed, pursuer, env)` one game (a
    pursuit_mj.game.play.GameResult: outcome, pursuer_won, duration s, and the trajectory, a
    dict of arrays with one row a control cycle). This one plays the real game; the backends
    take any picklable object with these three methods in its place."""

    def environment(self, cell):
        """The chain's environment: the cell's task, start, noise, time limit, evader (one
        object for the chain, so that an evader that counts its games, the switcher, sees the
        chain) and keyword arguments; each game reseeds it."""
        from pursuit_mj import evaders, suite

        task_kwargs = {**dict(cell.task_kwargs), "observation_noise": noise_model(cell.noise),
                       "time_limit_s": cell.time_limit_s,
                       "evader": evaders.make(cell.evader, **dict(cell.evader_kwargs))}
        if cell.start_angle_rad is not None:
            task_kwargs["start_angle"] = cell.start_angle_rad
        return suite.load("intercept", cell.task, task_kwargs=task_kwargs)

    def pursuer(self, cell, env):
        """A new pursuer for the cell's chain, running the cell's filter (the pursuer's own
        for "default")."""
        kwargs = dict(cell.pursuer_kwargs)
        if cell.filter != schema.DEFAULT_FILTER:
            kwargs.update(evader_filter=FilterFactory(cell.filter, cell.assumed_noise),
                          ball_filter=BallFilterFactory(cell.assumed_noise))
        return make_pursuer(cell.pursuer, env=env, horizon=cell.horizon, **kwargs)

    def play(self, cell, seed, pursuer, env):
        """One game of the cell with this seed; the pursuer keeps what it learns. Its duration
        is rounded to the physics step's resolution."""
        from pursuit_mj.game import play

        self.prepare(cell, seed, env)
        return self.finish(cell, play.run_game(env, pursuer), env)

    def prepare(self, cell, seed, env):
        """Sets `env` up for the game of this seed (`play`'s first half; lockstep play calls it
        before the game starts)."""
        env.task.seed(seed)

    def finish(self, cell, result, env):
        """The game's GameResult as `play` gives it: its duration rounded to the physics
        step's resolution (`play`'s second half)."""
        decimals = duration_resolution(env.physics.model.opt.timestep)
        return dataclasses.replace(result, duration=round(float(result.duration), decimals))


def plays_in_lockstep(games):
    """Whether `games` may be played in lockstep: it plays as `Games.play` does (prepare, the
    game, finish), so that a lockstep batch plays the same games. A subclass that overrides
    `play` is played one game at a time."""
    return isinstance(games, Games) and type(games).play is Games.play


def _error_text(error):
    frame = traceback.extract_tb(error.__traceback__)[-1:] if error.__traceback__ else []
    where = f" (at {frame[0].filename.rsplit('/', 1)[-1]}:{frame[0].lineno})" if frame else ""
    return f"{type(error).__name__}: {error}{where}"


def _row(unit, game, seed):
    cell = unit.cell
    row = {"cell_id": cell.cell_id, "chain": unit.chain, "game": game, "seed": seed,
           "task": cell.task, "start_angle_rad": cell.start_angle_rad,
           "noise_level": cell.noise_level, "filter": cell.filter, "pursuer": cell.pursuer,
           "horizon": cell.horizon, "evader": cell.evader, "status": "ok", "error": None,
           "outcome": None,
           "pursuer_won": None, "duration_s": None, "cycles": None, "missing_keys": None}
    row.update(dict.fromkeys(measures.COLUMNS + measures.BREAKDOWN_COLUMNS))
    return row


def failed_rows(unit, error, games=None):
    """Rows marking games of the unit as failed with `error` (all of them, or those listed)."""
    rows = []
    for game in (range(unit.games) if games is None else games):
        row = _row(unit, game, unit.seed(game))
        row.update(status="failed", error=error)
        rows.append(row)
    return rows


def trajectory_bytes(trajectory):
    """A game's trajectory (a dict of arrays) as the bytes of an .npz file."""
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **{key: np.asarray(value) for key, value in trajectory.items()})
    return buffer.getvalue()


def trajectory_arrays(data):
    """The trajectory (a dict of arrays) from trajectory_bytes' bytes."""
    with np.load(io.BytesIO(data)) as archive:
        return {key: archive[key] for key in archive.files}


def _timings(unit):
    return [{"cell_id": unit.cell.cell_id, "chain": unit.chain, "game": g, "wall_s": 0.0}
            for g in range(unit.games)]


def play_unit(unit, games=None):
    """Plays the unit's chain; gives (rows, timings, kept): one row per game (dict of store
    columns), one timing per game (cell_id, chain, game, wall_s), and what the unit keeps
    (the module's text)."""
    chain = _UnitChain(unit, Games() if games is None else games)
    if chain.started:
        while chain.next_game(prepare=False):
            try:
                result, error = chain.games.play(unit.cell, chain.seed, chain.pursuer,
                                                 chain.env), None
            except Exception as failure:  # noqa: BLE001 - one game's failure must not stop it
                result, error = None, failure
            chain.finished(result, error, finish=False)
    return chain.outcome()


def play_units(units, games=None, rows=16):
    """Plays the units' chains, up to `rows` games at a time in lockstep
    (`pursuit_mj.game.lockstep`) where `games` allows it (`plays_in_lockstep`), one at a time
    otherwise; gives each unit's (rows, timings, kept) as `play_unit` does, in the units'
    order, the same to the last bit. Chains of different scenes (a team's beside a lone
    pursuer's) play in separate batches. A game's wall_s is then the wall time from its start
    to its end, which it shares with the rows beside it."""
    from pursuit_mj.game import lockstep
    from pursuit_mj.world import batch

    games = Games() if games is None else games
    lockstep.check_rows(rows)
    if not plays_in_lockstep(games):
        return [play_unit(unit, games) for unit in units]
    chains = [_UnitChain(unit, games) for unit in units]
    by_scene = {}
    for chain in chains:
        if chain.started:
            by_scene.setdefault(batch.layout(chain.env.physics.model.ptr), []).append(chain)
    for group in by_scene.values():
        lockstep.play_chains(group, rows=rows)
    return [chain.outcome() for chain in chains]


class _UnitChain:
    """One unit's chain as `lockstep.play_chains` plays it (and `play_unit` one game at a
    time): its env and pursuer, `next_game()` and `finished(result, error)`, and its rows."""

    def __init__(self, unit, games):
        self.unit, self.games = unit, games
        cell = unit.cell
        self.rows, self.timings = [], []
        self.kept = {"trajectories": {}, "preferences": None, "concerns": {}}
        self.started = False
        try:
            self.env = games.environment(cell)
            self.pursuer = games.pursuer(cell, self.env)
        except Exception as error:  # noqa: BLE001 - a cell that cannot start fails its games
            self.failed = failed_rows(unit, _error_text(error))
            return
        self.started = True
        self._shift = 1 + latency_cycles(cell.noise)
        self.game, self.seed, self._started = -1, None, None

    def next_game(self, prepare=True):
        """Moves on to the chain's next game (its env set up for it unless `prepare` is
        False); False when the chain is done."""
        if self.game + 1 >= self.unit.games:
            return False
        self.game += 1
        self.seed = self.unit.seed(self.game)
        self._started = time.perf_counter()
        if prepare:
            self.games.prepare(self.unit.cell, self.seed, self.env)
        return True

    def finished(self, result, error, finish=True):
        """Takes the game's GameResult (`games.finish` applied unless `finish` is False), or
        None and the error that ended it: its row, timing and what the unit keeps."""
        unit, game = self.unit, self.game
        row = _row(unit, game, self.seed)
        try:
            if error is not None:
                raise error
            if finish:
                result = self.games.finish(unit.cell, result, self.env)
            trajectory = dict(result.trajectory)
            values, missing = measures.game_measures(trajectory, unit.identification,
                                                     unit.filter_measures, self._shift)
            if game in unit.keep_games:
                self.kept["trajectories"][game] = trajectory_bytes(trajectory)
            # Only a team game says which pursuer: the 1-v-1's one is P.
            if "pursuer_poses" in trajectory and getattr(result, "pursuer", None):
                self.kept["concerns"][game] = str(result.pursuer)
            duration = float(result.duration)
            if not math.isfinite(duration):
                raise ValueError(f"game duration is not finite: {duration}")
            row.update(values, outcome=str(result.outcome), pursuer_won=int(bool(
                result.pursuer_won)), duration_s=duration,
                cycles=len(trajectory["time"]) if "time" in trajectory else None,
                missing_keys=",".join(dict.fromkeys(missing)) or None)
        except Exception as failure:  # noqa: BLE001 - one game's failure must not stop the study
            row.update(status="failed", error=_error_text(failure))
        self.rows.append(row)
        self.timings.append({"cell_id": unit.cell.cell_id, "chain": unit.chain, "game": game,
                             "wall_s": time.perf_counter() - self._started})

    def outcome(self):
        """(rows, timings, kept) of the chain, as `play_unit` gives them."""
        if not self.started:
            return self.failed, _timings(self.unit), self.kept
        if self.unit.keep_preferences:     # "" for a pursuer that learns nothing
            pursuer = self.pursuer
            self.kept["preferences"] = (pursuer.preferences.to_text()
                                        if getattr(pursuer, "learns", False) else "")
        return self.rows, self.timings, self.kept
