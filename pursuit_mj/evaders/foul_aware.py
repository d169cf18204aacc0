"""A foul-aware evader: the rule-based evader that does not run into P.

Under the foul rules (docs/scenario.md, "Body contact") the robot that closes faster in a long
contact is at fault. The rule-based evader knows nothing of fouls: its rules steer it into P's
flank or back whenever P stands or drives across its way, and each such contact is a win that
P's prediction did not earn. This evader plays the same three rules (`RuleBasedEvader`, with
its thresholds) and looks before it drives:

- It predicts its own footprint along the command the rules chose and each pursuer's along
  its motion now (holding its speed and turn rate), every `sample_s` for `horizon_s`, all as
  unicycles on the true state.
- The command is kept if E's footprint, grown by `gap_m` on every side, overlaps no pursuer's
  at any sample by more than it does now (apart now: not at all; touching now: parting). With a
  team E looks out for every pursuer in `state.pursuers`; in the 1-v-1 game that is P.
- Otherwise E takes the first fallback that is kept by the same test: at full speed, then at
  half speed, the turn rates of E's virtual actions (and the rules' own) in the order of their
  distance from the rules' turn rate.
- If none is kept, E stops (speed 0, no turn). A stopped E closes on nothing, so a contact
  that P then makes is P's to answer for.

A shot is never held back. The footprints are the model's (`pursuit_mj.world.footprint`).

The habit a learner could exploit: E looks out for P, not for the lines. A P that shadows E on
its goal side keeps it from turning in, and E yields along P until it takes the ball over the
side line (a ball out: P's win, with no contact).
"""

import numpy as np

from pursuit_mj.evaders import steering
from pursuit_mj.evaders.rule_based import RuleBasedEvader
from pursuit_mj.game import scenario
from pursuit_mj.game.game_state import EvaderCommand
from pursuit_mj.world import footprint, robot


class FoulAwareEvader:
    """The rule-based evader that yields rather than run into P (module docstring).

    horizon_s: how far ahead E looks (s); sample_s: how often along it (s); gap_m: the
    clearance E keeps from P's footprint (m); rule_kwargs: RuleBasedEvader's thresholds."""

    def __init__(self, horizon_s=0.5, sample_s=0.1, gap_m=0.05, **rule_kwargs):
        steering.check_gains("FoulAwareEvader", horizon_s=horizon_s, sample_s=sample_s,
                             gap_m=gap_m)
        if not (sample_s > 0.0 and horizon_s >= sample_s):
            raise ValueError(f"FoulAwareEvader: sample_s must be > 0 and at most horizon_s "
                             f"({horizon_s!r} s), got {sample_s!r}")
        self.rules = RuleBasedEvader(**rule_kwargs)
        self.horizon_s, self.sample_s, self.gap_m = float(horizon_s), float(sample_s), float(gap_m)
        self._times_s = np.arange(1, int(self.horizon_s / self.sample_s + 1e-9) + 1) * self.sample_s
        own = footprint.footprint("evader")
        self._evader_footprint = footprint.Footprint(own.half_length_m + self.gap_m,
                                                     own.half_width_m + self.gap_m)
        self._pursuer_footprint = footprint.footprint("pursuer")
        speed = self.rules.speed_mps
        self._speeds_mps = (speed, 0.5 * speed)
        self._turn_rates_rad_s = np.asarray(scenario.EVADER_VIRTUAL_ACTIONS_RAD_S, dtype=float)
        self.yielded = False

    def reset(self, random_state):
        """Nothing to draw: the rules and the check are deterministic."""
        self.rules.reset(random_state)
        self.yielded = False

    @property
    def last_rule(self):
        """The rule-based evader's rule this cycle ("shoot", "avoid" or "dribble")."""
        return self.rules.last_rule

    def __call__(self, state):
        command = self.rules(state)
        self.yielded = False
        if command.shoot:
            return command
        speeds, omegas = self._candidates(command)
        keep = self._kept(state, speeds, omegas)
        if keep[0]:
            return command
        self.yielded = True
        if not keep.any():
            return EvaderCommand(0.0, 0.0)
        first = int(np.argmax(keep))
        return EvaderCommand(float(speeds[first]), float(omegas[first]))

    def _candidates(self, command):
        """(speeds, turn rates): the rules' command first, then the fallbacks in order."""
        rates = np.concatenate([[command.omega], self._turn_rates_rad_s])
        rates = rates[np.argsort(np.abs(rates - command.omega), kind="stable")]
        speeds = np.concatenate([[command.v], np.repeat(self._speeds_mps, rates.size)])
        omegas = np.concatenate([[command.omega], np.tile(rates, len(self._speeds_mps))])
        return speeds, omegas

    def _kept(self, state, speeds, omegas):
        """Whether each candidate keeps E's grown footprint from overlapping any pursuer's more
        than it does now, at every sample (bool array, one per candidate)."""
        e = state.evader
        t = self._times_s[None, :]
        ex, ey, et = robot.unicycle(e.x, e.y, e.theta, speeds[:, None], omegas[:, None], t)
        keep = np.ones(speeds.shape, dtype=bool)
        for p in state.pursuers:
            px, py, pt = robot.unicycle(p.x, p.y, p.theta, p.v, p.omega, self._times_s)
            depth = footprint.overlap_depth(px[None, :] - ex, py[None, :] - ey, et, pt[None, :],
                                            self._evader_footprint, self._pursuer_footprint)
            now = footprint.overlap_depth(p.x - e.x, p.y - e.y, e.theta, p.theta,
                                          self._evader_footprint, self._pursuer_footprint)
            keep &= np.all(depth <= now + 1e-9, axis=1)
        return keep
