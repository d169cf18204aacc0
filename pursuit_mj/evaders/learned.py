"""A learned evader: a small MLP over E's view of the true state, a residual on the rule-based
evader, its weights trained by CMA-ES (`pursuit_mj.experiments.training`) and shipped beside
this module as `learned.npz`.

The policy, each control cycle:

1. E shoots whenever the rule-based evader's shot test says so (E's rule 1, docs/scenario.md:
   E has the ball, the shot is in range, on target and clear of P).
2. Otherwise the rule-based evader gives its turn rate omega_rule (avoid or dribble), and the
   network's two outputs (o1, o2) change it:
   omega = clip(omega_rule + 2 tanh(o1), +-1 rad/s) and v = 1.5 min(1, 1 + tanh(o2)) m/s
   (E's turn-rate limit and top speed: the rule-based evader's).

So all-zero parameters are exactly the rule-based evader, and the search starts from it.

The weights were trained in the 1-v-1 game, so with a team the network sees P0 (`state.pursuer`)
alone: what it should see of a team is not settled yet. The rules under it (shot, avoid,
dribble) read every pursuer, as the rule-based evader's do.

The network: FEATURES (17 inputs, each scaled to about [-1, 1] by fixed constants), HIDDEN_UNITS
(16) tanh units and 2 linear outputs: 17 x 16 + 16 + 16 x 2 + 2 = 322 parameters, evaluated in
numpy. The inputs come from the true state, as the rule-based evader's rules do:

| input | what | scale |
|---|---|---|
| goal_sin, goal_cos | bearing from E's heading to the goal's centre | 1 |
| goal_distance | E to the goal's centre | / 10 m |
| p_forward, p_left | P's centre in E's frame | / 10 m |
| p_heading_sin, p_heading_cos | P's heading relative to E's | 1 |
| p_vx, p_vy | P's velocity in E's frame | / 1.5 m/s |
| p_omega | P's turn rate | / 2 rad/s |
| e_x, e_y | E's position on the field, from the centre | / half the length, width |
| e_heading_sin, e_heading_cos | E's heading on the field | 1 |
| e_v | E's speed | / 1.5 m/s |
| e_omega | E's turn rate | / 1 rad/s |
| has_ball | E has the ball (1) or not (0) | 1 |

The weights file is an .npz readable by numpy alone (`numpy.load(path, allow_pickle=False)`):
w1 (16, 17), b1 (16,), w2 (2, 16), b2 (2,) as float64, and two JSON texts as 0-d string arrays:
`training` (the configuration that trained them, with what it was: a short run or the full one)
and `versions` (the libraries and Python that made them). The shipped weights were trained
against the legal equal_preference in its held form (`legal_prediction="hold"`, the legal form
before the brake rule); their `training` text says "the legal equal_preference".
"""

import importlib.resources
import json
import math
import pathlib
import zipfile

import numpy as np

from pursuit_mj.evaders.rule_based import RuleBasedEvader
from pursuit_mj.game import scenario
from pursuit_mj.game.game_state import EvaderCommand

FEATURES = ("goal_sin", "goal_cos", "goal_distance", "p_forward", "p_left", "p_heading_sin",
            "p_heading_cos", "p_vx", "p_vy", "p_omega", "e_x", "e_y", "e_heading_sin",
            "e_heading_cos", "e_v", "e_omega", "has_ball")
HIDDEN_UNITS = 16
OUTPUTS = 2
WEIGHTS_FILE = "learned.npz"
ARRAYS = ("w1", "b1", "w2", "b2")
# The residual's reach: at most this much turn rate (rad/s) added to the rule's.
OMEGA_RESIDUAL_RAD_S = 2.0
_DISTANCE_SCALE_M = 10.0
_PURSUER_SPEED_SCALE_MPS = scenario.PURSUER_SPEED_MPS
_PURSUER_OMEGA_SCALE_RAD_S = scenario.PURSUER_MAX_OMEGA_RAD_S


class WeightsError(ValueError):
    """A weights file that cannot be used: missing, unreadable or of the wrong form; the message
    names the file. The file is never written to."""


def parameter_count(hidden_units=HIDDEN_UNITS):
    """How many numbers the network with `hidden_units` tanh units has (322 for 16)."""
    inputs = len(FEATURES)
    return inputs * hidden_units + hidden_units + hidden_units * OUTPUTS + OUTPUTS


def unflatten(parameters, hidden_units=HIDDEN_UNITS):
    """{w1, b1, w2, b2} of a flat parameter vector (in that order, row-major), float64 copies."""
    vector = np.array(parameters, dtype=float).ravel()
    expected = parameter_count(hidden_units)
    if vector.size != expected:
        raise ValueError(f"parameters must hold {expected} numbers for {hidden_units} hidden "
                         f"units ({len(FEATURES)} inputs, {OUTPUTS} outputs), got {vector.size}")
    if not np.all(np.isfinite(vector)):
        raise ValueError("parameters must be finite")
    inputs, out, start = len(FEATURES), {}, 0
    shapes = {"w1": (hidden_units, inputs), "b1": (hidden_units,),
              "w2": (OUTPUTS, hidden_units), "b2": (OUTPUTS,)}
    for name in ARRAYS:
        size = int(np.prod(shapes[name]))
        out[name] = vector[start:start + size].reshape(shapes[name]).copy()
        start += size
    return out


def flatten(arrays):
    """The flat parameter vector of {w1, b1, w2, b2} (unflatten's inverse)."""
    return np.concatenate([np.asarray(arrays[name], dtype=float).ravel() for name in ARRAYS])


def default_weights_path():
    """The shipped weights, package data beside this module."""
    return pathlib.Path(str(importlib.resources.files("pursuit_mj.evaders") / WEIGHTS_FILE))


def load_weights(path=None):
    """(arrays, training, versions) of a weights file (default: the shipped one): arrays
    {w1, b1, w2, b2} float64, training and versions the dicts of its JSON texts. Raises
    WeightsError naming the file where it is missing, not an .npz of this form, or holds
    numbers that are not finite."""
    path = default_weights_path() if path is None else pathlib.Path(path)
    if not path.is_file():
        raise WeightsError(f"learned evader weights {path}: no such file (expected an .npz with "
                           f"{', '.join(ARRAYS)}, training and versions)")
    try:
        with np.load(path, allow_pickle=False) as archive:
            contents = {name: archive[name] for name in archive.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as error:
        raise WeightsError(f"learned evader weights {path}: not a readable .npz file ({error}); "
                           "it is left as it is") from None
    missing = [name for name in (*ARRAYS, "training", "versions") if name not in contents]
    if missing:
        raise WeightsError(f"learned evader weights {path}: lacks {', '.join(missing)} (has "
                           f"{', '.join(sorted(contents)) or 'nothing'})")
    arrays = {name: np.asarray(contents[name], dtype=float) for name in ARRAYS}
    hidden = arrays["b1"].size
    expected = {"w1": (hidden, len(FEATURES)), "b1": (hidden,), "w2": (OUTPUTS, hidden),
                "b2": (OUTPUTS,)}
    for name in ARRAYS:
        if arrays[name].shape != expected[name]:
            raise WeightsError(f"learned evader weights {path}: {name} has shape "
                               f"{arrays[name].shape}, expected {expected[name]} ({len(FEATURES)}"
                               f" inputs, {hidden} hidden units, {OUTPUTS} outputs)")
        if not np.all(np.isfinite(arrays[name])):
            raise WeightsError(f"learned evader weights {path}: {name} holds numbers that are "
                               "not finite")
    texts = {}
    for name in ("training", "versions"):
        try:
            texts[name] = json.loads(str(contents[name]))
        except json.JSONDecodeError:
            raise WeightsError(f"learned evader weights {path}: {name} is not JSON text") from None
    return arrays, texts["training"], texts["versions"]


def save_weights(path, arrays, training, versions):
    """Writes a weights file (the module's form) atomically; `arrays` {w1, b1, w2, b2},
    training and versions JSON-able dicts."""
    from pursuit_mj import atomic

    payload = {name: np.asarray(arrays[name], dtype=float) for name in ARRAYS}
    payload["training"] = np.array(json.dumps(training, sort_keys=True))
    payload["versions"] = np.array(json.dumps(versions, sort_keys=True))
    atomic.save(path, lambda file: np.savez(file, **payload))


class LearnedEvader:
    """The learned residual on the rule-based evader (module docstring).

    parameters: a flat vector of parameter_count(hidden_units) numbers (what training searches
    over; zeros: the rule-based evader); otherwise the weights file at `weights` (default: the
    shipped `learned.npz`). rule_kwargs go to the rule-based evader underneath."""

    def __init__(self, parameters=None, weights=None, hidden_units=HIDDEN_UNITS, **rule_kwargs):
        if parameters is not None and weights is not None:
            raise ValueError("LearnedEvader: give parameters or weights, not both")
        if parameters is not None:
            arrays = unflatten(parameters, hidden_units)
            self.training, self.versions = None, None
        else:
            arrays, self.training, self.versions = load_weights(weights)
        self.w1, self.b1, self.w2, self.b2 = (arrays[name] for name in ARRAYS)
        self.rule = RuleBasedEvader(**rule_kwargs)
        self.speed_mps = self.rule.speed_mps
        self.max_omega_rad_s = self.rule.max_omega_rad_s
        self.last_output = None

    @property
    def parameters(self):
        """The flat parameter vector (a copy)."""
        return flatten({"w1": self.w1, "b1": self.b1, "w2": self.w2, "b2": self.b2})

    def reset(self, random_state):
        """Nothing to draw: the policy is deterministic."""
        self.rule.reset(random_state)
        self.last_output = None

    def __call__(self, state):
        command = self.rule(state)
        if command.shoot:
            self.last_output = None
            return command
        hidden = np.tanh(self.w1 @ features(state) + self.b1)
        o1, o2 = self.w2 @ hidden + self.b2
        self.last_output = (float(o1), float(o2))
        limit = self.max_omega_rad_s
        omega = min(max(command.omega + OMEGA_RESIDUAL_RAD_S * math.tanh(o1), -limit), limit)
        speed = self.speed_mps * min(1.0, 1.0 + math.tanh(o2))
        return EvaderCommand(float(speed), float(omega))


def features(state):
    """The network's inputs (FEATURES, in order) of a GameState, a (17,) float64 array."""
    e, p = state.evader, state.pursuer
    gx, gy = scenario.GOAL_CENTRE_XY_M
    cos_e, sin_e = math.cos(e.theta), math.sin(e.theta)
    goal = math.atan2(gy - e.y, gx - e.x) - e.theta
    dx, dy = p.x - e.x, p.y - e.y
    relative = p.theta - e.theta
    p_vx, p_vy = p.v * math.cos(relative), p.v * math.sin(relative)
    half_length, half_width = 0.5 * scenario.FIELD_LENGTH_M, 0.5 * scenario.FIELD_WIDTH_M
    return np.array([
        math.sin(goal), math.cos(goal), math.hypot(gx - e.x, gy - e.y) / _DISTANCE_SCALE_M,
        (dx * cos_e + dy * sin_e) / _DISTANCE_SCALE_M,
        (-dx * sin_e + dy * cos_e) / _DISTANCE_SCALE_M,
        math.sin(relative), math.cos(relative),
        p_vx / _PURSUER_SPEED_SCALE_MPS, p_vy / _PURSUER_SPEED_SCALE_MPS,
        p.omega / _PURSUER_OMEGA_SCALE_RAD_S,
        (e.x - half_length) / half_length, (e.y - half_width) / half_width,
        sin_e, cos_e, e.v / scenario.EVADER_SPEED_MPS, e.omega / scenario.EVADER_MAX_OMEGA_RAD_S,
        1.0 if state.evader_has_ball else 0.0])
