"""Table 1's games under each contact rule: the paper's self-adaptive and equal-preference
pursuers, Table 1's start angles, seeds (seed 0), chains of 50 and default noise, played with
task_kwargs={"contact": ...}.

    python examples/contact_rules.py [--contact foul,play_on,pass_through] [--games 50]
                                     [--workers 2] [--csv OUT.csv]

Prints, per rule and pursuer, the wins, the outcome mix with the fouls split by side and by
reason (holding: a contact of 0.3 s; pushed out: the ball out during or just after a contact)
and the median game; with --csv, one row per game (with the referee's call).
"""

import argparse
import collections
import csv
import multiprocessing
import statistics

PURSUERS = ("self_adaptive", "equal_preference")
OUTCOMES = ("capture", "ball_out", "ball_stopped", "goal", "timeout")
COLUMNS = ("contact", "angle_rad", "pursuer", "game", "seed", "outcome", "pursuer_won",
           "duration_s", "contact_cycles", "call_reason", "call_time_s",
           "call_pursuer_closing_mps", "call_evader_closing_mps")


def play_chain(job):
    """One chain of `games` games at Table 1's angle `angle_index`: a row per game."""
    contact, angle_index, name, games = job
    from estimation import noise
    from pursuit_mj import suite
    from pursuit_mj.experiments import table1
    from pursuit_mj.experiments.study import games
    from pursuit_mj.game import play, scenario

    angle = scenario.TABLE1_START_ANGLES_RAD[angle_index]
    env = suite.load("intercept", "dribble", task_kwargs={
        "start_angle": angle, "contact": contact, "observation_noise": noise.GaussianPose(
            scenario.OBSERVATION_SIGMA_XY_M, scenario.OBSERVATION_SIGMA_THETA_RAD)})
    pursuer = games.make_pursuer(name, horizon=1)
    rows = []
    for index in range(games):
        seed = table1.game_seed(0, angle_index, index)
        env.task.seed(seed)
        result = play.run_game(env, pursuer)
        call = result.call
        rows.append({"contact": contact, "angle_rad": angle, "pursuer": name, "game": index + 1,
                     "seed": seed, "outcome": result.outcome,
                     "pursuer_won": int(result.pursuer_won),
                     "duration_s": round(result.duration, 6),
                     "contact_cycles": int(result.trajectory["contact"].sum()),
                     "call_reason": call.reason if call else "",
                     "call_time_s": round(call.time_s, 4) if call else "",
                     "call_pursuer_closing_mps":
                         round(call.contact.pursuer_closing_mps, 4) if call else "",
                     "call_evader_closing_mps":
                         round(call.contact.evader_closing_mps, 4) if call else ""})
    return rows


def summary(rows):
    """The markdown table of `rows`: one line per rule and pursuer."""
    lines = ["| contact | pursuer | wins | " + " | ".join(o.replace("_", " ") for o in OUTCOMES)
             + " | P's fouls (holding / pushed out) | E's fouls (holding / pushed out) "
               "| median game (s) |", "|---|---|---|" + "---|" * (len(OUTCOMES) + 3)]
    for contact in dict.fromkeys(r["contact"] for r in rows):
        for name in PURSUERS:
            mine = [r for r in rows if r["contact"] == contact and r["pursuer"] == name]
            if not mine:
                continue
            mix = collections.Counter(r["outcome"] for r in mine)
            why = collections.Counter((r["outcome"], r["call_reason"]) for r in mine)

            def fouls(side):
                return f"{mix[side]} ({why[side, 'holding']} / {why[side, 'pushed_out']})"

            median = statistics.median(r["duration_s"] for r in mine)
            lines.append(f"| {contact} | {name} | {sum(r['pursuer_won'] for r in mine)} of "
                         f"{len(mine)} | " + " | ".join(str(mix[o]) for o in OUTCOMES)
                         + f" | {fouls('pursuer_foul')} | {fouls('evader_foul')} "
                           f"| {median:.1f} |")
    return "\n".join(lines)


def main(argv=None):
    from pursuit_mj.game import intercept, scenario

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--contact", default=",".join(intercept.CONTACT_RULES),
                        help="comma-separated contact rules")
    parser.add_argument("--games", type=int, default=scenario.TABLE1_GAMES,
                        help="games per start angle")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--csv", help="write one row per game here")
    args = parser.parse_args(argv)
    rules = args.contact.split(",")
    for rule in rules:
        if rule not in intercept.CONTACT_RULES:
            parser.error(f"--contact must name rules of {', '.join(intercept.CONTACT_RULES)}, "
                         f"got {rule!r}")
    if args.games < 1 or args.workers < 1:
        parser.error("--games and --workers must be >= 1")
    jobs = [(rule, angle, name, args.games) for rule in rules
            for angle in range(len(scenario.TABLE1_START_ANGLES_RAD)) for name in PURSUERS]
    with multiprocessing.get_context("spawn").Pool(args.workers) as pool:
        rows = [row for chain in pool.map(play_chain, jobs) for row in chain]
    if args.csv:
        import io

        from pursuit_mj import atomic

        text = io.StringIO()
        writer = csv.DictWriter(text, COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
        atomic.write_text(args.csv, text.getvalue())
    print(summary(rows))


if __name__ == "__main__":
    main()
