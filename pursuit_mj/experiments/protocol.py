"""What the experiments play unless told otherwise, each setting in one place.

Table 1 (`table1`), the league (`league`), the learned evader's training (`training`), the
noise studies (`study`) and the command line read these here. The game's own settings (the
tasks, Table 1's start angles, the time limit, P's observation noise, the legal form's options)
are `pursuit_mj.game.scenario`'s.
"""

from pursuit_mj.game import scenario
from pursuit_mj.pursuers import planner

# The prediction steps k a predictive pursuer takes (the paper's 1 to 4), and the one an
# experiment plays unless told.
HORIZONS = planner.HORIZONS
HORIZON = 1
# The learner and its contrast, paired on the same seeds: what learning is worth. Table 1's
# pursuers, the league's default ones and the pair its report compares.
PAIRED = ("self_adaptive", "equal_preference")
# E unless told: the paper's rule-based evader.
EVADER = "rule_based"
# A league and a training play the predictive pursuers' legal form unless told (Table 1 plays
# the paper's form unless --legal: it is the paper's protocol); LEGAL_KWARGS build that form.
LEGAL = True
LEGAL_KWARGS = (("legal", True),)


def pose_noise(sigma_xy_m, sigma_theta_rad):
    """P's view of E and the ball with Gaussian pose noise of sigma_xy_m (m) and
    sigma_theta_rad (rad) as a study's noise stages, ((stage, ((parameter, value), ...)),);
    no stage for exact views (both 0)."""
    if sigma_xy_m == 0 and sigma_theta_rad == 0:
        return ()
    return (("gaussian_pose", (("sigma_theta", float(sigma_theta_rad)),
                               ("sigma_xy", float(sigma_xy_m)))),)


# The scenario's observation noise as a study's stages: what every experiment's P sees through.
NOISE = pose_noise(scenario.OBSERVATION_SIGMA_XY_M, scenario.OBSERVATION_SIGMA_THETA_RAD)
