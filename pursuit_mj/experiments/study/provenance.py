"""What plays a study's games: one digest of the code, the models and the libraries that decide
a game, so that a study is never resumed by different code without saying so.

The digest covers whole packages, GAME_PACKAGES: every file of the world, the game and its
evaders, the pursuers, the models, `estimation`, and the study package that seeds, plays and
measures the games. What only presents or drives runs (the command line, the other experiments,
atomic file writing) lies outside them. To the files it adds the versions of the libraries in
LIBRARIES and Python's. A change to any of them gives another digest; a study database records
the digest it was created with (`study.store`), and resuming it with another is refused.
"""

import functools
import hashlib
import importlib.metadata
import importlib.util
import pathlib
import platform

GAME_PACKAGES = ("pursuit_mj.world", "pursuit_mj.game", "pursuit_mj.evaders",
                 "pursuit_mj.pursuers", "pursuit_mj.models", "estimation",
                 "pursuit_mj.experiments.study")
LIBRARIES = ("mujoco", "dm-control", "numpy", "scipy", "filterpy")


def _package_dir(name):
    spec = importlib.util.find_spec(name)
    return pathlib.Path(next(iter(spec.submodule_search_locations)))


def game_files():
    """The files the digest reads, sorted: (package-qualified path as text, absolute path), e.g.
    ('pursuit_mj.game/intercept.py', ...). Compiled caches are left out."""
    files = []
    for package in GAME_PACKAGES:
        folder = _package_dir(package)
        files += [(f"{package}/{path.relative_to(folder).as_posix()}", path)
                  for path in folder.rglob("*")
                  if path.is_file() and "__pycache__" not in path.parts]
    return sorted(files)


def library_versions():
    """{library: version} of LIBRARIES as installed ('absent' where one is not), and
    "python": the interpreter's version."""
    versions = {"python": platform.python_version()}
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


def libraries_text(versions=None):
    """'python 3.11.9, mujoco 3.3.0, dm-control 1.0.28, ...': the versions in plain text (of
    `versions`, a dict as library_versions() gives, or of this interpreter's)."""
    versions = library_versions() if versions is None else versions
    return ", ".join(f"{name} {version}" for name, version in versions.items())
