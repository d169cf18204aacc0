"""The study file's schema: its tables and keys (`SCHEMA`), each key's type, range or choices
and default (`Field`), the noise stages with their parameters (`NOISE_STAGES`) and the names a
study's keys take. `config` reads a file against it.
"""

import dataclasses
import math

from pursuit_mj.experiments import protocol
from pursuit_mj.game import scenario

TASKS = scenario.TASKS
FILTER_ASSUMES = ("actual", "nominal")
SEEDINGS = ("start", "angle_index", "held_out")
# The filter name meaning the pursuer's own filters (pursuit_mj.pursuers.observer's defaults).
DEFAULT_FILTER = "default"
# The evader of a study that names none: the paper's (a cell against it keeps the id it had
# before the grid had evaders).
DEFAULT_EVADER = protocol.EVADER
# Noise stages: parameter -> (type, low, high, unit). Matches estimation.noise's models.
NOISE_STAGES = {
    "gaussian_pose": {"sigma_xy": (float, 0.0, 5.0, "m"),
                      "sigma_theta": (float, 0.0, math.pi, "rad")},
    "dropout": {"p": (float, 0.0, 1.0, "probability")},
    "latency": {"n_cycles": (int, 0, 50, "control cycles")},
    "outliers": {"p": (float, 0.0, 1.0, "probability"), "jump_xy": (float, 0.0, 10.0, "m"),
                 "jump_theta": (float, 0.0, math.pi, "rad")},
}
# Stage parameters a stage table may leave out: their value then.
OPTIONAL_STAGE_PARAMS = {("outliers", "jump_theta"): 0.0}


@dataclasses.dataclass(frozen=True)
class Field:
    """One key of the schema: its type (float also takes an int), whether it is required, its
    default, the allowed range [low, high] or choices, and for a list the element type."""
    type: type
    required: bool = True
    default: object = None
    low: float = None
    high: float = None
    choices: tuple = None
    element: type = None
    nonempty: bool = True


SCHEMA = {
    "study": {
        "name": Field(str),
        "description": Field(str, required=False, default=""),
        "seed": Field(int, low=0, high=2**63 - 1),
    },
    "games": {
        "task": Field(str, choices=TASKS),
        "start_angles": Field(list, required=False, element=float, low=-math.pi, high=math.pi),
        "games_per_chain": Field(int, low=1, high=10_000),
        "chains_per_cell": Field(int, required=False, default=1, low=1, high=10_000),
        "time_limit_s": Field(float, required=False, default=scenario.TIME_LIMIT_S, low=0.1,
                              high=600.0),
        "seeding": Field(str, required=False, default="start", choices=SEEDINGS),
    },
    "task_kwargs": {},
    "pursuer_kwargs": {},
    "evader_kwargs": {},
    "noise": {
        "vary": Field(list, required=False, default=[], element=str, nonempty=False),
        "levels": Field(list, required=False, element=float),
        "filter_assumes": Field(str, required=False, default="actual", choices=FILTER_ASSUMES),
    },
    "grid": {
        "filters": Field(list, element=str),
        "pursuers": Field(list, element=str),
        "horizons": Field(list, required=False, default=[protocol.HORIZON], element=int,
                          low=min(protocol.HORIZONS), high=max(protocol.HORIZONS)),
        "evaders": Field(list, required=False, default=[DEFAULT_EVADER], element=str),
    },
    "measure": {
        "identification": Field(bool, required=False, default=True),
        "filter": Field(bool, required=False, default=True),
    },
}
REQUIRED_TABLES = ("study", "games", "noise", "grid")
# Any keys, checked against the callee (`keywords`).
FREE_TABLES = ("task_kwargs", "pursuer_kwargs", "evader_kwargs")
