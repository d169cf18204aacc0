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

`outcomes` takes many games at once (a leading axis of games on every array) and works the
bodies out only where they can touch: pairs whose paths stay farther apart than the bodies'
reach, and samples with the centres farther apart, are CLEAR without a look at the footprints
(nothing is touched or captured there), so a game's Outcomes do not depend on the others'.
"""

import math
import typing

import numpy as np

from pursuit_mj import finite_number
from pursuit_mj.game import referee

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
    step's start position (m), cos and sin of its heading there, and its speed (m/s) (any
    of these may be a float, the same for every path)."""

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
    The bodies are worked out only where they may touch: for the pairs whose paths' bounding
    circles come within the bodies' reach, at the samples with the centres within it
    (`Bodies.touching`); nothing is ever touched or captured farther apart.

    Many games at once: p's and e's arrays may carry the same leading axes (games), p's
    (..., A, S) and (..., A) (its cos and sin may be shared, (A, S)), e's (..., E, S) with
    e.speed_mps a float or one per game (...); pairs are formed within each game, and the
    Outcomes are (..., A, E), as examine where given. A game's Outcomes are those it has
    alone."""
    lead = p.x.shape[:-2]
    count_p, samples = p.x.shape[-2:]
    count_e = e.x.shape[-2]
    shape = lead + (count_p, count_e)
    kind = np.full(math.prod(shape), CLEAR)
    end_x = np.repeat(p.x[..., -1].ravel(), count_e)
    end_y = np.repeat(p.y[..., -1].ravel(), count_e)
    may_meet = _may_meet(p, e, bodies.screen_m)
    listed = np.flatnonzero(may_meet if examine is None else may_meet & examine)
    if not listed.size:
        return _shaped(kind, end_x, end_y, shape)
    p_rows, e_rows = _Rows(p, samples), _Rows(e, samples)
    p_at, e_at = _pair_rows(listed, count_p, count_e)
    # (np.take of rows: several times faster than indexing with an array of them.)
    touch, inside = bodies.touching(
        np.take(p_rows.x, p_at, axis=0) - np.take(e_rows.x, e_at, axis=0),
        np.take(p_rows.y, p_at, axis=0) - np.take(e_rows.y, e_at, axis=0),
        (p_rows.cos, p_rows.sin, p_at), (e_rows.cos, e_rows.sin, e_at))
    first_capture = _first(inside, listed.size, samples)
    first_contact = _first(touch, listed.size, samples)
    kind[listed] = np.where(first_capture < np.minimum(first_contact + 1, samples), CAPTURE,
                            CLEAR)
    hit = np.flatnonzero((first_contact < first_capture) & (first_contact < samples))
    if hit.size:
        _contacts(rule, bodies, p_rows, e_rows, _game_speeds(e.speed_mps, lead), listed[hit],
                  first_contact[hit], (count_p, count_e), kind, end_x, end_y)
    return _shaped(kind, end_x, end_y, shape)


class _Rows:
    """One player's sampled paths (`PursuerSteps` or `EvaderSteps`) as rows of games x
    paths, each field made on first use: the sampled ones (rows, S), the start_* ones
    (rows,), or a float where the steps give one for every path."""

    def __init__(self, steps, samples):
        self.steps, self.samples, self.made = steps, samples, {}

    def __getattr__(self, name):
        if name not in self.made:
            shape = self.steps.x.shape
            value = getattr(self.steps, name)
            if name.startswith("start_"):
                self.made[name] = (float(value) if np.ndim(value) == 0
                                   else _full(value, shape[:-1]).ravel())
            else:
                self.made[name] = _full(value, shape).reshape(-1, self.samples)
        return self.made[name]


def _full(value, shape):
    """value broadcast to shape, as a C-contiguous array."""
    value = np.asarray(value)
    if value.shape == shape and value.flags.c_contiguous:
        return value
    out = np.empty(shape, dtype=value.dtype)
    out[...] = value
    return out


def _may_meet(p, e, screen_m):
    """(..., A, E): whether P's path and E's may come within screen_m of each other: each
    path lies within a circle about its middle sample, and two paths whose circles stay
    farther apart than that cannot (conservative by the round-off allowance in screen_m)."""
    p_x, p_y, p_radius = _circle(p.x, p.y)
    e_x, e_y, e_radius = _circle(e.x, e.y)
    dx = p_x[..., :, None] - e_x[..., None, :]
    dy = p_y[..., :, None] - e_y[..., None, :]
    limit = p_radius[..., :, None] + e_radius[..., None, :] + screen_m
    return dx * dx + dy * dy <= limit * limit


def _circle(x, y):
    """Per path (..., N, S): the middle sample's x, y (m) and the largest distance of a
    sample from it (m)."""
    middle = x.shape[-1] // 2
    cx, cy = x[..., middle], y[..., middle]
    dx, dy = x - cx[..., None], y - cy[..., None]
    return cx, cy, np.sqrt((dx * dx + dy * dy).max(axis=-1))


def _pair_rows(pairs, count_p, count_e):
    """The P row and the E row (games x paths) of each flat pair index (game, P path, E
    path)."""
    p_at, e_path = np.divmod(pairs, count_e)
    return p_at, (pairs // (count_p * count_e)) * count_e + e_path


def _game_speeds(speed_mps, lead):
    """E's speed (m/s): the float, or one per game as a flat array."""
    if np.ndim(speed_mps) == 0:
        return float(speed_mps)
    return np.broadcast_to(np.asarray(speed_mps, dtype=float), lead).ravel()


def _shaped(kind, end_x, end_y, shape):
    return Outcomes(kind.reshape(shape), end_x.reshape(shape), end_y.reshape(shape))


def _first(flat, rows, samples):
    """Per row of a (rows, S) flag given by the flat indices where it holds (ascending), the
    first sample at which it does (samples where it never does)."""
    first = np.full(rows, samples)
    if flat.size:
        row = flat // samples
        starts = np.ones(row.size, dtype=bool)      # a row's first index
        starts[1:] = row[1:] != row[:-1]
        first[row[starts]] = flat[starts] - row[starts] * samples
    return first


def _contacts(rule, bodies, p, e, e_speed_mps, hit, contact_at, counts, kind, end_x, end_y):
    """Fills kind and P's end for the pairs `hit` (flat indices: game, P path, E path) whose
    footprints first overlap at sample contact_at (before any capture); p, e: `_Rows`;
    e_speed_mps: E's speed, a float or one per game; counts: (P paths, E paths) per game."""
    samples = e.x.shape[1]
    a, ei = _pair_rows(hit, *counts)
    if not isinstance(e_speed_mps, float):
        e_speed_mps = e_speed_mps[hit // (counts[0] * counts[1])]
    clear = contact_at - 1                                  # the last clear sample (-1: start)
    started = clear >= 0
    at_clear = a * samples + np.maximum(clear, 0)           # flat (row, sample) indices
    x, y, cos, sin, run = (v.ravel()[at_clear] for v in (p.x, p.y, p.cos, p.sin, p.run_m))
    stop_x, stop_y, stop_cos, stop_sin = (
        np.where(started, v, start if isinstance(start, float) else start[a])
        for v, start in ((x, p.start_x), (y, p.start_y), (cos, p.start_cos),
                         (sin, p.start_sin)))
    speed_now = p.start_speed_mps
    brakes = np.where(started, run, 0.0) >= rule.stopping_m(
        speed_now if isinstance(speed_now, float) else speed_now[a])
    end_x[hit], end_y[hit] = stop_x, stop_y
    # P cannot brake: the closing speeds at the first contact decide the fault.
    p_at, e_at = a * samples + contact_at, ei * samples + contact_at
    px, py, pc, ps, pv = (v.ravel()[p_at] for v in (p.x, p.y, p.cos, p.sin, p.speed_mps))
    ex, ey, ec, es = (v.ravel()[e_at] for v in (e.x, e.y, e.cos, e.sin))
    ux, uy = ex - px, ey - py                               # P towards E
    norm = np.maximum(np.hypot(ux, uy), 1e-12)
    p_closing = pv * (pc * ux + ps * uy) / norm
    e_closing = -e_speed_mps * (ec * ux + es * uy) / norm
    margin = rule.fault_margin_mps
    kind[hit] = np.where(brakes, STOPPED,
                         np.where(p_closing > e_closing + margin, PURSUER_FAULT,
                                  np.where(e_closing > p_closing + margin, EVADER_FAULT,
                                           PLAY_ON)))
    stopped = np.flatnonzero(brakes)
    if not stopped.size:
        return
    # P stands at its stop; E plays on against it from the sample after (where E comes
    # within the bodies' reach: elsewhere P simply stands).
    ei, clear = ei[stopped], clear[stopped]
    dx = stop_x[stopped, None] - np.take(e.x, ei, axis=0)   # P from E, (n, S)
    dy = stop_y[stopped, None] - np.take(e.y, ei, axis=0)
    if not isinstance(e_speed_mps, float):
        e_speed_mps = e_speed_mps[stopped]
    rows = np.arange(stopped.size)
    touch, inside = bodies.touching(dx, dy, (stop_cos[stopped, None], stop_sin[stopped, None],
                                             rows), (e.cos, e.sin, ei))
    # From the sample after the last clear one on.
    touch = touch[touch % samples > clear[touch // samples]]
    inside = inside[inside % samples > clear[inside // samples]]
    capture_at = _first(inside, stopped.size, samples)
    touch_at = _first(touch, stopped.size, samples)
    at = np.minimum(touch_at, samples - 1)
    ec, es = e.cos[ei, at], e.sin[ei, at]
    e_closing = e_speed_mps * (ec * dx[rows, at] + es * dy[rows, at]) / (
        np.maximum(np.hypot(dx[rows, at], dy[rows, at]), 1e-12))
    kind[hit[stopped]] = np.where(
        capture_at < np.minimum(touch_at + 1, samples), CAPTURE,
        np.where((touch_at < samples) & (e_closing > margin), EVADER_FAULT, STOPPED))
