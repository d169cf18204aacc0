"""The outcome vocabulary of every experiment's tables: the game's outcome names (the task's
`intercept.OUTCOMES`, in its order), the letter each is written as in a results table, and the
two kinds of P's win every table keeps apart: its interceptions (`referee.INTERCEPTIONS`:
capture, ball out, ball stopped, P's own doing) and E's fouls (evader_foul: E ran into P).

An outcome the task gains later and this table lacks is written out in full, never dropped.
"""

from pursuit_mj.game import intercept, referee

NAMES = intercept.OUTCOMES
PURSUER_WINS = intercept.PURSUER_WINS
INTERCEPTIONS = referee.INTERCEPTIONS
EVADER_FOUL = "evader_foul"
# What a table says of the two kinds of P's win.
KINDS_TEXT = ("interceptions (capture, ball out, ball stopped: P's own doing) and E's fouls "
              "(evader_foul: E ran into P)")
LETTERS = {"capture": "c", "ball_out": "o", "ball_stopped": "s", "goal": "g", "timeout": "t",
           "pursuer_foul": "fp", "evader_foul": "fe"}


def letter(name):
    """The letter `name` is written as ('c' for 'capture'); the name itself where it has none."""
    return LETTERS.get(name, name)


def order(names):
    """`names` in the vocabulary's order (the task's), any unknown ones after them, sorted."""
    known = [n for n in NAMES if n in names]
    return known + sorted(set(names) - set(known))


def counts(outcomes):
    """'3c 1o 46g': how often each outcome occurs in `outcomes`, in the vocabulary's order."""
    tally = {}
    for name in outcomes:
        tally[name] = tally.get(name, 0) + 1
    return " ".join(f"{tally[n]}{letter(n)}" for n in order(tally))


def wins_by_kind(outcomes):
    """(interceptions, E's fouls): how many of `outcomes` (names) are each kind of P's win."""
    names = list(outcomes)
    return sum(n in INTERCEPTIONS for n in names), sum(n == EVADER_FOUL for n in names)


def legend():
    """'c capture, o ball out, ...': the letters of the task's outcomes, for a table's note."""
    return ", ".join(f"{letter(n)} {n.replace('_', ' ')}" for n in NAMES)
