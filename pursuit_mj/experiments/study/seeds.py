"""The seeds of a study's games, of training's and of held-out ones.

A game's seed is a pure function of the study's seed and its place (its start, chain and
index): never of the filter, pursuer, horizon, noise level, worker or order of play. The seed
space has two halves: training draws below HELD_OUT_SEED_MIN, held-out studies at or above it.
"""

import functools
import hashlib

import numpy as np

from pursuit_mj.game import scenario

# The halves of the seed space: training draws its games' seeds below HELD_OUT_SEED_MIN, and a
# "held_out" study at or above it, never one of Table 1's own (default) seeds, so that a held-out
# game is one that neither training nor Table 1 ever played.
HELD_OUT_SEED_MIN = 2**31


def seed_entropy(cell, chain, seeding="start", angle_index=None):
    """What a chain's game seeds draw on besides the study's seed and the game's index, a
    tuple: for seeding "start", 32 bits of the SHA-256 of the cell's start condition (task and
    angle) and the chain; for "angle_index" (Table 1's), the start angle's place in the study's
    start angles alone (Table 1 plays one chain a cell)."""
    if seeding == "angle_index":
        return (angle_index,)
    start = int.from_bytes(hashlib.sha256(cell.start_key().encode()).digest()[:4], "big")
    return (start, chain)


def game_seed(study_seed, *parts):
    """A game's seed (an int < 2**32) from np.random.SeedSequence of (study seed, *parts):
    parts is the start's entropy, then the chain (with seeding "start") and the game index.
    It does not depend on the filter, pursuer, horizon or noise level, so every cell with the
    same start plays the same games, noise draws included (common random numbers: the cells
    differ only in what the grid varies), and never on the order of play."""
    return int(np.random.SeedSequence([study_seed, *parts]).generate_state(1)[0])


def training_seed(seed, *parts):
    """A training game's seed, below HELD_OUT_SEED_MIN: game_seed's of (seed, *parts) with the
    top bit cleared."""
    return game_seed(seed, *parts) % HELD_OUT_SEED_MIN


@functools.lru_cache(maxsize=1)
def table1_seeds():
    """The seeds of Table 1's default games (seed 0, its start angles, its games per angle)."""
    return frozenset(game_seed(0, index, game)
                     for index in range(len(scenario.TABLE1_START_ANGLES_RAD))
                     for game in range(scenario.TABLE1_GAMES))


def held_out_seed(study_seed, *parts):
    """A held-out game's seed, at or above HELD_OUT_SEED_MIN and never one of table1_seeds():
    game_seed's of (study seed, *parts) with the top bit set, drawn again (a further part
    counting the tries) where it is one of Table 1's."""
    tries = 0
    while True:
        extra = (tries,) if tries else ()
        seed = game_seed(study_seed, *parts, *extra) | HELD_OUT_SEED_MIN
        if seed not in table1_seeds():
            return seed
        tries += 1
