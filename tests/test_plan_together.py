"""`legal.plan_together`, the plans of many games worked out together: on seeded random
situations across the pitch and at contact (P close to E, head-on, on E's flank, standing in
E's path, in reach of E's zone), planners of mixed settings in one list, each Plan equals the
plain loop's `planner.plan(**kwargs)` to the last bit, a game's alone and in a batch of 32;
the settings key keeps what a planner holds (its capture zone, its fault margin); bad input."""

import math

import numpy as np
import pytest

from pursuit_mj import pursuers
from pursuit_mj.game import capture_zone, scenario, situations
from pursuit_mj.pursuers import PreferenceTable, braking, decision, legal

PARTITION = situations.PaperPartition()
NEAR_KINDS = ("close", "head_on", "flank", "in_path", "zone")


def make_planners():
    """name -> planner, of several settings; those not vectorized (hold, k = 2) included."""
    wide = legal.LegalPlanner(1, partition=PARTITION)
    wide.set_capture_zone(capture_zone.CaptureZone(depth_m=0.8, width_m=0.9))
    lenient = legal.LegalPlanner(1, partition=PARTITION)
    lenient.use_fault_margin(0.4)
    paper_zone = decision.Planner(1, partition=PARTITION)
    paper_zone.set_capture_zone(capture_zone.CaptureZone(depth_m=0.7))
    return {
        "default": pursuers.make("self_adaptive", legal=True).planner,
        "default_again": pursuers.make("self_adaptive", legal=True).planner,
        "wide_zone": wide,
        "lenient": lenient,
        "instant": legal.LegalPlanner(1, partition=PARTITION, acceleration_mps2=math.inf),
        "slow_evader": legal.LegalPlanner(1, partition=PARTITION, evader_speed_mps=1.0,
                                          contact_weight=1.0),
        "hold": legal.LegalPlanner(1, partition=PARTITION, prediction="hold"),
        "paper": decision.Planner(1, partition=PARTITION),
        "paper_zone": paper_zone,
    }


def random_pose(rng):
    """A pose (x m, y m, theta rad) anywhere on the pitch."""
    return np.array([rng.uniform(0.0, scenario.FIELD_LENGTH_M),
                     rng.uniform(0.0, scenario.FIELD_WIDTH_M), rng.uniform(-math.pi, math.pi)])


def near_pose(rng, evader, kind):
    """P's pose by E's (one of NEAR_KINDS)."""
    ex, ey, et = evader
    c, s = math.cos(et), math.sin(et)
    if kind == "close":
        r, a = rng.uniform(0.3, 1.5), rng.uniform(-math.pi, math.pi)
        return np.array([ex + r * math.cos(a), ey + r * math.sin(a),
                         rng.uniform(-math.pi, math.pi)])
    if kind == "head_on":
        r = rng.uniform(0.6, 3.0)
        return np.array([ex + r * c, ey + r * s, et + math.pi + rng.normal(0.0, 0.2)])
    if kind == "flank":
        r, side = rng.uniform(0.5, 1.5), rng.choice([-1.0, 1.0])
        return np.array([ex - side * r * s, ey + side * r * c,
                         et - side * math.pi / 2 + rng.normal(0.0, 0.3)])
    if kind == "in_path":
        r = rng.uniform(0.5, 2.0)
        return np.array([ex + r * c + rng.normal(0.0, 0.1), ey + r * s + rng.normal(0.0, 0.1),
                         rng.uniform(-math.pi, math.pi)])
    r = rng.uniform(0.25, 0.8)                          # "zone": just ahead of E's front
    return np.array([ex + r * c, ey + r * s, rng.uniform(-math.pi, math.pi)])


def random_preference(rng):
    """E's preference: a PreferenceTable of random counts, a table of random rows, or None."""
    pick = rng.integers(3)
    if pick == 0:
        table = PreferenceTable(PARTITION.size, scenario.NUM_ACTIONS)
        table.counts = rng.integers(0, 6, size=table.shape) + rng.random(table.shape)
        return table
    if pick == 1:
        rows = rng.random((PARTITION.size, scenario.NUM_ACTIONS)) ** 3
        return rows / rows.sum(axis=1, keepdims=True)
    return None


def random_calls(seed, count, planners):
    """count (planner, kwargs) calls, seeded: the arguments a pursuer passes, and some others
    (E's first action known, minimax)."""
    rng = np.random.default_rng(seed)
    names = sorted(planners)
    out = []
    for _ in range(count):
        name = names[rng.integers(len(names))]
        evader = random_pose(rng)
        kind = (None,) + NEAR_KINDS
        kind = kind[rng.integers(len(kind))]
        pursuer = random_pose(rng) if kind is None else near_pose(rng, evader, kind)
        kwargs = {"pursuer_pose": pursuer, "evader_pose": evader,
                  "probabilities": random_preference(rng)}
        if kwargs["probabilities"] is not None and rng.random() < 0.5:
            kwargs["situation"] = situations.situation_of(PARTITION, pursuer, evader)
        if rng.random() < 0.08:
            kwargs["evader_first_omega"] = float(rng.uniform(-1.0, 1.0))
        if rng.random() < 0.05:
            kwargs["aggregate"] = "minimax"
        if isinstance(planners[name], legal.LegalPlanner):
            standing = kind == "in_path" and rng.random() < 0.5
            kwargs["pursuer_speed_mps"] = 0.0 if standing else float(rng.uniform(0.0, 2.0))
            if rng.random() < 0.8:      # else E at its top speed
                kwargs["evader_speed_mps"] = float(rng.choice(
                    [rng.uniform(0.0, 1.5), 1.5, 0.0, rng.uniform(1.5, 2.0)]))
        out.append((planners[name], kwargs))
    return out


def assert_same(got, expected):
    """Plans equal to the last bit (the value's bits too, and the action an int)."""
    assert len(got) == len(expected)
    for a, b in zip(got, expected):
        assert (a.action, a.omega_rad_s, a.sequence, a.speed_mps) == (
            b.action, b.omega_rad_s, b.sequence, b.speed_mps)
        assert type(a.action) is int and type(a.value) is float
        assert float(a.value).hex() == float(b.value).hex()


@pytest.fixture(scope="module")
def planners():
    return make_planners()


@pytest.fixture(scope="module")
def calls(planners):
    return random_calls(2026, 320, planners)


@pytest.fixture(scope="module")
def loop(calls):
    return [planner.plan(**kwargs) for planner, kwargs in calls]


def test_mixed_settings_in_one_list_equal_the_plain_loop(calls, loop):
    assert_same(legal.plan_together(calls), loop)


@pytest.mark.parametrize("size", [1, 7, 32])
def test_batches_of_any_size_equal_the_plain_loop(calls, loop, size):
    got = []
    for start in range(0, len(calls), size):
        got += legal.plan_together(calls[start:start + size])
    assert_same(got, loop)


def test_a_game_alone_equals_its_row_in_a_batch_of_32(planners):
    batch = random_calls(7, 32, {"default": planners["default"]})
    together = legal.plan_together(batch)
    for row, call in enumerate(batch):
        assert_same(legal.plan_together([call]), [together[row]])


def test_the_calls_reach_every_event_of_the_brake_rule(planners, monkeypatch):
    kinds, outcomes = set(), braking.outcomes

    def counting(*args, **kwargs):
        out = outcomes(*args, **kwargs)
        kinds.update(np.unique(out.kind).tolist())
        return out

    monkeypatch.setattr(braking, "outcomes", counting)
    legal.plan_together(random_calls(2026, 320, planners))
    assert {braking.CAPTURE, braking.PURSUER_FAULT, braking.EVADER_FAULT, braking.STOPPED,
            braking.PLAY_ON, braking.CLEAR} <= kinds


def test_the_paper_form_and_horizon_two_go_through_too():
    planners = {"paper": decision.Planner(1, partition=PARTITION),
                "paper_k2": decision.Planner(2, partition=PARTITION),
                "legal_k2": legal.LegalPlanner(2, partition=PARTITION)}
    calls = random_calls(11, 24, planners)
    assert_same(legal.plan_together(calls), [p.plan(**kwargs) for p, kwargs in calls])
    paper = [c for c in calls if c[0] is planners["paper"]]
    assert_same(decision.plan_together(paper), [p.plan(**kwargs) for p, kwargs in paper])


def test_the_key_keeps_each_planners_zone_and_fault_margin():
    """Planners of one construction whose zone or fault margin was changed afterwards plan
    with their own, in one list."""
    base = legal.LegalPlanner(1, partition=PARTITION)
    wide = legal.LegalPlanner(1, partition=PARTITION)
    wide.set_capture_zone(capture_zone.CaptureZone(depth_m=1.2, width_m=1.2))
    lenient = legal.LegalPlanner(1, partition=PARTITION)
    lenient.use_fault_margin(2.0)               # no closing speed is a fault
    rng = np.random.default_rng(3)
    differs = set()
    for _ in range(40):
        evader = random_pose(rng)
        kwargs = {"pursuer_pose": near_pose(rng, evader, "head_on"), "evader_pose": evader,
                  "pursuer_speed_mps": float(rng.uniform(0.5, 2.0))}
        calls = [(base, kwargs), (wide, kwargs), (lenient, kwargs)]
        got = legal.plan_together(calls)
        assert_same(got, [p.plan(**kwargs) for p, kwargs in calls])
        differs |= {i for i in (1, 2) if got[i].value != got[0].value}
    assert differs == {1, 2}


def test_no_calls_give_no_plans():
    assert legal.plan_together([]) == []
    assert decision.plan_together([]) == []


@pytest.mark.parametrize("calls", [None, "plans", {"pursuer_pose": (0.0, 0.0, 0.0)}, 3])
def test_calls_that_are_not_a_list_are_refused_naming_calls(calls):
    with pytest.raises(TypeError, match="calls"):
        legal.plan_together(calls)


@pytest.mark.parametrize("bad", [
    lambda planner, kwargs: planner,
    lambda planner, kwargs: (planner,),
    lambda planner, kwargs: (planner, kwargs, kwargs),
    lambda planner, kwargs: (kwargs, planner),
    lambda planner, kwargs: (object(), kwargs),
    lambda planner, kwargs: (planner, [kwargs["pursuer_pose"], kwargs["evader_pose"]]),
])
def test_a_call_that_is_not_a_planner_and_dict_pair_is_refused_naming_calls(planners, bad):
    kwargs = {"pursuer_pose": (2.0, 2.0, 0.0), "evader_pose": (5.0, 2.5, math.pi)}
    good = (planners["default"], kwargs)
    with pytest.raises(TypeError, match=r"calls\[1\]"):
        legal.plan_together([good, bad(planners["default"], kwargs)])


def test_bad_keyword_arguments_raise_what_plan_raises(planners):
    planner = planners["default"]
    kwargs = {"pursuer_pose": (2.0, 2.0, 0.0), "evader_pose": (5.0, 2.5, math.pi)}
    with pytest.raises(TypeError, match="pursuer_speed"):
        legal.plan_together([(planner, dict(kwargs, pursuer_speed=1.0))])
    with pytest.raises(TypeError, match="evader_pose"):
        legal.plan_together([(planner, {"pursuer_pose": (2.0, 2.0, 0.0)})])
    with pytest.raises(ValueError, match="aggregate"):
        legal.plan_together([(planner, dict(kwargs, aggregate="mean"))])
    with pytest.raises(ValueError, match="probabilities"):
        legal.plan_together([(planner, dict(kwargs, probabilities=np.ones((3, 11))))])
