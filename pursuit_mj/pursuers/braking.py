"""The brake rule of the legal prediction (docs/scenario.md, "The legal pursuer"): what one step
of P's action against one of E's virtual actions leads to, on bodies and under the foul rules.

P's action is held for the whole step, but P need not run into E: where its path would reach
E's footprint, P brakes at its limit and stops short. The rule asks, of each pair of sampled
paths (P's, with its speed at every sample, and E's), the referee's questions in time order:

1. **Capture.** P's centre in E's capture zone at a sample before any contact.
2. **Contact ahead.** Otherwise the first sample at which the footprints overlap. P can avoid
   it if the distance it has to go to the last clear sample covers its braking distance from
   the speed it starts the step at, v^2 / (2 braking_mps2), plus what it runs at that speed
   before a new command takes hold (reaction_s, one control cycle). Then P's path ends there,
   standing (`STOPPED`), and E plays on against the standing P:
   - E's zone reaches P's centre before E's body reaches P's: a capture (a stop on E's path
     that E runs onto with the ball);
   - E's body reaches P's first: E closes, P stands, so E is at fault if its closing speed
     exceeds fault_margin_mps (`EVADER_FAULT`), else a graze (`STOPPED`).
3. **Contact P cannot brake for.** P's and E's closing speeds at the first contact sample
   (each one's velocity along the line to the other's centre) decide the fault as the
   referee's rule does: P's by more than fault_margin_mps, `PURSUER_FAULT`; E's by more,
   `EVADER_FAULT`; else nobody (`PLAY_ON`). The bodies stop each other: P's path ends at its
   last clear sample.
4. Otherwise `CLEAR`: P's path runs to the step's end.

The referee judges a whole contact by its mean closing speeds; the rule asks it at the first
contact sample, which is where the prediction knows both players' motion.
"""

import typing

import numpy as np

from pursuit_mj import finite_number
from pursuit_mj.game import referee

# Pairs above which the samples are first screened for the players' reach.
_SCREEN_PAIRS = 2_000
CLEAR, CAPTURE, PURSUER_FAULT, STOPPED, EVADER_FAULT, PLAY_ON = range(6)
KINDS = ("clear", "capture", "pursuer_fault", "stopped", "evader_fault", "play_on")
# P's braking limit (m/s^2): measured, 1.5 m/s -> 0 in 0.37-0.38 s (a step command saturates
# the wheels' force, so the speed ramps linearly; tests/test_legal_pursuer.py measures it).
BRAKING_MPS2 = 4.0
# What P runs at its speed before a new command takes hold: one control cycle (s).
REACTION_S = 0.1


class BrakeRule(typing.NamedTuple):
    """The brake rule's numbers: P's braking limit (m/s^2), its reaction time (s) and the
    referee's fault margin (m/s)."""

    braking_mps2: float = BRAKING_MPS2
    reaction_s: float = REACTION_S
    fault_margin_mps: float = referee.FOUL_DEFAULTS["fault_margin_mps"]

    @classmethod
    def checked(cls, braking_mps2=BRAKING_MPS2, reaction_s=REACTION_S,
                fault_margin_mps=referee.FOUL_DEFAULTS["fault_margin_mps"]):
        """A BrakeRule, each number checked (ValueError naming a bad one)."""
        return cls(finite_number.check("BrakeRule", "braking_mps2", braking_mps2, "> 0"),
                   finite_number.check("BrakeRule", "reaction_s", reaction_s, ">= 0"),
                   finite_number.check("BrakeRule", "fault_margin_mps", fault_margin_mps, ">= 0"))

    def stopping_m(self, speed_mps):
        """How far P runs from speed_mps before it stands (m)."""
        return speed_mps * speed_mps / (2.0 * self.braking_mps2) + self.reaction_s * speed_mps


class PursuerSteps(typing.NamedTuple):
    """P's sampled paths over one step, (A, S) arrays: positions (m), cos and sin of the
    heading, speed (m/s) and distance run since the step's start (m); and per path (A,) the
    step's start position (m), cos and sin of its heading there, and its speed (m/s)."""

    x: np.ndarray
    y: np.ndarray
    cos: np.ndarray
    sin: np.ndarray
    speed_mps: np.ndarray
    run_m: np.ndarray
    start_x: np.ndarray
    start_y: np.ndarray
    start_cos: np.ndarray
    start_sin: np.ndarray
    start_speed_mps: np.ndarray


class EvaderSteps(typing.NamedTuple):
    """E's sampled paths over one step, (E, S) arrays: positions (m), cos and sin of the
    heading; and E's speed (m/s)."""

    x: np.ndarray
    y: np.ndarray
    cos: np.ndarray
    sin: np.ndarray
    speed_mps: float


class Outcomes(typing.NamedTuple):
    """Per pair (A, E): the kind (one of the constants above) and where P's path ends (m)."""

    kind: np.ndarray
    end_x: np.ndarray
    end_y: np.ndarray


def outcomes(rule, bodies, p, e, examine=None):
    """The Outcomes of every pair of P's paths p (`PursuerSteps`) and E's paths e
    (`EvaderSteps`), bodies the `contact.Bodies`; vectorized over pairs and samples. examine:
    an (A, E) mask of the pairs that may meet in the step (None: all); the others are CLEAR.
    Where many pairs are asked, those whose centres cannot come within the bodies' reach are
    screened out first."""
    count_p, samples = p.x.shape
    count_e = e.x.shape[0]
    kind = np.full(count_p * count_e, CLEAR)
    end_x = np.repeat(p.x[:, -1], count_e)
    end_y = np.repeat(p.y[:, -1], count_e)
    listed = None if examine is None else np.flatnonzero(examine)
    if (count_p * count_e if listed is None else listed.size) > _SCREEN_PAIRS:
        listed = _screened(p, e, np.arange(count_p * count_e) if listed is None else listed,
                           bodies.reach_m)
    if listed is not None and not listed.size:
        return _shaped(kind, end_x, end_y, count_p, count_e)
    if listed is None:          # every pair: P's samples against E's by broadcasting
        index = np.arange(count_p * count_e)
        dx = p.x[:, None, :] - e.x[None, :, :]
        dy = p.y[:, None, :] - e.y[None, :, :]
        depth, inside = bodies.sampled(dx, dy, p.cos[:, None, :], p.sin[:, None, :],
                                       e.cos[None, :, :], e.sin[None, :, :])
        depth, inside = depth.reshape(-1, samples), inside.reshape(-1, samples)
    else:
        index = listed
        a_listed, e_listed = np.divmod(listed, count_e)
        depth, inside = bodies.sampled(p.x[a_listed] - e.x[e_listed],
                                       p.y[a_listed] - e.y[e_listed], p.cos[a_listed],
                                       p.sin[a_listed], e.cos[e_listed], e.sin[e_listed])
    first_capture = _first(inside, samples)
    first_contact = _first(depth > 0.0, samples)
    kind[index] = np.where(first_capture < np.minimum(first_contact + 1, samples), CAPTURE,
                           CLEAR)
    hit = np.flatnonzero((first_contact < first_capture) & (first_contact < samples))
    if hit.size:
        _contacts(rule, bodies, p, e, index[hit], first_contact[hit], kind, end_x, end_y)
    return _shaped(kind, end_x, end_y, count_p, count_e)


def _shaped(kind, end_x, end_y, count_p, count_e):
    shape = (count_p, count_e)
    return Outcomes(kind.reshape(shape), end_x.reshape(shape), end_y.reshape(shape))


def _screened(p, e, listed, reach_m):
    """The pairs of listed whose centres may come within reach_m at a sample: the distance is
    measured at every third sample (and the last), and a sample lies one interval from one of
    those, over which the centres' distance changes by at most P's longest chord between two
    samples plus E's."""
    count_e, samples = e.x.shape
    checked = np.unique(np.r_[np.arange(0, samples, 3), samples - 1])
    a_listed, e_listed = np.divmod(listed, count_e)
    gap = np.hypot(p.x[:, checked][a_listed] - e.x[:, checked][e_listed],
                   p.y[:, checked][a_listed] - e.y[:, checked][e_listed]).min(axis=1)
    slack_m = _longest_chord(p.x, p.y) + _longest_chord(e.x, e.y)
    return listed[gap <= reach_m + slack_m]


def _longest_chord(x, y):
    """The longest distance between two successive samples of any path (m)."""
    if x.shape[1] < 2:
        return 0.0
    return float(np.hypot(np.diff(x, axis=1), np.diff(y, axis=1)).max())


def _first(flag, samples):
    """Per row of flag (pairs, S), the first sample at which it holds (samples where it never
    does)."""
    return np.where(flag.any(axis=1), flag.argmax(axis=1), samples)


def _contacts(rule, bodies, p, e, hit, contact_at, kind, end_x, end_y):
    """Fills kind and P's end for the pairs `hit` whose footprints first overlap at sample
    contact_at (before any capture)."""
    count_e, samples = e.x.shape
    a, ei = np.divmod(hit, count_e)
    clear = contact_at - 1                                  # the last clear sample (-1: start)
    started = clear >= 0
    # P's and E's samples stacked, so that one gather takes every quantity at once.
    p_all = np.stack([p.x, p.y, p.cos, p.sin, p.speed_mps, p.run_m])
    e_all = np.stack([e.x, e.y, e.cos, e.sin])
    x, y, cos, sin, _, run = p_all[:, a, np.maximum(clear, 0)]
    starts = np.stack([p.start_x, p.start_y, p.start_cos, p.start_sin])[:, a]
    stop_x, stop_y, stop_cos, stop_sin = np.where(started, (x, y, cos, sin), starts)
    brakes = np.where(started, run, 0.0) >= rule.stopping_m(p.start_speed_mps[a])
    end_x[hit], end_y[hit] = stop_x, stop_y
    # P cannot brake: the closing speeds at the first contact decide the fault.
    px, py, pc, ps, pv, _ = p_all[:, a, contact_at]
    ex, ey, ec, es = e_all[:, ei, contact_at]
    ux, uy = ex - px, ey - py                               # P towards E
    norm = np.maximum(np.hypot(ux, uy), 1e-12)
    p_closing = pv * (pc * ux + ps * uy) / norm
    e_closing = -e.speed_mps * (ec * ux + es * uy) / norm
    margin = rule.fault_margin_mps
    kind[hit] = np.where(brakes, STOPPED,
                         np.where(p_closing > e_closing + margin, PURSUER_FAULT,
                                  np.where(e_closing > p_closing + margin, EVADER_FAULT,
                                           PLAY_ON)))
    stopped = np.flatnonzero(brakes)
    if not stopped.size:
        return
    # P stands at its stop; E plays on against it from the sample after (only where E's
    # centre comes within the bodies' reach of P's: elsewhere P simply stands).
    ex, ey = e_all[:2, ei[stopped]]
    dx = stop_x[stopped, None] - ex                         # P from E, (n, S)
    dy = stop_y[stopped, None] - ey
    near = np.hypot(dx, dy).min(axis=1) <= bodies.reach_m
    stopped, dx, dy = stopped[near], dx[near], dy[near]
    if not stopped.size:
        return
    ei, clear = ei[stopped], clear[stopped]
    ec, es = e_all[2:, ei]
    depth, inside = bodies.sampled(dx, dy, stop_cos[stopped, None], stop_sin[stopped, None],
                                   ec, es)
    later = np.arange(samples)[None, :] > clear[:, None]
    capture_at = _first(inside & later, samples)
    touch_at = _first((depth > 0.0) & later, samples)
    rows, at = np.arange(stopped.size), np.minimum(touch_at, samples - 1)
    e_closing = e.speed_mps * (ec[rows, at] * dx[rows, at] + es[rows, at] * dy[rows, at]) / (
        np.maximum(np.hypot(dx[rows, at], dy[rows, at]), 1e-12))
    kind[hit[stopped]] = np.where(
        capture_at < np.minimum(touch_at + 1, samples), CAPTURE,
        np.where((touch_at < samples) & (e_closing > margin), EVADER_FAULT, STOPPED))
