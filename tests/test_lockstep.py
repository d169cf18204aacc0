"""Games in lockstep (`game.lockstep`, `world.batch.Lockstep`): every game equals the same game
played alone by `run_game`, in every trajectory array and outcome, to the last bit."""

import numpy as np
import pytest
from game_chains import Chain as _Chain

from pursuit_mj import suite
from pursuit_mj.game import lockstep, play
from pursuit_mj.world import batch


def _mixed_chains():
    """Chains of different tasks, evaders, rules, pursuers, seeds and lengths: 16 games."""
    legal = {"legal": True}
    return [
        _Chain("dribble", [0, 1], "self_adaptive", legal, start_angle=1.0, time_limit_s=6.0),
        _Chain("shot", [2], "pure_pursuit", start_angle=0.5),
        _Chain("random", [3, 4, 5], "proportional_navigation", time_limit_s=4.0),
        _Chain("dribble", [6], "self_adaptive", start_angle=0.3, evader="body_aware",
               time_limit_s=5.0),
        _Chain("dribble", [7, 8], "equal_preference", legal, start_angle=1.3,
               evader="foul_aware", time_limit_s=5.0),
        _Chain("dribble", [9], "pure_pursuit", start_angle=0.0, contact="pass_through",
               time_limit_s=3.0),
        _Chain("shot", [10, 11], "proportional_navigation", start_angle=0.9,
               ball_deceleration_mps2=1.2),
        _Chain("random", [12, 13], "self_adaptive", legal, evader="feint", time_limit_s=3.5),
        _Chain("dribble", [14, 15], "pure_pursuit", start_angle=0.7, time_limit_s=2.0),
    ]


def _assert_same_games(alone, together):
    assert [len(c.results) for c in alone] == [len(c.results) for c in together]
    for chain, (first, second) in enumerate(zip(alone, together)):
        for game, (a, b) in enumerate(zip(first.results, second.results)):
            where = f"chain {chain} game {game}"
            assert isinstance(a, play.GameResult) and isinstance(b, play.GameResult), where
            assert (a.outcome, a.pursuer_won, a.duration, a.pursuer) == \
                (b.outcome, b.pursuer_won, b.duration, b.pursuer), where
            assert repr(a.call) == repr(b.call), where
            assert a.trajectory.keys() == b.trajectory.keys(), where
            for key, value in a.trajectory.items():
                other = b.trajectory[key]
                assert value.dtype == other.dtype and value.shape == other.shape, (where, key)
                np.testing.assert_array_equal(value, other, f"{where}: {key}")


def test_a_batch_of_one_is_the_game_played_alone():
    alone = [_Chain("dribble", [5], "self_adaptive", {"legal": True}, start_angle=0.8,
                    time_limit_s=8.0).play_alone()]
    together = [_Chain("dribble", [5], "self_adaptive", {"legal": True}, start_angle=0.8,
                       time_limit_s=8.0)]
    lockstep.play_chains(together, rows=1)
    _assert_same_games(alone, together)


def test_sixteen_mixed_games_equal_those_games_played_one_at_a_time():
    alone = [chain.play_alone() for chain in _mixed_chains()]
    together = _mixed_chains()
    lockstep.play_chains(together, rows=5)      # fewer rows than chains: rows take new chains
    _assert_same_games(alone, together)
    outcomes = {r.outcome for c in together for r in c.results}
    assert len(outcomes) >= 3, outcomes              # the mix ends in several ways
    assert sum(len(c.results) for c in together) == 16


def test_team_games_in_lockstep_equal_them_alone():
    def chains():
        return [_Chain("dribble", [0, 1], "self_adaptive", {"legal": True}, team=True,
                       start_angle=1.0, time_limit_s=3.0),
                _Chain("shot", [2], "classic", team=True, start_angle=0.4, time_limit_s=3.0)]

    alone = [chain.play_alone() for chain in chains()]
    together = chains()
    lockstep.play_chains(together, rows=2)
    _assert_same_games(alone, together)


def test_a_batch_refuses_games_of_another_scene():
    chains = [_Chain("dribble", [0], time_limit_s=1.0),
              _Chain("dribble", [1], team=True, pursuer="classic", time_limit_s=1.0)]
    with pytest.raises(ValueError, match="another layout.*as many pursuers"):
        lockstep.play_chains(chains, rows=2)


@pytest.mark.parametrize("rows", [0, -1, 2.5, True, "4"])
def test_rows_must_be_a_whole_number(rows):
    with pytest.raises(ValueError, match="rows must be a whole number >= 1"):
        lockstep.play_chains([], rows=rows)


def test_a_game_that_fails_ends_alone_and_its_chain_goes_on():
    class Broken:
        calls = 0

        def reset(self):
            pass

        def __call__(self, timestep):
            Broken.calls += 1
            if Broken.calls == 3:
                raise RuntimeError("a pursuer's bug")
            return np.array([10.0, 10.0])

    broken = _Chain("dribble", [0, 1], time_limit_s=1.0)
    broken.pursuer = Broken()
    fine = _Chain("shot", [2], time_limit_s=1.0)
    alone = _Chain("shot", [2], time_limit_s=1.0).play_alone()
    lockstep.play_chains([broken, fine], rows=2)
    assert isinstance(broken.results[0], RuntimeError)
    assert isinstance(broken.results[1], play.GameResult)      # the chain went on
    _assert_same_games([alone], [fine])


def test_lockstep_physics_refuses_bad_input():
    envs = [suite.load("intercept", "dribble") for _ in range(2)]
    for env in envs:
        env.reset()
    stepper = batch.Lockstep([env.physics for env in envs])
    with pytest.raises(ValueError, match="indices must be a sequence of ints from 0 to 1"):
        stepper.step(20, [2])
    with pytest.raises(ValueError, match="nstep must be an int >= 1"):
        stepper.step(0)
    with pytest.raises(ValueError, match="physics_list must hold one or more"):
        batch.Lockstep([])
    envs[1].physics.substep_observer = lambda physics: None
    with pytest.raises(ValueError, match="substep_observer"):
        stepper.step(20)


def test_a_pursuer_that_defines_only_its_call_plays_in_lockstep_as_alone():
    from pursuit_mj.pursuers import observer

    class Straight(observer.ObservingPursuer):
        def __call__(self, timestep):
            view, pose = self.observe(timestep)
            return self.wheels(0.3 if view.has_ball else -0.3)

    def chains():
        chain = _Chain("dribble", [0, 1], start_angle=0.4, time_limit_s=3.0)
        chain.pursuer = Straight()
        return [chain]

    alone = [chain.play_alone() for chain in chains()]
    together = chains()
    lockstep.play_chains(together, rows=1)
    _assert_same_games(alone, together)
    with pytest.raises(AttributeError, match="'ObservingPursuer' object has no attribute "
                                             "'steps'"):
        observer.ObservingPursuer()(None)      # a policy defines steps, or __call__
