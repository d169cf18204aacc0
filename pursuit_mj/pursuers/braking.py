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

import math
import typing

import numpy as np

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


def check_non_negative(name, value, *, positive=False, meaning=""):
    """value as a float if it is a finite number >= 0 (> 0 where positive), else ValueError
    naming it (and saying what it is: meaning)."""
    if (isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer,
                                                                        np.floating))
            or not math.isfinite(value) or value < 0.0 or (positive and value == 0.0)):
        bound = "> 0" if positive else ">= 0"
        raise ValueError(f"{name} must be a finite number {bound}{meaning}, got {value!r}")
    return float(value)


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
        return cls(check_non_negative("braking_mps2", braking_mps2, positive=True),
                   check_non_negative("reaction_s", reaction_s),
                   check_non_negative("fault_margin_mps", fault_margin_mps))

    def stopping_m(self, speed_mps):
        """How far P runs from speed_mps before it stands (m)."""
        return speed_mps * speed_mps / (2.0 * self.braking_mps2) + self.reaction_s * speed_mps


class PursuerSteps(typing.NamedTuple):
    """P's sampled paths over one step, (A, S) arrays: positions (m), cos and sin of the
    heading, speed (m/s) and distance run since the step's start (m); and per path (A,) the
    step's start position (m) and speed (m/s)."""

    x: np.ndarray
    y: np.ndarray
    cos: np.ndarray
    sin: np.ndarray
    speed_mps: np.ndarray
    run_m: np.ndarray
    start_x: np.ndarray
    start_y: np.ndarray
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
    Only samples with the centres within the bodies' reach are measured."""
    count_p, samples = p.x.shape
    count_e = e.x.shape[0]
    listed = np.arange(count_p * count_e) if examine is None else np.flatnonzero(examine)
    kind = np.full(count_p * count_e, CLEAR)
    end_x = np.repeat(p.x[:, -1], count_e)
    end_y = np.repeat(p.y[:, -1], count_e)
    if listed.size > _SCREEN_PAIRS:
        listed = _screened(p, e, listed, bodies.reach_m)
    if listed.size:
        a_listed, e_listed = np.divmod(listed, count_e)
        dx = p.x[a_listed] - e.x[e_listed]                     # (pairs, S): P from E
        dy = p.y[a_listed] - e.y[e_listed]
        near = np.flatnonzero(np.hypot(dx, dy) <= bodies.reach_m)  # (pair, sample) order
        row, sample = np.divmod(near, samples)
        a_at, e_at = a_listed[row], e_listed[row]
        depth, inside = bodies.sampled(dx.ravel()[near], dy.ravel()[near], p.cos[a_at, sample],
                                       p.sin[a_at, sample], e.cos[e_at, sample],
                                       e.sin[e_at, sample])
        first_capture = _first(row, sample, inside, listed.size, samples)
        first_contact = _first(row, sample, depth > 0.0, listed.size, samples)
        kind[listed] = np.where(first_capture < np.minimum(first_contact + 1, samples),
                                CAPTURE, CLEAR)
        hit = np.flatnonzero((first_contact < first_capture) & (first_contact < samples))
        if hit.size:
            _contacts(rule, bodies, p, e, listed[hit], first_contact[hit], kind, end_x, end_y)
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
    gap = np.hypot(p.x[a_listed][:, checked] - e.x[e_listed][:, checked],
                   p.y[a_listed][:, checked] - e.y[e_listed][:, checked]).min(axis=1)
    slack_m = _longest_chord(p.x, p.y) + _longest_chord(e.x, e.y)
    return listed[gap <= reach_m + slack_m]


def _longest_chord(x, y):
    """The longest distance between two successive samples of any path (m)."""
    return float(np.hypot(np.diff(x, axis=1), np.diff(y, axis=1)).max()) if x.shape[1] > 1 else 0.0


def _first(pair, sample, flag, pairs, samples):
    """Per pair, the first sample at which flag holds (samples where it never does); the
    entries are in (pair, sample) order."""
    first = np.full(pairs, samples)
    flagged = np.flatnonzero(flag)
    if flagged.size:
        hit = pair[flagged]
        starts = np.flatnonzero(np.r_[True, hit[1:] != hit[:-1]])   # each pair's first entry
        first[hit[starts]] = sample[flagged[starts]]
    return first


def _contacts(rule, bodies, p, e, hit, contact_at, kind, end_x, end_y):
    """Fills kind and P's end for the pairs `hit` whose footprints first overlap at sample
    contact_at (before any capture)."""
    count_e, samples = e.x.shape
    a, ei = hit // count_e, hit % count_e
    clear = contact_at - 1                                  # the last clear sample (-1: start)
    started = clear >= 0
    at = np.maximum(clear, 0)
    stop_x = np.where(started, p.x[a, at], p.start_x[a])
    stop_y = np.where(started, p.y[a, at], p.start_y[a])
    run = np.where(started, p.run_m[a, at], 0.0)
    brakes = run >= rule.stopping_m(p.start_speed_mps[a])
    end_x[hit], end_y[hit] = stop_x, stop_y
    # P cannot brake: the closing speeds at the first contact decide the fault.
    px, py = p.x[a, contact_at], p.y[a, contact_at]
    ux, uy = e.x[ei, contact_at] - px, e.y[ei, contact_at] - py      # P towards E
    norm = np.maximum(np.hypot(ux, uy), 1e-12)
    p_closing = p.speed_mps[a, contact_at] * (p.cos[a, contact_at] * ux
                                              + p.sin[a, contact_at] * uy) / norm
    e_closing = -e.speed_mps * (e.cos[ei, contact_at] * ux + e.sin[ei, contact_at] * uy) / norm
    fault = np.where(p_closing > e_closing + rule.fault_margin_mps, PURSUER_FAULT,
                     np.where(e_closing > p_closing + rule.fault_margin_mps, EVADER_FAULT,
                              PLAY_ON))
    kind[hit] = np.where(brakes, STOPPED, fault)
    stopped = np.flatnonzero(brakes)
    if not stopped.size:
        return
    # P stands at its stop; E plays on against it from the sample after.
    a, ei, clear = a[stopped], ei[stopped], clear[stopped]
    heading_cos = np.where(clear >= 0, p.cos[a, np.maximum(clear, 0)], p.cos[a, 0])
    heading_sin = np.where(clear >= 0, p.sin[a, np.maximum(clear, 0)], p.sin[a, 0])
    dx = stop_x[stopped, None] - e.x[ei]                    # (n, S)
    dy = stop_y[stopped, None] - e.y[ei]
    depth, inside = bodies.sampled(dx, dy, heading_cos[:, None], heading_sin[:, None],
                                   e.cos[ei], e.sin[ei])
    later = np.arange(samples)[None, :] > clear[:, None]
    capture_at = np.where((inside & later).any(axis=1), (inside & later).argmax(axis=1), samples)
    touching = (depth > 0.0) & later
    touch_at = np.where(touching.any(axis=1), touching.argmax(axis=1), samples)
    rows = np.arange(stopped.size)
    at = np.minimum(touch_at, samples - 1)
    e_closing = e.speed_mps * (e.cos[ei, at] * dx[rows, at] + e.sin[ei, at] * dy[rows, at]) / (
        np.maximum(np.hypot(dx[rows, at], dy[rows, at]), 1e-12))
    after = np.where(capture_at < np.minimum(touch_at + 1, samples), CAPTURE,
                     np.where((touch_at < samples) & (e_closing > rule.fault_margin_mps),
                              EVADER_FAULT, STOPPED))
    kind[hit[stopped]] = after
