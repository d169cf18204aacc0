"""Files written whole or not at all: under a temporary name beside the target, renamed over it
when complete, so that an interrupted write never leaves a half file or loses the old one."""

import contextlib
import os
import pathlib
import tempfile


@contextlib.contextmanager
def replacing(path, suffix=""):
    """Yields a temporary path beside `path` (ending in `suffix`, for writers that look at it);
    on success it becomes `path`, with the permissions the umask gives a new file."""
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=path.parent)
    os.close(handle)
    try:
        yield temporary
        os.chmod(temporary, 0o666 & ~_umask())  # mkstemp makes 0600
        os.replace(temporary, path)
    finally:
        if os.path.exists(temporary):
            os.remove(temporary)


def save(path, write):
    """Calls write(binary file) on a temporary file, then renames it to `path`."""
    with replacing(path) as temporary, open(temporary, "wb") as file:
        write(file)


def write_text(path, text):
    save(path, lambda file: file.write(text.encode()))


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask
