"""The intercept scenario's settled numbers, each in one place (docs/scenario.md).

Rows the paper fixes keep the paper's value; rows the scenario settles keep its value. The ball's
shot speed and deceleration are the world's (`pursuit_mj.world.ball`) and are read here. What the
MJCF model defines (wheel radius, track, the robot's front face, the ball's radius) is not here: it
is read from the compiled model (`pursuit_mj.world.robot`, `pursuit_mj.world.ball`).
"""

import numpy as np

from pursuit_mj.world import ball

# World.
FIELD_LENGTH_M = 10.0
FIELD_WIDTH_M = 5.0
GOAL_LINE_X_M = 10.0
GOAL_MOUTH_Y_M = (1.5, 3.5)
GOAL_CENTRE_XY_M = (10.0, 2.5)

# Timing.
CONTROL_PERIOD_S = 0.1
TIME_LIMIT_S = 30.0

# The intercept tasks, by how a game starts (settled): the paper's dribble from a start angle, a
# shot, and poses drawn at random (the start set of training and of held-out games).
TASKS = ("dribble", "shot", "random")
RANDOM_TASK = "random"

# Players (paper).
PURSUER_START_POSE = (7.5, 2.5, np.pi)      # x m, y m, theta rad
EVADER_START_XY_M = (5.0, 2.5)
PURSUER_SPEED_MPS = 1.5
EVADER_SPEED_MPS = 1.5
PURSUER_MAX_OMEGA_RAD_S = 2.0
EVADER_MAX_OMEGA_RAD_S = 1.0
NUM_ACTIONS = 11
# P's actions: omega = j * 2/5 rad/s; E's virtual actions: omega = j * 1/5 rad/s, j = -5 ... 5.
PURSUER_ACTIONS_RAD_S = np.linspace(-PURSUER_MAX_OMEGA_RAD_S, PURSUER_MAX_OMEGA_RAD_S, NUM_ACTIONS)
EVADER_VIRTUAL_ACTIONS_RAD_S = np.linspace(-EVADER_MAX_OMEGA_RAD_S, EVADER_MAX_OMEGA_RAD_S,
                                           NUM_ACTIONS)

# The ball after a shot (paper).
SHOT_SPEED_MPS = ball.SHOT_SPEED_MPS
BALL_DECELERATION_MPS2 = ball.DECELERATION_MPS2
BALL_STOPPED_SPEED_MPS = 0.05

# The legal form of the predictive pursuers (settled): P's speeds x the paper's turn rates, and
# the contact feature sampled every LEGAL_CONTACT_SAMPLE_S along each prediction step.
LEGAL_PURSUER_SPEEDS_MPS = (0.0, 0.75, 1.5)
LEGAL_CONTACT_SAMPLE_S = 0.1
# What the legal prediction does with P's and E's bodies (the brake rule, or each action held
# for the step), and the speed E's virtual actions are predicted at (E's top speed, the paper's
# constant one, or the speed P's filter estimates): the options' values.
LEGAL_PREDICTIONS = ("brake", "hold")
LEGAL_EVADER_SPEEDS = ("constant", "estimated")

# How a game ends (settled).
CAPTURE_ZONE_DEPTH_M = 0.5
CAPTURE_ZONE_WIDTH_M = 0.6

# P's view of E and the ball (settled): a good MSL vision system.
OBSERVATION_SIGMA_XY_M = 0.02
OBSERVATION_SIGMA_THETA_RAD = 0.02

# The paper's Table 1.
TABLE1_TASK = "dribble"
TABLE1_START_ANGLES_RAD = (0.0, 0.2, 0.4, 0.6, 0.8, 0.9, 1.0, 1.05, 1.15, 1.25)
TABLE1_GAMES = 50
