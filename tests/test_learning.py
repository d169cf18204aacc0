"""The learning itself: against a StochasticPreferenceEvader seen exactly, the self-adaptive
pursuer's preference converges to E's own distribution, and its counts are exact.

The convergence run uses a small exact world (unicycles on exact arcs, exact measurements, the
task's observation keys) so that tens of thousands of cycles fit in seconds and E's turn rate is
identified without error; the MuJoCo game checks the same bookkeeping on real physics.
"""

import dm_env
import numpy as np
import pytest
from exact_views import exact_ball_filter, exact_filter  # noqa: E402

from estimation import noise
from pursuit_mj import pursuers, suite
from pursuit_mj.evaders.stochastic import StochasticPreferenceEvader
from pursuit_mj.game import pitch, play, scenario
from pursuit_mj.game.game_state import BallState, GameState, RobotState
from pursuit_mj.pursuers import prediction, predictive
from pursuit_mj.world import robot

DT = scenario.CONTROL_PERIOD_S




class RecordingEvader(StochasticPreferenceEvader):
    """Keeps every (situation, action) it draws, game by game."""

    def reset(self, random_state):
        super().reset(random_state)
        self.games = getattr(self, "games", []) + [[]]

    def __call__(self, state):
        command = super().__call__(state)
        self.games[-1].append((self.last_situation, self.last_action))
        return command


class ExactWorld:
    """P and E as exact unicycles at 10 Hz; E dribbles (never shoots) until its ball leaves the
    field, P enters the capture zone, or 30 s pass. Start poses as the `random` task draws."""

    def __init__(self, evader, seed):
        self.evader = evader
        self.random = np.random.RandomState(seed)
        self.p_geometry = robot.default_geometry("pursuer")
        self.e_geometry = robot.default_geometry("evader")

    def reset(self):
        r = self.random
        self.e = np.array([r.uniform(1, 8), r.uniform(0.5, 4.5), r.uniform(-1.5, 1.5)])
        while True:
            self.p = np.array([r.uniform(0.5, 9.5), r.uniform(0.5, 4.5), r.uniform(-3.1, 3.1)])
            if np.hypot(*(self.p[:2] - self.e[:2])) >= 1.5:
                break
        self.p_v = self.p_w = self.e_w = 0.0
        self.t = 0.0
        self.evader.reset(np.random.RandomState(r.randint(2**31 - 1)))
        return dm_env.restart(self.observation())

    def ball(self):
        offset = self.e_geometry.dribbler_offset_m
        return self.e[0] + offset * np.cos(self.e[2]), self.e[1] + offset * np.sin(self.e[2])

    def state(self):
        bx, by = self.ball()
        return GameState(self.t, RobotState(*self.p, self.p_v, self.p_w),
                         RobotState(*self.e, scenario.EVADER_SPEED_MPS, self.e_w),
                         BallState(bx, by, 0.0, 0.0), True)

    def observation(self):
        one = lambda v: np.array([float(v)])        # noqa: E731
        return {"pursuer_pose": self.p.copy(), "pursuer_velocity": np.array([self.p_v, self.p_w]),
                "evader_pose": self.e.copy(), "evader_pose_fresh": one(1),
                "evader_pose_delay": one(0), "ball_position": np.array(self.ball()),
                "ball_position_fresh": one(1), "ball_position_delay": one(0),
                "evader_has_ball": one(1), "time": one(self.t)}

    def step(self, wheels):
        v, w = self.p_geometry.body_velocity(*wheels)
        self.p_v = float(np.clip(v, -scenario.PURSUER_SPEED_MPS, scenario.PURSUER_SPEED_MPS))
        self.p_w = float(np.clip(w, -scenario.PURSUER_MAX_OMEGA_RAD_S,
                                 scenario.PURSUER_MAX_OMEGA_RAD_S))
        command = self.evader(self.state())
        self.e_w = command.omega
        self.p = np.array(prediction.unicycle(*self.p, self.p_v, self.p_w, DT))
        self.e = np.array(prediction.unicycle(*self.e, command.v, command.omega, DT))
        self.t += DT
        bx, by = self.ball()
        front = self.e_geometry.front_face_m
        ox, oy = self.e[0] + front * np.cos(self.e[2]), self.e[1] + front * np.sin(self.e[2])
        over = (not pitch.in_field(bx, by)
                or pitch.in_zone(self.p[0], self.p[1], ox, oy, self.e[2],
                                 scenario.CAPTURE_ZONE_DEPTH_M, scenario.CAPTURE_ZONE_WIDTH_M))
        if over:
            return dm_env.termination(0.0, self.observation())
        if self.t >= scenario.TIME_LIMIT_S - 1e-9:
            return dm_env.truncation(0.0, self.observation())
        return dm_env.transition(0.0, self.observation())


def play_exact(world, pursuer, cycles):
    """Plays whole games until at least `cycles` control cycles have passed."""
    done = 0
    while done < cycles:
        pursuer.reset()
        timestep = world.reset()
        while not timestep.last():
            timestep = world.step(pursuer(timestep))
            done += 1


def total_variation(p, q):
    return 0.5 * np.abs(np.asarray(p) - np.asarray(q)).sum(axis=-1)


@pytest.mark.slow
def test_learned_preference_converges_to_the_evaders_own():
    rng = np.random.default_rng(2024)
    truth = rng.dirichlet(np.ones(scenario.NUM_ACTIONS), size=108)
    evader = RecordingEvader(truth, shoot_range_m=None)
    pursuer = predictive.SelfAdaptivePursuer(1, evader_filter=exact_filter,
                                             ball_filter=exact_ball_filter)
    play_exact(ExactWorld(evader, seed=5), pursuer, cycles=60_000)
    table = pursuer.preferences

    # Bookkeeping: every draw E made was counted once in its situation, except each game's
    # last (the game ended before P saw it): counts = c0 + c * observations, per cell.
    drawn = np.zeros(table.shape)
    for records in evader.games:
        for m, i in records[:-1]:
            drawn[m, i] += 1
    assert np.array_equal(table.counts, table.c0 + table.c * drawn)
    assert np.array_equal(table.observations, drawn.sum(axis=1))

    # Convergence: total-variation distance at most 0.1 wherever 1,000 or more were observed.
    seen = np.flatnonzero(table.observations >= 1000)
    assert seen.size >= 3, table.observations
    distance = total_variation(table.probabilities()[seen], truth[seen])
    assert distance.max() <= 0.1, dict(zip(seen.tolist(), distance.round(3).tolist()))


def test_counts_are_exact_in_the_physical_game():
    rng = np.random.default_rng(1)
    truth = rng.dirichlet(np.ones(scenario.NUM_ACTIONS), size=108)
    pursuer = predictive.SelfAdaptivePursuer(1, c0=0.5, c=2.0)
    expected = np.full((108, 11), 0.5)
    for seed in range(4):
        env = suite.load("intercept", "random", task_kwargs={
            "random": seed, "observation_noise": noise.Exact(),
            "evader": StochasticPreferenceEvader(truth, shoot_range_m=None)})
        result = play.run_game(env, pursuer)
        observed, situation = result.trajectory["observed_action"], result.trajectory["situation"]
        # Each observation counts for the situation of the cycle before it.
        for t in np.flatnonzero(observed >= 0):
            expected[situation[t - 1], observed[t]] += 2.0
    assert np.array_equal(pursuer.preferences.counts, expected)
    assert pursuer.preferences.observations.sum() == (expected - 0.5).sum() / 2.0 > 0


@pytest.mark.parametrize("gamma", [0.9])
def test_forgetting_follows_an_evader_that_changes(gamma):
    """After E switches from always action 0 to always action 10, the forgetting pursuer
    forgets action 0 (its count decays to c0: p = 1 / (11 + 1 / (1 - gamma)) = 1/21 at
    gamma 0.9) while the paper's counts still give it about the share it had."""
    before = np.zeros(scenario.NUM_ACTIONS)
    before[0] = 1.0
    after = np.zeros(scenario.NUM_ACTIONS)
    after[10] = 1.0
    results = {}
    for name, kwargs in (("self_adaptive", {}), ("dirichlet_forgetting", {"gamma": gamma})):
        pursuer = pursuers.make(name, evader_filter=exact_filter, ball_filter=exact_ball_filter,
                                **kwargs)
        counts_before = None
        for distribution in (before, after):
            evader = StochasticPreferenceEvader(distribution, shoot_range_m=None)
            play_exact(ExactWorld(evader, seed=9), pursuer, cycles=1500)
            counts_before = pursuer.preferences.observations.copy() if counts_before is None \
                else counts_before
        # Situations seen often both before and after the change.
        new = pursuer.preferences.observations - counts_before
        seen = (new >= 40) & (counts_before >= 40)
        assert seen.any()
        results[name] = pursuer.preferences.probabilities()[seen]
    forgetting, paper = results["dirichlet_forgetting"], results["self_adaptive"]
    assert np.all(forgetting.argmax(axis=1) == 10)
    assert forgetting[:, 0].max() < 1.0 / 21.0 + 0.01
    assert paper[:, 0].min() > 0.2
