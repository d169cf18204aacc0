"""The study file: its schema, the messages for bad input (file, line, key, what is allowed),
the grid of cells and the games' seeds."""

import pathlib

import pytest

from pursuit_mj.experiments.study import config

EXAMPLES = pathlib.Path(__file__).resolve().parent.parent / "examples"

GOOD = """\
[study]
name = "t"
seed = 3

[games]
task = "dribble"
start_angles = [0.6, 1.0]
games_per_chain = 4

[noise]
vary = ["gaussian_pose.sigma_xy", "gaussian_pose.sigma_theta"]
levels = [0.0, 0.1]

[noise.gaussian_pose]
sigma_xy = 0.02
sigma_theta = 0.02

[noise.dropout]
p = 0.1

[grid]
filters = ["ctrv_ukf", "finite_difference"]
pursuers = ["self_adaptive", "pure_pursuit"]
horizons = [1, 2]
"""


def _error(text, tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(config.StudyError) as info:
        config.load(path)
    return str(info.value)


@pytest.mark.parametrize("name", ["small-study.toml", "full-study.toml", "table1.toml",
                                  "table1-foul-aware.toml"])
def test_the_shipped_examples_are_valid(name):
    study = config.load(EXAMPLES / name)
    assert study.cells() and study.total_games > 0


def test_the_grid_has_every_combination_once_and_a_steering_law_has_no_horizon():
    study = config.parse(GOOD)
    cells = study.cells()
    # 2 levels x 2 filters x (self_adaptive x 2 horizons + pure_pursuit) x 2 angles
    assert len(cells) == 2 * 2 * 3 * 2
    assert len({c.cell_id for c in cells}) == len(cells)
    assert {c.horizon for c in cells if c.pursuer == "pure_pursuit"} == {None}
    level = [c for c in cells if c.noise_level == 0.1][0]
    assert dict(level.noise) == {"gaussian_pose": (("sigma_theta", 0.1), ("sigma_xy", 0.1)),
                                 "dropout": (("p", 0.1),)}
    assert [s for s, _ in level.noise] == ["gaussian_pose", "dropout"]      # order as written
    assert level.assumed_noise == level.noise
    nominal = config.parse(GOOD.replace('levels = [0.0, 0.1]',
                                        'levels = [0.0, 0.1]\nfilter_assumes = "nominal"'))
    assert all(dict(c.assumed_noise)["gaussian_pose"] == (("sigma_theta", 0.02), ("sigma_xy", 0.02))
               for c in nominal.cells())


def test_seeds_depend_on_the_start_chain_and_game_only():
    study = config.parse(GOOD)
    units = study.units()
    by_start = {}
    for unit in units:
        seeds = tuple(unit.seed(g) for g in range(unit.games))
        by_start.setdefault(unit.cell.start_key(), set()).add(seeds)
    # every filter, pursuer, horizon and level at one start plays the same games
    assert all(len(s) == 1 for s in by_start.values()) and len(by_start) == 2
    seeds = [u.seed(g) for u in units for g in range(u.games)]
    assert len(set(seeds)) == 2 * 4
    # listing the angles in another order changes no game's seed
    swapped = config.parse(GOOD.replace("[0.6, 1.0]", "[1.0, 0.6]"))
    assert sorted(u.seed(0) for u in swapped.units()) == sorted(u.seed(0) for u in units)
    assert config.parse(GOOD.replace("seed = 3", "seed = 4")).units()[0].seed(0) != units[0].seed(0)


def test_a_digest_changes_with_what_decides_the_games_only():
    study = config.parse(GOOD)
    assert config.parse(GOOD.replace('name = "t"', 'name = "renamed"')).digest() == study.digest()
    assert config.parse(GOOD.replace("games_per_chain = 4", "games_per_chain = 5")).digest() \
        != study.digest()


@pytest.mark.parametrize("old, new, line, expect", [
    ('seed = 3', 'seed = 3\ncolour = "red"', 4, "[study] colour: unknown key; allowed keys: name"),
    ('task = "dribble"', 'task = "penalty"', 6,
     "[games] task: must be one of dribble, shot, random"),
    ('games_per_chain = 4', 'games_per_chain = "4"', 8, "must be a whole number, got a string"),
    ('games_per_chain = 4', 'games_per_chain = 0', 8,
     "[games] games_per_chain: must lie in [1, 10000], got 0"),
    ('games_per_chain = 4', 'games_per_chain = 2.5', 8, "must be a whole number"),
    ('start_angles = [0.6, 1.0]', 'start_angles = [0.6, 9.0]', 7, "start_angles[1] must lie in"),
    ('levels = [0.0, 0.1]', 'levels = [0.0, -0.1]', 12, "out of range for gaussian_pose.sigma_xy"),
    ('p = 0.1', 'p = 1.5', 19, "[noise.dropout] p: must lie in [0.0, 1.0], got 1.5"),
    ('p = 0.1', 'q = 0.1', 19, "[noise.dropout] q: unknown key; allowed keys: p"),
    ('[noise.dropout]', '[noise.blur]', 18, "[noise.blur]: unknown noise stage 'blur'"),
    ('"ctrv_ukf", ', '"kalman", ', 22, "unknown filter 'kalman'; allowed: ctrv_ukf"),
    ('"pure_pursuit"]', '"hunter"]', 23, "unknown pursuer 'hunter'"),
    ('horizons = [1, 2]', 'horizons = [1, 5]', 24, "horizons[1] must lie in [1, 4]"),
    ('horizons = [1, 2]', 'horizons = 1', 24, "must be a list of a whole number, got a whole"),
    ('vary = ["gaussian_pose.sigma_xy", ', 'vary = ["latency.n_cycles", ', 11,
     "varies stage 'latency', which has no table"),
    ('[grid]', '[grids]', 21, "[grids]: unknown table; allowed tables: study, games"),
    ('seed = 3\n', '', 1, "[study] seed: missing (required)"),
    ('task = "dribble"', 'task = "random"', 7, "not allowed with task = \"random\""),
    ('sigma_theta = 0.02\n', '', 14, "[noise.gaussian_pose] sigma_theta: missing"),
])
def test_a_bad_file_names_the_file_the_line_the_key_and_what_is_allowed(
        tmp_path, old, new, line, expect):
    assert old in GOOD
    message = _error(GOOD.replace(old, new, 1), tmp_path)
    errors = [e for e in message.splitlines() if expect in e]     # one line per mistake
    assert errors, message
    assert errors[0].startswith(f"{tmp_path / 'bad.toml'}:{line}: "), message


def test_a_missing_table_bad_toml_and_a_missing_file(tmp_path):
    text = GOOD[:GOOD.index("[grid]")]
    assert "missing table [grid]" in _error(text, tmp_path)
    assert "not valid TOML" in _error(GOOD + "\n[study\n", tmp_path)
    assert "line" in _error(GOOD + "\n[study\n", tmp_path)
    with pytest.raises(config.StudyError, match="cannot read the study file"):
        config.load(tmp_path / "absent.toml")


def test_locate_follows_headers_and_quoted_keys():
    text = 'a = 1\n[x]\n"b" = 2\n[x.y]  # comment\nb = 3\n'
    assert config.locate(text, "", "a") == 1
    assert config.locate(text, "x", "b") == 3
    assert config.locate(text, "x.y", "b") == 5
    assert config.locate(text, "x.y", "absent") == 4
    assert config.locate(text, "z", "b") is None


def test_every_mistake_is_reported_at_once_with_its_file_line_and_key(tmp_path):
    text = (GOOD.replace("seed = 3", "seed = -1").replace('task = "dribble"', 'task = "drible"')
            .replace('"finite_difference"]', '"kalman"]').replace("horizons = [1, 2]",
                                                                  "horizons = [1, 9]"))
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(config.StudyError) as info:
        config.load(path)
    errors = info.value.errors
    assert len(errors) == 4, errors
    expected = [(3, "[study] seed"), (6, "[games] task"), (22, "[grid] filters"),
                (24, "[grid] horizons")]
    for message, (line, key) in zip(errors, expected):
        assert message.startswith(f"{path}:{line}: {key}: "), message
    assert str(info.value) == "\n".join(errors)


def test_the_command_prints_every_mistake(tmp_path, capsys):
    from pursuit_mj import cli

    path = tmp_path / "bad.toml"
    path.write_text(GOOD.replace("seed = 3", "seed = -1").replace("games_per_chain = 4",
                                                                  "games_per_chain = 0"))
    assert cli.main(["noise-study", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "[study] seed" in err[0] and "[games] games_per_chain" in err[1]
    assert not (tmp_path / "out").exists()


def test_task_and_pursuer_keyword_arguments_are_checked_and_part_of_the_identity():
    base = config.parse(GOOD)
    with_kwargs = config.parse(GOOD + '\n[task_kwargs]\nshot_speed_mps = 4.0\n'
                               '\n[pursuer_kwargs.self_adaptive]\nstep_s = 0.5\n')
    assert base.digest() != with_kwargs.digest()
    cells = {c.pursuer: c for c in with_kwargs.cells()}
    assert dict(cells["self_adaptive"].task_kwargs) == {"shot_speed_mps": 4.0}
    assert dict(cells["self_adaptive"].pursuer_kwargs) == {"step_s": 0.5}
    assert cells["pure_pursuit"].pursuer_kwargs == ()
    # without keyword arguments a cell keeps the id it always had
    assert "task_kwargs" not in base.cells()[0].key()
    for extra, expect in (("[task_kwargs]\nno_such = 1\n", "unknown task keyword"),
                          ("[task_kwargs]\nstart_angle = 1.0\n", "the study's own"),
                          ("[pursuer_kwargs]\nstep_s = 0.5\n",
                           "'pure_pursuit' takes no keyword argument(s) step_s"),
                          ("[pursuer_kwargs.minimax]\nc = 1.0\n", "not a pursuer of the grid")):
        with pytest.raises(config.StudyError) as info:
            config.parse(GOOD + "\n" + extra)
        assert expect in str(info.value), (extra, str(info.value))


def test_a_study_without_a_noise_grid_has_one_level():
    text = GOOD.replace('vary = ["gaussian_pose.sigma_xy", "gaussian_pose.sigma_theta"]\n'
                        'levels = [0.0, 0.1]\n', "")
    study = config.parse(text)
    assert study.vary == () and study.levels == (0.0,)
    assert len(study.cells()) == 2 * (2 + 1) * 2
    with pytest.raises(config.StudyError, match="levels need vary"):
        config.parse(text.replace("[noise]\n", "[noise]\nlevels = [0.1]\n"))


def test_table1_seeding_follows_the_angle_index():
    text = GOOD.replace("games_per_chain = 4", 'games_per_chain = 4\nseeding = "angle_index"')
    study = config.parse(text)
    unit = next(u for u in study.units() if u.cell.start_angle_rad == 1.0)
    assert unit.seed(2) == config.game_seed(3, 1, 2)
    with pytest.raises(config.StudyError, match="one chain a cell"):
        config.parse(text.replace("games_per_chain = 4", "games_per_chain = 4\n"
                                  "chains_per_cell = 2"))


def test_the_table1_example_is_the_study_table1_plays():
    from pursuit_mj.experiments import table1

    assert config.load(EXAMPLES / "table1.toml").digest() == table1.Table1Config().study().digest()


def test_the_foul_aware_example_plays_table1s_legal_games_against_both_evaders():
    """examples/table1-foul-aware.toml: its rule-based cells are `make demo`'s Table 1 (the
    legal pursuers, the same seeds), its foul-aware cells the same games against the other
    evader."""
    from pursuit_mj.experiments import table1

    study = config.load(EXAMPLES / "table1-foul-aware.toml")
    demo = table1.Table1Config(pursuer_kwargs={"legal": True}).study()
    seeds = {(u.cell.pursuer, u.cell.start_angle_rad): [u.seed(g) for g in range(u.games)]
             for u in demo.units()}
    units = study.units()
    assert {u.cell.evader for u in units} == {"rule_based", "foul_aware"}
    for unit in units:
        assert unit.cell.pursuer_kwargs == (("legal", True),)
        assert [unit.seed(g) for g in range(unit.games)] == seeds[
            (unit.cell.pursuer, unit.cell.start_angle_rad)]


def test_every_name_of_the_study_is_importable_from_config_as_it_was():
    """The study's data live in modules of their own (schema, lines, grid, seeds, keywords);
    `config` still gives every name its callers import from it, the same objects."""
    from pursuit_mj.experiments.study import grid, keywords, lines, schema, seeds

    homes = {schema: ("SCHEMA", "Field", "TASKS", "FILTER_ASSUMES", "SEEDINGS",
                      "DEFAULT_FILTER", "DEFAULT_EVADER", "NOISE_STAGES"),
             lines: ("locate",), grid: ("Study", "Cell", "Unit", "digest"),
             seeds: ("HELD_OUT_SEED_MIN", "game_seed", "training_seed", "held_out_seed",
                     "table1_seeds", "seed_entropy"),
             keywords: ("check_task_kwargs", "check_pursuer_kwargs", "check_evader_kwargs")}
    for module, names in homes.items():
        for name in names:
            assert getattr(config, name) is getattr(module, name), (module.__name__, name)
    assert set(config.__all__) >= {n for names in homes.values() for n in names} | {
        "load", "parse", "StudyError"}
