"""Decision time of the self-adaptive pursuer, and how often the pruned k = 4 search agrees with
the exhaustive one.

    decision_ms(horizon, repeats=...) -> float    # median ms of one decision, on one core
    decision_ms(horizon, legal=True)              # the legal form's (33 actions, contact)

One decision is `SelfAdaptivePursuer.decide`: situation sorting, prediction, payoffs and the
tree, from P's belief about E (the filter's update, estimation's, is timed apart). The state is a
representative mid-game one: E dribbling toward the goal with P 2-3 m ahead, and a preference
table learned over a few hundred observations; the legal form starts from P at 1.2 m/s (its
prediction ramps the speed) and searches with its beam from k = 2. Run `python -m pursuit_mj.pursuers.timing` for a table (or --json).
"""

import argparse
import contextlib
import json
import os
import statistics
import time

import numpy as np

from pursuit_mj.pursuers import observer, predictive
from pursuit_mj.pursuers.preference import PreferenceTable

_DEFAULT_REPEATS = {1: 2000, 2: 300, 3: 30, 4: 10}
PURSUER_POSE = np.array([7.4, 3.1, 3.5])
EVADER_ESTIMATE = np.array([5.6, 2.3, 0.35, 1.5, 0.2])     # x, y, theta, v, omega


def learned_table(seed=0, observations=300):
    """A PreferenceTable after `observations` draws per situation from peaked distributions."""
    rng = np.random.default_rng(seed)
    table = PreferenceTable()
    situations, actions = table.shape
    for m in range(situations):
        counts = rng.multinomial(observations, rng.dirichlet(np.full(actions, 0.5)))
        table.counts[m] += table.c * counts
        table.observations[m] += observations
    return table


LEGAL_SPEED_NOW_MPS = 1.2
_LEGAL_REPEATS = {1: 2000, 2: 200, 3: 10, 4: 3}


def mid_game_pursuer(horizon, search="auto", beam_width=8, table=None, legal=False,
                     **legal_kwargs):
    """A self-adaptive pursuer (its filters unused here) holding `table` (learned_table()), in
    the paper's form or the legal one (legal=True, moving at LEGAL_SPEED_NOW_MPS; legal_kwargs:
    its options, e.g. legal_prediction="hold")."""
    pursuer = predictive.SelfAdaptivePursuer(
        horizon, search=search, beam_width=beam_width, legal=legal,
        preferences=learned_table() if table is None else table, **legal_kwargs)
    pursuer.speed_now_mps = LEGAL_SPEED_NOW_MPS if legal else pursuer.speed_now_mps
    return pursuer


@contextlib.contextmanager
def one_core():
    """Runs the block pinned to one CPU (where the platform allows), then restores."""
    if not hasattr(os, "sched_getaffinity"):
        yield
        return
    before = os.sched_getaffinity(0)
    try:
        os.sched_setaffinity(0, {min(before)})
        yield
    finally:
        os.sched_setaffinity(0, before)


def decision_ms(horizon, repeats=None, search="auto", beam_width=8, legal=False, **legal_kwargs):
    """Median wall time in ms of one self_adaptive decision at `horizon` (1 .. 4) on one core,
    after a warm-up. search='auto': exhaustive up to k = 3, beam at k = 4 (the legal form:
    exhaustive at k = 1, its beam from k = 2; legal_kwargs: its options)."""
    pursuer = mid_game_pursuer(horizon, search, beam_width, legal=legal, **legal_kwargs)
    view = observer.View(EVADER_ESTIMATE, np.zeros(4), None, 0, True)
    defaults = _LEGAL_REPEATS if legal else _DEFAULT_REPEATS
    repeats = defaults.get(horizon, 10) if repeats is None else int(repeats)
    samples = []
    with one_core():
        pursuer.decide(PURSUER_POSE, view)
        for _ in range(max(1, repeats)):
            started = time.perf_counter()
            pursuer.decide(PURSUER_POSE, view)
            samples.append(time.perf_counter() - started)
    return 1e3 * statistics.median(samples)


def sample_states(count, seed=0):
    """`count` states (P pose, E pose, probabilities): E and P anywhere on the field, 1-6 m
    apart, any headings; each with its own peaked preference table."""
    rng = np.random.default_rng(seed)
    states = []
    while len(states) < count:
        evader = np.array([rng.uniform(1.0, 9.0), rng.uniform(0.5, 4.5),
                           rng.uniform(-np.pi, np.pi)])
        pursuer = np.array([rng.uniform(0.5, 9.5), rng.uniform(0.5, 4.5),
                            rng.uniform(-np.pi, np.pi)])
        if 1.0 < np.hypot(*(pursuer[:2] - evader[:2])) < 6.0:
            states.append((pursuer, evader, rng.dirichlet(np.full(11, 0.5), size=108)))
    return states


def pruned_agreement(samples=100, horizon=4, beam_width=8, seed=0):
    """Fraction of sampled states whose pruned first action equals the exhaustive one (slow:
    the exhaustive k = 4 search takes about a second a state)."""
    from pursuit_mj.pursuers import decision
    exhaustive = decision.Planner(horizon)
    pruned = decision.Planner(horizon, search="beam", beam_width=beam_width)
    agree = [exhaustive.plan(p, e, q).action == pruned.plan(p, e, q).action
             for p, e, q in sample_states(samples, seed)]
    return float(np.mean(agree))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--exhaustive-k4", action="store_true",
                        help="also time the exhaustive k = 4 search (about a second)")
    parser.add_argument("--legal", action="store_true",
                        help="also time the legal form at k = 1 and 2 (beam)")
    parser.add_argument("--agreement", type=int, default=0, metavar="N",
                        help="also measure the pruned k = 4 agreement on N sampled states")
    args = parser.parse_args(argv)
    result = {"decision_ms": {str(k): decision_ms(k) for k in (1, 2, 3, 4)}}
    result["decision_ms_exhaustive"] = {str(k): result["decision_ms"][str(k)] for k in (1, 2, 3)}
    if args.exhaustive_k4:
        result["decision_ms_exhaustive"]["4"] = decision_ms(4, repeats=3, search="exhaustive")
    if args.agreement:
        result["pruned_k4_agreement"] = pruned_agreement(args.agreement)
    if args.legal:
        result["legal_decision_ms"] = {str(k): decision_ms(k, legal=True) for k in (1, 2)}
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        for k, ms in result["decision_ms"].items():
            print(f"k = {k}: {ms:8.3f} ms" + ("  (beam)" if k == "4" else ""))
        if args.exhaustive_k4:
            print(f"k = 4 exhaustive: {result['decision_ms_exhaustive']['4']:.1f} ms")
        if args.agreement:
            print(f"pruned k = 4 agrees with exhaustive: {result['pruned_k4_agreement']:.1%}")
        for k, ms in result.get("legal_decision_ms", {}).items():
            print(f"legal k = {k}: {ms:8.3f} ms" + ("  (beam)" if k != "1" else ""))


if __name__ == "__main__":
    main()
