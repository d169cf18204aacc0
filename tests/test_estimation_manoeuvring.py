"""Filters on manoeuvring tracks like the rule-based evader's: constant speed, the turn rate
jumping every 1-2 s (or every 1.5 s exactly) to another of E's virtual actions. Figures for the
default filters against the finite-difference baseline; run with -s to see them.

The truth's turn rate at a cycle is the one that brought E to that pose (`tracks.Track`): the
mean turn rate over the cycle the measurement shows, which is what identification is judged
against in the game too. Scored against the turn rate E holds from that cycle on instead (a
rate no measurement yet shows), the IMM's mean NEES on 1.5 s segments is about 11."""

import functools

import numpy as np
import pytest

from estimation import consistency, ctrv, filters, identification, noise, tracks
from pursuit_mj.game.scenario import CONTROL_PERIOD_S as DT
from pursuit_mj.game.scenario import EVADER_SPEED_MPS
from pursuit_mj.game.scenario import EVADER_VIRTUAL_ACTIONS_RAD_S as ACTIONS
from pursuit_mj.pursuers import observer

CYCLES = 200                  # 20 s per track
SETTLED_S = 1.0               # identification is scored from 1 s into each constant-turn segment
STATE_DIM = 5


@functools.lru_cache(maxsize=None)
def figures(name, sigma, runs, segment_s=(1.0, 2.0), seed=2000, **kwargs):
    """omega RMSE (rad/s), identification rate, time-averaged NEES and the confusion matrix of
    filter `name` assuming the noise the tracks are measured with (sigma m and rad), on `runs`
    tracks seeded seed, seed + 1, ... whose segments last uniformly segment_s (s)."""
    w_err, true_idx, found_idx, nees = [], [], [], []
    for r in range(runs):
        rng = np.random.default_rng(seed + r)
        track = tracks.manoeuvring_track(rng, CYCLES, DT, EVADER_SPEED_MPS, ACTIONS,
                                         segment_s=segment_s)
        measured = tracks.measure(track.states, noise.GaussianPose(sigma, sigma), rng)
        f = filters.make(name, dt=DT, measurement_noise=noise.GaussianPose(sigma, sigma), **kwargs)
        run = tracks.run_filter(f, measured)
        err = ctrv.residual_x(run.means.T, track.states.T).T[1:]
        w_err.append(err[:, 4])
        nees.append(consistency.nees(err, run.covs[1:]))
        settled = track.since_switch_s >= SETTLED_S - 1e-9
        true_idx.append(track.command_index[settled])
        found_idx.append(identification.nearest_virtual_action(run.means[settled, 4], ACTIONS))
    true_idx, found_idx = np.concatenate(true_idx), np.concatenate(found_idx)
    result = dict(omega_rmse=float(consistency.rmse(np.concatenate(w_err)[:, None])[0]),
                  identified=identification.accuracy(true_idx, found_idx),
                  nees=float(np.mean(np.concatenate(nees))),
                  confusion=identification.confusion_matrix(true_idx, found_idx, len(ACTIONS)))
    print(f"\n{name} {kwargs or ''} sigma={sigma} segments {segment_s} s: omega RMSE {result['omega_rmse']:.3f} rad/s, "
          f"identified {result['identified']:.1%}, mean NEES {result['nees']:.2f}")
    return result


@pytest.mark.slow
def test_the_imm_meets_the_manoeuvring_targets():
    fd = figures("finite_difference", 0.03, 30)
    imm = figures("ctrv_imm", 0.03, 30)
    assert imm["omega_rmse"] < 0.5 * fd["omega_rmse"]
    assert imm["identified"] >= 0.80
    assert imm["nees"] <= 2 * STATE_DIM
    C = imm["confusion"]
    assert np.all(np.diag(C) >= 0.5 * C.sum(axis=1))      # every action mostly identified as itself


@pytest.mark.slow
def test_the_default_filter_meets_the_targets_on_short_manoeuvres():
    # Every constant-turn segment lasts 1.5 s, so identification (from 1 s in) scores its last
    # five cycles; other seeds than the 1-2 s tracks'.
    short = dict(segment_s=(1.5, 1.5), seed=5000)
    fd = figures("finite_difference", 0.03, 30, **short)
    f = figures("ctrv_imm", 0.03, 30, **short)
    default = observer.default_evader_filter()    # the default filter: this IMM as a track
    assert default.name == "ctrv_imm" and isinstance(default._own.single, filters.CtrvIMM)
    assert f["nees"] <= 2 * STATE_DIM
    assert f["identified"] >= 0.80
    assert f["omega_rmse"] < 0.5 * fd["omega_rmse"]


def test_the_imm_beats_the_single_ukf():
    ukf, imm = figures("ctrv_ukf", 0.03, 30), figures("ctrv_imm", 0.03, 30)
    assert imm["omega_rmse"] < 0.85 * ukf["omega_rmse"]
    assert imm["identified"] > ukf["identified"]
    assert imm["nees"] < ukf["nees"]


def test_a_single_ukf_trades_identification_against_turn_rate_error():
    fd = figures("finite_difference", 0.03, 30)
    steady = figures("ctrv_ukf", 0.03, 30)                      # the default, 0.3 rad/s² turn noise
    nimble = figures("ctrv_ukf", 0.03, 30, sigma_turn_accel_rad_s2=1.0)
    # The default identifies well and is consistent, but lags the jumps ...
    assert steady["identified"] >= 0.80 and steady["nees"] <= 2 * STATE_DIM
    assert steady["omega_rmse"] > 0.5 * fd["omega_rmse"]
    # ... and one that follows the jumps sooner identifies worse.
    assert nimble["omega_rmse"] < steady["omega_rmse"]
    assert nimble["identified"] < 0.80


@pytest.mark.parametrize("name", ["ctrv_imm", "ctrv_ukf"])
@pytest.mark.slow
def test_with_noise_a_hundred_times_smaller_identification_is_right(name):
    assert figures(name, 0.0003, 20)["identified"] >= 0.99


@pytest.mark.slow
def test_figures_at_five_centimetres():
    fd, imm = figures("finite_difference", 0.05, 20), figures("ctrv_imm", 0.05, 20)
    figures("ctrv_ukf", 0.05, 20)
    assert imm["omega_rmse"] < 0.5 * fd["omega_rmse"]
    assert imm["nees"] <= 2 * STATE_DIM
    # The 80 % identification target is stated at 0.03; at 0.05 it is about met (0.79-0.81
    # measured on two seed sets), so this only guards against a regression.
    assert imm["identified"] >= 0.75
