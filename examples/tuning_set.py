"""The legal pursuer's options chosen on the tuning set, never on Table 1 (docs/scenario.md,
"The legal pursuer").

The tuning set: the dribble task at ten start angles that Table 1 does not use, one 50-game
learning chain at each on seeds of its own (study seed 20261221), plus 200 games of the `random`
task (four 50-game chains); the legal self-adaptive pursuer against the body-aware evader, the
default foul rules and vision noise. The rule, fixed before the runs: the option with the most
wins that are not E's fouls (over both sets), among those whose own fouls are at most 10 % of
their games.

    python examples/tuning_set.py --out results/tuning --workers 2

writes OUT/<option>-<set>/ (each a study: database, report) and OUT/tuning.md, the table the
README shows, and prints it. About 10 minutes with 2 workers.
"""

import argparse
import json
import pathlib

from pursuit_mj import atomic
from pursuit_mj.experiments.study import command, config

TUNING_ANGLES_RAD = (0.1, 0.3, 0.5, 0.7, 0.85, 0.95, 1.1, 1.2, 1.3, 1.35)
SEED = 20261221
# The options compared, each a set of the predictive pursuers' keyword arguments.
OPTIONS = {
    "hold, E at its top speed": {"legal_prediction": "hold", "evader_speed": "constant"},
    "brake, E at its top speed": {"legal_prediction": "brake", "evader_speed": "constant"},
    "hold, E at its estimated speed": {"legal_prediction": "hold", "evader_speed": "estimated"},
    "brake, E at its estimated speed": {"legal_prediction": "brake",
                                        "evader_speed": "estimated"},
}
OWN_FOULS_AT_MOST = 0.10

_GAMES = {
    "dribble": f"""task = "dribble"
start_angles = {list(TUNING_ANGLES_RAD)}
games_per_chain = 50
chains_per_cell = 1
seeding = "angle_index"
""",
    "random": """task = "random"
games_per_chain = 50
chains_per_cell = 4
""",
}


def study_text(name, task, kwargs):
    """The TOML of one option's study on one set."""
    pursuer_kwargs = "\n".join(f'{key} = "{value}"' for key, value in kwargs.items())
    return f"""[study]
name = "{name}"
description = "The tuning set ({task}): the legal self-adaptive pursuer against the body-aware evader."
seed = {SEED}

[games]
{_GAMES[task]}time_limit_s = 30.0

[noise]
[noise.gaussian_pose]
sigma_xy = 0.02
sigma_theta = 0.02

[grid]
filters = ["default"]
pursuers = ["self_adaptive"]
evaders = ["body_aware"]
horizons = [1]

[pursuer_kwargs]
legal = true
{pursuer_kwargs}

[measure]
identification = false
filter = false
"""


def slug(option):
    return "-".join(word.strip(",") for word in option.split()
                    if word not in ("E", "at", "its")).replace("speed", "").strip("-")


def tally(summary):
    """(games, wins, E's fouls, P's own fouls) over a study's cells."""
    cells = summary["cells"]
    return (sum(c["ok"] for c in cells), sum(c["wins"] for c in cells),
            sum(c["evader_fouls"] for c in cells),
            sum(c["outcomes"].get("pursuer_foul", 0) for c in cells))


def table(rows):
    """The tuning table (Markdown) and the option the rule chooses."""
    lines = ["| option | tuning set: wins not E's fouls / games | random: the same | "
             "both | P's own fouls | eligible |", "|---|---|---|---|---|---|"]
    best = None
    for option, sets in rows.items():
        games = sum(t[0] for t in sets.values())
        clean = {task: t[1] - t[2] for task, t in sets.items()}
        own = sum(t[3] for t in sets.values())
        eligible = own <= OWN_FOULS_AT_MOST * games
        if eligible and (best is None or sum(clean.values()) > best[1]):
            best = (option, sum(clean.values()))
        lines.append(f"| {option} | {clean['dribble']} / {sets['dribble'][0]} | "
                     f"{clean['random']} / {sets['random'][0]} | {sum(clean.values())} | "
                     f"{own} ({100.0 * own / games:.1f} %) | {'yes' if eligible else 'no'} |")
    lines.append("")
    lines.append(f"Chosen by the rule: **{best[0]}**." if best else "No option is eligible.")
    return "\n".join(lines) + "\n", best


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default="results/tuning", help="the results' directory")
    parser.add_argument("--workers", type=int, default=None, help="worker processes")
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    rows = {}
    for option, kwargs in OPTIONS.items():
        rows[option] = {}
        for task in _GAMES:
            name = f"tuning-{slug(option)}-{task}"
            study = config.parse(study_text(name, task, kwargs), path=f"<{name}>")
            command.run_study(study, out / name, workers=args.workers, progress=False)
            summary = json.loads((out / name / "summary.json").read_text())
            rows[option][task] = tally(summary)
    text, _ = table(rows)
    atomic.write_text(out / "tuning.md", text)
    print(text, end="")


if __name__ == "__main__":
    main()
