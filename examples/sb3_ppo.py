"""Stable-Baselines3's PPO learning P's side of the intercept game, beside PyTorch.

    .venv/bin/pip install stable-baselines3          # or: pip install -e '.[rl]'
    .venv/bin/python examples/sb3_ppo.py --steps 4096 --out results/sb3-ppo

The learner plays `pursuit_mj/InterceptDribble-v0` (P against the rule-based evader, from E's
start angle 1.0 rad) in `--envs` copies stepped in lockstep by SB3's DummyVecEnv, each wrapped in
SB3's Monitor. Actions are the ids' normalised wheel commands in [-1, 1]; the reward is P's side
of the zero-sum game: each cycle the paper's payoff J of the true state, in [0, 1], and at the
game's end +1 more if P wins, -1 if E does. It writes

    OUT/monitor.csv          one line per finished game (return r, cycles l, wall time t, the
                             game's outcome and winner), the learning log
    OUT/ppo.zip              the trained policy (`PPO.load`)
    OUT/reward_curve.png     game return and P's win rate against environment steps
    OUT/run.json             steps, wall time, steps per second, library versions

and prints the steps per second. The default install has no torch: this example needs the `rl`
extra. All randomness flows from --seed (the environments', PPO's and torch's).
"""

import argparse
import csv
import json
import pathlib
import sys
import time

from pursuit_mj.cli import positive_int

MONITOR_FILE = "monitor.csv"
ENV_ID = "pursuit_mj/InterceptDribble-v0"
# What the learning log keeps of each game's last `info`, beside SB3's return, length and time.
LOGGED_INFO = ("outcome", "winner")
# Games averaged in each point of the curve.
CURVE_WINDOW_GAMES = 20


def _seed(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {text!r}") from None
    if not 0 <= value < 2**32:
        raise argparse.ArgumentTypeError(f"expected a whole number in [0, 2**32), got {text!r}")
    return value


def parse_args(argv=None):
    parser = argparse.ArgumentParser(
        description="Train Stable-Baselines3's PPO on P's side of the intercept game.")
    parser.add_argument("--steps", type=positive_int, default=4096,
                        help="environment steps in all (0.1 s control cycles; default 4096)")
    parser.add_argument("--envs", type=positive_int, default=4,
                        help="environments stepped in lockstep (default 4)")
    parser.add_argument("--n-steps", type=positive_int, default=256,
                        help="PPO's rollout length per environment (default 256)")
    parser.add_argument("--seed", type=_seed, default=0, help="the run's seed (default 0)")
    parser.add_argument("--out", default="results/sb3-ppo", metavar="DIR",
                        help="where the log, policy, curve and run.json go")
    args = parser.parse_args(argv)
    out = pathlib.Path(args.out)
    if out.exists() and not out.is_dir():
        parser.error(f"--out {args.out!r} is a file, not a folder")
    return args


def monitor_games(path):
    """(steps at each game's end, returns, P's wins) of the learning log this example writes."""
    with open(path, newline="") as file:
        next(file)                      # Monitor's JSON header line
        games = list(csv.DictReader(file))
    lengths = [int(game["l"]) for game in games]
    returns = [float(game["r"]) for game in games]
    ends, total = [], 0
    for length in lengths:
        total += length
        ends.append(total)
    return ends, returns, [game["winner"] == "pursuer" for game in games]


def plot_curve(path, out_file, title):
    """The reward curve: game returns and their rolling mean, and P's rolling win rate, against
    environment steps."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    ends, returns, wins = monitor_games(path)
    if not ends:
        raise ValueError(f"{path}: no game finished; train for more --steps")
    window = min(CURVE_WINDOW_GAMES, len(ends))
    kernel = np.ones(window) / window
    mean_return = np.convolve(returns, kernel, mode="valid")
    win_rate = np.convolve(np.asarray(wins, float), kernel, mode="valid")
    steps = np.asarray(ends[window - 1:])
    figure, axes = plt.subplots(figsize=(7, 4))
    axes.plot(ends, returns, ".", color="0.7", markersize=3, label="one game's return")
    axes.plot(steps, mean_return, color="tab:blue", label=f"mean of the last {window} games")
    axes.set_xlabel("environment steps (0.1 s control cycles)")
    axes.set_ylabel("game return (sum of J, ±1 at the end)", color="tab:blue")
    wins_axes = axes.twinx()
    wins_axes.plot(steps, win_rate, color="tab:red", label=f"P's win rate, last {window} games")
    wins_axes.set_ylim(-0.02, 1.02)
    wins_axes.set_ylabel("P's win rate", color="tab:red")
    axes.set_title(title, fontsize=10)
    lines = axes.get_legend_handles_labels()
    more = wins_axes.get_legend_handles_labels()
    axes.legend(lines[0] + more[0], lines[1] + more[1], loc="upper left", fontsize=8)
    figure.tight_layout()
    figure.savefig(out_file, format="png", dpi=110)
    plt.close(figure)


def train(args):
    try:
        import stable_baselines3
        import torch
    except ImportError as error:
        sys.exit(f"sb3_ppo.py needs Stable-Baselines3 and PyTorch ({error}); install them with "
                 "`.venv/bin/pip install stable-baselines3` or `pip install -e '.[rl]'`")
    import gymnasium
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    import pursuit_mj.gym  # noqa: F401  (registers the ids)
    from pursuit_mj import atomic

    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    torch.manual_seed(args.seed)
    monitor_dir = out / "monitor"
    envs = make_vec_env(ENV_ID, n_envs=args.envs, seed=args.seed, monitor_dir=str(monitor_dir),
                        monitor_kwargs={"info_keywords": LOGGED_INFO})
    model = PPO("MlpPolicy", envs, n_steps=args.n_steps, batch_size=64, seed=args.seed,
                device="cpu", verbose=0)
    start = time.perf_counter()
    model.learn(total_timesteps=args.steps)
    wall_s = time.perf_counter() - start
    steps = model.num_timesteps
    envs.close()
    atomic.save(out / "ppo.zip", lambda file: model.save(file))
    # One learning log from the environments' Monitor files, in the order games ended.
    rows = []
    for part in sorted(monitor_dir.glob("*.monitor.csv")):
        with open(part, newline="") as file:
            next(file)
            rows.extend(csv.DictReader(file))
    rows.sort(key=lambda row: float(row["t"]))
    header = json.dumps({"env_id": ENV_ID, "envs": args.envs, "seed": args.seed})

    columns = ("r", "l", "t", *LOGGED_INFO)
    atomic.write_text(out / MONITOR_FILE, "#" + header + "\n" + ",".join(columns) + "\n" + "".join(
        ",".join(row[column] for column in columns) + "\n" for row in rows))
    title = f"PPO on {ENV_ID}: {steps} steps, {args.envs} envs, seed {args.seed}"
    if rows:
        atomic.save(out / "reward_curve.png",
                    lambda file: plot_curve(out / MONITOR_FILE, file, title))
    wins = sum(row["winner"] == "pursuer" for row in rows)
    run = {"env_id": ENV_ID, "steps": steps, "envs": args.envs, "n_steps": args.n_steps,
           "seed": args.seed, "wall_s": round(wall_s, 2),
           "steps_per_s": round(steps / wall_s, 1), "games": len(rows), "p_wins": wins,
           "versions": {"stable_baselines3": stable_baselines3.__version__,
                        "torch": torch.__version__, "gymnasium": gymnasium.__version__}}
    atomic.write_text(out / "run.json", json.dumps(run, indent=2) + "\n")
    print(f"sb3_ppo: {steps} steps in {wall_s:.1f} s ({steps / wall_s:.0f} steps/s), "
          f"{len(rows)} games finished, P won {wins}; results in {out}/")
    return run


def main(argv=None):
    return train(parse_args(argv))


if __name__ == "__main__":
    main()
