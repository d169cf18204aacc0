"""The loop a CleanRL script runs, without torch: Gymnasium's synchronous vector env over an id,
each copy wrapped as CleanRL wraps it (RecordEpisodeStatistics, ClipAction), stepped with batched
actions, autoreset as Gymnasium 1.x does it, and the episode statistics each finished game
reports."""

import gymnasium
import numpy as np

import pursuit_mj.gym  # noqa: F401  (registers the ids)


def _wrapped(env):
    return gymnasium.wrappers.ClipAction(gymnasium.wrappers.RecordEpisodeStatistics(env))


def test_a_cleanrl_style_vector_loop_reports_each_finished_game():
    envs = gymnasium.vector.SyncVectorEnv(
        [lambda: _wrapped(gymnasium.make("pursuit_mj/InterceptShot-v0")) for _ in range(2)])
    envs.action_space.seed(0)
    observations, _ = envs.reset(seed=0)
    assert observations.shape == (2, 16) and np.isfinite(observations).all()
    finished = []
    for _ in range(120):
        actions = envs.action_space.sample()
        observations, rewards, terminations, truncations, infos = envs.step(actions)
        assert rewards.shape == (2,) and np.isfinite(rewards).all()
        if "episode" in infos:
            done = infos["_episode"]
            finished += [(float(infos["episode"]["r"][i]), int(infos["episode"]["l"][i]))
                         for i in np.flatnonzero(done)]
        if len(finished) >= 2:
            break
    envs.close()
    assert len(finished) >= 2
    assert all(1 <= length <= pursuit_mj.gym.MAX_EPISODE_STEPS for _, length in finished)


def test_the_same_loop_runs_on_the_batched_vector_env_with_gymnasium_s_vector_wrappers():
    """The README's snippet: `make_vec(..., vectorization_mode="vector_entry_point")`, wrapped
    as a vector env is (`gymnasium.wrappers.vector`), in the loop above."""
    envs = gymnasium.make_vec("pursuit_mj/InterceptShot-v0", num_envs=2,
                              vectorization_mode="vector_entry_point")
    envs = gymnasium.wrappers.vector.ClipAction(
        gymnasium.wrappers.vector.RecordEpisodeStatistics(envs))
    envs.action_space.seed(0)
    observations, _ = envs.reset(seed=0)
    assert observations.shape == (2, 16)
    finished = []
    for _ in range(120):
        observations, rewards, terminations, truncations, infos = envs.step(
            envs.action_space.sample())
        if "episode" in infos:
            finished += [int(infos["episode"]["l"][i]) for i in np.flatnonzero(infos["_episode"])]
        if len(finished) >= 2:
            break
    envs.close()
    assert len(finished) >= 2 and all(1 <= n <= pursuit_mj.gym.MAX_EPISODE_STEPS for n in finished)
