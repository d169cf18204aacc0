"""Filter consistency: NEES and NIS with their chi-square bands (Bar-Shalom), and RMSE.

Errors are estimate minus truth (for a heading, wrapped: use `ctrv.residual_x`).
"""

import numpy as np
from scipy import stats


def _normalised_squares(name, errors, covs):
    e = np.asarray(errors, dtype=float)
    P = np.asarray(covs, dtype=float)
    if e.ndim < 1 or P.shape != e.shape + e.shape[-1:]:
        raise ValueError(f"{name}: covariances must have shape errors.shape + (n,), got "
                         f"{P.shape} for errors {e.shape}")
    if not (np.all(np.isfinite(e)) and np.all(np.isfinite(P))):
        raise ValueError(f"{name}: errors and covariances must be finite")
    try:
        L = np.linalg.cholesky(P)
    except np.linalg.LinAlgError:
        raise ValueError(f"{name}: a covariance is not positive definite") from None
    # e' P^-1 e = |L^-1 e|², solved rather than inverted.
    w = np.linalg.solve(L, e[..., None])[..., 0]
    return np.sum(w * w, axis=-1)


def nees(errors, covs):
    """Gives the normalised estimation error squared e' P^-1 e for each error (..., n) with its
    covariance (..., n, n): an array of shape errors.shape[:-1]."""
    return _normalised_squares("nees", errors, covs)


def nis(innovations, innovation_covs):
    """Gives the normalised innovation squared y' S^-1 y for each innovation (..., m) with its
    predicted covariance S (..., m, m)."""
    return _normalised_squares("nis", innovations, innovation_covs)


def chi2_band(dof, runs, confidence=0.95):
    """Gives (low, high): the two-sided `confidence` band for the average over `runs`
    independent runs of a chi-square statistic with `dof` degrees of freedom (scipy's chi2)."""
    if int(dof) != dof or dof < 1 or int(runs) != runs or runs < 1:
        raise ValueError(f"dof and runs must be integers >= 1, got {dof}, {runs}")
    if not (0.0 < confidence < 1.0):
        raise ValueError(f"confidence must lie in (0, 1), got {confidence}")
    tail = 0.5 * (1.0 - confidence)
    k = int(dof) * int(runs)
    low, high = stats.chi2.ppf([tail, 1.0 - tail], k) / runs
    return float(low), float(high)


def fraction_inside(values, band):
    """Gives the fraction (0..1) of values inside the closed band (low, high)."""
    v = np.asarray(values, dtype=float)
    return float(np.mean((v >= band[0]) & (v <= band[1])))


def rmse(errors):
    """Gives the root mean square error per component (n,) of errors (..., n), in the
    components' own units."""
    e = np.asarray(errors, dtype=float)
    if e.ndim < 1 or e.size == 0 or not np.all(np.isfinite(e)):
        raise ValueError("rmse: errors must be a non-empty finite array")
    return np.sqrt(np.mean(e.reshape(-1, e.shape[-1]) ** 2, axis=0))
