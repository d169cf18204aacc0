"""What plays a study's games: one digest of the code, the models and the libraries that decide
a game, so that a study is never resumed by different code without saying so.

The digest covers every Python file of `pursuit_mj` and `estimation` except the ones that only
present results or drive runs (PRESENTATION: a change there leaves every game as it was), every
file under `models/`, and the versions of the libraries in LIBRARIES. A change to any of them
gives another digest; a study database records the digest it was created with
(`study.store`), and resuming it with another is refused.
"""

import functools
import hashlib
import importlib.metadata
import pathlib

from pursuit_mj import scene

ROOT = pathlib.Path(__file__).resolve().parents[2]
PACKAGES = ("pursuit_mj", "estimation")
# Files (relative to ROOT) that present results or drive runs, not games.
PRESENTATION = frozenset({
    "pursuit_mj/atomic.py", "pursuit_mj/bench.py", "pursuit_mj/cli.py", "pursuit_mj/plots.py",
    "pursuit_mj/render.py", "pursuit_mj/table1.py", "pursuit_mj/pursuers/timing.py",
    "pursuit_mj/study/__main__.py", "pursuit_mj/study/backends.py", "pursuit_mj/study/bench.py",
    "pursuit_mj/study/command.py", "pursuit_mj/study/provenance.py",
    "pursuit_mj/study/report.py", "pursuit_mj/study/store.py", "estimation/timing.py"})
LIBRARIES = ("mujoco", "dm-control", "numpy", "scipy", "filterpy")


def game_files():
    """The files the digest reads, sorted: (path relative to ROOT as text, absolute path)."""
    files = []
    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            relative = path.relative_to(ROOT).as_posix()
            if relative not in PRESENTATION:
                files.append((relative, path))
    files += [(path.relative_to(ROOT).as_posix(), path)
              for path in scene.MODELS_DIR.rglob("*") if path.is_file()]
    return sorted(files)


def library_versions():
    """{library: version} of LIBRARIES as installed ('absent' where one is not)."""
    versions = {}
    for name in LIBRARIES:
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = "absent"
    return versions


@functools.lru_cache(maxsize=None)
def code_digest():
    """16 hex digits of SHA-256 over game_files() (names and bytes) and library_versions()."""
    digest = hashlib.sha256()
    for relative, path in game_files():
        digest.update(relative.encode() + b"\0" + path.read_bytes() + b"\0")
    for name, version in library_versions().items():
        digest.update(f"{name}=={version}\0".encode())
    return digest.hexdigest()[:16]
