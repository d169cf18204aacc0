"""Lag-one smoothing (estimation.smoothing) against the causal filter on manoeuvring tracks
whose constant-turn segments last 1.5 s (sigma 0.03 m and rad, 10 Hz). Run with -s for the
figures."""

import functools

import numpy as np
import pytest

from estimation import consistency, ctrv, filters, identification, noise, smoothing, tracks
from pursuit_mj.game.scenario import CONTROL_PERIOD_S as DT
from pursuit_mj.game.scenario import EVADER_SPEED_MPS
from pursuit_mj.game.scenario import EVADER_VIRTUAL_ACTIONS_RAD_S as ACTIONS

SIGMA, CYCLES, SETTLED_S = 0.03, 200, 1.0


@functools.lru_cache(maxsize=None)
def figures(name, runs=20, seed=5000):
    """For the causal estimate at each cycle and the smoothed one of the cycle before: omega
    RMSE and mean NEES against the truth of the state's own cycle, and identification (from
    1 s into each segment) of the turn over the cycle the newest measurement shows."""
    out = {key: {"w": [], "nees": [], "true": [], "found": []} for key in ("causal", "lag1")}
    R = noise.GaussianPose(SIGMA, SIGMA)
    for r in range(runs):
        rng = np.random.default_rng(seed + r)
        track = tracks.manoeuvring_track(rng, CYCLES, DT, EVADER_SPEED_MPS, ACTIONS,
                                         segment_s=(1.5, 1.5))
        measured = tracks.measure(track.states, R, rng)
        s = smoothing.LagOneSmoother(filters.make(name, dt=DT, measurement_noise=R))
        s.reset(measured[0])
        for k, z in enumerate(measured[1:], start=1):
            now, before = s.update(z)
            settled = track.since_switch_s[k] >= SETTLED_S - 1e-9
            for key, est, cycle in (("causal", now, k), ("lag1", before, k - 1)):
                if est is None or k < 2:
                    continue
                err = ctrv.residual_x(est.mean, track.states[cycle])
                out[key]["w"].append(err[4])
                out[key]["nees"].append(float(consistency.nees(err, est.cov)))
                if settled:     # the turn over cycle k: the causal rate at k, the smoothed at k-1
                    out[key]["true"].append(track.command_index[k])
                    out[key]["found"].append(
                        identification.nearest_virtual_action(est.mean[4], ACTIONS))
    result = {key: dict(omega_rmse=float(np.sqrt(np.mean(np.square(v["w"])))),
                        nees=float(np.mean(v["nees"])),
                        identified=identification.accuracy(v["true"], v["found"]))
              for key, v in out.items()}
    print(f"\n{name}: " + "; ".join(
        f"{key} omega RMSE {v['omega_rmse']:.3f} rad/s, NEES {v['nees']:.2f}, "
        f"identified {v['identified']:.1%}" for key, v in result.items()))
    return result


@pytest.mark.parametrize("name", ["ctrv_imm", "ctrv_ukf"])
@pytest.mark.slow
def test_smoothing_by_one_cycle_lowers_the_turn_rate_error_and_stays_consistent(name):
    f = figures(name)
    assert f["lag1"]["omega_rmse"] < 0.8 * f["causal"]["omega_rmse"]
    assert f["lag1"]["nees"] <= 10
    assert f["lag1"]["identified"] >= f["causal"]["identified"]


def test_the_first_cycle_has_nothing_to_smooth_and_other_filters_are_refused():
    R = noise.GaussianPose(SIGMA, SIGMA)
    s = smoothing.LagOneSmoother(filters.make("ctrv_ukf", dt=DT, measurement_noise=R))
    s.reset(np.zeros(3))
    now, before = s.update(np.array([0.15, 0.0, 0.0]))
    assert before is not None and now.mean.shape == before.mean.shape == (5,)
    s.reset(None)
    assert s.update(np.zeros(3))[1] is None
    with pytest.raises(ValueError, match="CTRV"):
        smoothing.LagOneSmoother(filters.make("finite_difference", dt=DT, measurement_noise=R))
