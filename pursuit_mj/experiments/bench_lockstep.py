"""The lockstep figures of `pursuit-mj bench`: the default game (the dribble task under the
foul rules, the rule-based evader, the default vision noise, the legal self-adaptive pursuer
with its default filter, the CTRV IMM) played one game at a time and in lockstep, side by side
in one run, on one core; and the batched vector env beside Gymnasium's SyncVectorEnv.

Figures (`lockstep()`):
- default_closed_loop_fraction: bare physics time over loop time of the default game played
  alone (median over games), the serial twin of closed_loop_fraction, which plays the paper's
  form with the UKF;
- lockstep_fraction: bare physics time over loop time of the same games in lockstep (N rows);
- lockstep_speedup: games per second in lockstep over one at a time, the same games;
- serial_games_per_s, lockstep_games_per_s.
The bare physics time of a game is its own cycles' mj_step, replayed from each cycle's state
after the game (`bench._PhysicsReplay`), the same for both ways of playing it.

vector_env_ratio, vector_env_ratio_evade (`vector_env()`): env steps per second of the batched
vector env over Gymnasium's SyncVectorEnv of the same envs, N = 64, random actions, one thread:
InterceptDribble-v0 (P learns; E is the task's rule-based evader) and EvadeDribble-v0 (E learns;
P is the built-in legal self-adaptive pursuer, whose filters and plans the batch shares).
"""

import statistics
import time

from pursuit_mj.game import scenario

LOCKSTEP_ROWS = 32


class _Chain:
    """One default game for `lockstep.play_chains`, its pursuer recording the physics states."""

    def __init__(self, angle, seed, replay_class, time_limit_s):
        from pursuit_mj import pursuers, suite

        self.env = suite.load("intercept", "dribble", task_kwargs={
            "start_angle": angle, "random": seed, "time_limit_s": time_limit_s})
        self.pursuer = replay_class(pursuers.make("self_adaptive", legal=True), self.env)
        self._seed, self.result = seed, None

    def next_game(self):
        if self._seed is None:
            return False
        self.env.task.seed(self._seed)
        self._seed = None
        return True

    def finished(self, result, error):
        if error is not None:
            raise error
        self.result = result


def _chains(rows, quick):
    from pursuit_mj.experiments import bench

    angles = scenario.TABLE1_START_ANGLES_RAD
    time_limit_s = 3.0 if quick else scenario.TIME_LIMIT_S
    return [_Chain(angles[i % len(angles)], i, bench._PhysicsReplay, time_limit_s)
            for i in range(rows)]


def lockstep(quick=False):
    """The figures of the module's text: a dict. The same `rows` games (N = 32; 4 when quick)
    are played one at a time and in lockstep, in two rounds taking turns."""
    from pursuit_mj.game import lockstep as lockstep_mod
    from pursuit_mj.game import play

    rows = 4 if quick else LOCKSTEP_ROWS
    serial_s = lockstep_s = 0.0
    serial_fractions, lockstep_bare = [], 0.0
    games = 0
    for _ in range(1 if quick else 2):
        chains = _chains(rows, quick)
        started = time.perf_counter()
        walls = []
        for chain in chains:
            game_started = time.perf_counter()
            chain.next_game()
            chain.finished(play.run_game(chain.env, chain.pursuer), None)
            walls.append(time.perf_counter() - game_started - chain.pursuer.own_s)
        serial_s += time.perf_counter() - started - sum(c.pursuer.own_s for c in chains)
        serial_fractions += [c.pursuer.bare_s() / wall for c, wall in zip(chains, walls)]
        chains = _chains(rows, quick)
        started = time.perf_counter()
        lockstep_mod.play_chains(chains, rows=rows)
        lockstep_s += time.perf_counter() - started - sum(c.pursuer.own_s for c in chains)
        lockstep_bare += sum(c.pursuer.bare_s() for c in chains)
        games += rows
    return {"default_closed_loop_fraction": statistics.median(serial_fractions),
            "lockstep_fraction": lockstep_bare / lockstep_s,
            "lockstep_speedup": serial_s / lockstep_s,
            "serial_games_per_s": games / serial_s,
            "lockstep_games_per_s": games / lockstep_s,
            "lockstep_rows": rows}


VECTOR_ENVS = 64


def vector_env(quick=False):
    """{"vector_env_ratio": InterceptDribble-v0's, "vector_env_ratio_evade": EvadeDribble-v0's
    (E the learner, the built-in legal self-adaptive pursuer in each game)}: `vector_env_ratio_of`
    each."""
    return {"vector_env_ratio": vector_env_ratio_of("pursuit_mj/InterceptDribble-v0", quick),
            "vector_env_ratio_evade": vector_env_ratio_of("pursuit_mj/EvadeDribble-v0", quick)}


def vector_env_ratio_of(env_id, quick=False):
    """Env steps per second of the batched vector env (`gymnasium.make_vec(...,
    vectorization_mode="vector_entry_point")`, one thread) over Gymnasium's `SyncVectorEnv` of
    the same envs, `env_id` with num_envs = 64 (4 when quick) and seeded random actions: the
    median over rounds, the two taking turns, each round the same actions."""
    import gymnasium

    import pursuit_mj.gym  # noqa: F401 - registers the ids

    num_envs, steps, rounds = (4, 10, 1) if quick else (VECTOR_ENVS, 60, 3)
    made = {}
    for mode in ("sync", "vector_entry_point"):
        envs = gymnasium.make_vec(env_id, num_envs, vectorization_mode=mode)
        envs.reset(seed=0)
        envs.action_space.seed(0)
        for _ in range(5):              # past the env checker's first steps
            envs.step(envs.action_space.sample())
        made[mode] = envs
    ratios = []
    for _ in range(rounds):
        actions = [made["sync"].action_space.sample() for _ in range(steps)]
        seconds = {}
        for mode, envs in made.items():
            started = time.perf_counter()
            for action in actions:
                envs.step(action)
            seconds[mode] = time.perf_counter() - started
        ratios.append(seconds["sync"] / seconds["vector_entry_point"])
    for envs in made.values():
        envs.close()
    return statistics.median(ratios)
