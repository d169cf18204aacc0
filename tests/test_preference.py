"""The preference table: Eqs. 8-10 by hand, forgetting, properties, and its file."""

import json
import os
import pathlib
import tempfile

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pursuit_mj.pursuers import preference
from pursuit_mj.pursuers.preference import PreferenceFileError, PreferenceTable


def test_counts_and_probabilities_after_a_known_sequence():
    # 2 situations x 3 actions, c0 = 1, c = 2. Observed (situation, action):
    # (0, 1), (0, 1), (0, 2), (1, 0) -> row 0: [1, 1 + 2 + 2, 1 + 2] = [1, 5, 3];
    # row 1: [1 + 2, 1, 1] = [3, 1, 1]. p = row / sum: [1/9, 5/9, 3/9] and [3/5, 1/5, 1/5].
    table = PreferenceTable(2, 3, c0=1.0, c=2.0)
    for m, i in [(0, 1), (0, 1), (0, 2), (1, 0)]:
        table.update(m, i)
    assert table.counts.tolist() == [[1, 5, 3], [3, 1, 1]]
    assert table.observations.tolist() == [3, 1]
    assert table.probabilities() == pytest.approx(np.array([[1 / 9, 5 / 9, 3 / 9],
                                                            [3 / 5, 1 / 5, 1 / 5]]))
    assert table.probabilities(1) == pytest.approx([0.6, 0.2, 0.2])


def test_paper_defaults_start_equal():
    table = PreferenceTable()
    assert table.shape == (108, 11)
    assert np.all(table.counts == 1.0)
    assert table.probabilities() == pytest.approx(np.full((108, 11), 1 / 11))


def test_forgetting_decays_toward_c0():
    # gamma = 0.5, c0 = c = 1, one situation, observed 0, 0, 1:
    # [1,1,1] -> decay (no change) -> [2,1,1]; -> decay [1.5,1,1] -> [2.5,1,1];
    # -> decay [1.75,1,1] -> [1.75,2,1].
    table = PreferenceTable(1, 3, forgetting=0.5)
    for i in (0, 0, 1):
        table.update(0, i)
    assert table.counts[0].tolist() == [1.75, 2.0, 1.0]


def test_zero_c0_gives_uniform_rows_until_observed():
    table = PreferenceTable(2, 4, c0=0.0)
    table.update(0, 3)
    assert table.probabilities().tolist() == [[0, 0, 0, 1], [0.25] * 4]


@pytest.mark.parametrize("kwargs, name", [(dict(c0=-1.0), "c0"), (dict(c=-0.5), "c"),
                                          (dict(c0=np.nan), "c0"), (dict(forgetting=0.0),
                                                                    "forgetting"),
                                          (dict(forgetting=1.5), "forgetting"),
                                          (dict(situations=0), "situations")])
def test_bad_parameters_are_refused_naming_them(kwargs, name):
    with pytest.raises(ValueError, match=name):
        PreferenceTable(**kwargs)


def test_bad_updates_are_refused():
    table = PreferenceTable(2, 3)
    with pytest.raises(ValueError, match="situation"):
        table.update(2, 0)
    with pytest.raises(ValueError, match="action"):
        table.update(0, -1)


updates = st.lists(st.tuples(st.integers(0, 4), st.integers(0, 5)), max_size=60)
positive = st.floats(0.01, 5.0)


@settings(max_examples=60, deadline=None)
@given(updates, positive, positive)
def test_rows_sum_to_one_stay_positive_and_count_exactly(observed, c0, c):
    table = PreferenceTable(5, 6, c0=c0, c=c)
    expected = np.zeros((5, 6))
    for m, i in observed:
        table.update(m, i)
        expected[m, i] += 1
    p = table.probabilities()
    assert np.allclose(p.sum(axis=1), 1.0)
    assert np.all(p > 0.0)
    assert np.allclose(table.counts, c0 + c * expected)
    assert table.observations.tolist() == expected.sum(axis=1).astype(int).tolist()


@settings(max_examples=40, deadline=None)
@given(updates, positive, positive, st.floats(0.05, 1.0))
def test_save_then_load_gives_the_same_table(observed, c0, c, gamma):
    table = PreferenceTable(5, 6, c0=c0, c=c, forgetting=gamma)
    for m, i in observed:
        table.update(m, i)
    with tempfile.TemporaryDirectory() as folder:
        path = pathlib.Path(folder) / "prefs.json"
        table.save(path)
        assert PreferenceTable.load(path) == table
        assert os.listdir(folder) == ["prefs.json"]      # no temporary file left


def test_the_file_is_small_versioned_and_readable(tmp_path):
    table = PreferenceTable()
    table.update(7, 3)
    path = tmp_path / "p.json"
    table.save(path)
    text = path.read_text()
    data = json.loads(text)
    assert data["format"] == preference.FORMAT and data["version"] == preference.VERSION
    assert (data["situations"], data["actions"], data["c0"], data["c"]) == (108, 11, 1.0, 1.0)
    lines = text.splitlines()
    assert len(lines) < 130                      # a header, then one line per situation
    assert "[1.0, 1.0, 1.0, 2.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]," in text
    assert len(text) < 10_000


def saved(tmp_path):
    table = PreferenceTable(3, 4)
    table.update(1, 2)
    path = tmp_path / "prefs.json"
    table.save(path)
    return table, path, path.read_bytes()


@pytest.mark.parametrize("damage", ["truncated", "foreign", "not_json", "version", "shape",
                                    "negative", "empty"])
def test_a_bad_file_is_refused_naming_it_and_left_as_it_was(tmp_path, damage):
    _, path, good = saved(tmp_path)
    data = json.loads(good)
    bad = {
        "truncated": good[: len(good) // 2],
        "foreign": json.dumps({"format": "something else", "version": 1}).encode(),
        "not_json": b"situation,action,count\n0,1,2\n",
        "version": json.dumps({**data, "version": 99}).encode(),
        "shape": json.dumps({**data, "counts": data["counts"][:2]}).encode(),
        "negative": json.dumps({**data, "counts": [[-1] * 4] * 3}).encode(),
        "empty": b"",
    }[damage]
    path.write_bytes(bad)
    with pytest.raises(PreferenceFileError, match=str(path).replace("\\", "\\\\")):
        PreferenceTable.load(path)
    assert path.read_bytes() == bad


def test_a_missing_file_is_named(tmp_path):
    with pytest.raises(PreferenceFileError, match="nowhere.json"):
        PreferenceTable.load(tmp_path / "nowhere.json")


def test_an_interrupted_save_leaves_the_old_file_as_it_was(tmp_path, monkeypatch):
    table, path, good = saved(tmp_path)
    table.update(0, 0)

    def write_half_then_fail(f, text):
        f.write(text[: len(text) // 2])
        raise OSError("disk full")

    monkeypatch.setattr(preference, "_write", write_half_then_fail)
    with pytest.raises(OSError, match="disk full"):
        table.save(path)
    assert path.read_bytes() == good
    assert sorted(os.listdir(tmp_path)) == ["prefs.json"]
    monkeypatch.undo()
    table.save(path)
    assert PreferenceTable.load(path) == table
