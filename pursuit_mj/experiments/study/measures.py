"""What one game contributes to a study's measures, from its trajectory.

Each measure is stored as sums and counts (not as a per-game average), so that a cell's figure
pools its games' cycles exactly, whatever the games' lengths:

- identification (`identification`, from 1 s of game time on): cycles where P observed a
  virtual action (`observed_action` >= 0) and how many of them name the virtual action nearest
  E's true mean turn rate over the cycle the measurement shows (docs/scenario.md,
  Identification: wrap(θ_j − θ_(j−1)) / 0.1 s from `evader_pose`, j the row the measurement
  shows: the observation's row less the latency in cycles); the same in the cycles without P-E
  contact in that cycle or the one before (`contact`); and, in both, how many name E's command
  over that cycle beside it (`evader_omega_command`, or the game's `evader_omega`: what E wanted,
  which a pushed or accelerating body does not show).
- filter: per cycle the error of P's filter (`filter_mean` (N, 5): x, y, θ, v, ω) against E's
  true state at the same row (`evader_pose` (N, 3) and `evader_velocity` (N, 2): v, ω),
  heading wrapped: sums of squared errors (position m², heading rad², speed (m/s)², turn rate
  (rad/s)²), the sum of NEES (e' P⁻¹ e with `filter_cov` (N, 5, 5), 5 degrees of freedom) and
  how many cycles' NEES fell inside the two-sided 95 % chi-square band of one run. Without
  `evader_velocity` only the position and heading sums are given.

- the breakdown Table 1 adds (from 1 s of game time on, as above): the cycles in which P and E
  touch (`contact`), and in the identification cycles how often E's true mean turn rate names
  E's command (`identification(truth="command", guess="motion")`: how often E's body does
  what E commands).

A key missing from the trajectory leaves its measure's columns None (SQL NULL), and its name is
listed in `missing`, so that a study still runs on a game that records less.
"""

import numpy as np

from estimation import consistency, ctrv
from estimation import identification as ident
from pursuit_mj.game import scenario

STATE_DIM = 5
NEES_BAND = consistency.chi2_band(STATE_DIM, 1)
IDENTIFICATION_KEYS = ("observed_action", "evader_pose", "time")
FILTER_KEYS = ("filter_mean", "filter_cov", "evader_pose")
IDENTIFICATION_COLUMNS = ("ident_cycles", "ident_correct", "ident_command_correct",
                          "ident_free_cycles", "ident_free_correct", "ident_free_command_correct")
BREAKDOWN_COLUMNS = ("contact_cycles", "body_as_commanded")
BREAKDOWN_KEYS = ("observed_action", "time", "contact", "evader_pose")
COLUMNS = (*IDENTIFICATION_COLUMNS,
           "est_cycles", "sq_err_xy", "sq_err_theta",
           "sq_err_v", "sq_err_omega", "nees_cycles", "nees_sum", "nees_inside")


def identification(trajectory, after_s=1.0, contact_free=False, truth="motion",
                   guess="observed", latency_cycles=0):
    """(cycles, correct): the cycles in which P observed a virtual action (`observed_action`
    >= 0, a fresh view of a dribbling E), from `after_s` s of game time on (None: all), and how
    many of them name the truth of the cycle that the observation's measurement shows.

    Row i's measurement shows E's pose at row j = i - latency_cycles, so it shows the cycle from
    row j - 1 to row j. truth: "motion" (docs/scenario.md, Identification), the virtual action
    nearest E's true mean turn rate over that cycle, wrap(theta_j - theta_(j-1)) /
    CONTROL_PERIOD_S from `evader_pose`; or "command", the one nearest E's command over it
    (`evader_omega_command` where a trajectory has it, else `evader_omega`, of row j - 1).
    guess: "observed", P's observed action; or "motion", E's true mean turn rate over that cycle
    rounded the same way (what a perfect filter would report: with truth="command", how often
    E's body shows what E commands). contact_free keeps the cycles in which neither that cycle
    nor the one before had P-E contact (`contact` of rows j - 1 and j - 2: the bodies touch at
    the end of a row's cycle). `time` is needed for after_s, `contact` for contact_free."""
    if truth not in ("motion", "command"):
        raise ValueError(f"truth must be 'motion' or 'command', got {truth!r}")
    if guess not in ("observed", "motion"):
        raise ValueError(f"guess must be 'observed' or 'motion', got {guess!r}")
    if isinstance(latency_cycles, bool) or int(latency_cycles) != latency_cycles \
            or latency_cycles < 0:
        raise ValueError(f"latency_cycles must be an integer >= 0, got {latency_cycles}")
    d = int(latency_cycles)
    actions = scenario.EVADER_VIRTUAL_ACTIONS_RAD_S
    observed = np.asarray(trajectory["observed_action"]).astype(int).ravel()
    n = observed.size
    # The true mean turn rate over the cycle that ends at each row (NaN at row 0).
    motion = np.full(n, np.nan)
    if truth == "motion" or guess == "motion":
        theta = np.asarray(trajectory["evader_pose"], dtype=float).reshape(-1, 3)[:n, 2]
        motion[1:theta.size] = ctrv.wrap_angle(np.diff(theta)) / scenario.CONTROL_PERIOD_S
    # The command over the cycle that ends at each row.
    command = np.full(n, np.nan)
    if truth == "command":
        key = "evader_omega_command" if "evader_omega_command" in trajectory else "evader_omega"
        given = np.asarray(trajectory[key], dtype=float).ravel()[:max(n - 1, 0)]
        command[1:1 + given.size] = given
    rows = np.arange(1 + d, n)                     # observation rows; they show rows - d
    shown = rows - d
    target = motion if truth == "motion" else command
    keep = (observed[rows] >= 0) & np.isfinite(target[shown])
    if guess == "motion":
        keep &= np.isfinite(motion[shown])
    if after_s is not None:
        keep &= np.asarray(trajectory["time"], dtype=float).ravel()[rows] >= after_s - 1e-9
    if contact_free:
        contact = np.asarray(trajectory["contact"], dtype=bool).ravel()
        touched = np.zeros(n + 1, dtype=bool)         # touched[j]: contact at the end of row j-1
        touched[1:1 + min(contact.size, n)] = contact[:n]
        keep &= ~touched[shown] & ~touched[np.maximum(shown - 1, 0)]
    if not keep.any():
        return 0, 0
    rows, shown = rows[keep], shown[keep]
    expected = np.atleast_1d(ident.nearest_virtual_action(target[shown], actions))
    named = (observed[rows] if guess == "observed" else
             np.atleast_1d(ident.nearest_virtual_action(motion[shown], actions)))
    return int(rows.size), int(np.sum(named == expected))


def _command(trajectory):
    for key in ("evader_omega_command", "evader_omega"):
        if key in trajectory:
            return np.asarray(trajectory[key], dtype=float).ravel()
    return None


def identification_sums(trajectory, shift=1):
    """{column: count} of IDENTIFICATION_COLUMNS (`identification` from 1 s of game time
    on, a measurement shown `shift` - 1 cycles late), and the trajectory keys it lacked: the
    command columns are None without a command, the contact-free ones without `contact`."""
    sums, missing = dict.fromkeys(IDENTIFICATION_COLUMNS), []
    latency = shift - 1
    sums["ident_cycles"], sums["ident_correct"] = identification(
        trajectory, latency_cycles=latency)
    has_command = _command(trajectory) is not None
    if has_command:
        sums["ident_command_correct"] = identification(
            trajectory, truth="command", latency_cycles=latency)[1]
    else:
        missing.append("evader_omega_command")
    if "contact" in trajectory:
        sums["ident_free_cycles"], sums["ident_free_correct"] = identification(
            trajectory, contact_free=True, latency_cycles=latency)
        if has_command:
            sums["ident_free_command_correct"] = identification(
                trajectory, contact_free=True, truth="command", latency_cycles=latency)[1]
    else:
        missing.append("contact")
    return sums, missing


def filter_sums(trajectory):
    """Squared-error sums over the rows where the estimate and the truth are finite, and the
    NEES sum and count inside the band over those whose covariance is also positive definite;
    the speed, turn-rate and NEES columns are None without `evader_velocity`."""
    mean = np.asarray(trajectory["filter_mean"], dtype=float).reshape(-1, STATE_DIM)
    cov = np.asarray(trajectory["filter_cov"], dtype=float)
    pose = np.asarray(trajectory["evader_pose"], dtype=float).reshape(-1, 3)
    has_velocity = "evader_velocity" in trajectory
    velocity = (np.asarray(trajectory["evader_velocity"], dtype=float).reshape(-1, 2)
                if has_velocity else np.zeros((len(pose), 2)))
    n = min(len(mean), len(cov), len(pose), len(velocity))
    mean, cov = mean[:n], cov[:n].reshape(n, STATE_DIM, STATE_DIM)
    error = mean - np.hstack([pose[:n], velocity[:n]])
    error[:, ctrv.THETA] = ctrv.wrap_angle(error[:, ctrv.THETA])
    width = STATE_DIM if has_velocity else 3
    finite = np.all(np.isfinite(error[:, :width]), axis=1)
    e = error[finite]
    sums = {"est_cycles": int(finite.sum()),
            "sq_err_xy": float(np.sum(e[:, 0] ** 2 + e[:, 1] ** 2)),
            "sq_err_theta": float(np.sum(e[:, 2] ** 2))}
    if not has_velocity:
        return sums
    usable = finite & np.all(np.isfinite(cov.reshape(n, -1)), axis=1)
    usable[usable] = [_positive_definite(c) for c in cov[usable]]
    values = consistency.nees(error[usable], cov[usable]) if usable.any() else np.zeros(0)
    sums.update(sq_err_v=float(np.sum(e[:, 3] ** 2)), sq_err_omega=float(np.sum(e[:, 4] ** 2)),
                nees_cycles=int(values.size), nees_sum=float(values.sum()),
                nees_inside=int(np.sum((values >= NEES_BAND[0]) & (values <= NEES_BAND[1]))))
    return sums


def _positive_definite(cov):
    try:
        np.linalg.cholesky(cov)
        return True
    except np.linalg.LinAlgError:
        return False


def breakdown(trajectory, shift=1):
    """The BREAKDOWN_COLUMNS of one game (the module's text), a dict; needs BREAKDOWN_KEYS and
    E's command."""
    _, body_correct = identification(trajectory, truth="command", guess="motion",
                                          latency_cycles=shift - 1)
    return {"contact_cycles": int(np.asarray(trajectory["contact"]).sum()),
            "body_as_commanded": body_correct}


def game_measures(trajectory, identification_on=True, filter_on=True, shift=1):
    """(columns, missing): the measure columns of one game (COLUMNS and BREAKDOWN_COLUMNS,
    None where not measured) and the trajectory keys a requested measure needed but did not
    find. shift: rows between a measurement's cycle and the row where P observes it (1 +
    latency cycles)."""
    columns = dict.fromkeys(COLUMNS + BREAKDOWN_COLUMNS)
    missing = []
    if identification_on:
        lacking = [key for key in IDENTIFICATION_KEYS if key not in trajectory]
        missing += lacking
        if not lacking:
            sums, lacked = identification_sums(trajectory, shift)
            columns.update(sums)
            missing += lacked
        if _command(trajectory) is not None and all(k in trajectory for k in BREAKDOWN_KEYS):
            columns.update(breakdown(trajectory, shift))
        else:
            missing += [k for k in BREAKDOWN_KEYS if k not in trajectory and k not in missing]
    if filter_on:
        lacking = [key for key in FILTER_KEYS if key not in trajectory]
        missing += lacking
        if not lacking:
            columns.update(filter_sums(trajectory))
        if "evader_velocity" not in trajectory:
            missing.append("evader_velocity")
    return columns, missing
