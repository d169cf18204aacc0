"""How well can P name E's action at all? In-game identification against the noise of P's view,
and against what an offline smoother gets from the same measurements.

    python examples/identification_bound.py [--games 20] [--seed 1]

Plays the legal self-adaptive pursuer's chains from Table 1's start angles under the default
rules, on seeds of its own (study seed --seed; Table 1's is 0), and keeps the trajectories.
Then, over the cycles from 1 s of game time on without P-E contact (`measures.identification`'s
contact-free cycles, judged against E's true mean turn rate over each cycle, docs/scenario.md,
"Identification"), it prints:

- the in-game figure (the default CTRV IMM, the default noise, sigma 0.02 m and rad);
- the same IMM replayed on E's true poses with fresh Gaussian noise of smaller sigmas (the
  filter told the noise it gets), the games' own states and cycles: how good P's vision must
  be for a causal filter to name E's action in 80 % of the cycles;
- at the default noise, on the games' own measurements, a bound no causal filter beats: a
  fixed-interval (Rauch-Tung-Striebel) smoother over the whole game, which sees every
  measurement before and after each cycle, on the measured heading alone (filterpy's linear
  Kalman filter with a constant turn rate or a constant turn acceleration and white noise on
  the highest derivative), the best of a sweep of its noise; a cycle's rate is the smoothed
  heading's change over it.
"""

import argparse

import numpy as np
from filterpy.common import Q_discrete_white_noise
from filterpy.kalman import KalmanFilter

from estimation import filters, identification, noise, tracks
from pursuit_mj import pursuers, suite
from pursuit_mj.experiments import table1
from pursuit_mj.experiments.study import measures
from pursuit_mj.game import play, scenario

SIGMAS = (0.02, 0.01, 0.005, 0.0025)
# The smoother's sweep: (state size: 2 constant rate, 3 constant turn acceleration; the white
# noise on its highest derivative, rad^2 s^-(2 size - 1)).
SMOOTHERS = tuple((order, q) for order in (2, 3) for q in (0.3, 1.0, 3.0, 10.0, 30.0))


def play_games(games, seed):
    """The trajectories of `games` games per Table 1 start angle: the legal self-adaptive
    pursuer, one learning chain per angle, the default rules and noise."""
    trajectories = []
    for index, angle in enumerate(scenario.TABLE1_START_ANGLES_RAD):
        env = suite.load("intercept", "dribble", task_kwargs={"start_angle": angle})
        pursuer = pursuers.make("self_adaptive", legal=True)
        for number in range(games):
            env.task.seed(table1.game_seed(seed, index, number))
            trajectories.append(play.run_game(env, pursuer).trajectory)
    return trajectories


def scored(trajectories, named):
    """(contact-free cycles after 1 s, correct) over the games, with each game's observed
    actions replaced by `named` (an array per game, -1 where nothing is named) on the cycles
    where P observed one."""
    cycles = correct = 0
    for trajectory, guess in zip(trajectories, named):
        observed = np.asarray(trajectory["observed_action"])
        counted = dict(trajectory, observed_action=np.where((observed >= 0) & (guess >= 0),
                                                            guess, -1))
        n, c = measures.identification(counted, contact_free=True)
        cycles, correct = cycles + n, correct + c
    return cycles, correct


def imm_named(trajectories, sigma, rng):
    """The default IMM's observed actions on E's true poses measured afresh at sigma (m and
    rad), the filter told sigma."""
    actions = scenario.EVADER_VIRTUAL_ACTIONS_RAD_S
    named = []
    for trajectory in trajectories:
        poses = np.asarray(trajectory["evader_pose"], dtype=float).reshape(-1, 3)
        measured = tracks.measure(poses, noise.GaussianPose(sigma, sigma), rng)
        run = tracks.run_filter(filters.make("ctrv_imm", dt=scenario.CONTROL_PERIOD_S,
                                             measurement_noise=noise.GaussianPose(sigma, sigma)),
                                measured)
        guess = np.full(len(poses), -1)
        guess[1:] = identification.nearest_virtual_action(run.means[1:, 4], actions)
        named.append(guess)
    return named


def smoothed_named(trajectories, order, q, sigma=scenario.OBSERVATION_SIGMA_THETA_RAD):
    """The actions named by a fixed-interval smoother of each game's measured heading (state
    size `order`, white noise q on its highest derivative, measurement noise sigma rad)."""
    dt, actions = scenario.CONTROL_PERIOD_S, scenario.EVADER_VIRTUAL_ACTIONS_RAD_S
    named = []
    for trajectory in trajectories:
        heading = np.unwrap(np.asarray(trajectory["evader_measured"], dtype=float)[:, 2])
        kf = KalmanFilter(dim_x=order, dim_z=1)
        kf.F = np.eye(order)
        kf.F[0, 1] = dt
        if order == 3:
            kf.F[1, 2], kf.F[0, 2] = dt, 0.5 * dt * dt
        kf.H = np.eye(1, order)
        kf.R = np.array([[sigma ** 2]])
        kf.Q = Q_discrete_white_noise(order, dt, q)
        kf.x = np.zeros(order)
        kf.x[0] = heading[0]
        kf.P = np.diag([sigma ** 2] + [1.0] * (order - 1))
        means, covariances, _, _ = kf.batch_filter(heading[:, None])
        smoothed, _, _, _ = kf.rts_smoother(means, covariances)
        guess = np.full(len(heading), -1)
        guess[1:] = identification.nearest_virtual_action(np.diff(smoothed[:, 0]) / dt, actions)
        named.append(guess)
    return named


def percent(cycles, correct):
    return f"{100 * correct / max(cycles, 1):.1f} %"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--games", type=int, default=20, help="games per start angle")
    parser.add_argument("--seed", type=int, default=1,
                        help="study seed of the games (Table 1's is 0)")
    args = parser.parse_args(argv)
    if args.games < 1:
        parser.error(f"--games must be >= 1, got {args.games}")
    trajectories = play_games(args.games, args.seed)
    in_game = scored(trajectories, [np.asarray(t["observed_action"]) for t in trajectories])
    print(f"{len(trajectories)} games, {in_game[0]} contact-free cycles after 1 s\n")
    print("| P's view | filter | E's action named |")
    print("|---|---|---|")
    print(f"| in the game, sigma 0.02 | ctrv_imm (causal) | {percent(*in_game)} |")
    rng = np.random.default_rng(args.seed)
    for sigma in SIGMAS:
        print(f"| replayed, sigma {sigma:g} | ctrv_imm (causal) "
              f"| {percent(*scored(trajectories, imm_named(trajectories, sigma, rng)))} |")
    best = max((scored(trajectories, smoothed_named(trajectories, order, q)), order, q)
               for order, q in SMOOTHERS)
    (cycles, correct), order, q = best
    model = "constant rate" if order == 2 else "constant turn acceleration"
    print(f"| in the game, sigma 0.02 | whole-game smoother on the heading ({model}, q = {q:g}; "
          f"best of {len(SMOOTHERS)}) | {percent(cycles, correct)} |")


if __name__ == "__main__":
    main()
