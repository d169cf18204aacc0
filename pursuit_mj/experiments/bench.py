"""`pursuit-mj bench`: the figures that make studies cheap, each a median of repeated timings
after a warm-up, on one core unless it says otherwise, measured in one run.

Keys of the JSON object (`--json`): physics_rtf, env_step_ratio, closed_loop_rtf,
closed_loop_fraction, the lockstep figures (`bench_lockstep`: default_closed_loop_fraction,
lockstep_fraction, lockstep_speedup, serial_games_per_s, lockstep_games_per_s, lockstep_rows),
vector_env_ratio and vector_env_ratio_evade (the batched vector env over SyncVectorEnv, N = 64), decision_ms {"1".."4"}, legal_decision_ms {"1", "2", "hold_1",
"hold_2"} (the legal pursuer's, and its held form's), team_decision_ms (the team intercept's
joint plan, k = 1), filter_update_ms, render_fps, table1_s, study_scaling,
cruising_physics_rtf, env_step_ratio_total, closed_loop_fraction_total,
cycle_breakdown_us {part: us per control cycle}, filter_update_between_us {"alone",
"after_mj_step", "after_env_step"}, and notes (why a figure is null). The two
ratios are medians, over cycles (env_step_ratio) and over games (closed_loop_fraction); their
_total twins are the ratios of the totals.

physics_rtf, the limit, is bare mj_step on the states of the closed loop's own games (their
contacts, P pushing E, cost about twice the steps of a quiet scene); cruising_physics_rtf is the
same scene with few contacts, for comparison with other simulators' figures. `quick=True`
shrinks every measurement to a smoke test (CI), whose figures are not the benchmark's.
"""

import collections
import json
import math
import os
import statistics
import time

import mujoco
import numpy as np

from pursuit_mj.game import scenario

_PHYSICS_STEPS = 2000


def _median_time(function, repeats, warmup=1):
    for _ in range(warmup):
        function()
    samples = []
    for _ in range(repeats):
        started = time.perf_counter()
        function()
        samples.append(time.perf_counter() - started)
    return statistics.median(samples)


def _substeps(env):
    """Physics steps per control cycle of `env`."""
    return int(round(env.control_timestep() / env.physics.model.opt.timestep))


def _pursuit_game():
    """(env, pursuer): the games the env.step figures replay, E from 0.6 rad against a
    pursuit law."""
    from pursuit_mj import pursuers, suite

    env = suite.load("intercept", "dribble", task_kwargs={"random": 0, "start_angle": 0.6})
    return env, pursuers.make("pure_pursuit")


def _cruising_env():
    """An env in mid-game: E circles with the ball, P parked, no end for a long while."""
    from pursuit_mj import EvaderCommand, suite

    class Circler:
        def reset(self, random_state):
            pass

        def __call__(self, state):
            return EvaderCommand(scenario.EVADER_SPEED_MPS, 1.0)

    env = suite.load("intercept", "dribble", task_kwargs={
        "random": 0, "evader": Circler(), "pursuer_start": (9.5, 0.5, 0.0),
        "evader_start": (3.0, 1.0), "time_limit_s": 1e4})
    env.reset()
    return env


def cruising_physics_rtf(quick=False):
    """Simulated seconds per wall second of bare mj_step on the scene with E circling with the
    ball and P parked: few contacts, the cheapest the scene steps."""
    env = _cruising_env()
    model, data = env.physics.model.ptr, env.physics.data.ptr
    steps = 200 if quick else _PHYSICS_STEPS
    seconds = _median_time(lambda: mujoco.mj_step(model, data, steps), 3 if quick else 7)
    return steps * model.opt.timestep / seconds


def env_step_timings(quick=False):
    """(median over cycles of env.step's time over its bare mj_step calls' time, the same for
    the totals) in real games (the rule-based evader, the default noise). The games are played
    once with a pursuit law to record P's actions, then replayed with those actions (the same
    games, seed for seed) with nothing else running between steps: each cycle's state is copied
    before env.step, and the same physics steps are timed bare from that copy, so both run
    equally warm. The median is the figure; the ratio of totals also carries the interrupts
    and cache misses of a shared machine."""
    env, pursuer = _pursuit_game()
    model, data = env.physics.model.ptr, env.physics.data.ptr
    substeps = _substeps(env)
    games = range(3 if quick else 40)
    actions = []
    for game in games:
        env.task.seed(game)
        timestep, played = env.reset(), []
        pursuer.reset()
        while not timestep.last():
            played.append(pursuer(timestep))
            timestep = env.step(played[-1])
        actions.append(played)
    bare = mujoco.MjData(model)
    env_s, bare_s = [], []
    for game, played in zip(games, actions):
        env.task.seed(game)
        env.reset()
        for action in played:
            mujoco.mj_copyData(bare, model, data)
            started = time.perf_counter()
            env.step(action)
            env_s.append(time.perf_counter() - started)
            bare.ctrl[:] = data.ctrl
            started = time.perf_counter()
            mujoco.mj_step(model, bare, substeps)
            bare_s.append(time.perf_counter() - started)
    ratios = np.array(env_s) / np.array(bare_s)
    return float(np.median(ratios)), float(np.sum(env_s) / np.sum(bare_s))


def _closed_loop_games(quick, wrap_filter=None, wrap_ball_filter=None):
    """The closed loop's games: (envs, a fresh pursuer factory, rounds); wrap_filter and
    wrap_ball_filter, if given, are applied to each E filter and ball filter made."""
    from estimation import filters, noise
    from pursuit_mj import pursuers, suite
    from pursuit_mj.pursuers import observer

    def ukf():
        made = filters.make("ctrv_ukf", dt=scenario.CONTROL_PERIOD_S,
                            measurement_noise=noise.GaussianPose(
                                scenario.OBSERVATION_SIGMA_XY_M,
                                scenario.OBSERVATION_SIGMA_THETA_RAD))
        return made if wrap_filter is None else wrap_filter(made)

    def ball():
        made = observer.default_ball_filter()
        return made if wrap_ball_filter is None else wrap_ball_filter(made)

    angles = scenario.TABLE1_START_ANGLES_RAD[::5] if quick else scenario.TABLE1_START_ANGLES_RAD
    envs = [suite.load("intercept", "dribble", task_kwargs={"start_angle": a}) for a in angles]
    return envs, lambda: pursuers.make("self_adaptive", horizon=1, evader_filter=ukf,
                                       ball_filter=ball), (1 if quick else 5)


def cycle_breakdown_us(quick=False):
    """Where a control cycle of the closed loop's games goes, in microseconds per cycle (the
    profile behind closed_loop_fraction): timers around the physics step, the task's own work
    (evader, noise, judge, observation, reward), the E filter, the rest of the observer (its
    own steps and the ball filter), the plan, and everything else (dm_control's step, the
    pursuer's own work, run_game's record, the resets), over the same games as `closed_loop`,
    without the physics clock."""
    from pursuit_mj.game import play

    spent = collections.Counter()

    def timed(owner, name, part):
        inner = getattr(owner, name)

        def wrapper(*args, **kwargs):
            started = time.perf_counter()
            try:
                return inner(*args, **kwargs)
            finally:
                spent[part] += time.perf_counter() - started
        setattr(owner, name, wrapper)       # on the instance: the class stays as it is
        return owner

    def timed_steps(owner, name, part):
        """Times a generator method's own work, between the calls it yields."""
        inner = getattr(owner, name)

        def wrapper(*args, **kwargs):
            steps = inner(*args, **kwargs)
            move, value = steps.send, None
            while True:
                started = time.perf_counter()
                try:
                    request = move(value)
                except StopIteration as stop:
                    return stop.value
                finally:
                    spent[part] += time.perf_counter() - started
                try:
                    value, move = (yield request), steps.send
                except Exception as error:  # noqa: BLE001 - raised inside, as the call's
                    value, move = error, steps.throw
        setattr(owner, name, wrapper)
        return owner

    envs, make_pursuer, rounds = _closed_loop_games(
        quick, wrap_filter=lambda f: timed(f, "update", "E filter"),
        wrap_ball_filter=lambda f: timed(timed(f, "update", "observer"), "reset", "observer"))
    for env in envs:
        timed(env.physics, "step", "physics")
        for name in ("before_step", "after_step", "get_observation", "get_reward",
                     "get_termination"):
            timed(env.task, name, "task")
    pursuer = make_pursuer()
    timed_steps(pursuer.observer, "steps", "observer")
    timed(pursuer.planner, "plan", "decision")
    timed(pursuer.planner, "plan_ball", "decision")
    cycles, wall = 0, 0.0
    for round_ in range(rounds + 1):           # the first round warms up
        if round_ == 1:
            spent.clear()
            cycles, wall = 0, 0.0
        for env in envs:
            env.task.seed(round_)
            started = time.perf_counter()
            cycles += len(play.run_game(env, pursuer).trajectory["time"])
            wall += time.perf_counter() - started
    parts = {part: 1e6 * spent[part] / cycles for part in
             ("physics", "task", "E filter", "observer", "decision")}
    parts["other"] = 1e6 * wall / cycles - sum(parts.values())
    parts["total"] = 1e6 * wall / cycles
    return parts


class _PhysicsReplay:
    """Wraps a pursuer: before each decision it records the game's integration state
    (`mj_getState`, 157 numbers in this scene), and `bare_s()` then times, from each recorded
    state on a scratch MjData, the bare physics steps of one control cycle (with the controls
    of the cycle before): the same steps, bit for bit, as from a copy of the whole MjData. The
    limit is so measured on the game's own states, right after the game, while the game itself
    runs undisturbed: copying the whole MjData every cycle, as this benchmark did until
    2026-12-15, pushed the loop's own code and data out of the caches and made the loop 6 %
    slower (median over games played both ways in pairs; quartiles 5 and 10 %). Its own time
    is kept apart, to be taken off the loop's."""

    _STATE = mujoco.mjtState.mjSTATE_INTEGRATION

    def __init__(self, pursuer, env):
        self.pursuer = pursuer
        self.model, self.data = env.physics.model.ptr, env.physics.data.ptr
        self.substeps = _substeps(env)
        cycles = int(math.ceil(env.task.time_limit_s / env.control_timestep())) + 2
        self.states = np.empty((cycles, mujoco.mj_stateSize(self.model, self._STATE)))
        self.recorded = 0
        self.own_s = 0.0

    def reset(self):
        self.pursuer.reset()

    def __call__(self, timestep):
        self._record()
        return self.pursuer(timestep)

    def steps(self, timestep):
        """The pursuer's steps (lockstep drives them), the state recorded first."""
        self._record()
        return (yield from self.pursuer.steps(timestep))

    def _record(self):
        started = time.perf_counter()
        mujoco.mj_getState(self.model, self.data, self.states[self.recorded], self._STATE)
        self.recorded += 1
        self.own_s += time.perf_counter() - started

    def __getattr__(self, name):  # last_decision, observer: what run_game reads
        return getattr(self.pursuer, name)

    def bare_s(self):
        """Seconds of bare mj_step over the recorded cycles, stepped from each cycle's state."""
        scratch, total = mujoco.MjData(self.model), 0.0
        for state in self.states[:self.recorded]:
            mujoco.mj_setState(self.model, scratch, state, self._STATE)
            started = time.perf_counter()
            mujoco.mj_step(self.model, scratch, self.substeps)
            total += time.perf_counter() - started
        return total


def closed_loop(quick=False):
    """Whole games (the task, the rule-based evader, the default noise, a CTRV UKF and
    self_adaptive with k = 1, over the Table 1 start angles) and, right after each game, the
    bare physics steps of the same game's cycles (`_PhysicsReplay`). Returns (closed-loop rtf,
    physics rtf, fraction): simulated seconds per wall second of the whole loop and of mj_step
    alone over all games, and the median over games of each game's bare physics time over its
    loop time (the figure: a burst of load on this shared machine moves one game's ratio, not
    the median)."""
    from pursuit_mj.game import play

    envs, make_pursuer, rounds = _closed_loop_games(quick)
    pursuer = make_pursuer()
    simulated = wall = bare = 0.0
    fractions = []
    for round_ in range(rounds):
        for env in envs:
            replay = _PhysicsReplay(pursuer, env)
            env.task.seed(round_)
            started = time.perf_counter()
            result = play.run_game(env, replay)
            game_wall = time.perf_counter() - started - replay.own_s
            game_bare = replay.bare_s()
            fractions.append(game_bare / game_wall)
            wall += game_wall
            bare += game_bare
            simulated += result.duration
    return simulated / wall, simulated / bare, statistics.median(fractions)


def decision_ms(quick=False):
    """One self_adaptive decision at each horizon (k = 4 with the pruned search), ms."""
    from pursuit_mj.pursuers import timing

    repeats = {1: 20, 2: 5, 3: 2, 4: 1} if quick else {1: 2000, 2: 300, 3: 30, 4: 10}
    return {str(k): timing.decision_ms(k, repeats=repeats[k]) for k in (1, 2, 3, 4)}


def legal_decision_ms(quick=False):
    """The legal form's decision time (ms, one core): k = 1 (33 x 11 actions, the brake rule
    sampled every 0.1 s) and k = 2 with its beam (`pursuers.timing`), its defaults ("1", "2");
    and in the same run its held form (legal_prediction="hold": "hold_1", "hold_2"), the legal
    form before the brake rule, to compare on the same machine."""
    from pursuit_mj.pursuers import timing
    repeats = {1: 50, 2: 5} if quick else {1: 2000, 2: 200}
    figures = {str(k): timing.decision_ms(k, repeats=repeats[k], legal=True) for k in (1, 2)}
    figures.update({f"hold_{k}": timing.decision_ms(k, repeats=repeats[k], legal=True,
                                                    legal_prediction="hold") for k in (1, 2)})
    return figures


def team_decision_ms(quick=False):
    """The team intercept's decision time (ms, one core): one k = 1 joint plan of two legal
    pursuers, 33 x 33 joint actions x 11 E actions, with the brake rule per pursuer
    (`pursuers.team_timing`), measured as legal_decision_ms."""
    from pursuit_mj.pursuers import team_timing
    return team_timing.decision_ms(repeats=20 if quick else 500)


def table1_s(quick=False):
    """Wall time of the whole Table 1 (10 angles x 50 games x 2 pursuers) with 2 workers, s."""
    import tempfile

    from pursuit_mj.experiments import table1

    config = table1.Table1Config(angles=(0.0, 1.0), games=2) if quick else table1.Table1Config()
    with tempfile.TemporaryDirectory() as out:
        _, seconds = table1.run(config, out, workers=2, progress=False)
    return seconds


def study_scaling(quick=False):
    """Games per second of a small noise study with 2 workers over 1."""
    from pursuit_mj.experiments.study import bench as study_bench

    return study_bench.study_scaling(quick=quick)


def render_fps(quick=False):
    """640x480 frames per second from the overview camera, headless."""
    env = _cruising_env()
    frames = 5 if quick else 60
    seconds = _median_time(lambda: [env.physics.render(480, 640, camera_id="overview")
                                    for _ in range(frames)], 3)
    return frames / seconds


def filter_update_ms(quick=False):
    """One CTRV UKF predict+update, ms."""
    from estimation import timing

    return timing.ukf_update_ms(repeats=50 if quick else 2000, warmup=10 if quick else 200)


def filter_update_between_us(quick=False):
    """filter_update_ms's CTRV UKF predict+update in us, {"alone", "after_mj_step",
    "after_env_step"}: alone, and with one control cycle's other work run (untimed) before
    each update: the 20 bare mj_steps of a game's cycle, or a whole env.step of a game (the
    physics, the task, the evader and the noise; P a pursuit law), taking turns in blocks
    (`estimation.timing.ukf_update_us_between`). What the cycle's other code costs the
    filter's own, by taking the caches: why the filter's share of the closed loop
    (cycle_breakdown_us) is about twice its cost alone."""
    from estimation import timing

    env, pursuer = _pursuit_game()
    model, data = env.physics.model.ptr, env.physics.data.ptr
    substeps = _substeps(env)
    timestep = env.reset()

    def env_step():
        nonlocal timestep
        if timestep.last():
            pursuer.reset()
            timestep = env.reset()
        else:
            timestep = env.step(pursuer(timestep))

    betweens = {"alone": None, "after_mj_step": lambda: mujoco.mj_step(model, data, substeps),
                "after_env_step": env_step}
    return timing.ukf_update_us_between(betweens, **(
        dict(blocks=2, block=20, settle=5) if quick else dict(blocks=10, block=100, settle=10)))


def lockstep(quick=False):
    """The default game one at a time and in lockstep (`bench_lockstep`): a dict of figures."""
    from pursuit_mj.experiments import bench_lockstep

    return bench_lockstep.lockstep(quick=quick)


def vector_env(quick=False):
    """The batched vector env's env steps per second over SyncVectorEnv's (`bench_lockstep`)."""
    from pursuit_mj.experiments import bench_lockstep

    return bench_lockstep.vector_env(quick=quick)


MEASUREMENTS = {
    "closed_loop": closed_loop,
    "lockstep": lockstep,
    "vector_env": vector_env,
    "cycle_breakdown_us": cycle_breakdown_us,
    "cruising_physics_rtf": cruising_physics_rtf,
    "env_step": env_step_timings,
    "decision_ms": decision_ms,
    "legal_decision_ms": legal_decision_ms,
    "team_decision_ms": team_decision_ms,
    "filter_update_ms": filter_update_ms,
    "filter_update_between_us": filter_update_between_us,
    "render_fps": render_fps,
    "table1_s": table1_s,
    "study_scaling": study_scaling,
}
# The figures (JSON keys) each measurement gives, where they are not its own name.
FIGURES = {"closed_loop": ("closed_loop_rtf", "physics_rtf", "closed_loop_fraction",
                           "closed_loop_fraction_total"),
           "env_step": ("env_step_ratio", "env_step_ratio_total"),
           "lockstep": ("default_closed_loop_fraction", "lockstep_fraction", "lockstep_speedup",
                        "serial_games_per_s", "lockstep_games_per_s", "lockstep_rows"),
           "vector_env": ("vector_env_ratio", "vector_env_ratio_evade")}


def measurements_for(names):
    """The measurements (MEASUREMENTS' keys) that give the figures `names`: JSON keys as
    `--json` and the README write them (a dotted key such as decision_ms.1 names its
    measurement) or measurement names; raises ValueError naming the unknown ones."""
    owner = {figure: key for key, figures in FIGURES.items() for figure in figures}
    owner.update({key: key for key in MEASUREMENTS})
    unknown = [n for n in names if n.split(".")[0] not in owner]
    if unknown:
        raise ValueError(f"unknown figure(s) {', '.join(unknown)}; valid: "
                         f"{', '.join(sorted(set(owner) - set(FIGURES)))}")
    return tuple(dict.fromkeys(owner[n.split(".")[0]] for n in names))


# The targets: (key, bound, "<=" or ">="), checked by the benchmark, never by a test.
TARGETS = (("closed_loop_fraction", 0.5, ">="), ("env_step_ratio", 1.2, "<="),
           ("lockstep_fraction", 0.7, ">="), ("lockstep_speedup", 3.0, ">="),
           ("vector_env_ratio", 1.5, ">="),
           ("decision_ms.1", 0.1, "<="), ("decision_ms.2", 1.0, "<="),
           ("decision_ms.3", 10.0, "<="), ("decision_ms.4", 100.0, "<="),
           ("legal_decision_ms.1", 0.5, "<="), ("legal_decision_ms.2", 5.0, "<="),
           ("team_decision_ms", 10.0, "<="),
           ("filter_update_ms", 0.3, "<="), ("table1_s", 60.0, "<="),
           ("study_scaling", 1.8, ">="), ("render_fps", 60.0, ">="))


def run(quick=False, only=None, progress=False):
    """Every figure (or those in `only`); a figure that cannot be measured is None, with the
    reason under "notes"."""
    from tqdm import tqdm

    results, notes = {}, {}
    keys = [key for key in MEASUREMENTS if not only or key in only]
    for key in tqdm(keys, desc="bench", unit="figure", disable=not progress):
        measure = MEASUREMENTS[key]
        try:
            value = measure(quick=quick)
        except Exception as error:  # noqa: BLE001 - a figure that fails is reported, not fatal
            value = None
            notes[key] = f"{type(error).__name__}: {error}"
        if key == "closed_loop":
            (results["closed_loop_rtf"], results["physics_rtf"],
             results["closed_loop_fraction"]) = value or (None, None, None)
        elif key == "env_step":
            results["env_step_ratio"], results["env_step_ratio_total"] = value or (None, None)
        elif key in FIGURES:          # a measurement of several top-level figures
            results.update(value or dict.fromkeys(FIGURES[key]))
        else:
            results[key] = value
    if "physics_rtf" in results and "closed_loop_rtf" in results:
        if results["physics_rtf"] and results["closed_loop_rtf"]:
            results["closed_loop_fraction_total"] = (results["closed_loop_rtf"]
                                                     / results["physics_rtf"])
        else:
            results["closed_loop_fraction_total"] = None
            notes["closed_loop_fraction"] = "needs physics_rtf and closed_loop_rtf"
    if (os.cpu_count() or 1) < 2:
        for key in ("table1_s", "study_scaling"):
            if key in results:
                results[key] = None
                notes[key] = "needs 2 cores; this machine has 1"
    results["notes"] = notes
    results["cpu_count"] = os.cpu_count()
    results["quick"] = quick
    return results


def to_json(results):
    """One JSON object; a figure that came out NaN or infinite is null."""
    def clean(value):
        if isinstance(value, dict):
            return {k: clean(v) for k, v in value.items()}
        if isinstance(value, float) and not np.isfinite(value):
            return None
        return value

    return json.dumps(clean(results), indent=2, sort_keys=True, allow_nan=False)


def _lookup(results, dotted):
    value = results
    for part in dotted.split("."):
        value = value.get(part) if isinstance(value, dict) else None
    return value


def table(results):
    """The figures as a text table, each beside its target and whether it is met; a quick
    run's (a smoke test, whose figures are not the benchmark's) without the targets."""
    quick = results.get("quick")
    flat = []
    for key, value in results.items():
        if key in ("notes", "cpu_count", "quick"):
            continue
        if isinstance(value, dict):
            flat += [(f"{key}.{k}", v) for k, v in value.items()]
        else:
            flat.append((key, value))
    width = max([len("figure")] + [len(key) for key, _ in flat])
    lines = [f"{'figure':{width}} {'measured':>12}" + ("" if quick else
                                                        f" {'target':>10}  met")]
    targets = {} if quick else {key: (bound, op) for key, bound, op in TARGETS}
    for key, value in flat:
        bound, op = targets.get(key, (None, None))
        shown = "null" if value is None else f"{value:12.4g}"
        target = "" if bound is None else f"{op} {bound:g}"
        met = "" if bound is None or value is None else (
            "yes" if (value <= bound if op == "<=" else value >= bound) else "NO")
        lines.append(f"{key:{width}} {shown:>12}" + ("" if quick else f" {target:>10}  {met}"))
    for key, why in results.get("notes", {}).items():
        lines.append(f"note: {key}: {why}")
    if quick:
        lines.append("quick: a smoke test at a reduced size; these are not the benchmark's "
                     "figures and no target is checked (run `pursuit-mj bench`)")
    return "\n".join(lines)
