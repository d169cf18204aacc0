"""State estimation for the pursuer, independent of MuJoCo and of the game package.

`noise`: observation noise models the task applies; `filters`: the filters P runs on what it
sees (CTRV UKF, EKF, IMM, a finite-difference baseline, and the ball); `identification`: the
nearest virtual action to an estimated turn rate; `consistency`: NEES, NIS, chi-square bands,
RMSE. `ctrv`, `ball` hold the motion models; `tracks` simulated tracks for tests and studies.
"""

from estimation import consistency, ctrv, filters, identification, noise, tracks

__all__ = ["noise", "filters", "identification", "consistency", "ctrv", "tracks"]
