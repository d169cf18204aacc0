"""A wheel built from the source tree installs without `-e` and plays, on its own and on Ray.

The wheel is built offline from a copy of the tree (no stale `build/`), installed with
`--no-deps` into a fresh venv whose site-packages holds one `.pth` line naming this venv's
site-packages, so the dependencies import but this project's editable finder is not installed
(Python processes `.pth` files only in site directories, not in paths that a `.pth` adds).
Everything then runs from a temporary directory, far from the source tree.
"""

import json
import os
import pathlib
import shutil
import subprocess
import sys
import sysconfig
import textwrap
import zipfile

import pytest

from pursuit_mj.experiments.study import store

REPO = pathlib.Path(__file__).resolve().parent.parent
MODELS = REPO / "models"
# What a build does not need: the venvs, caches and outputs of the source tree.
NOT_BUILT = shutil.ignore_patterns(".git", ".venv", "build", "dist", "results", "*.egg-info",
                                   "__pycache__", ".pytest_cache", ".hypothesis", "*.mp4", "*.gif")

PLAY = textwrap.dedent("""
    import json, sys
    import pursuit_mj
    from pursuit_mj import pursuers, run_game, suite
    from pursuit_mj.world import scene

    env = suite.load("intercept", "dribble", task_kwargs={"start_angle": 1.0, "random": 0})
    result = run_game(env, pursuers.make("self_adaptive"))
    print(json.dumps({"package": pursuit_mj.__file__, "scene": str(scene.SCENE_XML),
                      "outcome": result.outcome, "duration": result.duration,
                      "editable": [name for name in sys.modules if "editable" in name]}))
""")

# A Ray worker reports where its pursuit_mj and its scene come from.
ON_RAY = textwrap.dedent("""
    import json
    import ray

    @ray.remote
    def where():
        import pursuit_mj
        from pursuit_mj.world import scene
        return {"package": pursuit_mj.__file__, "scene": str(scene.SCENE_XML),
                "bodies": int(scene.scene_model().nbody)}

    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False)
    try:
        print(json.dumps(ray.get(where.remote())))
    finally:
        ray.shutdown()
""")

TINY_STUDY = textwrap.dedent("""
    [study]
    name = "wheel-tiny"
    seed = 0

    [games]
    task = "dribble"
    start_angles = [1.0]
    games_per_chain = 2
    chains_per_cell = 1

    [noise]
    vary = ["gaussian_pose.sigma_xy"]
    levels = [0.02]

    [noise.gaussian_pose]
    sigma_xy = 0.02
    sigma_theta = 0.02

    [grid]
    filters = ["ctrv_ukf"]
    pursuers = ["self_adaptive"]
    horizons = [1]
""")


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    """The wheel built offline from a fresh copy of the source tree."""
    root = tmp_path_factory.mktemp("wheel")
    source = root / "source"
    shutil.copytree(REPO, source, ignore=NOT_BUILT)
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps",
                    "--no-build-isolation", "--wheel-dir", str(root / "dist"), str(source)],
                   check=True)
    (built,) = (root / "dist").glob("pursuit_mj-*.whl")
    return built


@pytest.fixture(scope="module")
def installed(wheel, tmp_path_factory):
    """(python, pursuit-mj script, site-packages, a working directory) of a fresh venv holding
    only the wheel, with this venv's site-packages on its path for the dependencies."""
    root = tmp_path_factory.mktemp("venv")
    venv = root / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    python = venv / "bin" / "python"
    site = pathlib.Path(subprocess.run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        check=True, capture_output=True, text=True).stdout.strip())
    (site / "dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install", "--quiet",
                    "--no-deps", "--no-index", str(wheel)], check=True)
    work = root / "work"
    work.mkdir()
    return python, venv / "bin" / "pursuit-mj", site, work


def _run(args, cwd, timeout_s=300):
    env = {key: value for key, value in os.environ.items()
           if key not in ("PYTHONPATH", "RAY_ADDRESS")}
    env.update(PYTHONNOUSERSITE="1", MUJOCO_GL=env.get("MUJOCO_GL", "egl"))
    done = subprocess.run([str(arg) for arg in args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=timeout_s)
    assert done.returncode == 0, f"{args} exited {done.returncode}:\n{done.stderr[-3000:]}"
    return done.stdout


def test_the_wheel_holds_the_package_the_models_and_the_licence(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    models = {f"pursuit_mj/models/{path.relative_to(MODELS).as_posix()}"
              for path in MODELS.rglob("*.xml")}
    assert models >= {"pursuit_mj/models/scene.xml", "pursuit_mj/models/msl_robot/robot.xml"}
    assert models <= names, f"models missing from the wheel: {sorted(models - names)}"
    assert {"pursuit_mj/__init__.py", "pursuit_mj/cli.py", "pursuit_mj/py.typed",
            "estimation/__init__.py"} <= names
    assert not any(name.startswith(("models/", "tests/", "examples/")) for name in names)
    assert any(name.endswith(".dist-info/licenses/LICENSE") for name in names)
    entry_points = next(name for name in names if name.endswith(".dist-info/entry_points.txt"))
    assert "pursuit-mj = pursuit_mj.cli:main" in zipfile.ZipFile(wheel).read(entry_points).decode()


def test_the_installed_wheel_plays_a_game_away_from_the_source_tree(installed):
    python, _, site, work = installed
    game = json.loads(_run([python, "-c", PLAY], cwd=work))
    assert game["editable"] == []          # the source tree's editable finder stayed out
    assert pathlib.Path(game["package"]).is_relative_to(site)
    assert pathlib.Path(game["scene"]).is_relative_to(site / "pursuit_mj" / "models")
    assert game["outcome"] in ("capture", "ball_out", "ball_stopped", "goal", "timeout",
                               "pursuer_foul", "evader_foul")
    assert 0 < game["duration"] <= 30


@pytest.mark.slow
def test_the_installed_command_plays_table1(installed):
    _, command, _, work = installed
    _run([command, "table1", "--games", "1", "--angles", "1.0", "--pursuers", "self_adaptive",
          "--workers", "1", "--out", work / "table1"], cwd=work)
    table = (work / "table1" / "table1.md").read_text()
    assert "self_adaptive" in table and ("1/1" in table or "0/1" in table)


@pytest.mark.slow
def test_ray_workers_run_from_the_installed_wheel(installed):
    python, command, site, work = installed
    worker = json.loads(_run([python, "-c", ON_RAY], cwd=work).strip().splitlines()[-1])
    assert pathlib.Path(worker["package"]).is_relative_to(site)
    assert pathlib.Path(worker["scene"]).is_relative_to(site / "pursuit_mj" / "models")
    assert worker["bodies"] > 3
    study = work / "tiny.toml"
    study.write_text(TINY_STUDY)
    _run([command, "noise-study", study, "--out", work / "study", "--workers", "1",
          "--backend", "ray"], cwd=work)
    with store.Store(work / "study" / store.FILENAME) as database:
        assert database.count() == 2
        assert [run["backend"] for run in database.runs()] == ["ray"]
