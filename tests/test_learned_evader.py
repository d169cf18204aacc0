"""The learned evader: zero parameters are the rule-based evader, the shipped weights load with
numpy alone and play, bad weights files and checkpoints are refused by name, and a tiny
training run records its learning curve, resumes bit for bit, and gives weights that play."""

import dataclasses
import json
import pathlib
import shutil
import subprocess
import sys
import zipfile

import numpy as np
import pytest

from pursuit_mj import cli, evaders, pursuers, suite
from pursuit_mj.evaders import learned
from pursuit_mj.evaders.rule_based import RuleBasedEvader
from pursuit_mj.experiments import training
from pursuit_mj.game import play

REPO = pathlib.Path(__file__).resolve().parent.parent
TINY = dict(games_per_candidate=2, population=4, validation_games=2, seed=3, label="a CI run")


def _game(evader, seed=11, pursuer="pure_pursuit"):
    env = suite.load("intercept", "random", task_kwargs={"random": seed, "evader": evader})
    return play.run_game(env, pursuers.make(pursuer))


def test_the_network_has_the_prototype_form():
    assert len(learned.FEATURES) == 17 and learned.parameter_count() == 322
    env = suite.load("intercept", "random", task_kwargs={"random": 1})
    env.reset()
    x = learned.features(env.task.state)
    assert x.shape == (17,) and np.all(np.isfinite(x)) and np.all(np.abs(x) <= 1.5)
    arrays = learned.unflatten(np.arange(322.0))
    assert [arrays[k].shape for k in learned.ARRAYS] == [(16, 17), (16,), (2, 16), (2,)]
    np.testing.assert_array_equal(learned.flatten(arrays), np.arange(322.0))
    with pytest.raises(ValueError, match="322 numbers"):
        learned.unflatten(np.zeros(321))


def test_zero_parameters_are_exactly_the_rule_based_evader():
    for seed in (4, 11):
        rule = _game(RuleBasedEvader(), seed)
        zero = _game(learned.LearnedEvader(parameters=np.zeros(322)), seed)
        assert rule.outcome == zero.outcome and rule.duration == zero.duration
        for key in ("evader_pose", "evader_omega", "evader_shoot", "pursuer_pose"):
            np.testing.assert_array_equal(rule.trajectory[key], zero.trajectory[key])


def test_the_residual_changes_the_turn_and_slows_within_the_limits():
    parameters = learned.unflatten(np.zeros(322))
    parameters["b2"][:] = (3.0, -0.5)        # turn left more, drive at 1.5 (1 + tanh(-0.5))
    evader = learned.LearnedEvader(parameters=learned.flatten(parameters))
    result = _game(evader, seed=4)
    omega = result.trajectory["evader_omega"]
    shoot = result.trajectory["evader_shoot"]
    assert np.all(np.abs(omega) <= 1.0 + 1e-12)
    assert np.mean(omega[~shoot] > 0.99) > 0.5          # tanh(3) * 2 > 1: mostly at +1 rad/s
    speed = 1.5 * (1.0 + np.tanh(-0.5))
    assert abs(evader(_state(4)).v - speed) < 1e-12


def _state(seed):
    env = suite.load("intercept", "random", task_kwargs={"random": seed})
    env.reset()
    return env.task.state


def test_the_shipped_weights_load_with_numpy_alone_and_say_what_made_them():
    path = learned.default_weights_path()
    assert path.is_file() and path.stat().st_size < 50_000
    script = (f"import json, sys, numpy as np; a = np.load({str(path)!r}, allow_pickle=False); "
              "t = json.loads(str(a['training'])); v = json.loads(str(a['versions'])); "
              "print(json.dumps([a['w1'].shape, a['w2'].shape, t['against'], t['legal'], "
              "t['label'], sorted(v), [m for m in sys.modules if m.startswith(('pursuit_mj', "
              "'mujoco'))]]))")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          check=True, cwd="/")
    w1, w2, against, legal, label, versions, imported = json.loads(done.stdout)
    assert (w1, w2) == ([16, 17], [2, 16]) and (against, legal) == ("equal_preference", True)
    assert label and {"numpy", "mujoco", "cma", "python"} <= set(versions)
    assert imported == []


def test_the_learned_evader_plays_by_name():
    evader = evaders.make("learned")
    assert evader.training["against"] == "equal_preference"
    assert np.any(evader.parameters != 0)            # trained, not the rule-based evader
    result = _game(evader, seed=5, pursuer="equal_preference")
    assert result.outcome in ("capture", "ball_out", "ball_stopped", "goal", "timeout",
                              "pursuer_foul", "evader_foul")
    again = _game(evaders.make("learned"), seed=5, pursuer="equal_preference")
    np.testing.assert_array_equal(result.trajectory["evader_pose"],
                                  again.trajectory["evader_pose"])


def test_the_weights_are_in_the_wheel(tmp_path):
    source = tmp_path / "source"
    shutil.copytree(REPO, source, ignore=shutil.ignore_patterns(
        ".venv", ".git", "results", "build", "*.egg-info", "__pycache__", ".pytest_cache"))
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps",
                    "--no-build-isolation", "--wheel-dir", str(tmp_path / "dist"), str(source)],
                   check=True)
    (wheel,) = (tmp_path / "dist").glob("pursuit_mj-*.whl")
    with zipfile.ZipFile(wheel) as archive:
        data = archive.read("pursuit_mj/evaders/learned.npz")
    assert data == learned.default_weights_path().read_bytes()


def test_a_missing_or_corrupt_weights_file_is_named_and_left_alone(tmp_path):
    missing = tmp_path / "none.npz"
    with pytest.raises(learned.WeightsError, match="none.npz: no such file"):
        evaders.make("learned", weights=missing)
    assert not missing.exists()
    corrupt = tmp_path / "corrupt.npz"
    corrupt.write_bytes(b"not an npz at all")
    with pytest.raises(learned.WeightsError, match="corrupt.npz: not a readable .npz"):
        evaders.make("learned", weights=corrupt)
    assert corrupt.read_bytes() == b"not an npz at all"
    arrays = learned.unflatten(np.zeros(322))
    arrays["w2"] = np.zeros((3, 16))
    wrong = tmp_path / "wrong.npz"
    learned.save_weights(wrong, arrays, {}, {})
    before = wrong.read_bytes()
    with pytest.raises(learned.WeightsError, match=r"wrong.npz: w2 has shape \(3, 16\)"):
        learned.LearnedEvader(weights=wrong)
    assert wrong.read_bytes() == before
    np.savez(tmp_path / "partial.npz", w1=np.zeros((16, 17)))
    with pytest.raises(learned.WeightsError, match="partial.npz: lacks b1, w2, b2"):
        learned.LearnedEvader(weights=tmp_path / "partial.npz")


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """A CI training run: 2 generations of a tiny budget."""
    out = tmp_path_factory.mktemp("trained")
    config = training.TrainingConfig(generations=2, **TINY)
    result = training.train(config, out, workers=2, progress=False)
    return config, out, result


def test_a_tiny_training_records_its_curve_and_gives_weights_that_play(trained):
    config, out, result = trained
    assert result.generations == 2 and result.played == 2 * (4 * 2 + 2)
    assert set(training.FILES) <= {p.name for p in out.iterdir()}
    history = training.read_history(out / training.HISTORY)
    assert [h["generation"] for h in history] == [1, 2]
    for entry in history:
        assert 0.0 <= entry["mean_fitness"] <= entry["best_fitness"] <= 1.0
        assert 0.0 <= entry["validation"] <= 1.0 and entry["games"] == 10
    assert (out / training.CURVE).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    evader = learned.LearnedEvader(weights=out / training.WEIGHTS)
    np.testing.assert_array_equal(evader.parameters, result.parameters)
    assert evader.training["generations_done"] == 2 and evader.training["label"] == "a CI run"
    assert evader.versions["cma"] and evader.versions["numpy"] == np.__version__
    assert _game(evader, seed=2, pursuer="equal_preference").trajectory["time"].size > 0


@pytest.mark.slow
def test_a_resumed_training_equals_an_uninterrupted_one_bit_for_bit(trained, tmp_path):
    config, out, result = trained
    # Killed between generations: the first generation's checkpoint is all there is.
    first = training.train(training.TrainingConfig(generations=1, **TINY), tmp_path,
                           workers=1, progress=False)
    assert first.generations == 1
    resumed = training.train(config, tmp_path, workers=2, progress=False)
    assert resumed.played == 10                           # only the second generation
    np.testing.assert_array_equal(resumed.parameters, result.parameters)
    assert (tmp_path / training.WEIGHTS).read_bytes() == (out / training.WEIGHTS).read_bytes()
    ours, theirs = (training.read_history(p / training.HISTORY) for p in (tmp_path, out))
    for a, b in zip(ours, theirs, strict=True):
        assert {k: a[k] for k in a if k not in ("wall_s", "games_per_s")} == \
            {k: b[k] for k in b if k not in ("wall_s", "games_per_s")}
    again = training.train(config, tmp_path, workers=1, progress=False)   # nothing left
    assert again.played == 0


@pytest.mark.slow
def test_a_killed_training_resumes_to_the_uninterrupted_run(trained, tmp_path):
    """SIGKILL to train-evader's process group once a checkpoint is written; the run started
    again on its directory ends where the uninterrupted one does, bit for bit."""
    import os
    import signal
    import time

    config, out, result = trained
    killed = tmp_path / "killed"
    process = subprocess.Popen(
        [sys.executable, "-m", "pursuit_mj.cli", "train-evader", "--generations", "200",
         "--games-per-candidate", "2", "--population", "4", "--validation-games", "2",
         "--seed", "3", "--label", "a CI run", "--workers", "2", "--no-progress", "--out",
         str(killed)], cwd=REPO, start_new_session=True, stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 120
        while not (killed / training.CHECKPOINT).exists():
            assert process.poll() is None, process.stderr.read().decode()
            assert time.monotonic() < deadline, "no checkpoint in 120 s"
            time.sleep(0.01)
    finally:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
    # The checkpoint is written last each generation: the files beside it may be one newer.
    done = training.load_checkpoint(killed / training.CHECKPOINT, config)["generation"]
    assert 1 <= done < 200
    # A kill that came after more generations than the shared run has is compared with an
    # uninterrupted run one generation longer than the kill.
    reference = result.parameters
    if done >= config.generations:
        config = dataclasses.replace(config, generations=done + 1)
        reference = training.train(config, tmp_path / "whole", workers=2,
                                   progress=False).parameters
    resumed = training.train(config, killed, workers=2, progress=False)
    assert resumed.played == (config.generations - done) * 10
    np.testing.assert_array_equal(resumed.parameters, reference)


def test_a_checkpoint_of_another_configuration_is_refused_naming_what_differs(trained,
                                                                               tmp_path):
    _, out, _ = trained
    copy = tmp_path / "run"
    shutil.copytree(out, copy)
    before = (copy / training.CHECKPOINT).read_bytes()
    other = training.TrainingConfig(generations=3, **{**TINY, "seed": 4, "population": 5})
    with pytest.raises(training.TrainingError) as error:
        training.train(other, copy, workers=1, progress=False)
    assert "checkpoint.pkl is of another training configuration" in str(error.value)
    assert "population 4 there, 5 here" in str(error.value) and "seed 3 there, 4 here" in str(
        error.value)
    assert (copy / training.CHECKPOINT).read_bytes() == before
    (copy / training.CHECKPOINT).write_bytes(b"garbage")
    with pytest.raises(training.TrainingError, match="checkpoint.pkl: cannot be read"):
        training.train(training.TrainingConfig(generations=3, **TINY), copy, progress=False)
    assert (copy / training.CHECKPOINT).read_bytes() == b"garbage"


def test_bad_training_settings_are_named(capsys):
    with pytest.raises(SystemExit) as exit_:
        cli.main(["train-evader", "--generations", "0", "--out", "unused"])
    assert exit_.value.code == 2
    assert "--generations must be a whole number >= 1, got 0" in capsys.readouterr().err
    with pytest.raises(training.TrainingError, match="--generations must be a whole number >= 1"):
        training.TrainingConfig(generations=0)
    with pytest.raises(training.TrainingError, match="--against 'oracle': choose one of"):
        training.TrainingConfig(against="oracle")
    with pytest.raises(training.TrainingError, match="--legal: the legal form is the predictive"):
        training.TrainingConfig(against="pure_pursuit")
    with pytest.raises(training.TrainingError, match="--sigma0 must be a finite number > 0"):
        training.TrainingConfig(sigma0=0.0)
    assert not pathlib.Path("unused").exists()


def test_train_evader_help_shows_the_defaults(capsys):
    with pytest.raises(SystemExit):
        cli.main(["train-evader", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for flag, default in (("--games-per-candidate", "64"), ("--generations", "24"),
                          ("--population", "16"), ("--sigma0", "0.15"), ("--seed", "0"),
                          ("--against", "equal_preference"), ("--validation-games", "128")):
        assert flag in text and f"(default: {default})" in text
    assert "--no-progress" in text and "--legal, --no-legal" in text and "--backend" in text


@pytest.mark.slow
def test_the_shipped_evader_at_least_halves_the_win_rate_of_the_pursuer_it_trained_against(
        tmp_path):
    """The shipped weights against the opponent they were trained on (the legal
    equal_preference in its held form, default foul rules), on held-out `random` starts that
    training never used (a small sample of the league's, README): P's win rate against the
    learned evader is at most half of its win rate against the rule-based one, and the two
    Wilson intervals are apart."""
    from pursuit_mj.experiments import league

    config = league.LeagueConfig(pursuers=("equal_preference",),
                                 evaders=("rule_based", "learned"), games=40, angles=(),
                                 random_chains=4, legal_prediction="hold",
                                 evader_speed="constant")
    summary = league.run(config, tmp_path, workers=2, progress=False).summary
    cells = {c["evader"]: c for c in summary["starts"]["held_out"]["cells"]}
    rule, learned_ = cells["rule_based"], cells["learned"]
    assert rule["ok"] == learned_["ok"] == 160
    assert learned_["win_rate"] <= 0.5 * rule["win_rate"], (learned_, rule)
    assert learned_["win_high"] < rule["win_low"], (learned_, rule)
