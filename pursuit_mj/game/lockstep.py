"""Many games in lockstep: each game's task, evader and pursuer run as in `play.run_game`, and
the physics of all of them goes through one `mujoco.batch.Batch` call a cycle
(`world.batch.Lockstep`).

    results = lockstep.play_chains(chains, rows=32)

A chain is a run of games played in order with one environment and one pursuer (what it
learns carries from one game to the next): an object with `env`, `pursuer`, `next_game()`
(True and the env set up for its next game, or False when the chain is done) and
`finished(result, error)` (the game's `play.GameResult`, or None and the exception that
ended it). The rows play games of different chains side by side; a row starts its chain's
next game when one ends, and the next chain when its chain is done. Every game is the game
`run_game` plays alone, to the last bit: the same calls on the same objects in the same order,
the physics stepped as `Physics.step` steps it (tests/test_lockstep.py). The rows must hold
games of one scene (as many pursuers in each); `play_chains` refuses a mix.

A pursuer with `steps(timestep)` (the shipped ones: `pursuers.steps`) has its cycle driven
as a generator of the calls it needs, and the calls of every row go together: the filters'
on batch tracks (the default filters) as one call of a batch the rows share, the legal
planners' as one vectorised plan. Each gives the numbers of the call made alone, so the games
stay the games played alone. Another pursuer is called as `run_game` calls it.

`step_environments` is dm_control's `Environment.step` for many environments at once, with
the physics step shared, and `Cycles` drives many pursuers' cycles together; they serve
`play_chains` and the batched vector envs alike.
"""

import numbers

import dm_env
from dm_control.rl import control

from pursuit_mj.game import play
from pursuit_mj.world import batch


def check_rows(rows, what="rows"):
    """Gives `rows` as an int; raises ValueError unless it is a whole number >= 1."""
    if isinstance(rows, bool) or not isinstance(rows, numbers.Integral) or rows < 1:
        raise ValueError(f"{what} must be a whole number >= 1, got {rows!r}")
    return int(rows)


def step_environments(envs, actions, stepper, indices):
    """dm_control's `Environment.step(action)` for each env of `envs` listed in `indices` with
    its action from `actions` (the same order), the physics of all of them advanced by one
    call of `stepper` (a `world.batch.Lockstep` over the envs' physics, in `envs`' order).
    Gives {index: TimeStep or the exception that stopped the env's step}; an env due for a
    reset is reset, as its step would."""
    out, stepping, sub_steps = {}, [], None
    for index, action in zip(indices, actions):
        env = envs[index]
        if env._reset_next_step:
            out[index] = env.reset()
            continue
        try:
            env._task.before_step(action, env._physics)
        except Exception as error:  # noqa: BLE001 - one game's failure stops only that game
            out[index] = error
            continue
        if sub_steps is None:
            sub_steps = env._n_sub_steps
        elif env._n_sub_steps != sub_steps:
            raise ValueError(f"envs[{index}] steps {env._n_sub_steps} physics steps a cycle, "
                             f"the others {sub_steps}: a lockstep batch has one control step")
        stepping.append(index)
    if stepping:
        failed = stepper.step(sub_steps, stepping)
        for index in stepping:
            out[index] = failed.get(index) or _after_step(envs[index])
    return out


def _after_step(env):
    """The rest of dm_control's `Environment.step` after the physics step."""
    try:
        env._task.after_step(env._physics)
        reward = env._task.get_reward(env._physics)
        observation = env._task.get_observation(env._physics)
        if env._flat_observation:
            observation = control.flatten_observation(observation)
        env._step_count += 1
        if env._step_count >= env._step_limit:
            discount = 1.0
        else:
            discount = env._task.get_termination(env._physics)
    except Exception as error:  # noqa: BLE001 - one game's failure stops only that game
        return error
    if discount is not None:
        env._reset_next_step = True
        return dm_env.TimeStep(dm_env.StepType.LAST, reward, discount, observation)
    return dm_env.TimeStep(dm_env.StepType.MID, reward, 1.0, observation)


class Cycles:
    """The rows' pursuers' cycles run together (the module's text): each pursuer with
    `steps(timestep)` (a generator of calls, `pursuers.steps`) is driven to its wheel command,
    the calls of every row asked for at once going together, by their kind's
    `run_together(calls, rows, shared)` where the kind has one (it gives each call's result,
    or the exception the call raised, raised inside its steps); `shared` is kept for the
    lockstep's life (a kind's batches) and handed to each kind's `release` at the end."""

    def __init__(self, rows):
        self.shared = {"rows": rows}
        self._kinds = set()

    def commands(self, entries):
        """entries: (row, pursuer, timestep); gives {row: wheel command, or the exception that
        stopped the pursuer's cycle} for the pursuers with steps."""
        out, pending = {}, []
        for row, pursuer, timestep in entries:
            make_steps = getattr(pursuer, "steps", None)
            if not callable(make_steps):
                continue
            self._advance(out, pending, row, make_steps(timestep), None)
        while pending:
            kinds = {}
            for entry in pending:
                kinds.setdefault(type(entry[2]), []).append(entry)
            following = []
            for kind, entries_of_kind in kinds.items():
                calls = [request for _, _, request in entries_of_kind]
                rows = [row for row, _, _ in entries_of_kind]
                together = getattr(kind, "run_together", None)
                if together is None:
                    results = []
                    for call in calls:
                        try:
                            results.append(call.run())
                        except Exception as error:  # noqa: BLE001 - raised in its steps
                            results.append(error)
                else:
                    self._kinds.add(kind)
                    results = together(calls, rows, self.shared)
                for (row, steps, _), result in zip(entries_of_kind, results):
                    self._advance(out, following, row, steps, result)
            pending = following
        return out

    @staticmethod
    def _advance(out, pending, row, steps, result):
        """Sends `result` into `steps` (None: their start; an exception: raised inside them,
        where the call was asked for); their next call goes to `pending`, their end to `out`."""
        try:
            request = steps.throw(result) if isinstance(result, Exception) else steps.send(result)
            pending.append((row, steps, request))
        except StopIteration as stop:
            out[row] = stop.value
        except Exception as error:  # noqa: BLE001 - one game's failure stops only that game
            out[row] = error

    def release(self):
        """Each kind's `release(shared)`, where it has one."""
        for kind in self._kinds:
            release = getattr(kind, "release", None)
            if release is not None:
                release(self.shared)


def play_chains(chains, rows=32, nthread=1):
    """Plays every game of each chain of `chains` (see the module's text), up to `rows` games
    at a time in lockstep, `nthread` threads stepping the physics (the results depend on
    neither). Calls each chain's `finished` as each of its games ends; gives nothing."""
    rows = check_rows(rows)
    queue = list(reversed(list(chains)))
    slots = [None] * rows          # (chain, game) of each row, None where none is left
    stepper = None

    def start(slot, chain):
        """Starts the next game in `slot`: `chain`'s next, or the next chain's first."""
        while chain is not None:
            if chain.next_game():
                try:
                    slots[slot] = (chain, play.Game(chain.env, chain.pursuer))
                except Exception as error:  # noqa: BLE001 - the chain goes on
                    chain.finished(None, error)
                    continue
                if stepper is not None:
                    stepper.assign(slot, chain.env.physics)
                return
            chain = queue.pop() if queue else None
        slots[slot] = None

    for slot in range(rows):
        start(slot, queue.pop() if queue else None)
    live = [slot for slot in range(rows) if slots[slot] is not None]
    if not live:
        return
    stepper = batch.Lockstep([slots[slot][0].env.physics for slot in live], nthread=nthread)
    slots = [slots[slot] for slot in live]
    cycles = Cycles(len(slots))
    try:
        _play_rows(slots, start, stepper, cycles)
    finally:
        cycles.release()


def _play_rows(slots, start, stepper, cycles):
    """play_chains' loop over the control cycles, until no row has a game left."""
    while any(slots):
        asked = cycles.commands([(index, entry[0].pursuer, entry[1].timestep)
                                 for index, entry in enumerate(slots) if entry is not None])
        commands, indices, errors = [], [], {}
        for index, entry in enumerate(slots):
            if entry is None:
                continue
            wheels = asked.get(index)
            if isinstance(wheels, Exception):
                errors[index] = wheels
                continue
            try:
                commands.append(entry[1].command(wheels))
                indices.append(index)
            except Exception as error:  # noqa: BLE001 - one game's failure stops only that game
                errors[index] = error
        envs = [entry[0].env if entry else None for entry in slots]
        stepped = step_environments(envs, commands, stepper, indices)
        stepped.update(errors)
        for index, outcome in stepped.items():
            chain, game = slots[index]
            if isinstance(outcome, Exception):
                chain.finished(None, outcome)
            else:
                game.stepped(outcome)
                if not game.over:
                    continue
                chain.finished(game.result(), None)
            start(index, chain)
