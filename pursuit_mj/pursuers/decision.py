"""Action selection on the decision tree (paper, Fig. 2; docs/scenario.md, "steps k").

A P action sequence (i1 .. ik) is worth the sum over depths d of its expected payoff,

    V(i) = sum_d sum_{j1..jd} [prod_l p(j_l | m_{l-1})] J(P_d(i1..id), E_d(j1..jd)),

with m_0 the situation now and m_l the situation of the predicted state after depth l under
(i1..il, j1..jl): E's preference at each depth is looked up in the predicted situation. P executes
the first action of the best sequence and re-plans every cycle. `minimax` replaces the
expectation by E's worst sequence for P: min over j of sum_d J(P_d, E_d).

The search goes depth by depth, keeping P's sequences as prefixes: exhaustive keeps every one;
`search="beam"` keeps, for each first action, the `beam_width` prefixes with the best value so
far at each depth (the decision is a first action, so each keeps its own best continuations),
so that k = 4 fits a cycle. E's tree is always complete.

Ties: sequences whose values agree to within TIE_TOLERANCE of the best (relative, well above
float32's round-off on values near 1) count as equal, and the first of them (the lowest action
indices, P's turn rates running from right to left) is chosen. A symmetric state (exact vision,
E heading along the pitch's axis at P) gives mirror actions the same value in exact arithmetic;
without the rule, round-off in the last bit picked the side, and with it every later game of a
learning chain.

Many games at once (`plan_together`, as `legal.plan_together`): k = 1 works out any number of
games' plans in one pass, each game's Plan the one it has alone to the last bit; `plan` runs
the same code for its one game.
"""

import math
import typing

import numpy as np

from pursuit_mj.game import capture_zone as capture_zone_mod
from pursuit_mj.game import features, scenario, situations
from pursuit_mj.pursuers import payoff as payoff_mod
from pursuit_mj.pursuers import planner, prediction
from pursuit_mj.world import robot

HORIZONS, SEARCHES, AGGREGATES = planner.HORIZONS, planner.SEARCHES, planner.AGGREGATES
check_horizon = planner.check_horizon
TIE_TOLERANCE = 1e-6
# Payoffs per block (about 0.25 MB of float32 per array): a block's arrays stay in cache.
_BLOCK_ELEMENTS = 60_000


class Plan(typing.NamedTuple):
    """The chosen first action (index into P's actions and its omega in rad/s), the best
    sequence (indices), its value V and the first action's speed (m/s: the paper's constant
    one, or the legal form's chosen speed)."""

    action: int
    omega_rad_s: float
    sequence: tuple
    value: float
    speed_mps: float = scenario.PURSUER_SPEED_MPS


class Planner(planner.PlannerBase):
    """P's predictor, payoff and decision tree for a horizon of k steps of step_s seconds.

    The trees of P's and E's sequences are worked out once at the origin and moved to the
    players' poses each cycle. dtype float32 (the default) is for speed at k >= 2; float64 for
    checks. One step of the expected payoff (k = 1, 11 x 11 payoffs) is worked out in float64
    whatever the dtype (`Payoff.pairwise_scaled`): there the precision costs nothing.

    capture_zone: the `CaptureZone` whose centre is d1's target (None: the scenario's, in
    front of evader_front_face_m, by default the model's E); `set_capture_zone` changes it
    (the pursuers do, to the task's, when run_game hands them the referee).
    """

    def __init__(self, horizon=1, *, search="exhaustive", beam_width=8, step_s=1.0,
                 payoff=None, partition=None,
                 pursuer_actions_rad_s=scenario.PURSUER_ACTIONS_RAD_S,
                 evader_actions_rad_s=scenario.EVADER_VIRTUAL_ACTIONS_RAD_S,
                 pursuer_speed_mps=scenario.PURSUER_SPEED_MPS,
                 evader_speed_mps=scenario.EVADER_SPEED_MPS,
                 evader_front_face_m=None, evader_dribbler_offset_m=None,
                 ball_deceleration_mps2=scenario.BALL_DECELERATION_MPS2, dtype=np.float32,
                 capture_zone=None):
        self.payoff = payoff_mod.Payoff() if payoff is None else payoff
        self.pursuer_actions_rad_s = _check_actions("pursuer_actions_rad_s", pursuer_actions_rad_s)
        self.evader_actions_rad_s = _check_actions("evader_actions_rad_s", evader_actions_rad_s)
        self.evader_speed_mps = float(evader_speed_mps)
        self.ball_deceleration_mps2 = float(ball_deceleration_mps2)
        if capture_zone is None:
            capture_zone = (capture_zone_mod.default() if evader_front_face_m is None else
                            capture_zone_mod.CaptureZone(evader_front_m=evader_front_face_m))
        elif evader_front_face_m is not None and (
                float(evader_front_face_m) != capture_zone.evader_front_m):
            raise ValueError(f"evader_front_face_m ({evader_front_face_m!r}) differs from the "
                             f"capture zone's evader_front_m ({capture_zone.evader_front_m}): "
                             "give one of them")
        if evader_dribbler_offset_m is None:
            evader_dribbler_offset_m = robot.default_geometry("evader").dribbler_offset_m
        super().__init__(horizon, search=search, beam_width=beam_width, step_s=step_s,
                         partition=partition, capture_zone=capture_zone, dtype=dtype)
        self.evader_dribbler_offset_m = float(evader_dribbler_offset_m)
        k = self.horizon
        inv = 1.0 / self.payoff.scale_m
        self._p_tree = prediction.Tree(pursuer_speed_mps, [self.pursuer_actions_rad_s] * k,
                                       self.step_s)
        self._e_tree = prediction.Tree(self.evader_speed_mps, [self.evader_actions_rad_s] * k,
                                       self.step_s)
        # P's payoff rows (x, y, x^2 + y^2, 1) / k about P's own position: a rotation of the
        # tree's local points, whose norms do not change; only x and y are filled each cycle.
        self._p_xy = [s[:, :2] * inv for s in self._p_tree.local]
        self._p_rows = []
        for xy in self._p_xy:
            rows = np.ones((len(xy), 4), dtype=self.dtype)
            rows[:, 2] = np.einsum("ij,ij->i", xy, xy)
            self._p_rows.append(rows)
        self._e_targets = [self._local_targets(s) for s in self._e_tree.local]
        self._first_actions = np.arange(self.pursuer_actions_rad_s.size)
        self._goal_xy = np.asarray(scenario.GOAL_CENTRE_XY_M, dtype=float)

    def _zone_changed(self):
        """E's tree's targets for the new zone."""
        self._e_targets = [self._local_targets(s) for s in self._e_tree.local]

    def __repr__(self):
        return (f"Planner(horizon={self.horizon}, search={self.search!r}{self._width_repr()}, "
                f"step_s={self.step_s}, payoff={self.payoff!r}, partition={self.partition!r})")

    # Public ---------------------------------------------------------------------------------

    def plan(self, pursuer_pose, evader_pose, probabilities=None, evader_first_omega=None,
             aggregate="expected", situation=None):
        """The Plan against a dribbling E at evader_pose (x m, y m, theta rad).

        probabilities: E's preference (situations, virtual actions), rows summing to 1, or an
        object whose `probabilities(m)` gives row m and `probabilities()` the whole table (a
        `PreferenceTable`: at k = 1 only the row of the situation now is worked out), or None
        for equal preference (no situation is sorted). evader_first_omega: E's known yaw rate
        (rad/s) for the first step (the oracle), virtual actions after it. aggregate:
        'expected' (Eq. 7 on the tree) or 'minimax'. situation: the situation now, where the
        caller has sorted it already (else it is sorted here).
        """
        values, sequences = self._evader_values(pursuer_pose, evader_pose, probabilities,
                                                evader_first_omega, aggregate, situation)
        return self._best(values, sequences)

    # One call of plan, its arguments bound: _Call(**kwargs) (TypeError as plan's).
    _Call = planner.call_type(plan)

    def _together_key(self, call):
        """`plan_together`'s key: k = 1 with aggregate "expected" and E's first action not
        known is worked out with the others of the same settings (all that plan reads of the
        planner: the actions, the speeds, the capture zone through E's targets, the payoff);
        anything else (k >= 2, minimax, the oracle's known action, a subclass's own plan)
        alone (None)."""
        if (type(self).plan is not Planner.plan or self.horizon != 1
                or call.evader_first_omega is not None
                or not planner.is_expected(call.aggregate)):
            return None
        return (type(self), self.horizon, self.search, self.beam_width, self.step_s,
                self.dtype, type(self.payoff), self.payoff.weights, self.payoff.scale_m,
                self.pursuer_actions_rad_s.tobytes(), self.evader_actions_rad_s.tobytes(),
                self.evader_speed_mps, self.capture_zone, self.evader_dribbler_offset_m,
                self._goal_xy.tobytes(), self._p_xy[0].shape, self._p_xy[0].tobytes(),
                self._e_targets[0].shape, self._e_targets[0].tobytes())

    def _plans_together(self, members):
        """The Plans of members [(planner, _Call)] of self's `_together_key`, in order."""
        digits, values = choose_rows(self._first_step_values(members), self._first_actions,
                                     self.pursuer_actions_rad_s.size, 1)
        return [self._plan_of(d, v) for d, v in zip(digits, values)]

    def sequence_values(self, pursuer_pose, evader_pose, probabilities=None,
                        evader_first_omega=None, aggregate="expected"):
        """V of every P sequence, shape (n,) * k, first action first (exhaustive search only)."""
        if self.search != "exhaustive":
            raise ValueError("sequence_values needs search='exhaustive'")
        values, _ = self._evader_values(pursuer_pose, evader_pose, probabilities,
                                        evader_first_omega, aggregate)
        return values.reshape((self.pursuer_actions_rad_s.size,) * self.horizon)

    def plan_ball(self, pursuer_pose, ball_state):
        """The Plan after a shot: E is the ball, from its estimate (x m, y m, vx m/s, vy m/s),
        on its straight decelerating path; one branch per depth, no preference."""
        times = self.step_s * np.arange(1, self.horizon + 1)
        path = prediction.ball_path(ball_state, times, self.ball_deceleration_mps2)
        ball = payoff_mod.ball_targets(path, self.capture_zone)
        origin = np.asarray(pursuer_pose[:2], dtype=float)
        scaled = (np.concatenate([ball.intercept_xy, ball.ball_xy]) - origin) * (
            1.0 / self.payoff.scale_m)
        targets = [scaled[[d, self.horizon + d]] for d in range(self.horizon)]
        values, sequences = self._search(pursuer_pose, targets, lambda d: path[d:d + 1],
                                         (1,) * self.horizon, None, None, "expected")
        return self._best(values, sequences)

    # Internals ------------------------------------------------------------------------------

    def _local_targets(self, local_states):
        """E's intercepting points then ball points, (2N, 2), in E's frame, divided by k."""
        x, y, theta = local_states.T
        zone = self.capture_zone
        intercept = np.stack(features.intercept_point(x, y, theta, zone.evader_front_m, zone),
                             axis=1)
        ball = prediction.point_ahead(local_states, self.evader_dribbler_offset_m)
        return np.concatenate([intercept, ball]) / self.payoff.scale_m

    def _evader_values(self, pursuer_pose, evader_pose, probabilities, evader_first_omega,
                       aggregate, situation=None):
        planner.check_aggregate(aggregate)
        if self.horizon == 1 and aggregate == "expected" and evader_first_omega is None:
            call = self._Call(pursuer_pose, evader_pose, probabilities, None, aggregate,
                              situation)
            return self._first_step_values([(self, call)])[0], self._first_actions
        if evader_first_omega is None:
            tree, local_targets = self._e_tree, self._e_targets
        else:
            actions = [np.array([float(evader_first_omega)])]
            tree = prediction.Tree(self.evader_speed_mps,
                                   actions + [self.evader_actions_rad_s] * (self.horizon - 1),
                                   self.step_s)
            local_targets = [self._local_targets(s) for s in tree.local]
        inv = 1.0 / self.payoff.scale_m
        offset = (np.asarray(evader_pose[:2], dtype=float)
                  - np.asarray(pursuer_pose[:2], dtype=float)) * inv
        rotation = _rotation_t(evader_pose[2])
        targets = [t @ rotation + offset for t in local_targets]
        first = None
        if probabilities is not None and aggregate == "expected":
            table = getattr(probabilities, "probabilities", None)
            if evader_first_omega is None:
                probabilities, first = self._first_weights(pursuer_pose, evader_pose,
                                                           probabilities, situation)
            else:
                probabilities = self._check_probabilities(
                    table() if table is not None else probabilities)
                first = np.ones((1, 1), dtype=self.dtype)
        world = []      # E's world states, worked out only if situations are sorted

        def evader_states(d):
            if not world:
                world.extend(tree.at(evader_pose))
            return world[d]

        return self._search(pursuer_pose, targets, evader_states,
                            tree.branching, probabilities if first is not None else None, first,
                            aggregate)

    def _search(self, pursuer_pose, targets, evader_states, e_branching, probabilities, weights,
                aggregate):
        """(values, sequences) of the P sequences left at the last depth.

        targets: per depth, E's intercepting points then ball points (2N, 2), relative to P
        and divided by k; evader_states(d): E's world states at depth d + 1 (for situations).
        """
        n, k = self.pursuer_actions_rad_s.size, self.horizon
        inv = 1.0 / self.payoff.scale_m
        goal = (self._goal_xy - np.asarray(pursuer_pose[:2], dtype=float)) * inv
        rotation = _rotation_t(pursuer_pose[2])
        if k == 1 and aggregate == "expected":
            half = len(targets[0]) // 2
            w = weights[0] if weights is not None else np.full(half, 1.0 / half)
            return self._one_step(rotation[None], targets[0][None], goal[None],
                                  np.asarray(w, dtype=float)[None])[0], self._first_actions
        prefixes = cumulative = None                    # before depth 0: the empty prefix
        if aggregate == "minimax":
            paths = np.zeros((1, 1), dtype=self.dtype)  # E's path sums per prefix
        w1, w2 = self.payoff.weights
        for d in range(k):                              # depths, k <= 4
            half = len(targets[d]) // 2
            prepared = payoff_mod.Payoff.prepare_scaled(targets[d][:half], targets[d][half:],
                                                        goal, self.dtype)
            sequences = (self._first_actions if d == 0 else
                         (prefixes[:, None] * n + self._first_actions).ravel())
            count = 1 if d == 0 else prefixes.size
            if sequences.size == self._p_rows[d].shape[0]:          # every sequence
                rows = self._p_rows[d].copy()
                rows[:, :2] = self._p_xy[d] @ rotation
            else:
                rows = self._p_rows[d][sequences]
                rows[:, :2] = self._p_xy[d][sequences] @ rotation
            if aggregate == "expected":
                values = self._expected(rows, prepared, weights, count)
                if d:
                    values += cumulative[:, None]
            else:
                parts = self.payoff.outer_parts(rows, prepared)
                j = w1 * parts[0] + w2 * parts[1]
                branch = e_branching[d]
                paths = (paths[:, None, :, None] + j.reshape(count, n, -1, branch))
                paths = paths.reshape(count * n, -1)
                values = paths.min(axis=1).astype(float).reshape(count, n)
            values = values.ravel()
            if d == k - 1:
                return values, sequences
            keep = self._select(values, sequences // n ** d)
            if weights is not None:
                p_kept = prediction.to_world(pursuer_pose,
                                             self._p_tree.local[d][sequences[keep]])
                weights = self._next_weights(weights, keep // n, p_kept, evader_states(d),
                                             probabilities)
            if aggregate == "minimax":
                paths = paths[keep]
            prefixes, cumulative = sequences[keep], values[keep]
        raise AssertionError("unreachable")

    def _first_weights(self, pursuer_pose, evader_pose, probabilities, situation):
        """(table, first): E's preference table (situations, actions) in the dtype, and the
        weights of E's first step (1, actions), its row of the situation now (sorted here
        where situation is None); at k = 1 from a `PreferenceTable` that row alone (both)."""
        table = getattr(probabilities, "probabilities", None)
        m0 = (situations.situation_of(self.partition, pursuer_pose, evader_pose)
              if situation is None else situation)
        if table is not None and self.horizon == 1:     # the one row used
            first = self._check_probabilities(table(m0)[None, :], rows=1)
            return first, first
        probabilities = self._check_probabilities(table() if table is not None
                                                  else probabilities)
        return probabilities, probabilities[m0][None, :]

    def _first_step_values(self, calls):
        """(G, n): the values at k = 1 (expected, E's first action not known) of G calls
        [(planner, `_Call`)], the planners of self's settings (`_together_key`): worked out
        together, every array with a leading axis of games, each game's values those it has
        alone (`legal.plan_together`)."""
        inv = 1.0 / self.payoff.scale_m
        places, turns, weights = [], [], []
        equal = 1.0 / self.evader_actions_rad_s.size
        for owner, call in calls:           # each game's numbers, as plan works them out
            px, py, pt = (float(v) for v in call.pursuer_pose[:3])
            ex, ey, et = (float(v) for v in call.evader_pose[:3])
            places.append((px, py, ex, ey))
            # P's and E's `_rotation_t`, [[c, s], [-s, c]].
            c, s, ce, se = math.cos(pt), math.sin(pt), math.cos(et), math.sin(et)
            turns.append(((c, s), (-s, c), (ce, se), (-se, ce)))
            weights.append((equal,) * self.evader_actions_rad_s.size
                           if call.probabilities is None else owner._first_weights(
                               call.pursuer_pose, call.evader_pose, call.probabilities,
                               call.situation)[1][0])
        places = np.array(places)
        turns = np.array(turns)
        offset = (places[:, 2:4] - places[:, 0:2]) * inv
        targets = np.matmul(self._e_targets[0], turns[:, 2:])
        targets += offset[:, None, :]
        goal = (self._goal_xy - places[:, 0:2]) * inv
        return self._one_step(turns[:, :2], targets, goal, np.array(weights, dtype=float))

    def _one_step(self, rotation, targets, goal, weights):
        """(G, n): one step (the paper's k) of G games: P's n points, turned by rotation
        (G, 2, 2: `_rotation_t`), against E's targets (G, 2N, 2: its intercepting points then
        ball points, relative to P and divided by k), in a few broadcasts, expected under
        weights (G, N) float64; goal (G, 2), relative to P and divided by k."""
        half = targets.shape[1] // 2
        j = self.payoff.pairwise_scaled(np.matmul(self._p_xy[0], rotation), targets[:, :half],
                                        targets[:, half:], goal)
        return np.matmul(j, weights[:, :, None])[..., 0]

    def _expected(self, rows, prepared, weights, count):
        """(count, n): the expected payoff at this depth of each prefix's n children."""
        n = self.pursuer_actions_rad_s.size
        targets = prepared.half_length.size
        w1, w2 = self.payoff.weights
        if weights is None:         # equal preference: every E sequence alike
            weights = np.full((1, targets), 1.0 / targets, dtype=self.dtype)
        out = np.empty((count, n))
        block = max(1, _BLOCK_ELEMENTS // (n * targets))
        for start in range(0, count, block):   # blocks of prefixes, for the cache
            stop = min(count, start + block)
            parts = self.payoff.outer_parts(rows[start * n:stop * n], prepared)
            parts = parts.reshape(2, stop - start, n, targets)
            w = weights[start:stop] if weights.shape[0] > 1 else weights
            reduced = np.matmul(parts, w[None, :, :, None])[..., 0]        # (2, block, n)
            out[start:stop] = w1 * reduced[0] + w2 * reduced[1]
        return out

    def _next_weights(self, weights, parents, p_kept, e_states, probabilities):
        """E's sequence weights one depth deeper for each kept P prefix: the parent's weight
        times p(j | situation of (P prefix state, E sequence state))."""
        m = situations.classify(self.partition, p_kept[:, 0:1], p_kept[:, 1:2], p_kept[:, 2:3],
                                e_states[None, :, 0], e_states[None, :, 1], e_states[None, :, 2])
        parent_weights = weights[parents] if weights.shape[0] > 1 else weights
        return (parent_weights[:, :, None] * probabilities[m]).reshape(len(parents), -1)

    def _select(self, values, first_actions):
        """Indices of the prefixes to expand: all, or the beam_width best of each first action
        (the decision is the first action, so each keeps its own best continuations)."""
        if self.beam_width is None:
            return np.arange(values.size)
        order = np.lexsort((-values, first_actions))
        grouped = first_actions[order]
        rank = np.arange(order.size) - np.searchsorted(grouped, grouped, side="left")
        return np.sort(order[rank < self.beam_width])

    def _best(self, values, sequences):
        return self._plan_of(*choose(values, sequences, self.pursuer_actions_rad_s.size,
                                     self.horizon))

    def _plan_of(self, digits, value):
        """The Plan of the chosen sequence (its digits) and its value."""
        return Plan(digits[0], float(self.pursuer_actions_rad_s[digits[0]]), digits, value)


def plan_together(calls):
    """`legal.plan_together`: the Plans of calls [(planner, kwargs)], the paper's form's and
    the legal form's alike."""
    return planner.plan_together(calls)


def choose(values, sequences, n, k):
    """(digits, value): the best sequence's actions (k indices into n actions, first action
    first) and its value, ties within TIE_TOLERANCE going to the first sequence (the module's
    text)."""
    best = int(np.argmax(values))
    top = float(values[best])
    tied = values >= top - TIE_TOLERANCE * max(abs(top), 1.0)
    if np.count_nonzero(tied) > 1:
        tied = np.flatnonzero(tied)
        best = int(tied[np.argmin(sequences[tied])])
    code, digits = int(sequences[best]), []
    for _ in range(k):
        code, digit = divmod(code, n)
        digits.append(digit)
    return tuple(reversed(digits)), float(values[best])


def choose_rows(values, sequences, n, k):
    """`choose` for each row of values (rows, sequences), the sequences those of every row:
    (digits, value), a list of k-tuples and a list of floats."""
    rows = [choose(row, sequences, n, k) for row in values]
    return [digits for digits, _ in rows], [value for _, value in rows]


def _rotation_t(theta):
    """R(theta) transposed: row vectors times it turn by theta counter-clockwise."""
    theta = float(theta)
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, s], [-s, c]])


def _check_actions(name, actions):
    actions = np.asarray(actions, dtype=float)
    if actions.ndim != 1 or actions.size == 0 or not np.all(np.isfinite(actions)):
        raise ValueError(f"{name} must be a non-empty 1-D array of finite yaw rates (rad/s)")
    return actions
