"""What body contact does to identification: Table 1's chains of the self-adaptive pursuer,
played once with the bodies colliding as physics and nothing more (contact="play_on") and once
with P and E passing through each other (contact="pass_through"), so that E's body does what E
commands.

    python examples/no_body_contact.py [--games 50] [--exact-vision]

Prints, per mode, the cycles after the first second in which P observed an action, how many
name E's true motion over the cycle the measurement shows (`measures.identification`), the same
over the cycles without P-E contact in that cycle or the one before, how many name E's
command, how often E's motion rounds to its command, and P's wins. The games use Table 1's
seeds, start angles and default noise.
"""

import argparse

from estimation import noise
from pursuit_mj import suite
from pursuit_mj.experiments import table1
from pursuit_mj.experiments.study import measures
from pursuit_mj.experiments.study.games import make_pursuer
from pursuit_mj.game import play, scenario


def play_chain(games, collide, exact_vision):
    """Sums over Table 1's angles: (cycles, motion named, contact-free cycles, contact-free
    motion named, body as commanded, command named, wins, games)."""
    totals = [0] * 8
    for index, angle in enumerate(scenario.TABLE1_START_ANGLES_RAD):
        kwargs = {"start_angle": angle, "contact": "play_on" if collide else "pass_through"}
        if exact_vision:
            kwargs["observation_noise"] = noise.Exact()
        env = suite.load("intercept", "dribble", task_kwargs=kwargs)
        pursuer = make_pursuer("self_adaptive", horizon=1)
        for number in range(games):
            env.task.seed(table1.game_seed(0, index, number))
            result = play.run_game(env, pursuer)
            cycles, named = measures.identification(result.trajectory)
            free, free_named = measures.identification(result.trajectory, contact_free=True)
            _, body = measures.identification(result.trajectory, truth="command", guess="motion")
            _, command = measures.identification(result.trajectory, truth="command")
            for k, value in enumerate((cycles, named, free, free_named, body, command,
                                       int(result.pursuer_won), 1)):
                totals[k] += value
    return totals


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--games", type=int, default=50, help="games per start angle")
    parser.add_argument("--exact-vision", action="store_true",
                        help="P sees E exactly (the filter still assumes the default noise)")
    args = parser.parse_args(argv)
    if args.games < 1:
        parser.error(f"--games must be >= 1, got {args.games}")
    print("| bodies | cycles | E's motion named | the same, no contact | E's command named "
          "| E's body as commanded | P wins |")
    print("|---|---|---|---|---|---|---|")
    for collide in (True, False):
        cycles, named, free, free_named, body, command, wins, games = play_chain(
            args.games, collide, args.exact_vision)
        print(f"| {'collide' if collide else 'pass through'} | {cycles} "
              f"| {100 * named / max(cycles, 1):.0f} % | {100 * free_named / max(free, 1):.0f} % "
              f"of {free} | {100 * command / max(cycles, 1):.0f} % "
              f"| {100 * body / max(cycles, 1):.0f} % | {wins} of {games} |")


if __name__ == "__main__":
    main()
