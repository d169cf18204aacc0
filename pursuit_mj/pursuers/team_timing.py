"""Decision time of the team intercept's planner (`team.TeamPlanner`), measured as
`timing.decision_ms` measures the solo legal form's: a median over repeated decisions after a
warm-up, on one core, at a representative mid-game state.

The state is the solo benchmark's (E dribbling toward the goal with P0 2 m ahead of it, a
learned preference table, P0 at 1.2 m/s) with P1 1.4 m from P0, at 1.2 m/s too: both
pursuers' pairs with E go through the brake rule and the teammates' overlap is worked out
(none of the planner's shortcuts for players too far apart applies).
"""

import statistics
import time

import numpy as np

from pursuit_mj.pursuers import team, timing

TEAMMATE_POSE = np.array([8.6, 1.9, 3.0])


def decision_ms(repeats=500, decentralized=False, **planner_kwargs):
    """Median wall time in ms of one k = 1 team decision (the 33 x 33 joint actions; with
    decentralized, the two best responses) on one core, after a warm-up; planner_kwargs: the
    TeamPlanner's."""
    planner = team.TeamPlanner(**planner_kwargs)
    poses = np.stack([timing.PURSUER_POSE, TEAMMATE_POSE])
    speeds = (timing.LEGAL_SPEED_NOW_MPS,) * team.TEAM_SIZE
    evader, table = timing.EVADER_ESTIMATE, timing.learned_table()
    if decentralized:
        predicted = team.DecentralizedPlanner(planner).predicted_actions(speeds)

        def decide():
            planner.best_responses(poses, evader[:3], predicted, table, speeds, evader[3])
    else:
        def decide():
            planner.plan(poses, evader[:3], table, speeds, evader[3])
    samples = []
    with timing.one_core():
        decide()
        for _ in range(max(1, int(repeats))):
            started = time.perf_counter()
            decide()
            samples.append(time.perf_counter() - started)
    return 1e3 * statistics.median(samples)
