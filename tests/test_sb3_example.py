"""The README's Stable-Baselines3 example trains PPO beside PyTorch to its end, in a fresh Python
as a user runs it (where torch's triton loads after the physics, a GL library loaded on import
used to kill the process). Skipped where Stable-Baselines3 is not installed: it is the optional
`rl` extra, not the default install."""

import csv
import json
import pathlib
import subprocess
import sys

import pytest

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "sb3_ppo.py"


def test_the_example_refuses_a_bad_argument_by_name():
    done = subprocess.run([sys.executable, str(EXAMPLE), "--steps", "0"], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 2
    assert "--steps" in done.stderr and "> 0" in done.stderr


@pytest.mark.slow
def test_ppo_trains_on_the_pursuer_env_and_writes_its_log_policy_and_curve(tmp_path):
    pytest.importorskip("stable_baselines3", reason="Stable-Baselines3 is not installed (the "
                        "optional rl extra: pip install -e '.[rl]')")
    out = tmp_path / "ppo"
    done = subprocess.run([sys.executable, str(EXAMPLE), "--steps", "512", "--envs", "2",
                           "--n-steps", "128", "--out", str(out)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    run = json.loads((out / "run.json").read_text())
    assert run["steps"] == 512 and run["steps_per_s"] > 0
    with open(out / "monitor.csv", newline="") as file:
        next(file)
        games = list(csv.DictReader(file))
    assert len(games) == run["games"] > 0
    assert {game["winner"] for game in games} <= {"pursuer", "evader", "None"}
    assert sum(int(game["l"]) for game in games) <= 512
    assert (out / "ppo.zip").stat().st_size > 0
    assert (out / "reward_curve.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
