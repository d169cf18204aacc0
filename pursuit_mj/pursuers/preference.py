"""E's action preference as P estimates it (paper, section 3, Eqs. 8-10).

Counts x_mi per situation m and virtual action i start at c0; each observation of action i in
situation m adds c: x_mi + c -> x_mi (Eq. 9); p_m(u_i) = x_mi / sum_j x_mj (Eqs. 8 and 10).
With `forgetting` gamma < 1 the evidence in the observed situation first decays toward the
prior, x_m <- c0 + gamma (x_m - c0), for evaders that change (gamma = 1 is the paper's).

The table saves to a small JSON file that a person can read: a header, then one line of counts
per situation. A save writes a temporary file beside the target and replaces the target only
once the new file is complete, so a failed save leaves the old file as it was.
"""

import json
import os
import pathlib
import tempfile

import numpy as np

from pursuit_mj import finite_number

FORMAT = "pursuit-mj preference table"
VERSION = 1


class PreferenceFileError(ValueError):
    """A preference file is missing, truncated, foreign or inconsistent; the message names it."""


class PreferenceTable:
    """Counts (situations x actions) of E's observed virtual actions, with the paper's c0 and c.

    `counts` (float array) and `observations` (int array: updates per situation) are the state;
    `probabilities()` gives p_m(u_i), every row summing to 1 (uniform where a row is all zero,
    which only c0 = 0 allows).
    """

    def __init__(self, situations=108, actions=11, c0=1.0, c=1.0, forgetting=1.0):
        for name, value in (("situations", situations), ("actions", actions)):
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
                raise ValueError(f"{name} must be a positive integer, got {value!r}")
        for name, value in (("c0", c0), ("c", c)):
            finite_number.check("PreferenceTable", name, value, ">= 0")
        if not (_is_number(forgetting) and 0.0 < forgetting <= 1.0):
            raise ValueError(f"forgetting must be a number in (0, 1], got {forgetting!r}")
        self.c0, self.c, self.forgetting = float(c0), float(c), float(forgetting)
        self.counts = np.full((int(situations), int(actions)), self.c0)
        self.observations = np.zeros(int(situations), dtype=np.int64)

    @property
    def shape(self):
        return self.counts.shape

    def __repr__(self):
        return (f"PreferenceTable(situations={self.shape[0]}, actions={self.shape[1]}, "
                f"c0={self.c0}, c={self.c}, forgetting={self.forgetting}, "
                f"observations={int(self.observations.sum())})")

    def __eq__(self, other):
        if not isinstance(other, PreferenceTable):
            return NotImplemented
        return ((self.c0, self.c, self.forgetting) == (other.c0, other.c, other.forgetting)
                and np.array_equal(self.counts, other.counts)
                and np.array_equal(self.observations, other.observations))

    def probabilities(self, situation=None):
        """p_m(u_i) (Eq. 10): (situations, actions), or (actions,) for one situation m."""
        if situation is None:
            return self._all_probabilities()
        return self._rows_probabilities(self.counts[self._check_situation(situation)])

    def _rows_probabilities(self, counts):
        if counts.ndim == 1:        # one row, every decision: the same numbers, fewer calls
            total = float(counts.sum())
            if total > 0.0:
                return counts / total
            return np.full_like(counts, 1.0 / self.shape[1])
        total = counts.sum(axis=-1, keepdims=True)
        uniform = np.full_like(counts, 1.0 / self.shape[1])
        positive = total > 0.0      # counts >= 0: an empty row divides by 1, warning-free
        return np.where(positive, counts / np.where(positive, total, 1.0), uniform)

    def _all_probabilities(self):
        # The whole table every decision, but an update changes one row: keep the last table
        # and work out again only the rows whose counts changed since (row by row the same
        # arithmetic, so the same numbers). `counts` may be changed from outside: compared,
        # not tracked.
        counts = self.counts
        cache = getattr(self, "_probabilities_cache", None)
        if (cache is None or type(counts) is not np.ndarray or counts.ndim != 2
                or cache[0].shape != counts.shape or cache[0].dtype != counts.dtype):
            p = self._rows_probabilities(counts)
            if type(counts) is np.ndarray and counts.ndim == 2:
                self._probabilities_cache = (counts.copy(), p.copy())
            return p
        seen, p = cache
        changed = np.flatnonzero((counts != seen).any(axis=1))
        if changed.size:
            rows = counts[changed]
            p[changed] = self._rows_probabilities(rows)
            seen[changed] = rows
        return p.copy()

    def update(self, situation, action):
        """Eq. 9 for the observed virtual action `action` (index) in situation `situation`."""
        m = self._check_situation(situation)
        if isinstance(action, bool) or not isinstance(action, (int, np.integer)) or not (
                0 <= action < self.shape[1]):
            raise ValueError(f"action must be an index in [0, {self.shape[1]}), got {action!r}")
        if self.forgetting < 1.0:
            row = self.counts[m]
            row -= self.c0
            row *= self.forgetting
            row += self.c0
        self.counts[m, action] += self.c
        self.observations[m] += 1

    def _check_situation(self, situation):
        if isinstance(situation, bool) or not isinstance(situation, (int, np.integer)) or not (
                0 <= situation < self.shape[0]):
            raise ValueError(f"situation must be an index in [0, {self.shape[0]}), "
                             f"got {situation!r}")
        return int(situation)

    def copy(self):
        """An independent copy."""
        other = PreferenceTable(*self.shape, c0=self.c0, c=self.c, forgetting=self.forgetting)
        other.counts[:] = self.counts
        other.observations[:] = self.observations
        return other

    # Files ----------------------------------------------------------------------------------

    def to_text(self):
        """The file's text: JSON, a header then one line of counts per situation."""
        header = {"format": FORMAT, "version": VERSION, "situations": self.shape[0],
                  "actions": self.shape[1], "c0": self.c0, "c": self.c,
                  "forgetting": self.forgetting,
                  "observations": self.observations.tolist()}
        lines = ["{"]
        lines += [f"  {json.dumps(key)}: {json.dumps(value)}," for key, value in header.items()]
        rows = [json.dumps(row) for row in self.counts.tolist()]
        lines.append('  "counts": [')
        lines += [f"    {row}," for row in rows[:-1]] + [f"    {rows[-1]}"]
        lines += ["  ]", "}", ""]
        return "\n".join(lines)

    def save(self, path):
        """Writes the table to `path` (see the module docstring): all or nothing."""
        path = pathlib.Path(os.fspath(path))
        text = self.to_text()
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                _write(f, text)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, path)
        except BaseException:
            try:
                os.unlink(tmp)
            except FileNotFoundError:
                pass
            raise

    @classmethod
    def load(cls, path):
        """The table saved at `path`; raises PreferenceFileError naming the file when it is
        missing, truncated, not a preference table, of another version, or inconsistent."""
        path = pathlib.Path(os.fspath(path))
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as error:
            raise PreferenceFileError(f"cannot read preference file {path}: {error}") from error
        try:
            data = json.loads(text)
        except json.JSONDecodeError as error:
            raise PreferenceFileError(f"preference file {path} is truncated or not JSON: "
                                      f"{error}") from error
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise PreferenceFileError(f"{path} is not a pursuit-mj preference table (its "
                                      f"'format' is not {FORMAT!r})")
        if data.get("version") != VERSION:
            raise PreferenceFileError(f"preference file {path} has version "
                                      f"{data.get('version')!r}; this code reads {VERSION}")
        try:
            table = cls(data["situations"], data["actions"], c0=data["c0"], c=data["c"],
                        forgetting=data["forgetting"])
            counts = np.array(data["counts"], dtype=float)
            observations = np.array(data["observations"])
        except (KeyError, TypeError, ValueError) as error:
            raise PreferenceFileError(f"preference file {path} is inconsistent: "
                                      f"{error!s}") from error
        if counts.shape != table.shape or observations.shape != (table.shape[0],):
            raise PreferenceFileError(f"preference file {path} is inconsistent: counts "
                                      f"{counts.shape}, observations {observations.shape}, "
                                      f"expected {table.shape}")
        if not (np.all(np.isfinite(counts)) and np.all(counts >= 0.0)):
            raise PreferenceFileError(f"preference file {path} has counts that are negative or "
                                      f"not finite")
        if not (np.issubdtype(observations.dtype, np.integer) and np.all(observations >= 0)):
            raise PreferenceFileError(f"preference file {path} has observations that are not "
                                      f"counts")
        table.counts[:] = counts
        table.observations[:] = observations
        return table


def _write(f, text):
    """Writes text to f (a seam for the tests of an interrupted save)."""
    f.write(text)


def _is_number(value):
    return not isinstance(value, bool) and isinstance(value, (int, float, np.integer, np.floating))
