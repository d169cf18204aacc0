"""The game: the settled rules and their numbers (`scenario`), the field's lines and goal
(`pitch`), the payoff's features (`features`), the situations P sorts states into
(`situations`), the true game state handed to evaders (`game_state`), the dm_control task
(`intercept`; its suite, above the evaders, is `pursuit_mj.suite`), and one game played to its
end (`play`).

`run_game`, `GameResult` and `TRAJECTORY_KEYS` are `play`'s, imported on first use.
"""

import importlib

_FROM_PLAY = ("run_game", "GameResult", "TRAJECTORY_KEYS")


def __getattr__(name):
    if name in _FROM_PLAY:
        return getattr(importlib.import_module("pursuit_mj.game.play"), name)
    raise AttributeError(f"module 'pursuit_mj.game' has no attribute {name!r}")
