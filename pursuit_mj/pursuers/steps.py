"""A pursuer's control cycle as a generator of the calls it needs, so that many games' cycles
run together (`pursuit_mj.game.lockstep`).

A pursuer's `steps(timestep)` yields each filter call (`FilterCall`) and plan (`PlanCall`)
it needs, is sent each one's result, and returns its wheel command. Alone, `run_steps` makes
each call as it is asked for: `pursuer(timestep)` is `run_steps(pursuer.steps(timestep))`. In
lockstep the calls of every game's cycle go together: `FilterCall.run_together` runs those on
batch tracks (`estimation.batch_filters.BatchTrack`, the default filters) as one call of a
batch the games share, each game's track a row of it; `PlanCall.run_together` runs the plans
of the legal planners as one vectorised computation where the planner offers one. Either
gives each game the numbers its own calls would give.
"""

import math
import typing

import numpy as np

from estimation import batch_filters
from pursuit_mj.pursuers import planner as planner_mod


def run_steps(steps):
    """Runs a `steps` generator to its end, making each call as it asks (an exception of a
    call is raised where the call was asked for, as a direct call's); gives what it returns."""
    try:
        request = next(steps)
        while True:
            try:
                result = request.run()
            except Exception as error:  # noqa: BLE001 - raised inside the steps, as a call's
                request = steps.throw(error)
                continue
            request = steps.send(result)
    except StopIteration as stop:
        return stop.value


def _run_each(requests, results, indices):
    for i in indices:
        try:
            results[i] = requests[i].run()
        except Exception as error:  # noqa: BLE001 - raised where its game asked for it
            results[i] = error


class FilterCall(typing.NamedTuple):
    """One call of a filter: `filter.reset(z, delay_cycles=delay[, velocity_mps=velocity])`
    or `filter.update(z, delay_cycles=delay)`."""

    filter: object
    method: str
    z: typing.Optional[np.ndarray]
    delay_cycles: int
    velocity_mps: typing.Optional[np.ndarray] = None

    def run(self):
        """Makes the call; gives its result."""
        if self.method == "update":
            return self.filter.update(self.z, delay_cycles=self.delay_cycles)
        if self.velocity_mps is None:
            return self.filter.reset(self.z, delay_cycles=self.delay_cycles)
        return self.filter.reset(self.z, delay_cycles=self.delay_cycles,
                                 velocity_mps=self.velocity_mps)

    @staticmethod
    def run_together(requests, rows, shared):
        """The results of `requests` (FilterCalls of games in `rows`, the same order; a call
        that raises gives its exception): those with a current, finite measurement on a batch
        track together, each track bound to its game's row of a batch of its config kept in
        `shared` (the lockstep's, for its life), the others one by one."""
        results = [None] * len(requests)
        resets, updates, alone = [], [], []
        for i, call in enumerate(requests):
            track = call.filter
            if isinstance(track, batch_filters.BatchTrack) and call.delay_cycles == 0 and (
                    call.z is None or all(map(math.isfinite, np.ravel(call.z).tolist()))):
                if call.method == "reset":
                    _bind(track, rows[i], shared)
                    resets.append(i)
                    continue
                if call.method == "update" and not track.late:
                    updates.append(i)
                    continue
            alone.append(i)
        _run_each(requests, results, alone)
        if resets:
            tracks = [requests[i].filter for i in resets]
            batch_filters.BatchTrack.reset_many(tracks, [requests[i].z for i in resets],
                                                [requests[i].velocity_mps for i in resets])
            for i, track in zip(resets, tracks):
                results[i] = track.estimate
        if updates:
            tracks = [requests[i].filter for i in updates]
            batch_filters.BatchTrack.update_many(tracks, [requests[i].z for i in updates])
            for i, track in zip(updates, tracks):
                results[i] = track.estimate
        return results

    @staticmethod
    def release(shared):
        """Every track bound in `shared` goes back to a batch of its own."""
        for track in shared.pop("bound_tracks", ()):
            track.unbind()


def _bind(track, row, shared):
    kernels = shared.setdefault("track_kernels", {})
    kernel = kernels.get(track.config)
    if kernel is None:
        kernel = kernels[track.config] = track.batch_of(shared["rows"])
    if track.kernel is not kernel or track.row != row:
        track.bind(kernel, row)
    shared.setdefault("bound_tracks", set()).add(track)


class PlanCall(typing.NamedTuple):
    """One plan: `getattr(planner, method)(*args, **kwargs)`."""

    planner: object
    method: str
    args: tuple
    kwargs: dict

    def run(self):
        """Makes the call; gives the Plan."""
        return getattr(self.planner, self.method)(*self.args, **self.kwargs)

    @staticmethod
    def run_together(requests, rows, shared):
        """The Plans of `requests`, as `run` gives each (a call that raises gives its
        exception): the `plan` calls through `planner.plan_together`, which works out those
        of alike planners together (the legal form's and the paper's at k = 1), the rest one
        by one."""
        del rows, shared
        results = [None] * len(requests)
        together = [i for i, call in enumerate(requests) if call.method == "plan"]
        _run_each(requests, results, [i for i, call in enumerate(requests)
                                      if call.method != "plan"])
        calls = [(requests[i].planner, {"pursuer_pose": requests[i].args[0],
                                        "evader_pose": requests[i].args[1],
                                        **requests[i].kwargs}) for i in together]
        try:
            plans = planner_mod.plan_together(calls)
        except Exception:  # noqa: BLE001 - each plan alone, raising where it raises
            _run_each(requests, results, together)
            return results
        for i, plan in zip(together, plans):
            results[i] = plan
        return results
