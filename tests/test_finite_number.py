"""The one check of a numeric argument that every layer's constructors call."""

import math

import numpy as np
import pytest

from pursuit_mj import finite_number


@pytest.mark.parametrize("value", [2, 0.5, np.float32(1.5), np.int64(3)])
def test_a_finite_number_within_its_bound_comes_back_as_a_float(value):
    for bound in finite_number.BOUNDS:
        checked = finite_number.check("Owner", "gain", value, bound)
        assert type(checked) is float and checked == float(value)
    assert finite_number.check("Owner", "gap_m", 0, ">= 0") == 0.0
    assert finite_number.check("Owner", "angle", -2.5) == -2.5


@pytest.mark.parametrize("value, bound", [
    (math.nan, None), (math.inf, None), (-math.inf, ">= 0"), (np.float64("nan"), "> 0"),
    (-1, ">= 0"), (-1e-12, ">= 0"), (0, "> 0"), (0.0, "> 0"), (-3.0, "> 0"),
    (True, None), (np.bool_(True), ">= 0"), ("1.0", None), (None, "> 0"), ([1.0], None)])
def test_anything_else_is_refused_naming_the_owner_the_argument_and_the_rule(value, bound):
    rule = "" if bound is None else f" {bound}"
    with pytest.raises(ValueError) as refused:
        finite_number.check("BodyAwareEvader", "horizon_s", value, bound, "s")
    assert str(refused.value) == (f"BodyAwareEvader: horizon_s must be a finite number{rule} "
                                  f"(s), got {value!r}")


def test_the_message_without_a_unit_and_an_unknown_bound():
    with pytest.raises(ValueError, match=r"^Referee: pushed_out_s must be a finite number >= 0, "
                                         r"got -1$"):
        finite_number.check("Referee", "pushed_out_s", -1, ">= 0")
    with pytest.raises(ValueError, match=r"bound must be one of None, '>= 0', '> 0', got '< 0'"):
        finite_number.check("Referee", "pushed_out_s", 1.0, "< 0")


def test_the_constructors_of_every_layer_refuse_through_it():
    from pursuit_mj import evaders
    from pursuit_mj.game import capture_zone, referee
    from pursuit_mj.pursuers import braking, payoff

    for build, says in [
        (lambda: capture_zone.CaptureZone(depth_m=-0.5, evader_front_m=0.25),
         "CaptureZone: depth_m must be a finite number >= 0 (m), got -0.5"),
        (lambda: referee.Referee(foul_contact_s=math.nan),
         "Referee: foul_contact_s must be a finite number >= 0, got nan"),
        (lambda: evaders.make("rule_based", steer_gain=-1.0),
         "RuleBasedEvader: steer_gain must be a finite number >= 0, got -1.0"),
        (lambda: evaders.make("potential_field", influence_radius_m=0.0),
         "PotentialFieldEvader: influence_radius_m must be a finite number > 0, got 0.0"),
        (lambda: braking.BrakeRule.checked(braking_mps2=0.0),
         "BrakeRule: braking_mps2 must be a finite number > 0, got 0.0"),
        (lambda: payoff.Payoff(scale_m=math.inf),
         "Payoff: scale_m must be a finite number > 0 (m), got inf"),
    ]:
        with pytest.raises(ValueError) as refused:
            build()
        assert str(refused.value) == says
