"""Cholesky factor, inverse and positive-definiteness test of the filters' small matrices.

The same numbers as `np.linalg.cholesky` and `np.linalg.inv` (numpy's own LAPACK gufuncs,
called straight), without the per-call wrapper: for a 5 x 5 covariance numpy's wrapper costs
three to four times the factorisation, and a filter calls these three times a cycle. Any other
input (another dtype, a stack of matrices) goes to numpy's function itself; if numpy ever moves
its gufuncs, everything does.

A matrix that fails raises LinAlgError as numpy's functions do, after numpy's RuntimeWarning
for the invalid value it met (numpy's wrapper silences that warning with an errstate, whose
cost is the wrapper's again; a filter's covariance fails only when the filter diverges, and it
warns then anyway).
"""

import numpy as np
from scipy.linalg import lapack

_potrf = lapack.dpotrf
try:
    from numpy.linalg import _umath_linalg as _gufuncs
except ImportError:     # pragma: no cover - numpy without the private module
    _gufuncs = None


def _plain(a):
    return _gufuncs is not None and type(a) is np.ndarray and a.dtype == np.float64 and (
        a.ndim == 2 and a.shape[0] == a.shape[1] and a.shape[0] > 0)


def cholesky(a):
    """The lower Cholesky factor L (L L' = a) of a float64 matrix, as np.linalg.cholesky gives
    it; raises np.linalg.LinAlgError if a is not positive definite."""
    if not _plain(a):
        return np.linalg.cholesky(a)
    factor = _gufuncs.cholesky_lo(a, signature="d->d")
    if not np.isfinite(factor).all():
        raise np.linalg.LinAlgError("Matrix is not positive definite")
    return factor


def inv(a):
    """The inverse of a float64 matrix, as np.linalg.inv gives it; raises
    np.linalg.LinAlgError if a is singular (or the inverse is not finite)."""
    if not _plain(a):
        return np.linalg.inv(a)
    inverse = _gufuncs.inv(a, signature="d->d")
    if not np.isfinite(inverse).all():
        raise np.linalg.LinAlgError("Singular matrix")
    return inverse


def is_positive_definite(cov):
    """True if cov is a finite, square, positive definite matrix (its Cholesky succeeds).
    LAPACK's potrf from scipy, which reports failure in its status, warning-free: only whether
    the factorisation succeeds is used here, not its numbers."""
    cov = np.asarray(cov, dtype=float)
    if cov.ndim != 2 or cov.shape[0] != cov.shape[1] or not np.isfinite(cov).all():
        return False
    return cov.size == 0 or _potrf(cov, lower=1, clean=0)[1] == 0
