"""estimation.linalg: numpy's numbers for the filters' small matrices, and its errors."""

import numpy as np
import pytest

from estimation import linalg


def _covariances(n, count, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        a = rng.normal(size=(n, n)) * rng.uniform(1e-4, 10.0, size=n)
        yield a @ a.T + 1e-9 * np.eye(n)


def test_cholesky_and_inverse_are_numpys_to_the_last_bit():
    for P in _covariances(5, 500):
        assert np.array_equal(linalg.cholesky(P), np.linalg.cholesky(P))
    for S in _covariances(3, 500, seed=1):
        assert np.array_equal(linalg.inv(S), np.linalg.inv(S))


@pytest.mark.filterwarnings("ignore:invalid value:RuntimeWarning",
                            "ignore:divide by zero:RuntimeWarning")
def test_not_positive_definite_and_singular_raise_linalgerror():
    with pytest.raises(np.linalg.LinAlgError):
        linalg.cholesky(-np.eye(3))
    with pytest.raises(np.linalg.LinAlgError):
        linalg.cholesky(np.array([[1.0, 2.0], [2.0, 1.0]]))
    with pytest.raises(np.linalg.LinAlgError):
        linalg.inv(np.zeros((3, 3)))


def test_other_inputs_go_to_numpy():
    P = np.eye(3, dtype=np.float32) * 4.0
    assert linalg.cholesky(P).dtype == np.float32
    stack = np.stack([np.eye(2) * 4.0, np.eye(2)])
    assert np.array_equal(linalg.inv(stack), np.linalg.inv(stack))


@pytest.mark.parametrize("cov, expected", [
    (np.eye(3), True), (-np.eye(3), False), (np.array([[1.0, 2.0], [2.0, 1.0]]), False),
    (np.full((2, 2), np.nan), False), (np.ones((2, 3)), False), ([[2.0, 0.0], [0.0, 1.0]], True)])
def test_is_positive_definite(cov, expected):
    assert linalg.is_positive_definite(cov) is expected
